//! # sqp — sequential quadratic programming for the design optimizer
//!
//! Minimizes a smooth f(x) over a few variables subject to equality constraints `c_i(x) = 0`,
//! inequality constraints `c_i(x) >= 0` and bounds `lower <= x <= upper` (±∞ allowed), when
//! each [`Problem::evaluate`] is an expensive simulation that returns f, c and their gradients
//! together (the caller computes them, e.g. by parallel finite differences). The design
//! optimizer maximizes payload by minimizing its negative over 9 scaled design parameters.
//!
//! ## Algorithm
//!
//! Line-search SQP after Nocedal & Wright, *Numerical Optimization* (2nd ed., 2006), ch. 18,
//! Algorithm 18.3, with the globalization of Kraft's SLSQP (D. Kraft, *A software package for
//! sequential quadratic programming*, DFVLR-FB 88-28, 1988), which follows Powell (1978):
//!
//! 1. **QP subproblem** at x_k: minimize ½ dᵀB d + ∇fᵀd subject to the linearized
//!    constraints `c + J d = 0` / `c + J d >= 0` and `lower - x <= d <= upper - x`, solved by
//!    the interior-point solver [`clarabel`] (QDLDL direct factorization, single-threaded).
//!    Its multipliers λ (Lagrangian `f - λᵀc`) come with the step.
//! 2. **Elastic mode**: if the linearization is inconsistent, the ℓ1-elastic QP (a
//!    nonnegative slack per inequality, two per equality, cost ρ = 10³·max(1, ‖∇f‖∞) per unit)
//!    is solved instead. It is also used when the plain QP's multipliers exceed ρ but the
//!    elastic step still satisfies the linearized constraints: at degenerate points (HS108:
//!    three constraint gradients parallel at the solution) the multiplier set is unbounded,
//!    the interior-point method returns multipliers of 10⁵…10¹¹, and the penalty weights
//!    built from them stall the line search on 1e-17 rounding violations.
//! 3. **Merit function and line search**: ℓ1 merit φ(x) = f + Σ μ_i·viol_i(x), with Powell's
//!    weights μ_i = max(|λ_i|, ½(μ_i + |λ_i|)); backtracking from α = 1 until the Armijo
//!    condition φ(x + αd) <= φ(x) + 0.1·α·D holds (D = ∇fᵀd - Σ μ_i viol_i, Kraft's η = 0.1),
//!    each cut by safeguarded quadratic interpolation to [0.1, 0.5]·α, at most
//!    [`Options::max_line_search`] trials. Trial points are clamped into the bounds.
//! 4. **Hessian approximation**: B starts as the identity (the variables are scaled) and
//!    gets the BFGS update with Powell's damping (N&W Procedure 18.2, θ threshold 0.2) from
//!    s = x_{k+1} - x_k and y = ∇ₓL(x_{k+1}, λ) - ∇ₓL(x_k, λ), so it stays positive definite.
//!    If a QP solve or a line search fails, B is reset to the identity and the iteration is
//!    retried once; a second failure in a row ends with [`SqpStatus::Failed`].
//!
//! ## Termination (the KKT test)
//!
//! [`SqpStatus::Converged`] when, at the current iterate, the (non-elastic) QP step d with
//! multipliers λ satisfies
//!
//! ```text
//! max violation <= constraint_tolerance   and   |∇fᵀd| + Σ_i |λ_i c_i| <= tolerance · max(1, |f|)
//! ```
//!
//! This is Kraft's test. d = 0 solves the QP exactly when x is a KKT point, and the QP's
//! optimality conditions give ∇fᵀd = -dᵀBd - λᵀc - (bound terms), so a small left side bounds
//! dᵀBd (the step), the complementarity λ_i c_i and, through ∇ₓL = -B d, the stationarity
//! residual. It measures the predicted change of f: f is accurate to about `tolerance`, x only
//! to about √tolerance along weakly curved directions. The practical floor is ~1e-10 (the
//! accuracy of the interior-point QP); asking for less can end in a line-search failure at a
//! point that is optimal to that floor. It is also [`SqpStatus::Converged`] when even the full
//! step d rounds to no change in x at a feasible point. Otherwise the run ends with
//! [`SqpStatus::MaxIterations`] after [`Options::max_iterations`] major iterations,
//! [`SqpStatus::Stopped`] when [`Problem::iteration`] returns false, or [`SqpStatus::Failed`].
//! [`Outcome`] always holds the last accepted (best-merit) iterate. One major iteration costs
//! at most `2·max_line_search` evaluations, so a run makes at most
//! `1 + 2·max_iterations·max_line_search` calls of [`Problem::evaluate`] (typically 1–2 per
//! iteration).
//!
//! ## Failed simulations, determinism
//!
//! An evaluation with a NaN or infinite value anywhere (f, gradient, c or Jacobian) is a
//! failed line-search trial: the step is halved and tried again, so a crashed simulation in
//! part of the design space is stepped around (tested). A large finite penalty works the same
//! way through the Armijo test. Non-finite values at the start, or in every trial of a line
//! search and of its retry, end in [`SqpStatus::Failed`]. Nothing in this module panics on bad
//! numbers or inconsistent lengths; those are also [`SqpStatus::Failed`]. The run is
//! deterministic: there are no threads, no hash-map iteration and no clocks (clarabel's time
//! limit stays infinite), so the same inputs give the same bits (tested).
//!
//! ## Structure (engine + driver)
//!
//! [`minimize`] is a bounded driver loop over one SQP major iteration, `engine::Engine::step`,
//! in the style of OpEn (optimization engine): the engine owns a working memory allocated once
//! per run (Hessian approximation, penalty weights, BFGS scratch vectors) and reused by every
//! step. The QP subproblem (`qp`), the ℓ1 merit line search (`line_search`) and the damped
//! BFGS update (`bfgs`) are in their own modules. Failures are typed: [`SqpError`] inside
//! [`SqpStatus::Failed`].
//!
//! ## Why clarabel and not the `slsqp` crate
//!
//! Both were run on the same Hock–Schittkowski problems with the same analytic derivatives;
//! the comparison table and the reasons are in the documentation of the integration test file
//! `host-sim/tests/sqp_hs.rs`, which holds the Hock–Schittkowski tests. In short: `slsqp` fixes
//! the constraint tolerance to 0, disables Kraft's accuracy test, has no iteration callback or
//! equality constraints in `minimize`, spins on NaN, and needs rustc >= 1.85. `clarabel` is a
//! maintained interior-point QP/conic solver (Oxford control group); used here, it gives the
//! multipliers and the infeasibility detection that the termination test and elastic mode need.

