//! Processor-in-the-loop: `ssto pil` flies against the guidance firmware (`targets/mps2-an386`)
//! on qemu's emulated Cortex-M4F and must reproduce the in-process digest bit for bit.
//!
//! Skips (prints why, passes) when `qemu-system-arm` or the `thumbv7em-none-eabihf` standard
//! library is not installed, so `cargo test --workspace` stays green on a bare machine. The
//! shortened mission (100 s flight limit, its own golden) runs in every profile, with all five
//! link fault kinds; the full reference mission (golden 24380 steps, `9d00915dd96c7772`) runs
//! under `--release` only.
//!
//! **Budget (issue 12).** Both also check the measured Thumb-2 instruction counts per step, the
//! painted stack and the flash image against regression bounds: the figures measured when the
//! bounds were set (`docs/architecture.md`, processor-in-the-loop) plus a few per cent, so a
//! change that makes the kernel slower or bigger fails here. Where the issue-12 budget is met
//! (stack ≤ 2 KB; the short mission's worst step ≤ 64,000) the bound is the budget itself. The
//! instruction bounds assume the firmware links libgcc's soft-float (`arm-none-eabi-gcc`
//! installed, as `.ci/run` does; `targets/mps2-an386/build.rs`): without it they are skipped,
//! with a message, and only the digest is checked.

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

/// True if the firmware links libgcc's soft-float (its build found `arm-none-eabi-gcc`).
fn libgcc_softfloat() -> bool {
    Command::new("arm-none-eabi-gcc")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Regression bounds of one run: (phase name, mean bound) per phase, and the bounds of all
/// steps' mean and max (Thumb-2 instructions), the stack and the flash image (bytes).
struct Bounds {
    phase_mean: &'static [(&'static str, u64)],
    mean: u64,
    max: u64,
    stack_bytes: u64,
    flash_bytes: u64,
}

