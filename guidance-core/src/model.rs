//! The onboard vehicle model the guidance laws invert, and the point-mass equations of motion.
//!
//! # Aerodynamics (GHAME-style polar, `tables/aero_lifting_body.csv`)
//!
//! ```text
//! CL(M, α) = cla0(M) + cla(M)·α_deg            α_deg = α·180/π
//! CD(M, CL) = cd0(M) + ckk(M)·(CL − cl0(M))²
//! L = q·S·CL,   D = q·S·CD                      q = ½ρV² [Pa], S = reference area [m²]
//! ```
//!
//! # Air-breathing propulsion (`tables/turboramjet.csv`, `tables/ramscramjet.csv`)
//!
//! ```text
//! T_ab = φ·k_T·C_T(M)·q·A_inlet                 φ ∈ [0, 1] throttle, k_T calibration factor
//! ṁ_LH2 = T_ab / (g0·k_I·Isp(M)·r_I(φ, x₁))     (used by the host truth model)
//! ```
//!
//! # Air-breather Isp at part throttle ([`isp_throttle_ratio`])
//!
//! The tables give Isp(M) at stoichiometric fuelling (equivalence ratio φ_eq = 1), where the
//! thrust is the table's C_T. The ideal Brayton/ramjet cycle with heat addition at the free-stream
//! stagnation temperature T_t0 (Heiser & Pratt, *Hypersonic Airbreathing Propulsion*, AIAA 1994,
//! ch. 2 and 5, "ideal ramjet"; Hill & Peterson, *Mechanics and Thermodynamics of Propulsion*,
//! 2nd ed., §5.3) gives a specific thrust
//!
//! ```text
//! F/ṁ_air ∝ √(1 + φ_eq·x₁) − 1        x₁ = f_st·h_PR/(c_p·T_t0)
//! T_t0 = T0·(1 + (γ−1)/2·M²)          γ = 1.4 (free stream)
//! ```
//!
//! (ideal cycle, the exit velocity scales as √(T_t4/T_t0) with T_t4/T_t0 = 1 + φ_eq·x₁, the
//! fuel mass small against the air). The throttle φ of this crate is a *thrust* fraction
//! (the paper's "thrust modulation coefficient", T = φ·T_full at fixed C_T·q·A), so the
//! equivalence ratio that produces it follows from `√(1+φ_eq·x₁) = 1 + φ·w`, w = √(1+x₁) − 1,
//! and the fuel flow is ṁ_f = φ_eq·ṁ_f,full. Hence
//!
//! ```text
//! r_I(φ, x₁) = Isp(φ)/Isp(1) = φ/φ_eq = (1 + √(1+x₁)) / (2 + φ·(√(1+x₁) − 1))
//! ```
//!
//! which is 1 at φ = 1, decreases monotonically in φ (lean burning is more fuel-efficient), and
//! is finite at φ → 0: (1 + √(1+x₁))/2 = (x₁/2)/(√(1+x₁) − 1), the same limit as the
//! equivalence-ratio form [(√(1+φx₁) − 1)/φ]/(√(1+x₁) − 1) (which treats φ_eq = φ, i.e. ignores
//! that the thrust is not linear in φ_eq; it lies at most a few per cent below r_I in between).
//! Constants (hydrogen–air): f_st = 0.0292, h_PR = 120 MJ/kg (lower heating value), mean burner
//! c_p = 1200 J/(kg·K) (Heiser & Pratt's hot-gas value). At M 3 (T_t0 ≈ 610 K) x₁ ≈ 4.8; at
//! M 12 (≈ 6400 K) x₁ ≈ 0.46; at sea level M 0.7 (≈ 315 K) x₁ ≈ 9.3. The onboard and the truth
//! model use the same function; onboard T0 comes from the air data
//! ([`static_temperature_from_air_data_k`]), the truth T0 from the atmosphere model. For the
//! turboramjet in turbo mode the burner inlet is hotter than T_t0 (compressor), so r_I is an
//! upper bound of its lean-burning gain there (it matters only in the initial ascent, where φ < 1).
//!
//! # Rocket (onboard estimate)
//!
//! `T_rk = max(F_vac − p_a·A_exit, 0)`: the fixed-nozzle ambient correction, a conservative
//! estimate of the plug nozzle (the host truth model uses the full nozzle relations). A_exit is
//! the *effective* exit area η_F·A_e ([`crate::VehicleModel::rocket_exit_area_m2`]: nozzle
//! thrust-efficiency factor times geometric exit area).
//!
//! # Point-mass equations (Vinh, equatorial plane, heading east, spherical rotating Earth)
//!
//! With r = R_E + h, g = μ/r², ω the Earth rotation rate, thrust T = T_ab + T_rk along the body
//! axis at angle of attack α (latitude 0, heading east, so the Coriolis term is +2ωV and the
//! centripetal terms are ω²r·sinγ and ω²r·cosγ):
//!
//! ```text
//! dV/dt = (T·cosα − D)/m − g·sinγ + ω²·r·sinγ
//! dγ/dt = [(T·sinα + L)/m − g·cosγ + (V²/r)·cosγ + 2ωV + ω²·r·cosγ] / V
//! dh/dt = V·sinγ
//! dx/dt = V·cosγ·R_E/r                          (ground range)
//! ```
//!
//! Source: N. X. Vinh, *Optimal Trajectories in Atmospheric Flight*, Elsevier 1981, ch. 2 (eqs.
//! restricted to φ_lat = 0, ψ = 0). The host plant integrates exactly these equations, so a command
//! put back into them gives the commanded rates.

