//! The plant's side of the link: [`RemoteGuidance`], a [`GuidanceLink`] over a guidance node
//! process, in lockstep with retransmission.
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
use guidance_core::link::{decode_cmd, decode_stats, encode_bye, encode_nav, NAV_FRAME_LEN};
use guidance_core::{Command, NavInput};
use std::process::{Child, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, TryRecvError};
use std::time::{Duration, Instant};

/// The plant's side of the link: implements [`GuidanceLink`] over a node process.
pub struct RemoteGuidance {
    child: Child,
    writer: Writer,
    rx: Receiver<Vec<u8>>,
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
    /// [`HilError::Socket`] if the connection fails (the node is then killed).
    pub fn start(
        exe: &std::path::Path,
        node_args: &[String],
        options: HilOptions,
    ) -> Result<Self, HilError> {
        let mut cmd = std::process::Command::new(exe);
        cmd.arg("node")
            .arg("--transport")
            .arg(options.transport.name());
        cmd.args(node_args);
        cmd.stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        let mut child = cmd.spawn().map_err(|source| HilError::Spawn {
            exe: exe.to_path_buf(),
            source,
        })?;
        let (writer, rx) = match transport::connect(options.transport, &mut child) {
            Ok(c) => c,
            Err(e) => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(e);
            }
        };
        Ok(Self {
            child,
            writer,
            rx,
            seq: 0,
            prev_frame: None,
            injector: Injector::new(options.seed, options.injections.clone()),
            options,
            error: None,
            stats: LinkStats::default(),
            round_trips_ns: Vec::new(),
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
        let frame = encode_nav(seq, nav);
        let started = Instant::now();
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
                        match decode_cmd(&f) {
                            Ok((s, cmd)) if s == seq => {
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
        let bye = encode_bye(0);
        let mut kernel = None;
        for _ in 0..self.options.max_attempts {
            self.send_raw(&bye)?;
            let deadline = Instant::now() + self.options.attempt_timeout;
            while let Some(left) = deadline.checked_duration_since(Instant::now()) {
                match self.rx.recv_timeout(left) {
                    Ok(f) => {
                        if let Ok((_, n)) = decode_stats(&f) {
                            kernel = Some(TimingStats::from_node_stats(&n));
                            self.stats.node_corrupt_frames = n.corrupt_frames;
                            self.stats.node_stale_frames = n.stale_frames;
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
