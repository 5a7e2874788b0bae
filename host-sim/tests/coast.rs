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
    // The onboard cut-off aims at 400 km through the sliced predictor's Δ model (issue 12);
    // the full prediction at burnout (`predicted_apogee_km`) shows the model's error there,
    // measured −105 m (the direct predictor before: +0.001 km), and the flown apogee is within
    // 10 m of that prediction (the predictor flies the plant's coast: closed-inlet drag, US76
    // density ratio at 1-km nodes, coast attitude from the cut-off on; issue 9 integration):
    // inside the 1 km band.
    let predicted = s.predicted_apogee_km.unwrap();
    assert!((predicted - 400.0).abs() < 0.5, "{predicted}");
    assert!(
        (s.apogee_reached_km - predicted).abs() < 0.01,
        "{} vs {predicted}",
        s.apogee_reached_km
    );
    assert!(
        (s.apogee_reached_km - 400.0).abs() < 0.5,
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
    // THR 31 lights the rocket early: the burnout comes at ~52 km and high q, nearly level;
    // the apogee is missed and reported as such, outside the ±10 km band. (Issue 11's merge: THR
    // 32, the value before it, now ends in a failed flight.) Issue 12's sliced predictor cuts
    // off only on a self-consistent prediction (crate::coast); at this near-level, high-drag
    // burnout its V* guesses converge late, so the cut-off comes late and the miss is larger
    // (measured 2,429.6 km; the direct predictor: 486.8 km; THR 30: 400.81 km before, now missed
    // too, known issue).
    assert_eq!(s.status, MissionStatus::ApogeeMissed);
    assert!(s.failure.is_none(), "{:?}", s.failure);
    assert!(
        (410.0..5000.0).contains(&s.apogee_reached_km),
        "{}",
        s.apogee_reached_km
    );
}

/// The kernel's closed-form predicate against the full predictor on the reference flight: at
/// every armed step from 50 km of vacuum apogee below the target to the cut-off, the apogee a
/// cut-off at that step would reach by [`guidance_core::coast::predict`] (its own RK4, 4 steps
/// per density e-folding), from the state the Δ model says cuts off there (the input's
/// altitude, flight-path angle and air at the speed whose vacuum apogee is `target + Δ`).
/// Measured (issue 12): 22 steps, errors −60 to −121 m (−106 m at the cut-off tick).
#[test]
fn the_sliced_predictors_delta_model_tracks_the_full_predictor_to_the_cut_off() {
    let (n, worst) = delta_model_errors(&[]);
    // The steps from 50 km of vacuum apogee below the target to the cut-off (about 20).
    assert!(n >= 5, "{n}");
    // The apogee accuracy the cut-off is held to here: ±1 km (the mission's `orbit` band is
    // ±10 km since the insertion ends in the target orbit; this test keeps the tighter bound).
    assert!(worst < 1_000.0, "{worst}");
}

/// The steps compared and the worst apogee error (m) of
/// `the_sliced_predictors_delta_model_tracks_the_full_predictor_to_the_cut_off` for the
/// reference mission with `sets`.
fn delta_model_errors(sets: &[&str]) -> (usize, f64) {
    use guidance_core::{coast, Command, Guidance, NavInput, Phase};
    use host_sim::mission::evaluate::{calibrated_tables, flight_setup};
    use host_sim::mission::flight::{fly_with, kernel_for, GuidanceLink, LinkLost};
    struct Log {
        k: Guidance,
        steps: Vec<(NavInput, coast::CoastPredictor)>,
        cut: bool,
    }
    impl GuidanceLink for Log {
        fn step(&mut self, nav: &NavInput) -> Result<Command, LinkLost> {
            // The predictor state the kernel decides this step with (before its advance).
            let before = *self.k.state().predictor();
            let c = self.k.step(nav);
            // Armed steps, and the cut-off step (its command is already the coast command).
            let armed = before.running() || before.newest().is_some();
            if armed && !self.cut {
                self.steps.push((*nav, before));
            }
            self.cut |= c.phase == Phase::Coast;
            Ok(c)
        }
    }
    let m = mission(sets);
    let s = evaluate(&m, false).summary;
    let raw = guidance_core::reference::tables().unwrap();
    let setup = flight_setup(&m, &calibrated_tables(&m, &raw), s.vehicle_scale, false);
    let mut log = Log {
        k: kernel_for(&setup).unwrap(),
        steps: vec![],
        cut: false,
    };
    let t = fly_with(&setup, &mut log);
    assert!(t.failure.is_none(), "{:?}", t.failure);
    let target = setup.guidance.law.target_orbit_altitude_m;
    let mut worst = 0.0f64;
    let mut n = 0;
    for (nav, p) in &log.steps {
        let c = p.cutoff(nav, nav.tick as f64, &setup.guidance);
        if c.vacuum_apogee_altitude_m < target - 50_000.0 || p.newest().is_none() {
            continue;
        }
        let Some(d) = p.delta_m(nav, nav.tick as f64, &setup.guidance) else {
            continue;
        };
        // The full prediction from the state a cut-off at this tick would have: this input's
        // altitude, flight-path angle and air, at the speed whose vacuum apogee is the target
        // plus the modelled Δ (where `vacuum − Δ = target`).
        let pl = setup.guidance.planet;
        let v = coast::speed_for_apogee_m_s(
            nav.gamma_rad.sin(),
            nav.gamma_rad.cos(),
            pl.radius_m + nav.altitude_m,
            pl.radius_m + target + d,
            pl.omega_rad_s,
            pl.mu_m3_s2,
        );
        let r = v / nav.speed_m_s;
        let at_cut = NavInput {
            speed_m_s: v,
            q_pa: nav.q_pa * r * r,
            mach: nav.mach * r,
            ..*nav
        };
        let full = coast::predict(&at_cut, &setup.guidance, &setup.tables.aero);
        assert!(full.exit_reached);
        let err = full.apogee_altitude_m - target;
        println!(
            "tick {} vac {:.0} m  Δ model {:.0} m  apogee of a cut-off here {:.0} m  error {:+.0} m  samples {:?} {:?}",
            nav.tick,
            c.vacuum_apogee_altitude_m,
            d,
            full.apogee_altitude_m,
            err,
            p.newest().map(|s| (s.tick, s.delta_m as i64)),
            p.older().map(|s| (s.tick, s.delta_m as i64)),
        );
        worst = worst.max(err.abs());
        n += 1;
    }
    println!("{n} steps, worst |error| {worst:.0} m");
    (n, worst)
}
