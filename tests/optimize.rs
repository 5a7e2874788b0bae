//! `ssto optimize`: from the embedded initial design to the optimum (release builds only: a full
//! optimization is ~150 sized missions; `.ci/run` runs this file with `--release`).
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
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&cut);
}

#[test]
#[cfg_attr(debug_assertions, ignore = "optimizer iterations: run with --release")]
fn regress_optimizer_bits_identical_for_1_and_2_threads() {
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
            (r.design, r.optimum.summary.trajectory_digest, r.evaluations)
        })
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(format!("{:?}", a.0), format!("{:?}", b.0));
    assert_eq!(a.1, b.1);
    assert_eq!(a.2, b.2);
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
