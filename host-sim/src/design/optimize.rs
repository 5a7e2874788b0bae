//! The design optimizer: SQP ([`super::sqp`]) over the nine Table 1 parameters
//! ([`super::param`]), maximizing payload at fixed TOGW (the paper's main loop, Fig. 5).
//!
//! [`optimize`] wires the parts together: the [`DesignProblem`] (x → f, c and the FD stencil),
//! the [`Memo`] (every evaluation once, keyed on the bits of x), the [`History`] file and the
//! [`ProgressReporter`]. Cache look-ups and insertions and the history writes happen serially
//! in the fixed point order, the simulations of one stencil in parallel (rayon), so the
//! results are bit-identical for any number of worker threads. A line-search trial is simulated
//! together with the first [`SPECULATIVE`] points of its own finite-difference stencil (needed when
//! the trial is accepted; `docs/performance.md`).

use super::history::{History, HistoryError};
use super::memo::Memo;
use super::param::{scale, unscale};
pub use super::problem::Record;
use super::problem::{DesignProblem, N_CONSTRAINTS};
use super::progress::ProgressReporter;
use super::sqp::{self, PointEval, SqpError, SqpStatus};
use crate::mission::config::Mission;
use crate::mission::evaluate::{evaluate, Evaluation};
use crate::mission::sizing::WarmStart;
use guidance_core::DesignParameters;
use std::path::PathBuf;

pub use super::history::{load_history, HistoryIdentity};
pub use super::param::{DesignParam, DESIGN_PARAMS, N};
pub use super::problem::{CONSTRAINT_MARGIN, FAILED_OBJECTIVE, PAYLOAD_REF_KG};
pub use super::progress::{Progress, STALL_STEP};
pub use super::sweep::sweep;

/// The embedded initial design of `ssto optimize`: the four round-valued Table 1 parameters
/// (q_cruise 90 kPa, ε 60, A_t 0.1 m², ram/scramjet inlet 24 m²) at their values, which are the
/// tops of their ranges ([`DESIGN_PARAMS`]: the paper's round values read as the limits of its
/// preliminary sensitivity analysis), and the five others at the centres of their ranges
/// (ascent γ̇ 1.65e-3 rad/s, pull-up γ̇ 5.1e-5 rad/s, M_pull 14.5, THR 27.5 %, turboramjet inlet
/// 6.5 m²): a start taken from the ranges, not from the answer (`docs/model.md`).
pub const INITIAL_DESIGN: DesignParameters = DesignParameters {
    ascent_gamma_rate_rad_s: 1.65e-3,
    pullup_gamma_rate_rad_s: 5.1e-5,
    mach_pull: 14.5,
    thr: 27.5,
    turboramjet_inlet_area_m2: 6.5,
    ..DesignParameters::TABLE_1
};

/// Why an optimization could not run (or stopped: a history write error ends the run).
#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    /// The run directory or its history file could not be created, read or written.
    #[error(transparent)]
    History(#[from] HistoryError),
}

/// Optimizer settings.
#[derive(Debug, Clone)]
pub struct OptimizeOptions {
    /// Iteration bound of the SQP.
    pub max_iterations: u32,
    /// SQP tolerance (relative, see [`sqp::Options::tolerance`]).
    pub tolerance: f64,
    /// Directory of `history.jsonl` (None: no history).
    pub dir: Option<PathBuf>,
    /// Load the existing history first.
    pub resume: bool,
}

/// How an optimization ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OptimizeStatus {
    /// The SQP's KKT test passed, or the steps stalled below [`STALL_STEP`].
    Converged,
    /// The line search failed at the gradient's noise level.
    Stalled,
    /// The iteration bound was reached.
    MaxIterations,
    /// The SQP could not go on.
    Failed,
}

impl OptimizeStatus {
    /// The status of an SQP run.
    pub fn of(s: &SqpStatus) -> Self {
        match s {
            SqpStatus::Converged | SqpStatus::Stopped => OptimizeStatus::Converged,
            SqpStatus::MaxIterations => OptimizeStatus::MaxIterations,
            SqpStatus::Failed(SqpError::LineSearch { .. }) => OptimizeStatus::Stalled,
            SqpStatus::Failed(_) => OptimizeStatus::Failed,
        }
    }
    /// The name in `result.json`: `converged`, `stalled`, `max_iterations` or `failed`.
    pub fn as_str(&self) -> &'static str {
        match self {
            OptimizeStatus::Converged => "converged",
            OptimizeStatus::Stalled => "stalled",
            OptimizeStatus::MaxIterations => "max_iterations",
            OptimizeStatus::Failed => "failed",
        }
    }
}

