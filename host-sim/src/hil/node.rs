//! The guidance node: the kernel behind the link, stepped once per new sequence number of its
//! session.
//!
//! **Session.** The node serves one session. It opens when a valid HELLO frame arrives (with the
//! pre-shared nonce, if the node was given one: `--session-stdin`), and is answered with a
//! WELCOME frame carrying the nonce. Until then every other frame is *foreign*: counted, never
//! answered, never stepped. After it, a frame carrying another nonce is foreign too, and so is any
//! frame from another UDP address or another TCP connection (see `transport`). A repeated HELLO
//! with the session's nonce (a lost WELCOME, a TCP reconnection) is answered again.
//!
//! For each frame of the session (see [`NodeState::handle`]):
//!
//! 1. a valid BYE frame of the session ends the run: the node answers with a STATS frame (its
//!    kernel step timing, nearest-rank percentiles against the budget, and its rejected-frame
//!    counters) and exits;
//! 2. a frame that fails to decode (length, CRC, header, fields) is counted as corrupt; on a
//!    stream it is answered with the held command (the last CMD frame sent, if any), on UDP it
//!    gets no reply (a malformed or short datagram is never answered);
//! 3. a NAV frame whose sequence number is not 1 to [`SEQ_WINDOW`] ahead of the last one stepped
//!    (wrap-around arithmetic: duplicate, reordered, retransmitted after a lost reply, or an absurd
//!    jump such as `u32::MAX`) is counted as stale, answered with the held command, and does not
//!    move the node's position, so no value can wedge it;
//! 4. otherwise the kernel steps once on the decoded input (timed with `Instant` around
//!    `Guidance::step`), and the CMD frame with the same sequence number is sent and held.
//!
//! On a stream, bytes the resynchronizing scanner discards ([`guidance_core::link::FrameScanner`])
//! are counted as corrupt frames: one per garbage episode (the bytes between two valid frames),
//! or one per started NAV frame length of discarded bytes if the episode is longer, so a run of
//! corrupted frames counts each of them.
//!
//! Since the kernel sees every sequence number exactly once and the frames carry raw `f64` bits,
//! its commands are bit-identical to an in-process run whatever the link does.

use super::error::HilError;
use super::timing::TimingStats;
use super::{transport, Transport};
use crate::mission::config::Mission;
use crate::mission::evaluate::{calibrated_tables, flight_setup};
use crate::mission::flight::kernel_for;
use guidance_core::link::{
    decode_bye, decode_hello, decode_nav, encode_cmd, encode_stats, encode_welcome, LinkError,
    CMD_FRAME_LEN, KIND_BYE, KIND_HELLO, NAV_FRAME_LEN, STATS_FRAME_LEN,
};
use guidance_core::Guidance;
use std::net::IpAddr;
use std::time::Instant;

/// Largest forward step of the NAV sequence number the node accepts, count: a frame more than
/// this many numbers ahead of the last one stepped is rejected as stale (the plant sends +1 per
/// step and retransmits, so it never jumps).
pub const SEQ_WINDOW: u32 = 1 << 16;

/// Options of the guidance node program.
#[derive(Debug, Clone)]
pub struct NodeOptions {
    /// Transport.
    pub transport: Transport,
    /// Vehicle scale the kernel is configured for (exact bits matter).
    pub scale: f64,
    /// Kernel step budget, µs.
    pub budget_us: u64,
    /// Address a socket node binds (default loopback, 127.0.0.1).
    pub bind: IpAddr,
    /// The session nonce the plant will open, when it was given privately (the plant writes
    /// `SESSION <16 hex digits>` on the node's stdin); `None` accepts the first valid HELLO.
    pub session: Option<u64>,
    /// Testing hook: exit abruptly after this many kernel steps.
    pub exit_after: Option<u64>,
    /// Testing hook: after this many kernel steps, send commands with a NaN angle of attack
    /// (valid CRC), to exercise the plant's range check.
    pub bad_command_after: Option<u64>,
}

/// The node's kernel and link state.
pub(super) struct NodeState {
    kernel: Guidance,
    expected: Option<u64>,
    session: Option<u64>,
    last_seq: u32,
    last_reply: Option<[u8; CMD_FRAME_LEN]>,
    times_ns: Vec<u64>,
    corrupt: u64,
    stale: u64,
    foreign: u64,
    episode_bytes: Option<u64>,
    budget_ns: u64,
    exit_after: Option<u64>,
    bad_command_after: Option<u64>,
}

/// What the node does with one frame.
pub(super) enum NodeAction {
    /// Send this frame (CMD or WELCOME).
    Reply([u8; CMD_FRAME_LEN]),
    /// Send nothing.
    Nothing,
    /// Send this STATS frame and exit.
    Exit([u8; STATS_FRAME_LEN]),
    /// Testing hook: exit abruptly (status 3) without answering.
    Die,
}

impl NodeState {
    /// A fresh node around `kernel`.
    fn new(kernel: Guidance, options: &NodeOptions) -> Self {
        Self {
            kernel,
            expected: options.session,
            session: None,
            last_seq: 0,
            last_reply: None,
            times_ns: Vec::new(),
            corrupt: 0,
            stale: 0,
            foreign: 0,
            episode_bytes: None,
            budget_ns: options.budget_us.saturating_mul(1000),
            exit_after: options.exit_after,
            bad_command_after: options.bad_command_after,
        }
    }