mod bfgs;
mod engine;
mod line_search;
mod qp;

/// One evaluation at x: objective (to MINIMIZE), its gradient, the constraints and their
/// Jacobian (row per constraint).
///
/// `c` holds [`Problem::n_eq`] equality values (`c_i(x) = 0`) first, then [`Problem::n_ineq`]
/// inequality values (`c_i(x) >= 0`); `jac[i]` is the gradient of `c[i]`.
#[derive(Debug, Clone, PartialEq)]
pub struct PointEval {
    /// Objective value.
    pub f: f64,
    /// Gradient of the objective, `dim()` entries.
    pub grad: Vec<f64>,
    /// Constraint values: equalities first, then inequalities `c_i(x) >= 0`.
    pub c: Vec<f64>,
    /// Constraint Jacobian, one row of `dim()` entries per entry of `c`.
    pub jac: Vec<Vec<f64>>,
}

/// The problem: minimize f(x) subject to c_eq(x) = 0, c_ineq(x) >= 0 and the bounds.
pub trait Problem {
    /// Number of variables.
    fn dim(&self) -> usize;
    /// Number of inequality constraints `c_i(x) >= 0`.
    fn n_ineq(&self) -> usize;
    /// Number of equality constraints `c_i(x) = 0`; they come first in [`PointEval::c`].
    fn n_eq(&self) -> usize {
        0
    }
    /// Evaluate everything at x (the caller computes gradients, e.g. by parallel finite
    /// differences).
    fn evaluate(&mut self, x: &[f64]) -> PointEval;
    /// Objective and constraints only, without derivatives, for line-search trial points; `None`
    /// (the default) means "use [`Problem::evaluate`]". A problem whose gradients are expensive
    /// (finite differences of a simulation) returns `Some((f, c))` here, and the solver asks for
    /// the derivatives only at the point the line search accepts.
    fn values(&mut self, _x: &[f64]) -> Option<(f64, Vec<f64>)> {
        None
    }
    /// Called once per major iteration with (iteration, x, f, max constraint violation, step
    /// norm in the units of x); return false to stop.
    fn iteration(&mut self, _it: u32, _x: &[f64], _f: f64, _viol: f64, _step: f64) -> bool {
        true
    }
}

