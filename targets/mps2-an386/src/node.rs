//! The guidance node's semantics on the target, the same as the host node
//! (`host_sim::hil::node`, see its module docs) minus the wall-clock timing: session by HELLO /
//! WELCOME (the first valid HELLO opens it, a repeated HELLO with its nonce is answered again),
//! one kernel step per NAV sequence number 1 to [`SEQ_WINDOW`] ahead of the last one stepped, the
//! held command on a corrupt or stale frame, a garbage episode of the stream scanner counted as
//! corrupt frames (one per started NAV frame length), and a STATS frame on BYE.
//!
//! The STATS timing fields are the step's SysTick ticks × 40 ns of qemu virtual time, which under
//! `-icount shift=0` is its instruction count ([`crate::meter`]); the stack field is the painted
//! stack's high-water mark of the step path. Before the STATS frame (sequence number 0, all
//! steps) the node sends one per-phase STATS frame for each flight phase, sequence number = the
//! [`guidance_core::Phase::code`] of the phase the kernel was in when the step began (the phase whose law ran),
//! with the timing fields over that phase's steps and the frame counters 0
//! (`guidance_core::link` module docs, STATS frame).

use crate::meter::{self, Histogram};
use guidance_core::link::{
    decode_bye, decode_hello, decode_nav, encode_cmd, encode_stats, encode_welcome, LinkError,
    NodeStats, CMD_FRAME_LEN, KIND_BYE, KIND_HELLO, NAV_FRAME_LEN, STATS_FRAME_LEN,
};
use guidance_core::Guidance;

/// Largest forward step of the NAV sequence number accepted, count (as the host node).
pub const SEQ_WINDOW: u32 = 1 << 16;

/// Flight phases with a histogram of their own ([`guidance_core::Phase::code`] 1..=5).
pub const PHASES: usize = 5;

/// What the node does with one frame.
pub enum Action {
    /// Send this frame (CMD or WELCOME).
    Reply([u8; CMD_FRAME_LEN]),
    /// Send nothing.
    Nothing,
    /// Send the STATS frames ([`Node::stats_frames`]) and stop.
    Exit,
}

/// The node's kernel and link state.
pub struct Node {
    kernel: Guidance,
    session: Option<u64>,
    last_seq: u32,
    last_reply: Option<[u8; CMD_FRAME_LEN]>,
    corrupt: u64,
    stale: u64,
    foreign: u64,
    episode_bytes: Option<u64>,
    budget_ns: u64,
    /// Step histograms by the phase the step began in ([`guidance_core::Phase::code`] − 1).
    steps_hist: &'static mut [Histogram; PHASES],
    stack_ref: usize,
}

impl Node {
    /// A fresh node around `kernel`; `budget_ns` is the overrun threshold of STATS;
    /// `steps_hist` the (empty) per-phase histograms, 80 KB, in static RAM.
    pub fn new(
        kernel: Guidance,
        budget_ns: u64,
        steps_hist: &'static mut [Histogram; PHASES],
    ) -> Self {
        Self {
            kernel,
            session: None,
            last_seq: 0,
            last_reply: None,
            corrupt: 0,
            stale: 0,
            foreign: 0,
            episode_bytes: None,
            budget_ns,
            steps_hist,
            stack_ref: 0,
        }
    }

    /// Paint the free stack now ([`meter::paint_stack`]) and measure the high-water mark from
    /// here (call it from the serve loop's frame, after the node is built).
    pub fn paint_stack(&mut self) {
        self.stack_ref = meter::paint_stack();
    }

    fn held(&self) -> Action {
        self.last_reply.map_or(Action::Nothing, Action::Reply)
    }

    /// `n` bytes discarded by the scanner: the held command if this starts a garbage episode.
    pub fn skipped(&mut self, n: usize) -> Action {
        let n = n as u64;
        match self.episode_bytes.as_mut() {
            Some(b) => {
                *b += n;
                Action::Nothing
            }
            None => {
                self.episode_bytes = Some(n);
                self.corrupt += 1;
                self.held()
            }
        }
    }

