//! Kernel tests: phase laws against the point-mass equations, transitions, totality, the
//! per-phase parity pins.

use super::*;
use crate::model::{self, rates, FlightCondition, ForceModel};
use crate::phase::Previous;
use crate::reference::config;
use crate::schedule;
use proptest::prelude::*;

fn nav(tick: u64, v: f64, gamma: f64, h: f64, m: f64, q: f64) -> NavInput {
    // air data for an isothermal-ish stratosphere: a = 295 m/s, H = 6500 m
    NavInput {
        tick,
        speed_m_s: v,
        gamma_rad: gamma,
        altitude_m: h,
        range_m: 0.0,
        mass_kg: m,
        mach: v / 295.07,
        q_pa: q,
        static_pressure_pa: 2.0 * q / (1.4 * (v / 295.07) * (v / 295.07)),
        density_scale_height_m: 6500.0,
    }
}

fn kernel() -> Guidance {
    Guidance::with_reference_tables(config()).unwrap()
}

/// As if `n` had been the previous accepted input (full throttle, apogee at the target): the
/// persistence rule of `crate::phase` then lets a trigger fire on the next input.
fn seed_previous(g: &mut Guidance, n: &NavInput) {
    g.state.previous = Some(Previous {
        q_pa: n.q_pa,
        mach: n.mach,
        phi: 1.0,
        ab_thrust_to_weight_pct: 30.0,
        apogee_altitude_m: 400_000.0,
        speed_m_s: n.speed_m_s,
        mass_kg: n.mass_kg,
        pitch_rad: 0.0,
        gamma_rad: n.gamma_rad,
        tick: n.tick.saturating_sub(1),
    });
}

/// Rebuild the force model the kernel used, from its own tables, to check a command.
fn replay(g: &mut Guidance, n: &NavInput, c: &Command) -> model::Rates {
    let cfg = *g.config();
    let s = g.tables.sample_at(n.mach, n.speed_m_s);
    let ab = if c.turboramjet_throttle > 0.0
        || (c.phase <= Phase::Cruise && n.mach < cfg.law.mach_switch)
    {
        s.trj_ct * n.q_pa * cfg.design.turboramjet_inlet_area_m2
    } else {
        s.sj_ct * n.q_pa * cfg.design.ramscramjet_inlet_area_m2
    };
    let phi = c.turboramjet_throttle + c.ramscramjet_throttle;
    let fc = FlightCondition {
        speed_m_s: n.speed_m_s,
        gamma_rad: n.gamma_rad,
        radius_m: cfg.planet.radius_m + n.altitude_m,
        mass_kg: n.mass_kg,
        q_pa: n.q_pa,
        mu_m3_s2: cfg.planet.mu_m3_s2,
        omega_rad_s: cfg.planet.omega_rad_s,
    };
    let fm = ForceModel {
        aero: s.aero,
        reference_area_m2: cfg.vehicle.reference_area_m2,
        ab_full_thrust_n: ab,
        rocket_thrust_n: c.telemetry.rocket_thrust_est_n,
    };
    rates(&fc, &fm, c.alpha_rad, phi)
}

#[test]
fn state_size_is_a_small_compile_time_constant() {
    assert_eq!(GUIDANCE_STATE_BYTES, core::mem::size_of::<Guidance>());
    println!("GUIDANCE_STATE_BYTES = {GUIDANCE_STATE_BYTES}");
}

#[test]
fn initial_ascent_command_gives_commanded_rates() {
    let mut g = kernel();
    let n = nav(1, 200.0, 0.02, 1000.0, 416_000.0, 22_000.0);
    let c = g.step(&n);
    assert_eq!(c.phase, Phase::InitialAscent);
    assert!(!c.faults.contains(Faults::SOLVE_FALLBACK));
    let r = replay(&mut g, &n, &c);
    if c.telemetry.solve_status == 1 {
        assert!(
            (r.gamma_dot_rad_s - 1.18e-3).abs() < 1e-9,
            "{}",
            r.gamma_dot_rad_s
        );
        assert!((r.v_dot_m_s2 - c.telemetry.v_dot_cmd_m_s2).abs() < 1e-7);
        assert!(c.turboramjet_throttle > 0.0 && c.turboramjet_throttle < 1.0);
    } else {
        assert_eq!(c.telemetry.solve_status, 2);
        assert!((r.gamma_dot_rad_s - 1.18e-3).abs() < 1e-9);
    }
}

#[test]
fn initial_ascent_ends_when_phi_saturates() {
    let mut g = kernel();
    // low thrust available: saturates immediately
    let n = nav(1, 400.0, 0.1, 5000.0, 416_000.0, 40_000.0);
    let c = g.step(&n);
    assert_eq!(c.phase, Phase::InitialAscent);
    assert_eq!(c.turboramjet_throttle, 1.0);
    assert_eq!(c.telemetry.solve_status, 2);
    assert_eq!(g.phase(), Phase::Cruise);
}

/// The cruise throttle the law should pick at `n` from α_prev (drag at the current α).
fn expected_cruise_throttle(g: &mut Guidance, n: &NavInput, alpha_prev: f64) -> f64 {
    let cfg = *g.config();
    let s = g.tables.sample(n.mach);
    let t_full = s.sj_ct * n.q_pa * cfg.design.ramscramjet_inlet_area_m2;
    let drag = n.q_pa * cfg.vehicle.reference_area_m2 * s.aero.cd(s.aero.cl(alpha_prev));
    let t0 = model::static_temperature_from_air_data_k(n.static_pressure_pa, n.q_pa, n.speed_m_s);
    let x1 = model::heat_release_parameter(model::stagnation_temperature_k(t0, n.mach));
    crate::law::cruise_throttle(drag, t_full, x1, cfg.law.phi_min)
}

