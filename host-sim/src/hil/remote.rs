//! The plant's side of the link: [`RemoteGuidance`], a [`GuidanceLink`] over a guidance node
//! process, in lockstep with retransmission.
//!
//! **Session.** At start the plant draws a random non-zero nonce, gives it to a socket node
//! privately on its stdin, and sends HELLO frames (same retry policy as a step) until the node's
//! WELCOME of that nonce arrives ([`HilError::NoWelcome`] otherwise). Every later frame carries the
//! nonce; replies of another session, or from another UDP address, are ignored.
//!
//! **Commands are range-checked** ([`CommandLimits::check`]) before the plant uses them, as NAV
//! frames are by the kernel: a finite α within the kernel's α limits, finite throttles in [0, 1]
//! (the phase code is checked by the decoder). A CMD frame with a valid CRC that fails the check
//! is a link fault: counted (`bad_commands`) and ignored like a corrupt reply, so the step waits
//! and retransmits; if every attempt of the step ends without a valid command the link is lost
//! ([`HilError::BadCommand`] when the last reply was out of range). The plant never holds or
//! applies an out-of-range command.
//!
//! Step n sends the NAV frame with sequence number n + 1 (through the fault injector) and waits up
//! to the attempt timeout for the CMD frame with the same number. Replies that fail
//! [`decode_cmd`] are counted as bad, replies with another sequence number as stale (held
//! commands answering rejected or repeated frames); both are ignored. After a timeout the frame is
//! sent again, up to `max_attempts` times, then the link is lost ([`HilError::NoAnswer`]); if the
//! node's output closes, the link is lost at once ([`HilError::Closed`]). At the end of the run a
//! BYE frame asks the node for its STATS frame, with the same retry policy.

use super::error::{HilError, NodeExit};
use super::inject::Injector;
use super::timing::TimingStats;
use super::transport::{self, Writer};
use super::{HilOptions, LinkStats};
use crate::mission::flight::{GuidanceLink, LinkLost};
use guidance_core::link::{
    decode_cmd, decode_stats, decode_welcome, encode_bye, encode_hello, encode_nav, NAV_FRAME_LEN,
};
use guidance_core::{Command, LawParameters, NavInput};
use std::io::Write as _;
use std::process::{Child, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, TryRecvError};
use std::time::{Duration, Instant};

/// The range a command from the node must be in before the plant uses it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandLimits {
    /// Lowest angle of attack, rad (the kernel's `alpha_min_rad`).
    pub alpha_min_rad: f64,
    /// Highest angle of attack, rad (the kernel's `alpha_max_rad`).
    pub alpha_max_rad: f64,
}

impl Default for CommandLimits {
    /// The kernel's default α limits (−5°, 15°).
    fn default() -> Self {
        Self {
            alpha_min_rad: LawParameters::REFERENCE.alpha_min_rad,
            alpha_max_rad: LawParameters::REFERENCE.alpha_max_rad,
        }
    }
}

/// Which range check a command failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandFault {
    /// α is NaN or infinite.
    AlphaNotFinite,
    /// α is outside the kernel's limits.
    AlphaOutOfLimits,
    /// The turboramjet throttle is not a finite number in [0, 1].
    TurboramjetThrottle,
    /// The ram/scramjet throttle is not a finite number in [0, 1].
    RamscramjetThrottle,
    /// The time tag is not a finite number of guidance periods in [0, 1].
    TimeTag,
}

impl std::fmt::Display for CommandFault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            CommandFault::AlphaNotFinite => "angle of attack not finite",
            CommandFault::AlphaOutOfLimits => "angle of attack outside the kernel's limits",
            CommandFault::TurboramjetThrottle => "turboramjet throttle outside [0, 1]",
            CommandFault::RamscramjetThrottle => "ram/scramjet throttle outside [0, 1]",
            CommandFault::TimeTag => "time tag outside [0, 1] guidance periods",
        })
    }
}