use crate::math;
use crate::table::{Cursor, Range, Table1};

/// Stoichiometric fuel/air mass ratio of hydrogen–air f_st [-].
pub const H2_STOICHIOMETRIC_FUEL_AIR_RATIO: f64 = 0.0292;
/// Lower heating value of hydrogen h_PR, J/kg.
pub const H2_HEATING_VALUE_J_KG: f64 = 120.0e6;
/// Mean specific heat at constant pressure of the burner gas c_p, J/(kg·K).
pub const BURNER_CP_J_KG_K: f64 = 1200.0;
/// Specific gas constant of air R, J/(kg·K) (US76: R*/M0 = 8314.32/28.9644).
pub const AIR_GAS_CONSTANT_J_KG_K: f64 = 287.053;
/// Ratio of specific heats of the free stream γ [-].
pub const AIR_GAMMA: f64 = 1.4;
/// Largest heat-release parameter x₁ the Isp model accepts (T_t0 ≈ 29 K) [-].
pub const HEAT_RELEASE_MAX: f64 = 100.0;

/// Free-stream stagnation temperature T_t0 = T0·(1 + (γ−1)/2·M²), K, from the static temperature
/// `static_temperature_k` (K) and the Mach number.
pub fn stagnation_temperature_k(static_temperature_k: f64, mach: f64) -> f64 {
    static_temperature_k * (1.0 + 0.5 * (AIR_GAMMA - 1.0) * mach * mach)
}

/// Static temperature T0 = p/(ρ·R), K, with ρ = 2q/V², from the static pressure (Pa), the
/// dynamic pressure (Pa) and the speed (m/s) of the air data: T0 = p·V²/(2·q·R). Not finite
/// (or 0) when q or V is 0; [`heat_release_parameter`] maps that to x₁ = 0.
pub fn static_temperature_from_air_data_k(
    static_pressure_pa: f64,
    q_pa: f64,
    speed_m_s: f64,
) -> f64 {
    static_pressure_pa * speed_m_s * speed_m_s / (2.0 * q_pa * AIR_GAS_CONSTANT_J_KG_K)
}

/// Heat-release parameter x₁ = f_st·h_PR/(c_p·T_t0) [-] at the stagnation temperature
/// `stagnation_temperature_k` (K), within [0, [`HEAT_RELEASE_MAX`]]. Total: a non-finite or
/// non-positive temperature gives 0 (no lean-burning gain: r_I = 1, the conservative side).
pub fn heat_release_parameter(stagnation_temperature_k: f64) -> f64 {
    let x = H2_STOICHIOMETRIC_FUEL_AIR_RATIO * H2_HEATING_VALUE_J_KG
        / (BURNER_CP_J_KG_K * stagnation_temperature_k);
    if !(stagnation_temperature_k > 0.0) || x.is_nan() {
        0.0
    } else if x > HEAT_RELEASE_MAX {
        HEAT_RELEASE_MAX
    } else {
        x
    }
}

