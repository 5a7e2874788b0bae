//! Unit tests of `law`.

use super::*;
use crate::model::AeroCoefficients;

#[test]
fn cruise_throttle_maximizes_effective_isp() {
    // Analytic case: w = 1 (x₁ = 3), d = 0.1 → φ* = 0.1 + √(0.01 + 0.2) = 0.558258...
    let phi = cruise_throttle(0.1, 1.0, 3.0, 0.0);
    assert!((phi - (0.1 + 0.21_f64.sqrt())).abs() < 1e-15, "{phi}");
    // It is the maximum of I_eff over a fine grid, for several (d, x₁).
    for (d, x1) in [
        (0.1, 3.0),
        (0.02, 4.8),
        (0.05, 1.5),
        (0.01, 0.4),
        (0.2, 9.0),
    ] {
        let p = cruise_throttle(d, 1.0, x1, 0.0);
        assert!(p > d && p < 1.0, "d {d} x1 {x1}: {p}");
        let best = effective_isp_ratio(p, d, x1);
        for k in 1..=10_000 {
            let q = f64::from(k) / 10_000.0;
            assert!(
                effective_isp_ratio(q, d, x1) <= best + 1e-12,
                "d {d} x1 {x1} q {q}"
            );
        }
    }
}

#[test]
fn cruise_throttle_saturates_when_drag_is_a_large_fraction_of_full_thrust() {
    for x1 in [0.4, 1.5, 4.8, 9.0] {
        let w = crate::model::heat_release_root(x1);
        let d_sat = w / (2.0 * (1.0 + w));
        assert!(cruise_throttle(1.001 * d_sat, 1.0, x1, 0.0) >= 1.0);
        assert_eq!(cruise_throttle(1.001 * d_sat, 1.0, x1, 0.0), 1.0);
        assert!(cruise_throttle(0.999 * d_sat, 1.0, x1, 0.0) < 1.0);
        // at the threshold φ* = 1 exactly (continuous saturation)
        let at = cruise_throttle(d_sat, 1.0, x1, 0.0);
        assert!((at - 1.0).abs() < 1e-12, "{at}");
        assert_eq!(cruise_throttle(0.5, 1.0, x1, 0.0), 1.0);
    }
    // the threshold falls with Mach (x₁ falls as T_t0 rises): saturation comes later in d
    let ws = [4.8, 1.5, 0.4].map(crate::model::heat_release_root);
    assert!(ws[0] / (1.0 + ws[0]) > ws[1] / (1.0 + ws[1]));
    assert!(ws[1] / (1.0 + ws[1]) > ws[2] / (1.0 + ws[2]));
}

#[test]
fn cruise_throttle_is_total() {
    let nan = f64::NAN;
    let inf = f64::INFINITY;
    for (dn, t, x, pm) in [
        (nan, 1.0, 1.0, 0.0),
        (1.0, nan, 1.0, 0.0),
        (1.0, 0.0, 1.0, 0.0),
        (1.0, -1.0, 1.0, 0.0),
        (inf, 1.0, 1.0, 0.0),
        (1.0, inf, 1.0, 0.2),
        (0.1, 1.0, nan, 0.0),
        (0.1, 1.0, inf, 0.0),
        (0.1, 1.0, -1.0, 0.0),
        (0.1, 1.0, 1.0, nan),
        (-5.0, 1.0, 1.0, 0.3),
        (1e-300, 1.0, 100.0, 0.0),
    ] {
        let p = cruise_throttle(dn, t, x, pm);
        assert!((0.0..=1.0).contains(&p), "{dn} {t} {x} {pm}: {p}");
    }
    assert_eq!(cruise_throttle(-5.0, 1.0, 1.0, 0.3), 0.3);
    assert_eq!(cruise_throttle(1.0, inf, 1.0, 0.2), 0.2);
    assert_eq!(cruise_throttle(0.1, 1.0, 0.0, 0.0), 1.0);
}

fn fc() -> FlightCondition {
    FlightCondition {
        speed_m_s: 1500.0,
        gamma_rad: 0.05,
        radius_m: 6_378_137.0 + 25_000.0,
        mass_kg: 350_000.0,
        q_pa: 90_000.0,
        mu_m3_s2: 3.986004418e14,
        omega_rad_s: 7.292115e-5,
    }
}
fn fm() -> ForceModel {
    ForceModel {
        aero: AeroCoefficients::from_row([0.05, 0.01, 0.8, 0.0166, -0.0283]),
        reference_area_m2: 450.0,
        ab_full_thrust_n: 4.0e6,
        rocket_thrust_n: 0.0,
    }
}
fn limits() -> Limits {
    Limits {
        alpha_min_rad: -0.1,
        alpha_max_rad: 0.3,
        phi_min: 0.0,
    }
}

#[test]
fn two_by_two_command_reproduces_commanded_rates() {
    let s = solve_alpha_phi(
        &fc(),
        &fm(),
        GammaRateCommand::Fixed(1e-3),
        1.0,
        (0.0, 0.5),
        &limits(),
    );
    assert_eq!(s.status, SolveStatus::Converged);
    let r = rates(&fc(), &fm(), s.alpha_rad, s.phi);
    assert!((r.gamma_dot_rad_s - 1e-3).abs() < 1e-10);
    assert!((r.v_dot_m_s2 - 1.0).abs() < 1e-8);
    assert!(s.phi > 0.0 && s.phi < 1.0);
}

#[test]
fn saturation_clamps_phi_and_keeps_gamma_rate() {
    let s = solve_alpha_phi(
        &fc(),
        &fm(),
        GammaRateCommand::Fixed(1e-3),
        30.0,
        (0.0, 0.5),
        &limits(),
    );
    assert_eq!(s.status, SolveStatus::PhiSaturated);
    assert_eq!(s.phi, 1.0);
    let r = rates(&fc(), &fm(), s.alpha_rad, 1.0);
    assert!((r.gamma_dot_rad_s - 1e-3).abs() < 1e-10);
}