impl std::fmt::Display for OptimizeStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Result of an optimization.
#[derive(Debug, Clone)]
pub struct OptimizeResult {
    /// Exit status.
    pub status: OptimizeStatus,
    /// The SQP's own status (what ended the run).
    pub sqp_status: SqpStatus,
    /// SQP iterations.
    pub iterations: u32,
    /// Distinct designs evaluated.
    pub evaluations: u32,
    /// Flights of their sizing loops (a resumed run counts its history's flights too).
    pub sizing_flights: u64,
    /// The optimum design.
    pub design: DesignParameters,
    /// The initial design.
    pub initial_design: DesignParameters,
    /// The initial design's evaluation.
    pub initial: Evaluation,
    /// The optimum's evaluation (trajectory recorded).
    pub optimum: Evaluation,
    /// Payload per iteration (iteration, kg).
    pub trace: Vec<(u32, f64)>,
    /// `Some(k)`: the run ended at an infeasible iterate, and [`Self::design`] is the best
    /// feasible accepted iterate instead, that of iteration `k` ([`sqp::Outcome::incumbent`]).
    pub incumbent: Option<u32>,
}

impl OptimizeResult {
    /// What ended the run, in words.
    pub fn status_detail(&self) -> String {
        let what = match &self.sqp_status {
            SqpStatus::Converged => "SQP KKT test met".to_string(),
            SqpStatus::Stopped => {
                format!("step below {STALL_STEP} (scaled) in two successive iterations")
            }
            SqpStatus::MaxIterations => "iteration bound reached".to_string(),
            SqpStatus::Failed(e) => e.to_string(),
        };
        match self.incumbent {
            Some(k) => format!(
                "{what}; the last iterate violated a constraint, so the result is the best \
                 feasible iterate, that of iteration {k}"
            ),
            None => what,
        }
    }
}

/// Points of a line-search trial's finite-difference stencil simulated together with the trial
/// ([`sqp::Problem::values`]): a fixed count, not the number of worker threads, so that the
/// evaluations (and the history file) are the same for any thread count; the memo makes every
/// result the same bits whether a point was simulated speculatively or when it was needed.
pub const SPECULATIVE: usize = 1;

/// The SQP's view of the design problem: problem, memo, history and progress together.
struct Optimizer<'a> {
    problem: DesignProblem<'a>,
    memo: Memo,
    history: History,
    progress: ProgressReporter<'a>,
    /// The first history write error: the run stops at the next iteration and fails with it
    /// (no further simulation meanwhile).
    write_error: Option<HistoryError>,
    /// Sizing flights of the designs requested so far.
    flights: u64,
}

impl Optimizer<'_> {
    /// Records of many points: memo first, the rest simulated in parallel (each sizing loop
    /// from `warm` if given), inserted (and written to the history) in the bit order of x.
    fn records(&mut self, points: &[Vec<f64>], warm: Option<WarmStart>) -> Vec<Record> {
        let first = self.memo.request(points);
        let missing = if self.write_error.is_some() {
            Vec::new()
        } else {
            self.memo.missing(points)
        };
        let new = self.problem.simulate(&missing, warm);
        for (p, r) in missing.iter().zip(new) {
            if let Err(e) = self.history.append_eval(p, &r) {
                self.write_error.get_or_insert(e);
            }
            self.memo.insert(p, r);
        }
        let recs: Vec<Record> = points
            .iter()
            .map(|p| self.memo.get(p).unwrap_or(Record::FAILED))
            .collect();
        for i in first {
            self.flights += u64::from(recs[i].sizing.flights);
        }
        recs
    }
}

