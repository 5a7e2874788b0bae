//! Burn-coast-burn orbit insertion in the equatorial plane, analytic two-body (Kepler) model.
//!
//! At rocket burnout the host knows the vehicle's inertial state in the equatorial plane: radius
//! `r` (m) from the Earth's centre, inertial radial velocity `v_r` (m/s, positive up) and inertial
//! horizontal (eastward) velocity `v_t` (m/s). After burnout the vehicle follows the *osculating*
//! Kepler orbit of that state, coasts to apogee, and there an impulsive prograde burn circularizes
//! the orbit. Nothing else (drag, J2, finite burn duration) is modelled.
//!
//! # Equations
//!
//! With `μ` the gravitational parameter (m³/s²) and `v² = v_r² + v_t²`:
//!
//! * specific orbital energy: `ε = v²/2 − μ/r` (J/kg); the orbit is closed only for `ε < 0`;
//! * specific angular momentum: `h = r·v_t` (m²/s); prograde (eastward) flight needs `h > 0`;
//! * semi-major axis: `a = −μ/(2ε)` (m);
//! * eccentricity: `e = sqrt(1 + 2εh²/μ²)`;
//! * perigee and apogee radii: `r_p = a(1 − e)`, `r_a = a(1 + e)` (m);
//! * true anomaly `ν` (rad, in `(−π, π]`) from the eccentricity-vector components
//!   `e·cos ν = h²/(μr) − 1` and `e·sin ν = h·v_r/μ`, i.e. `ν = atan2(e·sin ν, e·cos ν)`;
//! * eccentric anomaly: `E = 2·atan2(sqrt(1 − e)·sin(ν/2), sqrt(1 + e)·cos(ν/2))`, in `(−π, π]`;
//! * mean anomaly (Kepler's equation): `M = E − e·sin E`;
//! * mean motion `n = sqrt(μ/a³)` (rad/s) and time to the next apogee `t = (π − M)/n` (s); for
//!   `ν` in `(−π, π]` this lies in `[0, T)`, `T = 2π/n` the period. Burnout is normally before
//!   apogee (`v_r > 0`, `0 < ν < π`, `t < T/2`); a descending burnout (`ν < 0`) coasts through
//!   perigee to the next apogee (`T/2 < t < T`);
//! * speed at apogee `v_a = h/r_a` and circular speed at `r_a`, `v_c = sqrt(μ/r_a)` (m/s);
//! * circularization impulse `Δv = v_c − v_a` (m/s), `≥ 0` for every ellipse since
//!   `v_a/v_c = sqrt(1 − e)`;
//! * propellant from the rocket equation with vacuum specific impulse `Isp` (s) and standard
//!   gravity `g0`: `m_p = m0·(1 − exp(−Δv/(g0·Isp)))` (kg), final mass `m_f = m0 − m_p`;
//! * Hohmann transfer between circular orbits `r1 → r2`:
//!   `Δv1 = sqrt(μ/r1)·(sqrt(2r2/(r1 + r2)) − 1)`, `Δv2 = sqrt(μ/r2)·(1 − sqrt(2r1/(r1 + r2)))`,
//!   transfer time `π·sqrt(a_t³/μ)` with `a_t = (r1 + r2)/2`.
//!
//! # Numerical notes
//!
//! * The eccentricity is evaluated as `e = sqrt((e·cos ν)² + (e·sin ν)²)` from the two components
//!   above. That is algebraically identical to `sqrt(1 + 2εh²/μ²)` (expand
//!   `(h²/(μr) − 1)² + (h·v_r/μ)²` with `v² = v_r² + v_t²`), but it does not cancel `1` against
//!   `−1 + O(e²)`: on a circular orbit the closed form returns `e ≈ 1e-8` of pure rounding noise,
//!   the component form `e ≈ 1e-16`.
//! * Below [`CIRCULAR_ECCENTRICITY`] the apse line is undefined (at LEO `r_a − r_p = 2ae` is under
//!   1.4 mm): by convention `ν = 0` and the time to apogee is `0` (the vehicle is already "at
//!   apogee" and circularizes at once; `Δv ≈ 0`).
//! * `ν = −π` (possible from `atan2(−0.0, x < 0)`) is normalized to `π`; at `ν = π` exactly the
//!   time to apogee is exactly `0`, not a rounding residue.
//! * A state whose energy is negative but whose computed `e` rounds to `≥ 1`, or whose `a` or `r_a`
//!   overflows, is reported as [`OrbitError::Escape`]: the orbit is not numerically closed.
//! * The propellant formula is evaluated as `m0·2τ/(1 + τ)`, `τ = tanh(Δv/(2·g0·Isp))`, which is the
//!   same quantity (`1 − e^(−x) = 2·tanh(x/2)/(1 + tanh(x/2))`) without the cancellation of
//!   `1 − exp(−x)` for small burns.
//! * All transcendental functions come from [`crate::math`] (portable `libm`), so results are
//!   bit-identical across platforms. No function panics; errors are values.
//!
//! # Sources
//!
//! D. A. Vallado, *Fundamentals of Astrodynamics and Applications* (orbital elements from a state
//! vector, Kepler's equation, Hohmann transfer); H. D. Curtis, *Orbital Mechanics for Engineering
//! Students* (orbit equation, eccentric and mean anomaly, time since periapsis, Hohmann transfer,
//! rocket equation).

