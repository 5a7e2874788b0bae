//! Onboard coast predictor and the rocket cut-off predicate (project issue 9).
//!
//! After burnout the vehicle coasts, engines off, at the coast attitude [`coast_alpha_rad`]
//! (α = 0 clamped to the α limits: the vehicle flies its zero-α lift `CL0` and drag `CD(CL0)`),
//! through what is left of the atmosphere up to the exit altitude
//! [`LawParameters::coast_exit_altitude_m`] (120 km), then on its Kepler orbit. The cut-off must
//! aim so that the apogee *after* the drag loss is the target, so the kernel predicts that coast.
//!
//! # Predictor ([`predict`])
//!
//! Unpowered point-mass equations ([`crate::model::rates`] with zero thrust, the onboard aero
//! table at the coast α, its cd0 raised by the coast configuration's increment
//! [`crate::VehicleModel::coast_cd0_increment`] — the host's coast drag beyond the aero table,
//! zero with today's plant, which flies the aero table alone), mass constant, RK4 for at most
//! [`COAST_MAX_STEPS`] steps from the navigation state, each step adapted to the density's time
//! scale along the coast ([`coast_step_s`]: 2–32 s, ≈ 4 steps per density e-folding; issue 12 —
//! the fixed 2-s step took ≈ 300 steps, 17–25 million Thumb-2 instructions per prediction on the
//! M4F). The atmosphere is the standard's
//! density profile anchored on the navigation air data at the start (ρ0 measured):
//! [`STD_LN_DENSITY`], the US76 `ln ρ` every 1 km from 20 to 120 km, piecewise linear, clamped
//! outside; the speed of sound likewise ([`STD_SPEED_OF_SOUND_M_S`]) for the Mach number of
//! the aero lookup:
//!
//! ```text
//! ρ0 = 2·q/V²,  ρ(h) = ρ0·exp(lnρ_std(h) − lnρ_std(h0)),  q = ½ρV²
//! a(h) = a_std(h)·a0/a_std(h0),  a0 = V0/M0,  M = V/a(h)  (aero table lookup)
//! CD = cd0(M) + Δcd0,coast + ckk(M)·(CL(α_coast) − cl0(M))²
//! ```
//!
//! (History, issue 9. A single exponential with the measured H0 over-predicted the reference
//! coast's drag loss by about a quarter, 10 km of apogee. A scale-height profile every 5 km
//! rescaled by H0/H_std(h0) still over-predicted it by 0.9 m/s, 3.6 km of apogee: linear
//! interpolation of H between 5-km nodes does not reproduce the local H at the burnout
//! altitude (the 51-km lapse-rate break of the stratopause), and the ratio then scaled the whole
//! profile by 4 %. The density ratio itself, at 1-km nodes, has an interpolation error below
//! 0.3 % of ρ. The coast drag increment of the closed inlets was the other 1.5 m/s the plant
//! flew and the predictor did not know.)
//!
//! **Above the exit.** The standard profile is clamped above 120 km, so a step ending above the
//! exit would integrate drag at ρ(120 km) over its overshoot (up to a 64-s step): the predicted
//! apogee then jumped by ≈ 90 m whenever the number of steps changed, and the payload with it
//! (issue 9 item 5). The density is therefore multiplied by a taper that falls linearly from 1
//! at h_exit to 0 at `h_exit + ` [`COAST_TAPER_M`] (5 km; the US76 density there is 2·10⁻⁸ kg/m³,
//! its drag a fraction of a metre of apogee), and a prediction ends at `h_exit + COAST_TAPER_M`
//! (written h_exit below): beyond it the coast is drag-free and the overshoot of the last step
//! only adds RK4 truncation error. The taper applies only to an exit at or above the profile's
//! 120-km top; a lower exit (the host's drag ends there) keeps the stop at the exit itself.
//!
//! The integration stops at the first step end with `h ≥ h_exit` (the apogee is then the Kepler
//! apogee of that state, [`crate::orbit::apogee_radius_m`]), or when the vehicle falls back
//! (its Kepler apogee is below `h_exit`: it can no longer leave the atmosphere, and a state that
//! has turned NaN stops here too), or after the last step; the last two report
//! `exit_reached = false` and, as their "apogee", the last predicted altitude when it is a
//! number (below the exit), else `−∞`. The cut-off never fires on them: [`cutoff`] takes a
//! prediction that did not reach the exit as `−∞`, whatever the target. A descending start
//! (γ < 0) is integrated on through perigee.
//!
//! # Sliced predictor ([`CoastPredictor`], issue 12)
//!
//! [`predict`] integrates a whole coast (≈ 40 RK4 steps, 2.15 M Thumb-2 instructions on the
//! M4F); the kernel's budget is 64,000 per step. The kernel therefore runs the same equations
//! incrementally: [`CoastPredictor`] keeps one in-progress prediction in its fixed-size state
//! and advances it each armed step by a budget of [`PREDICTOR_BUDGET_PER_STEP`] = 7 units (an
//! RK4 stage costs 2, a step boundary — exit, fall-back and ground test on the Kepler apogee,
//! the step length — 1, a start 1: at most three stages per step), with
//! [`SLICED_STEPS_PER_E_FOLD`] = 1 step per density e-folding and steps up to
//! [`SLICED_MAX_STEP_S`] = 64 s (12–14 RK4 steps per coast; a prediction takes ≈ 15 kernel
//! steps, 3 s). A new prediction starts as soon as the last one ends, once the vacuum apogee is
//! within [`PREDICTOR_LEAD_M`] = 300 km of the target.
//!
//! Each prediction starts from the **V\* state** of its input: the input's altitude, γ, air
//! data and mass, at the speed V\* whose vacuum apogee is `h_target + Δ_g`
//! ([`speed_for_apogee_m_s`], a closed-form quadratic), q and Mach scaled with V\*. Δ_g is the
//! newest completed Δ (0 at first; after a prediction that falls back, midway to the last guess
//! found too high, else `2Δ_g + 50 km`). So every prediction is of a state the cut-off could
//! have (the actual speed's coast falls back until the last ≈ 10 s before the cut-off), and Δ
//! depends only weakly on Δ_g (measured: −0.009 to −0.022 m per m over the reference flight's
//! last 10 s). A completed
//! prediction gives `Δ = (h_target + Δ_g) − h_a,pred` and the ratio `c = Δ/φ` to the
//! drag-loss scale of its start state (the exponential-atmosphere loss `q·S·C_D·H/(m·V·sin γ)`
//! without its slowly varying factors, so that no measured scale height enters: with the
//! navigation's `H` in φ the Monte Carlo's 5 % scale-height bias moved the apogees by kilometres)
//!
//! ```text
//! φ = q*/(m·max(sin γ, 0.01)),   q* = q·(V*/V)²
//! ```
//!
//! and counts ([`DeltaSample::consistent`]) when |Δ − Δ_g| ≤ max(25 % of |Δ|, 5 km). The Δ
//! model at tick t is `c(t)·φ(V*(t))`, c linear in ticks through the two newest consistent
//! predictions (their start ticks; the extrapolation bounded to 4 spacings), constant with one,
//! none before the first (then the cut-off cannot fire). Measured on the reference flight
//! before the choice (the full [`predict`] at every step of the last 40 s): Δ itself falls from
//! 85 to 68 km over the last 11 s (≈ −470 m per step), and linear extrapolation of Δ over one
//! to two prediction lengths was off by kilometres; Δ at V\* states, normalized by φ (then
//! with the factor H), varies by about 2 % over the last 50 steps, and extrapolating c
//! linearly from two predictions L steps apart to the cut-off was off by −0.08…−0.21 km for
//! L = 13, −0.14…−0.49 km for L = 18 and −0.22…−0.75 km for L = 22 (offline, over all phases
//! of the slicing). With the kernel's predictor, the cut-off a step of the
//! last 22 before the reference cut-off would take (vacuum apogee within 50 km of the target)
//! reaches, by [`predict`], 399.879–399.940 km: errors −60 to −121 m, −106 m at the cut-off
//! (`host-sim/tests/coast.rs`); the flown apogee is 399.896 km. Known limit: at a near-level,
//! high-q burnout (`thr=30`, `thr=31`) the Δ_g guesses converge over many predictions and the
//! cut-off comes late (missed apogee, reported as such).
//!
//! # Cut-off predicate ([`CoastPredictor::cutoff`]; [`cutoff`] is the direct reference)
//!
//! Armed from rocket ignition (pull-up with the rocket lit, or orbit insertion). The vacuum apogee
//! of the state (the Kepler apogee, no drag) is computed every step; only when it is at or above
//! `h_target − ` [`CUTOFF_CONFIRM_BAND_M`] is the Δ model evaluated (below that neither
//! predicate can hold, the drag only lowers the apogee), and the cut-off fires when the
//! predicted post-drag apogee is at or above the target:
//!
//! ```text
//! reached = r_a,vac − R_E ≥ h_target  ∧  h_a,pred = h_a,vac − Δ(t) ≥ h_target
//! ```
//!
//! (`h_a,pred` is the vacuum apogee below the band, and `−∞` before a consistent prediction.)
//! A closed form: each step costs the Kepler apogee, V\* and φ, plus the predictor's slice.
//!
//! The kernel decides step k with the predictor as it stood after step k − 1, then advances it
//! ([`CoastPredictor::step`]). The host (`host_sim::mission::flight`) keeps a mirror of the
//! kernel's predictor, advanced with the kernel's own input on every step the kernel advances
//! its own (so it holds the same bits, also for a kernel behind a link), and locates the
//! cut-off inside step k with [`CoastPredictor::cutoff`] at the fractional tick `k + f` (a
//! closed form: its Illinois bracket no longer integrates coasts). The kernel's own phase
//! transition confirms it at tick k + 1 with [`Cutoff::confirmed`], the same Δ model against
//! `h_target − ` [`CUTOFF_CONFIRM_BAND_M`]: the coasting state's vacuum apogee has lost only
//! a step's drag and its Δ is a fraction of a step further along, and the dead band makes that
//! tick confirm it. A tick-level cut-off the band fires early costs at most that band of apogee.
//!
//! Totality: any input (NaN, inf) gives a finite, NaN or `−∞` prediction and a `false`
//! predicate for NaN and `−∞`; no allocation, no panic, fixed iteration bounds (at most
//! [`PREDICTOR_BUDGET_PER_STEP`] passes per step, [`COAST_MAX_STEPS`] RK4 steps per
//! prediction); a prediction that falls back (Kepler apogee below the exit), reaches the
//! ground or exceeds its bound clears the completed ones, so the cut-off cannot fire until a
//! new one completes.

