//! `ssto optimize`: from the embedded initial design to the optimum (release builds only: a full
//! optimization is ~55 evaluations and ~400 flights; `.ci/run` runs this file with `--release`).
//! The SQP engine itself is tested on Hock–Schittkowski problems in `host-sim/tests/sqp_hs.rs`.

use std::process::Command;

fn ssto(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_ssto"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("ssto_opt_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
#[cfg_attr(debug_assertions, ignore = "a full optimization: run with --release")]
fn val_optimum_at_least_1_8x_initial_payload_in_orbit_within_limits_and_resumable() {
    let dir = tmp("full");
    let v = ssto(&["optimize", "--json", "--out", dir.to_str().unwrap()]);
    let init = v["initial"]["payload_kg"].as_f64().unwrap();
    let opt = v["optimum"]["payload_kg"].as_f64().unwrap();
    assert_eq!(v["optimum"]["status"], "orbit");
    assert!(opt >= 1.8 * init, "optimum {opt} vs initial {init}");
    let m = host_sim::mission::config::Mission::reference().unwrap();
    assert!(
        v["optimum"]["max_dynamic_pressure_pa"].as_f64().unwrap()
            <= m.limits.max_dynamic_pressure_pa
    );
    assert!(v["optimum"]["max_load_factor"].as_f64().unwrap() <= m.limits.max_load_factor);
    assert!(v["optimum"]["max_alpha_deg"].as_f64().unwrap() <= m.limits.max_alpha_deg);
    for k in [
        "status",
        "initial",
        "optimum",
        "design",
        "iterations",
        "evaluations",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    // Interrupt: keep the first third of the history plus a torn line, then resume.
    let hist = std::fs::read_to_string(dir.join("history.jsonl")).unwrap();
    let lines: Vec<&str> = hist.lines().collect();
    let keep = lines.len() / 3;
    let cut = tmp("resume");
    std::fs::create_dir_all(&cut).unwrap();
    let mut torn = lines[..keep].join("\n");
    torn.push('\n');
    torn.push_str(&lines[keep][..lines[keep].len() / 2]);
    std::fs::write(cut.join("history.jsonl"), torn).unwrap();
    let r = ssto(&["optimize", "--json", "--resume", cut.to_str().unwrap()]);
    assert_eq!(r["design"], v["design"], "resumed run ended elsewhere");
    assert_eq!(
        r["optimum"]["trajectory_digest"],
        v["optimum"]["trajectory_digest"]
    );
    assert_eq!(
        r["optimum"]["payload_kg"].as_f64().unwrap().to_bits(),
        opt.to_bits()
    );
    assert_eq!(r["iterations"], v["iterations"]);
    assert_eq!(r["evaluations"], v["evaluations"]);
    // The warm starts and probe scales of the resumed part came from the history's records:
    // same flights (the gradients' probes are flown again, the trials' come with their records).
    assert_eq!(r["sizing_flights"], v["sizing_flights"]);
    assert_eq!(r["probe_flights"], v["probe_flights"]);
    let trace = |d: &std::path::Path| -> serde_json::Value {
        let text = std::fs::read_to_string(d.join("result.json")).unwrap();
        serde_json::from_str::<serde_json::Value>(&text).unwrap()["trace"].clone()
    };
    assert_eq!(trace(&cut), trace(&dir));
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&cut);
}

#[test]
#[cfg_attr(debug_assertions, ignore = "optimizer iterations: run with --release")]
fn regress_optimizer_bits_identical_for_1_2_and_3_threads() {
    use host_sim::design::optimize::{optimize, OptimizeOptions, INITIAL_DESIGN};
    let mut m = host_sim::mission::config::Mission::reference().unwrap();
    m.design = INITIAL_DESIGN;
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let o = OptimizeOptions {
                max_iterations: 3,
                tolerance: 1e-4,
                dir: None,
                resume: false,
            };
            let r = optimize(&m, &o, &mut |_| {}).unwrap();
            (
                r.design,
                r.optimum.summary.trajectory_digest,
                (r.evaluations, r.sizing_flights, r.probe_flights),
                r.optimum.summary.payload_kg.to_bits(),
                r.trace
                    .iter()
                    .map(|(i, p)| (*i, p.to_bits()))
                    .collect::<Vec<_>>(),
            )
        })
    };
    // 1, 2 and 3 worker threads (3 > the two cores of CI: more workers than a trial's probe
    // pair, and uneven rounds of a gradient's 11 probes).
    let (a, b, c) = (run(1), run(2), run(3));
    for other in [&b, &c] {
        assert_eq!(format!("{:?}", a.0), format!("{:?}", other.0));
        assert_eq!(a.1, other.1);
        assert_eq!(a.2, other.2);
        assert_eq!(a.3, other.3);
        assert_eq!(a.4, other.4);
    }
}