/// w = √(1 + x₁) − 1 [-], written x₁/(√(1+x₁) + 1) (no cancellation at small x₁); `x1` as
/// returned by [`heat_release_parameter`].
pub fn heat_release_root(x1: f64) -> f64 {
    x1 / (math::sqrt(1.0 + x1) + 1.0)
}

/// Isp ratio r_I = Isp(φ)/Isp(1) = (1 + √(1+x₁))/(2 + φ·(√(1+x₁) − 1)) [-] of an air-breather at
/// throttle (thrust fraction) `phi`, clamped to [0, 1], and heat-release parameter `x1`, clamped
/// to [0, [`HEAT_RELEASE_MAX`]] (module docs). 1 for NaN inputs.
pub fn isp_throttle_ratio(phi: f64, x1: f64) -> f64 {
    if phi.is_nan() || x1.is_nan() {
        return 1.0;
    }
    let p = phi.clamp(0.0, 1.0);
    let x = x1.clamp(0.0, HEAT_RELEASE_MAX);
    let w = heat_release_root(x);
    (2.0 + w) / (2.0 + p * w)
}

/// Capacity (rows) of every reference table type.
pub const TABLE_CAPACITY: usize = 16;
/// Aerodynamic table: Mach → (cd0, cl0, ckk, cla_per_deg, cla0).
pub type AeroTable = Table1<TABLE_CAPACITY, 5>;
/// Air-breathing engine table: Mach → (C_T at φ = 1, Isp in s).
pub type EngineTable = Table1<TABLE_CAPACITY, 2>;

/// Degrees per radian.
pub const DEG_PER_RAD: f64 = 180.0 / core::f64::consts::PI;

/// Aerodynamic coefficients at one Mach number (angle derivatives per radian).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroCoefficients {
    /// Zero-lift drag coefficient cd0 [-].
    pub cd0: f64,
    /// Lift coefficient at minimum drag cl0 [-].
    pub cl0: f64,
    /// Induced drag factor ckk [-].
    pub ckk: f64,
    /// Lift-curve slope [1/rad].
    pub cla_per_rad: f64,
    /// Lift coefficient at zero angle of attack [-].
    pub cla0: f64,
}

impl AeroCoefficients {
    /// From one row of the aero table (slope given per degree).
    pub fn from_row(row: [f64; 5]) -> Self {
        let [cd0, cl0, ckk, cla_per_deg, cla0] = row;
        Self {
            cd0,
            cl0,
            ckk,
            cla_per_rad: cla_per_deg * DEG_PER_RAD,
            cla0,
        }
    }
    /// Lift coefficient at `alpha_rad`.
    pub fn cl(&self, alpha_rad: f64) -> f64 {
        self.cla0 + self.cla_per_rad * alpha_rad
    }
    /// Drag coefficient for lift coefficient `cl`.
    pub fn cd(&self, cl: f64) -> f64 {
        let d = cl - self.cl0;
        self.cd0 + self.ckk * d * d
    }
}

/// Flight condition the equations are evaluated at (all SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightCondition {
    /// Speed relative to the rotating atmosphere, m/s.
    pub speed_m_s: f64,
    /// Flight-path angle, rad.
    pub gamma_rad: f64,
    /// Geocentric radius r = R_E + h, m.
    pub radius_m: f64,
    /// Vehicle mass, kg.
    pub mass_kg: f64,
    /// Dynamic pressure, Pa.
    pub q_pa: f64,
    /// Gravitational parameter μ, m³/s².
    pub mu_m3_s2: f64,
    /// Earth rotation rate ω, rad/s.
    pub omega_rad_s: f64,
}

/// Forces that do not depend on the controls, plus the control sensitivities of the thrust.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceModel {
    /// Aerodynamic coefficients at the current Mach number.
    pub aero: AeroCoefficients,
    /// Aerodynamic reference area S, m².
    pub reference_area_m2: f64,
    /// Air-breathing thrust at full throttle (φ = 1) of the active engine, N (0 if none).
    pub ab_full_thrust_n: f64,
    /// Rocket thrust, N (0 when off).
    pub rocket_thrust_n: f64,
}

