//! U.S. Standard Atmosphere 1976 (geometric altitude input), 0–1000 km: the hydrostatic model to
//! 86 km (this module) and the standard's upper atmosphere above ([`upper`]), with documented
//! clamps below −5 km and above 1000 km.
//!
//! # Source
//!
//! NOAA / NASA / USAF, *U.S. Standard Atmosphere, 1976*, NOAA-S/T 76-1562
//! (U.S. Government Printing Office, Washington D.C., October 1976), part 1
//! (the hydrostatic model from 0 to 86 km).
//!
//! # Constants
//!
//! | symbol | value | unit | meaning |
//! |---|---|---|---|
//! | g0 | 9.80665 | m/s² | standard sea-level gravity (also the unit of geopotential, m′) |
//! | R* | 8.31432 | J/(mol·K) | universal gas constant as adopted by the 1976 standard |
//! | M0 | 0.0289644 | kg/mol | sea-level mean molar mass of air (used at all altitudes: `M = M0`) |
//! | γ | 1.4 | — | ratio of specific heats of air |
//! | r0 | 6356766 | m | effective Earth radius for the geopotential conversion |
//!
//! # Equations
//!
//! Geometric altitude `z` (m) is converted to geopotential altitude `H` (m′):
//!
//! ```text
//! H = r0·z / (r0 + z)            dH/dz = (r0 / (r0 + z))²
//! ```
//!
//! Seven hydrostatic layers from `H = 0` to `H = 84 852 m′` (≈ 86 km geometric),
//! with base geopotential `Hb`, base temperature `Tb`, lapse rate `L` and base
//! pressure `pb`:
//!
//! | layer | Hb (m′) | Tb (K) | L (K/m′) |
//! |---|---|---|---|
//! | 0 | 0 | 288.150 | −0.0065 |
//! | 1 | 11 000 | 216.650 | 0 |
//! | 2 | 20 000 | 216.650 | +0.0010 |
//! | 3 | 32 000 | 228.650 | +0.0028 |
//! | 4 | 47 000 | 270.650 | 0 |
//! | 5 | 51 000 | 270.650 | −0.0028 |
//! | 6 | 71 000 | 214.650 | −0.0020 |
//!
//! * gradient layer (`L ≠ 0`): `T = Tb + L·(H − Hb)`, `p = pb·(Tb/T)^(g0·M0/(R*·L))`
//!   (evaluated as `pb·exp((g0·M0/(R*·L))·ln(Tb/T))`)
//! * isothermal layer (`L = 0`): `T = Tb`, `p = pb·exp(−g0·M0·(H − Hb)/(R*·Tb))`
//! * density `ρ = p·M0/(R*·T)`, speed of sound `a = sqrt(γ·R*·T/M0)`.
//!
//! `T` here is the standard's molecular-scale temperature `TM`; because the molar
//! mass is held at `M0`, it equals the kinetic temperature everywhere the
//! standard defines `M = M0` (up to 80 km) and differs from it by at most 0.04 %
//! between 80 and 86 km (186.946 K vs. 186.87 K at 86 km), exactly as in the
//! standard's own hydrostatic tables for `p` and `ρ`.
//!
//! The base pressures `pb` are not the 7-digit values printed in the standard:
//! they are the full-precision values of the hydrostatic chain itself, starting
//! from `p = 101 325 Pa` at `H = 0` (the unit tests re-derive them bit for bit),
//! so `T`, `p`, `ρ` and `a` are continuous at every layer boundary.
//!
//! # Density scale height
//!
//! `Hρ = −ρ/(dρ/dz)` is evaluated analytically. With `ρ ∝ p/T`,
//! `dp/dH = −ρ·g0 = −p·g0·M0/(R*·T)` and `dT/dH = L`:
//!
//! ```text
//! d ln ρ / dH = d ln p / dH − d ln T / dH = −(g0·M0/R* + L) / T
//! d ln ρ / dz = (d ln ρ / dH)·(dH/dz)
//! Hρ = T·((r0 + z)/r0)² / (g0·M0/R* + L)
//! ```
//!
//! which covers the isothermal layers with `L = 0`. The denominator is always
//! positive (`g0·M0/R* ≈ 0.03416 K/m′` is larger than any `|L|`), so `Hρ > 0`.
//!
//! **Blended across the layer bases (the air data's Hρ).** The standard's temperature is
//! piecewise linear, so `dρ/dz` and with it `Hρ` step at every layer base (7,859 → 6,364 m at
//! the tropopause, 11 km′). `Hρ` is what the navigation hands the guidance
//! (`NavInput::density_scale_height_m`: the q-hold's `sinγ_q = H·(2V̇/V − q̇_c/q)/V`), and a
//! guidance input that steps in altitude makes the tick at which the step is crossed a
//! discontinuity of the whole flight: at the tropopause the command α moved by 1.4·10⁻³ rad
//! for one tick, and the sizing residual of the reference mission stepped by 1.8·10⁻⁶ (in the
//! volume ratio, 1,100 times the sizing tolerance) as the crossing moved from one tick to the
//! next (`docs/performance.md`, "Eighth session"). So `L` in the formula above is blended
//! within `w` = [`LAPSE_BLEND_HALF_WIDTH_M`] = 500 m′ of each base Hb by the smoothstep
//! `S(x) = x²·(3 − 2x)`, `x = (H − Hb + w)/(2w)`: `L = L_below + (L_above − L_below)·S(x)`,
//! so `Hρ` is C¹ in altitude, the layer's own closed form from `|H − Hb| ≥ w` out (bit for
//! bit), and at a base the two layers' mean lapse rate. The real atmosphere's lapse rate has no
//! corners either (a tropopause is a layer of the order of a kilometre). T, p, ρ and a are the
//! standard's, unblended (the vehicle flies the standard; only the guidance's `Hρ` input is
//! smoothed). The 86-km junction to the upper atmosphere's segment-wise `Hρ` is not blended
//! (above the air-breathing flight: the guidance's laws do not read `Hρ` there).
//!
//! # Extensions outside the standard's 0–86 km hydrostatic range
//!
//! * **Below 0 m:** layer 0 (`L = −0.0065 K/m′`) is continued down to
//!   `z = −5 km` (T ≈ 320.7 K); below −5 km the state is held at its −5 km value.
//! * **Above 86 km:** the standard's upper atmosphere (submodule `upper`): its analytic kinetic
//!   temperature profile (86–91 km isothermal 186.8673 K, 91–110 km elliptical, 110–120 km
//!   +12 K/km, above 120 km exponential towards T∞ = 1000 K with λ = 0.01875/km) and log-linear
//!   interpolation of its tabulated total mass density and pressure at 86, 90, 95, 100, 110, …,
//!   1000 km (Table I of the standard), `a = sqrt(γ·p/ρ)`, `Hρ` the segment's constant
//!   `(z2 − z1)/ln(ρ1/ρ2)`. ρ, p and a are continuous at 86 km (the first knot is the hydrostatic
//!   model's own top); T steps by 0.04 % there (molecular-scale 186.946 K below, kinetic
//!   186.8673 K above). At 300 km ρ = 1.916e-11 kg/m³, at 1000 km 3.561e-15 kg/m³. Above
//!   1000 km the state is held at its 1000 km value (positive, never zero or NaN).
//! * **Non-finite input:** NaN is treated as 0 m; +∞ gives the 1000 km state;
//!   −∞ gives the −5 km state.
//!
//! In the two clamped regions the model is constant, so its derivative formally
//! vanishes; `density_scale_height_m` there reports the value at the clamp
//! altitude (finite and positive) rather than infinity.
//!
//! # Evaluation of the hydrostatic pressure
//!
//! [`us76`] does not call `exp`/`ln` for the pressure. The closed form above is evaluated once,
//! at nodes every [`P_TABLE_DH_M`] = 50 m′ of geopotential altitude from −5 100 m′ to
//! 84 900 m′ (every layer base is a node, so each interval lies inside one layer; the grid of
//! [`crate::physics::hermite`]),
//! together with its exact slope `dp/dH = −p·g0·M0/(R*·T)`. Between nodes the pressure is the
//! cubic Hermite interpolant of those values and slopes (C¹). Its relative error is below
//! `(ΔH/Hp)⁴/384 ≈ 2·10⁻¹¹` (Hp = R*·T/(g0·M0) ≥ 5.47 km the pressure scale height); the unit
//! tests bound it at 1·10⁻¹⁰ against the closed form on a 7 m′ grid (measured worst
//! 1.26·10⁻¹¹). T, ρ, a and Hρ keep their
//! closed forms. The table replaced one `exp` and one `ln` per call (issue 13: about an eighth
//! of a dispersed flight's wall time); it is built once per process, from the same libm calls,
//! so its bits are the same everywhere.
//!
//! All transcendental functions go through `crate::math` (libm), and no fused
//! multiply-add is used, so results are bit-identical on every platform.

