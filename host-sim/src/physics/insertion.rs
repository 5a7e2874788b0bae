//! Burn-coast-burn orbit insertion in the equatorial plane, analytic two-body (Kepler) model.
//!
//! At rocket burnout the host knows the vehicle's inertial state in the equatorial plane: radius
//! `r` (m) from the Earth's centre, inertial radial velocity `v_r` (m/s, positive up) and inertial
//! horizontal (eastward) velocity `v_t` (m/s). After burnout the vehicle follows the *osculating*
//! Kepler orbit of that state, coasts to apogee, and there an impulsive prograde burn circularizes
//! the orbit. Nothing else (drag, J2, finite burn duration) is modelled.
//!
//! The orbit itself (elements, anomalies, time to apogee, circularization Δv, Hohmann transfer,
//! [`OrbitError`], the constants μ, g0, R_E) lives in the kernel's one orbit module,
//! [`guidance_core::orbit`], with its equations, numerical notes and sources; it is re-exported
//! here so that `host_sim::physics::insertion::osculating` and friends keep working. This module adds the
//! propellant bookkeeping of the burn-coast-burn.
//!
//! # Equations
//!
//! * circularization impulse at apogee `Δv = sqrt(μ/r_a) − h/r_a` (m/s,
//!   [`circularization_dv_m_s`]);
//! * propellant from the rocket equation with vacuum specific impulse `Isp` (s) and standard
//!   gravity `g0`: `m_p = m0·(1 − exp(−Δv/(g0·Isp)))` (kg), final mass `m_f = m0 − m_p`.
//! * into the **target** circular orbit of radius `r_t` when the apogee `r_a` reached is not
//!   exactly it ([`burn_coast_burn_to`]): at apogee the burn puts the vehicle on the ellipse of
//!   apsides `r_a` and `r_t`, half an orbit later a trim burn circularizes it at `r_t`,
//!   ```text
//!   Δv₁ = sqrt(2μ·r_t/(r_a·(r_a + r_t))) − h/r_a,    Δv₂ = sqrt(μ/r_t) − sqrt(2μ·r_a/(r_t·(r_a + r_t)))
//!   ```
//!   (Curtis §6.2, the Hohmann ellipse between the two apsides;
//!   [`guidance_core::orbit::apogee_to_circular_dv_m_s`], shared with the Monte Carlo's
//!   correction), `|Δv₁| + |Δv₂|` booked by the
//!   rocket equation. At `r_a = r_t` it is the circularization above (Δv₂ = 0), and it is
//!   continuous in `r_a`: an apogee a kilometre off the target, either side, costs ≈ 0.3 m/s more
//!   than the exact one (unit test: 0.30 short, 0.27 high at its 318-km transfer orbit), not the
//!   mission.
//!
//! # Numerical notes
//!
//! * The propellant formula is evaluated as `m0·2τ/(1 + τ)`, `τ = tanh(Δv/(2·g0·Isp))`, which is the
//!   same quantity (`1 − e^(−x) = 2·tanh(x/2)/(1 + tanh(x/2))`) without the cancellation of
//!   `1 − exp(−x)` for small burns.
//! * All transcendental functions come from [`crate::math`] (portable `libm`, the kernel's
//!   wrappers), so results are bit-identical across platforms. No function panics; errors are
//!   values.
//!
//! # Sources
//!
//! H. D. Curtis, *Orbital Mechanics for Engineering Students* (rocket equation); the orbit sources
//! are in [`guidance_core::orbit`].

use crate::math;

pub use guidance_core::orbit::{
    apogee_to_circular_dv_m_s, circularization_dv_m_s, hohmann_dv_m_s, osculating,
    time_to_apogee_s, OrbitError, OsculatingOrbit, CIRCULAR_ECCENTRICITY,
    EARTH_EQUATORIAL_RADIUS_M, G0_M_S2, MU_EARTH_M3_S2,
};