#[test]
fn sweep_prints_one_row_per_point_and_rejects_unknown_parameters() {
    let out = Command::new(env!("CARGO_BIN_EXE_ssto"))
        .args([
            "sweep",
            "thr",
            "--points",
            "2",
            "--set",
            "turboramjet_inlet_area_m2=1.0",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.lines().count(), 3, "{text}");
    let out = Command::new(env!("CARGO_BIN_EXE_ssto"))
        .args(["sweep", "nonsense"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown design parameter"));
}

/// Runs `ssto` with `args`; returns (exit code, stdout, stderr).
fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ssto"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A cheap optimization for debug builds: no SQP iteration, one flight per sizing.
const QUICK: [&str; 4] = ["--max-iterations", "0", "--set", "sizing.max_iterations=1"];

/// Two finished quick runs, made once per test binary: the reference mission and the same
/// mission with `drag_cd0 = 0.36`.
fn quick_runs() -> &'static (std::path::PathBuf, std::path::PathBuf) {
    static RUNS: std::sync::OnceLock<(std::path::PathBuf, std::path::PathBuf)> =
        std::sync::OnceLock::new();
    RUNS.get_or_init(|| {
        let (r, d) = (tmp("quick_ref"), tmp("quick_drag"));
        let mut a = vec!["optimize", "--json", "--out", r.to_str().unwrap()];
        a.extend(QUICK);
        ssto(&a);
        let mut a = vec!["optimize", "--json", "--out", d.to_str().unwrap()];
        a.extend(QUICK);
        a.extend(["--set", "drag_cd0=0.36"]);
        ssto(&a);
        (r, d)
    })
}

/// A new run directory holding `history` as its history.jsonl.
fn with_history(name: &str, history: &str) -> std::path::PathBuf {
    let d = tmp(name);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("history.jsonl"), history).unwrap();
    d
}

/// `ssto optimize --resume dir` with the quick settings and `extra` options.
fn resume(dir: &std::path::Path, extra: &[&str]) -> (Option<i32>, String, String) {
    let mut a = vec!["optimize", "--json", "--resume", dir.to_str().unwrap()];
    a.extend(QUICK);
    a.extend(extra);
    run(&a)
}

/// The first `"type":"eval"` line of a history text.
fn first_eval_line(text: &str) -> &str {
    text.lines().find(|l| l.contains("\"eval\"")).unwrap()
}

#[test]
fn regress_history_resumed_against_another_mission_is_refused() {
    // Was: a drag_cd0 = 0.36 history resumed without its --set exited 0 with a wrong result.
    let (_, drag) = quick_runs();
    let text = std::fs::read_to_string(drag.join("history.jsonl")).unwrap();
    let d = with_history("other_mission", &text);
    let (code, out, err) = resume(&d, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(out.is_empty());
    assert!(err.contains("another mission"), "{err}");
    assert!(!d.join("result.json").exists());
    // With the same --set the resume is accepted and ends where the original run did.
    let (code, out, err) = resume(&d, &["--set", "drag_cd0=0.36"]);
    assert_eq!(code, Some(0), "{err}");
    let a: serde_json::Value = serde_json::from_str(&out).unwrap();
    let b: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(drag.join("result.json")).unwrap()).unwrap();
    assert_eq!(a["design"], b["design"]);
    assert_eq!(a["optimum"]["payload_kg"], b["optimum"]["payload_kg"]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn regress_history_with_a_flipped_payload_bit_is_refused() {
    // Was: the flipped record was replayed (exit 0, wrong payload).
    let (reference, _) = quick_runs();
    let text = std::fs::read_to_string(reference.join("history.jsonl")).unwrap();
    let line = first_eval_line(&text);
    let at = line.find("\"payload_kg\":\"").unwrap() + "\"payload_kg\":\"".len() + 15;
    let mut flipped = line.to_string();
    let last = u8::from_str_radix(&line[at..at + 1], 16).unwrap() ^ 1;
    flipped.replace_range(at..at + 1, &format!("{last:x}"));
    let d = with_history("flipped", &text.replacen(line, &flipped, 1));
    let (code, _, err) = resume(&d, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("history.jsonl:"), "{err}");
    assert!(err.contains("checksum"), "{err}");
    assert!(!d.join("result.json").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn regress_history_line_from_another_run_is_refused() {
    // Was: one eval line of a drag_cd0 = 0.36 run (same design point) was replayed (exit 0).
    let (reference, drag) = quick_runs();
    let text = std::fs::read_to_string(reference.join("history.jsonl")).unwrap();
    let other = std::fs::read_to_string(drag.join("history.jsonl")).unwrap();
    let d = with_history(
        "foreign_line",
        &text.replacen(first_eval_line(&text), first_eval_line(&other), 1),
    );
    let (code, _, err) = resume(&d, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("checksum"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn regress_history_rewrite_is_atomic() {
    // Was: rewritten in place (std::fs::write): a crash mid-rewrite lost the history. The new
    // history is a new file renamed over the old one, so a hard link keeps the old text.
    let (reference, _) = quick_runs();
    let text = std::fs::read_to_string(reference.join("history.jsonl")).unwrap();
    let torn = format!("{text}{{\"type\":\"eval\",\"x\":[\"3fe");
    let d = with_history("atomic", &torn);
    std::fs::hard_link(d.join("history.jsonl"), d.join("link")).unwrap();
    let (code, _, err) = resume(&d, &[]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(std::fs::read_to_string(d.join("link")).unwrap(), torn);
    let now = std::fs::read_to_string(d.join("history.jsonl")).unwrap();
    assert!(now.starts_with(&text), "the kept records changed");
    assert!(!now.contains("\"x\":[\"3fe\n"), "torn line kept");
    let mut names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["history.jsonl", "link", "result.json"]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn regress_history_write_errors_are_errors() {
    // Was: writes were best effort: on a full device optimize exited 0 with an empty history.
    if !std::path::Path::new("/dev/full").exists() {
        return;
    }
    let d = tmp("full_device");
    std::fs::create_dir_all(&d).unwrap();
    std::os::unix::fs::symlink("/dev/full", d.join("history.jsonl")).unwrap();
    let mut a = vec!["optimize", "--json", "--out", d.to_str().unwrap()];
    a.extend(QUICK);
    let (code, out, err) = run(&a);
    assert_eq!(code, Some(2), "{err}");
    assert!(out.is_empty());
    assert!(err.contains("history.jsonl"), "{err}");
    assert!(!d.join("result.json").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn regress_failed_result_and_report_writes_leave_nothing_behind() {
    // Was: `ssto report` wrote the figures one by one and left them when index.html failed.
    let (reference, _) = quick_runs();
    let out = tmp("report_partial");
    std::fs::create_dir_all(out.join("index.html")).unwrap();
    let (code, _, err) = run(&[
        "report",
        reference.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{err}");
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["index.html"], "partial report left behind");
    // result.json a directory: exit 2, no temporary left in the run directory.
    let text = std::fs::read_to_string(reference.join("history.jsonl")).unwrap();
    let d = with_history("result_dir", &text);
    std::fs::create_dir_all(d.join("result.json")).unwrap();
    let (code, _, err) = resume(&d, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("result.json"), "{err}");
    let mut names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["history.jsonl", "result.json"]);
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn report_with_a_broken_pil_json_is_exit_2_naming_the_key() {
    // The PIL JSON is read before the run's result.json, so no optimize run is needed.
    let d = tmp("pil_json");
    let reference = d.join("run");
    std::fs::create_dir_all(&d).unwrap();
    let bad = d.join("pil.json");
    std::fs::write(&bad, r#"{"trajectory_digest": "0", "hil": {}}"#).unwrap();
    let out = d.join("report");
    let (code, _, err) = run(&[
        "report",
        reference.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--pil",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("hil.thumb2_instructions_per_step"), "{err}");
    assert!(err.contains("pil.json"), "{err}");
    assert!(!out.exists(), "no report on bad input");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
#[cfg_attr(debug_assertions, ignore = "ten sized missions: run with --release")]
fn optimize_from_table1_keeps_the_missions_calibration_and_applies_set_on_top() {
    let dir = tmp("from_table1");
    let mission = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tables/stationary_mission.toml"
    );
    let v = ssto(&[
        "optimize",
        "--mission",
        mission,
        "--from",
        "table1",
        "--max-iterations",
        "0",
        "--set",
        "sizing.max_iterations=1",
        "--set",
        "q_cruise_pa=85000",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    // No iteration: the result is the start, Table 1 with the --set on top (not the mission
    // file's own [design], whose M_pull is 14.5 and THR 27.5).
    let d = &v["design"];
    assert_eq!(d["mach_pull"].as_f64(), Some(14.919), "{d}");
    assert_eq!(d["thr"].as_f64(), Some(27.277), "{d}");
    assert_eq!(d["q_cruise_pa"].as_f64(), Some(85_000.0), "{d}");
    // The calibration is the --mission file's (the stationary fit), not the embedded one's.
    let text = std::fs::read_to_string(dir.join("result.json")).unwrap();
    let r: serde_json::Value = serde_json::from_str(&text).unwrap();
    let toml = r["mission_toml"].as_str().unwrap();
    assert!(toml.contains("ramscramjet_isp = 1.53246"), "{toml}");
    let _ = std::fs::remove_dir_all(&dir);
}