#[test]
fn cruise_scramjet_throttle_maximizes_effective_isp_and_alpha_holds_q() {
    // A small reference area: drag ≪ full thrust, so lean burning pays (φ < 1).
    let mut cfg = config();
    cfg.vehicle.reference_area_m2 = 60.0;
    let mut g = Guidance::with_reference_tables(cfg).unwrap();
    g.state.phase = Phase::Cruise;
    let n = nav(1, 4.0 * 295.07, 0.0, 25_000.0, 60_000.0, 90_000.0);
    seed_previous(&mut g, &n);
    let alpha_prev = g.state.last.alpha_rad;
    let want = expected_cruise_throttle(&mut g, &n, alpha_prev);
    let c = g.step(&n);
    assert_eq!(c.turboramjet_throttle, 0.0, "switched at Mach 3");
    assert!(want > 0.0 && want < 1.0, "{want}");
    assert_eq!(c.ramscramjet_throttle, want);
    assert_eq!(c.telemetry.solve_status, 1);
    assert!(!g.state.sj_saturated);
    let r = replay(&mut g, &n, &c);
    assert!((r.gamma_dot_rad_s - c.telemetry.gamma_dot_cmd_rad_s).abs() < 1e-9);
    assert!((r.v_dot_m_s2 - c.telemetry.v_dot_cmd_m_s2).abs() < 1e-9);
}

#[test]
fn cruise_scramjet_saturates_when_drag_is_large_against_full_thrust_then_stays() {
    let mut g = kernel();
    g.state.phase = Phase::Cruise;
    // S = 450 m² against 24 m² of inlet at M 4: D/T_full ≈ 0.8, far above w/(2(1+w)) ≈ 0.27.
    let n = nav(1, 4.0 * 295.07, 0.0, 25_000.0, 380_000.0, 90_000.0);
    seed_previous(&mut g, &n);
    let alpha_prev = g.state.last.alpha_rad;
    assert_eq!(expected_cruise_throttle(&mut g, &n, alpha_prev), 1.0);
    let c = g.step(&n);
    assert_eq!(c.ramscramjet_throttle, 1.0);
    assert_eq!(c.telemetry.solve_status, 2);
    assert!(!g.state.sj_saturated, "one step does not latch");
    let r = replay(&mut g, &n, &c);
    assert!((r.gamma_dot_rad_s - c.telemetry.gamma_dot_cmd_rad_s).abs() < 1e-9);
    let n = NavInput { tick: 2, ..n };
    let c = g.step(&n);
    assert_eq!(c.ramscramjet_throttle, 1.0);
    assert!(
        g.state.sj_saturated,
        "two consecutive saturating steps latch"
    );
    let r = replay(&mut g, &n, &c);
    assert!((r.gamma_dot_rad_s - c.telemetry.gamma_dot_cmd_rad_s).abs() < 1e-9);
    // latched: full throttle even where the objective alone would throttle back (α alone holds q)
    let mut g2 = {
        let mut cfg = config();
        cfg.vehicle.reference_area_m2 = 60.0;
        Guidance::with_reference_tables(cfg).unwrap()
    };
    g2.state.phase = Phase::Cruise;
    g2.state.sj_saturated = true;
    let n2 = nav(2, 4.0 * 295.07, 0.0, 25_000.0, 60_000.0, 90_000.0);
    seed_previous(&mut g2, &n2);
    let c2 = g2.step(&n2);
    assert_eq!(c2.ramscramjet_throttle, 1.0);
    assert_ne!(
        c2.telemetry.solve_status, 2,
        "saturation is reported once, on its tick"
    );
}

#[test]
fn cruise_ends_at_mach_pull_and_pull_up_holds_gamma_rate() {
    let mut g = kernel();
    g.state.phase = Phase::Cruise;
    g.state.schedule.air_breather = schedule::AirBreather::RamScramjet;
    let v = 14.92 * 295.07;
    let n = nav(1, v, 0.01, 33_000.0, 260_000.0, 90_000.0);
    seed_previous(&mut g, &n);
    let c = g.step(&n);
    assert_eq!(c.phase, Phase::Cruise);
    assert_eq!(g.phase(), Phase::PullUp);
    let n2 = nav(2, v, 0.01, 33_000.0, 260_000.0, 85_000.0);
    let c2 = g.step(&n2);
    assert_eq!(c2.phase, Phase::PullUp);
    assert_eq!(c2.ramscramjet_throttle, 1.0);
    let r = replay(&mut g, &n2, &c2);
    assert!(
        (r.gamma_dot_rad_s - 1.02e-5).abs() < 1e-9,
        "{}",
        r.gamma_dot_rad_s
    );
}

#[test]
fn rocket_ignites_at_thr_and_airbreather_shuts_down_at_q_limit() {
    let mut g = kernel();
    g.state.phase = Phase::PullUp;
    g.state.schedule.air_breather = schedule::AirBreather::RamScramjet;
    let v = 15.5 * 295.07;
    // thrust-to-weight above THR: rocket off
    let c = g.step(&nav(1, v, 0.01, 35_000.0, 250_000.0, 80_000.0));
    assert!(!c.rocket_on);
    // q lower: T/W below 27.277 %; lit once the previous input's T/W was near THR too
    // (persistence), i.e. on the first or the second such input
    g.step(&nav(2, v, 0.01, 40_000.0, 250_000.0, 40_000.0));
    let c = g.step(&nav(3, v, 0.01, 40_000.0, 250_000.0, 40_000.0));
    assert!(
        c.rocket_on,
        "ab T/W {}",
        100.0 * c.telemetry.ab_thrust_est_n / (250_000.0 * 9.80665)
    );
    assert!(c.ramscramjet_throttle > 0.0, "overlap");
    assert_eq!(g.phase(), Phase::PullUp);
    // q below q_ab,min: point E on the second such input (the first follows q = 40 kPa)
    let c = g.step(&nav(4, v, 0.01, 45_000.0, 250_000.0, 9_000.0));
    assert_eq!(c.phase, Phase::PullUp);
    assert_eq!(g.phase(), Phase::PullUp, "one input far below q_ab,min");
    let c = g.step(&nav(5, v, 0.01, 45_000.0, 250_000.0, 9_000.0));
    assert_eq!(c.phase, Phase::PullUp);
    assert_eq!(g.phase(), Phase::OrbitInsertion);
    let c = g.step(&nav(6, v, 0.012, 45_500.0, 249_000.0, 8_000.0));
    assert_eq!(c.phase, Phase::OrbitInsertion);
    assert!(c.rocket_on);
    assert_eq!(c.ramscramjet_throttle, 0.0);
    assert_eq!(c.turboramjet_throttle, 0.0);
}