use crate::config::{GuidanceConfig, LawParameters};
use crate::io::NavInput;
use crate::math;
use crate::model::{
    rates_with_trig, AeroCoefficients, AeroTable, FlightCondition, ForceModel, GammaTrig,
};
use crate::orbit;
use crate::table::Cursor;

/// Shortest integration step of the coast predictor, s (the fixed step it had before the
/// step adapted to the density, issue 12).
pub const COAST_STEP_S: f64 = 2.0;
/// Height above the exit altitude over which the predictor's density falls linearly to zero, m
/// (module docs, "Above the exit"); a predicted coast ends at the exit plus this height.
pub const COAST_TAPER_M: f64 = 5_000.0;
/// Longest integration step of the coast predictor, s.
pub const COAST_MAX_STEP_S: f64 = 32.0;
/// Steps per density e-folding along the predicted coast ([`coast_step_s`]).
pub const COAST_STEPS_PER_E_FOLD: f64 = 4.0;
/// Largest number of predictor steps (bound on the predicted coast: ≥ 1024 s).
pub const COAST_MAX_STEPS: u32 = 512;
/// Lowest altitude of the predictor's standard profiles, m.
pub const STD_PROFILE_BASE_M: f64 = 20_000.0;
/// Altitude spacing of the predictor's standard profiles, m.
pub const STD_PROFILE_STEP_M: f64 = 1_000.0;

/// US76 `ln(ρ / 1 kg·m⁻³)` at 20, 21, …, 120 km, the shape of the predictor's density profile
/// (generated from `host_sim::physics::atmosphere::us76`, which a host test checks it against).
pub const STD_LN_DENSITY: [f64; 101] = [
    -2.420132, -2.580781, -2.740938, -2.900318, -3.058930, -3.216781, -3.373877, -3.530225,
    -3.685832, -3.840706, -3.994852, -4.148277, -4.300989, -4.459077, -4.616494, -4.772007,
    -4.925662, -5.077502, -5.227569, -5.375902, -5.522542, -5.667526, -5.810890, -5.952669,
    -6.092899, -6.231612, -6.368839, -6.504613, -6.632627, -6.756949, -6.881232, -7.005477,
    -7.123903, -7.239170, -7.355600, -7.473215, -7.592041, -7.712104, -7.833429, -7.956044,
    -8.079978, -8.205259, -8.331918, -8.459985, -8.589492, -8.720473, -8.852963, -8.986997,
    -9.122611, -9.259844, -9.398737, -9.539329, -9.682375, -9.829793, -9.978529, -10.128606,
    -10.280050, -10.432886, -10.587139, -10.742839, -10.900011, -11.058685, -11.218890, -11.380657,
    -11.544017, -11.709001, -11.875644, -12.053493, -12.231342, -12.409191, -12.587040, -12.766442,
    -12.945845, -13.125247, -13.304649, -13.484051, -13.666164, -13.848277, -14.030389, -14.212502,
    -14.394615, -14.569927, -14.745238, -14.920550, -15.095861, -15.271173, -15.446484, -15.621796,
    -15.797107, -15.972419, -16.147730, -16.295185, -16.442639, -16.590093, -16.737547, -16.885002,
    -17.032456, -17.179910, -17.327365, -17.474819, -17.622273,
];

