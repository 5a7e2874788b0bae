//! One SQP major iteration over a working memory allocated once per run.
//!
//! [`Engine::init`] checks the input and evaluates the (bound-clamped) start; each
//! [`Engine::step`] then does one major iteration of the algorithm in the parent module's
//! documentation: QP subproblem ([`super::qp`]), KKT test, Powell's penalty weights, ℓ1 merit
//! line search ([`super::line_search`]), derivatives at the accepted point and the damped BFGS
//! update ([`super::bfgs`]). The floating-point operations and their order are those of the
//! original single-function solver (bit-identical results, tested by the optimizer's pins).

use super::bfgs::{damped_bfgs, dot, lagrangian_gradient_into, set_identity};
use super::line_search::{line_search, Search};
use super::qp;
use super::{Options, Outcome, Problem, ShapeError, SqpError, SqpStatus};

/// An evaluated point.
#[derive(Debug, Clone)]
pub(super) struct Point {
    /// The point (units of x).
    pub(super) x: Vec<f64>,
    /// Objective.
    pub(super) f: f64,
    /// Objective gradient (empty for a values-only trial point).
    pub(super) g: Vec<f64>,
    /// Constraint values.
    pub(super) c: Vec<f64>,
    /// Constraint Jacobian (empty for a values-only trial point).
    pub(super) jac: Vec<Vec<f64>>,
    /// Violation of each constraint: |c_i| for equalities, max(0, -c_i) for inequalities.
    pub(super) v: Vec<f64>,
    /// Largest violation.
    pub(super) viol: f64,
}

/// Why an evaluation is unusable.
pub(super) enum EvalError {
    /// NaN or infinity somewhere in the evaluation.
    NonFinite,
    /// Wrong vector lengths: a bug of the caller.
    Shape(ShapeError),
}

/// Problem dimensions.
#[derive(Debug, Clone, Copy)]
pub(super) struct Dims {
    /// Variables.
    pub(super) n: usize,
    /// Equality constraints (first in c).
    pub(super) m_eq: usize,
    /// All constraints.
    pub(super) m: usize,
}

/// The problem with its bounds and the evaluation counter.
pub(super) struct Evaluator<'a> {
    pub(super) problem: &'a mut dyn Problem,
    pub(super) dims: Dims,
    pub(super) lower: &'a [f64],
    pub(super) upper: &'a [f64],
    pub(super) evaluations: u32,
}

/// Violation of each constraint and the largest one.
fn violations(c: &[f64], m_eq: usize) -> (Vec<f64>, f64) {
    let v: Vec<f64> = c
        .iter()
        .enumerate()
        .map(|(i, &ci)| if i < m_eq { ci.abs() } else { (-ci).max(0.0) })
        .collect();
    let viol = v.iter().copied().fold(0.0, f64::max);
    (v, viol)
}

