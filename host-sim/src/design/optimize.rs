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
//!
//! # Warm starts
//!
//! A design's sizing loop ([`crate::mission::sizing`]) can start from a nearby design's sized
//! vehicle ([`WarmStart`]: scale and last slope of the volume residual) instead of from
//! `initial_scale`. Which start a point gets is fixed by its role in the SQP's sequence of calls:
//!
//! * the initial design: cold (as `ssto simulate`);
//! * a gradient's stencil point `x ± h_i e_i` ([`sqp::Problem::evaluate`]): the base x is
//!   obtained first (from the memo: it was the accepted line-search trial; at the start, the
//!   initial design), then every stencil point starts from the base's scale and slope, the
//!   scale shifted by the previous gradient's finite difference of the sized scale,
//!   `∂s/∂x_i·(±h_i)` (the `ScaleModel` of the previous iterate; none at the first
//!   gradient);
//! * a line-search trial and its speculative stencil points ([`sqp::Problem::values`]): from
//!   the current iterate's scale and slope, the scale moved by the current gradient's model to
//!   the point, `s_k + Σ_i ∂s/∂x_i·(x_i − x_k,i)` (the change bounded to
//!   ±[`MAX_PREDICTED_CHANGE`]·s_k). The current iterate is the point of the last gradient
//!   (the SQP evaluates the gradient at every accepted point before its next line search).
//!
//! What is not warm-started: the result's two recorded evaluations, the optimum and the
//! initial design, which are re-evaluated cold (they are what `ssto simulate` gives for those
//! designs; the optimum's payload can differ from the SQP's record of that point, the last
//! line of the trace, within the sizing tolerance's effect, ≈ 1e-4 kg).
//!
//! **Determinism.** A sized mission is a fixed sequence of IEEE operations on its design and
//! its start, so a record is a function of (x, start). A start is computed from records only
//! (the base's, the previous gradient's stencil's) and from the point's role, never from
//! whether some point happens to be in the memo, and the records are read and the starts
//! computed serially, in the SQP's fixed call order; only the simulations of one call run in
//! parallel, each independent of the others. By induction over the calls, every request is
//! the same (x, start) for any number of worker threads. The memo keys on the bits of x
//! alone: a design's record is that of its first request (a later request of the same x with
//! another start is answered from the memo), and since the sequence of requests is fixed, so
//! is which request was first. (Keying on x and start instead would evaluate one design
//! twice, with different bits, in one gradient and the next line search.)
//!
//! **Resume.** The history records every evaluation with its sizing loop's end (scale, slope,
//! converged; [`super::history`], format 3), bit-exact. A resumed run makes the same calls: the
//! requests the interrupted run had answered are answered from the history with the same
//! records, so the starts derived from them are the same bits, and the first request it had
//! not answered is simulated from the start the uninterrupted run used. A batch cut in the
//! middle (some of its records written) is the same: its starts were computed from records
//! before the batch, its written points are replayed and the others simulated from those
//! starts. Format-2 histories (records sized cold, without their sizing ends) are refused.

use super::history::{History, HistoryError};
use super::memo::Memo;
use super::param::{scale, unscale};
pub use super::problem::Record;
use super::problem::{DesignProblem, N_CONSTRAINTS};
use super::progress::ProgressReporter;
use super::sqp::{self, PointEval, SqpError, SqpStatus};
use crate::mission::config::Mission;
use crate::mission::evaluate::{evaluate, Evaluation};
pub use crate::mission::sizing::WarmStart;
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

/// The largest change of the sized scale a [`ScaleModel`] predicts, relative to its base [-]:
/// a larger prediction (a stencil difference across a step of F, a long trial step) is cut to
/// it; the sizing loop converges from there or falls back to a cold start.
pub const MAX_PREDICTED_CHANGE: f64 = 0.1;

/// The sized scale around the last gradient's base point, to first order: `s(x) ≈ s_b +
/// Σ_i ∂s/∂x_i·(x_i − x_b,i)`, the slopes being the stencil's finite differences of the sized
/// scale (module docs, "Warm starts").
#[derive(Debug, Clone)]
struct ScaleModel {
    /// The base point x_b.
    x: Vec<f64>,
    /// Its sizing loop's end (s_b and the last slope of the volume residual).
    warm: WarmStart,
    /// ∂s/∂x_i (0 where a stencil point's sizing loop did not converge).
    ds_dx: Vec<f64>,
}

