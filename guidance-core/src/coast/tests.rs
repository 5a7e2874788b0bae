use super::*;
use crate::reference;

fn nav(v: f64, gamma: f64, h: f64, rho: f64, scale_m: f64) -> NavInput {
    NavInput {
        tick: 1,
        speed_m_s: v,
        gamma_rad: gamma,
        altitude_m: h,
        range_m: 0.0,
        mass_kg: 150_000.0,
        mach: v / 320.0,
        q_pa: 0.5 * rho * v * v,
        static_pressure_pa: 50.0,
        density_scale_height_m: scale_m,
    }
}

#[test]
fn coast_with_drag_loses_velocity_and_apogee_against_vacuum() {
    let cfg = reference::config();
    let tables = reference::tables().unwrap();
    let n = nav(7_300.0, 0.05, 55_000.0, 6.0e-4, 8_400.0);
    let drag = predict(&n, &cfg, &tables.aero);
    let vac = predict(&NavInput { q_pa: 0.0, ..n }, &cfg, &tables.aero);
    println!("drag {drag:?}\nvacuum {vac:?}");
    assert!(drag.exit_reached && vac.exit_reached);
    assert!(drag.drag_loss_m_s > 1.0, "{drag:?}");
    assert_eq!(vac.drag_loss_m_s, 0.0);
    assert!(drag.apogee_altitude_m < vac.apogee_altitude_m - 1_000.0);
    // Vacuum prediction = Kepler apogee of the start state (energy and momentum conserved).
    let c = cutoff(&n, &cfg, &tables.aero);
    assert!((vac.apogee_altitude_m - c.vacuum_apogee_altitude_m).abs() < 50.0);
}

#[test]
fn falling_back_does_not_reach_the_exit_and_nan_never_cuts_off() {
    let cfg = reference::config();
    let tables = reference::tables().unwrap();
    let low = predict(
        &nav(3_000.0, 0.02, 55_000.0, 6.0e-4, 8_400.0),
        &cfg,
        &tables.aero,
    );
    assert!(!low.exit_reached);
    let bad = cutoff(
        &nav(f64::NAN, 0.0, 55_000.0, 6.0e-4, 8_400.0),
        &cfg,
        &tables.aero,
    );
    assert!(!bad.reached() && !bad.confirmed());
}

#[test]
fn predicate_needs_both_apogees_and_the_band_confirms_just_below() {
    let c = Cutoff {
        vacuum_apogee_altitude_m: 420_000.0,
        predicted_apogee_altitude_m: 399_990.0,
        target_altitude_m: 400_000.0,
    };
    assert!(!c.reached() && c.confirmed());
    let c = Cutoff {
        predicted_apogee_altitude_m: 400_000.0,
        ..c
    };
    assert!(c.reached());
    assert_eq!(std_ln_density(55_000.0), STD_LN_DENSITY[35]);
    assert_eq!(std_ln_density(1e9), STD_LN_DENSITY[100]);
    assert_eq!(std_ln_density(f64::NAN), STD_LN_DENSITY[0]);
    assert_eq!(std_speed_of_sound_m_s(f64::NAN), 295.07);
    assert_eq!(std_speed_of_sound_m_s(1e9), 399.9);
}

#[test]
fn coast_drag_increment_raises_the_predicted_loss() {
    let cfg = reference::config();
    let tables = reference::tables().unwrap();
    let n = nav(7_300.0, 0.05, 55_000.0, 6.0e-4, 8_400.0);
    let clean = predict(&n, &cfg, &tables.aero);
    let mut cfg_inlets = cfg;
    cfg_inlets.vehicle.coast_cd0_increment = 4e-4;
    let inlets = predict(&n, &cfg_inlets, &tables.aero);
    assert!(inlets.drag_loss_m_s > clean.drag_loss_m_s);
    assert!(inlets.apogee_altitude_m < clean.apogee_altitude_m);
    // The measured scale height no longer enters the prediction (density ratio profile).
    let other_h = predict(
        &NavInput {
            density_scale_height_m: 5_000.0,
            ..n
        },
        &cfg,
        &tables.aero,
    );
    assert_eq!(other_h, clean);
}

