//! `ssto hil`: the guidance kernel in a separate process behind the wire protocol gives the same
//! trajectory digest as in process, over every transport and under every injected link fault; a
//! dead node ends the run cleanly.

use std::process::Command;
use std::time::{Duration, Instant};

fn hil(args: &[&str]) -> (Option<i32>, serde_json::Value, String, Duration) {
    let t0 = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_ssto"))
        .arg("hil")
        .args(args)
        .output()
        .unwrap();
    let v = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (
        out.status.code(),
        v,
        String::from_utf8_lossy(&out.stderr).into_owned(),
        t0.elapsed(),
    )
}

#[test]
fn hil_digest_equals_in_process_over_pipe_udp_and_tcp() {
    for t in ["pipe", "udp", "tcp"] {
        let (code, v, err, _) = hil(&["--transport", t, "--json"]);
        assert_eq!(code, Some(0), "{t}: {err}");
        assert_eq!(v["status"], "orbit");
        // The pinned golden of tests/golden.rs (moved with it: issue 9 handover cruise + refit,
        // issue 12 predictor step).
        // Moved with it again: issue 11 merged (sizing secant, US76 exp·ln, burnout bracket).
        // Moved with it again: issue 13 item 7 (γ tracking, γ̇-error estimate).
        // Moved with it: issue 12 sliced coast predictor (one step more).
        // Moved with it: both merged.
        // Moved with it: issue 9 item 5 (time-tagged events, CMD frame v3; predictor taper).
        // Moved with it: issue 11, the sizing loop converges to a different s within 5e-10.
        // Moved with it: issue 13 item 7, the cruise's acceleration feedback.
        // Moved with it: both merged.
        // Moved with it: the word-wise trajectory digest and the US76 pressure table.
        // Moved with it: issue 9, the insertion into the target orbit (one step more).
        // Moved with it: issue 11, the continuous air-data scale height and the V̇-error
        // estimate's first ram/scramjet period.
        assert_eq!(v["trajectory_digest"], "9d00915dd96c7772", "{t}");
        assert_eq!(v["hil"]["digest_matches_in_process"], true, "{t}");
        let k = &v["hil"]["kernel_step_timing_ns"];
        assert_eq!(k["count"], 24380);
        assert!(k["min_ns"].as_u64().unwrap() <= k["median_ns"].as_u64().unwrap());
        assert!(k["p99_ns"].as_u64().unwrap() <= k["max_ns"].as_u64().unwrap());
    }
}

const CRASH: &str = "turboramjet_inlet_area_m2=1.0";
// moved with the `crash` golden of tests/golden.rs (issue 9 refit).
// Moved with it again: issue 11 merged (US76 exp·ln).
// Moved with it again: issue 13 item 7 (γ tracking in the ascent).
// Moved with it again: the digest carries the commands' time tag (issue 9 item 5).
// Moved with it again: the word-wise trajectory digest and the US76 pressure table.
const CRASH_DIGEST: &str = "25f694e4717e9cff";