use crate::math;
use core::f64::consts::PI;

/// Earth's gravitational parameter `μ` (m³/s², WGS 84 / EGM 96 value).
pub const MU_EARTH_M3_S2: f64 = 3.986004418e14;

/// Standard gravity `g0` used in the rocket equation (m/s²).
pub const G0_M_S2: f64 = 9.80665;

/// Earth's equatorial radius (m, WGS 84); a convenient `earth_radius_m` for [`burn_coast_burn`].
pub const EARTH_EQUATORIAL_RADIUS_M: f64 = 6_378_137.0;

/// Eccentricity (dimensionless) below which an orbit is treated as circular: true anomaly `0` and
/// time to apogee `0` by convention. At 1e-10 the apogee and perigee radii of a LEO differ by less
/// than 1.4 mm, far below the model's fidelity, yet far above the ~1e-16 rounding noise of `e`.
pub const CIRCULAR_ECCENTRICITY: f64 = 1e-10;

/// Osculating Kepler orbit of an equatorial state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OsculatingOrbit {
    /// Semi-major axis `a = −μ/(2ε)` (m), positive for the closed orbits this module accepts.
    pub semi_major_axis_m: f64,
    /// Eccentricity `e` (dimensionless), in `[0, 1)`.
    pub eccentricity: f64,
    /// Perigee radius `r_p = a(1 − e)` from the Earth's centre (m).
    pub perigee_radius_m: f64,
    /// Apogee radius `r_a = a(1 + e)` from the Earth's centre (m).
    pub apogee_radius_m: f64,
    /// True anomaly `ν` of the state (rad), in `(−π, π]`; `0` at perigee, `π` at apogee, `0` by
    /// convention when the orbit is circular (`e <` [`CIRCULAR_ECCENTRICITY`]).
    pub true_anomaly_rad: f64,
    /// Specific orbital energy `ε = v²/2 − μ/r` (J/kg), negative.
    pub specific_energy_j_kg: f64,
    /// Specific angular momentum `h = r·v_t` (m²/s), positive (prograde).
    pub angular_momentum_m2_s: f64,
}

/// Why an osculating orbit could not be formed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OrbitError {
    /// An input was NaN or infinite, a parameter that must be positive (`μ`, mass, specific
    /// impulse) was not, the Earth radius was negative, or an intermediate overflowed.
    NonFinite,
    /// The state is not on a closed orbit: specific energy `ε ≥ 0` (parabolic or hyperbolic), or
    /// `e` rounds to `≥ 1`, or `a` overflows.
    Escape,
    /// Angular momentum `h = r·v_t ≤ 0`: westward or purely radial flight.
    Retrograde,
    /// Radius `r ≤ 0`: the state is at or below the Earth's centre.
    BelowSurface,
}

impl core::fmt::Display for OrbitError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let msg = match self {
            OrbitError::NonFinite => {
                "non-finite input or non-positive parameter (mu, mass, Isp) in orbit computation"
            }
            OrbitError::Escape => {
                "state is not on a closed orbit (specific energy >= 0 or eccentricity >= 1)"
            }
            OrbitError::Retrograde => {
                "angular momentum r * v_horizontal <= 0 (retrograde or purely radial flight)"
            }
            OrbitError::BelowSurface => "orbit radius <= 0",
        };
        f.write_str(msg)
    }
}

