//! LOX/LH2 rocket engine truth model: ideal (frozen-γ) nozzle relations with a linear plug
//! (aerospike) nozzle altitude-compensation model.
//!
//! # Sources
//!
//! - Nozzle relations: Sutton & Biblarz, *Rocket Propulsion Elements*, ch. 3 (nozzle theory and
//!   thermodynamic relations: isentropic nozzle flow, characteristic velocity, thrust
//!   coefficient, area ratio). Plug / aerospike nozzles are discussed there among the nozzle
//!   configurations.
//! - Chamber values (Pc, Tc, c*) for LOX/LH2 at O/F = 6: the equilibrium table of
//!   `/work/shared/reference/model-data.md` §4 (computed with Cantera, estimates):
//!   Pc = 20.6 MPa, Tc = 3603 K, 𝓜 = 13.62 kg/kmol, c* = 2324 m/s, Isp_vac(ε = 60) = 460.5 s.
//!   The same section notes that a constant γ ≈ 1.2 reproduces CF_vac(ε = 60) within about 1.5 %
//!   and that real engines lose 2–4 % on c* and CF (hence the default η_F = 0.97).
//!
//! # Equations (SI units throughout)
//!
//! Symbols: Pc chamber pressure \[Pa\], pe nozzle exit pressure \[Pa\], pa ambient pressure \[Pa\],
//! At throat area \[m²\], ε = Ae/At expansion (area) ratio \[-\], γ ratio of specific heats \[-\],
//! c* characteristic velocity \[m/s\], η_F thrust efficiency \[-\], OF oxidiser-to-fuel mass
//! ratio \[-\], g0 = 9.80665 m/s² standard gravity.
//!
//! 1. Vandenkerckhove function \[-\]:
//!    Γ = sqrt(γ)·(2/(γ+1))^((γ+1)/(2(γ−1))).
//! 2. Mass flow through the choked throat \[kg/s\]: ṁ = Pc·At/c*.
//! 3. Area ratio as a function of the exit pressure ratio r = pe/pc \[-\]:
//!    ε(r) = Γ / [r^(1/γ)·sqrt(2γ/(γ−1)·(1 − r^((γ−1)/γ)))].
//!    ε(r) falls monotonically from +∞ at r → 0 to 1 at the critical (sonic) ratio
//!    r* = (2/(γ+1))^(γ/(γ−1)); the design ratio pe_d/pc is the supersonic root r ∈ (0, r*\],
//!    found by bisection on r (at most 200 iterations, stopped early once the bracket collapses
//!    to adjacent floats; deterministic).
//! 4. Thrust coefficient \[-\]:
//!    CF = Γ·sqrt(2γ/(γ−1)·(1 − (pe/pc)^((γ−1)/γ))) + ε·(pe − pa)/pc.
//! 5. Thrust \[N\]: F = η_F·CF·Pc·At.
//! 6. Specific impulse \[s\]: Isp = F/(ṁ·g0) (= η_F·CF·c*/g0).
//! 7. Propellant split \[kg/s\]: ṁ_LH2 = ṁ/(1+OF), ṁ_LOX = ṁ·OF/(1+OF).
//!
//! The thermodynamics are frozen at a constant γ; c* is taken from the equilibrium table rather
//! than from c* = sqrt(R·Tc/𝓜)/Γ, so ṁ matches the equilibrium value exactly and only CF
//! carries the constant-γ approximation (about 1.4 % low on Isp_vac at ε = 60). η_F multiplies
//! thrust only, not ṁ, so it lowers Isp by the same fraction.
//!
//! # Linear plug nozzle compensation (modelling choice)
//!
//! A plug nozzle has no outer wall; the outer jet boundary is a free pressure boundary. The
//! model adopted here is the idealised one of model-data.md §4:
//!
//! - **pa > pe_d** (low altitude, over-expanded for a bell): the free jet boundary adapts so the
//!   effective exit pressure equals ambient, pe = pa. CF is the momentum term alone evaluated at
//!   pe/pc = pa/pc, with no pressure term: CF = Γ·sqrt(2γ/(γ−1)·(1 − (pa/pc)^((γ−1)/γ))). The
//!   implied effective area ratio ε(pa/pc) is smaller than the geometric ε.
//! - **pa ≤ pe_d** (high altitude / vacuum): the plug behaves as a fixed-ε nozzle with exit
//!   pressure pe_d and the pressure term ε·(pe_d − pa)/pc.
//!
//! The two branches agree at pa = pe_d (pressure term zero, same momentum term), so thrust is
//! continuous; their slopes dCF/dpa = −ε(pa/pc)/pc also agree there, so it is C¹. Thrust rises
//! monotonically as pa falls. Ideal expansion maximises CF for a given pa, so the plug always
//! matches or beats the fixed-ε bell (the bell comparison ignores flow separation). Plug
//! losses (truncation, base pressure, non-ideal boundary) are not modelled beyond η_F.
//!
//! For pa between the critical pressure r*·Pc and Pc the pe = pa branch is a formal,
//! continuous extension down to CF = 0 at pa = Pc; a real engine never runs there.
//!
//! # Inputs out of range
//!
//! - Ambient pressure: negative values and −∞ are clamped to 0 (vacuum); pa ≥ Pc (including +∞)
//!   gives zero thrust; NaN gives zero thrust.
//! - Design values: if any of Pc, c*, At, η_F is non-finite or ≤ 0, γ is non-finite or ≤ 1, or ε
//!   is non-finite or < 1, the engine is invalid: mass flow, thrust, CF, Isp and the design
//!   pressure ratio are all 0. An invalid mixture ratio (non-finite or < 0) or mass flow
//!   (non-finite or < 0) makes the propellant split (0, 0). Any result that overflows to a
//!   non-finite value is returned as 0. Nothing panics and nothing returns NaN.
//!
//! Each [`RocketEngine`] thrust evaluation re-solves the design pressure ratio (≈ 65 bisection
//! steps), since the engine is a plain `Copy` value with public fields and caches nothing;
//! [`RocketPerformance`] solves the design point once for the flight loop.

