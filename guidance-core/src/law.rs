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
//! * **Cruise, ram/scramjet** (M ≥ M_switch until M_pull), two laws
//!   ([`crate::config::CruiseThrottle`]): the handover (default) commands the acceleration the
//!   turboramjet had at the switch and solves 2×2 for (α, φ), never above the effective-Isp
//!   optimum; the fuel-optimal law takes φ maximizing the effective specific impulse
//!   ([`cruise_throttle`], below) and holds q with α alone, `γ̇_c(α) = (γ_q(V̇(α, φ)) − γ)/τ_γ`
//!   with V̇ the vehicle's own at the candidate α and `sinγ_q = H·(2·V̇/V − q̇_c/q)/V` (the
//!   flight-path angle that makes (1) give q̇_c at that acceleration, clamped to ±γ_q,max):
//!   1-D solve for α. Once φ reaches 1 it stays there (the paper: "as soon as it saturates at
//!   its maximum the control law is enforced through variations of the angle of attack only").
//! * **Cruise, turboramjet** (below M_switch): φ = 1 (the paper's turboramjet is at its maximum
//!   from t ≈ 150 s), the same q-hold 1-D solve for α.
//!
//! # The cruise throttle (effective specific impulse)
//!
//! Energy gained per unit of fuel is the effective specific impulse (Heiser & Pratt,
//! *Hypersonic Airbreathing Propulsion*, AIAA 1994, §2.4.3 / §5.2: I_eff = (T − D)/(g0·ṁ_f)
//! = Isp·(1 − D/T)). With T = φ·T_full and Isp(φ) = Isp(1)·r_I(φ, x₁) ([`crate::model`],
//! "Isp at part throttle": r_I = (2 + w)/(2 + φ·w), w = √(1+x₁) − 1), and d = D/T_full with the
//! drag at the current α,
//!
//! ```text
//! I_eff(φ)/Isp(1) = (2 + w)·(1 − d/φ)/(2 + φ·w)
//! dI_eff/dφ = 0  ⇔  w·φ² − 2·d·w·φ − 2·d = 0  ⇔  φ* = d + √(d² + 2·d/w)
//! ```
//!
//! — a closed form, so the "bounded 1-D maximization" needs no iteration: I_eff rises for
//! φ < φ* and falls beyond (the numerator of dI_eff/dφ is −w·φ² + 2dwφ + 2d, positive below the
//! root and negative above), and φ = clamp(φ*, φ_min, 1). The throttle saturates (φ* ≥ 1) when
//! `d ≥ w/(2·(1 + w))`: 0.29 at M 3 (x₁ ≈ 4.8), 0.19 at M 6, 0.09 at M 12 — i.e. lean cruise pays
//! only while the full-throttle thrust exceeds ≈ 3.4–11 times the drag. Totality: d not finite or
//! T_full ≤ 0 → φ = 1; d ≤ 0 → φ_min; w ≤ 1e-12 (no heat-release data) → 1.
//! * **Pull-up**: `γ̇_c = γ̇_pull` (design parameter), φ = 1; 1-D solve for α.
//! * **Orbit insertion**: constant pitch θ = α + γ held at its value at entry: `α = θ_hold − γ`.
//!
//! # The solve
//!
//! Both solves are Newton iterations with at most [`MAX_ITERATIONS`] steps. Convergence is tested
//! at the top of each iteration, *before* its Newton step, so the iterate produced by the last
//! allowed step is never tested inside the loop (only the 1-D solve looks at it again, below).
//! [`Solution::iterations`] counts the Newton steps attempted, both stages summed (so
//! at most 2·[`MAX_ITERATIONS`]).
//!
//! **1-D** ([`solve_alpha`], φ fixed): Newton on `f(α) = γ̇(α) − γ̇_c(V̇(α))` with derivative
//! `∂γ̇/∂α − (∂γ̇_c/∂V̇)·∂V̇/∂α`, started from the guess clamped to [α_min, α_max] (0 if the guess
//! is NaN).
//!
//! * converged when |f| ≤ [`TOL_GAMMA_DOT`] → [`SolveStatus::Converged`];
//! * each step is limited to ±[`MAX_ALPHA_STEP_RAD`]; a step that reaches or crosses an α limit
//!   moves α onto the limit, and if f has the same sign there as at the current iterate (the root
//!   lies beyond the limit) the solve stops with [`SolveStatus::AlphaLimited`];
//! * it stops early, keeping the current iterate, when the derivative is not finite or
//!   |derivative| ≤ 1e-300, or when the next iterate is not finite;
//! * **post-loop acceptance**: a solve that ended without a status (iteration limit or early stop)
//!   is re-evaluated at its last iterate and counts as [`SolveStatus::Converged`] if
//!   |f| ≤ 1e3·[`TOL_GAMMA_DOT`] = 1e-7 rad/s; otherwise it is [`SolveStatus::Fallback`].
//!
//! **2×2** ([`solve_alpha_phi`]): Newton on `F(α, φ) = (γ̇(α, φ) − γ̇_c, V̇(α, φ) − V̇_c) = 0` with
//! the analytic Jacobian of [`crate::model::rates`], solved by LU with partial pivoting of the 2×2
//! matrix (nalgebra's `LU`, written out for two rows with its operations in its order),
//! started from the guess (α clamped to ±[`ALPHA_SEARCH_RAD`], 0 if NaN; φ = 0.5 if not
//! finite). Converged when |γ̇ residual| ≤ [`TOL_GAMMA_DOT`] and |V̇ residual| ≤ [`TOL_V_DOT`];
//! there is no post-loop acceptance. The α step is limited to ±[`MAX_ALPHA_STEP_RAD`] and the φ
//! step scaled by the same factor (the Newton direction is kept); α stays within
//! ±[`ALPHA_SEARCH_RAD`] (not the actuator limits) and φ is left free. The iteration stops early,
//! keeping the current iterate, on a singular Jacobian or a non-finite next iterate. Then, with
//! (α, φ) the last iterate:
//!
//! * converged, φ in [φ_min, 1] and α in [α_min, α_max] → that (α, φ), [`SolveStatus::Converged`];
//! * **not converged, φ in [φ_min, 1]** → α is re-solved by the 1-D solve at that φ from that α,
//!   and the status is [`SolveStatus::Fallback`] **whatever the 1-D re-solve gives**, even when
//!   it converges;
//! * φ > 1 or φ < φ_min (converged or not) → *saturation*: φ is clamped to 1 or φ_min and α
//!   re-solved by the 1-D solve; if that converges the status is [`SolveStatus::PhiSaturated`] or
//!   [`SolveStatus::PhiAtMinimum`], otherwise the 1-D's own status (α limited or fallback);
//! * converged with φ in range but α outside [α_min, α_max] → the 1-D re-solve at that φ; if it
//!   converges the status is [`SolveStatus::AlphaLimited`], otherwise the 1-D's own status.
//!
//! **Fallback.** A [`SolveStatus::Fallback`] solution is simply the last iterate (of the 1-D
//! solve or re-solve): there is no comparison with the starting guess and no return to it. The
//! kernel step then clamps α to [α_min, α_max] and φ to [φ_min, 1] (the actuator clamp it applies
//! to every command) and raises [`Faults::SOLVE_FALLBACK`](crate::Faults::SOLVE_FALLBACK).