impl Evaluator<'_> {
    /// A line-search trial point: values only when the problem offers them (then `g` and `jac`
    /// are empty and the point must be completed by [`Evaluator::evaluate`] once accepted).
    pub(super) fn evaluate_trial(&mut self, x: Vec<f64>) -> Result<Point, EvalError> {
        let Some((f, c)) = self.problem.values(&x) else {
            return self.evaluate(x);
        };
        self.evaluations = self.evaluations.saturating_add(1);
        if c.len() != self.dims.m {
            return Err(EvalError::Shape(ShapeError::Values {
                got: c.len(),
                expected: self.dims.m,
            }));
        }
        if !(f.is_finite() && c.iter().all(|v| v.is_finite())) {
            return Err(EvalError::NonFinite);
        }
        let (v, viol) = violations(&c, self.dims.m_eq);
        Ok(Point {
            x,
            f,
            g: Vec::new(),
            c,
            jac: Vec::new(),
            v,
            viol,
        })
    }

    /// A full evaluation (objective, constraints and derivatives), checked for shape and
    /// finiteness.
    pub(super) fn evaluate(&mut self, x: Vec<f64>) -> Result<Point, EvalError> {
        self.evaluations = self.evaluations.saturating_add(1);
        let e = self.problem.evaluate(&x);
        let Dims { n, m, .. } = self.dims;
        if e.grad.len() != n || e.c.len() != m || e.jac.len() != m {
            return Err(EvalError::Shape(ShapeError::Evaluation {
                grad: e.grad.len(),
                c: e.c.len(),
                jac: e.jac.len(),
                n,
                m,
            }));
        }
        if let Some((row, r)) = e.jac.iter().enumerate().find(|(_, r)| r.len() != n) {
            return Err(EvalError::Shape(ShapeError::JacobianRow {
                row,
                got: r.len(),
                n,
            }));
        }
        let finite = e.f.is_finite()
            && e.grad.iter().all(|v| v.is_finite())
            && e.c.iter().all(|v| v.is_finite())
            && e.jac.iter().flatten().all(|v| v.is_finite());
        if !finite {
            return Err(EvalError::NonFinite);
        }
        let (v, viol) = violations(&e.c, self.dims.m_eq);
        Ok(Point {
            x,
            f: e.f,
            g: e.grad,
            c: e.c,
            jac: e.jac,
            v,
            viol,
        })
    }

    /// x + α d, kept inside the bounds (the QP solution may overshoot them by rounding).
    pub(super) fn trial(&self, x: &[f64], d: &[f64], alpha: f64) -> Vec<f64> {
        x.iter()
            .zip(d)
            .enumerate()
            .map(|(j, (&xj, &dj))| (xj + alpha * dj).clamp(self.lower[j], self.upper[j]))
            .collect()
    }
}

/// The working memory of a run, allocated once by [`Engine::init`] and reused by every step.
pub(super) struct Workspace {
    /// Hessian approximation B, row-major n×n.
    pub(super) b: Vec<f64>,
    /// Powell's penalty weights μ, one per constraint.
    pub(super) mu: Vec<f64>,
    /// Step s = x_{k+1} − x_k.
    pub(super) s: Vec<f64>,
    /// ∇ₓL at the new point.
    pub(super) gl_new: Vec<f64>,
    /// ∇ₓL at the old point.
    pub(super) gl_old: Vec<f64>,
    /// y = ∇ₓL(x_{k+1}) − ∇ₓL(x_k).
    pub(super) y: Vec<f64>,
    /// BFGS scratch: B s.
    pub(super) bs: Vec<f64>,
    /// BFGS scratch: the damped r.
    pub(super) r: Vec<f64>,
    /// BFGS scratch: the updated B before its finiteness check.
    pub(super) nb: Vec<f64>,
}

impl Workspace {
    fn new(n: usize, m: usize) -> Self {
        let mut b = vec![0.0; n * n];
        set_identity(&mut b, n);
        Workspace {
            b,
            mu: vec![0.0; m],
            s: vec![0.0; n],
            gl_new: vec![0.0; n],
            gl_old: vec![0.0; n],
            y: vec![0.0; n],
            bs: vec![0.0; n],
            r: vec![0.0; n],
            nb: vec![0.0; n * n],
        }
    }
}

/// The SQP engine: the current iterate, the iteration count and the working memory.
pub(super) struct Engine<'a> {
    ev: Evaluator<'a>,
    ws: Workspace,
    cur: Point,
    /// The best accepted iterate that was feasible (violation ≤ `ctol`), lowest objective; the
    /// outcome when a run ends at an infeasible iterate ([`Outcome::incumbent`]).
    best_feasible: Option<(u32, Point)>,
    it: u32,
    /// True right after the Hessian approximation was reset to recover from a failure; a
    /// second failure in a row is final.
    just_reset: bool,
    tol: f64,
    ctol: f64,
    max_iterations: u32,
    max_line_search: u32,
}