/// US76 speed of sound at 20, 21, …, 120 km (m/s), the shape of the predictor's Mach profile
/// (checked against `host_sim::physics::atmosphere::us76` by a host test).
pub const STD_SPEED_OF_SOUND_M_S: [f64; 101] = [
    295.07, 295.70, 296.38, 297.05, 297.72, 298.39, 299.06, 299.72, 300.39, 301.05, 301.71, 302.37,
    303.02, 304.67, 306.49, 308.30, 310.10, 311.89, 313.67, 315.43, 317.19, 318.94, 320.67, 322.40,
    324.12, 325.82, 327.52, 329.21, 329.80, 329.80, 329.80, 329.80, 328.81, 327.12, 325.43, 323.72,
    322.01, 320.29, 318.56, 316.82, 315.07, 313.32, 311.55, 309.77, 307.99, 306.19, 304.39, 302.57,
    300.75, 298.91, 297.06, 295.20, 293.44, 292.10, 290.75, 289.40, 288.04, 286.67, 285.30, 283.92,
    282.54, 281.15, 279.75, 278.35, 276.94, 275.52, 274.10, 274.15, 274.20, 274.25, 274.30, 274.70,
    275.10, 275.51, 275.91, 276.31, 277.59, 278.88, 280.18, 281.48, 282.79, 286.31, 289.88, 293.50,
    297.15, 300.86, 304.61, 308.40, 312.25, 316.14, 320.08, 327.29, 334.65, 342.19, 349.89, 357.77,
    365.83, 374.06, 382.49, 391.10, 399.90,
];

/// [`STD_LN_DENSITY`] at altitude `h_m` (m), piecewise linear, clamped outside 20–120 km.
pub fn std_ln_density(h_m: f64) -> f64 {
    std_profile(&STD_LN_DENSITY, h_m)
}

/// [`STD_SPEED_OF_SOUND_M_S`] at altitude `h_m` (m), piecewise linear, clamped outside
/// 20–120 km.
pub fn std_speed_of_sound_m_s(h_m: f64) -> f64 {
    std_profile(&STD_SPEED_OF_SOUND_M_S, h_m)
}

/// A 1-km profile from 20 km at `h_m` (m), piecewise linear, clamped.
fn std_profile(table: &[f64; 101], h_m: f64) -> f64 {
    let x = (h_m - STD_PROFILE_BASE_M) / STD_PROFILE_STEP_M;
    let last = table.len() - 1;
    let x = if x.is_nan() || x < 0.0 {
        0.0
    } else if x > last as f64 {
        last as f64
    } else {
        x
    };
    let i = x as usize;
    let lo = table.get(i).copied().unwrap_or(1.0);
    let hi = table.get(i + 1).copied().unwrap_or(lo);
    lo + (hi - lo) * (x - i as f64)
}

/// The predictor's step at altitude `h_m` (m), climb rate `h_dot_m_s` (m/s) and a bound
/// `h_ddot_m_s2` (m/s²) on the climb rate's change: the time over which the density changes by
/// 1/[`COAST_STEPS_PER_E_FOLD`] of an e-folding along the coast, clamped to
/// [[`COAST_STEP_S`], [`COAST_MAX_STEP_S`]] (s); the shortest step for a NaN.
///
/// ```text
/// k = |d lnρ_std/dh|,  Δlnρ(Δt) ≤ k·(|ḣ|·Δt + ½|ḧ|·Δt²) = 1/N
/// Δt = clamp(2/(N·(k|ḣ| + sqrt((k|ḣ|)² + 2k|ḧ|/N))), Δt_min, Δt_max)
/// ```
///
/// The drag, the only force of the coast that is not Kepler's, varies as ρ(h(t)); its time
/// scale is the density scale height over the climb rate, H/|ḣ| (≈ 14 s at the reference
/// burnout, where Δt ≈ 3.5 s; the old fixed step was 2 s), and the ḧ term keeps the step short
/// where the climb rate is about to change (a level or descending start: ḣ ≈ 0 but γ̇ ≠ 0).
/// Above the dense layers the time scale grows to minutes and the motion is nearly Keplerian
/// (period ≈ 90 min), where RK4's error at 32 s is far below a metre. The measured effect on
/// the flown apogee is in `docs/model.md` (coast predictor).
pub fn coast_step_s(h_m: f64, h_dot_m_s: f64, h_ddot_m_s2: f64) -> f64 {
    coast_step_with(
        h_m,
        h_dot_m_s,
        h_ddot_m_s2,
        COAST_STEPS_PER_E_FOLD,
        COAST_MAX_STEP_S,
    )
}

/// [`coast_step_s`] with `steps_per_e_fold` steps per density e-folding (the sliced predictor's
/// [`SLICED_STEPS_PER_E_FOLD`]), s.
fn coast_step_with(
    h_m: f64,
    h_dot_m_s: f64,
    h_ddot_m_s2: f64,
    steps_per_e_fold: f64,
    max_step_s: f64,
) -> f64 {
    let x = (h_m - STD_PROFILE_BASE_M) / STD_PROFILE_STEP_M;
    let last = STD_LN_DENSITY.len() - 2;
    let i = if x.is_nan() || x < 0.0 {
        0
    } else if x > last as f64 {
        last
    } else {
        x as usize
    };
    let lo = STD_LN_DENSITY.get(i).copied().unwrap_or(0.0);
    let hi = STD_LN_DENSITY.get(i + 1).copied().unwrap_or(lo);
    let k = (hi - lo).abs() / STD_PROFILE_STEP_M;
    let n = steps_per_e_fold;
    // e-foldings per second along the coast, and per second² of the climb rate's change.
    let b = k * h_dot_m_s.abs();
    let a = k * h_ddot_m_s2.abs();
    let dt = 2.0 / (n * (b + math::sqrt(b * b + 2.0 * a / n)));
    if dt.is_nan() || dt < COAST_STEP_S {
        COAST_STEP_S
    } else if dt > max_step_s {
        max_step_s
    } else {
        dt
    }
}

/// Dead band of the kernel's cut-off confirmation below the target apogee, m (module docs).
pub const CUTOFF_CONFIRM_BAND_M: f64 = 50.0;

/// The coast attitude: α = 0 clamped to the law's α limits, rad.
pub fn coast_alpha_rad(law: &LawParameters) -> f64 {
    let (lo, hi) = (law.alpha_min_rad, law.alpha_max_rad);
    if 0.0 < lo {
        lo
    } else if 0.0 > hi {
        hi
    } else {
        0.0
    }
}