/// Propellant mass (kg) an impulsive burn of `dv_m_s` (m/s) consumes from a vehicle of
/// `initial_mass_kg` (kg) with specific impulse `isp_s` (s):
/// `m_p = m0·(1 − exp(−Δv/(g0·Isp)))`.
///
/// Evaluated as `m0·2τ/(1 + τ)`, `τ = tanh(Δv/(2·g0·Isp))` (same value, accurate for tiny burns).
/// `dv_m_s = 0` gives exactly `0`. Expects `m0 ≥ 0`, `Δv ≥ 0`, `Isp > 0`; a negative `Δv` gives the
/// formula's negative value, and `Isp = 0` with `Δv > 0` gives `m0` (the whole vehicle).
pub fn rocket_propellant_kg(initial_mass_kg: f64, dv_m_s: f64, isp_s: f64) -> f64 {
    let x = dv_m_s / (G0_M_S2 * isp_s);
    let tau = math::tanh(0.5 * x);
    initial_mass_kg * (2.0 * tau / (1.0 + tau))
}

/// Result of a burn-coast-burn insertion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Insertion {
    /// Osculating transfer orbit at burnout.
    pub orbit: OsculatingOrbit,
    /// Coast time from burnout to apogee (s).
    pub coast_time_s: f64,
    /// Circularization impulse at apogee (m/s), signed as [`circularization_dv_m_s`].
    pub circularization_dv_m_s: f64,
    /// Propellant burnt by the circularization (kg), for the impulse magnitude `|Δv|`.
    pub circularization_propellant_kg: f64,
    /// Vehicle mass after circularization (kg): burnout mass minus that propellant.
    pub final_mass_kg: f64,
    /// Apogee altitude above `earth_radius_m` (m): the apogee reached (the final circular orbit's
    /// altitude for [`burn_coast_burn`]; [`burn_coast_burn_to`] ends in its target instead).
    pub apogee_altitude_m: f64,
    /// Perigee altitude of the transfer orbit above `earth_radius_m` (m); negative if the transfer
    /// orbit dips below the surface (harmless when burnout is before apogee).
    pub perigee_altitude_m: f64,
}

/// Whole burn-coast-burn from the burnout inertial state.
///
/// Inputs: burnout radius `r_m` (m, from the Earth's centre), inertial radial velocity
/// `v_radial_m_s` (m/s, positive up), inertial eastward velocity `v_horizontal_m_s` (m/s), burnout
/// mass `mass_kg` (kg), vacuum specific impulse of the circularization engine `isp_vac_s` (s),
/// reference Earth radius for altitudes `earth_radius_m` (m, e.g. [`EARTH_EQUATORIAL_RADIUS_M`])
/// and gravitational parameter `mu` (m³/s², e.g. [`MU_EARTH_M3_S2`]).
///
/// The propellant is computed for the impulse magnitude `|Δv|`, so rounding noise on a circular
/// orbit never yields negative propellant. Errors as [`osculating`], plus
/// [`OrbitError::NonFinite`] unless `mass_kg > 0`, `isp_vac_s > 0` and `earth_radius_m ≥ 0`, all
/// finite. A burnout radius below `earth_radius_m` is not rejected (only `r ≤ 0` is).
pub fn burn_coast_burn(
    r_m: f64,
    v_radial_m_s: f64,
    v_horizontal_m_s: f64,
    mass_kg: f64,
    isp_vac_s: f64,
    earth_radius_m: f64,
    mu: f64,
) -> Result<Insertion, OrbitError> {
    let params_ok = mass_kg.is_finite()
        && isp_vac_s.is_finite()
        && earth_radius_m.is_finite()
        && mass_kg > 0.0
        && isp_vac_s > 0.0
        && earth_radius_m >= 0.0;
    if !params_ok {
        return Err(OrbitError::NonFinite);
    }
    let orbit = osculating(r_m, v_radial_m_s, v_horizontal_m_s, mu)?;
    let coast_time_s = time_to_apogee_s(&orbit, mu);
    let dv = circularization_dv_m_s(&orbit, mu);
    let propellant = rocket_propellant_kg(mass_kg, dv.abs(), isp_vac_s);
    Ok(Insertion {
        orbit,
        coast_time_s,
        circularization_dv_m_s: dv,
        circularization_propellant_kg: propellant,
        final_mass_kg: mass_kg - propellant,
        apogee_altitude_m: orbit.apogee_radius_m - earth_radius_m,
        perigee_altitude_m: orbit.perigee_radius_m - earth_radius_m,
    })
}

