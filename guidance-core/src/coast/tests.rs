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

#[test]
fn speed_for_apogee_inverts_the_kepler_apogee() {
    let p = reference::config().planet;
    for (g, h, ra_alt) in [
        (0.02, 57_000.0, 468_000.0),
        (0.0, 50_000.0, 400_000.0),
        (-0.01, 45_000.0, 1_000_000.0),
    ] {
        let r = p.radius_m + h;
        let v = speed_for_apogee_m_s(
            math::sin(g),
            math::cos(g),
            r,
            p.radius_m + ra_alt,
            p.omega_rad_s,
            p.mu_m3_s2,
        );
        let back = orbit::apogee_radius_m(v, g, r, p.omega_rad_s, p.mu_m3_s2) - p.radius_m;
        assert!((back - ra_alt).abs() < 1e-3, "{g} {h}: {v} m/s -> {back} m");
    }
    // No orbit through an apogee below the state: NaN, never a panic.
    let v = speed_for_apogee_m_s(0.0, 1.0, p.radius_m + 1e5, p.radius_m, p.omega_rad_s, 1.0);
    assert!(v.is_nan(), "{v}");
}

/// Steps the predictor at `n` (same input, ticks 1, 2, …) until it holds a consistent newest
/// prediction; the number of steps.
fn prime(p: &mut CoastPredictor, n: &NavInput, cfg: &GuidanceConfig, aero: &AeroTable) -> u64 {
    let mut t = 0;
    while !p.newest().is_some_and(|s| s.consistent()) {
        t += 1;
        assert!(t < 400, "a consistent prediction within 400 steps: {p:?}");
        p.step(&NavInput { tick: t, ..*n }, cfg, aero);
    }
    t
}

#[test]
fn sliced_prediction_matches_the_direct_predictor_from_its_start_state() {
    let cfg = reference::config();
    let tables = reference::tables().unwrap();
    // A reference-like burnout input, its vacuum apogee far below the target's Δ.
    let n = nav(7_300.0, 0.025, 57_000.0, 4.3e-4, 7_300.0);
    let mut p = CoastPredictor::new();
    // The first step only starts it (bounded slice: a prediction spans several steps).
    p.step(&n, &cfg, &tables.aero);
    assert!(p.running() && p.newest().is_none());
    let steps = prime(&mut p, &n, &cfg, &tables.aero);
    let s = p.newest().unwrap();
    // The direct predictor from the same V* start state (4 steps per e-fold, ≤ 32-s steps).
    let pl = cfg.planet;
    let ra = pl.radius_m + cfg.law.target_orbit_altitude_m + s.guess_m;
    let v = speed_for_apogee_m_s(
        math::sin(n.gamma_rad),
        math::cos(n.gamma_rad),
        pl.radius_m + n.altitude_m,
        ra,
        pl.omega_rad_s,
        pl.mu_m3_s2,
    );
    let r = v / n.speed_m_s;
    let star = NavInput {
        speed_m_s: v,
        q_pa: n.q_pa * r * r,
        mach: n.mach * r,
        ..n
    };
    let full = predict(&star, &cfg, &tables.aero);
    let delta_full = cfg.law.target_orbit_altitude_m + s.guess_m - full.apogee_altitude_m;
    println!(
        "{steps} steps: sliced Δ {} m, direct Δ {delta_full} m",
        s.delta_m
    );
    assert!(full.exit_reached);
    assert!(s.delta_m > 10_000.0, "{s:?}");
    assert!(
        (s.delta_m - delta_full).abs() < 150.0,
        "{s:?} vs {delta_full}"
    );
    // Deterministic: a second predictor fed the same inputs holds the same bits.
    let mut q = CoastPredictor::new();
    q.step(&n, &cfg, &tables.aero);
    prime(&mut q, &n, &cfg, &tables.aero);
    assert_eq!(p, q);
}

#[test]
fn sliced_predicate_never_fires_without_a_prediction_and_is_total() {
    let cfg = reference::config();
    let tables = reference::tables().unwrap();
    let fast = nav(7_900.0, 0.02, 80_000.0, 1.0e-6, 7_000.0);
    let p = CoastPredictor::new();
    let c = p.cutoff(&fast, 1.0, &cfg);
    assert!(c.vacuum_apogee_altitude_m > cfg.law.target_orbit_altitude_m);
    assert_eq!(c.predicted_apogee_altitude_m, f64::NEG_INFINITY);
    assert!(!c.reached() && !c.confirmed());
    // After a consistent prediction the same input cuts off.
    let mut p = CoastPredictor::new();
    let t = prime(&mut p, &fast, &cfg, &tables.aero);
    assert!(p.cutoff(&fast, t as f64, &cfg).reached());
    // Garbage in: no panic, no cut-off, the state stays usable.
    for bad in [f64::NAN, f64::INFINITY, -1.0, 0.0] {
        let mut q = p;
        let g = NavInput {
            speed_m_s: bad,
            gamma_rad: bad,
            q_pa: bad,
            mass_kg: bad,
            ..fast
        };
        for k in 0..50 {
            let c = q.step(&NavInput { tick: t + k, ..g }, &cfg, &tables.aero);
            assert!(!c.reached(), "{bad}: {c:?}");
        }
        let c = q.cutoff(&fast, (t + 50) as f64, &cfg);
        assert!(!c.predicted_apogee_altitude_m.is_nan(), "{bad}: {c:?}");
    }
}