/// Result of [`predict`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoastPrediction {
    /// Predicted apogee altitude after the atmospheric coast (Kepler apogee of the state at the
    /// exit), m; when the exit is not reached, the last predicted altitude (below the exit), or
    /// `−∞` if the predicted state is not a number (module docs).
    pub apogee_altitude_m: f64,
    /// Predicted velocity lost to drag, ∫D/m dt, m/s.
    pub drag_loss_m_s: f64,
    /// Predicted duration of the atmospheric coast, s.
    pub coast_time_s: f64,
    /// True if the predicted coast reached the exit altitude.
    pub exit_reached: bool,
}

/// Predicted coast state (V, γ, h).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Y {
    v: f64,
    g: f64,
    h: f64,
}

/// The anchors of a predicted coast at its start (module docs): the measured density ρ0
/// (kg/m³), the standard `ln ρ` there, the ratio of the measured to the standard speed of sound
/// [-], and the mass (kg, constant along the coast).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Env {
    rho0: f64,
    ln0: f64,
    a_ratio: f64,
    mass_kg: f64,
}

impl Env {
    /// The anchors of a coast from `nav`.
    fn of(nav: &NavInput) -> Self {
        let v0 = nav.speed_m_s;
        let rho0 = 2.0 * nav.q_pa / (v0 * v0);
        let ln0 = std_ln_density(nav.altitude_m);
        let a0 = if nav.mach > 1e-6 {
            v0 / nav.mach
        } else {
            300.0
        };
        let a_ratio = a0 / std_speed_of_sound_m_s(nav.altitude_m);
        Env {
            rho0,
            ln0,
            a_ratio,
            mass_kg: nav.mass_kg,
        }
    }
}

/// Height of the density taper above the exit, m: [`COAST_TAPER_M`] when the exit is at or
/// above the top of the standard profile (120 km, where the profile is clamped and the density
/// is 2·10⁻⁸ kg/m³), 0 below it (module docs, "Above the exit": a lower exit is the end of the
/// host's drag, so the predictor stops there as before).
fn taper_height_m(cfg: &GuidanceConfig) -> f64 {
    let top = STD_PROFILE_BASE_M + STD_PROFILE_STEP_M * (STD_LN_DENSITY.len() - 1) as f64;
    if cfg.law.coast_exit_altitude_m >= top {
        COAST_TAPER_M
    } else {
        0.0
    }
}

/// The density factor above the exit altitude h_exit (module docs, "Above the exit"): 1 below
/// it, falling linearly to 0 at `h_exit + ` [`taper_height_m`], 0 above [-]; 1 everywhere
/// without a taper.
fn exit_taper(h_m: f64, cfg: &GuidanceConfig) -> f64 {
    let width = taper_height_m(cfg);
    if !(width > 0.0) {
        return 1.0;
    }
    let x = (h_m - cfg.law.coast_exit_altitude_m) / width;
    if x >= 1.0 {
        0.0
    } else if x > 0.0 {
        1.0 - x
    } else {
        1.0
    }
}

/// The altitude at which a predicted coast ends, m: the exit altitude plus the taper height
/// (module docs, "Above the exit").
fn prediction_end_m(cfg: &GuidanceConfig) -> f64 {
    cfg.law.coast_exit_altitude_m + taper_height_m(cfg)
}

/// The coast's rates (V̇ m/s², γ̇ rad/s, ḣ m/s) at `y`, and the drag deceleration D/m (m/s²)
/// (module docs: the onboard aero table at the coast α `alpha_rad`, the standard profiles
/// anchored by `env`).
fn coast_rates(
    env: &Env,
    y: &Y,
    cursor: &mut Cursor,
    cfg: &GuidanceConfig,
    aero: &AeroTable,
    alpha: CoastAlpha,
) -> (Y, f64) {
    coast_rates_trig(env, y, GammaTrig::of(y.g), cursor, cfg, aero, alpha)
}

/// The coast's angle of attack with its sine and cosine (`math::sin_cos`, taken once per
/// prediction call instead of once per RK4 stage: the same bits as `model::rates_with` taking them).
#[derive(Debug, Clone, Copy)]
struct CoastAlpha {
    rad: f64,
    sin: f64,
    cos: f64,
}

impl CoastAlpha {
    fn of(law: &LawParameters) -> Self {
        let rad = coast_alpha_rad(law);
        let (sin, cos) = math::sin_cos(rad);
        Self { rad, sin, cos }
    }
}

/// [`coast_rates`] with sin γ and cos γ of `y` given (`trig`, [`GammaTrig::of`]`(y.g)`: the
/// same bits).
fn coast_rates_trig(
    env: &Env,
    y: &Y,
    trig: GammaTrig,
    cursor: &mut Cursor,
    cfg: &GuidanceConfig,
    aero: &AeroTable,
    alpha: CoastAlpha,
) -> (Y, f64) {
    let planet = cfg.planet;
    let rho = env.rho0 * math::exp(std_ln_density(y.h) - env.ln0) * exit_taper(y.h, cfg);
    let q = 0.5 * rho * y.v * y.v;
    let a = env.a_ratio * std_speed_of_sound_m_s(y.h);
    let row = aero.lookup(cursor, y.v / a).values;
    let fc = FlightCondition {
        speed_m_s: y.v,
        gamma_rad: y.g,
        radius_m: planet.radius_m + y.h,
        mass_kg: env.mass_kg,
        q_pa: q,
        mu_m3_s2: planet.mu_m3_s2,
        omega_rad_s: planet.omega_rad_s,
    };
    let mut aero_c = AeroCoefficients::from_row(row);
    aero_c.cd0 += cfg.vehicle.coast_cd0_increment;
    let fm = ForceModel {
        aero: aero_c,
        reference_area_m2: cfg.vehicle.reference_area_m2,
        ab_full_thrust_n: 0.0,
        rocket_thrust_n: 0.0,
    };
    // sin γ once for the rates and ḣ (the same bits as computing it twice).
    let r = rates_with_trig(&fc, &fm, alpha.rad, 0.0, trig, alpha.sin, alpha.cos);
    let h_dot = y.v * trig.sin;
    let dy = Y {
        v: r.v_dot_m_s2,
        g: r.gamma_dot_rad_s,
        h: h_dot,
    };
    (dy, r.drag_n / env.mass_kg)
}

