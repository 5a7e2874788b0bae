//! Backtracking line search on the ℓ1 merit function (Kraft's SLSQP globalization, after
//! Powell 1978).
//!
//! ```text
//! φ(x) = f(x) + Σ_i μ_i·viol_i(x)                       (ℓ1 merit, weights μ ≥ 0)
//! D    = min(0, ∇fᵀd − Σ_i μ_i viol_i(x_k))              (directional derivative bound)
//! accept α when φ(x_k + αd) <= φ(x_k) + η·α·D,  η = 0.1 (Kraft)
//! ```
//!
//! Starting from α = 1, each rejected trial cuts α by the minimizer of the quadratic through
//! φ(x_k), D and φ(x_k + αd), safeguarded to [0.1, 0.5]·α (0.5 after a non-finite trial). Trial
//! points are clamped into the bounds. When no trial passes the Armijo test, the best trial
//! that still lowered φ is taken.

use super::bfgs::dot;
use super::engine::{EvalError, Evaluator, Point};
use super::ShapeError;

/// Armijo constant of the merit-function line search (Kraft's value).
const ARMIJO: f64 = 0.1;
/// Smallest step reduction per line-search trial.
const SHRINK_MIN: f64 = 0.1;
/// Largest step reduction per line-search trial.
const SHRINK_MAX: f64 = 0.5;

/// ℓ1 merit function with per-constraint penalty weights.
pub(super) fn merit(p: &Point, mu: &[f64]) -> f64 {
    p.f + mu.iter().zip(&p.v).map(|(m, v)| m * v).sum::<f64>()
}

/// What the line search found.
pub(super) enum Search {
    /// The accepted point (Armijo), or else the best trial that lowered the merit function.
    Found(Point),
    /// No trial lowered the merit function.
    Failed {
        /// Even the full step rounded to no change of x.
        no_move: bool,
        /// Trials with a non-finite evaluation.
        non_finite: u32,
    },
    /// An evaluation had the wrong shape.
    Shape(ShapeError),
}

/// Backtracks from `cur` along `d` with penalty weights `mu`; `gd` = ∇fᵀd. At most
/// `max_trials` (at least 1) evaluations.
pub(super) fn line_search(
    ev: &mut Evaluator<'_>,
    cur: &Point,
    d: &[f64],
    mu: &[f64],
    gd: f64,
    max_trials: u32,
) -> Search {
    let phi0 = merit(cur, mu);
    let slope = (gd - dot(mu, &cur.v)).min(0.0);
    let mut alpha = 1.0;
    let mut best: Option<(f64, Point)> = None;
    let mut non_finite = 0;
    let mut no_move = false;
    for trial in 0..max_trials.max(1) {
        let xt = ev.trial(&cur.x, d, alpha);
        if xt == cur.x {
            // Even the full step may be below the resolution of x.
            no_move = trial == 0;
            break;
        }
        let factor = match ev.evaluate_trial(xt) {
            Ok(p) => {
                let phi = merit(&p, mu);
                if phi <= phi0 + ARMIJO * alpha * slope {
                    return Search::Found(p);
                }
                let dphi = phi - phi0;
                let factor = if slope < 0.0 {
                    alpha * slope / (2.0 * (alpha * slope - dphi))
                } else {
                    SHRINK_MAX
                };
                let better = match &best {
                    None => phi < phi0,
                    Some((bp, _)) => phi < *bp,
                };
                if better {
                    best = Some((phi, p));
                }
                factor.clamp(SHRINK_MIN, SHRINK_MAX)
            }
            Err(EvalError::NonFinite) => {
                non_finite += 1;
                SHRINK_MAX
            }
            Err(EvalError::Shape(e)) => return Search::Shape(e),
        };
        alpha *= factor;
    }
    match best {
        Some((_, p)) => Search::Found(p),
        None => Search::Failed {
            no_move,
            non_finite,
        },
    }
}
