//! The stationary-fit calibration (`tables/stationary_mission.toml`; docs/model.md, "Three
//! calibrations"): the calibration fitted to Table 1's rows *and* to stationarity at Table 1
//! (`ssto calibrate --fit tables/calibration_fit_stationary.toml`). What it is pinned to do,
//! measured on the release build:
//! - at Table 1, every Table 1 / Fig. 9–10 row in tolerance except the two flight-time rows
//!   (the pinned exception set: this model cannot fly the paper's long cruise and be stationary
//!   there);
//! - at Table 1, the five non-round parameters' elasticities small at h = 1e-3 (|e| ≤ 0.25), the
//!   four round ones on their upper bounds with the sign pointing out (KKT);
//! - `ssto optimize` from its `[design]` (the ranges' initial design) converges near Table 1.
//!
//! Regenerate the pinned sets and bounds only with a refit, and update the docs' tables with it.
//! Release only (`.ci/run` runs this file with `--release`): the optimization is ~270 sized
//! missions, the elasticities 31.

use host_sim::mission::config::Mission;
use host_sim::mission::evaluate::{evaluate, MissionStatus};
use host_sim::paper;
use host_sim::physics::credible::{figures, Status as FigureStatus};
use std::process::Command;

const MISSION: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tables/stationary_mission.toml"
);

/// Table 1's five non-round parameters, as `--set` arguments.
const TABLE_1_NON_ROUND: [&str; 5] = [
    "ascent_gamma_rate_rad_s=1.18e-3",
    "pullup_gamma_rate_rad_s=1.02e-5",
    "mach_pull=14.919",
    "thr=27.277",
    "turboramjet_inlet_area_m2=6.578",
];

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

#[test]
#[cfg_attr(debug_assertions, ignore = "sized missions: run with --release")]
fn val_stationary_fit_rows_at_table_1_only_the_flight_times_out() {
    let sets: Vec<String> = TABLE_1_NON_ROUND.iter().map(|s| s.to_string()).collect();
    let m = Mission::from_file(std::path::Path::new(MISSION), &sets).unwrap();
    let ev = evaluate(&m, false);
    let s = &ev.summary;
    assert_eq!(s.status, MissionStatus::Orbit);
    let rows = paper::rows(s);
    print!("{}", paper::table(s));
    let out: Vec<&str> = rows.iter().filter(|r| !r.ok()).map(|r| r.name).collect();
    assert_eq!(out, ["total flight time", "atmospheric flight time"]);
    // Out of band: two figures fewer than the paper-fit's set (no L/D and no M 6 Isp among them).
    let raw = guidance_core::reference::tables().unwrap();
    let figs = figures(&m, &raw, &ev);
    let out: Vec<&str> = figs
        .iter()
        .filter(|f| matches!(f.status, FigureStatus::Out | FigureStatus::Excepted))
        .map(|f| f.name.as_str())
        .collect();
    assert_eq!(
        out,
        [
            "scramjet Isp at M 15",
            "landing gear fraction of TOGW",
            "subsystems (hydraulics, avionics, electrical) WER factor",
            "body structure per wetted area",
        ]
    );
}

#[test]
#[cfg_attr(debug_assertions, ignore = "sized missions: run with --release")]
fn val_stationary_fit_is_nearly_stationary_at_table_1_with_round_values_on_their_bounds() {
    let v = ssto(&[
        "elasticity",
        "--json",
        "--mission",
        MISSION,
        "--at",
        "table1",
        "--steps",
        "1e-3",
    ]);
    // Pinned at the measured values with a small margin (docs/model.md, "Three calibrations":
    // ascent +0.006, pull-up +0.064, M_pull −0.202, THR +0.210, turboramjet inlet −0.102);
    // issue 9's |e| ≤ 0.10 is met by the two γ̇ only.
    let bound = |name: &str| match name {
        "mach_pull" | "thr" => 0.25,
        "turboramjet_inlet_area_m2" => 0.12,
        _ => 0.10,
    };
    for row in v["table"]["rows"].as_array().unwrap() {
        let name = row["name"].as_str().unwrap();
        let e = row["samples"][0][1]["value"].as_f64().unwrap();
        if row["round"].as_bool().unwrap() {
            assert_eq!(row["bound"]["kkt"], true, "{name}: {row}");
            assert_eq!(row["bound"]["toward"], "upper", "{name}");
        } else {
            assert!(e.abs() <= bound(name), "{name}: e = {e}");
        }
    }
}

#[test]
#[cfg_attr(debug_assertions, ignore = "a full optimization: run with --release")]
fn val_stationary_fit_optimum_from_the_ranges_initial_design_is_near_table_1() {
    let dir = std::env::temp_dir().join(format!("ssto_val_stationary_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let v = ssto(&[
        "optimize",
        "--json",
        "--mission",
        MISSION,
        "--out",
        dir.to_str().unwrap(),
    ]);
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(v["status"], "converged", "{}", v["status_detail"]);
    let init = v["initial"]["payload_kg"].as_f64().unwrap();
    let opt = v["optimum"]["payload_kg"].as_f64().unwrap();
    assert_eq!(v["optimum"]["status"], "orbit");
    // The paper: 19,214 kg, "almost doubled" from the initial design. Measured: 8,836 → 22,653.
    assert!(opt >= 1.8 * init, "optimum {opt} vs initial {init}");
    assert!((opt / 19_214.0 - 1.0).abs() <= 0.20, "payload {opt}");
    let d = &v["design"];
    let near = |k: &str, table_1: f64, tol: f64| {
        let x = d[k].as_f64().unwrap();
        assert!((x / table_1 - 1.0).abs() <= tol, "{k} = {x} vs {table_1}");
    };
    near("mach_pull", 14.919, 0.15);
    near("turboramjet_inlet_area_m2", 6.578, 0.15);
    // The four round parameters end on the tops of their ranges, the paper's values.
    near("q_cruise_pa", 90_000.0, 1e-6);
    near("rocket_expansion_ratio", 60.0, 1e-6);
    near("rocket_throat_area_m2", 0.1, 1e-6);
    near("ramscramjet_inlet_area_m2", 24.0, 1e-6);
}
