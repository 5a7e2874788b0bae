//! Per-phase commanded rates and the bounded solve for the controls (α, φ).
//!
//! The paper closes the equations of motion with two *algebraic* constraints: each phase commands
//! rates, and the controls are whatever makes the point-mass equations ([`crate::model`]) produce
//! them at the current state. This module holds both halves.
//!
//! # Commanded rates
//!
//! Dynamic pressure q = ½ρV² with the local density scale height H = −ρ/(dρ/dh) obeys
//!
//! ```text
//! dq/dt = q·(2·(dV/dt)/V − V·sinγ/H)                                         (1)
//! ```
//!
//! * **q tracking** (phases 1–2): first-order approach to q_cruise with time constant τ_q,
//!   `q̇_c = (q_cruise − q)/τ_q`, the commanded q̇ clamped to ±q̇_max.
//! * **Initial ascent**: `γ̇_c = γ̇_ascent` (design parameter) and, from (1),
//!   `V̇_c = (V/2)·(q̇_c/q + V·sinγ/H)`. Both rates given → 2×2 solve for (α, φ).
//! * **Cruise, throttle free**: `V̇_c = a_cruise` (law parameter); the flight-path angle that makes
//!   (1) give q̇_c at that acceleration is `sinγ_q = H·(2·V̇_c/V − q̇_c/q)/V` (clamped to ±γ_q,max), and
//!   the flight-path angle is steered to it, `γ̇_c = (γ_q − γ)/τ_γ`. 2×2 solve for (α, φ).
//! * **Cruise, throttle saturated** (φ = 1): as above but V̇ is the vehicle's own at the candidate
//!   α, so `γ̇_c(α) = (γ_q(V̇(α, 1)) − γ)/τ_γ`; 1-D solve for α.
//! * **Pull-up**: `γ̇_c = γ̇_pull` (design parameter), φ = 1; 1-D solve for α.
//! * **Orbit insertion**: constant pitch θ = α + γ held at its value at entry: `α = θ_hold − γ`.
//!
//! # The solve
//!
//! 2×2: Newton on `F(α, φ) = (γ̇(α, φ) − γ̇_c, V̇(α, φ) − V̇_c) = 0` with the analytic Jacobian of
//! [`crate::model::rates`], solved by nalgebra's LU of the 2×2 matrix; the α step is limited to
//! ±[`MAX_ALPHA_STEP_RAD`]; at most [`MAX_ITERATIONS`] iterations; converged when
//! |γ̇ residual| ≤ [`TOL_GAMMA_DOT`] and |V̇ residual| ≤ [`TOL_V_DOT`]. φ is left free during the
//! iteration; if the converged φ lies above 1 (or below φ_min) it is *saturated*: φ is clamped and
//! α re-solved from the γ̇ equation alone (1-D Newton, same bounds).
//!
//! 1-D: Newton on `f(α) = γ̇(α) − γ̇_c(α)` with derivative `∂γ̇/∂α − ∂γ̇_c/∂α`.
//!
//! **Fallback** when a solve does not converge within its bound (singular Jacobian, non-finite
//! iterate, iteration limit): the command is the last iterate if it is finite and its residual is
//! smaller than the starting guess's, otherwise the starting guess (the previous step's command);
//! either way it is then clamped to the actuator limits and the
//! [`Faults::SOLVE_FALLBACK`](crate::Faults::SOLVE_FALLBACK) fault is raised.

use crate::math;
use crate::model::{rates, FlightCondition, ForceModel, Rates};
use nalgebra::{Matrix2, Vector2};

/// Iteration bound of every Newton solve.
pub const MAX_ITERATIONS: u32 = 12;
/// Convergence tolerance on dγ/dt, rad/s.
pub const TOL_GAMMA_DOT: f64 = 1e-10;
/// Convergence tolerance on dV/dt, m/s².
pub const TOL_V_DOT: f64 = 1e-8;
/// Largest α change of one Newton step, rad (5°).
pub const MAX_ALPHA_STEP_RAD: f64 = 0.087_266_462_599_716_48;
/// Wide α bracket the free iteration stays in, rad (±40°).
pub const ALPHA_SEARCH_RAD: f64 = 0.698_131_700_797_731_8;

/// Commanded flight-path angle rate: a constant, or the q-hold steering law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GammaRateCommand {
    /// Constant γ̇_c, rad/s.
    Fixed(f64),
    /// `γ̇_c = (γ_q(V̇) − γ)/τ_γ` with `sinγ_q = H·(2V̇/V − q̇_c/q)/V`.
    QHold(QHold),
}