use crate::math;

/// Standard gravity g0 \[m/s²\], used to convert thrust per unit mass flow into Isp \[s\].
pub const G0_M_S2: f64 = 9.80665;

/// Default chamber pressure \[Pa\] (model-data.md §4 equilibrium table).
const DEFAULT_CHAMBER_PRESSURE_PA: f64 = 20.6e6;
/// Default constant ratio of specific heats \[-\] (model-data.md §4).
const DEFAULT_GAMMA: f64 = 1.2;
/// Default characteristic velocity \[m/s\] at 20.6 MPa, O/F = 6 (model-data.md §4, Cantera).
const DEFAULT_C_STAR_M_S: f64 = 2324.0;
/// Default thrust efficiency η_F \[-\] (real engines lose 2–4 %).
const DEFAULT_THRUST_EFFICIENCY: f64 = 0.97;
/// Default oxidiser-to-fuel mass ratio \[-\].
const DEFAULT_MIXTURE_RATIO: f64 = 6.0;
/// Upper bound on bisection steps for the supersonic root of ε(pe/pc).
const MAX_BISECTION_ITERATIONS: u32 = 200;

/// A LOX/LH2 rocket engine with a linear plug (aerospike) nozzle.
///
/// All fields are public design values; see the module documentation for the equations and for
/// how invalid values are handled (zero outputs, never a panic or NaN).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RocketEngine {
    /// Chamber pressure Pc \[Pa\]; default 20.6e6.
    pub chamber_pressure_pa: f64,
    /// Constant ratio of specific heats γ \[-\] of the nozzle flow; must exceed 1; default 1.2.
    pub gamma: f64,
    /// Characteristic velocity c* \[m/s\]; default 2324 (equilibrium, 20.6 MPa, O/F = 6).
    pub c_star_m_s: f64,
    /// Throat area At \[m²\] (design parameter; 0.1 in Table 1).
    pub throat_area_m2: f64,
    /// Geometric expansion ratio ε = Ae/At \[-\], at least 1 (design parameter; 60 in Table 1).
    pub expansion_ratio: f64,
    /// Thrust efficiency η_F \[-\] applied to the ideal thrust; default 0.97.
    pub thrust_efficiency: f64,
    /// Oxidiser-to-fuel mass ratio O/F \[-\]; default 6.0.
    pub mixture_ratio: f64,
}