/// An outcome without a usable iterate.
fn failed(x: Vec<f64>, evaluations: u32, error: SqpError) -> Outcome {
    Outcome {
        x,
        f: f64::NAN,
        max_violation: f64::NAN,
        iterations: 0,
        evaluations,
        status: SqpStatus::Failed(error),
        incumbent: None,
    }
}

impl<'a> Engine<'a> {
    /// Checks the input, clamps `x0` into the bounds and evaluates it. `Err` is the final
    /// outcome of a run that cannot start.
    pub(super) fn init(
        problem: &'a mut dyn Problem,
        x0: &[f64],
        lower: &'a [f64],
        upper: &'a [f64],
        options: &Options,
    ) -> Result<Self, Outcome> {
        let n = problem.dim();
        let m_eq = problem.n_eq();
        let m = m_eq + problem.n_ineq();
        if x0.len() != n || lower.len() != n || upper.len() != n {
            let e = SqpError::Lengths {
                x0: x0.len(),
                lower: lower.len(),
                upper: upper.len(),
                n,
            };
            return Err(failed(x0.to_vec(), 0, e));
        }
        let bad_bounds = |j: usize| lower[j].is_nan() || upper[j].is_nan() || lower[j] > upper[j];
        if let Some(j) = (0..n).find(|&j| bad_bounds(j) || !x0[j].is_finite()) {
            let e = SqpError::Variable {
                index: j,
                x0: x0[j],
                lower: lower[j],
                upper: upper[j],
            };
            return Err(failed(x0.to_vec(), 0, e));
        }
        if n == 0 {
            return Err(failed(vec![], 0, SqpError::NoVariables));
        }
        let mut ev = Evaluator {
            problem,
            dims: Dims { n, m_eq, m },
            lower,
            upper,
            evaluations: 0,
        };
        let start: Vec<f64> = (0..n).map(|j| x0[j].clamp(lower[j], upper[j])).collect();
        let cur = match ev.evaluate(start.clone()) {
            Ok(p) => p,
            Err(EvalError::NonFinite) => {
                return Err(failed(start, ev.evaluations, SqpError::NonFiniteStart))
            }
            Err(EvalError::Shape(e)) => return Err(failed(start, ev.evaluations, e.into())),
        };
        let best_feasible =
            (cur.viol <= options.constraint_tolerance.max(0.0)).then(|| (0, cur.clone()));
        Ok(Engine {
            ev,
            ws: Workspace::new(n, m),
            cur,
            best_feasible,
            it: 0,
            just_reset: false,
            tol: options.tolerance.max(0.0),
            ctol: options.constraint_tolerance.max(0.0),
            max_iterations: options.max_iterations,
            max_line_search: options.max_line_search,
        })
    }

    /// The outcome at the current iterate; or, when that iterate is infeasible (violation
    /// above `ctol`, or NaN) and a feasible one was accepted before, at the best feasible
    /// accepted iterate (the incumbent).
    pub(super) fn finish(self, status: SqpStatus) -> Outcome {
        let feasible = self.cur.viol <= self.ctol;
        let (point, incumbent) = match self.best_feasible {
            Some((k, p)) if !feasible => (p, Some(k)),
            _ => (self.cur, None),
        };
        Outcome {
            x: point.x,
            f: point.f,
            max_violation: point.viol,
            iterations: self.it,
            evaluations: self.ev.evaluations,
            status,
            incumbent,
        }
    }

    /// Resets B to the identity after a failure; false if it was already reset (the failure
    /// is final).
    fn reset(&mut self) -> bool {
        if self.just_reset {
            return false;
        }
        set_identity(&mut self.ws.b, self.ev.dims.n);
        self.just_reset = true;
        true
    }

