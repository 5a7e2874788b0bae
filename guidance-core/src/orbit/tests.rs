//! Tests of the orbit module: the onboard closed-form apogee and the robust Kepler elements
//! (moved with the code from `host_sim::physics::insertion`).

use super::*;

const MU: f64 = MU_EARTH_M3_S2;
const R_LEO_M: f64 = 6_678_000.0;
const R_GEO_M: f64 = 42_164_000.0;

fn rel(x: f64, reference: f64) -> f64 {
    ((x - reference) / reference).abs()
}

/// Angle difference wrapped into `(−π, π]` (rad).
fn angle_diff(x: f64, y: f64) -> f64 {
    wrap_pi(x - y).abs()
}

/// Equatorial state `(r, v_r, v_t)` on the orbit `(a, e)` at true anomaly `ν`:
/// `p = a(1 − e²)`, `r = p/(1 + e·cos ν)`, `h = sqrt(μp)`, `v_t = h/r`, `v_r = (μ/h)·e·sin ν`.
fn state_from_elements(a: f64, e: f64, nu: f64, mu: f64) -> (f64, f64, f64) {
    let p = a * (1.0 - e * e);
    let r = p / (1.0 + e * math::cos(nu));
    let h = math::sqrt(mu * p);
    (r, mu / h * e * math::sin(nu), h / r)
}

fn orbit_at(a: f64, e: f64, nu: f64) -> Result<OsculatingOrbit, OrbitError> {
    let (r, vr, vt) = state_from_elements(a, e, nu, MU);
    osculating(r, vr, vt, MU)
}

#[test]
fn circular_orbit_apogee_is_its_radius() {
    let r = 6_778_137.0;
    let v = (MU / r).sqrt();
    let ra = apogee_radius_m(v, 0.0, r, 0.0, MU);
    assert!((ra - r).abs() < 1e-3, "{ra}");
}

#[test]
fn perigee_of_hohmann_ellipse_gives_its_apogee() {
    let (r1, r2) = (6_478_137.0, 6_778_137.0);
    let a = 0.5 * (r1 + r2);
    let vp = (MU * (2.0 / r1 - 1.0 / a)).sqrt();
    let w = 7.292115e-5;
    // relative speed that gives vp inertial at γ = 0
    let ra = apogee_radius_m(vp - w * r1, 0.0, r1, w, MU);
    assert!((ra - r2).abs() < 1e-3, "{ra}");
}

#[test]
fn escape_is_infinite() {
    assert_eq!(
        apogee_radius_m(12_000.0, 0.1, 6.5e6, 0.0, MU),
        f64::INFINITY
    );
}

#[test]
fn hohmann_leo_to_geo_matches_textbook_and_exact_reference() {
    let (dv1, dv2) = hohmann_dv_m_s(R_LEO_M, R_GEO_M, MU);
    println!("Hohmann 6678 km -> 42164 km: dv1 = {dv1:.10} m/s, dv2 = {dv2:.10} m/s");
    // Textbook figures, quoted to 1 m/s (three decimals in km/s).
    assert!((dv1 - 2426.0).abs() < 0.5, "dv1 = {dv1}");
    assert!((dv2 - 1467.0).abs() < 0.5, "dv2 = {dv2}");
    assert!((dv1 + dv2 - 3893.0).abs() < 0.5);
    // Exact references, python3 float64 with mu = 3.986004418e14:
    // dv1 = sqrt(mu*(2/r1 - 1/at)) - sqrt(mu/r1), dv2 = sqrt(mu/r2) - sqrt(mu*(2/r2 - 1/at)).
    let dv1_ref = 2_425.769_028_306_857_8;
    let dv2_ref = 1_466.838_715_284_452_7;
    println!(
        "relative error vs python: dv1 {:.3e}, dv2 {:.3e}",
        rel(dv1, dv1_ref),
        rel(dv2, dv2_ref)
    );
    assert!(rel(dv1, dv1_ref) < 1e-12);
    assert!(rel(dv2, dv2_ref) < 1e-12);
}

#[test]
fn hohmann_reverse_transfer_is_exactly_negated() {
    let (up1, up2) = hohmann_dv_m_s(R_LEO_M, R_GEO_M, MU);
    let (down1, down2) = hohmann_dv_m_s(R_GEO_M, R_LEO_M, MU);
    assert_eq!(down1, -up2);
    assert_eq!(down2, -up1);
    assert_eq!(hohmann_dv_m_s(R_LEO_M, R_LEO_M, MU), (0.0, 0.0));
}