/// Rates of V and γ and their partial derivatives with respect to the controls (α, φ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    /// dV/dt, m/s².
    pub v_dot_m_s2: f64,
    /// dγ/dt, rad/s.
    pub gamma_dot_rad_s: f64,
    /// ∂(dV/dt)/∂α, m/s² per rad.
    pub dv_dalpha: f64,
    /// ∂(dV/dt)/∂φ, m/s².
    pub dv_dphi: f64,
    /// ∂(dγ/dt)/∂α, 1/s.
    pub dg_dalpha: f64,
    /// ∂(dγ/dt)/∂φ, rad/s.
    pub dg_dphi: f64,
    /// Lift, N.
    pub lift_n: f64,
    /// Drag, N.
    pub drag_n: f64,
    /// Total thrust, N.
    pub thrust_n: f64,
}

/// Evaluate the point-mass equations (module docs) at controls `alpha_rad`, `phi`.
pub fn rates(fc: &FlightCondition, fm: &ForceModel, alpha_rad: f64, phi: f64) -> Rates {
    rates_with(fc, fm, alpha_rad, phi, GammaTrig::of(fc.gamma_rad))
}

/// `sin γ` and `cos γ` of a flight condition, computed once for the several [`rates`]
/// evaluations of one solve ([`rates_with`]; the same libm calls on the same angle, so the
/// same bits as [`rates`] computing them itself).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GammaTrig {
    /// sin γ [-].
    pub sin: f64,
    /// cos γ [-].
    pub cos: f64,
}

impl GammaTrig {
    /// The sine and cosine of `gamma_rad` (rad), by `math::sin_cos` (one argument reduction, the
    /// bits of `math::sin` and `math::cos` called apart).
    pub fn of(gamma_rad: f64) -> Self {
        let (sin, cos) = math::sin_cos(gamma_rad);
        Self { sin, cos }
    }
}

/// [`rates`] with `sin γ`, `cos γ` of `fc.gamma_rad` given (`trig`, from [`GammaTrig::of`]).
// Inlined into the solves' Newton loops on the host: the rates stay in registers and the
// fields a loop does not read are not computed (cost, not bits). Not on the bare-metal target,
// whose flash bound (tests/pil.rs) it would exceed by ~2 kB.
#[cfg_attr(not(target_os = "none"), inline(always))]
pub fn rates_with(
    fc: &FlightCondition,
    fm: &ForceModel,
    alpha_rad: f64,
    phi: f64,
    trig: GammaTrig,
) -> Rates {
    let (sa, ca) = math::sin_cos(alpha_rad);
    rates_with_trig(fc, fm, alpha_rad, phi, trig, sa, ca)
}

/// [`rates_with`] with `sin α` = `sin_alpha`, `cos α` = `cos_alpha` of `alpha_rad` given too
/// (computed once by a caller that holds α over several evaluations, e.g. the host plant's RK4
/// stages; from [`crate::math`], the same bits as [`rates_with`]).
#[cfg_attr(not(target_os = "none"), inline(always))]
pub fn rates_with_trig(
    fc: &FlightCondition,
    fm: &ForceModel,
    alpha_rad: f64,
    phi: f64,
    trig: GammaTrig,
    sin_alpha: f64,
    cos_alpha: f64,
) -> Rates {
    let qs = fc.q_pa * fm.reference_area_m2;
    let cl = fm.aero.cl(alpha_rad);
    let lift = qs * cl;
    let drag = qs * fm.aero.cd(cl);
    let dlift_da = qs * fm.aero.cla_per_rad;
    let ddrag_da = qs * 2.0 * fm.aero.ckk * (cl - fm.aero.cl0) * fm.aero.cla_per_rad;
    let thrust = phi * fm.ab_full_thrust_n + fm.rocket_thrust_n;
    let (sa, ca) = (sin_alpha, cos_alpha);
    let (sg, cg) = (trig.sin, trig.cos);
    let r = fc.radius_m;
    let g = fc.mu_m3_s2 / (r * r);
    let w = fc.omega_rad_s;
    let m = fc.mass_kg;
    let v = fc.speed_m_s;
    let v_dot = (thrust * ca - drag) / m - g * sg + w * w * r * sg;
    let num = (thrust * sa + lift) / m - g * cg + (v * v / r) * cg + 2.0 * w * v + w * w * r * cg;
    let gamma_dot = num / v;
    Rates {
        v_dot_m_s2: v_dot,
        gamma_dot_rad_s: gamma_dot,
        dv_dalpha: (-thrust * sa - ddrag_da) / m,
        dv_dphi: fm.ab_full_thrust_n * ca / m,
        dg_dalpha: (thrust * ca + dlift_da) / (m * v),
        dg_dphi: fm.ab_full_thrust_n * sa / (m * v),
        lift_n: lift,
        drag_n: drag,
        thrust_n: thrust,
    }
}

