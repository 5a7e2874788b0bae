//! Plant tests: conservation with thrust and drag off, RK4 order, state helpers.

use super::*;
use crate::physics::rocket::RocketEngine;
use guidance_core::Phase;

fn ballistic_vehicle() -> TruthVehicle {
    TruthVehicle {
        reference_area_m2: 0.0, // drag and lift off
        turboramjet_inlet_area_m2: 1.0,
        ramscramjet_inlet_area_m2: 1.0,
        rocket: RocketPerformance::new(RocketEngine::reference(0.1, 60.0)),
    }
}

fn off() -> Command {
    Command {
        tick: 0,
        phase: Phase::Coast,
        alpha_rad: 0.0,
        turboramjet_throttle: 0.0,
        ramscramjet_throttle: 0.0,
        rocket_on: false,
        time_tag_periods: 0.0,
        faults: guidance_core::Faults::empty(),
        telemetry: guidance_core::Telemetry::default(),
    }
}

fn y0() -> PlantState {
    PlantState::initial(7500.0, 0.05, 100_000.0, 1000.0)
}

fn invariants(y: &PlantState, p: &Planet) -> (f64, f64) {
    let r = p.radius_m + y.altitude_m;
    let vr = y.speed_m_s * y.gamma_rad.sin();
    let vt = y.speed_m_s * y.gamma_rad.cos() + p.omega_rad_s * r;
    (0.5 * (vr * vr + vt * vt) - p.mu_m3_s2 / r, r * vt)
}

fn coast(dt: f64, t_end: f64) -> PlantState {
    let vehicle = ballistic_vehicle();
    let tables = guidance_core::reference::tables().unwrap();
    let planet = Planet::EARTH;
    let mut plant = Plant::new(&vehicle, &tables, &planet);
    let mut y = y0();
    let n = (t_end / dt).round() as usize;
    for _ in 0..n {
        y = plant.rk4(&y, &off(), dt);
    }
    y
}

#[test]
fn energy_and_angular_momentum_conserved_with_thrust_and_drag_off() {
    let p = Planet::EARTH;
    let (e0, h0) = invariants(&y0(), &p);
    let y = coast(0.2, 2000.0);
    let (e1, h1) = invariants(&y, &p);
    assert!(((e1 - e0) / e0).abs() < 1e-9, "energy {e0} -> {e1}");
    assert!(
        ((h1 - h0) / h0).abs() < 1e-9,
        "angular momentum {h0} -> {h1}"
    );
}

#[test]
fn rk4_is_fourth_order() {
    // Error against a fine reference falls 16x per halving of the step.
    let reference = coast(0.25, 1000.0);
    let e = |dt: f64| {
        let y = coast(dt, 1000.0);
        (y.altitude_m - reference.altitude_m).abs()
            + 1e3 * (y.gamma_rad - reference.gamma_rad).abs()
    };
    let (e1, e2) = (e(8.0), e(4.0));
    let ratio = e1 / e2;
    assert!(
        ratio > 12.0 && ratio < 20.0,
        "error ratio {ratio} ({e1} / {e2})"
    );
}

#[test]
fn state_array_round_trip_and_helpers_are_componentwise() {
    let a: [f64; PlantState::LEN] = core::array::from_fn(|i| i as f64 + 0.5);
    let y = PlantState::from_array(a);
    assert_eq!(y.to_array(), a);
    assert_eq!(y.speed_m_s, 0.5);
    assert_eq!(y.effective_dv_m_s, 8.5);
    let k = PlantState::from_array([1.0; PlantState::LEN]);
    let z = y.add_scaled(&k, 2.0).to_array();
    let w = y.add(&k).to_array();
    for i in 0..PlantState::LEN {
        assert_eq!(z[i], a[i] + 2.0 * 1.0);
        assert_eq!(w[i], a[i] + 1.0);
    }
    assert!(y.is_finite());
    let mut bad = y;
    bad.lox_used_kg = f64::NAN;
    assert!(!bad.is_finite());
}

#[test]
fn rocket_on_gives_finite_rates_thrust_as_impulse_rate_and_mass_loss() {
    let vehicle = TruthVehicle {
        reference_area_m2: 500.0,
        ..ballistic_vehicle()
    };
    let tables = guidance_core::reference::tables().unwrap();
    let planet = Planet::EARTH;
    let mut plant = Plant::new(&vehicle, &tables, &planet);
    let mut c = off();
    c.alpha_rad = 0.05;
    c.rocket_on = true;
    let y = PlantState::initial(2000.0, 0.02, 30_000.0, 300_000.0);
    let ev = plant.eval(&y, &c);
    assert!(ev.rates.is_finite());
    assert!(ev.rocket_thrust_n > 0.0);
    assert_eq!(ev.rates.impulse_n_s, ev.rocket_thrust_n);
    assert!(ev.rates.mass_kg < 0.0);
}

#[test]
fn air_breather_fuel_flow_uses_the_part_throttle_isp_ratio() {
    let vehicle = TruthVehicle {
        reference_area_m2: 400.0,
        turboramjet_inlet_area_m2: 6.0,
        ramscramjet_inlet_area_m2: 24.0,
        rocket: RocketPerformance::new(RocketEngine::reference(0.1, 60.0)),
    };
    let tables = guidance_core::reference::tables().unwrap();
    let planet = Planet::EARTH;
    let mut plant = Plant::new(&vehicle, &tables, &planet);
    let h = 25_000.0;
    let air = us76(h);
    let y = PlantState::initial(6.0 * air.speed_of_sound_m_s, 0.0, h, 300_000.0);
    let isp_1 = tables.ramscramjet.lookup(&mut Cursor::new(), 6.0).values[1];
    let x1 = heat_release_parameter(stagnation_temperature_k(air.temperature_k, 6.0));
    assert!(x1 > 1.0 && x1 < 2.0, "{x1}");
    let mut flow = |phi: f64| {
        let mut c = off();
        c.phase = Phase::Cruise;
        c.ramscramjet_throttle = phi;
        let e = plant.eval(&y, &c);
        (e.ramscramjet_thrust_n, e.rates.lh2_used_kg)
    };
    let (t1, m1) = flow(1.0);
    let (th, mh) = flow(0.5);
    assert!((th - 0.5 * t1).abs() <= 1e-9 * t1, "thrust stays φ·T_full");
    assert!((m1 - t1 / (planet.g0_m_s2 * isp_1)).abs() <= 1e-12 * m1);
    let r = isp_throttle_ratio(0.5, x1);
    assert!(r > 1.05 && r < 1.3, "{r}");
    assert!((mh - th / (planet.g0_m_s2 * (isp_1 * r))).abs() <= 1e-12 * mh);
    assert!(mh < 0.5 * m1, "lean burning saves fuel");
}
