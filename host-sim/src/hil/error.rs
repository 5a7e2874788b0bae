//! Typed errors of the HIL harness: bad command-line options ([`OptionError`]) and everything that
//! can end a run or a node ([`HilError`]), each with its context (transport, step, sequence
//! number, attempts, the node's exit status, the I/O error as its source).
//!
//! The messages are the ones the harness has always printed (the integration tests of `ssto hil`
//! look for "guidance node", "step 50", "unknown transport", "unknown kind").

use super::Transport;
use guidance_core::table::TableError;
use guidance_core::ConfigError;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitStatus;

/// How the guidance node process had ended when a link was found lost, if it had: formats as
/// ` (node exited: <status>)`, or as nothing while the node still runs (or its status is unknown).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NodeExit(pub Option<ExitStatus>);

impl std::fmt::Display for NodeExit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some(s) => write!(f, " (node exited: {s})"),
            None => Ok(()),
        }
    }
}

/// A bad `ssto hil` / `ssto node` option (the CLI exits with code 2).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptionError {
    /// `--transport` names no transport.
    #[error("unknown transport `{found}`: expected pipe, udp or tcp")]
    UnknownTransport {
        /// The argument given.
        found: String,
    },
    /// `--inject` without a `:`.
    #[error("--inject {spec}: expected KIND:RATE, e.g. drop:0.01")]
    InjectSyntax {
        /// The argument given.
        spec: String,
    },
    /// `--inject` names no fault kind.
    #[error(
        "--inject {spec}: unknown kind `{kind}`: expected drop, corrupt, duplicate, reorder or late"
    )]
    UnknownFaultKind {
        /// The argument given.
        spec: String,
        /// Its kind part.
        kind: String,
    },
    /// `--inject` rate is not a number.
    #[error("--inject {spec}: rate `{rate}` is not a number")]
    RateNotANumber {
        /// The argument given.
        spec: String,
        /// Its rate part.
        rate: String,
    },
    /// `--inject` rate outside [0, 1].
    #[error("--inject {spec}: rate must be in [0, 1]")]
    RateOutOfRange {
        /// The argument given.
        spec: String,
        /// The rate parsed, probability per frame.
        rate: f64,
    },
    /// `--timeout-ms 0`.
    #[error("--timeout-ms must be at least 1")]
    ZeroTimeout,
}