#[test]
fn hohmann_invalid_inputs_give_nan() {
    for (r1, r2, mu) in [
        (0.0, R_GEO_M, MU),
        (R_LEO_M, -1.0, MU),
        (f64::NAN, R_GEO_M, MU),
        (R_LEO_M, f64::INFINITY, MU),
        (R_LEO_M, R_GEO_M, 0.0),
    ] {
        let (a, b) = hohmann_dv_m_s(r1, r2, mu);
        assert!(a.is_nan() && b.is_nan());
    }
}

#[test]
fn exactly_representable_circular_state_is_exact() {
    // mu = 1, r = 1, v_t = 1: ε = −0.5, a = 1, e·cosν = 0, e·sinν = 0, all exact.
    let Ok(orbit) = osculating(1.0, 0.0, 1.0, 1.0) else {
        panic!("circular unit orbit rejected");
    };
    assert_eq!(orbit.eccentricity, 0.0);
    assert_eq!(orbit.semi_major_axis_m, 1.0);
    assert_eq!(orbit.true_anomaly_rad, 0.0);
    assert_eq!(time_to_apogee_s(&orbit, 1.0), 0.0);
    assert_eq!(circularization_dv_m_s(&orbit, 1.0), 0.0);
}

#[test]
fn exactly_representable_perigee_state_coasts_half_period() {
    // mu = 1, r = 1, v_t = 1.25: e = 0.5625 and ε = −0.21875 exactly, ν = 0 exactly.
    let Ok(orbit) = osculating(1.0, 0.0, 1.25, 1.0) else {
        panic!("perigee state rejected");
    };
    assert_eq!(orbit.eccentricity, 0.5625);
    assert_eq!(orbit.specific_energy_j_kg, -0.21875);
    assert_eq!(orbit.true_anomaly_rad, 0.0);
    assert!(rel(orbit.perigee_radius_m, 1.0) < 1e-15);
    let a = orbit.semi_major_axis_m;
    let half_period = PI * math::sqrt(a * a * a);
    assert!(rel(time_to_apogee_s(&orbit, 1.0), half_period) < 1e-15);
}

#[test]
fn round_trip_elements_recovered_to_1e_12() {
    let cases = [
        (6_678_000.0, 1e-6, 1.0),
        (7_000_000.0, 0.01, 0.3),
        (6_800_000.0, 0.02, -0.7),
        (24_421_000.0, 0.7266, 2.0),
        (24_421_000.0, 0.7266, -2.9),
        (10_000_000.0, 0.5, 3.0),
        (10_000_000.0, 0.9, 0.1),
        (42_164_000.0, 0.3, -1.5),
    ];
    let (mut worst_a, mut worst_e, mut worst_nu) = (0.0_f64, 0.0_f64, 0.0_f64);
    for (a, e, nu) in cases {
        let Ok(orbit) = orbit_at(a, e, nu) else {
            panic!("({a}, {e}, {nu}) rejected");
        };
        let da = rel(orbit.semi_major_axis_m, a);
        let de = (orbit.eccentricity - e).abs();
        // ν is conditioned like 1/e (rounding of e·cosν, e·sinν is ~1e-16 absolute), so the
        // 1e-12 bound is on e·Δν, the eccentricity-vector direction error; for e ≥ 0.01 that
        // is also Δν < 1e-10, and for e ≥ 0.3 the table gives Δν < 1e-12 outright.
        let dnu = angle_diff(orbit.true_anomaly_rad, nu) * e;
        worst_a = worst_a.max(da);
        worst_e = worst_e.max(de);
        worst_nu = worst_nu.max(dnu);
        assert!(da < 1e-12, "a: {a} -> {}", orbit.semi_major_axis_m);
        assert!(de < 1e-12, "e: {e} -> {}", orbit.eccentricity);
        assert!(dnu < 1e-12, "nu: {nu} -> {}", orbit.true_anomaly_rad);
        if e >= 0.3 {
            assert!(angle_diff(orbit.true_anomaly_rad, nu) < 1e-12);
        }
        assert!(rel(orbit.perigee_radius_m, a * (1.0 - e)) < 1e-12);
        assert!(rel(orbit.apogee_radius_m, a * (1.0 + e)) < 1e-12);
    }
    println!("round trip worst: a rel {worst_a:.3e}, e abs {worst_e:.3e}, e*dnu {worst_nu:.3e}");
}

