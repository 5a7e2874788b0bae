//! Bounded nonlinear least squares: a projected Levenberg–Marquardt method with box constraints
//! and a forward-difference Jacobian, evaluated in parallel batches (`ssto calibrate`).
//!
//! # Problem
//!
//! ```text
//! minimize  F(x) = ½ Σ_k r_k(x)²     subject to  lo ≤ x ≤ hi     (x ∈ ℝⁿ, r ∈ ℝᵐ)
//! ```
//!
//! # Iteration (Moré 1978, "The Levenberg–Marquardt algorithm: implementation and theory";
//! Nielsen 1999 damping update; projection onto the box as in Kanzow, Yamashita & Fukushima 2004)
//!
//! ```text
//! J_kj = (r_k(x + h_j e_j) − r_k(x)) / h_j        forward; backward (−h_j) when x_j + h_j > hi_j
//!                                                  or the forward point fails
//! g    = Jᵀ r
//! A    = { j : x_j = lo_j ∧ g_j > 0 } ∪ { j : x_j = hi_j ∧ g_j < 0 }    (active bounds, held)
//! (J_FᵀJ_F + λ D_F) δ_F = −g_F                    D = diag(JᵀJ), floored at 1e-12·max D (Marquardt)
//! x⁺   = clamp(x + δ, lo, hi)
//! ρ    = (F(x) − F(x⁺)) / (F(x) − ½‖r + J(x⁺ − x)‖²)
//! ρ > 1e-4:  accept, λ ← λ·max(1/3, 1 − (2ρ − 1)³), ν ← 2
//! otherwise: reject, λ ← λ·ν, ν ← 2ν
//! ```
//!
//! A failed evaluation (the residual function returns `None`: e.g. a mission that does not reach
//! orbit) is never used: a failed trial point is a rejected step, a failed Jacobian point is
//! retried backward, and a column that fails both ways holds its factor for that iteration (it
//! joins the active set, `Iteration::held_columns` counts it). The run stops with
//! [`Status::JacobianFailed`] when every column fails, or when the free factors are stationary
//! while a column is held (no optimum over all factors can be claimed then).
//!
//! Two damping values are tried per batch (λ and λ·ν, evaluated in parallel); the first accepted
//! is taken, exactly as the sequential method would, so the iterates do not depend on it.
//!
//! # Stopping ([`Status`])
//!
//! `Converged` when the projected gradient `max_j |P(g)_j|·(hi_j − lo_j) ≤ gtol` or `F = 0`;
//! `SmallReduction` when an accepted step lowers F by less than `ftol·F`; `SmallStep` when
//! `max_j |Δx_j|/(hi_j − lo_j) ≤ xtol`; `IterationLimit` after `max_iterations` Jacobians;
//! `Stalled` when `max_trials` damping values in a row give no reduction. Every status is a
//! result, not an error.
//!
//! # Determinism
//!
//! The residual function gets whole batches of points and must return its results in order
//! (rayon's `collect` does); every reduction here is a serial loop in a fixed order, and `sqrt`
//! goes through [`crate::math`]. Same inputs, same bits, for any number of threads.

// Dense linear algebra on n ≤ a dozen unknowns reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::math;
use rayon::prelude::*;

/// Residuals of a batch of points: one `Some(r)` (same length m for every point) or `None` (a
/// failed evaluation) per point, in the order of `points`.
pub trait Residuals: Sync {
    /// Evaluates every point of the batch (in parallel if it likes); results in order.
    fn residuals(&self, points: &[Vec<f64>]) -> Vec<Option<Vec<f64>>>;
}

/// A residual function of one point, evaluated over a batch with rayon.
pub struct FnResiduals<F>(pub F);

impl<F: Fn(&[f64]) -> Option<Vec<f64>> + Sync> Residuals for FnResiduals<F> {
    fn residuals(&self, points: &[Vec<f64>]) -> Vec<Option<Vec<f64>>> {
        points.par_iter().map(|p| (self.0)(p)).collect()
    }
}

