//! The sizing inner loop: the vehicle scale s at which the tanks hold what the mission burns.
//!
//! The reference geometry is scaled linearly by s: length `L = L_ref·s`, areas (wetted, aero
//! reference, TPS) `∝ s²`, volumes `V = V_ref·s³`, the LH2 and LOX tank volumes being fixed fractions
//! of V (the reference configuration's volumetric ratios are preserved). The tanks must hold the
//! propellant the mission actually burns plus reserves and ullage:
//!
//! ```text
//! V_LH2,req = m_LH2·(1 + r)·(1 + u)/ρ_LH2,   V_LOX,req = m_LOX·(1 + r)·(1 + u)/ρ_LOX
//! g(s) = max( (V_LH2,req/(f_LH2·V_ref))^(1/3), (V_LOX,req/(f_LOX·V_ref))^(1/3) )
//! ```
//!
//! (r reserve fraction, u ullage fraction; the masses are those of a whole mission flown with the
//! vehicle at scale s, since the aero reference area changes the trajectory). The sized vehicle is
//! the fixed point `s = g(s)`: the loop stops on the residual `F(s) = g(s) − s`, and steps on the
//! same condition written in volumes, `H(s) = v(s) − s³` with `v(s) = g(s)³` the larger of the two
//! required tank volumes over the reference one (the argument of the cube roots above):
//!
//! ```text
//! s₁ = s₀ − H(s₀)/(κ·v(s₀)/s₀ − 3·s₀²)                  (Newton with a model slope, κ = 1)
//! s_{k+1} = s_k − H(s_k)·(s_k − s_{k−1})/(H(s_k) − H(s_{k−1}))   (secant, k ≥ 1)
//! ```
//!
//! The first step models the burned propellant as proportional to the scale (`v ∝ s^κ`, κ =
//! [`PROPELLANT_SCALE_EXPONENT`]; the fixed-point step `s₁ = g(s₀)` of the loop before was κ = 0);
//! it falls back to `g(s₀)` where that slope is not negative. In volumes the cube root and the
//! available volume s³ are out of the residual: what is left to interpolate is the burned
//! propellant m(s), and the secant's error constant is smaller (on the reference design the first
//! secant step's error ratio e₃/(e₁·e₂) was ≈ 0.3 on H against ≈ 1.5 on F).
//!
//! The loop starts from `initial_scale` (or a caller-supplied s, e.g. the previous design's).
//! Every step is bounded to a factor 2 either way of s_k, and falls back to the fixed-point step
//! `s_{k+1} = g(s_k)` when it is undefined (equal residuals, non-finite values). The loop stops
//! when the flown scale meets the tanks, `|F(s_k)| ≤ tol·s_k` (`[sizing] tolerance`), after at
//! most `max_iterations` flights (at least one); the evaluation reported is the flight at that
//! s_k. A failed flight ends the loop at once (not converged). Every step is a fixed sequence of
//! IEEE operations on the flights' results, so the loop is deterministic.
//!
//! Once F has changed sign the steps are safeguarded by bisection of the bracket (below, in the
//! loop); a secant step that cuts the residual at least [`FAST_REDUCTION`]-fold is kept even when
//! the bracket has not halved (its far end can stay put while the iterates converge from one
//! side). The reference mission sizes in 5 flights (`docs/performance.md`).
//!
//! # Warm start
//!
//! [`size`] can start from a nearby design's sized vehicle instead ([`WarmStart`]: its scale
//! and the last slope of its volume residual, [`SizingEnd`]): the first flight at that scale,
//! the first step Newton's with that slope instead of the model slope (where it is finite,
//! negative and within a factor [`WARM_SLOPE_FACTOR`] of the model slope at the flight; else
//! the model slope's step), then the same secant and safeguards. The optimizer sizes its
//! finite-difference stencil and its line-search trials this way (`design::optimize`, "Warm
//! starts"): a stencil point 0.01 of a range from its base sizes in about 3 flights instead of
//! 5–6. The stopping rule is the same, so a warm-started design is sized to the same tolerance,
//! but it may converge to another s within it than a cold start would (H is not smooth below
//! ≈ 1e-5 of s: the burned propellant steps where an event moves by a guidance tick). A warm
//! start whose loop does not converge within `max_iterations` (or meets a failed flight or a
//! non-finite residual) falls back to the cold loop, whose result is returned, with the flights
//! of both counted in [`SizingEnd::flights`] ([`size_with`] without the fall-back: the warm
//! loop's own result, for the optimizer's bounded line-search trials). Without a warm start the loop is
//! the cold one bit for bit (`ssto simulate`, the goldens).
//!
//! Only the reported flight's trajectory digest is computed ([`crate::mission::flight::fly_logged`]
//! logs the guidance inputs and commands of each flight; the last flight's log is digested).