/// Solver settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Maximum number of major (QP) iterations.
    pub max_iterations: u32,
    /// Optimality tolerance of the KKT test, relative to `max(1, |f|)`.
    pub tolerance: f64,
    /// Largest constraint violation accepted at convergence (absolute, units of c).
    pub constraint_tolerance: f64,
    /// Maximum number of trial points (evaluations) in one line search.
    pub max_line_search: u32,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_iterations: 100,
            tolerance: 1e-6,
            constraint_tolerance: 1e-6,
            max_line_search: 10,
        }
    }
}

/// Wrong vector lengths in an evaluation returned by the [`Problem`]: a bug of the caller.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShapeError {
    /// [`Problem::values`] returned the wrong number of constraints.
    #[error("values have {got} constraints, expected {expected}")]
    Values {
        /// Constraint values returned.
        got: usize,
        /// `n_eq() + n_ineq()`.
        expected: usize,
    },
    /// [`Problem::evaluate`] returned vectors of the wrong lengths.
    #[error(
        "evaluation has {grad} gradient entries, {c} constraints and {jac} Jacobian rows; \
         expected {n}, {m} and {m}"
    )]
    Evaluation {
        /// Gradient entries returned.
        grad: usize,
        /// Constraint values returned.
        c: usize,
        /// Jacobian rows returned.
        jac: usize,
        /// `dim()`.
        n: usize,
        /// `n_eq() + n_ineq()`.
        m: usize,
    },
    /// One Jacobian row has the wrong length.
    #[error("Jacobian row {row} has {got} entries, expected {n}")]
    JacobianRow {
        /// Row index (constraint number).
        row: usize,
        /// Entries in that row.
        got: usize,
        /// `dim()`.
        n: usize,
    },
}

/// Why a QP subproblem could not be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QpError {
    /// Even the ℓ1-elastic QP (always feasible in exact arithmetic) was reported infeasible.
    #[error("the elastic QP is infeasible")]
    ElasticInfeasible,
    /// clarabel rejected the problem data or settings.
    #[error("clarabel setup: {message}")]
    Setup {
        /// clarabel's message.
        message: String,
    },
    /// clarabel stopped with a status other than solved or primal infeasible.
    #[error("clarabel status {status:?}")]
    Status {
        /// clarabel's termination status.
        status: clarabel::solver::SolverStatus,
    },
    /// clarabel returned NaN or infinite values.
    #[error("clarabel returned a non-finite solution")]
    NonFinite,
}