    fn end_episode(&mut self) {
        if let Some(b) = self.episode_bytes.take() {
            self.corrupt += b.div_ceil(NAV_FRAME_LEN as u64).saturating_sub(1);
        }
    }

    /// Handle one CRC-valid frame from the stream.
    pub fn handle(&mut self, frame: &[u8]) -> Action {
        self.end_episode();
        if frame.get(3) == Some(&KIND_HELLO) {
            return match decode_hello(frame) {
                Ok((_, nonce)) if self.session.is_none_or(|s| s == nonce) => {
                    self.session = Some(nonce);
                    Action::Reply(encode_welcome(nonce, 0))
                }
                _ => {
                    self.foreign += 1;
                    Action::Nothing
                }
            };
        }
        let Some(session) = self.session else {
            self.foreign += 1;
            return Action::Nothing;
        };
        if frame.get(3) == Some(&KIND_BYE) {
            return match decode_bye(frame, session) {
                Ok(_) => Action::Exit,
                Err(LinkError::Session { .. }) => {
                    self.foreign += 1;
                    Action::Nothing
                }
                Err(_) => self.corrupt_frame(),
            };
        }
        match decode_nav(frame, session) {
            Err(LinkError::Session { .. }) => {
                self.foreign += 1;
                Action::Nothing
            }
            Err(_) => self.corrupt_frame(),
            Ok((seq, _)) if !(1..=SEQ_WINDOW).contains(&seq.wrapping_sub(self.last_seq)) => {
                self.stale += 1;
                self.held()
            }
            Ok((seq, nav)) => {
                let phase = self.kernel.phase();
                let t0 = meter::ticks();
                let cmd = self.kernel.step(&nav);
                let t1 = meter::ticks();
                let i = usize::from(phase.code()).saturating_sub(1);
                if let Some(h) = self.steps_hist.get_mut(i) {
                    h.add(meter::elapsed(t0, t1));
                }
                let reply = encode_cmd(session, seq, &cmd);
                self.last_seq = seq;
                self.last_reply = Some(reply);
                Action::Reply(reply)
            }
        }
    }

    /// The answer to BYE: one STATS frame per flight phase (sequence number = phase code,
    /// frame counters 0), then the total (sequence number 0, with the stack mark).
    pub fn stats_frames(&self) -> [[u8; STATS_FRAME_LEN]; PHASES + 1] {
        // The stack mark first: nothing below the serve loop is live yet.
        let stack = meter::stack_high_water_bytes(self.stack_ref);
        let session = self.session.unwrap_or(0);
        let mut frames = [[0u8; STATS_FRAME_LEN]; PHASES + 1];
        let mut code = 0u8;
        for (i, f) in frames.iter_mut().enumerate() {
            let hs = if i < PHASES {
                code += 1;
                self.steps_hist.get(i..=i).unwrap_or_default()
            } else {
                code = 0;
                &self.steps_hist[..]
            };
            let mut st = self.stats(hs);
            if code == 0 {
                st.stack_high_water_bytes = stack;
            } else {
                st.corrupt_frames = 0;
                st.stale_frames = 0;
                st.foreign_frames = 0;
            }
            *f = encode_stats(session, u32::from(code), &st);
        }
        frames
    }

    fn corrupt_frame(&mut self) -> Action {
        self.corrupt += 1;
        self.held()
    }

    /// The report over the steps of `hs` (stack mark 0: the caller sets it).
    fn stats(&self, hs: &[Histogram]) -> NodeStats {
        let s = meter::summary_ns(hs, self.budget_ns);
        NodeStats {
            steps: s.count,
            step_min_ns: s.min,
            step_median_ns: s.median,
            step_p99_ns: s.p99,
            step_max_ns: s.max,
            overruns: s.over,
            budget_ns: self.budget_ns,
            corrupt_frames: self.corrupt,
            stale_frames: self.stale,
            foreign_frames: self.foreign,
            step_mean_ns: s.mean,
            stack_high_water_bytes: 0,
        }
    }
}