fn check_budget(v: &serde_json::Value, b: &Bounds) {
    let h = &v["hil"];
    let stack = h["stack_high_water_bytes"].as_u64().unwrap();
    assert!(
        stack <= b.stack_bytes,
        "stack {stack} B > {} B",
        b.stack_bytes
    );
    match h["footprint"]["flash_bytes"].as_u64() {
        Some(f) => assert!(f <= b.flash_bytes, "flash {f} B > {} B", b.flash_bytes),
        None => eprintln!("flash not checked: llvm-size not available"),
    }
    if !libgcc_softfloat() {
        eprintln!(
            "SKIPPED instruction bounds: no arm-none-eabi-gcc (compiler_builtins soft-float)"
        );
        return;
    }
    let all = &h["thumb2_instructions_per_step"];
    let (mean, max) = (all["mean"].as_u64().unwrap(), all["max"].as_u64().unwrap());
    assert!(mean <= b.mean, "mean {mean} > {}: {all}", b.mean);
    assert!(max <= b.max, "max {max} > {}: {all}", b.max);
    let phases = h["thumb2_instructions_per_phase"].as_array().unwrap();
    assert_eq!(phases.len(), b.phase_mean.len(), "{phases:?}");
    let mut count = 0;
    for (p, (name, bound)) in phases.iter().zip(b.phase_mean) {
        assert_eq!(p["phase"], *name);
        let m = p["mean"].as_u64().unwrap();
        assert!(m <= *bound, "{name}: mean {m} > {bound}: {p}");
        assert!(p["max"].as_u64() <= Some(max) && p["p99"].as_u64() <= p["max"].as_u64());
        count += p["count"].as_u64().unwrap();
    }
    assert_eq!(
        Some(count),
        all["count"].as_u64(),
        "phases do not add up to all steps"
    );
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

/// Bounds of the full reference mission. Measured (issue 12, first): mean 37,226, worst step
/// 2,655,600 (the coast predictor run whole in one step). With the handover cruise (issue 9) and
/// the flight-path feedback (issue 13 item 7): mean 42,340, max 2,146,400. With the sliced coast
/// predictor (issue 12 item 5), before the feedback: mean 39,677, max 60,880. Both merged
/// (`ssto pil --json`, 1 min 50 s): mean 41,449, p99 53,440, max 61,160 (0 steps over 64,000);
/// phase means initial ascent 44,017, cruise 46,455, pull-up 32,962, orbit insertion 17,860,
/// coast 11,631; stack 1,356 B; flash 70,376 B. With issue 9's time-tagged events and issue
/// 13's propellant utilization (off) merged (`ssto pil --json` on main after `9fc7ce1`): mean
/// 42,147, p99 54,160, max 63,120 (0 over 64,000); phase means initial ascent 44,734, cruise
/// 47,139, pull-up 33,711, orbit insertion 18,724, coast 12,260; flash 73,816 B.
const FULL_MISSION_BOUNDS: Bounds = Bounds {
    phase_mean: &[
        ("initial ascent", 46_000),
        // the handover cruise's 2×2 (α, φ) solve (issue 9): measured 44,449 (was 39,967 with the
        // 1-D effective-Isp cruise); 46,434 with the γ̇-error estimate (issue 13)
        ("cruise", 48_500),
        // 32,825 with the γ tracking (issue 13)
        ("pull-up", 34_500),
        // the sliced predictor's stages in the last ~100 steps (was 36,649 with 13 whole-coast
        // predictions of 2.15 M each)
        ("orbit insertion", 19_000),
        // 12,260 with the time tags and the PU code merged (the per-step PU bookkeeping)
        ("coast", 12_800),
    ],
    // Budget 40,000 (issue 12): NOT met, 41,449 (the flight-path feedback's ≈ 2,000 per step on
    // top of the sliced predictor's 39,677).
    mean: 42_500,
    // Budget 64,000 (issue 12): met with the sliced predictor (measured 60,880 before the merge).
    max: 64_000,
    stack_bytes: 2048,
    // the sliced predictor's code (68,376 B) and the flight-path feedback (+2.1 kB); the time
    // tags of issue 9 item 5: 71,120 B; propellant utilization (issue 13 item 7,
    // guidance_core::pu and its five configuration-blob fields): 71,808 B on its own branch,
    // 73,912 B with both merged; issue 11 (wt-perf2, +2.0 kB for fewer instructions per step):
    // libm's sincos for the kernel's sin/cos pairs (+976 B), the table lookup's in-bracket
    // return (+416 B), the in-band shortcut of the input checks (+640 B): 75,848 B (llvm-size -A
    // of the release firmware at wt-perf2 7930167, 73,816 B at main 394a58c; qemu not run);
    // merged with issue 13's acceleration feedback, pitch floor (two blob fields) and the
    // step inlined into the serve loop on the target: 77,028 B (`ssto pil --json` at 93c0558:
    // mean 41,789, p99 52,760, max 60,920; phase means 43,376 / 47,035 / 32,567 / 18,012 /
    // 11,892; stack 1,472 B); issue 11's kernel step (bit for bit: the sin/cos α memo across
    // the solves, only the current phase's transition triggers, the table walk apart from the
    // in-bracket lookup; the host inlines the step's parts, the target keeps them functions):
    // 78,472 B (llvm-size -A at the merge of wt-kernel, 77,760 B before); the coast
    // predictor's α trig once per call, its RK4 stages in place and its cursor kept across
    // predictions (the kernel's maximum step 3,204 -> 2,880 instructions on x86-64): 79,824 B
    flash_bytes: 80_500,
};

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
    // Its own golden (moved by the issue-9 refit, not by issue 12: no coast in 100 s).
    // Moved again: issue 11 merged (US76 exp·ln, a few ulp; scale 1, no burnout in 100 s).
    // Moved again: issue 13 item 7 (γ tracking and γ̇-error estimate in the initial ascent).
    // Moved again: issue 9 item 5 (the digest carries the commands' time tag).
    // Moved again: issue 13's speed-up (the word-wise trajectory digest, US76's pressure table).
    check(&v, 501, "5ea50f96cf476600");
    // Measured (after the issue-9 merge): initial ascent mean 41,449, cruise 51,253, max 55,640;
    // stack 1,292 B; flash 65,440 B (opt-level 3).
    // Measured (issue 13 item 7, γ tracking + γ̇-error estimate: soft-float divisions each step):
    // initial ascent mean 44,000, cruise 53,650, mean 44,501, max 58,320; stack 1,324 B;
    // flash 67,512 B.
    // With issue 12's sliced predictor merged: flash 70,376 B (the same firmware as the full
    // mission's).
    check_budget(
        &v,
        &Bounds {
            // cruise: the turboramjet cruise of the refitted model, measured 51,253; 53,650 with
            // the γ̇-error estimate (issue 13)
            phase_mean: &[("initial ascent", 46_000), ("cruise", 55_000)],
            mean: 46_500,
            max: 64_000,
            stack_bytes: 2048,
            // moved (issue 13 item 7): +2.1 kB of flight-path feedback code; the sliced predictor;
            // the time tags (issue 9 item 5): 71,120 B; +1.4 kB of propellant utilization
            // (guidance_core::pu): 73,912 B with both merged; issue 11 (wt-perf2): 75,848 B
            // (the same firmware as the full mission's, above); merged with issue 13's
            // acceleration feedback and pitch floor: 77,028 B; issue 11's kernel step: 78,472 B;
            // its coast predictor: 79,824 B
            flash_bytes: 80_500,
        },
    );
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
    // The golden of tests/golden.rs (moved with it: issue 9 handover cruise + refit, issue 12
    // predictor step).
    // Moved with it again: issue 11 merged (sizing secant, US76 exp·ln, burnout bracket).
    // Moved with it again: issue 13 item 7 (γ tracking, γ̇-error estimate).
    // Moved with it: issue 12 sliced coast predictor (one step more).
    // Moved with it: both merged.
    // Moved with tests/golden.rs: issue 9 item 5 (time-tagged events, predictor taper).
    // Moved with tests/golden.rs: issue 11, the sizing loop converges to a different s within
    // 5e-10 (the in-process digest; not yet re-run on qemu when it was moved).
    // Moved with tests/golden.rs: issue 13 item 7 (the cruise's acceleration feedback).
    // Moved with tests/golden.rs: both merged.
    // Moved with tests/golden.rs: the word-wise trajectory digest and the US76 pressure table.
    // Moved with tests/golden.rs: issue 11, the continuous air-data scale height and the
    // V̇-error estimate's first ram/scramjet period.
    check(&v, 24380, "9d00915dd96c7772");
    check_budget(&v, &FULL_MISSION_BOUNDS);
}