/// Why the solver could not go on ([`SqpStatus::Failed`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SqpError {
    /// `x0`, `lower` and `upper` do not have [`Problem::dim`] entries.
    #[error(
        "x0, lower and upper have {x0}, {lower} and {upper} entries; the problem has {n} variables"
    )]
    Lengths {
        /// Entries of `x0`.
        x0: usize,
        /// Entries of `lower`.
        lower: usize,
        /// Entries of `upper`.
        upper: usize,
        /// [`Problem::dim`].
        n: usize,
    },
    /// A NaN bound, `lower > upper`, or a non-finite start value.
    #[error("variable {index}: x0 = {x0}, bounds [{lower}, {upper}]")]
    Variable {
        /// Variable index.
        index: usize,
        /// Its start value (units of x).
        x0: f64,
        /// Its lower bound (units of x).
        lower: f64,
        /// Its upper bound (units of x).
        upper: f64,
    },
    /// [`Problem::dim`] is 0.
    #[error("the problem has no variables")]
    NoVariables,
    /// The evaluation at the (clamped) start has a NaN or infinite value.
    #[error("non-finite evaluation at the starting point")]
    NonFiniteStart,
    /// An evaluation had the wrong vector lengths.
    #[error(transparent)]
    Shape(#[from] ShapeError),
    /// The QP subproblem failed twice in a row (before and after a Hessian reset).
    #[error("QP subproblem failed: {0}")]
    Qp(#[from] QpError),
    /// The elastic step is zero at an infeasible point.
    #[error("stuck at an infeasible point (the linearized constraints are inconsistent)")]
    StuckInfeasible,
    /// The line search failed twice in a row (before and after a Hessian reset).
    #[error(
        "line search failed at iteration {iteration} ({non_finite} non-finite evaluations; \
         KKT measure {kkt:.1e}, violation {violation:.1e})"
    )]
    LineSearch {
        /// The major iteration that failed (1-based).
        iteration: u32,
        /// Non-finite trial evaluations in the last line search.
        non_finite: u32,
        /// KKT measure `(|∇fᵀd| + Σ|λ_i c_i|) / max(1, |f|)` at the current iterate.
        kkt: f64,
        /// Largest constraint violation at the current iterate (units of c).
        violation: f64,
    },
    /// The derivatives at the point the line search accepted are not finite.
    #[error("derivatives not finite at the accepted point of iteration {iteration}")]
    NonFiniteDerivatives {
        /// The major iteration (1-based).
        iteration: u32,
    },
}

/// How the solver stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum SqpStatus {
    /// The KKT test passed at a feasible point.
    Converged,
    /// `max_iterations` major iterations were done without passing the KKT test.
    MaxIterations,
    /// [`Problem::iteration`] returned false.
    Stopped,
    /// The solver could not go on (bad input, non-finite evaluations, QP or line-search
    /// failure); the outcome still holds the best iterate.
    Failed(SqpError),
}

/// The result: the last accepted iterate (the best one in the merit-function sense), unless the
/// run ended at an infeasible iterate after accepting a feasible one: then the best feasible
/// accepted iterate (lowest objective), flagged by [`Outcome::incumbent`].
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Final point (units of x).
    pub x: Vec<f64>,
    /// Objective at `x` (NaN if no finite evaluation was obtained).
    pub f: f64,
    /// Largest constraint violation at `x` (NaN if no finite evaluation was obtained).
    pub max_violation: f64,
    /// Major iterations done.
    pub iterations: u32,
    /// Calls to [`Problem::evaluate`] and [`Problem::values`].
    pub evaluations: u32,
    /// Why the solver stopped.
    pub status: SqpStatus,
    /// `Some(k)`: the run ended at an infeasible iterate, and `x` is the best feasible accepted
    /// iterate instead, the one of major iteration `k` (0 = the start). `None`: `x` is the
    /// last accepted iterate.
    pub incumbent: Option<u32>,
}

/// Minimizes `problem` from `x0` within `lower <= x <= upper` (infinite bounds allowed).
///
/// A bounded driver loop over the engine's major iterations: each step either ends the run,
/// accepts a new iterate, or resets the Hessian approximation after a failure (at most once in
/// a row), so `2·max_iterations + 2` steps always suffice.
///
/// Never panics on bad numbers: wrong lengths, inconsistent bounds, a non-finite start and
/// persistent NaN/infinite evaluations all end in [`SqpStatus::Failed`].
pub fn minimize(
    problem: &mut dyn Problem,
    x0: &[f64],
    lower: &[f64],
    upper: &[f64],
    options: &Options,
) -> Outcome {
    let mut engine = match engine::Engine::init(problem, x0, lower, upper, options) {
        Ok(e) => e,
        Err(failed) => return failed,
    };
    let bound = 2 * u64::from(options.max_iterations) + 2;
    for _ in 0..bound {
        if let Some(status) = engine.step() {
            return engine.finish(status);
        }
    }
    // Not reached (see above); a total fallback.
    engine.finish(SqpStatus::MaxIterations)
}
