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
//! the fixed point `s = g(s)`: the loop solves the residual `F(s) = g(s) − s = 0`
//!
//! ```text
//! s₁ = g(s₀)                                             (one fixed-point step)
//! s_{k+1} = s_k − F(s_k)·(s_k − s_{k−1})/(F(s_k) − F(s_{k−1}))   (secant, k ≥ 1)
//! ```
//!
//! started from `initial_scale` (or a caller-supplied s, e.g. the previous design's). The secant
//! step is bounded to a factor 2 either way of s_k, and falls back to the fixed-point step
//! `s_{k+1} = g(s_k)` when the secant is undefined (equal residuals, non-finite values). The loop
//! stops when the flown scale meets the tanks, `|F(s_k)| ≤ tol·s_k` (`[sizing] tolerance`), after
//! at most `max_iterations` flights (at least one); the evaluation reported is the flight at that
//! s_k. A failed flight ends the loop at once (not converged). Every step is a fixed sequence of
//! IEEE operations on the flights' results, so the loop is deterministic.
//!
//! The secant converges superlinearly (order ≈ 1.6) where the fixed-point iteration contracts only
//! by |g′(s)| per flight; the reference mission sizes in 4–5 flights instead of 17
//! (`docs/performance.md`).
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

/// A flight of the loop whose residual is negative (tanks larger than needed), kept as the
/// bracket's feasible end.
struct Feasible {
    s: f64,
    flown: Flown,
    log: StepLog,
}

/// Evaluate a mission with the given raw tables, optionally warm-started at scale `s0`.
pub fn evaluate_with(
    mission: &Mission,
    raw: &OnboardTables,
    record: bool,
    s0: Option<f64>,
) -> Evaluation {
    let tables = calibrated_tables(mission, raw);
    let p = &mission.propellant;
    let v = &mission.vehicle;
    let tol = mission.sizing.tolerance;
    let mut s = s0.unwrap_or(v.initial_scale);
    // The previous flight's (s, F(s)), for the secant.
    let mut previous: Option<(f64, f64)> = None;
    // The bracket of a sign change of F: the latest (s, F > 0) and the latest flight with F < 0.
    let mut short: Option<(f64, f64)> = None;
    let mut feasible: Option<Feasible> = None;
    // Bracket width before the previous step (for the bisection safeguard).
    let mut widths = [f64::INFINITY; 2];
    let mut iterations: u32 = 0;
    loop {
        iterations += 1;
        let setup = flight_setup(mission, &tables, s, record);
        let (traj, log) = fly_logged(&setup);
        let mut flown = insert(mission, &setup, traj);
        if flown.traj.failure.is_some() {
            flown.traj.digest = log.digest();
            return summarize(mission, s, iterations, false, flown);
        }
        let (lh2, lox) = (flown.lh2, flown.lox);
        let k_lh2 = (1.0 + p.lh2_reserve()) * (1.0 + p.ullage_fraction);
        let k_lox = (1.0 + p.lox_reserve()) * (1.0 + p.ullage_fraction);
        let s_lh2 = math::pow(
            lh2 * k_lh2 / p.lh2_density_kg_m3 / (v.lh2_volume_fraction * v.reference_volume_m3),
            1.0 / 3.0,
        );
        let s_lox = math::pow(
            lox * k_lox / p.lox_density_kg_m3 / (v.lox_volume_fraction * v.reference_volume_m3),
            1.0 / 3.0,
        );
        let g = s_lh2.max(s_lox);
        let residual = g - s;
        let done = residual.abs() <= tol * s;
        if done || !g.is_finite() || iterations >= mission.sizing.max_iterations {
            flown.traj.digest = log.digest();
            return summarize(mission, s, iterations, done, flown);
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
                    return summarize(mission, f.s, iterations, true, flown);
                }
            }
        }
        let mut s_next = match previous {
            Some((s_prev, r_prev)) => secant_step(s, residual, s_prev, r_prev).unwrap_or(g),
            None => g,
        };
        if let Some((lo, hi)) = bracket {
            let width = hi - lo;
            // The secant is kept while it lands inside the bracket, the residual at least halves
            // per flight and the bracket at least every two flights; else bisect (F is not smooth
            // there: it steps where an event of the flight moves by one guidance tick).
            let inside = s_next > lo && s_next < hi;
            let shrinking =
                previous.is_some_and(|(_, r_prev)| residual.abs() <= 0.5 * r_prev.abs());
            if !inside || !shrinking || width > 0.5 * widths[0] {
                s_next = 0.5 * (lo + hi);
            }
            widths = [widths[1], width];
        }
        previous = Some((s, residual));
        s = s_next;
    }
}

/// The secant step from (s, r) and (s_prev, r_prev), bounded to [s/2, 2·s]; `None` when it is
/// undefined (equal residuals or non-finite).
fn secant_step(s: f64, r: f64, s_prev: f64, r_prev: f64) -> Option<f64> {
    let dr = r - r_prev;
    if dr == 0.0 {
        return None;
    }
    let next = s - r * (s - s_prev) / dr;
    if next.is_finite() {
        Some(next.clamp(s / MAX_STEP_FACTOR, s * MAX_STEP_FACTOR))
    } else {
        None
    }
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
    fn secant_undefined_or_bounded() {
        assert_eq!(secant_step(1.0, 0.5, 2.0, 0.5), None);
        assert_eq!(secant_step(1.0, f64::NAN, 2.0, 0.5), None);
        // A nearly flat residual would jump far: bounded to a factor 2.
        assert_eq!(secant_step(1.0, 1.0, 1.1, 0.999_999), Some(2.0));
        assert_eq!(secant_step(1.0, 1.0, 0.9, 0.999_999), Some(0.5));
    }
}