impl CommandLimits {
    /// Check `cmd`: finite α within `[alpha_min_rad, alpha_max_rad]`, throttles and the time tag
    /// in [0, 1] (NaN fails every comparison, so it is out of range).
    ///
    /// # Errors
    ///
    /// The first [`CommandFault`] found.
    pub fn check(&self, cmd: &Command) -> Result<(), CommandFault> {
        let unit = |x: f64| (0.0..=1.0).contains(&x);
        if !cmd.alpha_rad.is_finite() {
            Err(CommandFault::AlphaNotFinite)
        } else if !(self.alpha_min_rad..=self.alpha_max_rad).contains(&cmd.alpha_rad) {
            Err(CommandFault::AlphaOutOfLimits)
        } else if !unit(cmd.turboramjet_throttle) {
            Err(CommandFault::TurboramjetThrottle)
        } else if !unit(cmd.ramscramjet_throttle) {
            Err(CommandFault::RamscramjetThrottle)
        } else if !unit(cmd.time_tag_periods) {
            Err(CommandFault::TimeTag)
        } else {
            Ok(())
        }
    }
}

/// A random, non-zero session nonce (std's randomly keyed hasher over the time and the pid).
fn fresh_nonce() -> u64 {
    use std::hash::{BuildHasher, Hasher};
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    h.write_u128(now);
    h.write_u32(std::process::id());
    h.finish().max(1)
}

/// The plant's side of the link: implements [`GuidanceLink`] over a node process.
pub struct RemoteGuidance {
    child: Child,
    writer: Writer,
    rx: Receiver<Vec<u8>>,
    session: u64,
    seq: u32,
    prev_frame: Option<[u8; NAV_FRAME_LEN]>,
    injector: Injector,
    options: HilOptions,
    error: Option<HilError>,
    /// Link counters.
    pub stats: LinkStats,
    /// Round-trip time of each accepted step, ns.
    pub round_trips_ns: Vec<u64>,
}

impl RemoteGuidance {
    /// Start a guidance node (`exe node --transport … <node_args>`) and connect to it.
    ///
    /// # Errors
    ///
    /// [`HilError::Spawn`] if the node cannot be started; [`HilError::NoStdio`],
    /// [`HilError::PortRead`], [`HilError::PortLine`], [`HilError::Connect`] or
    /// [`HilError::Socket`] if the connection fails, [`HilError::NoWelcome`] if the session does
    /// not open (the node is then killed).
    pub fn start(
        exe: &std::path::Path,
        node_args: &[String],
        options: HilOptions,
    ) -> Result<Self, HilError> {
        let mut cmd = std::process::Command::new(exe);
        cmd.arg("node")
            .arg("--transport")
            .arg(options.transport.name());
        if options.transport != super::Transport::Pipe {
            cmd.arg("--session-stdin");
        }
        cmd.args(node_args);
        cmd.stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        let child = cmd.spawn().map_err(|source| HilError::Spawn {
            exe: exe.to_path_buf(),
            source,
        })?;
        Self::attach(child, options, None)
    }

    /// Start the processor-in-the-loop node: `qemu` (`qemu-system-arm`) emulating the
    /// MPS2-AN386 with the firmware `elf` (`targets/mps2-an386`), its UART0 on qemu's stdio,
    /// which the plant drives exactly like the pipe transport; `config_blob`
    /// ([`guidance_core::link::encode_config`]) is written first, so the firmware builds the
    /// kernel the in-process run uses. `options.transport` is forced to `pipe` (the framing and
    /// recovery are the pipe's).
    ///
    /// # Errors
    ///
    /// As [`RemoteGuidance::start`]; [`HilError::Write`] if the blob cannot be written.
    pub fn start_qemu(
        qemu: &std::path::Path,
        elf: &std::path::Path,
        config_blob: &[u8],
        mut options: HilOptions,
    ) -> Result<Self, HilError> {
        options.transport = super::Transport::Pipe;
        let mut cmd = std::process::Command::new(qemu);
        cmd.args(["-machine", "mps2-an386", "-cpu", "cortex-m4"])
            .args(["-display", "none", "-monitor", "none", "-serial", "stdio"])
            .args(["-semihosting-config", "enable=on,target=native"])
            // 1 ns of virtual time per instruction: the firmware's SysTick meter counts instructions.
            .args(["-icount", "shift=0"])
            .arg("-kernel")
            .arg(elf);
        cmd.stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        let child = cmd.spawn().map_err(|source| HilError::Spawn {
            exe: qemu.to_path_buf(),
            source,
        })?;
        Self::attach(child, options, Some(config_blob))
    }

