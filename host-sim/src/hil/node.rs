//! The guidance node: the kernel behind the link, stepped once per new sequence number.
//!
//! For each frame received (see [`NodeState::handle`]):
//!
//! 1. a valid BYE frame ([`guidance_core::link::decode_bye`]) ends the run: the node answers with a
//!    STATS frame (its kernel step timing, nearest-rank percentiles against the budget, and its
//!    rejected-frame counters) and exits;
//! 2. a frame that fails [`guidance_core::link::decode_nav`] (length, CRC, header, fields) is
//!    counted as corrupt and answered with the held command (the last CMD frame sent, if any);
//! 3. a NAV frame whose sequence number is not newer than the last one stepped (duplicate,
//!    reordered, retransmitted after a lost reply) is counted as stale and answered with the held
//!    command;
//! 4. otherwise the kernel steps once on the decoded input (timed with `Instant` around
//!    `Guidance::step`), and the CMD frame with the same sequence number is sent and held.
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
    decode_bye, decode_nav, encode_cmd, encode_stats, CMD_FRAME_LEN, STATS_FRAME_LEN,
};
use guidance_core::Guidance;
use std::time::Instant;

/// Options of the guidance node program.
#[derive(Debug, Clone)]
pub struct NodeOptions {
    /// Transport.
    pub transport: Transport,
    /// Vehicle scale the kernel is configured for (exact bits matter).
    pub scale: f64,
    /// Kernel step budget, µs.
    pub budget_us: u64,
    /// Testing hook: exit abruptly after this many kernel steps.
    pub exit_after: Option<u64>,
}

/// The node's kernel and link state.
pub(super) struct NodeState {
    kernel: Guidance,
    last_seq: Option<u32>,
    last_reply: Option<[u8; CMD_FRAME_LEN]>,
    times_ns: Vec<u64>,
    corrupt: u64,
    stale: u64,
    budget_ns: u64,
    exit_after: Option<u64>,
}

/// What the node does with one frame.
pub(super) enum NodeAction {
    /// Send this CMD frame.
    Reply([u8; CMD_FRAME_LEN]),
    /// Send nothing (a rejected frame before any command was held).
    Nothing,
    /// Send this STATS frame and exit.
    Exit([u8; STATS_FRAME_LEN]),
    /// Testing hook: exit abruptly (status 3) without answering.
    Die,
}

impl NodeState {
    /// A fresh node around `kernel`, budget in µs.
    fn new(kernel: Guidance, budget_us: u64, exit_after: Option<u64>) -> Self {
        Self {
            kernel,
            last_seq: None,
            last_reply: None,
            times_ns: Vec::new(),
            corrupt: 0,
            stale: 0,
            budget_ns: budget_us * 1000,
            exit_after,
        }
    }

    /// Handle one received frame (the rules of the module docs).
    pub(super) fn handle(&mut self, frame: &[u8]) -> NodeAction {
        if decode_bye(frame).is_ok() {
            let t = TimingStats::from_samples(&self.times_ns, self.budget_ns);
            return NodeAction::Exit(encode_stats(0, &t.to_node_stats(self.corrupt, self.stale)));
        }
        let held = || {
            self.last_reply
                .map(NodeAction::Reply)
                .unwrap_or(NodeAction::Nothing)
        };
        match decode_nav(frame) {
            Err(_) => {
                self.corrupt += 1;
                held()
            }
            Ok((seq, _)) if self.last_seq.is_some_and(|l| seq <= l) => {
                self.stale += 1;
                held()
            }
            Ok((seq, nav)) => {
                if self
                    .exit_after
                    .is_some_and(|n| self.times_ns.len() as u64 >= n)
                {
                    return NodeAction::Die;
                }
                let t0 = Instant::now();
                let cmd = self.kernel.step(&nav);
                self.times_ns.push(t0.elapsed().as_nanos() as u64);
                let reply = encode_cmd(seq, &cmd);
                self.last_seq = Some(seq);
                self.last_reply = Some(reply);
                NodeAction::Reply(reply)
            }
        }
    }
}

/// Run the guidance node for `mission` until the plant says bye (or the link closes).
///
/// # Errors
///
/// [`HilError::Tables`] / [`HilError::Kernel`] when the kernel cannot be built,
/// [`HilError::NodeIo`] / [`HilError::NoFrame`] when the transport fails.
pub fn run_node(mission: &Mission, options: &NodeOptions) -> Result<(), HilError> {
    let raw = guidance_core::reference::tables().map_err(|error| HilError::Tables { error })?;
    let tables = calibrated_tables(mission, &raw);
    let setup = flight_setup(mission, &tables, options.scale, false);
    let kernel = kernel_for(&setup).map_err(|error| HilError::Kernel { error })?;
    let mut st = NodeState::new(kernel, options.budget_us, options.exit_after);
    transport::serve(options.transport, &mut st)
}