#[test]
fn insertion_holds_pitch_and_cuts_off_at_target_apogee() {
    let mut g = kernel();
    g.state.phase = Phase::OrbitInsertion;
    g.state.pitch_hold_rad = 0.1;
    let c = g.step(&nav(1, 6000.0, 0.03, 60_000.0, 200_000.0, 100.0));
    assert!((c.alpha_rad + 0.03 - 0.1).abs() < 1e-15);
    assert!(c.rocket_on);
    assert_eq!(g.phase(), Phase::OrbitInsertion);
    // inertial speed for a 400 km apogee from 80 km perigee region: well above
    let c = g.step(&nav(2, 7600.0, 0.02, 80_000.0, 150_000.0, 1.0));
    assert!(c.telemetry.apogee_altitude_m >= 400_000.0);
    // the previous input's apogee was far below the target: one such input does not cut off,
    // neither in the next phase nor in its own command (the host latches a coast command)
    assert_eq!(g.phase(), Phase::OrbitInsertion);
    assert_eq!(c.phase, Phase::OrbitInsertion);
    assert!(c.rocket_on);
    // The cut-off waits for the sliced predictor's first completed prediction (crate::coast).
    let mut t = 3;
    while g.state.predictor.newest().is_none() {
        assert!(t < 100, "a prediction completes within 100 steps");
        let c = g.step(&nav(t, 7600.0, 0.02, 80_000.0, 150_000.0, 1.0));
        assert_eq!(c.phase, Phase::OrbitInsertion);
        assert!(c.rocket_on);
        t += 1;
    }
    let c = g.step(&nav(t, 7600.0, 0.02, 80_000.0, 150_000.0, 1.0));
    assert_eq!(g.phase(), Phase::Coast);
    // The confirming step's own command is already the coast command (no tick of lag).
    assert!(!c.rocket_on);
    assert_eq!(c.phase, Phase::Coast);
    assert_eq!(c.alpha_rad, 0.0);
    let c = g.step(&nav(t + 1, 7600.0, 0.02, 81_000.0, 150_000.0, 1.0));
    assert!(!c.rocket_on);
    assert_eq!(c.phase, Phase::Coast);
}

#[test]
fn invalid_input_holds_last_command_and_flags() {
    let mut g = kernel();
    let good = g.step(&nav(1, 200.0, 0.02, 1000.0, 416_000.0, 22_000.0));
    let mut n = nav(2, f64::NAN, 0.02, 1000.0, 416_000.0, 22_000.0);
    let c = g.step(&n);
    assert_eq!(c.alpha_rad, good.alpha_rad);
    assert!(c.faults.contains(Faults::NONFINITE_INPUT));
    assert!(c.faults.contains(Faults::INPUT_REJECTED));
    n.speed_m_s = 200.0;
    n.mass_kg = -1.0;
    assert!(g.step(&n).faults.contains(Faults::INVALID_MASS));
    let stale = nav(1, 200.0, 0.02, 1000.0, 416_000.0, 22_000.0);
    assert!(g.step(&stale).faults.contains(Faults::TICK_NOT_MONOTONIC));
}

#[test]
fn a_sample_fault_breaks_the_tick_re_anchoring_run() {
    let mut g = kernel();
    let at = |t: u64| nav(t, 200.0, 0.02, 1000.0, 416_000.0, 22_000.0);
    assert!(!g.step(&at(1)).faults.contains(Faults::INPUT_REJECTED));
    let far = 1 + 10 * validate::MAX_TICK_JUMP;
    let mut garbage = at(far + 1);
    garbage.mass_kg = -1.0;
    // tick-bad, garbage, tick-bad, tick-bad: the garbage input broke the run, no re-anchoring
    let c = g.step(&at(far));
    assert!(c
        .faults
        .contains(Faults::TICK_JUMP | Faults::INPUT_REJECTED));
    let c = g.step(&garbage);
    assert!(c
        .faults
        .contains(Faults::INVALID_MASS | Faults::INPUT_REJECTED));
    for t in [far + 2, far + 3] {
        let c = g.step(&at(t));
        assert!(
            c.faults
                .contains(Faults::TICK_JUMP | Faults::INPUT_REJECTED),
            "{c:?}"
        );
        assert_eq!(g.state().last_tick(), Some(1));
    }
    // a third consecutive tick-only rejection completes the run: re-anchored and accepted
    let c = g.step(&at(far + 4));
    assert!(!c.faults.contains(Faults::INPUT_REJECTED), "{c:?}");
    assert_eq!(g.state().last_tick(), Some(far + 4));
}