use crate::math;
use crate::physics::hermite::Grid;

/// Standard gravity g0, m/s².
const G0_M_S2: f64 = 9.806_65;
/// Universal gas constant R* as adopted by the 1976 standard, J/(mol·K).
const R_STAR_J_MOL_K: f64 = 8.314_32;
/// Sea-level mean molar mass of air M0, kg/mol.
const M0_KG_MOL: f64 = 0.028_964_4;
/// Ratio of specific heats γ, dimensionless.
const GAMMA: f64 = 1.4;
/// Effective Earth radius for the geopotential conversion r0, m.
const R0_M: f64 = 6_356_766.0;
/// Hydrostatic constant g0·M0/R*, K/m′.
const G0_M0_OVER_R_K_M: f64 = G0_M_S2 * M0_KG_MOL / R_STAR_J_MOL_K;

/// Lowest geometric altitude of the model; below it the state is clamped, m.
const Z_MIN_M: f64 = -5_000.0;
/// Highest geometric altitude of the model; above it the state is clamped, m.
const Z_MAX_M: f64 = 1_000_000.0;

/// One hydrostatic layer of the 1976 standard.
#[derive(Debug, Clone, Copy)]
struct Layer {
    /// Base geopotential altitude Hb, m′.
    base_geopotential_m: f64,
    /// Base (molecular-scale) temperature Tb, K.
    base_temperature_k: f64,
    /// Lapse rate L = dT/dH, K/m′.
    lapse_rate_k_m: f64,
    /// Base pressure pb (full-precision hydrostatic chain from 101 325 Pa), Pa.
    base_pressure_pa: f64,
    /// The layer below's lapse rate (this layer's own for layer 0), K/m′: the scale height's
    /// blend at the base (module docs, "Density scale height").
    lapse_below_k_m: f64,
    /// The next layer's base geopotential altitude (+∞ for the top layer), m′.
    top_geopotential_m: f64,
    /// The layer above's lapse rate (this layer's own for the top layer), K/m′.
    lapse_above_k_m: f64,
}