/// Predict the unpowered coast from `nav` to the exit altitude (module docs); `cfg` gives the
/// planet, the reference area, the α limits and the exit altitude, `aero` the onboard table.
pub fn predict(nav: &NavInput, cfg: &GuidanceConfig, aero: &AeroTable) -> CoastPrediction {
    let planet = cfg.planet;
    let law = cfg.law;
    let exit = prediction_end_m(cfg);
    let alpha = CoastAlpha::of(&law);
    let v0 = nav.speed_m_s;
    let h0 = nav.altitude_m;
    let env = Env::of(nav);
    let mut cursor = Cursor::new();
    let mut f = |y: &Y| coast_rates(&env, y, &mut cursor, cfg, aero, alpha);
    let add = |y: &Y, k: &Y, s: f64| Y {
        v: y.v + s * k.v,
        g: y.g + s * k.g,
        h: y.h + s * k.h,
    };
    let mut y = Y {
        v: v0,
        g: nav.gamma_rad,
        h: h0,
    };
    let mut loss = 0.0;
    let mut time = 0.0;
    let mut exit_reached = y.h >= exit;
    let mut n = 0;
    while !exit_reached && n < COAST_MAX_STEPS {
        // Falls back: its Kepler apogee is below the exit (NaN stops too).
        let ra = orbit::apogee_radius_m(
            y.v,
            y.g,
            planet.radius_m + y.h,
            planet.omega_rad_s,
            planet.mu_m3_s2,
        );
        if !(ra - planet.radius_m >= exit) {
            break;
        }
        let (k1, d1) = f(&y);
        // The step from the first stage (no extra evaluation): ḣ, and |ḧ| ≤ |V·γ̇| + |V̇|
        // (ḧ = V̇·sinγ + V·cosγ·γ̇).
        let dt = coast_step_s(y.h, k1.h, (y.v * k1.g).abs() + k1.v.abs());
        let (k2, d2) = f(&add(&y, &k1, 0.5 * dt));
        let (k3, d3) = f(&add(&y, &k2, 0.5 * dt));
        let (k4, d4) = f(&add(&y, &k3, dt));
        let sum = add(&add(&add(&k1, &k2, 2.0), &k3, 2.0), &k4, 1.0);
        y = add(&y, &sum, dt / 6.0);
        loss += (dt / 6.0) * (d1 + 2.0 * d2 + 2.0 * d3 + d4);
        n += 1;
        time += dt;
        exit_reached = y.h >= exit;
    }
    let ra = orbit::apogee_radius_m(
        y.v,
        y.g,
        planet.radius_m + y.h,
        planet.omega_rad_s,
        planet.mu_m3_s2,
    );
    // A coast that does not leave the atmosphere within the bound reports the last altitude
    // (below the exit), or −∞ when the state has turned NaN (`y.h ≥ exit` would have reached
    // the exit, so this is the only other case): never an apogee at or above any target.
    let apogee = if exit_reached {
        ra - planet.radius_m
    } else if y.h < exit {
        y.h
    } else {
        f64::NEG_INFINITY
    };
    CoastPrediction {
        apogee_altitude_m: apogee,
        drag_loss_m_s: loss,
        coast_time_s: time,
        exit_reached,
    }
}

/// The cut-off predicate at one navigation state (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cutoff {
    /// Vacuum (Kepler) apogee altitude of the state, m.
    pub vacuum_apogee_altitude_m: f64,
    /// Predicted post-drag apogee altitude, m: the [`predict`] result when the vacuum apogee is
    /// within [`CUTOFF_CONFIRM_BAND_M`] of the target or above it (`−∞` if that coast does not
    /// reach the exit), else the vacuum apogee (the predictor is not run).
    pub predicted_apogee_altitude_m: f64,
    /// Target orbit altitude, m.
    pub target_altitude_m: f64,
}

impl Cutoff {
    /// The cut-off condition: vacuum and predicted apogee both at or above the target.
    pub fn reached(&self) -> bool {
        self.vacuum_apogee_altitude_m >= self.target_altitude_m
            && self.predicted_apogee_altitude_m >= self.target_altitude_m
    }
    /// The kernel's confirmation: as [`Cutoff::reached`] with the target lowered by
    /// [`CUTOFF_CONFIRM_BAND_M`].
    pub fn confirmed(&self) -> bool {
        let t = self.target_altitude_m - CUTOFF_CONFIRM_BAND_M;
        self.vacuum_apogee_altitude_m >= t && self.predicted_apogee_altitude_m >= t
    }
}

/// The direct cut-off predicate at `nav`, integrating the whole coast with [`predict`] when
/// the vacuum apogee is within [`CUTOFF_CONFIRM_BAND_M`] of the target or above it: the
/// reference the kernel's sliced [`CoastPredictor::cutoff`] is measured against (module docs);
/// the kernel no longer calls it (2.15 M Thumb-2 instructions per call).
pub fn cutoff(nav: &NavInput, cfg: &GuidanceConfig, aero: &AeroTable) -> Cutoff {
    let planet = cfg.planet;
    let target = cfg.law.target_orbit_altitude_m;
    let vac = orbit::apogee_radius_m(
        nav.speed_m_s,
        nav.gamma_rad,
        planet.radius_m + nav.altitude_m,
        planet.omega_rad_s,
        planet.mu_m3_s2,
    ) - planet.radius_m;
    let predicted = if vac >= target - CUTOFF_CONFIRM_BAND_M {
        // A coast that does not leave the atmosphere is never a cut-off, even for a target
        // below the exit altitude (where its last altitude could be above the target).
        let p = predict(nav, cfg, aero);
        if p.exit_reached {
            p.apogee_altitude_m
        } else {
            f64::NEG_INFINITY
        }
    } else {
        vac
    };
    Cutoff {
        vacuum_apogee_altitude_m: vac,
        predicted_apogee_altitude_m: predicted,
        target_altitude_m: target,
    }
}

/// Steps per density e-folding of the sliced onboard predictor ([`CoastPredictor`]). Measured
/// on the reference flight (the last 60 steps before the cut-off, V* start states) against
/// [`predict`] (4 per e-fold, 40–41 RK4 steps): 2 per e-fold (20–21 steps) within 14 m of its
/// apogee, 1 per e-fold (12–14 steps) within 41 m.
pub const SLICED_STEPS_PER_E_FOLD: f64 = 1.0;
/// Longest RK4 step of the sliced predictor, s.
pub const SLICED_MAX_STEP_S: f64 = 64.0;
/// Work budget of the sliced predictor per kernel step, in half force evaluations (module docs:
/// one RK4 stage costs 2, an RK4 step boundary — exit and fall-back test, step length — 1, the
/// start of a prediction 1). Seven: at most three stages per step, about 11,500 Thumb-2
/// instructions each on the M4F.
pub const PREDICTOR_BUDGET_PER_STEP: u32 = 7;
/// Budget units of one RK4 stage (a force evaluation).
const EVAL_COST: u32 = 2;
/// Budget units of an RK4 step boundary (exit and fall-back test on the Kepler apogee, the
/// completion of a prediction, the step length).
const BOUNDARY_COST: u32 = 1;
/// Budget units of the start of a prediction (its V* state and profile anchors).
const START_COST: u32 = 1;
/// The sliced predictor starts predictions once the vacuum apogee is at or above the target
/// less this lead, m (the reference flight: about 20 s, 100 steps, before the cut-off).
pub const PREDICTOR_LEAD_M: f64 = 300_000.0;
/// Relative tolerance of a self-consistent prediction ([`DeltaSample::consistent`]) [-].
pub const CONSISTENT_REL: f64 = 0.25;
/// Absolute tolerance of a self-consistent prediction, m.
pub const CONSISTENT_ABS_M: f64 = 5_000.0;
/// What a prediction that falls back adds to twice the V* guess Δ_g, m.
pub const GUESS_RAISE_M: f64 = 50_000.0;
/// Largest V* guess Δ_g, m.
pub const GUESS_MAX_M: f64 = 1_000_000.0;
/// Floor of sin γ in the drag-loss scale φ of the Δ model (module docs) [-].
pub const SIN_GAMMA_FLOOR: f64 = 0.01;
/// Bound of the Δ model's extrapolation, in units of the spacing of its two predictions [-].
pub const DELTA_EXTRAPOLATION_MAX: f64 = 4.0;

