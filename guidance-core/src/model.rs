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
//! ṁ_LH2 = T_ab / (g0·k_I·Isp(M))                (used by the host truth model)
//! ```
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
    let qs = fc.q_pa * fm.reference_area_m2;
    let cl = fm.aero.cl(alpha_rad);
    let lift = qs * cl;
    let drag = qs * fm.aero.cd(cl);
    let dlift_da = qs * fm.aero.cla_per_rad;
    let ddrag_da = qs * 2.0 * fm.aero.ckk * (cl - fm.aero.cl0) * fm.aero.cla_per_rad;
    let thrust = phi * fm.ab_full_thrust_n + fm.rocket_thrust_n;
    let (sa, ca) = (math::sin(alpha_rad), math::cos(alpha_rad));
    let (sg, cg) = (math::sin(fc.gamma_rad), math::cos(fc.gamma_rad));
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

    /// Look every table up at `mach`.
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