#[test]
fn a_prediction_that_turns_nan_mid_coast_never_cuts_off() {
    let cfg = reference::config();
    let tables = reference::tables().unwrap();
    // Finite, but an absurd density (q = 1e300 Pa): the first RK4 stage is finite, the drag of
    // the next overflows and the state turns NaN within the first step, before the exit.
    let n = NavInput {
        q_pa: 1e300,
        ..nav(7_300.0, 0.05, 55_000.0, 6.0e-4, 8_400.0)
    };
    let p = predict(&n, &cfg, &tables.aero);
    assert!(!p.exit_reached, "{p:?}");
    assert_eq!(p.apogee_altitude_m, f64::NEG_INFINITY, "{p:?}");
    // Never a cut-off, even for a target below the exit altitude (the old branch reported
    // the exit altitude itself as the apogee).
    let mut low = cfg;
    low.law.target_orbit_altitude_m = 100_000.0;
    let c = cutoff(&n, &low, &tables.aero);
    assert!(c.vacuum_apogee_altitude_m >= 100_000.0, "{c:?}");
    assert!(!c.reached() && !c.confirmed(), "{c:?}");
    // A finite coast that falls back below the exit is not a cut-off either, whatever the
    // target: its last altitude is reported by `predict`, never taken as an apogee.
    let slow = nav(6_000.0, 0.05, 55_000.0, 6.0e-4, 8_400.0);
    let p = predict(&slow, &low, &tables.aero);
    let c = cutoff(&slow, &low, &tables.aero);
    assert!(!p.exit_reached && p.apogee_altitude_m.is_finite(), "{p:?}");
    assert!(!c.reached() && !c.confirmed(), "{p:?} {c:?}");
}

#[test]
fn coast_step_follows_the_density_time_scale_and_is_total() {
    // Reference-like burnout: 52.8 km, ḣ ≈ 7.3 km/s · sin(0.05): a few seconds.
    let burnout = coast_step_s(52_800.0, 7_300.0 * 0.05, 0.0);
    assert!(burnout > COAST_STEP_S && burnout < 8.0, "{burnout}");
    // Faster climb, shorter step; a climb rate about to change, shorter; level flight that
    // stays level, the longest.
    assert!(coast_step_s(52_800.0, 2.0 * 7_300.0 * 0.05, 0.0) < burnout);
    assert!(coast_step_s(52_800.0, 7_300.0 * 0.05, 5.0) < burnout);
    assert!(coast_step_s(52_800.0, 0.0, 20.0) < COAST_MAX_STEP_S);
    assert_eq!(coast_step_s(52_800.0, 0.0, 0.0), COAST_MAX_STEP_S);
    assert_eq!(coast_step_s(52_800.0, 1e6, 0.0), COAST_STEP_S);
    // Symmetric in the signs (a descending start); clamped outside the profile.
    assert_eq!(
        coast_step_s(60_000.0, -300.0, -1.0),
        coast_step_s(60_000.0, 300.0, 1.0)
    );
    for (h, hd, hdd) in [
        (f64::NAN, 300.0, 0.0),
        (60_000.0, f64::NAN, 0.0),
        (60_000.0, 300.0, f64::NAN),
        (f64::INFINITY, 1.0, f64::INFINITY),
        (f64::NEG_INFINITY, f64::INFINITY, 0.0),
        (-1e9, 300.0, 1.0),
        (1e9, 300.0, 1.0),
    ] {
        let dt = coast_step_s(h, hd, hdd);
        assert!(
            (COAST_STEP_S..=COAST_MAX_STEP_S).contains(&dt),
            "{h} {hd} {hdd}: {dt}"
        );
    }
}