/// `x` if it is finite and strictly positive, else 0 (also maps −0 and NaN to +0).
fn positive_or_zero(x: f64) -> f64 {
    if x.is_finite() && x > 0.0 {
        x
    } else {
        0.0
    }
}

/// True when `x` is finite and strictly positive.
fn is_positive_finite(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

/// Vandenkerckhove function Γ(γ) = sqrt(γ)·(2/(γ+1))^((γ+1)/(2(γ−1))) \[-\], for γ > 1.
fn vandenkerckhove(gamma: f64) -> f64 {
    math::sqrt(gamma) * math::pow(2.0 / (gamma + 1.0), (gamma + 1.0) / (2.0 * (gamma - 1.0)))
}

/// Critical (sonic) pressure ratio r* = (2/(γ+1))^(γ/(γ−1)) \[-\], where ε(r*) = 1.
fn critical_pressure_ratio(gamma: f64) -> f64 {
    math::pow(2.0 / (gamma + 1.0), gamma / (gamma - 1.0))
}

/// Momentum (jet) part of CF \[-\]: Γ·sqrt(2γ/(γ−1)·(1 − r^((γ−1)/γ))) for r = pe/pc.
/// Zero for r ≥ 1.
fn momentum_thrust_coefficient(gamma: f64, pressure_ratio: f64) -> f64 {
    let bracket = 1.0 - math::pow(pressure_ratio, (gamma - 1.0) / gamma);
    if bracket > 0.0 {
        vandenkerckhove(gamma) * math::sqrt(2.0 * gamma / (gamma - 1.0) * bracket)
    } else {
        0.0
    }
}

/// Area ratio ε(r) = Γ / [r^(1/γ)·sqrt(2γ/(γ−1)·(1 − r^((γ−1)/γ)))] \[-\] for r = pe/pc.
/// +∞ at r = 0 and for r ≥ 1 (no finite nozzle expands to those).
fn area_ratio(gamma: f64, pressure_ratio: f64) -> f64 {
    let bracket = 1.0 - math::pow(pressure_ratio, (gamma - 1.0) / gamma);
    let denominator =
        math::pow(pressure_ratio, 1.0 / gamma) * math::sqrt(2.0 * gamma / (gamma - 1.0) * bracket);
    if denominator > 0.0 {
        vandenkerckhove(gamma) / denominator
    } else {
        f64::INFINITY
    }
}

/// Supersonic root r ∈ (0, r*] of ε(r) = `expansion_ratio`, by bisection on r (ε(r) decreases
/// monotonically on that interval). At most [`MAX_BISECTION_ITERATIONS`] steps; stops early
/// once the bracket collapses to adjacent floats. Needs γ > 1 and ε ≥ 1.
fn supersonic_pressure_ratio(gamma: f64, expansion_ratio: f64) -> f64 {
    let critical = critical_pressure_ratio(gamma);
    if expansion_ratio <= 1.0 {
        return critical;
    }
    // Invariant: ε(lo) > target ≥ ε(hi); ε(0) = +∞, ε(r*) = 1.
    let mut lo = 0.0_f64;
    let mut hi = critical;
    for _ in 0..MAX_BISECTION_ITERATIONS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if area_ratio(gamma, mid) > expansion_ratio {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    // Pick the bracket end whose ε is nearer the target (lo = 0 has ε = +∞, never nearer).
    let err_lo = area_ratio(gamma, lo) - expansion_ratio;
    let err_hi = expansion_ratio - area_ratio(gamma, hi);
    if lo > 0.0 && err_lo < err_hi {
        lo
    } else {
        hi
    }
}

/// CF \[-\] of a fixed-ε nozzle with design exit ratio `design_ratio` = pe_d/pc at ambient ratio
/// `ambient_ratio` = pa/pc: momentum term plus ε·(pe_d − pa)/pc (negative when over-expanded).
fn fixed_nozzle_thrust_coefficient(
    gamma: f64,
    expansion_ratio: f64,
    design_ratio: f64,
    ambient_ratio: f64,
) -> f64 {
    momentum_thrust_coefficient(gamma, design_ratio)
        + expansion_ratio * (design_ratio - ambient_ratio)
}

impl RocketEngine {
    /// Reference LOX/LH2 engine with the given throat area At \[m²\] and expansion ratio ε \[-\],
    /// and the model-data.md §4 defaults: Pc = 20.6 MPa, γ = 1.2, c* = 2324 m/s, η_F = 0.97,
    /// O/F = 6.
    pub fn reference(throat_area_m2: f64, expansion_ratio: f64) -> Self {
        Self {
            chamber_pressure_pa: DEFAULT_CHAMBER_PRESSURE_PA,
            gamma: DEFAULT_GAMMA,
            c_star_m_s: DEFAULT_C_STAR_M_S,
            throat_area_m2,
            expansion_ratio,
            thrust_efficiency: DEFAULT_THRUST_EFFICIENCY,
            mixture_ratio: DEFAULT_MIXTURE_RATIO,
        }
    }

    /// True when every design value needed for flow and thrust is usable (see module docs).
    fn is_valid(&self) -> bool {
        is_positive_finite(self.chamber_pressure_pa)
            && is_positive_finite(self.c_star_m_s)
            && is_positive_finite(self.throat_area_m2)
            && is_positive_finite(self.thrust_efficiency)
            && self.gamma.is_finite()
            && self.gamma > 1.0
            && self.expansion_ratio.is_finite()
            && self.expansion_ratio >= 1.0
    }

    /// Total propellant mass flow ṁ = Pc·At/c* \[kg/s\]; 0 for an invalid engine.
    pub fn mass_flow_kg_s(&self) -> f64 {
        if !self.is_valid() {
            return 0.0;
        }
        positive_or_zero(self.chamber_pressure_pa * self.throat_area_m2 / self.c_star_m_s)
    }

    /// Design exit pressure ratio pe_d/pc \[-\]: the supersonic root of ε(pe/pc) = ε.
    /// Equals the critical ratio r* at ε = 1; 0 for an invalid engine.
    pub fn design_exit_pressure_ratio(&self) -> f64 {
        if !self.is_valid() {
            return 0.0;
        }
        positive_or_zero(supersonic_pressure_ratio(self.gamma, self.expansion_ratio))
    }

    /// Ideal thrust coefficient CF \[-\] (without η_F) at ambient pressure pa \[Pa\], with the
    /// linear plug compensation: pe = pa while pa > pe_d (no pressure term), fixed ε with the
    /// pressure term ε·(pe_d − pa)/pc while pa ≤ pe_d. pa < 0 is treated as vacuum; pa ≥ Pc or
    /// NaN gives 0; an invalid engine gives 0.
    pub fn thrust_coefficient(&self, ambient_pressure_pa: f64) -> f64 {
        if !self.is_valid() || ambient_pressure_pa.is_nan() {
            return 0.0;
        }
        let pc = self.chamber_pressure_pa;
        let pa = if ambient_pressure_pa > 0.0 {
            ambient_pressure_pa
        } else {
            0.0
        };
        if pa >= pc {
            return 0.0;
        }
        let ambient_ratio = pa / pc;
        let design_ratio = supersonic_pressure_ratio(self.gamma, self.expansion_ratio);
        let cf = if ambient_ratio > design_ratio {
            // Free jet boundary adapts: effective exit pressure = ambient, no pressure term.
            momentum_thrust_coefficient(self.gamma, ambient_ratio)
        } else {
            fixed_nozzle_thrust_coefficient(
                self.gamma,
                self.expansion_ratio,
                design_ratio,
                ambient_ratio,
            )
        };
        positive_or_zero(cf)
    }

    /// Thrust F = η_F·CF·Pc·At \[N\] at ambient pressure pa \[Pa\]; 0 for an invalid engine,
    /// pa ≥ Pc or NaN pa.
    pub fn thrust_n(&self, ambient_pressure_pa: f64) -> f64 {
        let cf = self.thrust_coefficient(ambient_pressure_pa);
        positive_or_zero(
            self.thrust_efficiency * cf * self.chamber_pressure_pa * self.throat_area_m2,
        )
    }

    /// Specific impulse Isp = F/(ṁ·g0) \[s\] at ambient pressure pa \[Pa\]; 0 when thrust or
    /// mass flow is 0.
    pub fn isp_s(&self, ambient_pressure_pa: f64) -> f64 {
        let mass_flow = self.mass_flow_kg_s();
        if mass_flow <= 0.0 {
            return 0.0;
        }
        positive_or_zero(self.thrust_n(ambient_pressure_pa) / (mass_flow * G0_M_S2))
    }

    /// Vacuum thrust F(pa = 0) \[N\].
    pub fn vacuum_thrust_n(&self) -> f64 {
        self.thrust_n(0.0)
    }

    /// Vacuum specific impulse Isp(pa = 0) \[s\].
    pub fn vacuum_isp_s(&self) -> f64 {
        self.isp_s(0.0)
    }

    /// Splits a total propellant mass flow ṁ \[kg/s\] by the mixture ratio O/F into
    /// (ṁ_LH2, ṁ_LOX) \[kg/s\] = (ṁ/(1+OF), ṁ·OF/(1+OF)). Returns (0, 0) if ṁ or O/F is
    /// non-finite or negative.
    pub fn propellant_split_kg_s(&self, mass_flow_kg_s: f64) -> (f64, f64) {
        let of = self.mixture_ratio;
        if !(mass_flow_kg_s.is_finite() && mass_flow_kg_s >= 0.0 && of.is_finite() && of >= 0.0) {
            return (0.0, 0.0);
        }
        let lh2 = mass_flow_kg_s / (1.0 + of);
        let lox = mass_flow_kg_s * of / (1.0 + of);
        (positive_or_zero(lh2), positive_or_zero(lox))
    }
}

/// Rocket performance with the design exit pressure solved once (the flight loop's rocket).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RocketPerformance {
    /// The engine.
    pub engine: RocketEngine,
    /// Vacuum thrust, N.
    pub vacuum_thrust_n: f64,
    /// Vacuum specific impulse, s.
    pub vacuum_isp_s: f64,
    /// Mass flow, kg/s.
    pub mass_flow_kg_s: f64,
    /// Design exit pressure, Pa.
    pub design_exit_pressure_pa: f64,
    /// Exit area ε·A_t, m².
    pub exit_area_m2: f64,
}

impl RocketPerformance {
    /// Solve the engine's design point once.
    pub fn new(engine: RocketEngine) -> Self {
        Self {
            engine,
            vacuum_thrust_n: engine.vacuum_thrust_n(),
            vacuum_isp_s: engine.vacuum_isp_s(),
            mass_flow_kg_s: engine.mass_flow_kg_s(),
            design_exit_pressure_pa: engine.design_exit_pressure_ratio()
                * engine.chamber_pressure_pa,
            exit_area_m2: engine.expansion_ratio * engine.throat_area_m2,
        }
    }
    /// Thrust (N) at ambient pressure `p_pa` (Pa): fixed-ε line below the design exit pressure
    /// (exact rewrite of the nozzle relation there, F = F_vac − η·A_e·p), the plug model above it.
    pub fn thrust_n(&self, p_pa: f64) -> f64 {
        if p_pa <= self.design_exit_pressure_pa {
            let p = if p_pa > 0.0 { p_pa } else { 0.0 };
            self.vacuum_thrust_n - self.engine.thrust_efficiency * self.exit_area_m2 * p
        } else {
            self.engine.thrust_n(p_pa)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sea-level pressure \[Pa\] (US76).
    const SEA_LEVEL_PA: f64 = 101_325.0;

    /// Table 1 engine with η_F = 1 (ideal).
    fn ideal_table1() -> RocketEngine {
        RocketEngine {
            thrust_efficiency: 1.0,
            ..RocketEngine::reference(0.1, 60.0)
        }
    }

    fn rel_err(value: f64, reference: f64) -> f64 {
        ((value - reference) / reference).abs()
    }

    #[test]
    fn vandenkerckhove_gamma_1_2_matches_hand_value() {
        // sqrt(1.2) = 1.0954451; (2/2.2)^5.5 = exp(-5.5·ln 1.1) = exp(-0.5242061) = 0.5920296;
        // product 0.648531.
        let g = vandenkerckhove(1.2);
        assert!((g - 0.648_531).abs() < 1e-6, "Γ = {g}");
    }

    #[test]
    fn area_ratio_is_one_at_critical_pressure_ratio() {
        let r_star = critical_pressure_ratio(1.2);
        assert!((area_ratio(1.2, r_star) - 1.0).abs() < 1e-12);
        let engine = RocketEngine::reference(0.1, 1.0);
        assert_eq!(engine.design_exit_pressure_ratio(), r_star);
    }

    #[test]
    fn inverted_area_ratio_reproduces_expansion_ratio() {
        for &eps in &[2.0, 10.0, 60.0, 200.0] {
            let r = supersonic_pressure_ratio(1.2, eps);
            assert!(
                r > 0.0 && r < critical_pressure_ratio(1.2),
                "ε = {eps}: r = {r}"
            );
            let back = area_ratio(1.2, r);
            assert!((back - eps).abs() <= 1e-10, "ε = {eps}: ε(r) = {back}");
            let engine = RocketEngine::reference(0.1, eps);
            assert_eq!(engine.design_exit_pressure_ratio(), r);
        }
    }

    #[test]
    fn table1_vacuum_thrust_mass_flow_and_isp() {
        let engine = ideal_table1();
        let f_vac = engine.vacuum_thrust_n();
        let mdot = engine.mass_flow_kg_s();
        let isp_vac = engine.vacuum_isp_s();
        assert!(rel_err(f_vac, 4.0e6) < 0.03, "F_vac = {f_vac}");
        assert!(rel_err(mdot, 886.0) < 0.005, "ṁ = {mdot}");
        assert!(rel_err(isp_vac, 460.5) < 0.02, "Isp_vac = {isp_vac}");
    }

    #[test]
    fn thrust_efficiency_lowers_isp_by_three_percent() {
        let ideal = ideal_table1();
        let real = RocketEngine::reference(0.1, 60.0);
        assert_eq!(real.thrust_efficiency, 0.97);
        for &pa in &[0.0, 5_529.3, SEA_LEVEL_PA] {
            let ratio = real.isp_s(pa) / ideal.isp_s(pa);
            assert!((ratio - 0.97).abs() < 1e-12, "pa = {pa}: ratio {ratio}");
        }
        assert_eq!(real.mass_flow_kg_s(), ideal.mass_flow_kg_s());
    }

    #[test]
    fn thrust_increases_monotonically_as_ambient_pressure_decreases() {
        let engine = RocketEngine::reference(0.1, 60.0);
        let pe_d = engine.design_exit_pressure_ratio() * engine.chamber_pressure_pa;
        let mut pressures = vec![
            0.0, 0.373_38, 79.779, 1.0e3, 5_529.3, 22_700.0, 101_325.0, 1.0e6, 1.0e7, 2.0e7,
        ];
        pressures.push(pe_d * 0.999);
        pressures.push(pe_d);
        pressures.push(pe_d * 1.001);
        // Dense sweep across the whole range [0, Pc).
        for i in 0..=2000 {
            pressures.push(engine.chamber_pressure_pa * f64::from(i) / 2001.0);
        }
        pressures.sort_by(f64::total_cmp);
        let thrusts: Vec<f64> = pressures.iter().map(|&pa| engine.thrust_n(pa)).collect();
        for (pair, p) in thrusts.windows(2).zip(pressures.windows(2)) {
            if let ([f_low_pa, f_high_pa], [p_low, p_high]) = (pair, p) {
                if p_high > p_low {
                    assert!(
                        f_high_pa < f_low_pa,
                        "F({p_high}) = {f_high_pa} not below F({p_low}) = {f_low_pa}"
                    );
                }
            }
        }
        assert_eq!(engine.thrust_n(engine.chamber_pressure_pa), 0.0);
    }

    #[test]
    fn thrust_is_continuous_at_design_exit_pressure() {
        let engine = RocketEngine::reference(0.1, 60.0);
        let pe_d = engine.design_exit_pressure_ratio() * engine.chamber_pressure_pa;
        let at = engine.thrust_n(pe_d);
        let above = engine.thrust_n(pe_d * (1.0 + 1e-9));
        let below = engine.thrust_n(pe_d * (1.0 - 1e-9));
        assert!(rel_err(above, at) < 1e-9, "above {above} vs {at}");
        assert!(rel_err(below, at) < 1e-9, "below {below} vs {at}");
        // Slopes match too (C¹): dF/dpa = −η·ε_eff·At on both sides.
        let h = pe_d * 1e-4;
        let slope_above = (engine.thrust_n(pe_d + h) - at) / h;
        let slope_below = (at - engine.thrust_n(pe_d - h)) / h;
        assert!(rel_err(slope_above, slope_below) < 1e-3);
    }

    #[test]
    fn plug_nozzle_beats_fixed_nozzle_at_sea_level() {
        let engine = ideal_table1();
        let pc = engine.chamber_pressure_pa;
        let design_ratio = engine.design_exit_pressure_ratio();
        assert!(
            SEA_LEVEL_PA > design_ratio * pc,
            "sea level must be in the plug branch"
        );
        let ambient_ratio = SEA_LEVEL_PA / pc;
        let cf_fixed =
            fixed_nozzle_thrust_coefficient(engine.gamma, 60.0, design_ratio, ambient_ratio);
        let cf_plug = engine.thrust_coefficient(SEA_LEVEL_PA);
        assert!(cf_plug > cf_fixed, "plug {cf_plug} vs fixed {cf_fixed}");
        // Effective area ratio of the adapted jet is smaller than the geometric ε.
        let eps_eff = area_ratio(engine.gamma, ambient_ratio);
        assert!(eps_eff > 1.0 && eps_eff < 60.0, "ε_eff = {eps_eff}");
        // In the fixed branch the plug is exactly the fixed-ε nozzle.
        let pa = 0.5 * design_ratio * pc;
        let cf_fixed_alt =
            fixed_nozzle_thrust_coefficient(engine.gamma, 60.0, design_ratio, pa / pc);
        assert!(rel_err(engine.thrust_coefficient(pa), cf_fixed_alt) < 1e-14);
    }

    #[test]
    fn propellant_split_sums_to_mass_flow_at_six_to_one() {
        let engine = RocketEngine::reference(0.1, 60.0);
        let mdot = engine.mass_flow_kg_s();
        let (lh2, lox) = engine.propellant_split_kg_s(mdot);
        assert!((lh2 + lox - mdot).abs() < 1e-9 * mdot);
        assert!((lox / lh2 - 6.0).abs() < 1e-12);
        assert_eq!(engine.propellant_split_kg_s(f64::NAN), (0.0, 0.0));
        assert_eq!(engine.propellant_split_kg_s(-1.0), (0.0, 0.0));
        let bad_of = RocketEngine {
            mixture_ratio: f64::NAN,
            ..engine
        };
        assert_eq!(bad_of.propellant_split_kg_s(mdot), (0.0, 0.0));
    }

    #[test]
    fn non_finite_or_non_positive_inputs_give_finite_zero_outputs() {
        let base = RocketEngine::reference(0.1, 60.0);
        let bad_values = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -1.0];
        let mut engines = Vec::new();
        for &v in &bad_values {
            engines.push(RocketEngine {
                chamber_pressure_pa: v,
                ..base
            });
            engines.push(RocketEngine { gamma: v, ..base });
            engines.push(RocketEngine {
                c_star_m_s: v,
                ..base
            });
            engines.push(RocketEngine {
                throat_area_m2: v,
                ..base
            });
            engines.push(RocketEngine {
                expansion_ratio: v,
                ..base
            });
            engines.push(RocketEngine {
                thrust_efficiency: v,
                ..base
            });
        }
        engines.push(RocketEngine { gamma: 1.0, ..base });
        engines.push(RocketEngine {
            expansion_ratio: 0.5,
            ..base
        });
        for engine in &engines {
            for &pa in &[0.0, SEA_LEVEL_PA, f64::NAN] {
                assert_eq!(engine.thrust_n(pa), 0.0, "{engine:?}");
                assert_eq!(engine.isp_s(pa), 0.0, "{engine:?}");
                assert_eq!(engine.thrust_coefficient(pa), 0.0, "{engine:?}");
            }
            assert_eq!(engine.mass_flow_kg_s(), 0.0, "{engine:?}");
            assert_eq!(engine.design_exit_pressure_ratio(), 0.0, "{engine:?}");
            assert_eq!(engine.vacuum_thrust_n(), 0.0);
            assert_eq!(engine.vacuum_isp_s(), 0.0);
        }
        // Overflowing but finite design values: outputs stay finite.
        let huge = RocketEngine {
            chamber_pressure_pa: f64::MAX,
            throat_area_m2: f64::MAX,
            c_star_m_s: f64::MIN_POSITIVE,
            ..base
        };
        for value in [
            huge.vacuum_thrust_n(),
            huge.vacuum_isp_s(),
            huge.mass_flow_kg_s(),
            huge.thrust_n(SEA_LEVEL_PA),
        ] {
            assert!(value.is_finite() && value >= 0.0);
        }
        // Ambient pressure: NaN and +∞ give 0, negative and −∞ clamp to vacuum.
        assert_eq!(base.thrust_n(f64::NAN), 0.0);
        assert_eq!(base.thrust_n(f64::INFINITY), 0.0);
        assert_eq!(base.thrust_n(-5.0), base.vacuum_thrust_n());
        assert_eq!(base.thrust_n(f64::NEG_INFINITY), base.vacuum_thrust_n());
        assert_eq!(base.isp_s(2.0 * base.chamber_pressure_pa), 0.0);
    }

    #[test]
    fn sea_level_plug_beats_fixed_with_and_without_efficiency() {
        // Prints the headline numbers (run with --nocapture); asserts only sanity.
        let ideal = ideal_table1();
        let real = RocketEngine::reference(0.1, 60.0);
        for (name, e) in [("eta=1.00", ideal), ("eta=0.97", real)] {
            let pc = e.chamber_pressure_pa;
            let r_d = e.design_exit_pressure_ratio();
            let cf_fixed_sl =
                fixed_nozzle_thrust_coefficient(e.gamma, 60.0, r_d, SEA_LEVEL_PA / pc);
            let f_fixed_sl = e.thrust_efficiency * cf_fixed_sl * pc * e.throat_area_m2;
            println!(
                "{name}: mdot {:.3} kg/s, pe_d {:.1} Pa, F_vac {:.1} N, Isp_vac {:.3} s, \
                 F_SL plug {:.1} N, Isp_SL plug {:.3} s, F_SL fixed {:.1} N, Isp_SL fixed {:.3} s",
                e.mass_flow_kg_s(),
                r_d * pc,
                e.vacuum_thrust_n(),
                e.vacuum_isp_s(),
                e.thrust_n(SEA_LEVEL_PA),
                e.isp_s(SEA_LEVEL_PA),
                f_fixed_sl,
                f_fixed_sl / (e.mass_flow_kg_s() * G0_M_S2),
            );
            assert!(e.thrust_n(SEA_LEVEL_PA) > f_fixed_sl);
        }
    }
}
