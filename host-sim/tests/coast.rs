//! The atmospheric coast and the status of a missed apogee (project issue 9).

use host_sim::mission::config::{Mission, REFERENCE_MISSION_TOML};
use host_sim::mission::evaluate::{evaluate, MissionStatus};

fn mission(sets: &[&str]) -> Mission {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Mission::from_toml_str(REFERENCE_MISSION_TOML, "reference", &sets).unwrap()
}

#[test]
fn reference_coast_loses_drag_and_the_predictor_aims_at_the_target() {
    let s = evaluate(&mission(&[]), false).summary;
    println!("{s:#?}");
    assert_eq!(s.status, MissionStatus::Orbit, "{:?}", s.failure);
    assert!(s.coast_drag_loss_m_s > 5.0 && s.coast_drag_loss_m_s < 60.0);
    assert!(s.atmospheric_coast_time_s > 0.0);
    // The onboard prediction aims at 400 km; the flown apogee is within 100 m of it (the
    // predictor flies the plant's coast: closed-inlet drag, US76 density ratio at 1-km nodes,
    // coast attitude from the cut-off on; issue 9 integration), far inside the 1 km band.
    let predicted = s.predicted_apogee_km.unwrap();
    assert!((predicted - 400.0).abs() < 0.01, "{predicted}");
    assert!(
        (s.apogee_reached_km - 400.0).abs() < 0.1,
        "{}",
        s.apogee_reached_km
    );
    let h = s.burnout_altitude_m.unwrap();
    assert!((40_000.0..80_000.0).contains(&h), "{h}");
    assert!(s.burnout_dynamic_pressure_pa.unwrap() > 1_000.0);
}

#[test]
fn a_missed_apogee_is_never_reported_as_orbit() {
    let s = evaluate(&mission(&["thr=31"]), false).summary;
    println!(
        "status {} apogee {} km burnout {:?} m",
        s.status, s.apogee_reached_km, s.burnout_altitude_m
    );
    // THR 31 lights the rocket early: the cut-off comes at ~49 km and ~37 kPa, too low to coast
    // out at 400 km; the apogee is missed (486.8 km) and reported as such, outside the ±1 km
    // band. (Issue 11's merge: THR 32, the value before it, now ends in a failed flight; THR 30
    // reaches 400.81 km, inside the band.)
    assert_eq!(s.status, MissionStatus::ApogeeMissed);
    assert!(s.failure.is_none(), "{:?}", s.failure);
    assert!(
        (410.0..2000.0).contains(&s.apogee_reached_km),
        "{}",
        s.apogee_reached_km
    );
}