/// A layer of the table without its neighbours ([`with_neighbours`] fills them).
const fn layer(
    base_geopotential_m: f64,
    base_temperature_k: f64,
    lapse_rate_k_m: f64,
    base_pressure_pa: f64,
) -> Layer {
    Layer {
        base_geopotential_m,
        base_temperature_k,
        lapse_rate_k_m,
        base_pressure_pa,
        lapse_below_k_m: lapse_rate_k_m,
        top_geopotential_m: f64::INFINITY,
        lapse_above_k_m: lapse_rate_k_m,
    }
}

/// `layers` with each one's neighbour fields set from the layers below and above it.
const fn with_neighbours(mut layers: [Layer; 7]) -> [Layer; 7] {
    let mut k = 1;
    while k < layers.len() {
        layers[k].lapse_below_k_m = layers[k - 1].lapse_rate_k_m;
        layers[k - 1].top_geopotential_m = layers[k].base_geopotential_m;
        layers[k - 1].lapse_above_k_m = layers[k].lapse_rate_k_m;
        k += 1;
    }
    layers
}

/// The seven layers, ordered by base altitude.
const LAYERS: [Layer; 7] = with_neighbours([
    layer(0.0, 288.15, -0.0065, 101_325.0),
    layer(11_000.0, 216.65, 0.0, P1),
    layer(20_000.0, 216.65, 0.001, P2),
    layer(32_000.0, 228.65, 0.0028, P3),
    layer(47_000.0, 270.65, 0.0, P4),
    layer(51_000.0, 270.65, -0.0028, P5),
    layer(71_000.0, 214.65, -0.002, P6),
]);

/// Base pressure of layer 1 (H = 11 000 m′), Pa.
const P1: f64 = 22_632.063_973_462_926;
/// Base pressure of layer 2 (H = 20 000 m′), Pa.
const P2: f64 = 5_474.888_669_677_779;
/// Base pressure of layer 3 (H = 32 000 m′), Pa.
const P3: f64 = 868.018_684_755_228_8;
/// Base pressure of layer 4 (H = 47 000 m′), Pa.
const P4: f64 = 110.906_305_554_966_22;
/// Base pressure of layer 5 (H = 51 000 m′), Pa.
const P5: f64 = 66.938_873_118_687_48;
/// Base pressure of layer 6 (H = 71 000 m′), Pa.
const P6: f64 = 3.956_420_428_040_740_2;
/// Pressure at the top of layer 6 (H = 84 852 m′), Pa.
const P_TOP_PA: f64 = 0.373_383_589_976_216_96;

/// The topmost hydrostatic layer (layer 6).
const TOP_LAYER: Layer = LAYERS[6];
/// Geopotential altitude of the top of layer 6, m′.
const H_TOP_M: f64 = 84_852.0;
/// Geometric altitude of the top of layer 6 (≈ 85 999.95 m), m.
const Z_TOP_M: f64 = R0_M * H_TOP_M / (R0_M - H_TOP_M);
/// Temperature at the top of layer 6 (186.946 K), computed exactly as layer 6 does, K.
const T_TOP_K: f64 = TOP_LAYER.base_temperature_k
    + TOP_LAYER.lapse_rate_k_m * (H_TOP_M - TOP_LAYER.base_geopotential_m);
/// Density of the hydrostatic model at its top (86 km): the first knot of the upper table, kg/m³.
const RHO_TOP_KG_M3: f64 = P_TOP_PA * M0_KG_MOL / (R_STAR_J_MOL_K * T_TOP_K);

mod upper;

