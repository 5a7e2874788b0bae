//! Hardware-in-the-loop style harness: the plant runs here, the guidance kernel runs in a separate
//! *guidance node* process behind the wire protocol of `guidance_core::link`, in lockstep.
//!
//! Every frame on the wire — NAV, CMD and the control frames BYE and STATS — is encoded and decoded
//! by [`guidance_core::link`] (fixed length, CRC-32, typed decode errors); this module only moves
//! the bytes.
//!
//! # Layout
//!
//! * this file: the public API — [`Transport`], [`HilOptions`], [`LinkStats`] and the re-exports;
//! * `error`: the typed errors [`HilError`] and [`OptionError`];
//! * `remote`: [`RemoteGuidance`], the plant's side (a [`GuidanceLink`](crate::mission::flight::GuidanceLink)),
//!   lockstep and retransmission;
//! * `node`: the guidance node ([`run_node`]): one kernel step per new sequence number, the held
//!   command on corrupt, duplicate or stale frames;
//! * `transport`: pipe, TCP and UDP on both sides;
//! * `inject`: seeded fault injection ([`Injection`], [`SplitMix64`]);
//! * `timing`: per-step timing statistics ([`TimingStats`]).
//!
//! # Transports
//!
//! * `pipe`: the node is a child process; NAV frames go to its stdin, CMD frames come from its stdout.
//! * `tcp`: the node listens on `127.0.0.1:0` and prints `PORT <n>` on stdout; the plant connects.
//! * `udp`: the node binds `127.0.0.1:0` and prints `PORT <n>`; one frame per datagram, replies to
//!   the sender.
//!
//! On the stream transports every frame has a fixed length (NAV 92 bytes plant → node, CMD 112 bytes
//! node → plant; the control frames BYE and STATS have the same lengths), so a corrupted byte can
//! never desynchronise the framing.
//!
//! # Lockstep and recovery
//!
//! Step n sends NAV with sequence number n + 1 and waits for the CMD with the same sequence number.
//! Replies that fail to decode (CRC, length, version, kind) or carry an older sequence number are
//! counted and ignored. If no matching reply arrives within the attempt timeout, the NAV frame is sent
//! again, up to `max_attempts` times; then the link is declared lost with a message naming the step.
//! If the node's output closes (the process died), the link is lost at once.
//!
//! The node steps its kernel exactly once per new sequence number. A frame that fails to decode,
//! or one whose sequence number is not newer than the last one stepped (duplicate, reordered), is
//! counted and answered with the node's last valid command again (the kernel side holds its last
//! valid command). Because the kernel is stepped once per sequence number and the frames carry raw
//! bits, the trajectory and its digest are bit-identical to the in-process run whatever the
//! injected faults.
//!
//! # Fault injection (plant side, seeded, deterministic)
//!
//! `--inject KIND:RATE` with `--seed N`; for every NAV frame sent, each configured kind fires with
//! its probability (splitmix64 draws in a fixed order):
//!
//! * `drop`: the frame is not sent (recovered by a timeout and a retransmission);
//! * `corrupt`: one random bit of the frame is flipped (the node detects it by CRC-32 and answers
//!   with its held command; recovered by a timeout and a retransmission);
//! * `duplicate`: the frame is sent twice (the node answers the copy with the held command);
//! * `reorder`: the previous step's frame is sent again just before this one (arrives out of order);
//! * `late`: the plant reads the reply only after the attempt deadline has passed; the reply is
//!   counted as late and used (lockstep simulation time does not advance while waiting).
//!
//! # Timing
//!
//! The node times every kernel step (`std::time::Instant` around `Guidance::step`) and returns min,
//! median, p99 and max and the number of overruns against the budget (default 1000 µs, 0.5% of the
//! 200 ms guidance period) in a STATS frame at the end of the run. The plant also reports the round
//! trip of each step.

mod error;
mod inject;
mod node;
mod remote;
mod timing;
mod transport;

pub use error::{HilError, NodeExit, OptionError};
pub use guidance_core::link::{KIND_BYE, KIND_STATS};
pub use inject::{FaultKind, FaultPlan, Injection, Injector, SplitMix64};
pub use node::{run_node, NodeOptions, SEQ_WINDOW};
pub use remote::{CommandFault, CommandLimits, RemoteGuidance};
pub use timing::TimingStats;
pub use transport::{read_session_line, NODE_IDLE_S};

