//! Monte Carlo campaigns (issue 13): shards merged equal the unsharded run, 1 thread equals 2,
//! one sample re-flown alone equals its line in the campaign, a zero-dispersion campaign flies the
//! nominal trajectory, the kernel keeps its nominal configuration under dispersions, and a
//! malformed dispersions file exits 2 naming the key and writes nothing.
//!
//! The debug tests fly a shortened mission (`max_flight_time_s=100`: 500 guidance steps per
//! sample, no sizing loop to speak of); the full reference mission runs in release
//! (`.ci/run`: `cargo test --release --test montecarlo`).

use host_sim::mission::config::{Mission, REFERENCE_MISSION_TOML};
use host_sim::mission::evaluate::evaluate;
use host_sim::mission::flight::kernel_for;
use host_sim::montecarlo::dispersions::{Dispersions, DEFAULT_DISPERSIONS_TOML};
use host_sim::montecarlo::Campaign;
use std::path::{Path, PathBuf};
use std::process::Command;

const SHORT: &str = "max_flight_time_s=100";

fn ssto() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ssto"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ssto_mc_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(args: &[&str]) -> std::process::Output {
    let out = ssto().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "ssto {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap()
}

/// The dispersions text with every width and mean set to zero and without the `[policy]`
/// section (the campaign then flies the mission as given: its nominal is the mission's golden).
fn zero_dispersions_text() -> String {
    zero_widths(DEFAULT_DISPERSIONS_TOML.split("[policy]").next().unwrap())
}

/// The embedded dispersions with every width and mean set to zero, `[policy]` kept.
fn zero_dispersions_with_policy_text() -> String {
    zero_widths(DEFAULT_DISPERSIONS_TOML)
}

fn zero_widths(text: &str) -> String {
    let mut s = String::new();
    for line in text.lines() {
        let key = line.split('=').next().unwrap_or("").trim();
        if [
            "three_sigma",
            "three_sigma_top",
            "bias_three_sigma",
            "noise_three_sigma",
            "mean",
        ]
        .contains(&key)
        {
            s.push_str(&format!("{key} = 0.0\n"));
        } else {
            s.push_str(line);
            s.push('\n');
        }
    }
    s
}

fn mission(sets: &[&str]) -> Mission {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Mission::from_toml_str(REFERENCE_MISSION_TOML, "reference", &sets).unwrap()
}