use crate::math;
#[cfg(any(doc, test))]
use crate::model::rates;
use crate::model::{rates_with_trig, FlightCondition, ForceModel, GammaTrig, Rates};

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
    /// `γ̇_c = (γ_q(V̇) − γ)/τ_γ − δ̂` with `sinγ_q = H·(2V̇/V − q̇_c/q)/V` (δ̂ the estimated
    /// model γ̇ error, [`QHold::gamma_dot_bias_rad_s`]).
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
    /// Onboard estimate of the model's γ̇ error, rad/s (the real γ̇ minus the model's at the
    /// same controls; 0 without the estimator, [`crate::config::LawParameters::tau_gamma_dot_bias_s`]):
    /// subtracted from the command so that the *real* γ̇ follows the steering law.
    pub gamma_dot_bias_rad_s: f64,
}

impl QHold {
    /// Target flight-path angle γ_q for acceleration `v_dot` and its derivative dγ_q/dV̇.
    pub fn target(&self, v_dot_m_s2: f64) -> (f64, f64) {
        self.target_with(v_dot_m_s2, math::sin(self.gamma_max_rad))
    }
    /// [`QHold::target`] with `smax = sin(γ_max)` given (computed once per solve).
    fn target_with(&self, v_dot_m_s2: f64, smax: f64) -> (f64, f64) {
        let v = self.speed_m_s;
        let s = self.scale_height_m * (2.0 * v_dot_m_s2 / v - self.q_dot_cmd_pa_s / self.q_pa) / v;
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
    /// [`QHold::target_with`]'s γ_q without its derivative, and where it fell.
    #[inline(always)]
    fn target_value(&self, v_dot_m_s2: f64, smax: f64) -> (f64, Target) {
        let v = self.speed_m_s;
        let s = self.scale_height_m * (2.0 * v_dot_m_s2 / v - self.q_dot_cmd_pa_s / self.q_pa) / v;
        if s > smax {
            (self.gamma_max_rad, Target::Clamped)
        } else if s < -smax {
            (-self.gamma_max_rad, Target::Clamped)
        } else {
            let g = math::asin(s);
            (g, Target::Asin(g))
        }
    }
    /// [`QHold::command_with`]'s γ̇_c at the target γ_q `g`.
    #[inline(always)]
    fn rate_of(&self, g: f64) -> f64 {
        let c = (g - self.gamma_rad) / self.tau_gamma_s;
        if self.gamma_dot_bias_rad_s == 0.0 {
            c
        } else {
            c - self.gamma_dot_bias_rad_s
        }
    }
    /// [`QHold::command_with`]'s ∂γ̇_c/∂V̇ at a target of [`QHold::target_value`].
    #[inline(always)]
    fn slope_of(&self, t: Target) -> f64 {
        let dg = match t {
            Target::Clamped => 0.0,
            Target::Asin(g) => {
                let v = self.speed_m_s;
                self.scale_height_m * 2.0 / (v * v) / math::cos(g)
            }
        };
        dg / self.tau_gamma_s
    }
    /// γ̇_c and ∂γ̇_c/∂V̇.
    pub fn command(&self, v_dot_m_s2: f64) -> (f64, f64) {
        self.command_with(v_dot_m_s2, math::sin(self.gamma_max_rad))
    }
    /// [`QHold::command`] with `smax = sin(γ_max)` given.
    fn command_with(&self, v_dot_m_s2: f64, smax: f64) -> (f64, f64) {
        let (g, dg) = self.target_with(v_dot_m_s2, smax);
        let c = (g - self.gamma_rad) / self.tau_gamma_s;
        // Exactly the open-loop law's bits when there is no estimate.
        let c = if self.gamma_dot_bias_rad_s == 0.0 {
            c
        } else {
            c - self.gamma_dot_bias_rad_s
        };
        (c, dg / self.tau_gamma_s)
    }
}

/// A [`GammaRateCommand`] ready for the many evaluations of one solve: `sin(γ_max)` of a q-hold
/// computed once (the same bits as [`QHold::command`] computing it each time).
#[derive(Clone, Copy)]
pub(crate) struct RateCommand {
    cmd: GammaRateCommand,
    sin_gamma_max: f64,
}

impl RateCommand {
    fn new(cmd: GammaRateCommand) -> Self {
        let sin_gamma_max = match cmd {
            GammaRateCommand::Fixed(_) => 0.0,
            GammaRateCommand::QHold(q) => math::sin(q.gamma_max_rad),
        };
        Self { cmd, sin_gamma_max }
    }
    /// A constant γ̇_c, rad/s.
    pub(crate) fn fixed(gamma_dot_rad_s: f64) -> Self {
        Self {
            cmd: GammaRateCommand::Fixed(gamma_dot_rad_s),
            sin_gamma_max: 0.0,
        }
    }
    /// The q-hold law `q` with `sin_gamma_max` = `math::sin(q.gamma_max_rad)` given (the kernel
    /// takes it once, in [`crate::Guidance::new`]: the same bits as [`RateCommand::new`]).
    pub(crate) fn qhold(q: QHold, sin_gamma_max: f64) -> Self {
        Self {
            cmd: GammaRateCommand::QHold(q),
            sin_gamma_max,
        }
    }
    /// γ̇_c alone, with what [`RateCommand::slope`] needs for ∂γ̇_c/∂V̇ (together the same bits
    /// as [`QHold::command_with`]: the slope's `cos γ_q` is taken only where a Newton step needs
    /// it, not at the iterate that converges).
    #[cfg_attr(not(target_os = "none"), inline(always))]
    fn value(&self, v_dot_m_s2: f64) -> (f64, Target) {
        match self.cmd {
            GammaRateCommand::Fixed(g) => (g, Target::Clamped),
            GammaRateCommand::QHold(q) => {
                let (g, t) = q.target_value(v_dot_m_s2, self.sin_gamma_max);
                (q.rate_of(g), t)
            }
        }
    }
    /// ∂γ̇_c/∂V̇ at a [`RateCommand::value`]'s target.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    fn slope(&self, t: Target) -> f64 {
        match self.cmd {
            GammaRateCommand::Fixed(_) => 0.0,
            GammaRateCommand::QHold(q) => q.slope_of(t),
        }
    }
}