/// Osculating Kepler orbit of the equatorial state (`r_m` in m from the Earth's centre,
/// `v_radial_m_s` inertial radial velocity in m/s, positive up, `v_horizontal_m_s` inertial
/// eastward velocity in m/s) under gravitational parameter `mu` (m³/s²).
///
/// Errors, checked in this order: [`OrbitError::NonFinite`] for a NaN or infinite input or
/// `mu ≤ 0`; [`OrbitError::BelowSurface`] for `r ≤ 0`; [`OrbitError::Retrograde`] for
/// `h = r·v_t ≤ 0`; [`OrbitError::Escape`] for `ε ≥ 0`, `e ≥ 1` or an overflowing `a`.
pub fn osculating(
    r_m: f64,
    v_radial_m_s: f64,
    v_horizontal_m_s: f64,
    mu: f64,
) -> Result<OsculatingOrbit, OrbitError> {
    let finite = r_m.is_finite()
        && v_radial_m_s.is_finite()
        && v_horizontal_m_s.is_finite()
        && mu.is_finite();
    if !finite || mu <= 0.0 {
        return Err(OrbitError::NonFinite);
    }
    if r_m <= 0.0 {
        return Err(OrbitError::BelowSurface);
    }
    let h = r_m * v_horizontal_m_s;
    if h <= 0.0 {
        return Err(OrbitError::Retrograde);
    }
    let v2 = v_radial_m_s * v_radial_m_s + v_horizontal_m_s * v_horizontal_m_s;
    let energy = 0.5 * v2 - mu / r_m;
    if energy >= 0.0 {
        return Err(OrbitError::Escape);
    }
    if !(energy.is_finite() && h.is_finite()) {
        return Err(OrbitError::NonFinite);
    }
    // Eccentricity-vector components: e·cosν = h²/(μr) − 1 (h²/(μr) = h·v_t/μ), e·sinν = h·v_r/μ.
    let e_cos = h * v_horizontal_m_s / mu - 1.0;
    let e_sin = h * v_radial_m_s / mu;
    let e = math::sqrt(e_cos * e_cos + e_sin * e_sin);
    if !e.is_finite() {
        return Err(OrbitError::NonFinite);
    }
    if e >= 1.0 {
        return Err(OrbitError::Escape);
    }
    let a = -mu / (2.0 * energy);
    let r_p = a * (1.0 - e);
    let r_a = a * (1.0 + e);
    if !(a.is_finite() && r_a.is_finite()) {
        return Err(OrbitError::Escape);
    }
    let nu = if e < CIRCULAR_ECCENTRICITY {
        0.0
    } else {
        let nu = math::atan2(e_sin, e_cos);
        // atan2(−0.0, x < 0) = −π: that is the apogee, reported as +π.
        if nu <= -PI {
            PI
        } else {
            nu
        }
    };
    Ok(OsculatingOrbit {
        semi_major_axis_m: a,
        eccentricity: e,
        perigee_radius_m: r_p,
        apogee_radius_m: r_a,
        true_anomaly_rad: nu,
        specific_energy_j_kg: energy,
        angular_momentum_m2_s: h,
    })
}

/// Wraps an angle (rad) into `(−π, π]`; angles already in range are returned unchanged.
fn wrap_pi(angle_rad: f64) -> f64 {
    if angle_rad > PI || angle_rad <= -PI {
        let turns = math::floor((PI - angle_rad) / (2.0 * PI));
        angle_rad + 2.0 * PI * turns
    } else {
        angle_rad
    }
}