#[test]
fn identical_inputs_give_identical_bits() {
    let seq: [NavInput; 3] = [
        nav(1, 200.0, 0.02, 1000.0, 416_000.0, 22_000.0),
        nav(2, 201.0, 0.021, 1010.0, 415_990.0, 22_100.0),
        nav(3, 202.0, 0.022, 1020.0, 415_980.0, 22_200.0),
    ];
    let mut a = kernel();
    let mut b = kernel();
    for n in &seq {
        let ca = a.step(n);
        let cb = b.step(n);
        assert_eq!(ca.alpha_rad.to_bits(), cb.alpha_rad.to_bits());
        assert_eq!(
            ca.turboramjet_throttle.to_bits(),
            cb.turboramjet_throttle.to_bits()
        );
    }
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1.0e6f64..1.0e6,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => prop::num::f64::ANY,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn outputs_always_finite_and_within_limits(
        phase in 1u8..=5,
        vals in prop::collection::vec(any_f64(), 9),
        realistic in prop::bool::ANY,
    ) {
        let mut g = kernel();
        g.state.phase = Phase::from_code(phase).unwrap();
        g.state.pitch_hold_rad = 0.1;
        let mut n = NavInput {
            tick: 1, speed_m_s: vals[0], gamma_rad: vals[1], altitude_m: vals[2], range_m: vals[3],
            mass_kg: vals[4], mach: vals[5], q_pa: vals[6], static_pressure_pa: vals[7],
            density_scale_height_m: vals[8],
        };
        if realistic {
            n.speed_m_s = n.speed_m_s.abs() % 8000.0;
            n.mach = n.speed_m_s / 295.0;
            n.q_pa = n.q_pa.abs() % 200_000.0;
            n.mass_kg = n.mass_kg.abs() % 500_000.0;
            n.density_scale_height_m = 6500.0;
            n.static_pressure_pa = 100.0;
        }
        for t in 1..4u64 {
            n.tick = t;
            let c = g.step(&n);
            let l = LawParameters::REFERENCE;
            prop_assert!(c.alpha_rad.is_finite());
            prop_assert!(c.alpha_rad >= l.alpha_min_rad && c.alpha_rad <= l.alpha_max_rad);
            prop_assert!((0.0..=1.0).contains(&c.turboramjet_throttle));
            prop_assert!((0.0..=1.0).contains(&c.ramscramjet_throttle));
            prop_assert!(c.turboramjet_throttle == 0.0 || c.ramscramjet_throttle == 0.0);
            prop_assert!((0.0..=1.0).contains(&c.time_tag_periods), "tag {}", c.time_tag_periods);
            let t = c.telemetry;
            for x in [t.gamma_dot_cmd_rad_s, t.v_dot_cmd_m_s2, t.q_dot_cmd_pa_s, t.ab_thrust_est_n,
                      t.rocket_thrust_est_n, t.apogee_altitude_m, t.pitch_rad] {
                prop_assert!(x.is_finite(), "telemetry {:?}", t);
            }
        }
    }
}