    /// Count one frame from outside the session (ignored, never answered).
    pub(super) fn foreign(&mut self) {
        self.foreign += 1;
    }

    fn held(&self) -> NodeAction {
        self.last_reply
            .map(NodeAction::Reply)
            .unwrap_or(NodeAction::Nothing)
    }

    /// A HELLO frame (from any peer): the WELCOME if it opens the session or repeats the
    /// session's nonce; `None` (counted foreign) otherwise.
    pub(super) fn hello(&mut self, frame: &[u8]) -> Option<[u8; CMD_FRAME_LEN]> {
        let Ok((_, nonce)) = decode_hello(frame) else {
            self.foreign += 1;
            return None;
        };
        let allowed = self.session.or(self.expected).is_none_or(|s| s == nonce);
        if !allowed {
            self.foreign += 1;
            return None;
        }
        self.session = Some(nonce);
        Some(encode_welcome(nonce, 0))
    }

    /// Whether `frame` is a HELLO (by its kind byte; the decoder judges the rest).
    pub(super) fn is_hello(frame: &[u8]) -> bool {
        frame.get(3) == Some(&KIND_HELLO)
    }

    /// `n` bytes discarded by a stream's scanner: the held command if this starts a garbage
    /// episode, nothing otherwise.
    pub(super) fn skipped(&mut self, n: usize) -> NodeAction {
        let n = n as u64;
        match self.episode_bytes.as_mut() {
            Some(b) => {
                *b += n;
                NodeAction::Nothing
            }
            None => {
                self.episode_bytes = Some(n);
                self.corrupt += 1;
                self.held()
            }
        }
    }

    /// Close a garbage episode: one corrupt frame per started NAV frame length discarded.
    fn end_episode(&mut self) {
        if let Some(b) = self.episode_bytes.take() {
            self.corrupt += b.div_ceil(NAV_FRAME_LEN as u64).saturating_sub(1);
        }
    }

    /// Handle one frame of the session's peer (the rules of the module docs); `answer_corrupt`:
    /// answer an undecodable frame with the held command (streams) or not (datagrams).
    pub(super) fn handle(&mut self, frame: &[u8], answer_corrupt: bool) -> NodeAction {
        self.end_episode();
        if Self::is_hello(frame) {
            return self
                .hello(frame)
                .map_or(NodeAction::Nothing, NodeAction::Reply);
        }
        let Some(session) = self.session else {
            self.foreign += 1;
            return NodeAction::Nothing;
        };
        if frame.get(3) == Some(&KIND_BYE) {
            return match decode_bye(frame, session) {
                Ok(_) => {
                    let t = TimingStats::from_samples(&self.times_ns, self.budget_ns);
                    let mut s = t.to_node_stats(self.corrupt, self.stale);
                    s.foreign_frames = self.foreign;
                    NodeAction::Exit(encode_stats(session, 0, &s))
                }
                Err(LinkError::Session { .. }) => {
                    self.foreign += 1;
                    NodeAction::Nothing
                }
                Err(_) => self.corrupt_frame(answer_corrupt),
            };
        }
        match decode_nav(frame, session) {
            Err(LinkError::Session { .. }) => {
                self.foreign += 1;
                NodeAction::Nothing
            }
            Err(_) => self.corrupt_frame(answer_corrupt),
            Ok((seq, _)) if !(1..=SEQ_WINDOW).contains(&seq.wrapping_sub(self.last_seq)) => {
                self.stale += 1;
                self.held()
            }
            Ok((seq, nav)) => {
                let steps = self.times_ns.len() as u64;
                if self.exit_after.is_some_and(|n| steps >= n) {
                    return NodeAction::Die;
                }
                let t0 = Instant::now();
                let mut cmd = self.kernel.step(&nav);
                self.times_ns.push(t0.elapsed().as_nanos() as u64);
                if self.bad_command_after.is_some_and(|n| steps >= n) {
                    cmd.alpha_rad = f64::NAN;
                }
                let reply = encode_cmd(session, seq, &cmd);
                self.last_seq = seq;
                self.last_reply = Some(reply);
                NodeAction::Reply(reply)
            }
        }
    }

    fn corrupt_frame(&mut self, answer: bool) -> NodeAction {
        self.corrupt += 1;
        if answer {
            self.held()
        } else {
            NodeAction::Nothing
        }
    }
}

/// Run the guidance node for `mission` until the plant of its session says bye.
///
/// # Errors
///
/// [`HilError::Tables`] / [`HilError::Kernel`] when the kernel cannot be built,
/// [`HilError::NodeIo`] / [`HilError::NoFrame`] when the transport fails or the plant goes
/// silent, [`HilError::PlantGone`] when the pipe closes before a BYE.
pub fn run_node(mission: &Mission, options: &NodeOptions) -> Result<(), HilError> {
    let raw = guidance_core::reference::tables().map_err(|error| HilError::Tables { error })?;
    let tables = calibrated_tables(mission, &raw);
    let setup = flight_setup(mission, &tables, options.scale, false);
    let kernel = kernel_for(&setup).map_err(|error| HilError::Kernel { error })?;
    let mut st = NodeState::new(kernel, options);
    transport::serve(options.transport, options.bind, &mut st)
}
