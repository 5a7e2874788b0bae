//! The QP subproblem at x_k, solved by the interior-point solver [`clarabel`] (QDLDL direct
//! factorization, single-threaded, no time limit), with the ℓ1-elastic fallback.
//!
//! ```text
//! minimize    ½ dᵀB d + ∇fᵀd  (+ ρ Σ slacks, elastic)
//! subject to  c_eq + J_eq d (+ p − q) = 0,    c_in + J_in d (+ t) >= 0,
//!             lower − x <= d <= upper − x,    t, p, q >= 0
//! ```
//!
//! The multipliers λ of the general constraints (Lagrangian `f − λᵀc`) come with the step.
//! clarabel takes its matrices by value, so each solve builds fresh triplet vectors.

use super::bfgs::dot;
use super::engine::{Evaluator, Point};
use super::QpError;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};

/// The QP step and the multipliers of the general constraints (Lagrangian `f - λ·c`).
pub(super) struct QpStep {
    /// Step d (units of x).
    pub(super) d: Vec<f64>,
    /// Multipliers λ, one per constraint.
    pub(super) lambda: Vec<f64>,
    /// The step comes from the elastic QP (the linearization is inconsistent).
    pub(super) elastic: bool,
}

/// Solves the QP subproblem at `p` with Hessian `b` (row-major n×n).
///
/// If the linearized constraints are inconsistent, the ℓ1-elastic QP with penalty `rho` is
/// solved instead (`elastic` step). If the plain QP is solvable but its multipliers exceed
/// `rho` — at degenerate points the multiplier set is unbounded and the interior-point
/// method returns huge ones — the elastic QP (whose multipliers are at most `rho`) is
/// solved too and used when its step still satisfies the linearized constraints.
pub(super) fn step(ev: &Evaluator<'_>, b: &[f64], p: &Point, rho: f64) -> Result<QpStep, QpError> {
    let plain = match solve_qp(ev, b, p, None)? {
        Some(step) if step.lambda.iter().all(|l| l.abs() <= rho) => return Ok(step),
        other => other,
    };
    let elastic = solve_qp(ev, b, p, Some(rho))?;
    match (plain, elastic) {
        (Some(plain), Some(mut el)) => {
            let c_max = p.c.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
            if linearized_violation(ev, p, &el.d) <= 1e-9 * c_max {
                el.elastic = false;
                Ok(el)
            } else {
                Ok(plain)
            }
        }
        (Some(plain), None) => Ok(plain),
        (None, Some(el)) => Ok(el),
        (None, None) => Err(QpError::ElasticInfeasible),
    }
}

/// Largest violation of the linearized constraints `c + J d` (equalities: |·|).
fn linearized_violation(ev: &Evaluator<'_>, p: &Point, d: &[f64]) -> f64 {
    let (m, m_eq) = (ev.dims.m, ev.dims.m_eq);
    (0..m)
        .map(|i| {
            let l = p.c[i] + dot(&p.jac[i], d);
            if i < m_eq {
                l.abs()
            } else {
                (-l).max(0.0)
            }
        })
        .fold(0.0, f64::max)
}

/// One QP solve with clarabel. `Ok(None)` means primal infeasible.
///
/// Variables: `d` (n), then, if elastic, one slack per inequality and two per equality.
/// Constraint rows (`A v + s = b`, `s` in the cone): equalities `J d + p - q = -c`
/// (zero cone), then inequalities `-J d - t <= c`, the bounds of `d`, and `t, p, q >= 0`.
fn solve_qp(
    ev: &Evaluator<'_>,
    b: &[f64],
    p: &Point,
    elastic: Option<f64>,
) -> Result<Option<QpStep>, QpError> {
    let (n, m, m_eq) = (ev.dims.n, ev.dims.m, ev.dims.m_eq);
    let n_slack = if elastic.is_some() { m + m_eq } else { 0 };
    let nv = n + n_slack;
    // Objective: ½ dᵀ B d + gᵀ d + ρ Σ slacks (upper triangle of P).
    let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..n {
        for i in 0..=j {
            let v = b[i * n + j];
            if v != 0.0 {
                pi.push(i);
                pj.push(j);
                pv.push(v);
            }
        }
    }
    let mut q = p.g.clone();
    q.resize(nv, elastic.unwrap_or(0.0));

    let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
    let mut rhs = Vec::new();
    let mut row = 0;
    let mut push_row = |entries: &[(usize, f64)], bi: f64, rhs: &mut Vec<f64>| {
        for &(j, v) in entries {
            if v != 0.0 {
                ai.push(row);
                aj.push(j);
                av.push(v);
            }
        }
        rhs.push(bi);
        row += 1;
    };
    // Slack column of constraint i (and the second one of an equality).
    let slack = |i: usize| n + i;
    let slack2 = |i: usize| n + m + i;
    for i in 0..m_eq {
        let mut e: Vec<(usize, f64)> = p.jac[i].iter().copied().enumerate().collect();
        if elastic.is_some() {
            e.push((slack(i), 1.0));
            e.push((slack2(i), -1.0));
        }
        push_row(&e, -p.c[i], &mut rhs);
    }
    for i in m_eq..m {
        let mut e: Vec<(usize, f64)> = p.jac[i].iter().map(|&v| -v).enumerate().collect();
        if elastic.is_some() {
            e.push((slack(i), -1.0));
        }
        push_row(&e, p.c[i], &mut rhs);
    }
    for j in 0..n {
        if ev.upper[j].is_finite() {
            push_row(&[(j, 1.0)], ev.upper[j] - p.x[j], &mut rhs);
        }
        if ev.lower[j].is_finite() {
            push_row(&[(j, -1.0)], p.x[j] - ev.lower[j], &mut rhs);
        }
    }
    for k in n..nv {
        push_row(&[(k, -1.0)], 0.0, &mut rhs);
    }
    let n_rows = rhs.len();
    let p_mat = CscMatrix::new_from_triplets(nv, nv, pi, pj, pv);
    let a_mat = CscMatrix::new_from_triplets(n_rows, nv, ai, aj, av);
    let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
    if m_eq > 0 {
        cones.push(ZeroConeT(m_eq));
    }
    if n_rows > m_eq {
        cones.push(NonnegativeConeT(n_rows - m_eq));
    }
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-10,
        tol_gap_rel: 1e-10,
        tol_feas: 1e-10,
        ..DefaultSettings::default()
    };
    let mut solver =
        DefaultSolver::new(&p_mat, &q, &a_mat, &rhs, &cones, settings).map_err(|e| {
            QpError::Setup {
                message: e.to_string(),
            }
        })?;
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => return Ok(None),
        status => return Err(QpError::Status { status }),
    }
    if !sol.x.iter().chain(&sol.z).all(|v| v.is_finite()) {
        return Err(QpError::NonFinite);
    }
    let lambda = (0..m)
        .map(|i| if i < m_eq { -sol.z[i] } else { sol.z[i] })
        .collect();
    Ok(Some(QpStep {
        d: sol.x[..n].to_vec(),
        lambda,
        elastic: elastic.is_some(),
    }))
}