/// FNV-1a 64 over a command's raw bits (a kernel-local digest; the layout host-sim's trajectory
/// digest used before it became word-wise).
fn command_bits_digest(c: &Command) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |b: &[u8]| {
        for x in b {
            h ^= u64::from(*x);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    feed(&c.tick.to_le_bytes());
    feed(&[c.phase.code()]);
    for x in [c.alpha_rad, c.turboramjet_throttle, c.ramscramjet_throttle] {
        feed(&x.to_bits().to_le_bytes());
    }
    feed(&[u8::from(c.rocket_on)]);
    feed(&c.faults.bits().to_le_bytes());
    let t = c.telemetry;
    for x in [
        t.gamma_dot_cmd_rad_s,
        t.v_dot_cmd_m_s2,
        t.q_dot_cmd_pa_s,
        t.ab_thrust_est_n,
        t.rocket_thrust_est_n,
        t.apogee_altitude_m,
        t.pitch_rad,
    ] {
        feed(&x.to_bits().to_le_bytes());
    }
    feed(&t.solve_iterations.to_le_bytes());
    feed(&[t.solve_status]);
    h
}

/// One kernel step per phase on fixed inputs, pinned. If a trajectory golden moves and these do
/// not, the change is in the host; if one of these moves, its phase law (or a table, or the math
/// wrappers — see `tests/parity.rs`) moved. Regenerate by printing `command_bits_digest` of each
/// case, only for a deliberate change of the law.
#[test]
fn parity_kernel_step_per_phase() {
    let cases: [(Phase, NavInput, u64); 5] = [
        (
            Phase::InitialAscent,
            nav(1, 250.0, 0.035, 1000.0, 416_000.0, 34_700.0),
            0x4fad_06e6_7d3f_49c5,
        ),
        (
            Phase::Cruise,
            nav(1, 2.5 * 295.07, 0.01, 15_000.0, 380_000.0, 88_000.0),
            0xc6a7_ba98_7129_aa22,
        ),
        (
            Phase::PullUp,
            nav(1, 14.95 * 295.07, 0.004, 34_000.0, 250_000.0, 89_000.0),
            0xebab_568f_1650_a525,
        ),
        (
            Phase::OrbitInsertion,
            nav(1, 5200.0, 0.01, 45_000.0, 200_000.0, 30_000.0),
            0x4a81_2726_f534_7b48,
        ),
        (
            Phase::Coast,
            nav(1, 7800.0, 0.02, 90_000.0, 150_000.0, 0.1),
            // moved (issue 9 merge, (c)): the coast step's telemetry apogee is the robust
            // element-form orbit::apogee_radius_m (already moved at 93063fd, before the fit).
            0x2850_9ae1_a12e_5637,
        ),
    ];
    let mut moved = Vec::new();
    for (phase, n, pinned) in cases {
        let mut g = kernel();
        g.state.phase = phase;
        if phase >= Phase::PullUp {
            g.state.schedule.air_breather = schedule::AirBreather::RamScramjet;
        }
        g.state.pitch_hold_rad = 0.08;
        let c = g.step(&n);
        assert_eq!(c.phase, phase);
        assert!(!c.faults.contains(Faults::INPUT_REJECTED));
        let d = command_bits_digest(&c);
        if d != pinned {
            moved.push(format!("{phase:?}: 0x{d:016x} (pinned 0x{pinned:016x})"));
        }
    }
    assert!(moved.is_empty(), "kernel step moved in: {moved:?}");
}

/// The handover cruise: the turboramjet's full-throttle V̇ is remembered; after the switch the
/// ram/scramjet is throttled to keep it (2×2 solve), never above the effective-Isp optimum.
#[test]
fn cruise_handover_keeps_the_turboramjet_acceleration_after_the_switch() {
    let mut cfg = config();
    cfg.vehicle.reference_area_m2 = 150.0; // turboramjet margin small, the 2×2 solve interior
    let mut g = Guidance::with_reference_tables(cfg).unwrap();
    g.state.phase = Phase::Cruise;
    // Mach 2.9 on the turboramjet: full throttle, its V̇ remembered.
    let n0 = nav(1, 2.9 * 295.07, 0.0, 20_000.0, 300_000.0, 90_000.0);
    seed_previous(&mut g, &n0);
    let c0 = g.step(&n0);
    assert_eq!(c0.turboramjet_throttle, 1.0);
    assert_eq!(
        g.state.handover.last,
        (n0.mach, c0.telemetry.v_dot_cmd_m_s2)
    );
    // one sample only: the handover acceleration is that sample's
    let a_h = g.state.handover.accel_at_switch_m_s2(3.0);
    assert!(a_h > 0.0, "{a_h}");
    assert_eq!(a_h, c0.telemetry.v_dot_cmd_m_s2);
    // Mach 3.05: switched; the scramjet holds V̇ = a_h below full throttle.
    let n1 = nav(2, 3.05 * 295.07, 0.0, 20_000.0, 300_000.0, 90_000.0);
    let c1 = g.step(&n1);
    assert_eq!(c1.turboramjet_throttle, 0.0, "switched at Mach 3");
    let phi = c1.ramscramjet_throttle;
    assert!(phi > 0.0 && phi < 1.0, "{phi}");
    assert_eq!(c1.telemetry.v_dot_cmd_m_s2, a_h);
    assert_eq!(c1.telemetry.solve_status, 1, "converged");
    let r = replay(&mut g, &n1, &c1);
    assert!(
        (r.v_dot_m_s2 - a_h).abs() < 1e-7,
        "{} vs {a_h}",
        r.v_dot_m_s2
    );
    assert!((r.gamma_dot_rad_s - c1.telemetry.gamma_dot_cmd_rad_s).abs() < 1e-9);
    assert!(phi <= expected_cruise_throttle(&mut g, &n1, c0.alpha_rad) + 1e-12);
    assert!(!g.state.sj_saturated);
    // The fuel-optimal law ignores the handover acceleration: φ = φ*.
    let mut cfg2 = cfg;
    cfg2.law.cruise_throttle = crate::config::CruiseThrottle::MaxEffectiveIsp;
    let mut g2 = Guidance::with_reference_tables(cfg2).unwrap();
    g2.state.phase = Phase::Cruise;
    seed_previous(&mut g2, &n0);
    g2.step(&n0);
    assert_eq!(g2.state.handover.accel_at_switch_m_s2(3.0), a_h);
    let alpha_prev = g2.state.last.alpha_rad;
    let want = expected_cruise_throttle(&mut g2, &n1, alpha_prev);
    let c2 = g2.step(&n1);
    assert_eq!(c2.ramscramjet_throttle, want);
}

/// The handover acceleration grows as (M/M_sw)^n after the switch: n = 0 is a_h itself, n > 0
/// asks for a_h·(M/3)^n (and more throttle at the same state).
#[test]
fn cruise_handover_acceleration_grows_with_the_mach_exponent() {
    let mut cfg = config();
    cfg.vehicle.reference_area_m2 = 150.0;
    let run = |n: f64| {
        let mut c = cfg;
        c.law.cruise_accel_mach_exponent = n;
        let mut g = Guidance::with_reference_tables(c).unwrap();
        g.state.phase = Phase::Cruise;
        g.state.handover.record(2.8, 1.0);
        g.state.handover.record(2.9, 1.2);
        let n1 = nav(1, 3.6 * 295.07, 0.0, 20_000.0, 300_000.0, 90_000.0);
        seed_previous(&mut g, &n1);
        (g.step(&n1), n1.mach)
    };
    let (c0, mach) = run(0.0);
    // a_h = 1.2 + 0.2·(3 − 2.9)/0.1 = 1.4, extrapolated to the switch.
    assert!((c0.telemetry.v_dot_cmd_m_s2 - 1.4).abs() < 1e-12);
    let (c2, _) = run(2.0);
    let want = 1.4 * crate::math::pow(mach / 3.0, 2.0);
    assert_eq!(c2.telemetry.v_dot_cmd_m_s2, want);
    assert!(c2.ramscramjet_throttle > c0.ramscramjet_throttle);
    assert!(c2.ramscramjet_throttle < 1.0, "{}", c2.ramscramjet_throttle);
}

/// With a handover acceleration the scramjet cannot give, φ saturates and latches.
#[test]
fn cruise_handover_saturates_and_latches_when_the_scramjet_cannot_keep_up() {
    let mut g = kernel();
    g.state.phase = Phase::Cruise;
    g.state.handover.record(2.99, 50.0);
    let n = nav(1, 4.0 * 295.07, 0.0, 25_000.0, 300_000.0, 90_000.0);
    seed_previous(&mut g, &n);
    let c = g.step(&n);
    assert_eq!(c.ramscramjet_throttle, 1.0);
    assert!(!g.state.sj_saturated);
    let c = g.step(&NavInput { tick: 2, ..n });
    assert_eq!(c.ramscramjet_throttle, 1.0);
    assert!(g.state.sj_saturated);
}

/// Never above φ*: a handover acceleration the scramjet cannot give while lean burning pays
/// (φ* < 1) flies φ*, not full throttle, and does not latch.
#[test]
fn cruise_handover_never_exceeds_the_effective_isp_optimum() {
    let mut cfg = config();
    cfg.vehicle.reference_area_m2 = 60.0;
    let mut g = Guidance::with_reference_tables(cfg).unwrap();
    g.state.phase = Phase::Cruise;
    g.state.handover.record(2.99, 50.0);
    let n = nav(1, 4.0 * 295.07, 0.0, 25_000.0, 60_000.0, 90_000.0);
    seed_previous(&mut g, &n);
    let alpha_prev = g.state.last.alpha_rad;
    let want = expected_cruise_throttle(&mut g, &n, alpha_prev);
    assert!(want < 1.0, "{want}");
    for t in 1..4 {
        let nt = NavInput { tick: t, ..n };
        let alpha_prev = g.state.last.alpha_rad;
        let want = expected_cruise_throttle(&mut g, &nt, alpha_prev);
        let c = g.step(&nt);
        assert!(
            c.ramscramjet_throttle <= want + 1e-12,
            "{} > {want}",
            c.ramscramjet_throttle
        );
    }
    assert!(!g.state.sj_saturated);
}

/// One outlying input that makes φ* = 1 (a huge q) does not latch the saturation.
#[test]
fn one_outlier_does_not_latch_the_cruise_saturation() {
    let mut cfg = config();
    cfg.vehicle.reference_area_m2 = 60.0;
    let mut g = Guidance::with_reference_tables(cfg).unwrap();
    g.state.phase = Phase::Cruise;
    let n = nav(1, 4.0 * 295.07, 0.0, 25_000.0, 60_000.0, 90_000.0);
    seed_previous(&mut g, &n);
    g.step(&n);
    assert!(!g.state.sj_saturated);
    // S = 450 m² state for one step: force the saturating branch with a handover it can't give
    g.state.handover.record(2.99, 50.0);
    let heavy = nav(2, 4.0 * 295.07, 0.0, 25_000.0, 380_000.0, 90_000.0);
    let mut g2 = g.clone();
    g2.step(&heavy);
    let _ = g2.step(&NavInput { tick: 3, ..n });
    assert!(
        !g2.state.sj_saturated,
        "a lone saturating step does not latch"
    );
}

/// The handover acceleration is the last two turboramjet samples extrapolated to the switch
/// Mach, so it does not depend on where the last tick falls (smooth payload).
#[test]
fn handover_acceleration_is_extrapolated_to_the_switch_mach() {
    let mut h = laws::Handover::default();
    assert_eq!(h.accel_at_switch_m_s2(3.0), 0.0);
    h.record(2.990, 1.10);
    assert_eq!(h.accel_at_switch_m_s2(3.0), 1.10, "one sample");
    h.record(2.995, 1.09);
    // slope −2 per Mach: at Mach 3.0 the value is 1.08
    assert!((h.accel_at_switch_m_s2(3.0) - 1.08).abs() < 1e-12);
    // the same line sampled at other ticks gives the same handover value
    let line = |m: f64| 1.09 + (m - 2.995) * (-2.0);
    let mut g = laws::Handover::default();
    g.record(2.9925, line(2.9925));
    g.record(2.9975, line(2.9975));
    let a = g.accel_at_switch_m_s2(3.0);
    assert!((a - 1.08).abs() < 1e-12, "{a}");
    assert!((a - h.accel_at_switch_m_s2(3.0)).abs() < 1e-12);
    h.record(f64::NAN, 3.0);
    assert!(
        (h.accel_at_switch_m_s2(3.0) - 1.08).abs() < 1e-12,
        "NaN not recorded"
    );
    // a far extrapolation is clamped (r ≤ 2)
    assert!((h.accel_at_switch_m_s2(10.0) - (1.09 - 0.01 * 2.0)).abs() < 1e-12);
}

/// The reference fixture with the flight-path feedback of the mission switched on.
fn feedback_kernel(tau_track_s: f64, tau_bias_s: f64) -> Guidance {
    let mut cfg = config();
    cfg.law.tau_gamma_track_s = tau_track_s;
    cfg.law.tau_gamma_dot_bias_s = tau_bias_s;
    Guidance::with_reference_tables(cfg).unwrap()
}

#[test]
fn gamma_tracking_off_is_the_open_loop_law_bit_for_bit() {
    // τ_track = τ_δ = 0 is the fixture: same bits as a kernel whose config never had them.
    let mut a = kernel();
    let mut b = feedback_kernel(0.0, 0.0);
    for k in 1..40u64 {
        let n = nav(
            k,
            250.0 + k as f64,
            0.035 - 1e-4 * k as f64,
            1000.0,
            416_000.0,
            35_000.0,
        );
        assert_eq!(
            command_bits_digest(&a.step(&n)),
            command_bits_digest(&b.step(&n))
        );
    }
}

#[test]
fn gamma_tracking_corrects_a_sinking_initial_ascent() {
    // The measured γ falls behind the reference γ_entry + γ̇_ascent·t (a lift deficit): the
    // tracked law asks for more than γ̇_ascent, by (γ_ref − γ)/τ.
    let tau = 10.0;
    let law = LawParameters {
        tau_gamma_track_s: tau,
        ..LawParameters::REFERENCE
    };
    let rate = 1.18e-3;
    let mut t = laws::GammaTrack::default();
    let gamma0 = 0.02;
    let n1 = nav(7, 200.0, gamma0, 1000.0, 416_000.0, 22_000.0);
    // On the entry step the reference is the measured γ: no correction.
    let c1 = t.rate_command_rad_s(
        Phase::InitialAscent,
        Phase::InitialAscent,
        rate,
        &n1,
        &law,
        laws::PhaseEntry::default(),
    );
    assert_eq!(c1, rate);
    // 50 ticks (10 s) later γ has not moved: γ_ref − γ = 1.18e-3·10 s.
    let n2 = nav(57, 200.5, gamma0, 1000.0, 416_000.0, 22_050.0);
    let c2 = t.rate_command_rad_s(
        Phase::InitialAscent,
        Phase::InitialAscent,
        rate,
        &n2,
        &law,
        laws::PhaseEntry::default(),
    );
    let expected = rate + rate * 10.0 / tau;
    assert!((c2 - expected).abs() < 1e-12, "{c2} vs {expected}");
    // Another phase is not tracked; the pull-up latches its own reference on its first input.
    assert_eq!(
        t.rate_command_rad_s(
            Phase::Cruise,
            Phase::PullUp,
            1.02e-5,
            &n2,
            &law,
            laws::PhaseEntry::default()
        ),
        1.02e-5
    );
    let n3 = nav(90, 4400.0, 0.001, 33_000.0, 260_000.0, 88_000.0);
    assert_eq!(
        t.rate_command_rad_s(
            Phase::PullUp,
            Phase::PullUp,
            1.02e-5,
            &n3,
            &law,
            laws::PhaseEntry::default()
        ),
        1.02e-5
    );
    // In the kernel: a tracked kernel's first command equals the open-loop one.
    let n = nav(1, 200.0, 0.02, 1000.0, 416_000.0, 22_000.0);
    let mut a = kernel();
    let mut b = feedback_kernel(tau, 30.0);
    assert_eq!(
        command_bits_digest(&a.step(&n)),
        command_bits_digest(&b.step(&n))
    );
}

#[test]
fn gamma_tracking_correction_is_bounded() {
    let tau = 10.0;
    let mut g = feedback_kernel(tau, 0.0);
    let l = g.config().law;
    let _ = g.step(&nav(1, 250.0, 0.035, 1000.0, 416_000.0, 35_000.0));
    // Far below the reference: the correction saturates at γ_q,max/τ.
    let c = g.step(&nav(2, 250.0, -0.5, 1000.0, 416_000.0, 35_000.0));
    let bound = l.gamma_q_max_rad / tau;
    assert!(c.telemetry.gamma_dot_cmd_rad_s <= 1.18e-3 + bound + 1e-15);
    assert!(c.telemetry.gamma_dot_cmd_rad_s.is_finite());
}

#[test]
fn gamma_dot_bias_estimate_learns_a_constant_model_error() {
    // A plant whose γ̇ is always the model's minus 4e-4 rad/s (a lift deficit): the estimate
    // converges to −4e-4 and the model is asked for that much more than the desired rate.
    let law = LawParameters {
        tau_gamma_dot_bias_s: 5.0,
        ..LawParameters::REFERENCE
    };
    let mut b = laws::GammaDotBias::default();
    let mut gamma = 0.02;
    let model_rate = 1.0e-3;
    let error = -4.0e-4;
    let mut est = 0.0;
    for k in 1..=500u64 {
        let n = nav(k, 300.0, gamma, 2000.0, 400_000.0, 40_000.0);
        est = b.update(Phase::InitialAscent, &n, &law);
        b.record(Phase::InitialAscent, &n, model_rate, 0.0);
        gamma += (model_rate + error) * law.guidance_period_s;
    }
    assert!((est - error).abs() < 1e-8, "{est}");
    // Outside phases 1–3 it is not applied, and after a coast step it restarts from the input.
    let n = nav(501, 300.0, gamma, 2000.0, 400_000.0, 40_000.0);
    assert_eq!(b.update(Phase::OrbitInsertion, &n, &law), 0.0);
    // Off (τ_δ = 0): always 0.
    let mut off = laws::GammaDotBias::default();
    assert_eq!(
        off.update(Phase::Cruise, &n, &LawParameters::REFERENCE),
        0.0
    );
}

#[test]
fn gamma_dot_bias_estimate_is_bounded_and_finite_on_wild_inputs() {
    let law = LawParameters {
        tau_gamma_dot_bias_s: 0.2,
        ..LawParameters::REFERENCE
    };
    let bound = law.gamma_q_max_rad / law.tau_gamma_s;
    let mut b = laws::GammaDotBias::default();
    for (k, g) in [(1u64, 0.0), (2, 1e6), (3, -1e300), (4, f64::NAN), (5, 0.1)] {
        let n = nav(k, 300.0, g, 2000.0, 400_000.0, 40_000.0);
        let e = b.update(Phase::Cruise, &n, &law);
        assert!(e.is_finite() && e.abs() <= bound, "{e}");
        b.record(Phase::Cruise, &n, f64::INFINITY, 0.0);
        b.record(Phase::Cruise, &n, 0.0, 0.0);
    }
}

#[test]
fn feedback_kernel_outputs_stay_finite_and_within_limits_on_a_noisy_climb() {
    let mut g = feedback_kernel(10.0, 30.0);
    let l = g.config().law;
    for k in 1..600u64 {
        let wobble = if k % 2 == 0 { 3e-4 } else { -3e-4 };
        let n = nav(
            k,
            250.0 + 0.5 * k as f64,
            0.03 + wobble,
            1000.0 + k as f64,
            416_000.0,
            35_000.0 + 50.0 * k as f64,
        );
        let c = g.step(&n);
        assert!(c.alpha_rad >= l.alpha_min_rad && c.alpha_rad <= l.alpha_max_rad);
        assert!(c.telemetry.gamma_dot_cmd_rad_s.is_finite());
        assert!((0.0..=1.0).contains(&c.turboramjet_throttle));
    }
}

#[test]
fn v_dot_bias_estimate_learns_a_constant_model_error_in_the_scramjet_cruise_only() {
    // A plant whose V̇ is always the model's minus 0.2 m/s² (more drag than the model): the
    // estimate converges to −0.2 and the handover cruise asks the model for that much more.
    let law = LawParameters {
        tau_v_dot_bias_s: 5.0,
        ..LawParameters::REFERENCE
    };
    let sj = AirBreather::RamScramjet;
    let mut b = laws::VDotBias::default();
    let mut v = 2_000.0;
    let model_rate = 1.09;
    let error = -0.2;
    let mut est = 0.0;
    for k in 1..=500u64 {
        let n = nav(k, v, 0.0, 30_000.0, 300_000.0, 90_000.0);
        est = b.update(Phase::Cruise, sj, &n, &law);
        b.record(Phase::Cruise, sj, &n, model_rate, 0.0);
        v += (model_rate + error) * law.guidance_period_s;
    }
    assert!((est - error).abs() < 1e-8, "{est}");
    // Not applied with the turboramjet or outside the cruise; off (τ_v = 0) it is always 0.
    let n = nav(501, v, 0.0, 30_000.0, 300_000.0, 90_000.0);
    assert_eq!(
        b.update(Phase::Cruise, AirBreather::Turboramjet, &n, &law),
        0.0
    );
    assert_eq!(b.update(Phase::PullUp, sj, &n, &law), 0.0);
    let mut off = laws::VDotBias::default();
    assert_eq!(
        off.update(Phase::Cruise, sj, &n, &LawParameters::REFERENCE),
        0.0
    );
    // A non-cruise record clears the memory: the estimate restarts from the next pair.
    b.record(Phase::PullUp, sj, &n, model_rate, 0.0);
    let e = b.update(Phase::Cruise, sj, &n, &law);
    assert!((e - est).abs() < 1e-8, "no pair, no update: {e}");
}

#[test]
fn v_dot_bias_counts_the_first_scramjet_period_by_the_share_flown_on_its_command() {
    // The Mach-3 switch's command carries the crossing's tag τ: its first period is flown on the
    // turboramjet's command for τ and on the ram/scramjet's for 1 − τ. That period enters the
    // new engine's estimate with weight 1 − τ, so the estimate is continuous as the crossing
    // moves across a tick (τ → 1 on one tick is τ → 0 on the next).
    let law = LawParameters {
        tau_v_dot_bias_s: 5.0,
        ..LawParameters::REFERENCE
    };
    let dt = law.guidance_period_s;
    let (tr, sj) = (AirBreather::Turboramjet, AirBreather::RamScramjet);
    let (m_t, e_t) = (1.10, -0.12);
    let (m_r, e_r) = (1.05, -0.03);
    let at = |k: u64, v: f64| nav(k, v, 0.0, 30_000.0, 300_000.0, 90_000.0);
    // Turboramjet cruise up to tick `k_sw − 1`, the switch command at `k_sw` with tag τ, the
    // ram/scramjet after; returns the estimate at each tick from k_sw on.
    let run = |k_sw: u64, tau: f64| {
        let mut b = laws::VDotBias::default();
        let mut v = 2_000.0;
        let mut out = Vec::new();
        for k in 1..=k_sw + 3 {
            let engine = if k >= k_sw { sj } else { tr };
            let n = at(k, v);
            let e = b.update(Phase::Cruise, engine, &n, &law);
            if k >= k_sw {
                out.push(e);
            }
            let (model, tag) = if k >= k_sw {
                (m_r, if k == k_sw { tau } else { 0.0 })
            } else {
                (m_t, 0.0)
            };
            b.record(Phase::Cruise, engine, &n, model, tag);
            // The flown period: the turboramjet's command for its first `tag`, then this one's.
            let real_r = m_r + e_r;
            let real_t = m_t + e_t;
            v += if k >= k_sw {
                tag * real_t + (1.0 - tag) * real_r
            } else {
                real_t
            } * dt;
        }
        out
    };
    let gain = dt / law.tau_v_dot_bias_s;
    // τ = 1: the first period was all turboramjet, and does not count.
    let a = run(10, 1.0);
    assert_eq!(a[0], 0.0);
    assert_eq!(a[1], 0.0);
    // τ = 0: it counts fully, against the ram/scramjet's model.
    let b = run(11, 0.0);
    assert!((b[1] - gain * e_r).abs() < 1e-12, "{b:?}");
    // The two timelines are the same flight (the switch at tick 10 + 1 = tick 11 + 0): the
    // same estimates from tick 12 on.
    assert!(
        (a[2] - b[1]).abs() < 1e-12 && (a[3] - b[2]).abs() < 1e-12,
        "{a:?} vs {b:?}"
    );
    // In between, the period's measured rate against the model blended over it, with weight
    // 1 − τ: gain·(1 − τ)·(τ·e_t + (1 − τ)·e_r).
    let tau = 0.25;
    let c = run(10, tau);
    let expected = gain * (1.0 - tau) * (tau * e_t + (1.0 - tau) * e_r);
    assert!((c[1] - expected).abs() < 1e-12, "{} vs {expected}", c[1]);
}

#[test]
fn v_dot_bias_estimate_is_bounded_and_finite_on_wild_inputs() {
    let law = LawParameters {
        tau_v_dot_bias_s: 0.2,
        ..LawParameters::REFERENCE
    };
    let sj = AirBreather::RamScramjet;
    let mut b = laws::VDotBias::default();
    for (k, v) in [
        (1u64, 2_000.0),
        (2, 1e9),
        (3, -1e300),
        (4, f64::NAN),
        (5, 2_000.0),
    ] {
        let n = nav(k, v, 0.0, 30_000.0, 300_000.0, 90_000.0);
        let e = b.update(Phase::Cruise, sj, &n, &law);
        assert!(e.is_finite() && e.abs() <= laws::V_DOT_BIAS_MAX_M_S2, "{e}");
        b.record(Phase::Cruise, sj, &n, f64::INFINITY, 0.0);
        b.record(Phase::Cruise, sj, &n, 0.0, 0.3);
    }
}

#[test]
fn v_dot_bias_off_is_the_open_loop_handover_bit_for_bit_and_on_stays_in_limits() {
    // τ_v = 0 is the fixture; on, a scramjet cruise with a speed that lags the model keeps
    // every command finite and inside the actuator limits.
    let mut a = kernel();
    let mut cfg = config();
    cfg.law.tau_v_dot_bias_s = 0.0;
    let mut b = Guidance::with_reference_tables(cfg).unwrap();
    cfg.law.tau_v_dot_bias_s = 1.0;
    let mut on = Guidance::with_reference_tables(cfg).unwrap();
    let l = on.config().law;
    for k in 1..300u64 {
        let n = nav(
            k,
            4.0 * 295.07 + 0.1 * k as f64,
            0.0,
            25_000.0,
            300_000.0,
            90_000.0,
        );
        assert_eq!(
            command_bits_digest(&a.step(&n)),
            command_bits_digest(&b.step(&n))
        );
        let c = on.step(&n);
        assert!(c.alpha_rad >= l.alpha_min_rad && c.alpha_rad <= l.alpha_max_rad);
        assert!((0.0..=1.0).contains(&c.ramscramjet_throttle));
        assert!(c.telemetry.v_dot_cmd_m_s2.is_finite());
    }
}