/// Settings of the method (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Lower bounds, one per variable.
    pub lower: Vec<f64>,
    /// Upper bounds, one per variable (`upper_j > lower_j`).
    pub upper: Vec<f64>,
    /// Forward-difference steps, one per variable, in the variable's unit (`0 < h_j < hi_j − lo_j`).
    pub fd_step: Vec<f64>,
    /// Bound on the number of Jacobians (outer iterations).
    pub max_iterations: u32,
    /// Bound on the damping values tried in a row without reduction.
    pub max_trials: u32,
    /// Initial damping λ₀ [-] (relative to diag(JᵀJ)).
    pub lambda0: f64,
    /// Projected-gradient tolerance (in units of F per band width).
    pub gtol: f64,
    /// Relative-reduction tolerance.
    pub ftol: f64,
    /// Step tolerance, as a fraction of each band width.
    pub xtol: f64,
}

impl Options {
    /// Default tolerances for bounds `lower..upper` and steps `fd_step`.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>, fd_step: Vec<f64>, max_iterations: u32) -> Self {
        Options {
            lower,
            upper,
            fd_step,
            max_iterations,
            max_trials: 12,
            lambda0: 1e-3,
            gtol: 1e-10,
            ftol: 1e-6,
            xtol: 1e-8,
        }
    }
}

/// Why the method stopped (a result, not an error).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Projected gradient below `gtol`, or F = 0.
    Converged,
    /// An accepted step lowered F by less than `ftol·F`.
    SmallReduction,
    /// An accepted step moved every variable by less than `xtol` of its band.
    SmallStep,
    /// `max_iterations` Jacobians were used.
    IterationLimit,
    /// `max_trials` damping values in a row gave no reduction.
    Stalled,
    /// Every Jacobian column failed forward and backward, or the free factors were stationary
    /// while a column was held.
    JacobianFailed,
    /// The start point failed.
    StartFailed,
}

impl Status {
    /// The status as printed.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::SmallReduction => "small_reduction",
            Status::SmallStep => "small_step",
            Status::IterationLimit => "iteration_limit",
            Status::Stalled => "stalled",
            Status::JacobianFailed => "jacobian_failed",
            Status::StartFailed => "start_failed",
        }
    }
}

/// One outer iteration of the log.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Iteration {
    /// F = ½‖r‖² at the start of the iteration.
    pub cost: f64,
    /// Projected-gradient measure `max_j |P(g)_j|·(hi_j − lo_j)`.
    pub projected_gradient: f64,
    /// Damping λ of the accepted step (or the last tried).
    pub lambda: f64,
    /// Trial points evaluated in this iteration.
    pub trials: u32,
    /// Trial points that failed (not used).
    pub failed_trials: u32,
    /// Jacobian columns that failed forward and backward: their factors held this iteration.
    pub held_columns: usize,
    /// Number of variables held at a bound.
    pub active_bounds: usize,
}

/// The result of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// Final point (the start, clamped into the box, if nothing was accepted).
    pub x: Vec<f64>,
    /// Residuals at `x` (empty if the start failed).
    pub r: Vec<f64>,
    /// F = ½‖r‖² at `x`.
    pub cost: f64,
    /// Residuals at the (clamped) start.
    pub r0: Vec<f64>,
    /// Outer iterations (Jacobians).
    pub iterations: u32,
    /// Points evaluated in all.
    pub evaluations: u32,
    /// Why it stopped.
    pub status: Status,
    /// The per-iteration log.
    pub log: Vec<Iteration>,
}

fn half_sq(r: &[f64]) -> f64 {
    0.5 * r.iter().fold(0.0, |s, v| s + v * v)
}

