//! The `ssto` command line: exit codes, JSON on stdout, errors naming the key, nothing written on error.

use std::process::Command;

fn ssto() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ssto"))
}

#[test]
fn simulate_json_has_the_required_keys() {
    let out = ssto().args(["simulate", "--json"]).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("stdout is one JSON object");
    for k in [
        "status",
        "failure",
        "payload_kg",
        "togw_kg",
        "dry_mass_kg",
        "propellant_kg",
        "lh2_kg",
        "lox_kg",
        "total_flight_time_s",
        "atmospheric_flight_time_s",
        "coast_time_s",
        "average_isp_s",
        "payload_ratio",
        "mass_ratio",
        "structural_ratio",
        "propellant_ratio",
        "vehicle_length_m",
        "propellant_by_phase_kg",
        "dry_mass_breakdown_kg",
        "max_dynamic_pressure_pa",
        "max_load_factor",
        "max_alpha_deg",
        "rocket_ignition_time_s",
        "airbreathing_shutdown_time_s",
        "pull_up_start_time_s",
        "guidance_steps",
        "trajectory_digest",
    ] {
        assert!(v.get(k).is_some(), "missing key {k}");
    }
    for k in [
        "initial_ascent",
        "cruise",
        "pull_up",
        "constant_pitch",
        "circularization",
    ] {
        assert!(
            v["propellant_by_phase_kg"].get(k).is_some(),
            "missing phase {k}"
        );
    }
    assert_eq!(v["trajectory_digest"].as_str().unwrap().len(), 16);
}