/// Air state at one altitude (all SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirState {
    /// Temperature (molecular-scale temperature of the 1976 standard), K.
    pub temperature_k: f64,
    /// Static pressure, Pa.
    pub pressure_pa: f64,
    /// Density, kg/m³.
    pub density_kg_m3: f64,
    /// Speed of sound, m/s.
    pub speed_of_sound_m_s: f64,
    /// Local density scale height, m: the model's analytic −ρ/(dρ/dz) (not a finite difference)
    /// outside ±500 m′ of each layer base, and inside those bands the same formula with the
    /// lapse rate blended between the two layers' (continuous in altitude; module docs,
    /// "Density scale height").
    pub density_scale_height_m: f64,
}

/// Geometric altitude in metres → air state.
///
/// `altitude_m` is the geometric altitude above mean sea level, m. The 1976
/// standard is used from 0 to 86 km; below 0 m layer 0 is continued down to
/// −5 km and held constant below that; above 86 km the standard's upper
/// atmosphere (kinetic temperature profile, tabulated density and pressure) up
/// to 1000 km, held constant above that. NaN is treated as 0 m, +∞ as 1000 km, −∞ as −5 km.
/// Every field of the result is finite and positive for every input.
pub fn us76(altitude_m: f64) -> AirState {
    let z = if altitude_m.is_nan() {
        0.0
    } else {
        altitude_m.clamp(Z_MIN_M, Z_MAX_M)
    };

    if z > Z_TOP_M {
        let (rho, p, scale) = upper::density_pressure_scale(z);
        return AirState {
            temperature_k: upper::temperature_k(z),
            pressure_pa: p,
            density_kg_m3: rho,
            speed_of_sound_m_s: math::sqrt(GAMMA * p / rho),
            density_scale_height_m: scale,
        };
    }
    let (temperature_k, pressure_pa, density_scale_height_m) = {
        let h = geopotential_m(z);
        let layer = layer_for(h);
        let t = layer_temperature_k(layer, h);
        let p = pressure_table().pressure_pa(h);
        let stretch = (R0_M + z) / R0_M;
        let scale = t * stretch * stretch / (G0_M0_OVER_R_K_M + air_data_lapse_rate_k_m(layer, h));
        (t, p, scale)
    };

    AirState {
        temperature_k,
        pressure_pa,
        density_kg_m3: pressure_pa * M0_KG_MOL / (R_STAR_J_MOL_K * temperature_k),
        speed_of_sound_m_s: math::sqrt(GAMMA * R_STAR_J_MOL_K * temperature_k / M0_KG_MOL),
        density_scale_height_m,
    }
}

/// Geometric altitude `z_m` (m) → geopotential altitude (m′).
fn geopotential_m(z_m: f64) -> f64 {
    R0_M * z_m / (R0_M + z_m)
}

/// The layer containing geopotential altitude `h_m` (m′); layer 0 below its base.
fn layer_for(h_m: f64) -> &'static Layer {
    LAYERS
        .iter()
        .rev()
        .find(|layer| h_m >= layer.base_geopotential_m)
        .unwrap_or(&LAYERS[0])
}

/// Half-width of the band around each layer base over which the scale height's lapse rate is
/// blended, m′ (module docs, "Density scale height").
pub const LAPSE_BLEND_HALF_WIDTH_M: f64 = 500.0;

/// The lapse rate (K/m′) that [`us76`]'s density scale height uses at geopotential `h_m` (m′)
/// in `layer`: the layer's own L, blended with the neighbouring layer's by the smoothstep
/// `S(x) = x²·(3 − 2x)`, `x = (h − Hb + w)/(2w)`, within `w` =
/// [`LAPSE_BLEND_HALF_WIDTH_M`] of a layer base Hb (module docs, "Density scale height"; at
/// the bottom of layer 0 and the top of the top layer the "neighbour" is the layer itself, and
/// the blend its own L exactly).
#[inline(always)]
fn air_data_lapse_rate_k_m(layer: &Layer, h_m: f64) -> f64 {
    let w = LAPSE_BLEND_HALF_WIDTH_M;
    let blend = |below: f64, above: f64, base: f64| {
        let x = ((h_m - base + w) / (2.0 * w)).clamp(0.0, 1.0);
        below + (above - below) * (x * x * (3.0 - 2.0 * x))
    };
    if h_m - layer.base_geopotential_m < w {
        blend(
            layer.lapse_below_k_m,
            layer.lapse_rate_k_m,
            layer.base_geopotential_m,
        )
    } else if layer.top_geopotential_m - h_m < w {
        blend(
            layer.lapse_rate_k_m,
            layer.lapse_above_k_m,
            layer.top_geopotential_m,
        )
    } else {
        layer.lapse_rate_k_m
    }
}