use crate::math;
use crate::mission::config::Mission;
use crate::mission::evaluate::{
    calibrated_tables, flight_setup, insert, summarize, Evaluation, Flown,
};
use crate::mission::flight::{fly_logged, StepLog};
use guidance_core::model::OnboardTables;

/// Bound of one secant step: s_{k+1} within [s_k/2, 2·s_k].
const MAX_STEP_FACTOR: f64 = 2.0;

/// The first step's model of the burned propellant, `m ∝ s^κ` [-] (module docs).
pub const PROPELLANT_SCALE_EXPONENT: f64 = 1.0;

/// A step that cuts |H| at least by this factor [-] is not bisected for a slow bracket.
pub const FAST_REDUCTION: f64 = 0.1;

/// A flight of the loop whose residual is negative (tanks larger than needed), kept as the
/// bracket's feasible end.
struct Feasible {
    s: f64,
    flown: Flown,
    log: StepLog,
}

/// A warm start of the sizing loop from a nearby design's sized vehicle (module docs, "Warm
/// start").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WarmStart {
    /// The nearby design's sized scale [-]: the first flight's s.
    pub scale: f64,
    /// Its last slope dH/ds of the volume residual [-]: the first step's slope, where it is
    /// finite, negative and within [`WARM_SLOPE_FACTOR`] of the model slope (else the model
    /// slope's step, as a cold start).
    pub slope: f64,
}

/// How a sizing loop ended: what a warm start of a neighbouring design needs, and its cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizingEnd {
    /// The sized scale s [-] (the evaluation's `vehicle_scale`).
    pub scale: f64,
    /// The loop's last estimate of dH/ds [-]: the secant slope through its last two flights
    /// (NaN after a single flight: a neighbour started from it takes the model slope).
    pub slope: f64,
    /// Flights flown [-], every attempt counted (a warm start's and its cold fall-back's; the
    /// optimizer adds a line-search trial's probes when the trial is sized after them).
    pub flights: u32,
    /// The loop converged (`|F(s)| <= tol·s`, or the bracket closed within it).
    pub converged: bool,
    /// A warm start was given and its loop's result kept (false: cold, or fell back to cold).
    pub warm: bool,
}

impl SizingEnd {
    /// The warm start this loop's result offers a neighbour: its scale and slope, when it
    /// converged at a finite positive scale.
    pub fn warm_start(&self) -> Option<WarmStart> {
        (self.converged && self.scale.is_finite() && self.scale > 0.0).then_some(WarmStart {
            scale: self.scale,
            slope: self.slope,
        })
    }
}

/// A warm start's slope is used only within this factor of the model slope (either way) [-]:
/// a slope from two flights a few ulp apart, or across a step of F, is not.
pub const WARM_SLOPE_FACTOR: f64 = 2.0;

/// Evaluate a mission with the given raw tables, optionally warm-started at scale `s0` (with
/// the model slope's first step, as from `initial_scale`).
pub fn evaluate_with(
    mission: &Mission,
    raw: &OnboardTables,
    record: bool,
    s0: Option<f64>,
) -> Evaluation {
    let tables = calibrated_tables(mission, raw);
    let s = s0.unwrap_or(mission.vehicle.initial_scale);
    sizing_loop(mission, &tables, record, s, None).0
}

/// Size and evaluate a mission: from `vehicle.initial_scale` without `warm` (the bits of
/// [`evaluate_with`] with `s0 = None`), else from the warm start; a warm start whose loop does
/// not converge (iteration bound, failed flight, non-finite residual) falls back to the cold
/// loop, whose result is returned (module docs, "Warm start").
pub fn size(
    mission: &Mission,
    raw: &OnboardTables,
    record: bool,
    warm: Option<WarmStart>,
) -> (Evaluation, SizingEnd) {
    size_with(mission, raw, record, warm, true)
}

