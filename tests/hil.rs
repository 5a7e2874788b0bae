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
        // The pinned golden of tests/golden.rs.
        assert_eq!(v["trajectory_digest"], "fbea7437c2c5c18e", "{t}");
        assert_eq!(v["hil"]["digest_matches_in_process"], true, "{t}");
        let k = &v["hil"]["kernel_step_timing_ns"];
        assert_eq!(k["count"], 21384);
        assert!(k["min_ns"].as_u64().unwrap() <= k["median_ns"].as_u64().unwrap());
        assert!(k["p99_ns"].as_u64().unwrap() <= k["max_ns"].as_u64().unwrap());
    }
}

const CRASH: &str = "turboramjet_inlet_area_m2=1.0";
const CRASH_DIGEST: &str = "58604cdafadb46aa";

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