/// The onboard tables with their remembered brackets.
#[derive(Debug, Clone, PartialEq)]
pub struct OnboardTables {
    /// Aerodynamics vs Mach.
    pub aero: AeroTable,
    /// Turboramjet C_T and Isp vs Mach.
    pub turboramjet: EngineTable,
    /// Ram/scramjet C_T and Isp vs Mach.
    pub ramscramjet: EngineTable,
    aero_cursor: Cursor,
    trj_cursor: Cursor,
    sj_cursor: Cursor,
}

/// Speed of sound the engine tables' C_T column was derived with, a_ref (m/s): US76 at 20 km.
///
/// The tables carry `C_T,tab(M) = 2·f_st·g0·Isp(M)·CA(M)/(M·a_ref)`; the physical thrust
/// coefficient of an airflow-limited engine is `2·f_st·g0·Isp·CA/V` with the local speed
/// `V = M·a(h)` (T = φ·ṁ_air·f_st·g0·Isp, ṁ_air = ρ·V·CA·A_inlet).
pub const CT_REFERENCE_SOUND_SPEED_M_S: f64 = 295.07;

/// Factor that refers a tabulated C_T to the local speed: `M·a_ref/V` (= a_ref/a(h)), or 1 when
/// the speed or Mach number is not positive and finite (total: never NaN for any input).
pub fn local_speed_factor(mach: f64, speed_m_s: f64) -> f64 {
    let k = mach * CT_REFERENCE_SOUND_SPEED_M_S / speed_m_s;
    if mach > 0.0 && speed_m_s >= 1.0 && k.is_finite() && k > 0.0 && k < 10.0 {
        k
    } else {
        1.0
    }
}

/// One Mach lookup of every onboard table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableSample {
    /// Aerodynamic coefficients.
    pub aero: AeroCoefficients,
    /// Turboramjet full-throttle thrust coefficient C_T [-].
    pub trj_ct: f64,
    /// Ram/scramjet full-throttle thrust coefficient C_T [-].
    pub sj_ct: f64,
    /// True if the Mach number was outside the aerodynamic table.
    pub aero_out_of_range: bool,
}

impl OnboardTables {
    /// Wrap validated tables.
    pub fn new(aero: AeroTable, turboramjet: EngineTable, ramscramjet: EngineTable) -> Self {
        Self {
            aero,
            turboramjet,
            ramscramjet,
            aero_cursor: Cursor::new(),
            trj_cursor: Cursor::new(),
            sj_cursor: Cursor::new(),
        }
    }

    /// Look every table up at `mach` and refer the engine C_T to the local speed `speed_m_s`:
    /// `C_T = C_T,tab(M)·local_speed_factor(M, V)` (see [`local_speed_factor`]).
    pub fn sample_at(&mut self, mach: f64, speed_m_s: f64) -> TableSample {
        let k = local_speed_factor(mach, speed_m_s);
        let mut s = self.sample(mach);
        s.trj_ct *= k;
        s.sj_ct *= k;
        s
    }

    /// [`OnboardTables::sample_at`] with only the engine tables asked for (`turboramjet`,
    /// `ramscramjet`) looked up: the C_T of an engine not asked for is 0 and its cursor stays
    /// where it was (a cursor changes only a lookup's cost). The kernel step asks for the
    /// scheduled air-breather's alone.
    // Inlined into the kernel step on the host (flash bound on the bare-metal target).
    #[cfg_attr(not(target_os = "none"), inline(always))]
    pub fn sample_engines_at(
        &mut self,
        mach: f64,
        speed_m_s: f64,
        turboramjet: bool,
        ramscramjet: bool,
    ) -> TableSample {
        let k = local_speed_factor(mach, speed_m_s);
        let a = self.aero.lookup(&mut self.aero_cursor, mach);
        let trj_ct = if turboramjet {
            self.turboramjet.lookup(&mut self.trj_cursor, mach).values[0] * k
        } else {
            0.0
        };
        let sj_ct = if ramscramjet {
            self.ramscramjet.lookup(&mut self.sj_cursor, mach).values[0] * k
        } else {
            0.0
        };
        TableSample {
            aero: AeroCoefficients::from_row(a.values),
            trj_ct,
            sj_ct,
            aero_out_of_range: a.range != Range::Inside,
        }
    }