/// [`size`] with (`fallback`) or without the cold fall-back of an unconverged warm loop;
/// without it the warm loop's own result is returned: the optimizer's line-search trials,
/// whose loop is bounded by the caller's `max_iterations` and whose unconverged sizing is a
/// failed trial (`design::optimize`, "Trials").
pub fn size_with(
    mission: &Mission,
    raw: &OnboardTables,
    record: bool,
    warm: Option<WarmStart>,
    fallback: bool,
) -> (Evaluation, SizingEnd) {
    let tables = calibrated_tables(mission, raw);
    let cold = mission.vehicle.initial_scale;
    let Some(w) = warm.filter(|w| w.scale.is_finite() && w.scale > 0.0) else {
        return sizing_loop(mission, &tables, record, cold, None);
    };
    let (ev, end) = sizing_loop(mission, &tables, record, w.scale, Some(w.slope));
    if end.converged || !fallback {
        return (ev, SizingEnd { warm: true, ..end });
    }
    let (ev, cold_end) = sizing_loop(mission, &tables, record, cold, None);
    let flights = end.flights.saturating_add(cold_end.flights);
    (
        ev,
        SizingEnd {
            flights,
            ..cold_end
        },
    )
}

/// The loop from scale `s`; the first step with the warm start's slope `warm_slope` (where it
/// is usable, [`warm_step`]) or the model slope ([`first_step`]).
fn sizing_loop(
    mission: &Mission,
    tables: &OnboardTables,
    record: bool,
    s_start: f64,
    warm_slope: Option<f64>,
) -> (Evaluation, SizingEnd) {
    let tol = mission.sizing.tolerance;
    let mut s = s_start;
    // The previous flight's (s, H(s)), for the secant.
    let mut previous: Option<(f64, f64)> = None;
    // The bracket of a sign change of F: the latest (s, F > 0) and the latest flight with F < 0.
    let mut short: Option<(f64, f64)> = None;
    let mut feasible: Option<Feasible> = None;
    // Bracket width before the previous step (for the bisection safeguard).
    let mut widths = [f64::INFINITY; 2];
    // The secant slope of H through the last two flights (reported, for a neighbour's warm
    // start).
    let mut slope = f64::NAN;
    let mut iterations: u32 = 0;
    let end = |s: f64, slope: f64, iterations: u32, converged: bool| SizingEnd {
        scale: s,
        slope,
        flights: iterations,
        converged,
        warm: false,
    };
    loop {
        iterations += 1;
        let setup = flight_setup(mission, tables, s, record);
        let (traj, log) = fly_logged(&setup);
        let mut flown = insert(mission, &setup, traj);
        if flown.traj.failure.is_some() {
            flown.traj.digest = log.digest();
            let ev = summarize(mission, s, iterations, false, flown);
            return (ev, end(s, slope, iterations, false));
        }
        let (v_lh2, v_lox) = required_volumes(mission, &flown);
        let g = math::pow(v_lh2, 1.0 / 3.0).max(math::pow(v_lox, 1.0 / 3.0));
        let residual = g - s;
        let volume_residual = v_lh2.max(v_lox) - s * s * s;
        if let Some((s_prev, r_prev)) = previous {
            slope = (volume_residual - r_prev) / (s - s_prev);
        }
        let done = residual.abs() <= tol * s;
        if done || !g.is_finite() || iterations >= mission.sizing.max_iterations {
            flown.traj.digest = log.digest();
            let ev = summarize(mission, s, iterations, done, flown);
            return (ev, end(s, slope, iterations, done));
        }
        if residual > 0.0 {
            short = Some((s, residual));
        } else {
            feasible = Some(Feasible { s, flown, log });
        }
        let bracket = match (short, &feasible) {
            (Some((sa, _)), Some(f)) => Some((sa.min(f.s), sa.max(f.s))),
            _ => None,
        };
        if let (Some((lo, hi)), Some(f)) = (bracket, &feasible) {
            // F changes sign within tol·s but never gets within it: a step of F (an event of the
            // flight moving by a guidance tick); the feasible end is the sized vehicle.
            if hi - lo <= tol * f.s {
                if let Some(f) = feasible.take() {
                    let mut flown = f.flown;
                    flown.traj.digest = f.log.digest();
                    let ev = summarize(mission, f.s, iterations, true, flown);
                    return (ev, end(f.s, slope, iterations, true));
                }
            }
        }
        let mut s_next = match previous {
            Some((s_prev, r_prev)) => secant_step(s, volume_residual, s_prev, r_prev).unwrap_or(g),
            None => {
                let vol = v_lh2.max(v_lox);
                warm_slope
                    .and_then(|w| warm_step(s, volume_residual, w, model_slope(s, vol)))
                    .or_else(|| first_step(s, volume_residual, vol))
                    .unwrap_or(g)
            }
        };
        if let Some((lo, hi)) = bracket {
            let width = hi - lo;
            // The secant is kept while it lands inside the bracket, the residual at least halves
            // per flight and the bracket at least every two flights (or the residual fell at least
            // tenfold: converging from one side); else bisect (F is not smooth there: it steps
            // where an event of the flight moves by one guidance tick).
            let inside = s_next > lo && s_next < hi;
            let shrinking =
                previous.is_some_and(|(_, r_prev)| volume_residual.abs() <= 0.5 * r_prev.abs());
            let fast = previous
                .is_some_and(|(_, r_prev)| volume_residual.abs() <= FAST_REDUCTION * r_prev.abs());
            if !inside || !shrinking || (width > 0.5 * widths[0] && !fast) {
                s_next = 0.5 * (lo + hi);
            }
            widths = [widths[1], width];
        }
        previous = Some((s, volume_residual));
        s = s_next;
    }
}