/// Node spacing of the hydrostatic pressure table, m′ (module docs).
pub const P_TABLE_DH_M: f64 = 50.0;
/// First node of the pressure table, m′ (a multiple of the spacing below −5 km's −5 003.9 m′).
const P_TABLE_H0_M: f64 = -5_100.0;
/// Number of intervals from the first node to 84 900 m′, above the top (the grid adds the node
/// after, [`Grid::new`]).
const P_TABLE_INTERVALS: usize = 1_800;

/// The hydrostatic pressure tabulated on geopotential altitude (module docs): one channel,
/// p(H) Pa and dp/dH = −p·g0·M0/(R*·T).
/// (`None` only if the constant grid were invalid: the closed form is used then.)
struct PressureTable(Option<Grid<1>>);

impl PressureTable {
    fn build() -> Self {
        let hi = P_TABLE_H0_M + P_TABLE_DH_M * P_TABLE_INTERVALS as f64;
        Self(Grid::new(P_TABLE_H0_M, hi, P_TABLE_DH_M, |h| {
            let layer = layer_for(h);
            let (t, p) = layer_temperature_pressure(layer, layer.base_pressure_pa, h);
            [(p, -p * G0_M0_OVER_R_K_M / t)]
        }))
    }

    /// p(H), Pa: the table inside its range (every H of −5 km to 86 km geometric), the closed
    /// form outside it (never reached).
    #[inline(always)]
    fn pressure_pa(&self, h_m: f64) -> f64 {
        match self
            .0
            .as_ref()
            .and_then(|g| g.weights(h_m).map(|w| g.value_at(&w, 0)))
        {
            Some(p) => p,
            None => {
                let layer = layer_for(h_m);
                layer_temperature_pressure(layer, layer.base_pressure_pa, h_m).1
            }
        }
    }
}

/// The process's pressure table (built on first use).
fn pressure_table() -> &'static PressureTable {
    static TABLE: std::sync::OnceLock<PressureTable> = std::sync::OnceLock::new();
    TABLE.get_or_init(PressureTable::build)
}

/// Temperature (K) at geopotential `h_m` (m′) inside `layer` (the closed form's T).
fn layer_temperature_k(layer: &Layer, h_m: f64) -> f64 {
    if layer.lapse_rate_k_m == 0.0 {
        layer.base_temperature_k
    } else {
        layer.base_temperature_k + layer.lapse_rate_k_m * (h_m - layer.base_geopotential_m)
    }
}