    /// Connect to a freshly started node `child` (after writing `preamble`, if any, on its
    /// stdin) and open the session; the node is killed on failure.
    fn attach(
        mut child: Child,
        options: HilOptions,
        preamble: Option<&[u8]>,
    ) -> Result<Self, HilError> {
        if let (Some(p), Some(stdin)) = (preamble, child.stdin.as_mut()) {
            if let Err(source) = stdin.write_all(p).and_then(|_| stdin.flush()) {
                let _ = child.kill();
                let _ = child.wait();
                return Err(HilError::Write {
                    transport: options.transport,
                    source,
                });
            }
        }
        let session = fresh_nonce();
        let (writer, rx) = match transport::connect(options.transport, &mut child, session) {
            Ok(c) => c,
            Err(e) => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(e);
            }
        };
        let mut remote = Self {
            child,
            writer,
            rx,
            session,
            seq: 0,
            prev_frame: None,
            injector: Injector::new(options.seed, options.injections.clone()),
            options,
            error: None,
            stats: LinkStats::default(),
            round_trips_ns: Vec::new(),
        };
        match remote.open_session() {
            Ok(()) => Ok(remote),
            Err(e) => {
                remote.kill();
                Err(e)
            }
        }
    }

    /// Send HELLO until the node's WELCOME of this session arrives.
    fn open_session(&mut self) -> Result<(), HilError> {
        let hello = encode_hello(self.session, 0);
        for _ in 0..self.options.max_attempts {
            self.send_raw(&hello)?;
            let deadline = Instant::now() + self.options.attempt_timeout;
            while let Some(left) = deadline.checked_duration_since(Instant::now()) {
                match self.rx.recv_timeout(left) {
                    Ok(f) => {
                        self.stats.frames_received += 1;
                        if decode_welcome(&f, self.session).is_ok() {
                            return Ok(());
                        }
                        self.stats.bad_replies += 1;
                    }
                    Err(RecvTimeoutError::Timeout) => break,
                    Err(RecvTimeoutError::Disconnected) => {
                        return Err(HilError::NoWelcome {
                            transport: self.options.transport,
                            attempts: self.options.max_attempts,
                            exit: self.exit(),
                        })
                    }
                }
            }
            self.stats.timeouts += 1;
        }
        Err(HilError::NoWelcome {
            transport: self.options.transport,
            attempts: self.options.max_attempts,
            exit: self.exit(),
        })
    }

    /// The typed reason the link was lost, once [`GuidanceLink::step`] has failed (the trait
    /// carries only its message); taking it clears it.
    pub fn take_error(&mut self) -> Option<HilError> {
        self.error.take()
    }

    fn send_raw(&mut self, frame: &[u8]) -> Result<(), HilError> {
        self.stats.frames_sent += 1;
        let transport = self.options.transport;
        self.writer
            .send(frame)
            .map_err(|source| HilError::Write { transport, source })
    }

    /// Send one NAV frame through the fault injector; returns true if the reply is to be read late.
    fn send_nav(&mut self, frame: [u8; NAV_FRAME_LEN]) -> Result<bool, HilError> {
        let plan = self.injector.plan(self.prev_frame.is_some());
        if plan.reorder {
            self.stats.injected_reorder += 1;
            if let Some(p) = self.prev_frame {
                self.send_raw(&p)?;
            }
        }
        if plan.drop {
            self.stats.injected_drop += 1;
        } else {
            if plan.corrupt_bit.is_some() {
                self.stats.injected_corrupt += 1;
            }
            self.send_raw(&plan.corrupted(frame))?;
            if plan.duplicate {
                self.stats.injected_duplicate += 1;
                self.send_raw(&frame)?;
            }
        }
        if plan.late {
            self.stats.injected_late += 1;
        }
        Ok(plan.late)
    }

    /// The node's exit status, if it has exited.
    fn exit(&mut self) -> NodeExit {
        NodeExit(self.child.try_wait().ok().flatten())
    }

    /// One lockstep exchange: the command answering `nav`, or why the link is lost.
    ///
    /// # Errors
    ///
    /// [`HilError::Write`], [`HilError::Closed`] or [`HilError::NoAnswer`].
    pub fn exchange(&mut self, nav: &NavInput) -> Result<Command, HilError> {
        self.seq = self.seq.wrapping_add(1);
        let seq = self.seq;
        let step = seq.wrapping_sub(1);
        let transport = self.options.transport;
        let frame = encode_nav(self.session, seq, nav);
        let started = Instant::now();
        let mut last_fault = None;
        for attempt in 0..self.options.max_attempts {
            if attempt > 0 {
                self.stats.retransmissions += 1;
            }
            let late = self.send_nav(frame)?;
            let deadline = Instant::now() + self.options.attempt_timeout;
            if late {
                std::thread::sleep(self.options.attempt_timeout + Duration::from_millis(1));
            }
            loop {
                let left = deadline
                    .checked_duration_since(Instant::now())
                    .unwrap_or(Duration::ZERO);
                let got = if left.is_zero() {
                    self.rx.try_recv().map_err(|e| match e {
                        TryRecvError::Empty => RecvTimeoutError::Timeout,
                        TryRecvError::Disconnected => RecvTimeoutError::Disconnected,
                    })
                } else {
                    self.rx.recv_timeout(left)
                };
                match got {
                    Ok(f) => {
                        self.stats.frames_received += 1;
                        match decode_cmd(&f, self.session) {
                            Ok((s, cmd)) if s == seq => {
                                if let Err(fault) = self.options.command_limits.check(&cmd) {
                                    self.stats.bad_commands += 1;
                                    last_fault = Some(fault);
                                    continue;
                                }
                                if Instant::now() > deadline {
                                    self.stats.late_replies += 1;
                                }
                                self.prev_frame = Some(frame);
                                self.round_trips_ns
                                    .push(started.elapsed().as_nanos() as u64);
                                return Ok(cmd);
                            }
                            Ok(_) => self.stats.stale_replies += 1,
                            Err(_) => self.stats.bad_replies += 1,
                        }
                    }
                    Err(RecvTimeoutError::Timeout) => {
                        self.stats.timeouts += 1;
                        break;
                    }
                    Err(RecvTimeoutError::Disconnected) => {
                        return Err(HilError::Closed {
                            transport,
                            step,
                            seq,
                            exit: self.exit(),
                        })
                    }
                }
            }
        }
        if let Some(what) = last_fault {
            return Err(HilError::BadCommand {
                transport,
                step,
                seq,
                attempts: self.options.max_attempts,
                what,
            });
        }
        Err(HilError::NoAnswer {
            transport,
            step,
            seq,
            attempts: self.options.max_attempts,
            timeout_ms: self.options.attempt_timeout.as_millis(),
            exit: self.exit(),
        })
    }

    /// End the run: ask the node for its timing and counters, wait for it to exit. Returns the
    /// link counters (with the node's), the node's kernel step timing and the plant's round trips.
    ///
    /// # Errors
    ///
    /// [`HilError::Write`], [`HilError::ClosedBeforeStats`] or [`HilError::NoStats`].
    pub fn finish(mut self) -> Result<(LinkStats, TimingStats, TimingStats), HilError> {
        let transport = self.options.transport;
        let budget_ns = self.options.budget_us * 1000;
        let bye = encode_bye(self.session, 0);
        let mut kernel = None;
        for _ in 0..self.options.max_attempts {
            self.send_raw(&bye)?;
            let deadline = Instant::now() + self.options.attempt_timeout;
            while let Some(left) = deadline.checked_duration_since(Instant::now()) {
                match self.rx.recv_timeout(left) {
                    Ok(f) => {
                        // Per-phase STATS frames (sequence number = phase code, 1..=5) may
                        // precede the total (sequence number 0): guidance_core::link docs.
                        let stats = decode_stats(&f, self.session);
                        if let Ok((seq @ 1..=5, n)) = stats {
                            if let Some(p) =
                                self.stats.node_phase_timing.get_mut((seq - 1) as usize)
                            {
                                *p = TimingStats::from_node_stats(&n);
                            }
                        } else if let Ok((_, n)) = stats {
                            kernel = Some(TimingStats::from_node_stats(&n));
                            self.stats.node_corrupt_frames = n.corrupt_frames;
                            self.stats.node_stale_frames = n.stale_frames;
                            self.stats.node_foreign_frames = n.foreign_frames;
                            self.stats.node_stack_high_water_bytes = n.stack_high_water_bytes;
                            break;
                        }
                    }
                    Err(RecvTimeoutError::Timeout) => break,
                    Err(RecvTimeoutError::Disconnected) => {
                        return Err(HilError::ClosedBeforeStats {
                            transport,
                            exit: self.exit(),
                        })
                    }
                }
            }
            if kernel.is_some() {
                break;
            }
        }
        let Some(kernel) = kernel else {
            return Err(HilError::NoStats {
                transport,
                attempts: self.options.max_attempts,
                exit: self.exit(),
            });
        };
        let _ = self.child.wait();
        let rtt = TimingStats::from_samples(&self.round_trips_ns, budget_ns);
        Ok((self.stats, kernel, rtt))
    }

    /// Kill the node (on a failed run).
    pub fn kill(mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl GuidanceLink for RemoteGuidance {
    /// [`RemoteGuidance::exchange`]; on failure the typed error is kept for
    /// [`RemoteGuidance::take_error`] and its message returned as a [`LinkLost`].
    fn step(&mut self, nav: &NavInput) -> Result<Command, LinkLost> {
        self.exchange(nav).map_err(|e| {
            let message = e.to_string();
            self.error = Some(e);
            LinkLost { message }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use guidance_core::{Faults, Phase, Telemetry};

    fn cmd(alpha_rad: f64, turbo: f64, ram: f64) -> Command {
        Command {
            tick: 1,
            phase: Phase::Cruise,
            alpha_rad,
            turboramjet_throttle: turbo,
            ramscramjet_throttle: ram,
            rocket_on: false,
            time_tag_periods: 0.0,
            faults: Faults::from_bits(0),
            telemetry: Telemetry {
                gamma_dot_cmd_rad_s: 0.0,
                v_dot_cmd_m_s2: 0.0,
                q_dot_cmd_pa_s: 0.0,
                ab_thrust_est_n: 0.0,
                rocket_thrust_est_n: 0.0,
                apogee_altitude_m: 0.0,
                pitch_rad: 0.0,
                solve_iterations: 0,
                solve_status: 0,
            },
        }
    }

    #[test]
    fn commands_are_range_checked() {
        let l = CommandLimits::default();
        assert_eq!(l.check(&cmd(0.05, 1.0, 0.0)), Ok(()));
        assert_eq!(l.check(&cmd(l.alpha_min_rad, 0.0, 1.0)), Ok(()));
        assert_eq!(l.check(&cmd(l.alpha_max_rad, 0.5, 0.5)), Ok(()));
        let e = |c| l.check(&c).err();
        assert_eq!(
            e(cmd(f64::NAN, 0.5, 0.5)),
            Some(CommandFault::AlphaNotFinite)
        );
        assert_eq!(
            e(cmd(f64::INFINITY, 0.5, 0.5)),
            Some(CommandFault::AlphaNotFinite)
        );
        assert_eq!(e(cmd(0.3, 0.5, 0.5)), Some(CommandFault::AlphaOutOfLimits));
        assert_eq!(e(cmd(-0.1, 0.5, 0.5)), Some(CommandFault::AlphaOutOfLimits));
        for bad in [f64::NAN, -1e-12, 1.000_000_1, f64::INFINITY] {
            assert_eq!(
                e(cmd(0.0, bad, 0.5)),
                Some(CommandFault::TurboramjetThrottle)
            );
            assert_eq!(
                e(cmd(0.0, 0.5, bad)),
                Some(CommandFault::RamscramjetThrottle)
            );
        }
    }

    #[test]
    fn nonces_are_non_zero_and_differ() {
        let a = fresh_nonce();
        let b = fresh_nonce();
        assert!(a != 0 && b != 0 && a != b);
    }
}