#[test]
fn bad_mission_exits_2_names_the_key_and_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("ssto_cli_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let text = host_sim::mission::config::REFERENCE_MISSION_TOML
        .replace("togw_kg = 416000.0", "togw_kg = -5.0");
    let file = dir.join("bad.toml");
    std::fs::write(&file, text).unwrap();
    let out_dir = dir.join("out");
    let out = ssto()
        .args([
            "simulate",
            "--mission",
            file.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("mission.togw_kg"), "{err}");
    assert!(!out_dir.exists(), "output written despite the error");
    let out = ssto()
        .args(["simulate", "--set", "q_cruise_pa=1e9"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("design.q_cruise_pa"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn simulate_out_writes_csv_and_json() {
    let dir = std::env::temp_dir().join(format!("ssto_out_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = ssto()
        .args(["simulate", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success());
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert!(csv.starts_with("t_s,phase,h_m,v_m_s,mach,q_pa,gamma_deg,alpha_deg,phi,"));
    assert!(csv.lines().count() > 1000);
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(j["status"], "orbit");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_node_options_and_unwritable_output_exit_2_with_the_reason() {
    let out = ssto()
        .args(["node", "--scale-bits", "zz"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("error: --scale-bits zz: expected 16 hex digits"),
        "{err}"
    );
    let out = ssto()
        .args(["node", "--transport", "bogus", "--scale-bits", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown transport `bogus`"));

    // The output directory's parent is a regular file: the directory cannot be created.
    let file = std::env::temp_dir().join(format!("ssto_cli_file_{}", std::process::id()));
    std::fs::write(&file, "not a directory").unwrap();
    let dir = file.join("out");
    let out = ssto()
        .args(["simulate", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty(), "report printed despite the error");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("{}: cannot create:", dir.display())),
        "{err}"
    );
    let _ = std::fs::remove_file(&file);
}

/// A fresh, empty temporary directory for one test.
fn fresh_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("ssto_cli_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `ssto simulate` with `sets` (and `--out dir` when given); returns (exit code, stderr).
fn simulate_with(sets: &[&str], out: Option<&std::path::Path>) -> (Option<i32>, String) {
    let mut c = ssto();
    c.arg("simulate");
    for s in sets {
        c.args(["--set", s]);
    }
    if let Some(d) = out {
        c.args(["--out", d.to_str().unwrap()]);
    }
    let o = c.output().unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Asserts that `sets` is refused with exit 2, a message naming `key`, and no `--out` written.
fn assert_rejected(name: &str, sets: &[&str], key: &str) -> String {
    let dir = fresh_dir(name);
    let out = dir.join("out");
    let (code, err) = simulate_with(sets, Some(&out));
    assert_eq!(code, Some(2), "{sets:?}: {err}");
    assert!(err.contains(key), "{sets:?}: expected `{key}` in: {err}");
    assert!(!out.exists(), "{sets:?}: output written despite the error");
    let _ = std::fs::remove_dir_all(&dir);
    err
}

#[test]
fn regress_max_flight_time_that_overflows_the_tick_count_is_a_config_error() {
    // Was: release "time limit reached at t=0" with exit 0, debug panic (tick count overflow).
    assert_rejected(
        "tmax",
        &["max_flight_time_s=4e18"],
        "mission.max_flight_time_s",
    );
    assert_rejected(
        "tmax2",
        &["max_flight_time_s=1e300"],
        "mission.max_flight_time_s",
    );
}

#[test]
fn regress_guidance_period_has_a_lower_bound() {
    // Was: accepted (at 1e-4 s `--out` grows 80 MB/s); the short flight keeps the old code fast.
    assert_rejected(
        "dt",
        &["guidance_period_s=1e-4", "max_flight_time_s=1"],
        "mission.guidance_period_s",
    );
}

#[test]
fn regress_limits_are_validated() {
    // Was: NaN accepted (optimize then "failed (non-finite evaluation)" with exit 0).
    assert_rejected(
        "lim_nan",
        &["limits.max_load_factor=nan"],
        "limits.max_load_factor",
    );
    assert_rejected(
        "lim_neg",
        &["limits.max_dynamic_pressure_pa=-1"],
        "limits.max_dynamic_pressure_pa",
    );
    assert_rejected(
        "lim_inf",
        &["limits.max_alpha_deg=inf"],
        "limits.max_alpha_deg",
    );
}

#[test]
fn regress_target_orbit_must_lie_above_the_coast_exit() {
    // Was: a 100 km target with the 120 km coast exit was accepted; the predictor can never reach
    // it, so the rocket burned on and the run ended apogee_missed. An exit above 120 km (beyond
    // the predictor's US76 profiles) was accepted too.
    assert_rejected(
        "low_target",
        &["mission.target_orbit_altitude_m=100000"],
        "mission.target_orbit_altitude_m",
    );
    assert_rejected(
        "high_exit",
        &["mission.coast_exit_altitude_m=150000"],
        "mission.coast_exit_altitude_m",
    );
}

#[test]
fn regress_kernel_config_rejections_are_caught_first_with_the_key() {
    // Was: exit 0 with "guidance configuration rejected" and no key.
    assert_rejected(
        "alpha",
        &["law.alpha_min_deg=0", "law.alpha_max_deg=0"],
        "law.alpha_",
    );
    assert_rejected(
        "scale",
        &["vehicle.initial_scale=1e-300"],
        "vehicle.initial_scale",
    );
}

#[test]
fn regress_huge_reference_length_is_rejected_and_printed_concisely() {
    // Was: status orbit with `payload_kg: null`; messages printed 1e300 as 301 digits.
    let err = assert_rejected(
        "length",
        &["vehicle.reference_length_m=1e300"],
        "vehicle.reference_length_m",
    );
    assert!(err.contains("1e300"), "{err}");
    assert!(!err.contains("0000000000"), "not concise: {err}");
    assert!(err.len() < 300, "not concise: {err}");
}

#[test]
fn regress_set_rejects_junk_after_a_newline() {
    // Was: `thr=27\nfoo = 1` silently set thr = 27 and ignored the rest.
    let (code, err) = simulate_with(&["thr=27\nfoo = 1"], None);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--set"), "{err}");
    let (code, err) = simulate_with(&["thr=27 junk"], None);
    assert_eq!(code, Some(2), "{err}");
}

#[test]
fn regress_failed_write_leaves_nothing_behind() {
    // Was: `summary.json` a directory → exit 2, but trajectory.csv (4.2 MB) and a
    // `.summary.json.tmp<pid>` were left in the output directory.
    let dir = fresh_dir("partial");
    std::fs::create_dir_all(dir.join("summary.json")).unwrap();
    std::fs::write(dir.join("keep.txt"), "mine").unwrap();
    let (code, err) = simulate_with(&[], Some(&dir));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("summary.json"), "{err}");
    let mut left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(
        left,
        ["keep.txt", "summary.json"],
        "partial output left behind"
    );
    assert!(dir.join("summary.json").is_dir());
    // A later good run into a fresh directory writes both files and leaves no temporaries.
    let good = dir.join("good");
    let (code, err) = simulate_with(&[], Some(&good));
    assert_eq!(code, Some(0), "{err}");
    let mut left: Vec<String> = std::fs::read_dir(&good)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["summary.json", "trajectory.csv"]);
    let siblings: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(siblings.is_empty(), "temporaries left: {siblings:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn optimize_from_an_unreadable_design_exits_2_and_writes_nothing() {
    let dir = fresh_dir("optimize_from_bad").join("run");
    let out = ssto()
        .args(["optimize", "--from", "no/such/design.toml", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no/such/design.toml"), "{err}");
    assert!(!dir.exists(), "nothing written");
}