#[test]
fn shards_merged_equal_the_unsharded_run_and_1_thread_equals_2() {
    let n = "8";
    let base = ["montecarlo", "--set", SHORT, "--samples", n, "--seed", "7"];
    let one = scratch("t1");
    let two = scratch("t2");
    let mut a: Vec<&str> = base.to_vec();
    let one_s = one.to_str().unwrap();
    a.extend(["--threads", "1", "--out", one_s]);
    run(&a);
    let mut b: Vec<&str> = base.to_vec();
    let two_s = two.to_str().unwrap();
    b.extend(["--threads", "2", "--out", two_s, "--json"]);
    let json_out = run(&b);
    // Four shard processes at once, then the merge.
    let shard_dirs: Vec<PathBuf> = (0..4).map(|k| scratch(&format!("shard{k}"))).collect();
    let children: Vec<_> = shard_dirs
        .iter()
        .enumerate()
        .map(|(k, d)| {
            let mut c = ssto();
            c.args(base)
                .args(["--shard", &format!("{k}/4"), "--threads", "1", "--out"])
                .arg(d)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null());
            c.spawn().unwrap()
        })
        .collect();
    for mut c in children {
        assert!(c.wait().unwrap().success());
    }
    let merged = scratch("merged");
    let mut m = ssto();
    m.args(["montecarlo", "merge"])
        .args(&shard_dirs)
        .arg("--out")
        .arg(&merged);
    let out = m.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let stats = read(&one, "statistics.json");
    assert_eq!(stats, read(&two, "statistics.json"), "1 vs 2 threads");
    assert_eq!(stats, read(&merged, "statistics.json"), "merged shards");
    assert_eq!(read(&one, "samples.jsonl"), read(&merged, "samples.jsonl"));
    let v: serde_json::Value = serde_json::from_str(&stats).unwrap();
    assert_eq!(v["samples"], 8);
    let printed: serde_json::Value = serde_json::from_slice(&json_out.stdout).unwrap();
    assert_eq!(printed["digest"], v["digest"]);
    // Each shard holds only its own samples (i mod 4 = k).
    for (k, d) in shard_dirs.iter().enumerate() {
        for line in read(d, "samples.jsonl").lines() {
            let l: serde_json::Value = serde_json::from_str(line).unwrap();
            assert_eq!(l["index"].as_u64().unwrap() % 4, k as u64);
        }
    }
    // The samples really differ (the dispersions are drawn per sample).
    let digests: Vec<String> = read(&one, "samples.jsonl")
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["digest"].to_string())
        .collect();
    assert!(digests.windows(2).all(|w| w[0] != w[1]), "{digests:?}");

    // One sample re-flown alone gives its campaign line, with its trajectory.
    let single = scratch("single");
    let mut s: Vec<&str> = base.to_vec();
    let single_s = single.to_str().unwrap();
    s.extend(["--sample", "5", "--out", single_s]);
    run(&s);
    let line5 = read(&one, "samples.jsonl")
        .lines()
        .nth(5)
        .unwrap()
        .to_string();
    assert_eq!(read(&single, "sample.json").trim_end(), line5);
    let csv = read(&single, "trajectory.csv");
    assert!(csv.starts_with("t_s,phase,h_m"));
    let steps = serde_json::from_str::<serde_json::Value>(&line5).unwrap()["guidance_steps"]
        .as_u64()
        .unwrap();
    assert_eq!(
        csv.lines().count() as u64,
        1 + steps,
        "header + one row per guidance step"
    );

    // A merge of directories of different campaigns is refused.
    let other = scratch("other");
    run(&[
        "montecarlo",
        "--set",
        SHORT,
        "--samples",
        "8",
        "--seed",
        "8",
        "--shard",
        "0/4",
        "--out",
        other.to_str().unwrap(),
    ]);
    let bad_merge = scratch("badmerge");
    let out = ssto()
        .args(["montecarlo", "merge"])
        .arg(&shard_dirs[1])
        .arg(&other)
        .arg("--out")
        .arg(&bad_merge)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("the seed differs"));
    assert!(!bad_merge.exists());

    for d in [one, two, merged, single, other]
        .iter()
        .chain(shard_dirs.iter())
    {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn the_kernel_keeps_its_nominal_configuration_under_dispersions() {
    let m = mission(&[SHORT]);
    // Three times the default widths: the plant differs a lot, the kernel not at all.
    let wide = DEFAULT_DISPERSIONS_TOML
        .replace("three_sigma = 0.10", "three_sigma = 0.30")
        .replace("three_sigma = 0.05", "three_sigma = 0.15");
    let d = Dispersions::from_toml_str(&wide, "wide").unwrap();
    let c = Campaign::new(&m, &d, 3).unwrap();
    let nominal = c.nominal_setup();
    for i in 0..4 {
        let s = c.sample_setup(i);
        assert_eq!(s.guidance, nominal.guidance, "sample {i}: kernel config");
        assert_eq!(s.tables, nominal.tables, "sample {i}: onboard tables");
        let k = kernel_for(&s).unwrap();
        assert_eq!(*k.config(), nominal.guidance);
        // ... while the truth differs: initial state and mass are dispersed.
        assert_ne!(
            (s.h0_m, s.v0_m_s, s.togw_kg),
            (nominal.h0_m, nominal.v0_m_s, nominal.togw_kg)
        );
        assert_ne!(
            c.fly(i, false).outcome.digest,
            c.nominal().trajectory_digest
        );
    }
}

#[test]
fn a_zero_dispersion_campaign_flies_the_nominal_trajectory() {
    let m = mission(&[SHORT]);
    let d = Dispersions::from_toml_str(&zero_dispersions_text(), "zero").unwrap();
    let c = Campaign::new(&m, &d, 1).unwrap();
    let nominal = evaluate(&m, false).summary;
    for i in 0..2 {
        let o = c.fly(i, false).outcome;
        assert_eq!(
            (o.guidance_steps, o.digest.clone()),
            (nominal.guidance_steps, nominal.trajectory_digest.clone())
        );
    }
}

/// Under the embedded `[policy]` (per-tank reserves, PU on with the reference derived from the
/// sized design's own nominal flight) a zero-dispersion sample flies the campaign's nominal
/// flight bit for bit. The shortened mission never reaches M_pull: no PU reference, the
/// reserves alone (its nominal is the sizing loop's flight).
#[test]
fn a_zero_dispersion_campaign_under_the_policy_flies_its_nominal() {
    let m = mission(&[SHORT]);
    let d = Dispersions::from_toml_str(&zero_dispersions_with_policy_text(), "zero").unwrap();
    assert!(d.policy.is_some());
    let c = Campaign::new(&m, &d, 1).unwrap();
    assert_eq!(c.nominal().pu_reference, None);
    assert_eq!(c.nominal().budget.lox_reserve_fraction, 0.10);
    let o = c.fly(0, false).outcome;
    assert_eq!(
        (o.guidance_steps, o.digest.clone()),
        (
            c.nominal().guidance_steps,
            c.nominal().trajectory_digest.clone()
        )
    );
}

#[test]
#[cfg_attr(debug_assertions, ignore = "a full flight: run with --release")]
fn release_zero_dispersion_campaign_under_the_policy_flies_its_pu_nominal() {
    let m = mission(&[]);
    let d = Dispersions::from_toml_str(&zero_dispersions_with_policy_text(), "zero").unwrap();
    let c = Campaign::new(&m, &d, 1).unwrap();
    let (f_c, s) = c
        .nominal()
        .pu_reference
        .expect("the reference mission cruises to M_pull");
    // The sized policy design's LH2 burned at M_pull and per Mach: near the reference design's
    // (0.32863, 0.02810; the policy's larger LH2 reserve grows the vehicle).
    assert!(
        (f_c - 0.3286).abs() < 0.01 && (s - 0.0281).abs() < 0.002,
        "{f_c} {s}"
    );
    let o = c.fly(0, false).outcome;
    assert_eq!(
        (o.guidance_steps, o.digest.clone()),
        (
            c.nominal().guidance_steps,
            c.nominal().trajectory_digest.clone()
        )
    );
    assert!(o.success, "{:?}", o.failure_class);
}

/// The full reference mission: zero dispersions reproduce the nominal (golden) flight bit for
/// bit, and the nominal margin is the reserve.
#[test]
#[cfg_attr(debug_assertions, ignore = "a full flight: run with --release")]
fn release_zero_dispersion_campaign_equals_the_reference_golden() {
    let m = mission(&[]);
    let d = Dispersions::from_toml_str(&zero_dispersions_text(), "zero").unwrap();
    let c = Campaign::new(&m, &d, 1).unwrap();
    let nominal = evaluate(&m, false).summary;
    let o = c.fly(0, false).outcome;
    assert_eq!(
        (o.guidance_steps, o.digest.clone()),
        (nominal.guidance_steps, nominal.trajectory_digest.clone())
    );
    assert!(o.success, "{:?}", o.failure_class);
    let margin = o.propellant_margin_kg.unwrap();
    // The margin is net of the correction burn to the target orbit: with issue 12's sliced
    // predictor the nominal apogee is 399.896 km (was 400.001), about 2 kg of correction (was
    // < 1 kg).
    assert!(
        (margin - nominal.reserve_kg).abs() < 5.0,
        "margin {margin} vs reserve {}",
        nominal.reserve_kg
    );
}

/// The full reference mission with the default dispersions: a re-flown sample equals its line,
/// and 1 thread equals 2 (release: full flights).
#[test]
#[cfg_attr(debug_assertions, ignore = "full flights: run with --release")]
fn release_full_mission_campaign_is_reproducible() {
    let one = scratch("rel1");
    let two = scratch("rel2");
    for (t, d) in [("1", &one), ("2", &two)] {
        run(&[
            "montecarlo",
            "--samples",
            "6",
            "--seed",
            "11",
            "--threads",
            t,
            "--out",
            d.to_str().unwrap(),
        ]);
    }
    assert_eq!(read(&one, "statistics.json"), read(&two, "statistics.json"));
    let single = scratch("rel_single");
    run(&[
        "montecarlo",
        "--samples",
        "6",
        "--seed",
        "11",
        "--sample",
        "4",
        "--out",
        single.to_str().unwrap(),
    ]);
    let line4 = read(&one, "samples.jsonl")
        .lines()
        .nth(4)
        .unwrap()
        .to_string();
    assert_eq!(read(&single, "sample.json").trim_end(), line4);
    for d in [one, two, single] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_malformed_dispersions_file_exits_2_names_the_key_and_writes_nothing() {
    let dir = scratch("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let out_dir = dir.join("out");
    for (name, text, expect) in [
        (
            "unknown.toml",
            DEFAULT_DISPERSIONS_TOML.replacen("three_sigma = 0.10", "three_sigmaa = 0.10", 1),
            "three_sigmaa",
        ),
        (
            "negative.toml",
            DEFAULT_DISPERSIONS_TOML.replacen("three_sigma = 0.10", "three_sigma = -0.10", 1),
            "aero.cl.three_sigma",
        ),
        (
            "missing.toml",
            DEFAULT_DISPERSIONS_TOML.replacen("[wind]", "[wind_]", 1),
            "wind",
        ),
    ] {
        let file = dir.join(name);
        std::fs::write(&file, text).unwrap();
        let out = ssto()
            .args([
                "montecarlo",
                "--set",
                SHORT,
                "--samples",
                "2",
                "--dispersions",
            ])
            .arg(&file)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(expect), "{name}: {err}");
        assert!(err.contains(name), "{name}: the file is named: {err}");
        assert!(out.stdout.is_empty());
        assert!(!out_dir.exists(), "{name}: nothing written");
    }
    // The line of the unknown key is given.
    let out = ssto()
        .args(["montecarlo", "--samples", "2", "--dispersions"])
        .arg(dir.join("unknown.toml"))
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    let line = DEFAULT_DISPERSIONS_TOML
        .lines()
        .position(|l| l.starts_with("three_sigma = 0.10"))
        .unwrap()
        + 1;
    assert!(
        String::from_utf8_lossy(&out.stderr).contains(&format!("unknown.toml:{line}:")),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A bad shard is a bad input too.
    let out = ssto()
        .args(["montecarlo", "--shard", "4/4", "--out"])
        .arg(&out_dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--shard 4/4"));
    assert!(!out_dir.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The statistics digest of a small shortened-mission campaign, pinned: the draws (rng, stream
/// names, distributions), the dispersed plant and the statistics give the same bits in debug and
/// release (`.ci/run` runs this file in both). It moves, like the goldens, when the kernel, the
/// plant, the dispersions file or the line layout change on purpose; regenerate with
/// `cargo run --release -- montecarlo --set max_flight_time_s=100 --samples 8 --seed 7 --json`.
#[test]
fn regress_short_campaign_statistics_digest() {
    let out = run(&[
        "montecarlo",
        "--set",
        SHORT,
        "--samples",
        "8",
        "--seed",
        "7",
        "--threads",
        "2",
        "--json",
        "--out",
        scratch("pin").to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        (v["samples_digest"].as_str(), v["digest"].as_str()),
        // moved at the merge with issue 9 (handover cruise law, refitted calibration); moved at
        // the merge of issue 11 (US76 exp·ln: a few ulp in the truth air; no burnout in 100 s);
        // moved by issue 13 item 7 (γ tracking and γ̇-error estimate in the reference mission);
        // moved by issue 9 item 5 (the digest carries the commands' time tag);
        // moved by issue 13 item 7's [policy] in the embedded dispersions (the campaign's vehicle
        // sized with 3.5 % LH2 and 10 % LOX reserves: another scale and tank load);
        // moved by issue 13's campaign speed-up (truth mode sums tabulated, navigation noise by
        // the inverse CDF, the word-wise trajectory digest, US76's pressure table, the wind jet
        // and the lift/drag sums on one altitude and one Mach grid)
        (Some("18dd035867f06d5e"), Some("98560050167d8f0d"))
    );
    let _ = std::fs::remove_dir_all(scratch("pin"));
}