    /// One major iteration: `None` to go on (a new iterate was accepted, or B was reset for a
    /// retry), `Some(status)` when the run ends.
    pub(super) fn step(&mut self) -> Option<SqpStatus> {
        let n = self.ev.dims.n;
        let g_norm = self.cur.g.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let rho = 1e3 * g_norm.max(1.0);
        let qp = match qp::step(&self.ev, &self.ws.b, &self.cur, rho) {
            Ok(qp) => qp,
            Err(e) => {
                return if self.reset() {
                    None
                } else {
                    Some(SqpStatus::Failed(SqpError::Qp(e)))
                };
            }
        };
        let cur = &self.cur;
        // KKT test (Kraft): predicted first-order change plus complementarity.
        let gd = dot(&cur.g, &qp.d);
        let comp: f64 = qp
            .lambda
            .iter()
            .zip(&cur.c)
            .map(|(l, c)| (l * c).abs())
            .sum();
        let scale = cur.f.abs().max(1.0);
        let d_max = qp.d.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let x_max = cur.x.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
        if !qp.elastic && cur.viol <= self.ctol && gd.abs() + comp <= self.tol * scale {
            return Some(SqpStatus::Converged);
        }
        if qp.elastic && d_max <= f64::EPSILON * x_max {
            return Some(SqpStatus::Failed(SqpError::StuckInfeasible));
        }
        if self.it >= self.max_iterations {
            return Some(SqpStatus::MaxIterations);
        }
        // Penalty weights (Powell): at least |λ_i|, decreasing slowly.
        for (mi, li) in self.ws.mu.iter_mut().zip(&qp.lambda) {
            *mi = li.abs().max(0.5 * (*mi + li.abs()));
        }
        // Line search on the ℓ1 merit function.
        let search = line_search(
            &mut self.ev,
            &self.cur,
            &qp.d,
            &self.ws.mu,
            gd,
            self.max_line_search,
        );
        let next = match search {
            Search::Found(p) => p,
            Search::Shape(e) => return Some(SqpStatus::Failed(e.into())),
            Search::Failed {
                no_move,
                non_finite,
            } => {
                if no_move && self.cur.viol <= self.ctol {
                    // The step is below the resolution of x: nothing left to gain.
                    return Some(SqpStatus::Converged);
                }
                if self.reset() {
                    return None;
                }
                return Some(SqpStatus::Failed(SqpError::LineSearch {
                    iteration: self.it + 1,
                    non_finite,
                    kkt: (gd.abs() + comp) / scale,
                    violation: self.cur.viol,
                }));
            }
        };
        // A values-only trial point gets its derivatives now that it is accepted.
        let next = if next.g.is_empty() && n > 0 {
            match self.ev.evaluate(next.x) {
                Ok(p) => p,
                Err(EvalError::NonFinite) => {
                    return Some(SqpStatus::Failed(SqpError::NonFiniteDerivatives {
                        iteration: self.it + 1,
                    }))
                }
                Err(EvalError::Shape(e)) => return Some(SqpStatus::Failed(e.into())),
            }
        } else {
            next
        };
        self.just_reset = false;
        // Damped BFGS update with the new multipliers.
        let ws = &mut self.ws;
        for ((sj, a), c) in ws.s.iter_mut().zip(&next.x).zip(&self.cur.x) {
            *sj = a - c;
        }
        lagrangian_gradient_into(&mut ws.gl_new, &next, &qp.lambda);
        lagrangian_gradient_into(&mut ws.gl_old, &self.cur, &qp.lambda);
        for ((yj, a), c) in ws.y.iter_mut().zip(&ws.gl_new).zip(&ws.gl_old) {
            *yj = a - c;
        }
        damped_bfgs(ws, n);
        self.it += 1;
        self.cur = next;
        if self.cur.viol <= self.ctol
            && self
                .best_feasible
                .as_ref()
                .is_none_or(|(_, b)| self.cur.f < b.f)
        {
            self.best_feasible = Some((self.it, self.cur.clone()));
        }
        let step_norm = dot(&ws.s, &ws.s).sqrt();
        let cur = &self.cur;
        if !self
            .ev
            .problem
            .iteration(self.it, &cur.x, cur.f, cur.viol, step_norm)
        {
            return Some(SqpStatus::Stopped);
        }
        None
    }
}