#[test]
fn energy_and_angular_momentum_from_state_agree_with_orbit() {
    let cases = [
        (7_000_000.0, 0.01, 0.3),
        (24_421_000.0, 0.7266, 2.0),
        (10_000_000.0, 0.5, -1.0),
    ];
    let (mut worst_energy, mut worst_h) = (0.0_f64, 0.0_f64);
    for (a, e, nu) in cases {
        let (r, vr, vt) = state_from_elements(a, e, nu, MU);
        let Ok(orbit) = osculating(r, vr, vt, MU) else {
            panic!("({a}, {e}, {nu}) rejected");
        };
        let energy_state = 0.5 * (vr * vr + vt * vt) - MU / r;
        let h_state = r * vt;
        assert_eq!(orbit.specific_energy_j_kg, energy_state);
        assert_eq!(orbit.angular_momentum_m2_s, h_state);
        // Elements reproduce the invariants: ε = −μ/(2a), h = sqrt(μ·a·(1 − e²)).
        let oa = orbit.semi_major_axis_m;
        let oe = orbit.eccentricity;
        let energy_elements = -MU / (2.0 * oa);
        let h_elements = math::sqrt(MU * oa * (1.0 - oe * oe));
        assert!(rel(energy_elements, energy_state) < 1e-12);
        assert!(rel(h_elements, h_state) < 1e-12);
        // Conservation: the same ε and h at perigee and apogee (vis-viva, v = h/r there).
        for r_apse in [orbit.perigee_radius_m, orbit.apogee_radius_m] {
            let v = h_state / r_apse;
            let de = rel(0.5 * v * v - MU / r_apse, energy_state);
            worst_energy = worst_energy.max(de);
            assert!(de < 1e-12);
        }
        // The state at another anomaly of the same orbit has the same invariants.
        let (r2, vr2, vt2) = state_from_elements(a, e, nu + 1.0, MU);
        let dh = rel(r2 * vt2, h_state);
        worst_h = worst_h.max(dh);
        assert!(rel(0.5 * (vr2 * vr2 + vt2 * vt2) - MU / r2, energy_state) < 1e-12);
        assert!(dh < 1e-12);
    }
    println!("invariants worst: energy rel {worst_energy:.3e}, h rel {worst_h:.3e}");
}

#[test]
fn time_to_apogee_decreases_as_true_anomaly_increases_toward_pi() {
    let (a, e) = (24_421_000.0, 0.7266);
    let period = 2.0 * PI * math::sqrt(a * a * a / MU);
    let steps = 400;
    let mut previous = f64::INFINITY;
    for i in 1..steps {
        let nu = -PI + 2.0 * PI * f64::from(i) / f64::from(steps);
        let Ok(orbit) = orbit_at(a, e, nu) else {
            panic!("nu = {nu} rejected");
        };
        let t = time_to_apogee_s(&orbit, MU);
        assert!(t > 0.0 && t < period, "nu = {nu}: t = {t}");
        assert!(
            t < previous,
            "not decreasing at nu = {nu}: {t} >= {previous}"
        );
        previous = t;
    }
    // Perigee: half a period; just after apogee: almost a whole period.
    let Ok(perigee) = orbit_at(a, e, 0.0) else {
        panic!("perigee rejected");
    };
    assert!(rel(time_to_apogee_s(&perigee, MU), 0.5 * period) < 1e-12);
    let Ok(after) = orbit_at(a, e, -PI + 1e-6) else {
        panic!("post-apogee rejected");
    };
    let t_after = time_to_apogee_s(&after, MU);
    assert!(t_after < period && t_after > 0.999 * period);
}

#[test]
fn apogee_state_has_true_anomaly_pi_and_zero_coast() {
    let (a, e) = (24_421_000.0, 0.7266);
    let r_a = a * (1.0 + e);
    let v_a = math::sqrt(MU * a * (1.0 - e * e)) / r_a;
    for vr in [0.0, -0.0] {
        let Ok(orbit) = osculating(r_a, vr, v_a, MU) else {
            panic!("apogee state rejected");
        };
        assert_eq!(orbit.true_anomaly_rad, PI);
        assert_eq!(time_to_apogee_s(&orbit, MU), 0.0);
        assert!(rel(orbit.apogee_radius_m, r_a) < 1e-12);
    }
    // A hand-built orbit with ν = −π (same point) or ν = 3π is wrapped to π as well.
    let Ok(base) = osculating(r_a, 0.0, v_a, MU) else {
        panic!("apogee state rejected");
    };
    for nu in [-PI, 3.0 * PI] {
        let orbit = OsculatingOrbit {
            true_anomaly_rad: nu,
            ..base
        };
        assert!(time_to_apogee_s(&orbit, MU) < 1e-6);
    }
}

#[test]
fn escape_states_are_rejected() {
    let r = R_LEO_M;
    let v_esc = math::sqrt(2.0 * MU / r);
    assert_eq!(
        osculating(r, 0.0, 1.01 * v_esc, MU),
        Err(OrbitError::Escape)
    );
    assert_eq!(osculating(r, 3_000.0, v_esc, MU), Err(OrbitError::Escape));
    // ε exactly 0: μ = 2, r = 1, v = 2 gives v²/2 = μ/r = 2.
    assert_eq!(osculating(1.0, 0.0, 2.0, 2.0), Err(OrbitError::Escape));
    assert_eq!(osculating(1.0, 1.2, 1.6, 2.0), Err(OrbitError::Escape));
}