/// Solves `A z = b` for a symmetric positive-definite `A` (Cholesky); `None` if not SPD.
pub fn cholesky_solve(a: &[Vec<f64>], b: &[f64]) -> Option<Vec<f64>> {
    let n = b.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let mut s = a[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            if i == j {
                if s <= 0.0 || !s.is_finite() {
                    return None;
                }
                l[i][i] = math::sqrt(s);
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = vec![0.0; n];
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    let mut z = vec![0.0; n];
    for i in (0..n).rev() {
        let mut s = y[i];
        for k in i + 1..n {
            s -= l[k][i] * z[k];
        }
        z[i] = s / l[i][i];
    }
    Some(z)
}

struct Solver<'a, R: Residuals> {
    problem: &'a R,
    o: &'a Options,
    evaluations: u32,
}

impl<R: Residuals> Solver<'_, R> {
    fn eval(&mut self, points: &[Vec<f64>]) -> Vec<Option<Vec<f64>>> {
        self.evaluations += points.len() as u32;
        self.problem.residuals(points)
    }

    /// Forward-difference Jacobian `J[k][j]` at `x` with residuals `r`, and which columns failed
    /// both ways (those columns are zero); `None` if every column fails.
    fn jacobian(&mut self, x: &[f64], r: &[f64]) -> Option<(Vec<Vec<f64>>, Vec<bool>)> {
        let n = x.len();
        let o = self.o;
        let step = |j: usize, forward: bool| {
            let mut p = x.to_vec();
            p[j] = if forward {
                x[j] + o.fd_step[j]
            } else {
                x[j] - o.fd_step[j]
            };
            p
        };
        let first: Vec<Vec<f64>> = (0..n)
            .map(|j| step(j, x[j] + o.fd_step[j] <= o.upper[j]))
            .collect();
        let mut cols = self.eval(&first);
        let retry: Vec<usize> = (0..n)
            .filter(|&j| cols[j].is_none() && first[j][j] > x[j])
            .collect();
        if !retry.is_empty() {
            let pts: Vec<Vec<f64>> = retry.iter().map(|&j| step(j, false)).collect();
            let again = self.eval(&pts);
            for (k, &j) in retry.iter().enumerate() {
                cols[j] = again[k].clone();
            }
        }
        let mut jac = vec![vec![0.0; n]; r.len()];
        let failed: Vec<bool> = cols.iter().map(Option::is_none).collect();
        if failed.iter().all(|&f| f) {
            return None;
        }
        for j in 0..n {
            let Some(rj) = cols[j].as_ref() else {
                continue;
            };
            let h = if cols[j].is_some() && retry.contains(&j) {
                -o.fd_step[j]
            } else {
                first[j][j] - x[j]
            };
            for (k, row) in jac.iter_mut().enumerate() {
                row[j] = (rj[k] - r[k]) / h;
            }
        }
        Some((jac, failed))
    }
}