#[test]
fn q_hold_reproduces_its_own_command() {
    let qh = QHold {
        gamma_dot_bias_rad_s: 0.0,
        q_dot_cmd_pa_s: 100.0,
        q_pa: 85_000.0,
        scale_height_m: 6500.0,
        speed_m_s: 1500.0,
        gamma_rad: 0.05,
        tau_gamma_s: 20.0,
        gamma_max_rad: 0.3,
    };
    let s = solve_alpha(
        &fc(),
        &fm(),
        GammaRateCommand::QHold(qh),
        1.0,
        0.0,
        &limits(),
    );
    assert_eq!(s.status, SolveStatus::Converged);
    let r = rates(&fc(), &fm(), s.alpha_rad, 1.0);
    let (gc, _) = qh.command(r.v_dot_m_s2);
    assert!((r.gamma_dot_rad_s - gc).abs() < 1e-10);
}

#[test]
fn status_codes_round_trip() {
    for s in [
        SolveStatus::Converged,
        SolveStatus::PhiSaturated,
        SolveStatus::PhiAtMinimum,
        SolveStatus::AlphaLimited,
        SolveStatus::Fallback,
    ] {
        assert_eq!(SolveStatus::from_code(s.code()), Some(s));
        let t = crate::Telemetry {
            solve_status: s.code(),
            ..Default::default()
        };
        assert_eq!(t.solve_status(), Some(s));
    }
    for c in [0u8, 6, 255] {
        assert_eq!(SolveStatus::from_code(c), None);
    }
    assert_eq!(crate::Telemetry::default().solve_status(), None);
}

#[test]
fn unreachable_rate_is_alpha_limited() {
    let s = solve_alpha(
        &fc(),
        &fm(),
        GammaRateCommand::Fixed(0.5),
        1.0,
        0.0,
        &limits(),
    );
    assert_eq!(s.status, SolveStatus::AlphaLimited);
    assert_eq!(s.alpha_rad, 0.3);
}

/// nalgebra's `Matrix2::lu().solve`, which [`lu_solve_2x2`] writes out.
fn nalgebra_lu_solve(m: [[f64; 2]; 2], b: [f64; 2]) -> Option<(f64, f64)> {
    let j = nalgebra::Matrix2::new(m[0][0], m[0][1], m[1][0], m[1][1]);
    j.lu()
        .solve(&nalgebra::Vector2::new(b[0], b[1]))
        .map(|d| (d.x, d.y))
}

/// Same bits (or both `None`), NaN compared as NaN.
fn same_solution(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> bool {
    let eq = |x: f64, y: f64| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan());
    match (a, b) {
        (None, None) => true,
        (Some((a0, a1)), Some((b0, b1))) => eq(a0, b0) && eq(a1, b1),
        _ => false,
    }
}

#[test]
fn lu_solve_2x2_has_nalgebras_bits_on_edge_cases() {
    let values = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        3.0,
        -3.0,
        1e-300,
        -2.5e-310,
        1e300,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        0.1,
        7.0,
    ];
    let mut n = 0;
    for &a in &values {
        for &b in &values {
            for &c in &values {
                for &d in &values {
                    for rhs in [[1.0, -2.0], [0.0, 0.0], [f64::NAN, 1.0], [-1e-8, 3e5]] {
                        let m = [[a, b], [c, d]];
                        let ours = lu_solve_2x2(m, rhs);
                        let theirs = nalgebra_lu_solve(m, rhs);
                        assert!(
                            same_solution(ours, theirs),
                            "{m:?} {rhs:?}: {ours:?} vs {theirs:?}"
                        );
                        n += 1;
                    }
                }
            }
        }
    }
    assert_eq!(n, 14 * 14 * 14 * 14 * 4);
}

proptest::proptest! {
    #[test]
    fn lu_solve_2x2_has_nalgebras_bits(
        a in -1e6f64..1e6, b in -1e6f64..1e6, c in -1e6f64..1e6, d in -1e6f64..1e6,
        e in -1e3f64..1e3, f in -1e3f64..1e3, tiny in proptest::bool::ANY,
    ) {
        // Jacobian-like scales too: a γ̇ row of ~1e-3 against a V̇ row of ~1e1.
        let s = if tiny { 1e-7 } else { 1.0 };
        let m = [[a * s, b * s], [c, d]];
        proptest::prop_assert!(same_solution(lu_solve_2x2(m, [e * s, f]), nalgebra_lu_solve(m, [e * s, f])));
    }
}

#[test]
fn alpha_trig_memo_returns_the_bits_of_sin_cos_for_any_sequence() {
    // Repeats, signed zeros, NaN payloads, infinities and ordinary angles, in an order that
    // hits and misses the memo: every answer must be math::sin_cos's bits for that α.
    let nan2 = f64::from_bits(0x7ff8_0000_0000_0001);
    let seq = [
        0.0,
        0.0,
        -0.0,
        -0.0,
        0.0,
        0.05,
        0.05,
        0.05 + f64::EPSILON,
        0.05,
        -0.2,
        f64::NAN,
        f64::NAN,
        nan2,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e300,
        0.1745,
        0.1745,
        -0.0,
    ];
    let mut memo = AlphaTrig::new();
    for &a in &seq {
        let (s, c) = memo.sin_cos(a);
        let (s0, c0) = math::sin_cos(a);
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (s0.to_bits(), c0.to_bits()),
            "α = {a:e}"
        );
    }
}