/// The tank volumes a flown mission needs over the reference ones, (LH2, LOX) [-]: the burned
/// masses with reserve and ullage over density and the reference tank volume (module docs);
/// their cube roots are the scales that hold them.
fn required_volumes(mission: &Mission, flown: &Flown) -> (f64, f64) {
    let p = &mission.propellant;
    let v = &mission.vehicle;
    let k_lh2 = (1.0 + p.lh2_reserve()) * (1.0 + p.ullage_fraction);
    let k_lox = (1.0 + p.lox_reserve()) * (1.0 + p.ullage_fraction);
    let v_lh2 =
        flown.lh2 * k_lh2 / p.lh2_density_kg_m3 / (v.lh2_volume_fraction * v.reference_volume_m3);
    let v_lox =
        flown.lox * k_lox / p.lox_density_kg_m3 / (v.lox_volume_fraction * v.reference_volume_m3);
    (v_lh2, v_lox)
}

/// One flight of `mission` at the fixed scale `s`, not sized (the optimizer's gradient probes,
/// `design::optimize`, "Gradients"): the evaluation at s (payload, peaks and status of the
/// vehicle at that scale, its tanks taken to what it burned, as in every evaluation) and the
/// volume residual H(s) = v(s) − s³ [-] (module docs; NaN when the flight failed). The flight is
/// the sizing loop's flight at s, bit for bit; no trajectory digest is taken.
pub fn probe(mission: &Mission, raw: &OnboardTables, s: f64) -> (Evaluation, f64) {
    let tables = calibrated_tables(mission, raw);
    let setup = flight_setup(mission, &tables, s, false);
    let (traj, _) = fly_logged(&setup);
    let flown = insert(mission, &setup, traj);
    let h = if flown.traj.failure.is_some() {
        f64::NAN
    } else {
        let (v_lh2, v_lox) = required_volumes(mission, &flown);
        v_lh2.max(v_lox) - s * s * s
    };
    (summarize(mission, s, 1, false, flown), h)
}

/// The model slope `H′ = κ·v/s − 3s²` at (s, v) ([`first_step`]'s).
fn model_slope(s: f64, v: f64) -> f64 {
    PROPELLANT_SCALE_EXPONENT * v / s - 3.0 * s * s
}

/// The first step of a warm start from (s, H(s)) with the neighbour's slope `warm`, bounded
/// to [s/2, 2·s]; `None` (the caller takes the model slope's step) unless
/// `warm` is finite, negative and within [`WARM_SLOPE_FACTOR`] of the model slope `model`, and
/// the step finite.
fn warm_step(s: f64, h: f64, warm: f64, model: f64) -> Option<f64> {
    let usable = warm.is_finite()
        && warm < 0.0
        && model < 0.0
        && warm <= model / WARM_SLOPE_FACTOR
        && warm >= model * WARM_SLOPE_FACTOR;
    if !usable {
        return None;
    }
    bounded(s, s - h / warm)
}

/// The step `next` from s bounded to [s/2, 2·s]; `None` when it is not finite.
fn bounded(s: f64, next: f64) -> Option<f64> {
    next.is_finite()
        .then(|| next.clamp(s / MAX_STEP_FACTOR, s * MAX_STEP_FACTOR))
}