/// Coast time (s) from the orbit's current true anomaly to the next apogee, under gravitational
/// parameter `mu` (m³/s²): `t = (π − M)/n`, in `[0, T)`.
///
/// Returns exactly `0` at apogee (`ν = π`) and for a circular orbit
/// (`e <` [`CIRCULAR_ECCENTRICITY`]). A true anomaly outside `(−π, π]` is wrapped into it first.
/// Meant for orbits from [`osculating`]; a hand-built orbit with `e ≥ 1` or `a ≤ 0` gives NaN.
pub fn time_to_apogee_s(orbit: &OsculatingOrbit, mu: f64) -> f64 {
    let e = orbit.eccentricity;
    if e < CIRCULAR_ECCENTRICITY {
        return 0.0;
    }
    let nu = wrap_pi(orbit.true_anomaly_rad);
    if nu == PI {
        return 0.0;
    }
    let half = 0.5 * nu;
    let big_e = 2.0
        * math::atan2(
            math::sqrt(1.0 - e) * math::sin(half),
            math::sqrt(1.0 + e) * math::cos(half),
        );
    let mean = big_e - e * math::sin(big_e);
    let a = orbit.semi_major_axis_m;
    // n = sqrt(μ/a³), written to avoid forming a³.
    let n = math::sqrt(mu / a) / a;
    let t = (PI - mean) / n;
    // M ≤ π analytically; guard the sign without hiding a NaN (f64::max would).
    if t < 0.0 {
        0.0
    } else {
        t
    }
}

/// Circularization impulse at apogee (m/s): `Δv = sqrt(μ/r_a) − h/r_a`, with `mu` in m³/s².
///
/// Positive (prograde) for every ellipse, `≈ 0` (within rounding, either sign) for a circular
/// orbit.
pub fn circularization_dv_m_s(orbit: &OsculatingOrbit, mu: f64) -> f64 {
    let r_a = orbit.apogee_radius_m;
    let v_circular = math::sqrt(mu / r_a);
    let v_apogee = orbit.angular_momentum_m2_s / r_a;
    v_circular - v_apogee
}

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

/// Signed impulses `(Δv1, Δv2)` (m/s, positive = prograde) of a Hohmann transfer from a circular
/// orbit of radius `r1_m` (m) to one of radius `r2_m` (m) under `mu` (m³/s²).
///
/// `Δv1` is applied at `r1` (entering the transfer ellipse), `Δv2` at `r2` (circularizing). For
/// `r2 < r1` both are negative (retrograde) and `hohmann_dv_m_s(r2, r1)` is exactly
/// `(−Δv2, −Δv1)` of `hohmann_dv_m_s(r1, r2)`. Returns `(NaN, NaN)` unless both radii and `mu` are
/// finite and positive.
pub fn hohmann_dv_m_s(r1_m: f64, r2_m: f64, mu: f64) -> (f64, f64) {
    let valid = r1_m.is_finite()
        && r2_m.is_finite()
        && mu.is_finite()
        && r1_m > 0.0
        && r2_m > 0.0
        && mu > 0.0;
    if !valid {
        return (f64::NAN, f64::NAN);
    }
    let sum = r1_m + r2_m;
    let dv1 = math::sqrt(mu / r1_m) * (math::sqrt(2.0 * r2_m / sum) - 1.0);
    let dv2 = math::sqrt(mu / r2_m) * (1.0 - math::sqrt(2.0 * r1_m / sum));
    (dv1, dv2)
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
    /// Apogee altitude above `earth_radius_m` (m): the final circular orbit's altitude.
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

#[cfg(test)]
mod tests {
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
        println!(
            "round trip worst: a rel {worst_a:.3e}, e abs {worst_e:.3e}, e*dnu {worst_nu:.3e}"
        );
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
        assert_eq!(
            burn_coast_burn(r, 0.0, 2.0 * v_esc, 1_000.0, 450.0, 6.4e6, MU),
            Err(OrbitError::Escape)
        );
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
            let re = EARTH_EQUATORIAL_RADIUS_M;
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
        }
        assert_eq!(osculating(r, vr, vt, 0.0), Err(OrbitError::NonFinite));
        assert_eq!(osculating(r, vr, vt, -MU), Err(OrbitError::NonFinite));
        let re = EARTH_EQUATORIAL_RADIUS_M;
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
        // Overflowing intermediates: r·v_t and v² overflow, μ/r overflows for a subnormal r.
        assert!(osculating(1e300, 0.0, 1e300, MU).is_err());
        assert!(osculating(f64::MIN_POSITIVE / 4.0, 0.0, 1e200, MU).is_err());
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
}