fn fault_run(kind: &str, transport: &str) -> serde_json::Value {
    let inject = format!("{kind}:0.05");
    let (code, v, err, took) = hil(&[
        "--set",
        CRASH,
        "--transport",
        transport,
        "--inject",
        &inject,
        "--seed",
        "11",
        "--timeout-ms",
        "10",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{kind}: {err}");
    assert!(took < Duration::from_secs(60), "{kind} took {took:?}");
    assert_eq!(
        v["trajectory_digest"], CRASH_DIGEST,
        "{kind}: digest moved under faults"
    );
    assert_eq!(v["hil"]["digest_matches_in_process"], true);
    v["hil"]["link"].clone()
}

#[test]
fn hil_dropped_frames_are_recovered_by_retransmission() {
    let l = fault_run("drop", "udp");
    assert!(l["injected_drop"].as_u64().unwrap() > 0);
    assert!(l["timeouts"].as_u64().unwrap() >= l["injected_drop"].as_u64().unwrap());
    assert!(l["retransmissions"].as_u64().unwrap() > 0);
}

#[test]
fn hil_corrupted_frames_are_detected_by_the_node() {
    let l = fault_run("corrupt", "pipe");
    let n = l["injected_corrupt"].as_u64().unwrap();
    assert!(n > 0);
    assert_eq!(
        l["node_corrupt_frames"].as_u64().unwrap(),
        n,
        "every corrupted frame detected"
    );
    assert!(
        l["stale_replies"].as_u64().unwrap() > 0,
        "the node answered with its held command"
    );
}

#[test]
fn hil_duplicated_frames_are_detected_and_not_stepped_twice() {
    let l = fault_run("duplicate", "tcp");
    let n = l["injected_duplicate"].as_u64().unwrap();
    assert!(n > 0);
    assert!(l["node_stale_frames"].as_u64().unwrap() >= n);
}

#[test]
fn hil_reordered_frames_are_detected() {
    let l = fault_run("reorder", "udp");
    let n = l["injected_reorder"].as_u64().unwrap();
    assert!(n > 0);
    assert!(l["node_stale_frames"].as_u64().unwrap() >= n);
}

#[test]
fn hil_late_replies_are_detected_and_counted() {
    let l = fault_run("late", "pipe");
    let n = l["injected_late"].as_u64().unwrap();
    assert!(n > 0);
    // The plant waits past its deadline before reading an injected-late reply, so each one is
    // either counted late (it had arrived) or, if the node was slower still, ends in a timeout
    // and a retransmission. Replies can also be late without injection on a loaded machine, so
    // the counts are bounded from below, not equal (the digest check above is the exact one).
    let late = l["late_replies"].as_u64().unwrap();
    let timeouts = l["timeouts"].as_u64().unwrap();
    assert!(late > 0, "late replies detected: {l}");
    assert!(
        late + timeouts >= n,
        "every injected late reply accounted for: {l}"
    );
}

#[test]
fn hil_dead_node_ends_cleanly_with_a_message() {
    for t in ["pipe", "udp", "tcp"] {
        let (code, _, err, took) = hil(&[
            "--set",
            CRASH,
            "--transport",
            t,
            "--timeout-ms",
            "10",
            "--node-exit-after",
            "50",
        ]);
        assert_eq!(code, Some(1), "{t}");
        assert!(err.contains("guidance node"), "{t}: {err}");
        assert!(err.contains("step 50"), "{t}: {err}");
        // A stream closes with the node; a datagram socket does not, so UDP times out.
        let expected = if t == "udp" {
            "error: guidance node did not answer step 50 after 40 attempts of 10 ms"
        } else {
            "error: guidance node closed the link at step 50 (sequence 51)"
        };
        assert!(err.starts_with(expected), "{t}: {err}");
        assert!(took < Duration::from_secs(30), "{t} took {took:?}");
    }
}

#[test]
fn hil_rejects_bad_options_with_exit_2() {
    let (code, _, err, _) = hil(&["--transport", "carrier-pigeon"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("unknown transport"), "{err}");
    let (code, _, err, _) = hil(&["--inject", "gremlins:0.1"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("unknown kind"), "{err}");
}

// ------------------------------------------------------------------ node hardening (issue 10)
//
// These tests talk to `ssto node` directly, as a plant (and a stranger) would.

use guidance_core::link::{
    decode_cmd, decode_stats, decode_welcome, encode_bye, encode_hello, encode_nav, FrameScanner,
    Scan, MAX_FRAME_LEN,
};
use guidance_core::NavInput;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream, UdpSocket};
use std::process::{Child, Stdio};
use std::sync::mpsc::{channel, Receiver};

const NONCE: u64 = 0x0123_4567_89AB_CDEF;
const WAIT: Duration = Duration::from_secs(5);

fn nav(i: u32) -> NavInput {
    NavInput {
        tick: u64::from(i),
        speed_m_s: 150.0 + f64::from(i),
        gamma_rad: 0.05,
        altitude_m: 100.0 + 10.0 * f64::from(i),
        range_m: 50.0 * f64::from(i),
        mass_kg: 250_000.0,
        mach: 0.45,
        q_pa: 15_000.0,
        static_pressure_pa: 100_000.0,
        density_scale_height_m: 8_000.0,
    }
}

/// Start `ssto node` over `transport`; for a socket node, the pre-shared nonce and the port.
fn node(transport: &str) -> (Child, Option<u16>) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_ssto"));
    c.args([
        "node",
        "--transport",
        transport,
        "--scale-bits",
        "3ff0000000000000",
    ]);
    if transport != "pipe" {
        c.arg("--session-stdin");
    }
    let mut child = c
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    if transport == "pipe" {
        return (child, None);
    }
    let mut stdin = child.stdin.take().unwrap();
    writeln!(stdin, "SESSION {NONCE:016x}").unwrap();
    drop(stdin);
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let port = line.trim().strip_prefix("PORT ").unwrap().parse().unwrap();
    (child, Some(port))
}

/// Frames of a byte stream, through the resynchronizing scanner, on a channel.
fn frames_of<R: Read + Send + 'static>(mut r: R) -> Receiver<Vec<u8>> {
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        let mut sc = FrameScanner::new();
        let mut out = [0u8; MAX_FRAME_LEN];
        let mut buf = [0u8; 512];
        while let Ok(n @ 1..) = r.read(&mut buf) {
            let mut rest = &buf[..n];
            while !rest.is_empty() {
                let k = sc.push(rest);
                rest = &rest[k..];
                loop {
                    match sc.scan(&mut out) {
                        Scan::Frame(n) => {
                            if tx.send(out[..n].to_vec()).is_err() {
                                return;
                            }
                        }
                        Scan::Skipped(_) => {}
                        Scan::NeedMore => break,
                    }
                }
            }
        }
    });
    rx
}