    /// Look every table up at `mach` (engine C_T as tabulated, i.e. at V = M·a_ref).
    pub fn sample(&mut self, mach: f64) -> TableSample {
        let a = self.aero.lookup(&mut self.aero_cursor, mach);
        let t = self.turboramjet.lookup(&mut self.trj_cursor, mach);
        let s = self.ramscramjet.lookup(&mut self.sj_cursor, mach);
        TableSample {
            aero: AeroCoefficients::from_row(a.values),
            trj_ct: t.values[0],
            sj_ct: s.values[0],
            aero_out_of_range: a.range != Range::Inside,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fc() -> FlightCondition {
        FlightCondition {
            speed_m_s: 2000.0,
            gamma_rad: 0.02,
            radius_m: 6_378_137.0 + 30_000.0,
            mass_kg: 300_000.0,
            q_pa: 60_000.0,
            mu_m3_s2: 3.986004418e14,
            omega_rad_s: 7.292115e-5,
        }
    }

    fn fm() -> ForceModel {
        ForceModel {
            aero: AeroCoefficients::from_row([0.04, 0.01, 1.0, 0.012, -0.026]),
            reference_area_m2: 500.0,
            ab_full_thrust_n: 2.0e6,
            rocket_thrust_n: 1.0e5,
        }
    }

    #[test]
    fn partials_match_finite_differences() {
        let (a, p) = (0.05, 0.6);
        let r = rates(&fc(), &fm(), a, p);
        let h = 1e-6;
        let ra = rates(&fc(), &fm(), a + h, p);
        let rb = rates(&fc(), &fm(), a - h, p);
        let dv = (ra.v_dot_m_s2 - rb.v_dot_m_s2) / (2.0 * h);
        let dg = (ra.gamma_dot_rad_s - rb.gamma_dot_rad_s) / (2.0 * h);
        assert!((dv - r.dv_dalpha).abs() < 1e-6 * r.dv_dalpha.abs().max(1.0));
        assert!((dg - r.dg_dalpha).abs() < 1e-6 * r.dg_dalpha.abs().max(1e-3));
        let pa = rates(&fc(), &fm(), a, p + h);
        let pb = rates(&fc(), &fm(), a, p - h);
        let dv = (pa.v_dot_m_s2 - pb.v_dot_m_s2) / (2.0 * h);
        let dg = (pa.gamma_dot_rad_s - pb.gamma_dot_rad_s) / (2.0 * h);
        assert!((dv - r.dv_dphi).abs() < 1e-6);
        assert!((dg - r.dg_dphi).abs() < 1e-9);
    }

    #[test]
    fn isp_ratio_is_one_at_full_throttle_decreasing_and_finite_at_zero() {
        for x1 in [0.0, 1e-9, 0.3, 1.0, 4.8, 9.3, HEAT_RELEASE_MAX] {
            assert_eq!(isp_throttle_ratio(1.0, x1), 1.0, "x1 {x1}");
            // φ → 0: (1 + √(1+x₁))/2 = (x₁/2)/(√(1+x₁) − 1)
            let lim = 0.5 * (1.0 + (1.0 + x1).sqrt());
            assert!((isp_throttle_ratio(0.0, x1) - lim).abs() < 1e-14 * lim);
            if x1 > 0.0 {
                let alt = 0.5 * x1 / ((1.0 + x1).sqrt() - 1.0);
                assert!((lim - alt).abs() < 1e-6 * lim, "x1 {x1}: {lim} vs {alt}");
            }
            let mut prev = f64::INFINITY;
            for k in 0..=100 {
                let r = isp_throttle_ratio(f64::from(k) / 100.0, x1);
                assert!(r.is_finite() && r >= 1.0);
                if x1 > 0.0 {
                    assert!(r < prev, "strictly decreasing in φ");
                }
                prev = r;
            }
        }
        // Above the equivalence-ratio form [(√(1+φx)−1)/φ]/(√(1+x)−1) in between, equal at the ends.
        let x1 = 4.8;
        for k in 1..100 {
            let phi = f64::from(k) / 100.0;
            let eq = (((1.0 + phi * x1).sqrt() - 1.0) / phi) / ((1.0 + x1).sqrt() - 1.0);
            let r = isp_throttle_ratio(phi, x1);
            assert!(r >= eq && r <= 1.06 * eq, "φ {phi}: {r} vs {eq}");
        }
        // Totality.
        assert_eq!(isp_throttle_ratio(f64::NAN, 1.0), 1.0);
        assert_eq!(isp_throttle_ratio(0.5, f64::NAN), 1.0);
        assert!(isp_throttle_ratio(-1.0, f64::INFINITY).is_finite());
        assert_eq!(isp_throttle_ratio(2.0, 1.0), 1.0);
    }

    #[test]
    fn isp_ratio_follows_the_thrust_fraction_of_the_ideal_cycle() {
        // φ = thrust fraction: √(1+φ_eq·x) − 1 = φ·(√(1+x) − 1); r_I = φ/φ_eq.
        let x1: f64 = 2.0;
        let w = (1.0 + x1).sqrt() - 1.0;
        for phi in [0.1, 0.4, 0.7] {
            let s = 1.0 + phi * w;
            let phi_eq = (s * s - 1.0) / x1;
            assert!((isp_throttle_ratio(phi, x1) - phi / phi_eq).abs() < 1e-12);
        }
    }

    #[test]
    fn heat_release_parameter_from_air_data() {
        // 20 km, US76: T = 216.65 K, p = 5474.89 Pa, ρ = 0.088035 kg/m³; M 3 → V = 885.1 m/s.
        let (t, p, rho) = (216.65, 5474.89, 0.088_035);
        let v = 3.0 * (1.4 * AIR_GAS_CONSTANT_J_KG_K * t).sqrt();
        let q = 0.5 * rho * v * v;
        let t0 = static_temperature_from_air_data_k(p, q, v);
        assert!((t0 - t).abs() < 0.05, "{t0}");
        let tt = stagnation_temperature_k(t0, 3.0);
        assert!((tt - 2.8 * t).abs() < 0.2, "{tt}");
        let x1 = heat_release_parameter(tt);
        assert!(
            (x1 - 0.0292 * 120e6 / (1200.0 * 2.8 * t)).abs() < 1e-3,
            "{x1}"
        );
        assert!(x1 > 4.7 && x1 < 4.9);
        // total
        assert_eq!(heat_release_parameter(f64::NAN), 0.0);
        assert_eq!(heat_release_parameter(0.0), 0.0);
        assert_eq!(heat_release_parameter(-5.0), 0.0);
        assert_eq!(heat_release_parameter(f64::INFINITY), 0.0);
        assert_eq!(heat_release_parameter(1e-3), HEAT_RELEASE_MAX);
        assert_eq!(
            heat_release_parameter(stagnation_temperature_k(
                static_temperature_from_air_data_k(p, 0.0, v),
                3.0
            )),
            0.0
        );
    }

    #[test]
    fn level_unpowered_flight_at_orbital_speed_has_zero_gamma_rate() {
        // Lift 0, no thrust, γ = 0: V·γ̇ = −g + V²/r + 2ωV + ω²r = −g + (V + ωr)²/r.
        let mut c = fc();
        c.gamma_rad = 0.0;
        c.q_pa = 0.0;
        let g = c.mu_m3_s2 / (c.radius_m * c.radius_m);
        let v_inertial = (g * c.radius_m).sqrt();
        c.speed_m_s = v_inertial - c.omega_rad_s * c.radius_m;
        let mut m = fm();
        m.ab_full_thrust_n = 0.0;
        m.rocket_thrust_n = 0.0;
        let r = rates(&c, &m, 0.0, 0.0);
        assert!(r.gamma_dot_rad_s.abs() < 1e-12, "{}", r.gamma_dot_rad_s);
    }
}