impl ScaleModel {
    /// The model of a gradient's stencil (`points[0]` the base, its records `recs`); None when
    /// the base's sizing did not converge.
    fn of(points: &[Vec<f64>], recs: &[Record]) -> Option<Self> {
        let warm = recs.first()?.sizing.warm_start()?;
        let x = points.first()?.clone();
        let ds_dx = (0..x.len())
            .map(|i| {
                let h = points[i + 1][i] - x[i];
                match recs[i + 1].sizing.warm_start() {
                    Some(w) if h != 0.0 => (w.scale - warm.scale) / h,
                    _ => 0.0,
                }
            })
            .collect();
        Some(ScaleModel { x, warm, ds_dx })
    }
    /// The predicted change of s from `from` to `to`, bounded to ±[`MAX_PREDICTED_CHANGE`]·s_b.
    fn change(&self, from: &[f64], to: &[f64]) -> f64 {
        let mut ds = 0.0;
        for ((g, a), b) in self.ds_dx.iter().zip(from).zip(to) {
            ds += g * (b - a);
        }
        let bound = MAX_PREDICTED_CHANGE * self.warm.scale;
        if ds.is_finite() {
            ds.clamp(-bound, bound)
        } else {
            0.0
        }
    }
    /// The warm start at `x`: the predicted scale, the base's slope.
    fn at(&self, x: &[f64]) -> WarmStart {
        WarmStart {
            scale: self.warm.scale + self.change(&self.x, x),
            slope: self.warm.slope,
        }
    }
}

/// The warm start of a stencil point `p` of base `x` whose sizing ended in `base`: the base's
/// scale shifted by the previous gradient's model (if any) and its slope.
fn stencil_start(base: WarmStart, model: Option<&ScaleModel>, x: &[f64], p: &[f64]) -> WarmStart {
    let ds = model.map_or(0.0, |m| m.change(x, p));
    WarmStart {
        scale: base.scale + ds,
        slope: base.slope,
    }
}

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
    /// The scale model of the last gradient ([`sqp::Problem::evaluate`]: the current iterate's).
    model: Option<ScaleModel>,
}

impl Optimizer<'_> {
    /// Records of many points: memo first, the rest simulated in parallel (point i's sizing
    /// loop from `warm[i]`, cold where that is None or `warm` is shorter), inserted (and
    /// written to the history) in the bit order of x.
    fn records(&mut self, points: &[Vec<f64>], warm: &[Option<WarmStart>]) -> Vec<Record> {
        let first = self.memo.request(points);
        let missing = if self.write_error.is_some() {
            Vec::new()
        } else {
            self.memo.missing(points)
        };
        let jobs: Vec<(&[f64], Option<WarmStart>)> = missing
            .iter()
            .map(|&i| (points[i].as_slice(), warm.get(i).copied().flatten()))
            .collect();
        let new = self.problem.simulate(&jobs);
        for (&i, r) in missing.iter().zip(new) {
            if let Err(e) = self.history.append_eval(&points[i], &r) {
                self.write_error.get_or_insert(e);
            }
            self.memo.insert(&points[i], r);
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
        // The base point first (in the memo already but at the start: the accepted trial), then
        // its stencil sized from the base's sizing loop, shifted by the previous gradient's
        // scale model (module docs, "Warm starts").
        let base = self.records(&points[..1], &[]);
        let warm = base.first().and_then(|r| r.sizing.warm_start());
        let starts = |model: Option<&ScaleModel>, pts: &[Vec<f64>]| -> Vec<Option<WarmStart>> {
            pts.iter()
                .map(|p| warm.map(|w| stencil_start(w, model, x, p)))
                .collect()
        };
        let stencil = starts(self.model.as_ref(), &points[1..]);
        let mut recs = base;
        recs.extend(self.records(&points[1..], &stencil));
        // A failed forward point: use the backward one instead.
        let retry = self.problem.backward_retries(x, &points, &recs);
        if !retry.is_empty() {
            let pts: Vec<Vec<f64>> = retry.iter().map(|r| r.1.clone()).collect();
            let back = starts(self.model.as_ref(), &pts);
            let rr = self.records(&pts, &back);
            for ((i, xb), r) in retry.into_iter().zip(rr) {
                points[i + 1] = xb;
                recs[i + 1] = r;
            }
        }
        self.model = ScaleModel::of(&points, &recs);
        self.problem.assemble(x, &points, &recs)
    }
    fn values(&mut self, x: &[f64]) -> Option<(f64, Vec<f64>)> {
        // A line-search trial, with the first SPECULATIVE points of its finite-difference stencil
        // simulated beside it: when the trial is accepted (the usual case), its gradient needs
        // them next, and on two cores they cost no wall time next to the trial itself. Both are
        // sized from the current iterate's scale model (module docs, "Warm starts").
        let mut points = self.problem.fd_points(x);
        points.truncate(1 + SPECULATIVE);
        let starts: Vec<Option<WarmStart>> = points
            .iter()
            .map(|p| self.model.as_ref().map(|m| m.at(p)))
            .collect();
        let r = self
            .records(&points, &starts)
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
        model: None,
    };
    // Iteration 0: the initial design, sized cold (its stencil follows in the SQP's first
    // call, sized from it).
    let r0 = opt
        .records(&[x0.to_vec()], &[])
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
        model: None,
    };
    sqp::Problem::evaluate(&mut opt, x)
}
