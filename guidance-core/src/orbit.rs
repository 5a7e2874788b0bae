//! Two-body (Kepler) orbits in the equatorial plane: the one orbit module of the project, used
//! onboard (the burnout cut-off) and by the host (burn-coast-burn insertion,
//! `host_sim::physics::insertion`).
//!
//! The state is the vehicle's inertial state in the equatorial plane: radius `r` (m) from the
//! Earth's centre, inertial radial velocity `v_r` (m/s, positive up) and inertial horizontal
//! (eastward) velocity `v_t` (m/s). From the navigation state (relative speed V, flight-path angle
//! γ, r = R_E + h) and the Earth rotation rate ω: `v_r = V·sinγ`, `v_t = V·cosγ + ω·r`.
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
//! * Hohmann transfer between circular orbits `r1 → r2`:
//!   `Δv1 = sqrt(μ/r1)·(sqrt(2r2/(r1 + r2)) − 1)`, `Δv2 = sqrt(μ/r2)·(1 − sqrt(2r1/(r1 + r2)))`,
//!   transfer time `π·sqrt(a_t³/μ)` with `a_t = (r1 + r2)/2`.
//!
//! # One apogee computation
//!
//! [`apogee_radius_m`] (the kernel's onboard apogee for the rocket cut-off, its telemetry and the
//! coast predictor of [`crate::coast`]) is [`osculating`] applied to the navigation state; the
//! host's plant (`host_sim::physics::plant::apogee_altitude_m`) and its burn-coast-burn insertion
//! call the same code. Issue 9 retired the closed form `e = sqrt(1 + 2εh²/μ²)` the cut-off used
//! before.
//!
//! # Numerical notes
//!
//! * [`osculating`] evaluates the eccentricity as `e = sqrt((e·cos ν)² + (e·sin ν)²)` from the two
//!   components above. That is algebraically identical to `sqrt(1 + 2εh²/μ²)` (expand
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
//! * All transcendental functions come from [`crate::math`] (portable `libm`), so results are
//!   bit-identical across platforms. No function panics; errors are values. `no_std`, no
//!   allocation.
//!
//! # Sources
//!
//! D. A. Vallado, *Fundamentals of Astrodynamics and Applications* (orbital elements from a state
//! vector, Kepler's equation, Hohmann transfer); H. D. Curtis, *Orbital Mechanics for Engineering
//! Students*, ch. 2 (orbit equation, eccentric and mean anomaly, time since periapsis, Hohmann
//! transfer).

use crate::math;
use core::f64::consts::PI;

/// Earth's gravitational parameter `μ` (m³/s², WGS 84 / EGM 96 value).
pub const MU_EARTH_M3_S2: f64 = 3.986004418e14;

/// Standard gravity `g0` (m/s²), used in the rocket equation (`host_sim::physics::insertion`) and
/// as [`Planet::EARTH`](crate::Planet::EARTH)`.g0_m_s2`.
pub const G0_M_S2: f64 = 9.80665;

/// Earth's equatorial radius (m, WGS 84); a convenient `earth_radius_m` for
/// `host_sim::physics::insertion::burn_coast_burn`.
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
    elements(r_m, v_radial_m_s, v_horizontal_m_s, mu, true)
}