/// Temperature (K) and pressure (Pa) at geopotential `h_m` (m′) inside `layer`,
/// starting from base pressure `base_pressure_pa` (Pa).
fn layer_temperature_pressure(layer: &Layer, base_pressure_pa: f64, h_m: f64) -> (f64, f64) {
    let dh = h_m - layer.base_geopotential_m;
    if layer.lapse_rate_k_m == 0.0 {
        let t = layer.base_temperature_k;
        let p = base_pressure_pa * math::exp(-G0_M0_OVER_R_K_M * dh / t);
        (t, p)
    } else {
        let t = layer.base_temperature_k + layer.lapse_rate_k_m * dh;
        let exponent = G0_M0_OVER_R_K_M / layer.lapse_rate_k_m;
        // (Tb/T)^e as exp(e·ln(Tb/T)): libm's pow costs about three times exp + ln here, and the
        // two forms differ by a few ulp (|e·ln(Tb/T)| = |ln(p/pb)| < 3 on
        // the hydrostatic layers).
        let p = base_pressure_pa * math::exp(exponent * math::ln(layer.base_temperature_k / t));
        (t, p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// |actual − expected| / |expected|.
    fn rel(actual: f64, expected: f64) -> f64 {
        ((actual - expected) / expected).abs()
    }

    /// Geometric altitude (m) of geopotential altitude `h_m` (m′).
    fn geometric_m(h_m: f64) -> f64 {
        R0_M * h_m / (R0_M - h_m)
    }

    /// T, p, ρ and a of a state (the fields that must be continuous).
    fn continuous_fields(s: &AirState) -> [f64; 4] {
        [
            s.temperature_k,
            s.pressure_pa,
            s.density_kg_m3,
            s.speed_of_sound_m_s,
        ]
    }

    fn assert_continuous(below: &AirState, above: &AirState, what: &str) {
        for (b, a) in continuous_fields(below)
            .iter()
            .zip(continuous_fields(above).iter())
        {
            let r = rel(*a, *b);
            assert!(r < 1e-9, "{what}: {b} below vs {a} above (rel {r:e})");
        }
    }

    fn all_fields(s: &AirState) -> [f64; 5] {
        [
            s.temperature_k,
            s.pressure_pa,
            s.density_kg_m3,
            s.speed_of_sound_m_s,
            s.density_scale_height_m,
        ]
    }

    fn assert_finite_positive(s: &AirState, what: &str) {
        for v in all_fields(s) {
            assert!(v.is_finite() && v > 0.0, "{what}: {s:?}");
        }
    }

    #[test]
    fn matches_1976_reference_values_within_0_1_percent() {
        // (z m, T K, p Pa, rho kg/m3, a m/s)
        let table: [(f64, f64, f64, f64, f64); 5] = [
            (0.0, 288.150, 101_325.0, 1.225_00, 340.29),
            (11_000.0, 216.774, 22_700.0, 0.364_802, 295.15),
            (20_000.0, 216.650, 5_529.3, 8.890_99e-2, 295.07),
            (50_000.0, 270.650, 79.779, 1.026_88e-3, 329.80),
            (86_000.0, 186.946, 0.373_38, 6.957_82e-6, 274.10),
        ];
        for (z, t, p, rho, a) in table {
            let s = us76(z);
            let errs = [
                rel(s.temperature_k, t),
                rel(s.pressure_pa, p),
                rel(s.density_kg_m3, rho),
                rel(s.speed_of_sound_m_s, a),
            ];
            println!(
                "z={z:>6} m  T {:.3e}  p {:.3e}  rho {:.3e}  a {:.3e}   {s:?}",
                errs[0], errs[1], errs[2], errs[3]
            );
            for e in errs {
                assert!(e < 1e-3, "z = {z} m: {s:?} (rel err {e:e})");
            }
        }
    }

    /// US76 Table I (geometric altitude): (z m, kinetic T K, p Pa, rho kg/m3), knots and
    /// off-knot levels (105, 115, 125 km density from the same table).
    #[test]
    fn val_upper_atmosphere_matches_us76_table() {
        let knots: [(f64, f64, f64, f64); 7] = [
            (100_000.0, 195.08, 3.2011e-2, 5.604e-7),
            (120_000.0, 360.0, 2.5382e-3, 2.222e-8),
            (150_000.0, 634.39, 4.5422e-4, 2.076e-9),
            (200_000.0, 854.56, 8.4736e-5, 2.541e-10),
            (300_000.0, 976.01, 8.7704e-6, 1.916e-11),
            (500_000.0, 999.24, 3.0236e-7, 5.215e-13),
            (1_000_000.0, 1000.0, 7.5138e-9, 3.561e-15),
        ];
        for (z, t, p, rho) in knots {
            let s = us76(z);
            println!("z = {z} m: {s:?}");
            assert!(
                rel(s.temperature_k, t) < 1e-3,
                "T({z}) = {}",
                s.temperature_k
            );
            assert!(rel(s.pressure_pa, p) < 1e-9, "p({z}) = {}", s.pressure_pa);
            assert!(
                rel(s.density_kg_m3, rho) < 1e-9,
                "rho({z}) = {}",
                s.density_kg_m3
            );
        }
        // Temperature profile: isothermal to 91 km, 240 K at 110 km.
        assert_eq!(us76(90_500.0).temperature_k, 186.8673);
        assert!(rel(us76(110_000.0).temperature_k, 240.0) < 1e-6);
        // Off-knot densities: log-linear interpolation within 1 % (105 km) and 10 % (115, 125
        // km, where the table's segments are 10 km long across the thermosphere's knee).
        for (z, rho, tol) in [
            (105_000.0, 2.325e-7, 0.01),
            (115_000.0, 4.289e-8, 0.10),
            (125_000.0, 1.291e-8, 0.10),
        ] {
            let r = rel(us76(z).density_kg_m3, rho);
            println!(
                "z = {z} m: rho {} vs {rho} ({r:.3e})",
                us76(z).density_kg_m3
            );
            assert!(r < tol, "rho({z}) off by {r}");
        }
    }

    #[test]
    fn tabulated_pressure_matches_the_closed_form_within_1e_10() {
        let mut worst: f64 = 0.0;
        let mut h = -5_003.0;
        while h <= H_TOP_M {
            let layer = layer_for(h);
            let (t, p) = layer_temperature_pressure(layer, layer.base_pressure_pa, h);
            worst = worst.max(rel(pressure_table().pressure_pa(h), p));
            assert_eq!(layer_temperature_k(layer, h).to_bits(), t.to_bits());
            h += 7.0;
        }
        assert!(worst < 1e-10, "worst relative error {worst:e}");
        // At the nodes the table is the closed form.
        let layer = layer_for(30_000.0);
        let (_, p) = layer_temperature_pressure(layer, layer.base_pressure_pa, 30_000.0);
        assert_eq!(pressure_table().pressure_pa(30_000.0), p);
    }

    #[test]
    fn base_pressures_are_the_hydrostatic_chain_bit_for_bit() {
        let tops = LAYERS
            .iter()
            .skip(1)
            .map(|layer| layer.base_geopotential_m)
            .chain(core::iter::once(H_TOP_M));
        let mut p = 101_325.0_f64;
        for (layer, top) in LAYERS.iter().zip(tops) {
            assert_eq!(layer.base_pressure_pa.to_bits(), p.to_bits(), "{layer:?}");
            p = layer_temperature_pressure(layer, p, top).1;
        }
        assert_eq!(P_TOP_PA.to_bits(), p.to_bits());
        assert_eq!(T_TOP_K, 186.946);
    }

    #[test]
    fn continuous_at_every_layer_boundary() {
        let dz = 1e-6;
        for (lower, upper) in LAYERS.iter().zip(LAYERS.iter().skip(1)) {
            let zb = geometric_m(upper.base_geopotential_m);
            // The two probes really straddle the boundary.
            let below_layer = layer_for(geopotential_m(zb - dz));
            let above_layer = layer_for(geopotential_m(zb + dz));
            assert_eq!(below_layer.base_geopotential_m, lower.base_geopotential_m);
            assert_eq!(above_layer.base_geopotential_m, upper.base_geopotential_m);
            assert_continuous(
                &us76(zb - dz),
                &us76(zb + dz),
                &format!("boundary at {} m'", upper.base_geopotential_m),
            );
        }
    }

    #[test]
    fn continuous_at_86_km_extension_boundary() {
        assert!((Z_TOP_M - 86_000.0).abs() < 0.1);
        let dz = 1e-6;
        let below = us76(Z_TOP_M - dz);
        let above = us76(Z_TOP_M + dz);
        assert!(geopotential_m(Z_TOP_M - dz) <= H_TOP_M);
        // p, rho and a are continuous; T steps from the molecular-scale 186.946 K to the
        // standard's kinetic 186.8673 K (0.04 %).
        for (b, a) in [
            (below.pressure_pa, above.pressure_pa),
            (below.density_kg_m3, above.density_kg_m3),
            (below.speed_of_sound_m_s, above.speed_of_sound_m_s),
        ] {
            assert!(rel(a, b) < 1e-9, "86 km: {b} below vs {a} above");
        }
        assert_eq!(above.temperature_k, 186.8673);
        assert!(rel(above.temperature_k, below.temperature_k) < 5e-4);
        // The 86-90 km segment scale height is within 10 % of the hydrostatic one at 86 km.
        assert!(rel(above.density_scale_height_m, below.density_scale_height_m) < 0.1);
        // The first knot is the hydrostatic model's top, within 0.01 % of the table's 6.958e-6.
        assert!(rel(RHO_TOP_KG_M3, 6.958e-6) < 1e-4);
    }

    #[test]
    fn continuous_at_both_clamps() {
        let dz = 1e-6;
        assert_continuous(&us76(Z_MIN_M - dz), &us76(Z_MIN_M + dz), "-5 km");
        assert_continuous(&us76(Z_MAX_M - dz), &us76(Z_MAX_M + dz), "1000 km");
        assert_eq!(us76(-10_000.0), us76(Z_MIN_M));
        assert_eq!(us76(2_000_000.0), us76(Z_MAX_M));
    }

    #[test]
    fn density_strictly_decreasing_on_100_m_grid_from_minus_5_km_to_300_km() {
        let mut previous = us76(-5_000.0).density_kg_m3;
        for k in 1..=3_050_i32 {
            let z = -5_000.0 + 100.0 * f64::from(k);
            let rho = us76(z).density_kg_m3;
            assert!(rho < previous, "rho({z} m) = {rho} >= {previous}");
            previous = rho;
        }
    }

    #[test]
    fn density_strictly_decreasing_and_positive_up_to_1000_km() {
        let mut previous = us76(300_000.0).density_kg_m3;
        for k in 301..=1_000_i32 {
            let z = 1_000.0 * f64::from(k);
            let s = us76(z);
            assert_finite_positive(&s, "extension");
            assert!(s.density_kg_m3 < previous, "rho({z} m) not decreasing");
            previous = s.density_kg_m3;
        }
        // Held constant (and positive) above 1000 km.
        for z in [1.0e6 + 1.0, 5.0e6, 1.0e9, f64::MAX] {
            assert_eq!(us76(z), us76(Z_MAX_M));
        }
    }

    #[test]
    fn scale_height_matches_central_difference_of_ln_density() {
        let step = 1.0;
        let altitudes = [
            -4_000.0, 500.0, 6_000.0, 15_000.0, 25_000.0, 40_000.0, 49_000.0, 60_000.0, 78_000.0,
            92_000.0, 155_000.0, 420_000.0, 910_000.0,
        ];
        for z in altitudes {
            let up = math::ln(us76(z + step).density_kg_m3);
            let down = math::ln(us76(z - step).density_kg_m3);
            let finite_difference = -2.0 * step / (up - down);
            let analytic = us76(z).density_scale_height_m;
            let r = rel(analytic, finite_difference);
            assert!(
                r < 1e-4,
                "z = {z} m: {analytic} vs {finite_difference} ({r:e})"
            );
        }
    }

    /// The closed-form Hρ at geometric `z_m` with its layer's own lapse rate, unblended (module
    /// docs).
    fn exact_scale_height_m(z_m: f64) -> f64 {
        let h = geopotential_m(z_m);
        let layer = layer_for(h);
        let stretch = (R0_M + z_m) / R0_M;
        layer_temperature_k(layer, h) * stretch * stretch
            / (G0_M0_OVER_R_K_M + layer.lapse_rate_k_m)
    }

    #[test]
    fn scale_height_is_continuous_at_every_layer_base_and_exact_outside_the_blend() {
        let w = LAPSE_BLEND_HALF_WIDTH_M;
        for (lower, upper) in LAYERS.iter().zip(LAYERS.iter().skip(1)) {
            let hb = upper.base_geopotential_m;
            let at = |h: f64| us76(geometric_m(h)).density_scale_height_m;
            // Continuous at the base (the closed forms of the two layers differ there by up to
            // 19 %: 7,859 vs 6,364 m at the tropopause).
            let (below, above) = (at(hb - 1e-6), at(hb + 1e-6));
            assert!(rel(above, below) < 1e-8, "{hb} m': {below} vs {above}");
            let step = rel(
                exact_scale_height_m(geometric_m(hb - 1e-6)),
                exact_scale_height_m(geometric_m(hb + 1e-6)),
            );
            if lower.lapse_rate_k_m != upper.lapse_rate_k_m {
                assert!(step > 1e-3, "{hb} m': the closed form steps ({step:e})");
            }
            // At the base, the mean of the two lapse rates.
            let mid = us76(geometric_m(hb));
            let z = geometric_m(hb);
            let stretch = (R0_M + z) / R0_M;
            let l = 0.5 * (lower.lapse_rate_k_m + upper.lapse_rate_k_m);
            let expected = mid.temperature_k * stretch * stretch / (G0_M0_OVER_R_K_M + l);
            assert!(rel(mid.density_scale_height_m, expected) < 1e-12, "{hb} m'");
            // Bit for bit the layer's own closed form from the band's edges out.
            for h in [hb - w - 1e-6, hb - w - 100.0, hb + w, hb + w + 100.0] {
                let z = geometric_m(h);
                assert_eq!(
                    us76(z).density_scale_height_m,
                    exact_scale_height_m(z),
                    "{h} m'"
                );
            }
            // Inside the band: between the two layers' values (0.1 % slack for T's own change
            // across the band) and without jumps (under 1 % per 10 m′).
            let (edge_lo, edge_hi) = (
                exact_scale_height_m(geometric_m(hb - w)),
                exact_scale_height_m(geometric_m(hb + w)),
            );
            let (lo, hi) = (edge_lo.min(edge_hi), edge_lo.max(edge_hi));
            let mut prev = at(hb - w);
            for i in 1..=100 {
                let h = hb - w + 2.0 * w * i as f64 / 100.0;
                let v = at(h);
                assert!(
                    v >= 0.999 * lo && v <= 1.001 * hi,
                    "{h} m': {v} outside [{lo}, {hi}]"
                );
                assert!(rel(v, prev) < 0.01, "{h} m': {prev} -> {v}");
                prev = v;
            }
        }
    }

    #[test]
    fn scale_height_at_sea_level_is_t0_over_hydrostatic_constant_plus_lapse_rate() {
        // Hρ(0) = T0 / (g0·M0/R* + L0) = 288.15 / (0.034163 − 0.0065) ≈ 10.4 km.
        let h = us76(0.0).density_scale_height_m;
        assert!(rel(h, 288.15 / (G0_M0_OVER_R_K_M - 0.0065)) < 1e-12);
        assert!((10_000.0..11_000.0).contains(&h), "{h}");
    }

    #[test]
    fn non_finite_inputs_give_finite_positive_outputs() {
        let nan = us76(f64::NAN);
        let pos = us76(f64::INFINITY);
        let neg = us76(f64::NEG_INFINITY);
        assert_eq!(nan, us76(0.0));
        assert_eq!(pos, us76(Z_MAX_M));
        assert_eq!(neg, us76(Z_MIN_M));
        for (s, what) in [(nan, "NaN"), (pos, "+inf"), (neg, "-inf")] {
            assert_finite_positive(&s, what);
        }
        assert!(pos.density_kg_m3 < 1e-14);
    }

    #[test]
    fn every_output_finite_and_positive_on_wide_grid() {
        for k in -100..=12_000_i32 {
            let z = 100.0 * f64::from(k);
            assert_finite_positive(&us76(z), &format!("z = {z} m"));
        }
    }

    #[test]
    fn repeated_calls_are_bit_identical() {
        for k in -60..=1_100_i32 {
            let z = 997.3 * f64::from(k);
            let first = all_fields(&us76(z));
            let second = all_fields(&us76(z));
            for (a, b) in first.iter().zip(second.iter()) {
                assert_eq!(a.to_bits(), b.to_bits(), "z = {z} m");
            }
        }
    }
}