/// The plant's (or a stranger's) end of one link to a node.
enum Link {
    Stream(Box<dyn Write>, Receiver<Vec<u8>>),
    Udp(UdpSocket, SocketAddr),
}

impl Link {
    fn pipe(child: &mut Child) -> Self {
        let w = child.stdin.take().unwrap();
        let r = child.stdout.take().unwrap();
        Link::Stream(Box::new(w), frames_of(r))
    }
    fn tcp(port: u16) -> Self {
        let s = TcpStream::connect(("127.0.0.1", port)).unwrap();
        let r = s.try_clone().unwrap();
        Link::Stream(Box::new(s), frames_of(r))
    }
    fn udp(port: u16) -> Self {
        let s = UdpSocket::bind("127.0.0.1:0").unwrap();
        s.set_read_timeout(Some(Duration::from_millis(300)))
            .unwrap();
        Link::Udp(s, SocketAddr::from(([127, 0, 0, 1], port)))
    }
    fn send(&mut self, bytes: &[u8]) {
        match self {
            Link::Stream(w, _) => {
                w.write_all(bytes).unwrap();
                w.flush().unwrap();
            }
            Link::Udp(s, a) => {
                s.send_to(bytes, *a).unwrap();
            }
        }
    }
    /// The next frame (or datagram) within `wait`.
    fn recv(&mut self, wait: Duration) -> Option<Vec<u8>> {
        match self {
            Link::Stream(_, rx) => rx.recv_timeout(wait).ok(),
            Link::Udp(s, _) => {
                s.set_read_timeout(Some(wait)).unwrap();
                let mut b = [0u8; 2048];
                s.recv_from(&mut b).ok().map(|(n, _)| b[..n].to_vec())
            }
        }
    }
    fn hello(&mut self) {
        self.send(&encode_hello(NONCE, 0));
        let w = self.recv(WAIT).expect("WELCOME");
        assert_eq!(decode_welcome(&w, NONCE), Ok(0));
    }
    /// Send NAV `seq` (after `prefix` bytes) and return the CMD answering it, as raw frame bytes.
    fn step(&mut self, seq: u32, prefix: &[u8]) -> Vec<u8> {
        let mut bytes = prefix.to_vec();
        bytes.extend_from_slice(&encode_nav(NONCE, seq, &nav(seq)));
        self.send(&bytes);
        loop {
            let f = self
                .recv(WAIT)
                .unwrap_or_else(|| panic!("no answer to seq {seq}"));
            if let Ok((s, _)) = decode_cmd(&f, NONCE) {
                if s == seq {
                    return f;
                }
            }
        }
    }
    fn bye(&mut self) -> guidance_core::link::NodeStats {
        self.send(&encode_bye(NONCE, 0));
        loop {
            let f = self.recv(WAIT).expect("STATS");
            if let Ok((_, st)) = decode_stats(&f, NONCE) {
                return st;
            }
        }
    }
}