/// [`osculating`]; the true anomaly only `with_anomaly` (else 0: the apogee alone skips its
/// atan2, ≈ 1,500 soft-float instructions on the M4F, and gets the same bits for the rest).
#[inline(always)]
fn elements(
    r_m: f64,
    v_radial_m_s: f64,
    v_horizontal_m_s: f64,
    mu: f64,
    with_anomaly: bool,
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
    if !with_anomaly {
        // The apogee alone ([`apogee_radius_m`]): the same bits, without the atan2.
        return Ok(OsculatingOrbit {
            semi_major_axis_m: a,
            eccentricity: e,
            perigee_radius_m: r_p,
            apogee_radius_m: r_a,
            true_anomaly_rad: 0.0,
            specific_energy_j_kg: energy,
            angular_momentum_m2_s: h,
        });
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
    let (sin_half, cos_half) = math::sin_cos(0.5 * nu);
    let big_e = 2.0
        * math::atan2(
            math::sqrt(1.0 - e) * sin_half,
            math::sqrt(1.0 + e) * cos_half,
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

/// Signed impulses `(Δv1, Δv2)` (m/s, positive = prograde) from the apogee of `orbit` into the
/// circular orbit of radius `target_radius_m` (m), `mu` in m³/s²: at the apogee r_a onto the
/// ellipse of apsides r_a and r_t, half an orbit later the circularization at r_t,
///
/// ```text
/// Δv1 = sqrt(2μ·r_t/(r_a·(r_a + r_t))) − h/r_a,   Δv2 = sqrt(μ/r_t) − sqrt(2μ·r_a/(r_t·(r_a + r_t)))
/// ```
///
/// (Curtis §6.2; from a circular orbit it is [`hohmann_dv_m_s`]). No validation: non-finite or
/// non-positive inputs give non-finite or meaningless values, which the callers check.
pub fn apogee_to_circular_dv_m_s(
    orbit: &OsculatingOrbit,
    target_radius_m: f64,
    mu: f64,
) -> (f64, f64) {
    let r_a = orbit.apogee_radius_m;
    let rt = target_radius_m;
    let sum = r_a + rt;
    let v_a = orbit.angular_momentum_m2_s / r_a;
    let dv1 = math::sqrt(2.0 * mu * rt / (r_a * sum)) - v_a;
    let dv2 = math::sqrt(mu / rt) - math::sqrt(2.0 * mu * r_a / (rt * sum));
    (dv1, dv2)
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

/// Onboard apogee radius (m) of the osculating orbit of the navigation state: `speed_m_s`
/// relative speed (m/s), `gamma_rad` flight-path angle (rad), `radius_m` = R_E + h (m),
/// `omega_rad_s` Earth rotation rate (rad/s), `mu_m3_s2` (m³/s²).
///
/// ```text
/// v_r = V·sinγ,  v_t = V·cosγ + ω·r,  r_a = osculating(r, v_r, v_t, μ).apogee_radius_m
/// ```
///
/// The robust element form of [`osculating`] (eccentricity from its two components, no
/// `1 − (1 − e²)` cancellation). The one apogee of the project: the kernel's cut-off, its
/// telemetry, the coast predictor ([`crate::coast`]) and the host's plant all call it.
/// `f64::INFINITY` for an escape state ([`OrbitError::Escape`]); `radius_m` itself for a
/// retrograde, radial, non-finite or below-centre state (no orbit worth cutting off for).
pub fn apogee_radius_m(
    speed_m_s: f64,
    gamma_rad: f64,
    radius_m: f64,
    omega_rad_s: f64,
    mu_m3_s2: f64,
) -> f64 {
    let (sin_gamma, cos_gamma) = math::sin_cos(gamma_rad);
    apogee_radius_trig_m(
        speed_m_s,
        sin_gamma,
        cos_gamma,
        radius_m,
        omega_rad_s,
        mu_m3_s2,
    )
}

/// [`apogee_radius_m`] with `sin γ` and `cos γ` given (`sin_gamma`, `cos_gamma` [-]): the same
/// bits when they are `math::sin(γ)` and `math::cos(γ)`; for a caller that has them already (the
/// sliced coast predictor, [`crate::coast::CoastPredictor`]), m.
pub fn apogee_radius_trig_m(
    speed_m_s: f64,
    sin_gamma: f64,
    cos_gamma: f64,
    radius_m: f64,
    omega_rad_s: f64,
    mu_m3_s2: f64,
) -> f64 {
    let vr = speed_m_s * sin_gamma;
    let vt = speed_m_s * cos_gamma + omega_rad_s * radius_m;
    match elements(radius_m, vr, vt, mu_m3_s2, false) {
        Ok(o) => o.apogee_radius_m,
        Err(OrbitError::Escape) => f64::INFINITY,
        Err(_) => radius_m,
    }
}

#[cfg(test)]
mod tests;
