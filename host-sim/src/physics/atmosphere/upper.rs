//! The U.S. Standard Atmosphere 1976 above 86 km (the standard's part 2, the upper atmosphere),
//! as the host's truth air from 86 to 1000 km.
//!
//! # Source
//!
//! NOAA / NASA / USAF, *U.S. Standard Atmosphere, 1976*, NOAA-S/T 76-1562, part 2 (equations of
//! the kinetic temperature above 86 km, sec. 1.2.5) and part 4, Table I (geometric-altitude
//! tables of pressure and total mass density, 86–1000 km). The tabulated values below were
//! checked against independent transcriptions of Table I (e.g. the 28-level density table of
//! Vallado, *Fundamentals of Astrodynamics and Applications*, and public US76 implementations).
//!
//! # Temperature (kinetic, analytic profile of the standard)
//!
//! With `z` the geometric altitude in km:
//!
//! ```text
//! 86 ≤ z < 91:    T = 186.8673 K                                   (isothermal)
//! 91 ≤ z < 110:   T = Tc + A·sqrt(1 − ((z − 91)/a)²),  Tc = 263.1905 K, A = −76.3232 K,
//!                 a = −19.9429 km                                  (elliptical)
//! 110 ≤ z < 120:  T = 240 K + 12 K/km·(z − 110)                     (linear)
//! z ≥ 120:        T = T∞ − (T∞ − T10)·exp(−λ·ξ),  ξ = (z − 120)·(r0 + 120)/(r0 + z),
//!                 T∞ = 1000 K, T10 = 360 K, λ = 0.01875 /km, r0 = 6356.766 km
//! ```
//!
//! # Density, pressure, speed of sound
//!
//! Log-linear interpolation of the tabulated total mass density ρ and pressure p at the knots of
//! [`KNOTS`] (86, 90, 95, 100, 110, 120, 130, 140, 150, 160, 180, 200, 250, 300, 400, 500, 600,
//! 700, 800, 900, 1000 km): in a segment `[z1, z2]`,
//! `ρ = ρ1·(ρ2/ρ1)^((z − z1)/(z2 − z1))`, so the density scale height is the segment's constant
//! `Hρ = (z2 − z1)/ln(ρ1/ρ2)` (the model's exact derivative). The first knot is placed at the top
//! of the hydrostatic model (z86 ≈ 85 999.95 m) with that model's own ρ and p there
//! (6.95782e-6 kg/m³ and 0.373384 Pa against the table's 6.958e-6 and 0.37338), so ρ and p are
//! continuous at 86 km. The speed of sound is `a = sqrt(γ·p/ρ)` (γ = 1.4), i.e.
//! `sqrt(γ·R*·T/M)` with the standard's mean molar mass M(z) implied by p/ρ/T; it is continuous at
//! 86 km too. The temperature steps from the hydrostatic model's molecular-scale 186.946 K to the
//! kinetic 186.8673 K at 86 km (0.04 %, the standard's own TM/T distinction); T is reported, not
//! used by the other fields.

use crate::math;

/// Tabulated US76 upper atmosphere: (geometric altitude m, total mass density kg/m³, pressure Pa).
/// The first row is the top of the hydrostatic model (module docs).
pub(super) const KNOTS: [(f64, f64, f64); 21] = [
    (super::Z_TOP_M, super::RHO_TOP_KG_M3, super::P_TOP_PA),
    (90_000.0, 3.416e-6, 1.8359e-1),
    (95_000.0, 1.393e-6, 7.5966e-2),
    (100_000.0, 5.604e-7, 3.2011e-2),
    (110_000.0, 9.708e-8, 7.1042e-3),
    (120_000.0, 2.222e-8, 2.5382e-3),
    (130_000.0, 8.152e-9, 1.2505e-3),
    (140_000.0, 3.831e-9, 7.2028e-4),
    (150_000.0, 2.076e-9, 4.5422e-4),
    (160_000.0, 1.233e-9, 3.0395e-4),
    (180_000.0, 5.194e-10, 1.5271e-4),
    (200_000.0, 2.541e-10, 8.4736e-5),
    (250_000.0, 6.073e-11, 2.4767e-5),
    (300_000.0, 1.916e-11, 8.7704e-6),
    (400_000.0, 2.803e-12, 1.4518e-6),
    (500_000.0, 5.215e-13, 3.0236e-7),
    (600_000.0, 1.137e-13, 8.2130e-8),
    (700_000.0, 3.070e-14, 3.1908e-8),
    (800_000.0, 1.136e-14, 1.7036e-8),
    (900_000.0, 5.759e-15, 1.0873e-8),
    (1_000_000.0, 3.561e-15, 7.5138e-9),
];

/// Kinetic temperature of the standard above 86 km (module docs), K; `z_m` geometric altitude, m.
pub(super) fn temperature_k(z_m: f64) -> f64 {
    let z = z_m / 1000.0;
    if z < 91.0 {
        186.8673
    } else if z < 110.0 {
        let u = (z - 91.0) / -19.9429;
        let s = 1.0 - u * u;
        263.1905 - 76.3232 * math::sqrt(if s > 0.0 { s } else { 0.0 })
    } else if z < 120.0 {
        240.0 + 12.0 * (z - 110.0)
    } else {
        let r0 = 6_356.766;
        let xi = (z - 120.0) * (r0 + 120.0) / (r0 + z);
        1000.0 - (1000.0 - 360.0) * math::exp(-0.01875 * xi)
    }
}

/// (ρ kg/m³, p Pa, Hρ m) at geometric altitude `z_m` (m) in [z86, 1000 km], log-linear in the
/// segment of [`KNOTS`] that contains it.
pub(super) fn density_pressure_scale(z_m: f64) -> (f64, f64, f64) {
    let mut lo = KNOTS[0];
    let mut hi = KNOTS[1];
    for pair in KNOTS.windows(2) {
        if let [a, b] = pair {
            lo = *a;
            hi = *b;
            if z_m < b.0 {
                break;
            }
        }
    }
    let (z1, r1, p1) = lo;
    let (z2, r2, p2) = hi;
    let f = (z_m - z1) / (z2 - z1);
    let ln_r = math::ln(r2 / r1);
    let rho = r1 * math::exp(f * ln_r);
    let p = p1 * math::exp(f * math::ln(p2 / p1));
    (rho, p, -(z2 - z1) / ln_r)
}