use serde::Serialize;
use std::time::Duration;

/// How the plant and the node talk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Transport {
    /// Child process stdin/stdout.
    Pipe,
    /// Loopback TCP.
    Tcp,
    /// Loopback UDP.
    Udp,
}

impl std::str::FromStr for Transport {
    type Err = OptionError;
    fn from_str(s: &str) -> Result<Self, OptionError> {
        match s {
            "pipe" => Ok(Transport::Pipe),
            "tcp" => Ok(Transport::Tcp),
            "udp" => Ok(Transport::Udp),
            _ => Err(OptionError::UnknownTransport { found: s.into() }),
        }
    }
}

impl Transport {
    /// Its command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Transport::Pipe => "pipe",
            Transport::Tcp => "tcp",
            Transport::Udp => "udp",
        }
    }
}

impl std::fmt::Display for Transport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Link counters of one run (plant side, plus what the node reported).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct LinkStats {
    /// NAV frames written (including retransmissions and injected extras).
    pub frames_sent: u64,
    /// Frames received from the node.
    pub frames_received: u64,
    /// Retransmissions after a timeout.
    pub retransmissions: u64,
    /// Attempt timeouts.
    pub timeouts: u64,
    /// Injected drops.
    pub injected_drop: u64,
    /// Injected corruptions.
    pub injected_corrupt: u64,
    /// Injected duplicates.
    pub injected_duplicate: u64,
    /// Injected reorders.
    pub injected_reorder: u64,
    /// Injected late reads.
    pub injected_late: u64,
    /// Replies that failed to decode.
    pub bad_replies: u64,
    /// Replies with an old sequence number (held commands answering rejected or repeated frames).
    pub stale_replies: u64,
    /// Replies accepted after their deadline.
    pub late_replies: u64,
    /// Frames the node rejected as corrupt (CRC, length, header).
    pub node_corrupt_frames: u64,
    /// Frames the node saw with a non-increasing sequence number (duplicated, reordered, retransmitted).
    pub node_stale_frames: u64,
    /// Frames the node ignored as coming from outside the session.
    pub node_foreign_frames: u64,
    /// CMD frames with a valid CRC whose command failed the range check (never used).
    pub bad_commands: u64,
    /// Stack high-water mark of the node's step path, bytes, as the node reported it (0: not
    /// measured; the processor-in-the-loop firmware paints its stack).
    pub node_stack_high_water_bytes: u64,
    /// The node's kernel step timing per flight phase, index = phase code − 1 (the phase the
    /// step began in), from its per-phase STATS frames; all zero when the node sends none (a
    /// host process). Not in the link JSON: the processor-in-the-loop report prints it.
    #[serde(skip)]
    pub node_phase_timing: [TimingStats; 5],
}

/// Options of a HIL run.
#[derive(Debug, Clone)]
pub struct HilOptions {
    /// Transport.
    pub transport: Transport,
    /// Injected faults.
    pub injections: Vec<Injection>,
    /// Seed of the fault injector.
    pub seed: u64,
    /// How long to wait for a reply before retransmitting.
    pub attempt_timeout: Duration,
    /// Attempts per step before the link is declared lost.
    pub max_attempts: u32,
    /// Kernel step budget, µs.
    pub budget_us: u64,
    /// The range commands must be in (the kernel's α limits).
    pub command_limits: CommandLimits,
}

impl Default for HilOptions {
    fn default() -> Self {
        Self {
            transport: Transport::Pipe,
            injections: Vec::new(),
            seed: 1,
            attempt_timeout: Duration::from_millis(25),
            max_attempts: 40,
            budget_us: 1000,
            command_limits: CommandLimits::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transport_names_round_trip_and_unknown_is_typed() {
        for t in [Transport::Pipe, Transport::Tcp, Transport::Udp] {
            assert_eq!(t.name().parse::<Transport>().ok(), Some(t));
            assert_eq!(t.to_string(), t.name());
        }
        let e = "carrier-pigeon".parse::<Transport>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown transport `carrier-pigeon`: expected pipe, udp or tcp"
        );
    }
}