/// Minimizes `½‖r(x)‖²` over the box from `x0` (clamped into the box first).
pub fn solve<R: Residuals>(problem: &R, x0: &[f64], o: &Options) -> Fit {
    let n = x0.len();
    let mut s = Solver {
        problem,
        o,
        evaluations: 0,
    };
    let mut x: Vec<f64> = (0..n)
        .map(|j| x0[j].clamp(o.lower[j], o.upper[j]))
        .collect();
    let start = s.eval(std::slice::from_ref(&x));
    let Some(mut r) = start.into_iter().next().flatten() else {
        return Fit {
            x,
            r: Vec::new(),
            cost: f64::NAN,
            r0: Vec::new(),
            iterations: 0,
            evaluations: s.evaluations,
            status: Status::StartFailed,
            log: Vec::new(),
        };
    };
    let r0 = r.clone();
    let mut cost = half_sq(&r);
    let mut lambda = o.lambda0;
    let mut nu = 2.0;
    let mut log = Vec::new();
    let mut iterations = 0;
    let status = 'outer: loop {
        if cost == 0.0 {
            break Status::Converged;
        }
        if iterations >= o.max_iterations {
            break Status::IterationLimit;
        }
        iterations += 1;
        let Some((jac, held)) = s.jacobian(&x, &r) else {
            break Status::JacobianFailed;
        };
        let m = r.len();
        let mut g = vec![0.0; n];
        let mut jtj = vec![vec![0.0; n]; n];
        for k in 0..m {
            for i in 0..n {
                g[i] += jac[k][i] * r[k];
                for j in 0..n {
                    jtj[i][j] += jac[k][i] * jac[k][j];
                }
            }
        }
        let active: Vec<bool> = (0..n)
            .map(|j| {
                held[j] || (x[j] <= o.lower[j] && g[j] > 0.0) || (x[j] >= o.upper[j] && g[j] < 0.0)
            })
            .collect();
        let pg = (0..n).fold(0.0_f64, |acc, j| {
            if active[j] {
                acc
            } else {
                acc.max(g[j].abs() * (o.upper[j] - o.lower[j]))
            }
        });
        let free: Vec<usize> = (0..n).filter(|&j| !active[j]).collect();
        let mut it = Iteration {
            cost,
            projected_gradient: pg,
            lambda,
            trials: 0,
            failed_trials: 0,
            active_bounds: n - free.len() - held.iter().filter(|&&h| h).count(),
            held_columns: held.iter().filter(|&&h| h).count(),
        };
        if pg <= o.gtol || free.is_empty() {
            let held_any = it.held_columns > 0;
            log.push(it);
            // Stationary over the free factors only: with a held column that is no optimum.
            break if held_any {
                Status::JacobianFailed
            } else {
                Status::Converged
            };
        }
        let dmax = free.iter().fold(0.0_f64, |a, &j| a.max(jtj[j][j]));
        let floor = if dmax > 0.0 { 1e-12 * dmax } else { 1.0 };
        let trial = |lam: f64| -> Option<Vec<f64>> {
            let a: Vec<Vec<f64>> = free
                .iter()
                .map(|&i| {
                    free.iter()
                        .map(|&j| {
                            let d = if i == j {
                                lam * jtj[i][i].max(floor)
                            } else {
                                0.0
                            };
                            jtj[i][j] + d
                        })
                        .collect()
                })
                .collect();
            let b: Vec<f64> = free.iter().map(|&j| -g[j]).collect();
            let dz = cholesky_solve(&a, &b)?;
            let mut xp = x.clone();
            for (k, &j) in free.iter().enumerate() {
                xp[j] = (x[j] + dz[k]).clamp(o.lower[j], o.upper[j]);
            }
            Some(xp)
        };
        let predicted = |xp: &[f64]| {
            let lin: Vec<f64> = (0..m)
                .map(|k| {
                    let mut v = r[k];
                    for j in 0..n {
                        v += jac[k][j] * (xp[j] - x[j]);
                    }
                    v
                })
                .collect();
            cost - half_sq(&lin)
        };
        let mut tried = 0;
        while tried < o.max_trials {
            let lams = [lambda, lambda * nu];
            let cands: Vec<Option<Vec<f64>>> = lams.iter().map(|&l| trial(l)).collect();
            let pts: Vec<Vec<f64>> = cands.iter().flatten().cloned().collect();
            let mut res = s.eval(&pts).into_iter();
            for (c, lam) in cands.iter().zip(lams) {
                if tried >= o.max_trials {
                    break;
                }
                tried += 1;
                it.lambda = lam;
                let accepted = c.as_ref().and_then(|xp| {
                    it.trials += 1;
                    let rp = res.next().flatten();
                    if rp.is_none() {
                        it.failed_trials += 1;
                    }
                    let rp = rp?;
                    let cp = half_sq(&rp);
                    let pred = predicted(xp);
                    let rho = (cost - cp) / pred;
                    (pred > 0.0 && rho > 1e-4 && cp.is_finite()).then_some((
                        xp.clone(),
                        rp,
                        cp,
                        rho,
                    ))
                });
                match accepted {
                    Some((xp, rp, cp, rho)) => {
                        let t = 2.0 * rho - 1.0;
                        lambda = lam * (1.0 / 3.0_f64).max(1.0 - t * t * t);
                        nu = 2.0;
                        let dx = (0..n).fold(0.0_f64, |a, j| {
                            a.max((xp[j] - x[j]).abs() / (o.upper[j] - o.lower[j]))
                        });
                        let reduction = cost - cp;
                        x = xp;
                        r = rp;
                        log.push(it);
                        if reduction <= o.ftol * cost {
                            cost = cp;
                            break 'outer Status::SmallReduction;
                        }
                        cost = cp;
                        if dx <= o.xtol {
                            break 'outer Status::SmallStep;
                        }
                        continue 'outer;
                    }
                    None => {
                        // `lam` is the current λ (the batch's second candidate is λ·ν, which
                        // is what the first rejection sets): the sequential update.
                        lambda = lam * nu;
                        nu *= 2.0;
                    }
                }
            }
        }
        log.push(it);
        break Status::Stalled;
    };
    Fit {
        x,
        cost,
        r,
        r0,
        iterations,
        evaluations: s.evaluations,
        status,
        log,
    }
}