/// [`burn_coast_burn`] into the circular orbit of radius `target_radius_m` (m): the burn at apogee
/// and the trim burn at the target of the module docs, their magnitudes summed into
/// `circularization_dv_m_s` (positive; when the apogee is exactly the target it is the signed
/// circularization of [`burn_coast_burn`], bit for bit) and `circularization_propellant_kg`; the
/// second element of the result is `|Δv₂|`. The coast time is to the apogee burn (the trim half an orbit later is not
/// counted). `apogee_altitude_m` stays the apogee reached. A non-finite or non-positive
/// `target_radius_m` is [`OrbitError::NonFinite`].
#[allow(clippy::too_many_arguments)]
pub fn burn_coast_burn_to(
    r_m: f64,
    v_radial_m_s: f64,
    v_horizontal_m_s: f64,
    mass_kg: f64,
    isp_vac_s: f64,
    earth_radius_m: f64,
    target_radius_m: f64,
    mu: f64,
) -> Result<(Insertion, f64), OrbitError> {
    if !(target_radius_m.is_finite() && target_radius_m > 0.0) {
        return Err(OrbitError::NonFinite);
    }
    let ins = burn_coast_burn(
        r_m,
        v_radial_m_s,
        v_horizontal_m_s,
        mass_kg,
        isp_vac_s,
        earth_radius_m,
        mu,
    )?;
    let r_a = ins.orbit.apogee_radius_m;
    if r_a == target_radius_m {
        return Ok((ins, 0.0));
    }
    let (dv1, dv2) = apogee_to_circular_dv_m_s(&ins.orbit, target_radius_m, mu);
    let total = dv1.abs() + dv2.abs();
    if !total.is_finite() {
        return Err(OrbitError::NonFinite);
    }
    let propellant = rocket_propellant_kg(mass_kg, total, isp_vac_s);
    Ok((
        Insertion {
            circularization_dv_m_s: total,
            circularization_propellant_kg: propellant,
            final_mass_kg: mass_kg - propellant,
            ..ins
        },
        dv2.abs(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    const MU: f64 = MU_EARTH_M3_S2;
    const R_LEO_M: f64 = 6_678_000.0;
    const R_GEO_M: f64 = 42_164_000.0;

    fn rel(x: f64, reference: f64) -> f64 {
        ((x - reference) / reference).abs()
    }

    #[test]
    fn burn_coast_burn_to_target_is_the_hohmann_pair_from_a_circular_orbit_and_continuous() {
        // From a circular orbit at r1 into r2: exactly Hohmann's two burns.
        let r1 = R_LEO_M;
        let r2 = R_LEO_M + 20_000.0;
        let v1 = math::sqrt(MU / r1);
        let (ins, trim) = burn_coast_burn_to(
            r1,
            0.0,
            v1,
            10_000.0,
            450.0,
            EARTH_EQUATORIAL_RADIUS_M,
            r2,
            MU,
        )
        .unwrap();
        let (h1, h2) = hohmann_dv_m_s(r1, r2, MU);
        assert!(
            (ins.circularization_dv_m_s - (h1 + h2)).abs() < 1e-9,
            "{ins:?}"
        );
        assert!((trim - h2).abs() < 1e-9);
        let want = rocket_propellant_kg(10_000.0, h1 + h2, 450.0);
        assert!((ins.circularization_propellant_kg - want).abs() < 1e-9 * want);
        // A transfer orbit whose apogee is the target: the plain circularization, bit for bit.
        let (r, vr, vt) = (6_430_000.0, 60.0, 7_950.0);
        let plain =
            burn_coast_burn(r, vr, vt, 20_000.0, 450.0, EARTH_EQUATORIAL_RADIUS_M, MU).unwrap();
        let ra = plain.orbit.apogee_radius_m;
        // The insertion from burnout speed components (vr, vt_m_s) into the orbit at `target_m`.
        let to = |vt_m_s: f64, target_m: f64| {
            burn_coast_burn_to(
                r,
                vr,
                vt_m_s,
                20_000.0,
                450.0,
                EARTH_EQUATORIAL_RADIUS_M,
                target_m,
                MU,
            )
            .unwrap()
        };
        let (same, t0) = to(vt, ra);
        assert_eq!(same, plain);
        assert_eq!(t0, 0.0);
        // Continuous in the target: 1 m off costs a millimetre per second or so.
        let dv = |target: f64| to(vt, target).0.circularization_dv_m_s;
        let base = plain.circularization_dv_m_s;
        assert!(
            (dv(ra + 1.0) - base).abs() < 2e-3,
            "{}",
            dv(ra + 1.0) - base
        );
        // The cost of an apogee error for a fixed target (ra): burnout states 0.25 m/s slower and
        // faster reach apogees ≈ 0.83 km short and high; per km of error the insertion costs
        // ≈ 0.3 m/s more than from the exact state, either side.
        for dvt in [-0.25, 0.25] {
            let (ins, _) = to(vt + dvt, ra);
            let err_km = (ins.orbit.apogee_radius_m - ra) / 1000.0;
            let per_km = (ins.circularization_dv_m_s - base) / err_km.abs();
            println!("apogee error {err_km:+.3} km: {per_km:+.4} m/s per km");
            assert!(err_km.abs() > 0.5 && err_km.abs() < 1.2, "{err_km}");
            assert!(per_km > 0.2 && per_km < 0.4, "{per_km}");
        }
        assert!(burn_coast_burn_to(
            r,
            vr,
            vt,
            1.0,
            450.0,
            EARTH_EQUATORIAL_RADIUS_M,
            f64::NAN,
            MU
        )
        .is_err());
    }

    #[test]
    fn burn_coast_burn_from_hohmann_perigee_gives_half_period_and_second_burn() {
        let (dv1, dv2) = hohmann_dv_m_s(R_LEO_M, R_GEO_M, MU);
        let v_perigee = math::sqrt(MU / R_LEO_M) + dv1;
        let ins = burn_coast_burn(
            R_LEO_M,
            0.0,
            v_perigee,
            10_000.0,
            450.0,
            EARTH_EQUATORIAL_RADIUS_M,
            MU,
        );
        let Ok(ins) = ins else {
            panic!("unexpected {ins:?}");
        };
        let a_t = 0.5 * (R_LEO_M + R_GEO_M);
        let half_period = PI * math::sqrt(a_t * a_t * a_t / MU);
        println!(
            "coast {:.9} s vs half period {:.9} s (rel {:.3e}); dv {:.9} vs dv2 {:.9} m/s (rel {:.3e})",
            ins.coast_time_s,
            half_period,
            rel(ins.coast_time_s, half_period),
            ins.circularization_dv_m_s,
            dv2,
            rel(ins.circularization_dv_m_s, dv2)
        );
        assert_eq!(ins.orbit.true_anomaly_rad, 0.0);
        assert!(rel(ins.coast_time_s, half_period) < 1e-9);
        // python3: pi*sqrt(at**3/mu) = 18990.051838481286 s
        assert!(rel(ins.coast_time_s, 18_990.051_838_481_286) < 1e-9);
        assert!(rel(ins.circularization_dv_m_s, dv2) < 1e-9);
        assert!(rel(ins.orbit.apogee_radius_m, R_GEO_M) < 1e-9);
        assert!(rel(ins.orbit.perigee_radius_m, R_LEO_M) < 1e-9);
        assert!(rel(ins.orbit.semi_major_axis_m, a_t) < 1e-12);
        let e_t = (R_GEO_M - R_LEO_M) / (R_GEO_M + R_LEO_M);
        assert!((ins.orbit.eccentricity - e_t).abs() < 1e-12);
    }

    #[test]
    fn circular_state_has_zero_eccentricity_and_zero_dv() {
        for r in [6_578_137.0, R_LEO_M, 7_000_000.0, 26_560_000.0, R_GEO_M] {
            let v = math::sqrt(MU / r);
            let ins = burn_coast_burn(r, 0.0, v, 5_000.0, 450.0, EARTH_EQUATORIAL_RADIUS_M, MU);
            let Ok(ins) = ins else {
                panic!("unexpected {ins:?}");
            };
            println!(
                "r = {r} m: e = {:.3e}, dv = {:.3e} m/s, propellant = {:.3e} kg",
                ins.orbit.eccentricity,
                ins.circularization_dv_m_s,
                ins.circularization_propellant_kg
            );
            assert!(ins.orbit.eccentricity < 1e-12);
            assert_eq!(ins.orbit.true_anomaly_rad, 0.0);
            assert_eq!(ins.coast_time_s, 0.0);
            assert!(ins.circularization_dv_m_s.abs() < 1e-9);
            assert!(ins.circularization_propellant_kg >= 0.0);
            assert!(ins.circularization_propellant_kg < 1e-9);
            assert!(rel(ins.orbit.apogee_radius_m, r) < 1e-12);
            assert!(rel(ins.orbit.perigee_radius_m, r) < 1e-12);
        }
    }

    #[test]
    fn escape_burnout_is_rejected() {
        let r = R_LEO_M;
        let v_esc = math::sqrt(2.0 * MU / r);
        assert_eq!(
            burn_coast_burn(r, 0.0, 2.0 * v_esc, 1_000.0, 450.0, 6.4e6, MU),
            Err(OrbitError::Escape)
        );
    }

    #[test]
    fn non_finite_or_non_positive_burnout_parameters_are_rejected() {
        let (r, vr, vt) = (R_LEO_M, 10.0, 7_700.0);
        let re = EARTH_EQUATORIAL_RADIUS_M;
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(
                burn_coast_burn(r, vr, vt, bad, 450.0, re, MU),
                Err(OrbitError::NonFinite)
            );
            assert_eq!(
                burn_coast_burn(r, vr, vt, 1_000.0, bad, re, MU),
                Err(OrbitError::NonFinite)
            );
            assert_eq!(
                burn_coast_burn(r, vr, vt, 1_000.0, 450.0, bad, MU),
                Err(OrbitError::NonFinite)
            );
            assert_eq!(
                burn_coast_burn(bad, vr, vt, 1_000.0, 450.0, re, MU),
                Err(OrbitError::NonFinite)
            );
        }
        assert_eq!(
            burn_coast_burn(r, vr, vt, 0.0, 450.0, re, MU),
            Err(OrbitError::NonFinite)
        );
        assert_eq!(
            burn_coast_burn(r, vr, vt, 1_000.0, 0.0, re, MU),
            Err(OrbitError::NonFinite)
        );
        assert_eq!(
            burn_coast_burn(r, vr, vt, 1_000.0, 450.0, -1.0, MU),
            Err(OrbitError::NonFinite)
        );
    }

    #[test]
    fn rocket_propellant_matches_rocket_equation_by_hand() {
        // python3: 1000*(1 - exp(-1467/(9.80665*450))) = 282.8193269740271 kg
        let m_p = rocket_propellant_kg(1_000.0, 1_467.0, 450.0);
        println!("m_p(1000 kg, 1467 m/s, 450 s) = {m_p:.12} kg");
        assert!(rel(m_p, 282.819_326_974_027_1) < 1e-12);
        // The formula written out, for a spread of burns.
        for (m0, dv, isp) in [
            (5_000.0, 100.0, 320.0),
            (80_000.0, 9_000.0, 455.0),
            (1.0, 1.0, 300.0),
        ] {
            let by_hand = m0 * (1.0 - math::exp(-dv / (G0_M_S2 * isp)));
            let m_p = rocket_propellant_kg(m0, dv, isp);
            assert!(rel(m_p, by_hand) < 1e-12, "{m_p} vs {by_hand}");
            // Inverse: Δv = g0·Isp·ln(m0/m_f).
            let dv_back = G0_M_S2 * isp * math::ln(m0 / (m0 - m_p));
            assert!(rel(dv_back, dv) < 1e-10);
        }
        assert_eq!(rocket_propellant_kg(1_000.0, 0.0, 450.0), 0.0);
        // Tiny burn: m_p = m0·x·(1 − x/2 + x²/6 − …), x = Δv/(g0·Isp).
        let x = 1e-6 / (G0_M_S2 * 450.0);
        let series = 1_000.0 * x * (1.0 - 0.5 * x + x * x / 6.0);
        assert!(rel(rocket_propellant_kg(1_000.0, 1e-6, 450.0), series) < 1e-14);
    }

    #[test]
    fn burn_coast_burn_typical_burnout_mass_bookkeeping() {
        // Burnout at 90 km altitude, climbing at 60 m/s, 7 950 m/s inertial eastward (python3 float64:
        // apogee altitude 437.80258 km, perigee altitude 82.78800 km, ν = 0.2936770 rad).
        let re = EARTH_EQUATORIAL_RADIUS_M;
        let r = re + 90_000.0;
        let ins = burn_coast_burn(r, 60.0, 7_950.0, 20_000.0, 450.0, re, MU);
        let Ok(ins) = ins else {
            panic!("unexpected {ins:?}");
        };
        println!("typical burnout: {ins:?}");
        let o = ins.orbit;
        assert!((ins.apogee_altitude_m - 437_802.580_309_283_9).abs() < 1e-6);
        assert!((ins.perigee_altitude_m - 82_787.997_389_088_4).abs() < 1e-6);
        assert!((o.true_anomaly_rad - 0.293_676_974_566_196_5).abs() < 1e-12);
        // python3 float64 with the closed-form e = sqrt(1 + 2εh²/μ²): coast 2452.824807227727 s,
        // Δv 102.93413791657713 m/s (that e carries ~1e-14 cancellation, hence 1e-10 on Δv).
        assert!(rel(ins.coast_time_s, 2_452.824_807_227_727) < 1e-12);
        assert!(rel(ins.circularization_dv_m_s, 102.934_137_916_577_13) < 1e-10);
        assert!(o.apogee_radius_m > r && o.perigee_radius_m < r);
        let a = o.semi_major_axis_m;
        let period = 2.0 * PI * math::sqrt(a * a * a / MU);
        assert!(ins.coast_time_s > 0.0 && ins.coast_time_s < 0.5 * period);
        assert!(ins.circularization_dv_m_s > 0.0);
        let by_hand = 20_000.0 * (1.0 - math::exp(-ins.circularization_dv_m_s / (G0_M_S2 * 450.0)));
        assert!(rel(ins.circularization_propellant_kg, by_hand) < 1e-12);
        assert_eq!(
            ins.final_mass_kg,
            20_000.0 - ins.circularization_propellant_kg
        );
        assert_eq!(ins.apogee_altitude_m, o.apogee_radius_m - re);
        assert_eq!(ins.perigee_altitude_m, o.perigee_radius_m - re);
        // Circularized speed check: v_a + Δv = sqrt(μ/r_a).
        let v_a = o.angular_momentum_m2_s / o.apogee_radius_m;
        let v_c = math::sqrt(MU / o.apogee_radius_m);
        assert!(rel(v_a + ins.circularization_dv_m_s, v_c) < 1e-14);
    }
}