/// `y + s·k`.
fn add(y: &Y, k: &Y, s: f64) -> Y {
    Y {
        v: y.v + s * k.v,
        g: y.g + s * k.g,
        h: y.h + s * k.h,
    }
}

/// The relative speed (m/s) at flight-path angle γ (`sin_gamma`, `cos_gamma` [-]) and radius
/// `radius_m` (m) whose Kepler apogee radius is `apogee_radius_m` (m), with the Earth rotation
/// `omega_rad_s` (rad/s) and `mu_m3_s2` (m³/s²): the inverse in V of
/// [`orbit::apogee_radius_m`] (module docs); NaN where there is none.
///
/// ```text
/// v_r = V sinγ, v_t = V cosγ + ωr;  at apogee v_a = r·v_t/r_a and the energy is conserved:
/// (k cos²γ − sin²γ)·V² + 2k·cosγ·ωr·V + k(ωr)² − C = 0,
/// k = (r/r_a)² − 1,  C = 2μ(r − r_a)/(r·r_a)
/// ```
pub fn speed_for_apogee_m_s(
    sin_gamma: f64,
    cos_gamma: f64,
    radius_m: f64,
    apogee_radius_m: f64,
    omega_rad_s: f64,
    mu_m3_s2: f64,
) -> f64 {
    let (sg, cg) = (sin_gamma, cos_gamma);
    let ratio = radius_m / apogee_radius_m;
    let k = ratio * ratio - 1.0;
    let c = 2.0 * mu_m3_s2 * (radius_m - apogee_radius_m) / (radius_m * apogee_radius_m);
    let wr = omega_rad_s * radius_m;
    let a = k * cg * cg - sg * sg;
    let b = 2.0 * k * cg * wr;
    let cc = k * wr * wr - c;
    let disc = b * b - 4.0 * a * cc;
    if !(disc >= 0.0) || !(a < 0.0) {
        return f64::NAN;
    }
    (-b - math::sqrt(disc)) / (2.0 * a)
}

/// One completed prediction of the Δ model (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeltaSample {
    /// Tick of the navigation input the prediction started from.
    pub tick: u64,
    /// `c = Δ/φ` of its V* start state, m per unit of φ (φ in m/s per m², module docs).
    pub ratio: f64,
    /// Δ = vacuum − predicted apogee of its V* start state, m.
    pub delta_m: f64,
    /// The guess Δ_g its V* start state aimed for (vacuum apogee `h_target + Δ_g`), m.
    pub guess_m: f64,
}

impl DeltaSample {
    /// True if the prediction is self-consistent: its Δ within [`CONSISTENT_REL`]·|Δ| (or
    /// [`CONSISTENT_ABS_M`]) of the guess its start state aimed for, so that its start state is
    /// close to the state a cut-off would have (module docs). Only such samples set the Δ model.
    pub fn consistent(&self) -> bool {
        let tol = CONSISTENT_REL * self.delta_m.abs();
        let tol = if tol > CONSISTENT_ABS_M {
            tol
        } else {
            CONSISTENT_ABS_M
        };
        (self.delta_m - self.guess_m).abs() <= tol
    }
}

/// The in-progress prediction of [`CoastPredictor`] (fixed size).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Run {
    /// Start tick.
    tick: u64,
    /// Vacuum apogee altitude of the V* start state (`h_target + Δ_g`), m.
    vacuum_m: f64,
    /// Drag-loss scale φ of the start state.
    phi: f64,
    /// Anchors of the coast.
    env: Env,
    /// State at the start of the current RK4 step.
    y0: Y,
    /// Weighted stage sum k1 + 2k2 + 2k3 so far.
    acc: Y,
    /// The last stage's rates.
    k: Y,
    /// Step length of the current RK4 step, s.
    dt: f64,
    /// Next stage, 0–3.
    stage: u8,
    /// RK4 steps completed.
    steps: u32,
    /// Aero lookup cursor.
    cursor: Cursor,
}

/// What the predictor needs of one navigation input: sin γ, cos γ and the vacuum apogee.
#[derive(Debug, Clone, Copy)]
struct Sight {
    trig: GammaTrig,
    vacuum_m: f64,
}

impl Sight {
    fn of(nav: &NavInput, cfg: &GuidanceConfig) -> Self {
        Self::with_trig(nav, GammaTrig::of(nav.gamma_rad), cfg)
    }
    /// [`Sight::of`] with `trig` = [`GammaTrig::of`]`(nav.gamma_rad)` given.
    fn with_trig(nav: &NavInput, trig: GammaTrig, cfg: &GuidanceConfig) -> Self {
        let planet = cfg.planet;
        let vacuum_m = orbit::apogee_radius_trig_m(
            nav.speed_m_s,
            trig.sin,
            trig.cos,
            planet.radius_m + nav.altitude_m,
            planet.omega_rad_s,
            planet.mu_m3_s2,
        ) - planet.radius_m;
        Self { trig, vacuum_m }
    }
}

/// The onboard coast predictor, time-sliced (module docs, "Sliced predictor"): a bounded
/// budget of RK4 work per kernel step ([`PREDICTOR_BUDGET_PER_STEP`]), the in-progress
/// prediction and the last two completed ones kept in this fixed-size state (no allocation).
/// The kernel owns one; the host mirrors it, advanced with the same inputs (same bits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoastPredictor {
    run: Option<Run>,
    newest: Option<DeltaSample>,
    older: Option<DeltaSample>,
    /// Δ_g, m: the guess the next V* start state aims for (module docs).
    guess_m: f64,
    /// The guess of the newest completed prediction when its Δ came out below it (too high), m.
    high_m: Option<f64>,
    /// The aero-table cursor of the last prediction, the next one's start (a lookup finds the
    /// same bracket from any cursor, [`crate::table::Table1::lookup`], except at a Mach number
    /// exactly on a breakpoint, which closes both brackets beside it: a cursor from above takes
    /// the upper one (the breakpoint's row), one from below the lower (its row as `y₀ + 1·(y₁ −
    /// y₀)`, within an ulp). The cursor is state like the rest, so every run, the host's mirror
    /// and the target agree; before, each prediction started from the table's first bracket.)
    cursor: Cursor,
}

impl Default for CoastPredictor {
    fn default() -> Self {
        Self::new()
    }
}