fn plant(transport: &str, child: &mut Child, port: Option<u16>) -> Link {
    match (transport, port) {
        ("tcp", Some(p)) => Link::tcp(p),
        ("udp", Some(p)) => Link::udp(p),
        _ => Link::pipe(child),
    }
}

fn finish(mut child: Child) -> Option<i32> {
    let t0 = Instant::now();
    while t0.elapsed() < WAIT {
        if let Some(s) = child.try_wait().unwrap() {
            return s.code();
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let _ = child.kill();
    None
}

/// The CMD frames of a clean run of `n` steps over `transport` (the reference bits).
fn clean_run(transport: &str, n: u32) -> Vec<Vec<u8>> {
    let (mut child, port) = node(transport);
    let mut l = plant(transport, &mut child, port);
    l.hello();
    let cmds = (1..=n).map(|s| l.step(s, &[])).collect();
    l.bye();
    finish(child);
    cmds
}

/// Old defect: fixed-length reads never resynchronized; one stray byte on the pipe or TCP left
/// every later frame unanswered (0 of 200). Now 200 frames, the first after one stray byte and
/// the others after 0..=150 garbage bytes each, are all answered, with the clean run's bits.
#[test]
fn node_stream_framing_resynchronizes_after_stray_and_garbage_bytes() {
    for t in ["pipe", "tcp"] {
        let reference = clean_run(t, 200);
        let (mut child, port) = node(t);
        let mut l = plant(t, &mut child, port);
        l.hello();
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut garbage = 0usize;
        for seq in 1..=200u32 {
            let n = if seq == 1 {
                1
            } else {
                (state >> 58) as usize * 150 / 63
            };
            let prefix: Vec<u8> = (0..n)
                .map(|_| {
                    state = state
                        .wrapping_mul(6_364_136_223_846_793_005)
                        .wrapping_add(1);
                    (state >> 56) as u8
                })
                .collect();
            garbage += n;
            let cmd = l.step(seq, &prefix);
            assert_eq!(cmd, reference[seq as usize - 1], "{t}: seq {seq}");
        }
        let st = l.bye();
        assert_eq!(st.steps, 200, "{t}");
        assert!(
            st.corrupt_frames >= 1,
            "{t}: garbage counted ({garbage} bytes)"
        );
        assert_eq!(finish(child), Some(0), "{t}");
    }
}

/// Old defects: the first client to connect took the only `accept`; a TCP disconnect ended the
/// node with exit 0. Now a silent client and one with a wrong nonce do not stop the plant, and
/// the plant may drop its connection and resume the session on a new one.
#[test]
fn node_tcp_serves_the_session_despite_early_clients_and_reconnections() {
    let reference = clean_run("tcp", 20);
    let (child, port) = node("tcp");
    let port = port.unwrap();
    let _silent = TcpStream::connect(("127.0.0.1", port)).unwrap();
    let mut rogue = Link::tcp(port);
    rogue.send(&encode_hello(NONCE ^ 1, 0));
    assert!(rogue.recv(Duration::from_millis(300)).is_none());
    let mut l = Link::tcp(port);
    l.hello();
    for seq in 1..=10 {
        assert_eq!(l.step(seq, &[]), reference[seq as usize - 1]);
    }
    drop(l); // disconnect in the middle of the session
    std::thread::sleep(Duration::from_millis(100));
    assert!(
        finish_nowait(&child),
        "the node must wait for a reconnection"
    );
    let mut l = Link::tcp(port);
    l.hello();
    for seq in 11..=20 {
        assert_eq!(l.step(seq, &[]), reference[seq as usize - 1]);
    }
    let st = l.bye();
    assert_eq!(st.steps, 20);
    assert!(st.foreign_frames >= 1);
    assert_eq!(finish(child), Some(0));
}

/// True while the child still runs.
fn finish_nowait(child: &Child) -> bool {
    std::fs::metadata(format!("/proc/{}", child.id())).is_ok()
        && !std::fs::read_to_string(format!("/proc/{}/stat", child.id()))
            .unwrap_or_default()
            .contains(") Z")
}

/// Old defects (UDP accepted anyone): a stranger's valid NAV frame stepped the kernel (0 of the
/// next 2,000 replies matched), `seq = u32::MAX` wedged the node, a stranger's BYE stopped it,
/// a 1-byte datagram got a 112-byte reply. Now strangers are never answered and change nothing:
/// the plant's replies are bit-identical to a clean run's.
#[test]
fn node_udp_ignores_strangers_and_malformed_datagrams() {
    let reference = clean_run("udp", 60);
    let (child, port) = node("udp");
    let port = port.unwrap();
    let mut l = Link::udp(port);
    l.hello();
    let mut stranger = Link::udp(port);
    let quiet = Duration::from_millis(200);
    for seq in 1..=60u32 {
        if seq % 10 == 5 {
            // a stranger who even knows the nonce: NAV, a u32::MAX jump, BYE, HELLO, a 1-byte
            // datagram
            stranger.send(&encode_nav(NONCE, seq, &nav(seq + 1000)));
            stranger.send(&encode_nav(NONCE, u32::MAX, &nav(7)));
            stranger.send(&encode_bye(NONCE, 0));
            stranger.send(&encode_hello(NONCE, 0));
            stranger.send(&[0x53]);
            assert!(stranger.recv(quiet).is_none(), "a stranger got a reply");
            // the plant's own malformed datagrams get no reply either
            l.send(&[0x53]);
            l.send(&encode_nav(NONCE, seq, &nav(seq))[..50]);
            assert!(l.recv(quiet).is_none(), "a malformed datagram got a reply");
        }
        assert_eq!(l.step(seq, &[]), reference[seq as usize - 1], "seq {seq}");
    }
    let st = l.bye();
    assert_eq!(st.steps, 60);
    assert_eq!(st.foreign_frames, 6 * 5);
    assert_eq!(st.corrupt_frames, 6 * 2);
    assert_eq!(finish(child), Some(0));
}

/// Old defect: a NAV frame with `seq = u32::MAX` was accepted and every later frame was stale,
/// for ever. Now a jump outside the forward window is rejected as stale and the session goes on,
/// on every transport.
#[test]
fn node_sequence_jump_cannot_wedge_it() {
    for t in ["pipe", "udp", "tcp"] {
        let reference = clean_run(t, 10);
        let (mut child, port) = node(t);
        let mut l = plant(t, &mut child, port);
        l.hello();
        for seq in 1..=10u32 {
            if seq == 4 {
                l.send(&encode_nav(NONCE, u32::MAX, &nav(99)));
                // answered with the held command (seq 3), not stepped
                let held = l.recv(WAIT).unwrap();
                assert_eq!(held, reference[2], "{t}");
            }
            assert_eq!(
                l.step(seq, &[]),
                reference[seq as usize - 1],
                "{t}: seq {seq}"
            );
        }
        let st = l.bye();
        assert_eq!((st.steps, st.stale_frames), (10, 1), "{t}");
        assert_eq!(finish(child), Some(0), "{t}");
    }
}

/// Old defect: a CMD frame with a valid CRC but a NaN angle of attack reached the plant. Now the
/// plant range-checks every command; the bad ones are counted, retried and the link is lost
/// naming the step, over every transport.
#[test]
fn hil_out_of_range_commands_never_reach_the_plant() {
    for t in ["pipe", "udp", "tcp"] {
        let (code, _, err, took) = hil(&[
            "--set",
            CRASH,
            "--transport",
            t,
            "--timeout-ms",
            "5",
            "--node-bad-command-after",
            "50",
        ]);
        assert_eq!(code, Some(1), "{t}: {err}");
        assert!(
            err.starts_with(
                "error: guidance node sent an out-of-range command at step 50 (angle of attack not finite)"
            ),
            "{t}: {err}"
        );
        assert!(took < Duration::from_secs(30), "{t} took {took:?}");
    }
}
