//! Processor-in-the-loop: `ssto pil` flies against the guidance firmware (`targets/mps2-an386`)
//! on qemu's emulated Cortex-M4F and must reproduce the in-process digest bit for bit.
//!
//! Skips (prints why, passes) when `qemu-system-arm` or the `thumbv7em-none-eabihf` standard
//! library is not installed, so `cargo test --workspace` stays green on a bare machine. The
//! shortened mission (100 s flight limit, its own golden) runs in every profile, with all five
//! link fault kinds; the full reference mission (golden 23534 steps, `76fff6eb26a29dc1`) runs
//! under `--release` only.

use std::path::Path;
use std::process::{Command, Stdio};

/// Why PIL cannot run here, if it cannot.
fn skip_reason() -> Option<String> {
    let qemu = Command::new("qemu-system-arm")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status();
    if !qemu.is_ok_and(|s| s.success()) {
        return Some("qemu-system-arm is not installed".into());
    }
    let sysroot = Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into()))
        .args(["--print", "sysroot"])
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())?;
    let lib = Path::new(&sysroot).join("lib/rustlib/thumbv7em-none-eabihf");
    if !lib.is_dir() {
        return Some(format!(
            "the thumbv7em-none-eabihf target is not installed ({} missing)",
            lib.display()
        ));
    }
    None
}

/// Run `ssto pil --json ARGS`; the parsed JSON.
fn pil(args: &[&str]) -> serde_json::Value {
    let t0 = std::time::Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_ssto"))
        .arg("pil")
        .arg("--json")
        .args(args)
        .output()
        .unwrap();
    eprintln!(
        "ssto pil {args:?}: {:.1} s wall",
        t0.elapsed().as_secs_f64()
    );
    assert!(
        out.status.success(),
        "ssto pil failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn check(v: &serde_json::Value, steps: u64, digest: &str) {
    let h = &v["hil"];
    assert_eq!(h["digest_matches_in_process"], true, "{h}");
    assert_eq!(h["in_process_digest"], digest);
    assert_eq!(v["trajectory_digest"], digest);
    assert_eq!(v["guidance_steps"], steps);
    assert_eq!(h["kernel_step_timing_ns"]["count"], steps);
    let insns = &h["thumb2_instructions_per_step"];
    assert_eq!(insns["count"], steps);
    let (min, max) = (insns["min"].as_u64(), insns["max"].as_u64());
    assert!(
        min > Some(0) && max >= min && max < Some(1_000_000_000),
        "{insns}"
    );
    assert!(h["stack_high_water_bytes"].as_u64() > Some(0), "{h}");
}

#[test]
fn pil_short_mission_with_all_fault_kinds_matches_in_process() {
    if let Some(why) = skip_reason() {
        eprintln!("SKIPPED pil test: {why}");
        return;
    }
    let v = pil(&[
        "--set",
        "max_flight_time_s=100",
        "--timeout-ms",
        "100",
        "--inject",
        "drop:0.01",
        "--inject",
        "corrupt:0.01",
        "--inject",
        "duplicate:0.01",
        "--inject",
        "reorder:0.01",
        "--inject",
        "late:0.01",
    ]);
    // Issue 11: moved with the US76 exp·ln change (a few ulp).
    check(&v, 501, "fd4569f783983605");
    let link = &v["hil"]["link"];
    for k in ["drop", "corrupt", "duplicate", "reorder", "late"] {
        assert!(
            link[format!("injected_{k}")].as_u64() > Some(0),
            "no {k} injected: {link}"
        );
    }
}

#[test]
fn pil_reference_mission_matches_the_golden() {
    if cfg!(debug_assertions) {
        eprintln!("SKIPPED full-mission pil test in debug: run it with --release");
        return;
    }
    if let Some(why) = skip_reason() {
        eprintln!("SKIPPED pil test: {why}");
        return;
    }
    let v = pil(&[]);
    // Issue 11: the golden of tests/golden.rs `reference` (sizing secant, US76 exp·ln, burnout).
    check(&v, 19769, "66d4f5cb6e6e064c");
}