impl sqp::Problem for Optimizer<'_> {
    fn dim(&self) -> usize {
        N
    }
    fn n_ineq(&self) -> usize {
        N_CONSTRAINTS
    }
    fn evaluate(&mut self, x: &[f64]) -> PointEval {
        let mut points = self.problem.fd_points(x);
        let mut recs = self.records(&points, None);
        // A failed forward point: use the backward one instead.
        let retry = self.problem.backward_retries(x, &points, &recs);
        if !retry.is_empty() {
            let pts: Vec<Vec<f64>> = retry.iter().map(|r| r.1.clone()).collect();
            let rr = self.records(&pts, None);
            for ((i, xb), r) in retry.into_iter().zip(rr) {
                points[i + 1] = xb;
                recs[i + 1] = r;
            }
        }
        self.problem.assemble(x, &points, &recs)
    }
    fn values(&mut self, x: &[f64]) -> Option<(f64, Vec<f64>)> {
        // A line-search trial, with the first SPECULATIVE points of its finite-difference stencil
        // simulated beside it: when the trial is accepted (the usual case), its gradient needs
        // them next, and on two cores they cost no wall time next to the trial itself.
        let mut points = self.problem.fd_points(x);
        points.truncate(1 + SPECULATIVE);
        let r = self
            .records(&points, None)
            .first()
            .copied()
            .unwrap_or(Record::FAILED);
        let (f, c) = self.problem.f_c(&r);
        Some((f, c.to_vec()))
    }
    fn iteration(&mut self, it: u32, x: &[f64], f: f64, viol: f64, step: f64) -> bool {
        let r = self.memo.get(x);
        let payload = r.map(|r| r.payload_kg).unwrap_or(-f * PAYLOAD_REF_KG);
        let evaluations = self.memo.evaluations();
        if let Err(e) = self
            .history
            .append_iteration(it, payload, viol, step, evaluations)
        {
            self.write_error.get_or_insert(e);
        }
        let go_on = self.progress.report(it, payload, viol, step, evaluations);
        go_on && self.write_error.is_none()
    }
}

/// Optimize `mission`'s design (its `[design]` is the initial design).
pub fn optimize(
    mission: &Mission,
    options: &OptimizeOptions,
    progress: &mut dyn FnMut(&Progress),
) -> Result<OptimizeResult, OptimizeError> {
    let initial_design = mission.design_parameters();
    let x0 = scale(&initial_design);
    let (history, records) = match &options.dir {
        Some(dir) => History::open(dir, options.resume, &HistoryIdentity::of(mission)?)?,
        None => (History::none(), Default::default()),
    };
    let mut opt = Optimizer {
        problem: DesignProblem::new(mission),
        memo: Memo::with_records(records),
        history,
        progress: ProgressReporter::new(progress, options.max_iterations),
        write_error: None,
        flights: 0,
    };
    // Iteration 0: the initial design, with its finite-difference stencil (the SQP's first call
    // needs it: simulated together, in parallel).
    let stencil = opt.problem.fd_points(&x0);
    let r0 = opt
        .records(&stencil, None)
        .first()
        .copied()
        .unwrap_or(Record::FAILED);
    let (_, c0) = r0.f_c(mission);
    let v0 = c0.iter().fold(0.0f64, |a, c| a.max(-c));
    sqp::Problem::iteration(&mut opt, 0, &x0, r0.f_c(mission).0, v0, 0.0);
    let lower = vec![0.0; N];
    let upper = vec![1.0; N];
    let out = sqp::minimize(
        &mut opt,
        &x0,
        &lower,
        &upper,
        &sqp::Options {
            max_iterations: options.max_iterations,
            tolerance: options.tolerance,
            ..sqp::Options::default()
        },
    );
    if let Some(e) = opt.write_error.take() {
        return Err(e.into());
    }
    let design = unscale(&out.x, &initial_design);
    let mut m_opt = *mission;
    m_opt.design = design;
    // The two recorded evaluations of the result, side by side.
    let (optimum, initial) = rayon::join(|| evaluate(&m_opt, true), || evaluate(mission, true));
    Ok(OptimizeResult {
        status: OptimizeStatus::of(&out.status),
        sqp_status: out.status,
        iterations: out.iterations,
        evaluations: opt.memo.evaluations(),
        sizing_flights: opt.flights,
        design,
        initial_design,
        initial,
        optimum,
        trace: opt.progress.into_trace(),
        incumbent: out.incumbent,
    })
}

/// The objective, constraints and their finite-difference derivatives at scaled point `x` (one
/// base evaluation plus the nine perturbed ones, in parallel, no memo from earlier calls): the
/// unit of work of one SQP gradient, for benchmarks.
pub fn gradient_at(mission: &Mission, x: &[f64]) -> PointEval {
    let mut quiet = |_: &Progress| {};
    let mut opt = Optimizer {
        problem: DesignProblem::new(mission),
        memo: Memo::default(),
        history: History::none(),
        progress: ProgressReporter::new(&mut quiet, 0),
        write_error: None,
        flights: 0,
    };
    sqp::Problem::evaluate(&mut opt, x)
}