#[test]
fn near_escape_states_never_give_nan() {
    let r = R_LEO_M;
    let v_esc = math::sqrt(2.0 * MU / r);
    let mut v = v_esc * (1.0 - 1e-13);
    let mut accepted = 0;
    for _ in 0..2_000 {
        match osculating(r, 0.0, v, MU) {
            Ok(orbit) => {
                accepted += 1;
                assert!(orbit.eccentricity < 1.0);
                assert!(orbit.semi_major_axis_m.is_finite());
                assert!(orbit.apogee_radius_m.is_finite());
                assert!(time_to_apogee_s(&orbit, MU).is_finite());
                assert!(circularization_dv_m_s(&orbit, MU).is_finite());
            }
            Err(err) => assert_eq!(err, OrbitError::Escape),
        }
        v = f64::from_bits(v.to_bits() + 1);
    }
    assert!(accepted > 0);
}

#[test]
fn retrograde_and_radial_states_are_rejected() {
    let v = math::sqrt(MU / R_LEO_M);
    assert_eq!(
        osculating(R_LEO_M, 0.0, -v, MU),
        Err(OrbitError::Retrograde)
    );
    assert_eq!(
        osculating(R_LEO_M, 100.0, 0.0, MU),
        Err(OrbitError::Retrograde)
    );
    assert_eq!(
        osculating(R_LEO_M, 100.0, -0.0, MU),
        Err(OrbitError::Retrograde)
    );
}

#[test]
fn below_surface_radius_is_rejected() {
    assert_eq!(
        osculating(0.0, 0.0, 7_000.0, MU),
        Err(OrbitError::BelowSurface)
    );
    assert_eq!(
        osculating(-1.0, 0.0, 7_000.0, MU),
        Err(OrbitError::BelowSurface)
    );
}

#[test]
fn non_finite_inputs_are_rejected() {
    let (r, vr, vt) = (R_LEO_M, 10.0, 7_700.0);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(osculating(bad, vr, vt, MU), Err(OrbitError::NonFinite));
        assert_eq!(osculating(r, bad, vt, MU), Err(OrbitError::NonFinite));
        assert_eq!(osculating(r, vr, bad, MU), Err(OrbitError::NonFinite));
        assert_eq!(osculating(r, vr, vt, bad), Err(OrbitError::NonFinite));
    }
    assert_eq!(osculating(r, vr, vt, 0.0), Err(OrbitError::NonFinite));
    assert_eq!(osculating(r, vr, vt, -MU), Err(OrbitError::NonFinite));
    // Overflowing intermediates: r·v_t and v² overflow, μ/r overflows for a subnormal r.
    assert!(osculating(1e300, 0.0, 1e300, MU).is_err());
    assert!(osculating(f64::MIN_POSITIVE / 4.0, 0.0, 1e200, MU).is_err());
}

#[test]
fn error_messages_are_distinct_and_nonempty() {
    let all = [
        OrbitError::NonFinite,
        OrbitError::Escape,
        OrbitError::Retrograde,
        OrbitError::BelowSurface,
    ];
    for (i, x) in all.iter().enumerate() {
        let msg = x.to_string();
        assert!(!msg.is_empty());
        for y in all.iter().skip(i + 1) {
            assert_ne!(msg, y.to_string());
        }
    }
}

#[test]
fn apogee_to_circular_from_a_circular_orbit_is_hohmann_and_zero_at_the_target() {
    let v = math::sqrt(MU / R_LEO_M);
    let o = osculating(R_LEO_M, 0.0, v, MU).unwrap();
    let (dv1, dv2) = apogee_to_circular_dv_m_s(&o, R_GEO_M, MU);
    let (h1, h2) = hohmann_dv_m_s(o.apogee_radius_m, R_GEO_M, MU);
    assert!(
        (dv1 - h1).abs() < 1e-6 && (dv2 - h2).abs() < 1e-6,
        "{dv1} {dv2} vs {h1} {h2}"
    );
    // Into its own apogee radius: the circularization, and no second burn.
    let e = osculating(6_430_000.0, 60.0, 7_950.0, MU).unwrap();
    let (c1, c2) = apogee_to_circular_dv_m_s(&e, e.apogee_radius_m, MU);
    assert!((c1 - circularization_dv_m_s(&e, MU)).abs() < 1e-9, "{c1}");
    assert!(c2.abs() < 1e-9, "{c2}");
}