/// Parameters of the q-hold steering law (all SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QHold {
    /// Commanded q̇, Pa/s.
    pub q_dot_cmd_pa_s: f64,
    /// Current dynamic pressure, Pa.
    pub q_pa: f64,
    /// Density scale height, m.
    pub scale_height_m: f64,
    /// Speed, m/s.
    pub speed_m_s: f64,
    /// Current flight-path angle, rad.
    pub gamma_rad: f64,
    /// Steering time constant τ_γ, s.
    pub tau_gamma_s: f64,
    /// Largest |γ_q|, rad.
    pub gamma_max_rad: f64,
}

impl QHold {
    /// Target flight-path angle γ_q for acceleration `v_dot` and its derivative dγ_q/dV̇.
    pub fn target(&self, v_dot_m_s2: f64) -> (f64, f64) {
        let v = self.speed_m_s;
        let s = self.scale_height_m * (2.0 * v_dot_m_s2 / v - self.q_dot_cmd_pa_s / self.q_pa) / v;
        let smax = math::sin(self.gamma_max_rad);
        if s > smax {
            (self.gamma_max_rad, 0.0)
        } else if s < -smax {
            (-self.gamma_max_rad, 0.0)
        } else {
            let g = math::asin(s);
            let dg = self.scale_height_m * 2.0 / (v * v) / math::cos(g);
            (g, dg)
        }
    }
    /// γ̇_c and ∂γ̇_c/∂V̇.
    pub fn command(&self, v_dot_m_s2: f64) -> (f64, f64) {
        let (g, dg) = self.target(v_dot_m_s2);
        (
            (g - self.gamma_rad) / self.tau_gamma_s,
            dg / self.tau_gamma_s,
        )
    }
}

impl GammaRateCommand {
    fn eval(&self, v_dot_m_s2: f64) -> (f64, f64) {
        match self {
            GammaRateCommand::Fixed(g) => (*g, 0.0),
            GammaRateCommand::QHold(q) => q.command(v_dot_m_s2),
        }
    }
}

/// Actuator limits of the solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Lowest angle of attack, rad.
    pub alpha_min_rad: f64,
    /// Highest angle of attack, rad.
    pub alpha_max_rad: f64,
    /// Lowest air-breathing throttle while the engine runs [-].
    pub phi_min: f64,
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolveStatus {
    /// Converged within the iteration bound, no limit active.
    Converged,
    /// Converged with φ clamped to 1 (saturated high).
    PhiSaturated,
    /// Converged with φ clamped to φ_min.
    PhiAtMinimum,
    /// α hit a limit: the commanded rate is not reachable.
    AlphaLimited,
    /// Did not converge: fallback command (module docs).
    Fallback,
}

impl SolveStatus {
    /// The telemetry code ([`crate::Telemetry::solve_status`]): 1 converged, 2 φ saturated,
    /// 3 φ at minimum, 4 α limited, 5 fallback (0 is reserved for "no solve").
    pub fn code(self) -> u8 {
        match self {
            SolveStatus::Converged => 1,
            SolveStatus::PhiSaturated => 2,
            SolveStatus::PhiAtMinimum => 3,
            SolveStatus::AlphaLimited => 4,
            SolveStatus::Fallback => 5,
        }
    }
}

/// Controls found by a solve and what they give.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    /// Angle of attack, rad (within limits).
    pub alpha_rad: f64,
    /// Air-breathing throttle [-] (within limits).
    pub phi: f64,
    /// How the solve ended.
    pub status: SolveStatus,
    /// Newton iterations used (both stages).
    pub iterations: u32,
    /// Rates at the returned controls.
    pub rates: Rates,
    /// Commanded γ̇ at the returned controls, rad/s.
    pub gamma_dot_cmd_rad_s: f64,
}

fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// 1-D solve for α with φ fixed: `γ̇(α, φ) = γ̇_c(V̇(α, φ))`.
pub fn solve_alpha(
    fc: &FlightCondition,
    fm: &ForceModel,
    cmd: GammaRateCommand,
    phi: f64,
    alpha_guess_rad: f64,
    limits: &Limits,
) -> Solution {
    let lo = limits.alpha_min_rad;
    let hi = limits.alpha_max_rad;
    let mut a = clamp(alpha_guess_rad, lo, hi);
    if !a.is_finite() {
        a = 0.0;
    }
    let mut iterations = 0;
    let mut status = SolveStatus::Fallback;
    for _ in 0..MAX_ITERATIONS {
        let r = rates(fc, fm, a, phi);
        let (gc, dgc_dv) = cmd.eval(r.v_dot_m_s2);
        let f = r.gamma_dot_rad_s - gc;
        if f.abs() <= TOL_GAMMA_DOT {
            status = SolveStatus::Converged;
            break;
        }
        iterations += 1;
        let df = r.dg_dalpha - dgc_dv * r.dv_dalpha;
        if !(df.is_finite() && df.abs() > 1e-300) {
            break;
        }
        let step = clamp(-f / df, -MAX_ALPHA_STEP_RAD, MAX_ALPHA_STEP_RAD);
        let next = a + step;
        if !next.is_finite() {
            break;
        }
        if next <= lo || next >= hi {
            // The root lies beyond a limit when the residual keeps its sign there.
            let edge = clamp(next, lo, hi);
            let re = rates(fc, fm, edge, phi);
            let fe = re.gamma_dot_rad_s - cmd.eval(re.v_dot_m_s2).0;
            a = edge;
            if fe.signum() == f.signum() {
                status = SolveStatus::AlphaLimited;
                break;
            }
        } else {
            a = next;
        }
    }
    let r = rates(fc, fm, a, phi);
    let gc = cmd.eval(r.v_dot_m_s2).0;
    if status == SolveStatus::Fallback && (r.gamma_dot_rad_s - gc).abs() <= 1e3 * TOL_GAMMA_DOT {
        status = SolveStatus::Converged;
    }
    Solution {
        alpha_rad: a,
        phi,
        status,
        iterations,
        rates: r,
        gamma_dot_cmd_rad_s: gc,
    }
}

/// 2×2 solve for (α, φ): `γ̇(α, φ) = γ̇_c`, `V̇(α, φ) = V̇_c`; saturation handled (module docs).
pub fn solve_alpha_phi(
    fc: &FlightCondition,
    fm: &ForceModel,
    cmd: GammaRateCommand,
    v_dot_cmd_m_s2: f64,
    guess: (f64, f64),
    limits: &Limits,
) -> Solution {
    let mut a = clamp(guess.0, -ALPHA_SEARCH_RAD, ALPHA_SEARCH_RAD);
    let mut p = guess.1;
    if !a.is_finite() {
        a = 0.0;
    }
    if !p.is_finite() {
        p = 0.5;
    }
    let mut iterations = 0;
    let mut converged = false;
    for _ in 0..MAX_ITERATIONS {
        let r = rates(fc, fm, a, p);
        let (gc, dgc_dv) = cmd.eval(r.v_dot_m_s2);
        let fg = r.gamma_dot_rad_s - gc;
        let fv = r.v_dot_m_s2 - v_dot_cmd_m_s2;
        if fg.abs() <= TOL_GAMMA_DOT && fv.abs() <= TOL_V_DOT {
            converged = true;
            break;
        }
        iterations += 1;
        let j = Matrix2::new(
            r.dg_dalpha - dgc_dv * r.dv_dalpha,
            r.dg_dphi - dgc_dv * r.dv_dphi,
            r.dv_dalpha,
            r.dv_dphi,
        );
        let Some(d) = j.lu().solve(&Vector2::new(-fg, -fv)) else {
            break;
        };
        let da = clamp(d.x, -MAX_ALPHA_STEP_RAD, MAX_ALPHA_STEP_RAD);
        let scale = if d.x != 0.0 { da / d.x } else { 1.0 };
        let na = clamp(a + da, -ALPHA_SEARCH_RAD, ALPHA_SEARCH_RAD);
        let np = p + d.y * scale;
        if !(na.is_finite() && np.is_finite()) {
            break;
        }
        a = na;
        p = np;
    }
    // Saturation: φ beyond its range → clamp and solve α from γ̇ alone.
    let (phi_fixed, sat) = if p > 1.0 {
        (1.0, SolveStatus::PhiSaturated)
    } else if p < limits.phi_min {
        (limits.phi_min, SolveStatus::PhiAtMinimum)
    } else {
        (p, SolveStatus::Converged)
    };
    let inside = a >= limits.alpha_min_rad && a <= limits.alpha_max_rad;
    if converged && inside && sat == SolveStatus::Converged {
        let r = rates(fc, fm, a, p);
        return Solution {
            alpha_rad: a,
            phi: p,
            status: SolveStatus::Converged,
            iterations,
            rates: r,
            gamma_dot_cmd_rad_s: cmd.eval(r.v_dot_m_s2).0,
        };
    }
    if !converged && sat == SolveStatus::Converged {
        // Not converged with φ in range: fallback on the clamped last iterate.
        let mut s = solve_alpha(fc, fm, cmd, clamp(p, limits.phi_min, 1.0), a, limits);
        s.iterations += iterations;
        s.status = SolveStatus::Fallback;
        return s;
    }
    let mut s = solve_alpha(fc, fm, cmd, phi_fixed, a, limits);
    s.iterations += iterations;
    if s.status == SolveStatus::Converged {
        s.status = if sat == SolveStatus::Converged {
            SolveStatus::AlphaLimited
        } else {
            sat
        };
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::AeroCoefficients;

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
}