impl CoastPredictor {
    /// No prediction yet.
    pub const fn new() -> Self {
        Self {
            run: None,
            newest: None,
            older: None,
            guess_m: 0.0,
            high_m: None,
            cursor: Cursor::new(),
        }
    }

    /// The newest completed prediction (`None` before the first, or after one that did not
    /// reach the exit).
    pub fn newest(&self) -> Option<DeltaSample> {
        self.newest
    }

    /// The completed prediction before [`CoastPredictor::newest`].
    pub fn older(&self) -> Option<DeltaSample> {
        self.older
    }

    /// True while a prediction is in progress.
    pub fn running(&self) -> bool {
        self.run.is_some()
    }

    /// Δ_g, the apogee drop the V* start states aim for, m: the newest completed Δ, 0 before
    /// the first; a prediction that falls back raises it to `2·Δ_g + ` [`GUESS_RAISE_M`]
    /// (at most [`GUESS_MAX_M`]), so that a heavier drag than guessed is found.
    fn guess_m(&self) -> f64 {
        self.guess_m
    }

    /// A prediction fell back (or exceeded its bound): no completed prediction is trusted, and
    /// the next one aims higher: midway to the smallest guess known too high, else
    /// `2·Δ_g + ` [`GUESS_RAISE_M`] (at most [`GUESS_MAX_M`]).
    fn fell_back(&mut self, guess_m: f64) {
        self.set(None);
        self.older = None;
        self.newest = None;
        let g = match self.high_m {
            Some(h) if h > guess_m => 0.5 * (guess_m + h),
            _ => 2.0 * guess_m + GUESS_RAISE_M,
        };
        self.guess_m = if g.is_nan() || g > GUESS_MAX_M {
            GUESS_MAX_M
        } else {
            g
        };
    }

    /// The next guess after a completed prediction `s` (module docs): its Δ (the fixed point
    /// Δ_g = Δ(Δ_g) is what the guesses converge to); a guess whose Δ came out below it is
    /// remembered as too high (for [`CoastPredictor::fell_back`]), a self-consistent one clears
    /// it.
    fn next_guess(&mut self, s: &DeltaSample) {
        self.high_m = if !s.consistent() && s.delta_m < s.guess_m {
            Some(s.guess_m)
        } else {
            None
        };
        let g = s.delta_m;
        self.guess_m = if g.is_nan() || g < 0.0 {
            0.0
        } else if g > GUESS_MAX_M {
            GUESS_MAX_M
        } else {
            g
        };
    }

    /// The V* state of `nav` (module docs): its speed replaced by the speed whose vacuum apogee
    /// is `h_target + Δ_g`, q and Mach scaled with it (the same density and speed of sound),
    /// with its drag-loss scale φ; `None` when there is no such speed or φ is not a positive
    /// number.
    fn star(&self, nav: &NavInput, sight: &Sight, cfg: &GuidanceConfig) -> Option<(NavInput, f64)> {
        let planet = cfg.planet;
        let ra = planet.radius_m + cfg.law.target_orbit_altitude_m + self.guess_m();
        let v = speed_for_apogee_m_s(
            sight.trig.sin,
            sight.trig.cos,
            planet.radius_m + nav.altitude_m,
            ra,
            planet.omega_rad_s,
            planet.mu_m3_s2,
        );
        if !(v.is_finite() && v > 0.0 && nav.speed_m_s > 0.0) {
            return None;
        }
        let s = v / nav.speed_m_s;
        let mut n = *nav;
        n.speed_m_s = v;
        n.q_pa = nav.q_pa * s * s;
        n.mach = nav.mach * s;
        let phi = phi_of(&n, sight.trig.sin);
        if !(phi.is_finite() && phi > 0.0) {
            return None;
        }
        Some((n, phi))
    }

    /// The Δ model at `nav` and (fractional) tick `tick`: `c(t)·φ(V*)`, m (module docs);
    /// `None` without a completed prediction (the cut-off then never fires), NaN for a state
    /// without a V* state.
    fn delta_with(
        &self,
        nav: &NavInput,
        sight: &Sight,
        tick: f64,
        cfg: &GuidanceConfig,
    ) -> Option<f64> {
        let b = self.newest.filter(DeltaSample::consistent)?;
        let c = match self.older.filter(DeltaSample::consistent) {
            Some(a) if b.tick > a.tick => {
                let span = (b.tick - a.tick) as f64;
                let x = (tick - b.tick as f64) / span;
                let x = if x.is_nan() || x < 0.0 {
                    0.0
                } else if x > DELTA_EXTRAPOLATION_MAX {
                    DELTA_EXTRAPOLATION_MAX
                } else {
                    x
                };
                b.ratio + (b.ratio - a.ratio) * x
            }
            _ => b.ratio,
        };
        Some(match self.star(nav, sight, cfg) {
            Some((_, phi)) => c * phi,
            None => f64::NAN,
        })
    }

    /// The Δ model at `nav` and (fractional) tick `tick`, m (module docs); `None` before the
    /// first completed prediction.
    pub fn delta_m(&self, nav: &NavInput, tick: f64, cfg: &GuidanceConfig) -> Option<f64> {
        self.delta_with(nav, &Sight::of(nav, cfg), tick, cfg)
    }

    fn cutoff_with(
        &self,
        nav: &NavInput,
        sight: &Sight,
        tick: f64,
        cfg: &GuidanceConfig,
    ) -> Cutoff {
        let target = cfg.law.target_orbit_altitude_m;
        let vac = sight.vacuum_m;
        let predicted = if vac >= target - CUTOFF_CONFIRM_BAND_M {
            match self.delta_with(nav, sight, tick, cfg) {
                Some(d) => vac - d,
                None => f64::NEG_INFINITY,
            }
        } else {
            vac
        };
        Cutoff {
            vacuum_apogee_altitude_m: vac,
            predicted_apogee_altitude_m: predicted,
            target_altitude_m: target,
        }
    }

    /// The kernel's cut-off predicate at `nav` and (fractional) tick `tick` (module docs): the
    /// vacuum apogee, and within [`CUTOFF_CONFIRM_BAND_M`] of the target or above it the
    /// predicted apogee `vacuum − Δ` of the Δ model (`−∞` before the first completed
    /// prediction). A closed form: no coast is integrated here.
    pub fn cutoff(&self, nav: &NavInput, tick: f64, cfg: &GuidanceConfig) -> Cutoff {
        self.cutoff_with(nav, &Sight::of(nav, cfg), tick, cfg)
    }

    /// One armed kernel step at `nav` (module docs): the cut-off predicate at `nav.tick` with
    /// the Δ model as it stood ([`CoastPredictor::cutoff`]), then [`CoastPredictor::advance`].
    pub fn step(&mut self, nav: &NavInput, cfg: &GuidanceConfig, aero: &AeroTable) -> Cutoff {
        self.step_trig(nav, GammaTrig::of(nav.gamma_rad), cfg, aero)
    }