/// Why a HIL run (plant side) or a guidance node failed.
#[derive(Debug, thiserror::Error)]
pub enum HilError {
    /// The node process could not be started.
    #[error("cannot start guidance node {}: {source}", exe.display())]
    Spawn {
        /// The executable.
        exe: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The node process was started without a piped stdin or stdout.
    #[error("guidance node has no {stream}")]
    NoStdio {
        /// `"stdin"` or `"stdout"`.
        stream: &'static str,
    },
    /// Reading the node's `PORT <n>` line failed.
    #[error("guidance node did not report its port: {source}")]
    PortRead {
        /// Socket transport in use.
        transport: Transport,
        /// Why.
        source: std::io::Error,
    },
    /// The node's first line was not `PORT <n>`.
    #[error("guidance node printed `{line}`, expected `PORT <n>`")]
    PortLine {
        /// Socket transport in use.
        transport: Transport,
        /// The line printed (trimmed).
        line: String,
    },
    /// The TCP connection to the node failed.
    #[error("cannot connect to {addr}: {source}")]
    Connect {
        /// The node's address.
        addr: SocketAddr,
        /// Why.
        source: std::io::Error,
    },
    /// A socket operation (bind, clone, address, accept, send) failed.
    #[error("{what} ({transport}): {source}")]
    Socket {
        /// Transport in use.
        transport: Transport,
        /// What was being done.
        what: &'static str,
        /// Why.
        source: std::io::Error,
    },
    /// The plant could not write a frame to the node.
    #[error("cannot write to the guidance node: {source}")]
    Write {
        /// Transport in use.
        transport: Transport,
        /// Why.
        source: std::io::Error,
    },
    /// The node's output closed in the middle of a step (the node died).
    #[error("guidance node closed the link at step {step} (sequence {seq}){exit}")]
    Closed {
        /// Transport in use.
        transport: Transport,
        /// Guidance step (0-based) being exchanged.
        step: u32,
        /// Its NAV sequence number (`step + 1`).
        seq: u32,
        /// The node's exit status, if it had exited.
        exit: NodeExit,
    },
    /// No matching reply after every attempt of a step.
    #[error(
        "guidance node did not answer step {step} after {attempts} attempts of {timeout_ms} ms{exit}"
    )]
    NoAnswer {
        /// Transport in use.
        transport: Transport,
        /// Guidance step (0-based) being exchanged.
        step: u32,
        /// Its NAV sequence number (`step + 1`).
        seq: u32,
        /// Attempts made, count.
        attempts: u32,
        /// Timeout of each attempt, ms.
        timeout_ms: u128,
        /// The node's exit status, if it had exited.
        exit: NodeExit,
    },
    /// The node's output closed before its STATS frame arrived.
    #[error("guidance node closed the link before reporting its timing{exit}")]
    ClosedBeforeStats {
        /// Transport in use.
        transport: Transport,
        /// The node's exit status, if it had exited.
        exit: NodeExit,
    },
    /// No STATS frame after every BYE attempt.
    #[error("guidance node did not report its timing{exit}")]
    NoStats {
        /// Transport in use.
        transport: Transport,
        /// BYE frames sent, count.
        attempts: u32,
        /// The node's exit status, if it had exited.
        exit: NodeExit,
    },
    /// The flight loop reported a lost link the remote side has no typed reason for (total
    /// fallback; not expected).
    #[error("{message}")]
    LinkLost {
        /// The flight loop's message.
        message: String,
    },
    /// The node could not load the reference tables.
    #[error("{error}")]
    Tables {
        /// Why.
        error: TableError,
    },
    /// The node could not configure its kernel.
    #[error("{error}")]
    Kernel {
        /// Why.
        error: ConfigError,
    },
    /// The UDP node got no frame from the plant (its read timeout elapsed, or the socket failed).
    #[error("guidance node: no frame from the plant: {source}")]
    NoFrame {
        /// Transport in use.
        transport: Transport,
        /// Why.
        source: std::io::Error,
    },
    /// The node's pipe from the plant closed before a BYE, or every TCP reader ended.
    #[error("guidance node: the plant closed the link without a BYE ({transport})")]
    PlantGone {
        /// Transport in use.
        transport: Transport,
    },
    /// The node's stdin did not carry the `SESSION <16 hex digits>` line (`--session-stdin`).
    #[error("expected `SESSION <16 hex digits>` (non-zero) on stdin, got `{line}`")]
    SessionLine {
        /// The line read (trimmed).
        line: String,
    },
    /// The node did not answer the plant's HELLO with a WELCOME of the session.
    #[error("guidance node did not open the session after {attempts} attempts{exit}")]
    NoWelcome {
        /// Transport in use.
        transport: Transport,
        /// HELLO frames sent, count.
        attempts: u32,
        /// The node's exit status, if it had exited.
        exit: NodeExit,
    },
    /// Every answer to a step was a CMD frame with a valid CRC whose command is out of range
    /// (non-finite or out-of-limit α, a throttle outside [0, 1]); the plant never used it.
    #[error(
        "guidance node sent an out-of-range command at step {step} ({what}) on all {attempts} attempts"
    )]
    BadCommand {
        /// Transport in use.
        transport: Transport,
        /// Guidance step (0-based) being exchanged.
        step: u32,
        /// Its NAV sequence number (`step + 1`).
        seq: u32,
        /// Attempts made, count.
        attempts: u32,
        /// Which check failed.
        what: super::remote::CommandFault,
    },
    /// The node could not announce its port or write a reply.
    #[error("{what} ({transport}): {source}")]
    NodeIo {
        /// Transport in use.
        transport: Transport,
        /// What was being done.
        what: &'static str,
        /// Why.
        source: std::io::Error,
    },
    /// `ssto hil` could not find its own executable to start the node.
    #[error("cannot find the ssto executable: {source}")]
    CurrentExe {
        /// Why.
        source: std::io::Error,
    },
    /// The HIL report could not be serialised.
    #[error("cannot serialise the HIL report: {source}")]
    Json {
        /// Why.
        #[from]
        source: serde_json::Error,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn link_loss_messages_are_the_documented_ones() {
        let e = HilError::Closed {
            transport: Transport::Pipe,
            step: 50,
            seq: 51,
            exit: NodeExit(None),
        };
        assert_eq!(
            e.to_string(),
            "guidance node closed the link at step 50 (sequence 51)"
        );
        let e = HilError::NoAnswer {
            transport: Transport::Udp,
            step: 50,
            seq: 51,
            attempts: 40,
            timeout_ms: 10,
            exit: NodeExit(None),
        };
        assert_eq!(
            e.to_string(),
            "guidance node did not answer step 50 after 40 attempts of 10 ms"
        );
        assert_eq!(
            OptionError::ZeroTimeout.to_string(),
            "--timeout-ms must be at least 1"
        );
    }
}
