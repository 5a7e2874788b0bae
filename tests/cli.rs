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