    /// [`CoastPredictor::step`] with `trig` = [`GammaTrig::of`]`(nav.gamma_rad)` given (the
    /// kernel step's, taken once for its solve and this predictor: the same bits).
    pub fn step_trig(
        &mut self,
        nav: &NavInput,
        trig: GammaTrig,
        cfg: &GuidanceConfig,
        aero: &AeroTable,
    ) -> Cutoff {
        let sight = Sight::with_trig(nav, trig, cfg);
        let c = self.cutoff_with(nav, &sight, nav.tick as f64, cfg);
        self.advance_with(nav, &sight, cfg, aero);
        c
    }

    /// Advance the predictor by one kernel step at `nav` (module docs): within the budget
    /// [`PREDICTOR_BUDGET_PER_STEP`], start a prediction from the V* state of `nav` if none is
    /// in progress and the vacuum apogee is within [`PREDICTOR_LEAD_M`] of the target, and run
    /// its RK4 stages; a prediction that reaches the exit is recorded (newest, older), one that
    /// falls back or exceeds [`COAST_MAX_STEPS`] clears both (the cut-off cannot fire until a
    /// new one completes).
    pub fn advance(&mut self, nav: &NavInput, cfg: &GuidanceConfig, aero: &AeroTable) {
        self.advance_with(nav, &Sight::of(nav, cfg), cfg, aero);
    }

    fn advance_with(
        &mut self,
        nav: &NavInput,
        sight: &Sight,
        cfg: &GuidanceConfig,
        aero: &AeroTable,
    ) {
        let planet = cfg.planet;
        let exit = prediction_end_m(cfg);
        let alpha = CoastAlpha::of(&cfg.law);
        let mut budget = PREDICTOR_BUDGET_PER_STEP;
        let mut started = false;
        // Each pass spends at least one unit: at most PREDICTOR_BUDGET_PER_STEP passes.
        for _ in 0..PREDICTOR_BUDGET_PER_STEP {
            // An RK4 stage inside a step: on the prediction in place (no copy of it out and
            // back, cost only).
            if let Some(r) = self.run.as_mut().filter(|r| r.stage != 0) {
                if budget < EVAL_COST {
                    break;
                }
                budget -= EVAL_COST;
                let frac = if r.stage == 3 { 1.0 } else { 0.5 };
                let y = add(&r.y0, &r.k, frac * r.dt);
                let (k, _) = coast_rates(&r.env, &y, &mut r.cursor, cfg, aero, alpha);
                if r.stage == 3 {
                    let sum = add(&r.acc, &k, 1.0);
                    r.y0 = add(&r.y0, &sum, r.dt / 6.0);
                    r.steps += 1;
                    r.stage = 0;
                } else {
                    r.acc = add(&r.acc, &k, 2.0);
                    r.k = k;
                    r.stage += 1;
                }
                continue;
            }
            let Some(mut r) = self.run else {
                if started
                    || budget < START_COST
                    || !(sight.vacuum_m >= cfg.law.target_orbit_altitude_m - PREDICTOR_LEAD_M)
                {
                    break;
                }
                let Some((n, phi)) = self.star(nav, sight, cfg) else {
                    break;
                };
                budget -= START_COST;
                started = true;
                let zero = Y {
                    v: 0.0,
                    g: 0.0,
                    h: 0.0,
                };
                let r = Run {
                    tick: nav.tick,
                    vacuum_m: cfg.law.target_orbit_altitude_m + self.guess_m(),
                    phi,
                    env: Env::of(&n),
                    y0: Y {
                        v: n.speed_m_s,
                        g: n.gamma_rad,
                        h: n.altitude_m,
                    },
                    acc: zero,
                    k: zero,
                    dt: 0.0,
                    stage: 0,
                    steps: 0,
                    cursor: self.cursor,
                };
                self.set(Some(r));
                continue;
            };
            // Stage 0: a step boundary.
            {
                if budget < BOUNDARY_COST + EVAL_COST {
                    break;
                }
                budget -= BOUNDARY_COST + EVAL_COST;
                // Step boundary: the exit, the fall-back test (NaN falls back), the bound.
                let trig = GammaTrig::of(r.y0.g);
                let ra = orbit::apogee_radius_trig_m(
                    r.y0.v,
                    trig.sin,
                    trig.cos,
                    planet.radius_m + r.y0.h,
                    planet.omega_rad_s,
                    planet.mu_m3_s2,
                ) - planet.radius_m;
                if r.y0.h >= exit {
                    let delta_m = r.vacuum_m - ra;
                    let ratio = delta_m / r.phi;
                    let guess_m = r.vacuum_m - cfg.law.target_orbit_altitude_m;
                    if ratio.is_finite() {
                        self.set(None);
                        let sample = DeltaSample {
                            tick: r.tick,
                            ratio,
                            delta_m,
                            guess_m,
                        };
                        self.older = self.newest;
                        self.newest = Some(sample);
                        self.next_guess(&sample);
                    } else {
                        self.fell_back(guess_m);
                    }
                    // The stage budget not spent starts the next prediction.
                    budget += EVAL_COST;
                    continue;
                }
                // Below the ground the coast has crashed (a descending start whose perigee is
                // inside the Earth): it falls back too.
                if !(ra >= exit) || !(r.y0.h >= 0.0) || r.steps >= COAST_MAX_STEPS {
                    self.fell_back(r.vacuum_m - cfg.law.target_orbit_altitude_m);
                    break;
                }
                let (k1, _) =
                    coast_rates_trig(&r.env, &r.y0, trig, &mut r.cursor, cfg, aero, alpha);
                r.dt = coast_step_with(
                    r.y0.h,
                    k1.h,
                    (r.y0.v * k1.g).abs() + k1.v.abs(),
                    SLICED_STEPS_PER_E_FOLD,
                    SLICED_MAX_STEP_S,
                );
                r.acc = k1;
                r.k = k1;
                r.stage = 1;
            }
            self.set(Some(r));
        }
    }

    /// Store the in-progress prediction (`None`: none).
    fn set(&mut self, r: Option<Run>) {
        if let Some(old) = self.run {
            self.cursor = old.cursor;
        }
        self.run = r;
    }
}

/// The drag-loss scale of the Δ model at `nav` with `sin_gamma` = sin γ (module docs):
/// `φ = q/(m·max(sin γ, ε))` (q in Pa, m in kg; the exponential-atmosphere drag loss
/// `q·S·C_D·H/(m·V·sin γ)` without the factors that vary slowly along the burn, so that no
/// measured scale height enters it), Pa/kg.
fn phi_of(nav: &NavInput, sin_gamma: f64) -> f64 {
    let sg = if sin_gamma > SIN_GAMMA_FLOOR {
        sin_gamma
    } else {
        SIN_GAMMA_FLOOR
    };
    nav.q_pa / (nav.mass_kg * sg)
}

#[cfg(test)]
mod tests;