/// Where a q-hold target γ_q fell: clamped at ±γ_max (slope 0) or `asin` of the band value.
#[derive(Clone, Copy)]
enum Target {
    /// γ_q = ±γ_max (dγ_q/dV̇ = 0), or a fixed command.
    Clamped,
    /// γ_q = asin(s) = the value carried, rad.
    Asin(f64),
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
    /// Did not converge: the last iterate is returned (module docs, "Fallback").
    Fallback,
}

impl SolveStatus {
    /// The telemetry code ([`Telemetry::solve_status`](field@crate::Telemetry::solve_status)):
    /// 1 converged, 2 φ saturated, 3 φ at minimum, 4 α limited, 5 fallback (0 is reserved for
    /// "no solve").
    pub fn code(self) -> u8 {
        match self {
            SolveStatus::Converged => 1,
            SolveStatus::PhiSaturated => 2,
            SolveStatus::PhiAtMinimum => 3,
            SolveStatus::AlphaLimited => 4,
            SolveStatus::Fallback => 5,
        }
    }
    /// The status of a telemetry code (the inverse of [`SolveStatus::code`]); `None` for 0
    /// ("no solve") and every unknown code.
    #[must_use]
    pub fn from_code(code: u8) -> Option<Self> {
        match code {
            1 => Some(SolveStatus::Converged),
            2 => Some(SolveStatus::PhiSaturated),
            3 => Some(SolveStatus::PhiAtMinimum),
            4 => Some(SolveStatus::AlphaLimited),
            5 => Some(SolveStatus::Fallback),
            _ => None,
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

/// `sin α` and `cos α` of the last α a solve evaluated the rates at (`math::sin_cos`, so the
/// same bits as taking them again): the kernel keeps one across its steps, whose solves start
/// from the previous command's α, the very α the previous step's solve ended on. Cost only: a
/// lookup of the α it holds (bit for bit) returns what `math::sin_cos` would.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AlphaTrig {
    /// The bits of the α the pair belongs to.
    alpha_bits: u64,
    /// sin α [-].
    sin: f64,
    /// cos α [-].
    cos: f64,
}

impl AlphaTrig {
    /// The pair at α = 0.
    pub(crate) fn new() -> Self {
        let (sin, cos) = math::sin_cos(0.0);
        Self {
            alpha_bits: 0.0f64.to_bits(),
            sin,
            cos,
        }
    }
    /// `math::sin_cos(alpha_rad)`, from the memo when it holds that α.
    #[inline(always)]
    fn sin_cos(&mut self, alpha_rad: f64) -> (f64, f64) {
        if alpha_rad.to_bits() != self.alpha_bits {
            let (sin, cos) = math::sin_cos(alpha_rad);
            *self = Self {
                alpha_bits: alpha_rad.to_bits(),
                sin,
                cos,
            };
        }
        (self.sin, self.cos)
    }
}

/// [`rates_with_trig`] at `alpha_rad` with its `sin α`, `cos α` from the memo `alpha_trig`.
#[inline(always)]
fn rates_memo(
    fc: &FlightCondition,
    fm: &ForceModel,
    alpha_rad: f64,
    phi: f64,
    trig: GammaTrig,
    alpha_trig: &mut AlphaTrig,
) -> Rates {
    let (sa, ca) = alpha_trig.sin_cos(alpha_rad);
    rates_with_trig(fc, fm, alpha_rad, phi, trig, sa, ca)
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
    solve_alpha_with(
        fc,
        fm,
        &RateCommand::new(cmd),
        phi,
        alpha_guess_rad,
        limits,
        GammaTrig::of(fc.gamma_rad),
        &mut AlphaTrig::new(),
    )
}

/// [`solve_alpha`] with the command prepared (`cmd`), `sin γ`, `cos γ` of `fc.gamma_rad`
/// given (`trig`, [`GammaTrig::of`]) and the `sin α`, `cos α` memo `alpha_trig`: the same
/// bits; the kernel step takes the γ pair once for its solve, its apogee and its coast
/// predictor, and keeps the α memo across its steps.
#[allow(clippy::too_many_arguments)]
#[cfg_attr(not(target_os = "none"), inline(always))]
pub(crate) fn solve_alpha_cmd(
    fc: &FlightCondition,
    fm: &ForceModel,
    cmd: &RateCommand,
    phi: f64,
    alpha_guess_rad: f64,
    limits: &Limits,
    trig: GammaTrig,
    alpha_trig: &mut AlphaTrig,
) -> Solution {
    solve_alpha_with(fc, fm, cmd, phi, alpha_guess_rad, limits, trig, alpha_trig)
}

/// [`solve_alpha`] with the flight condition's `sin γ`, `cos γ` given. Cost, not behaviour:
/// every [`rates`] evaluation is [`rates_with_trig`] on `trig` and the α pair of `alpha_trig`,
/// and the solution's rates are those of the converged iterate when it converged there (the
/// same function of the same α).
#[allow(clippy::too_many_arguments)]
#[cfg_attr(not(target_os = "none"), inline(always))]
fn solve_alpha_with(
    fc: &FlightCondition,
    fm: &ForceModel,
    cmd: &RateCommand,
    phi: f64,
    alpha_guess_rad: f64,
    limits: &Limits,
    trig: GammaTrig,
    alpha_trig: &mut AlphaTrig,
) -> Solution {
    let lo = limits.alpha_min_rad;
    let hi = limits.alpha_max_rad;
    let mut a = clamp(alpha_guess_rad, lo, hi);
    if !a.is_finite() {
        a = 0.0;
    }
    let mut iterations = 0;
    let mut status = SolveStatus::Fallback;
    let mut at_root = None;
    for _ in 0..MAX_ITERATIONS {
        let r = rates_memo(fc, fm, a, phi, trig, alpha_trig);
        let (gc, target) = cmd.value(r.v_dot_m_s2);
        let f = r.gamma_dot_rad_s - gc;
        if f.abs() <= TOL_GAMMA_DOT {
            status = SolveStatus::Converged;
            at_root = Some((r, gc));
            break;
        }
        iterations += 1;
        let dgc_dv = cmd.slope(target);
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
            let re = rates_memo(fc, fm, edge, phi, trig, alpha_trig);
            let fe = re.gamma_dot_rad_s - cmd.value(re.v_dot_m_s2).0;
            a = edge;
            if fe.signum() == f.signum() {
                status = SolveStatus::AlphaLimited;
                break;
            }
        } else {
            a = next;
        }
    }
    let (r, gc) = match at_root {
        Some(root) => root,
        None => {
            let r = rates_memo(fc, fm, a, phi, trig, alpha_trig);
            (r, cmd.value(r.v_dot_m_s2).0)
        }
    };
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
    solve_alpha_phi_cmd(
        fc,
        fm,
        &RateCommand::new(cmd),
        v_dot_cmd_m_s2,
        guess,
        limits,
        GammaTrig::of(fc.gamma_rad),
        &mut AlphaTrig::new(),
    )
}

/// [`solve_alpha_phi`] with the command prepared (`cmd`), `sin γ`, `cos γ` of `fc.gamma_rad`
/// given (`trig`, [`GammaTrig::of`]) and the `sin α`, `cos α` memo `alpha_trig`
/// ([`AlphaTrig`]): the same bits.
#[allow(clippy::too_many_arguments)]
#[cfg_attr(not(target_os = "none"), inline(always))]
pub(crate) fn solve_alpha_phi_cmd(
    fc: &FlightCondition,
    fm: &ForceModel,
    cmd: &RateCommand,
    v_dot_cmd_m_s2: f64,
    guess: (f64, f64),
    limits: &Limits,
    trig: GammaTrig,
    alpha_trig: &mut AlphaTrig,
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
    let mut converged = None;
    for _ in 0..MAX_ITERATIONS {
        let r = rates_memo(fc, fm, a, p, trig, alpha_trig);
        let (gc, target) = cmd.value(r.v_dot_m_s2);
        let fg = r.gamma_dot_rad_s - gc;
        let fv = r.v_dot_m_s2 - v_dot_cmd_m_s2;
        if fg.abs() <= TOL_GAMMA_DOT && fv.abs() <= TOL_V_DOT {
            // The rates at the root, reused below (the same function of the same (α, φ)).
            converged = Some((r, gc));
            break;
        }
        iterations += 1;
        let dgc_dv = cmd.slope(target);
        let Some((dx, dy)) = lu_solve_2x2(
            [
                [
                    r.dg_dalpha - dgc_dv * r.dv_dalpha,
                    r.dg_dphi - dgc_dv * r.dv_dphi,
                ],
                [r.dv_dalpha, r.dv_dphi],
            ],
            [-fg, -fv],
        ) else {
            break;
        };
        let da = clamp(dx, -MAX_ALPHA_STEP_RAD, MAX_ALPHA_STEP_RAD);
        let scale = if dx != 0.0 { da / dx } else { 1.0 };
        let na = clamp(a + da, -ALPHA_SEARCH_RAD, ALPHA_SEARCH_RAD);
        let np = p + dy * scale;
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
    if let (Some((r, gc)), true, SolveStatus::Converged) = (converged, inside, sat) {
        return Solution {
            alpha_rad: a,
            phi: p,
            status: SolveStatus::Converged,
            iterations,
            rates: r,
            gamma_dot_cmd_rad_s: gc,
        };
    }
    if converged.is_none() && sat == SolveStatus::Converged {
        // Not converged with φ in range: fallback on the clamped last iterate.
        let phi = clamp(p, limits.phi_min, 1.0);
        let mut s = solve_alpha_with(fc, fm, cmd, phi, a, limits, trig, alpha_trig);
        s.iterations += iterations;
        s.status = SolveStatus::Fallback;
        return s;
    }
    let mut s = solve_alpha_with(fc, fm, cmd, phi_fixed, a, limits, trig, alpha_trig);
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

/// `m·x = b` for the 2×2 matrix `m` (rows) by LU with partial pivoting, `None` when a pivot is
/// zero: nalgebra's `Matrix2::lu().solve` (0.35, `LU::new`, `solve_mut`) written out for two
/// rows, the same operations in the same order, so the same bits, without its generic loops
/// and copies. The pivot row is the one with the larger |m_i0| (row 0 on a tie or a NaN); the
/// multiplier is `m_10·(1/u_00)` (nalgebra scales by the reciprocal), `u_11 = m_11 − u_01·l`,
/// the forward substitution divides by the unit diagonal (exact), the back substitution by
/// `u_11` and then `u_00`. (`x + (−c)·y` of nalgebra's `axpy` is `x − c·y` bit for bit.)
#[inline(always)]
fn lu_solve_2x2(m: [[f64; 2]; 2], b: [f64; 2]) -> Option<(f64, f64)> {
    let ([u00, u01], [r10, r11], c0, c1) = if m[1][0].abs() > m[0][0].abs() {
        (m[1], m[0], b[1], b[0])
    } else {
        (m[0], m[1], b[0], b[1])
    };
    if u00 == 0.0 {
        // nalgebra skips a zero pivot column; its back substitution then fails on u_00.
        return None;
    }
    let l = r10 * (1.0 / u00);
    let u11 = r11 - u01 * l;
    let y1 = c1 - c0 * l;
    if u11 == 0.0 {
        return None;
    }
    let x1 = y1 / u11;
    let x0 = (c0 - x1 * u01) / u00;
    Some((x0, x1))
}

/// Effective specific impulse ratio I_eff(φ)/Isp(M, 1) = r_I(φ, x₁)·(1 − d/φ) [-] at throttle
/// `phi`, drag-to-full-thrust ratio `drag_to_full_thrust` d = D/T_full [-] and heat-release
/// parameter `x1` [-] (module docs). −∞ at φ ≤ 0 (no thrust against positive drag).
pub fn effective_isp_ratio(phi: f64, drag_to_full_thrust: f64, x1: f64) -> f64 {
    if !(phi > 0.0) {
        return f64::NEG_INFINITY;
    }
    crate::model::isp_throttle_ratio(phi, x1) * (1.0 - drag_to_full_thrust / phi)
}

/// The cruise throttle: φ in [`Limits::phi_min`, 1] maximizing the effective specific impulse,
/// `φ* = d + √(d² + 2d/w)` with d = `drag_n`/`full_thrust_n` (N/N) and w = √(1+x₁) − 1 from the
/// heat-release parameter `x1` [-] (module docs, "The cruise throttle"). Total: 1 for a
/// non-finite d, T_full ≤ 0 or x₁ ≤ 1e-12; φ_min for d ≤ 0.
pub fn cruise_throttle(drag_n: f64, full_thrust_n: f64, x1: f64, phi_min: f64) -> f64 {
    let lo = if phi_min > 0.0 && phi_min < 1.0 {
        phi_min
    } else {
        0.0
    };
    if !(full_thrust_n > 0.0) {
        return 1.0;
    }
    let d = drag_n / full_thrust_n;
    if !d.is_finite() {
        return 1.0;
    }
    if d <= 0.0 {
        return lo;
    }
    let x = if x1.is_finite() { x1 } else { 0.0 };
    let w = crate::model::heat_release_root(clamp(x, 0.0, crate::model::HEAT_RELEASE_MAX));
    if !(w > 1e-12) {
        return 1.0;
    }
    let phi = d + math::sqrt(d * d + 2.0 * d / w);
    if phi.is_finite() {
        clamp(phi, lo, 1.0)
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests;