/// The first step from (s, H(s)) with the model slope `H′ = κ·v/s − 3s²` (`v` the required
/// volume ratio v(s), module docs), bounded to [s/2, 2·s]; `None` unless that slope is negative
/// and the step finite.
fn first_step(s: f64, h: f64, v: f64) -> Option<f64> {
    let slope = model_slope(s, v);
    if slope.is_nan() || slope >= 0.0 {
        return None;
    }
    bounded(s, s - h / slope)
}

/// The secant step from (s, r) and (s_prev, r_prev), bounded to [s/2, 2·s]; `None` when it is
/// undefined (equal residuals or non-finite).
fn secant_step(s: f64, r: f64, s_prev: f64, r_prev: f64) -> Option<f64> {
    let dr = r - r_prev;
    if dr == 0.0 {
        return None;
    }
    bounded(s, s - r * (s - s_prev) / dr)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn secant_solves_a_line_in_one_step() {
        // F(s) = 2 − s: from (1, 1) and (1.5, 0.5) the secant lands on 2.
        assert_eq!(secant_step(1.5, 0.5, 1.0, 1.0), Some(2.0));
    }

    #[test]
    fn first_step_is_newton_on_the_volume_residual() {
        // v = 1.5·s at s = 1 (v ∝ s): H = 0.5, H′ = 1.5 − 3; the root of 1.5·s − s³ is √1.5.
        let next = first_step(1.0, 0.5, 1.5).unwrap();
        assert_eq!(next, 1.0 - 0.5 / (1.5 - 3.0));
        assert!((next - 1.5f64.sqrt()).abs() < 0.12);
        // A required volume of 3·s³ or more: no descent slope, the caller falls back to g(s).
        assert_eq!(first_step(1.0, 2.0, 3.0), None);
        assert_eq!(first_step(1.0, f64::NAN, 1.5), None);
        // Bounded to a factor 2.
        assert_eq!(first_step(1.0, 100.0, 2.9), Some(2.0));
    }

    #[test]
    fn warm_step_takes_the_neighbours_slope_only_near_the_model_slope() {
        // H = 0.01 at s = 1 with the neighbour's slope −4 (model slope −2): Newton with −4.
        assert_eq!(warm_step(1.0, 0.01, -4.0, -2.0), Some(1.0 + 0.01 / 4.0));
        // Within a factor 2 either way of the model slope, inclusive.
        assert!(warm_step(1.0, 0.01, -1.0, -2.0).is_some());
        assert!(warm_step(1.0, 0.01, -0.99, -2.0).is_none());
        assert!(warm_step(1.0, 0.01, -4.01, -2.0).is_none());
        // Not a descent slope, not finite, or no model slope: the caller takes the model's step.
        assert!(warm_step(1.0, 0.01, 2.0, -2.0).is_none());
        assert!(warm_step(1.0, 0.01, f64::NAN, -2.0).is_none());
        assert!(warm_step(1.0, 0.01, -2.0, 1.0).is_none());
        // Bounded to a factor 2.
        assert_eq!(warm_step(1.0, -10.0, -2.0, -2.0), Some(0.5));
    }

    #[test]
    fn a_warm_start_is_offered_only_by_a_converged_loop() {
        let end = SizingEnd {
            scale: 1.02,
            slope: -4.1,
            flights: 5,
            converged: true,
            warm: false,
        };
        assert_eq!(
            end.warm_start(),
            Some(WarmStart {
                scale: 1.02,
                slope: -4.1
            })
        );
        let unconverged = SizingEnd {
            converged: false,
            ..end
        };
        assert_eq!(unconverged.warm_start(), None);
        let nan = SizingEnd {
            scale: f64::NAN,
            ..end
        };
        assert_eq!(nan.warm_start(), None);
    }

    #[test]
    fn secant_undefined_or_bounded() {
        assert_eq!(secant_step(1.0, 0.5, 2.0, 0.5), None);
        assert_eq!(secant_step(1.0, f64::NAN, 2.0, 0.5), None);
        // A nearly flat residual would jump far: bounded to a factor 2.
        assert_eq!(secant_step(1.0, 1.0, 1.1, 0.999_999), Some(2.0));
        assert_eq!(secant_step(1.0, 1.0, 0.9, 0.999_999), Some(0.5));
    }
}
