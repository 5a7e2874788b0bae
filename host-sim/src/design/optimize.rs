//! The design optimizer: SQP ([`super::sqp`]) over the nine Table 1 parameters
//! ([`super::param`]), maximizing payload at fixed TOGW (the paper's main loop, Fig. 5).
//!
//! [`optimize`] wires the parts together: the [`DesignProblem`] (x → f, c and the FD stencil),
//! the [`Memo`] (every sized evaluation once, keyed on the bits of x; the gradient probes in a
//! [`ProbeMemo`] keyed on x and the scale), the [`History`] file and the [`ProgressReporter`].
//! Cache look-ups and insertions and the history writes happen serially in the fixed point
//! order, the simulations of one batch in parallel (rayon), so the results are bit-identical
//! for any number of worker threads.
//!
//! # Gradients
//!
//! f and c are functions of the *sized* mission: a point's vehicle scale s*(x) is the root of
//! its tanks' volume residual H(x, s) = 0 (`mission::sizing`), which takes 3–7 flights one
//! after the other. A gradient does not size its stencil. It flies each point once at a fixed
//! scale (a *probe*, `mission::sizing::probe`) and carries the result to the scale its tanks
//! need, to first order (the implicit function theorem on H):
//!
//! ```text
//! H_s = (H(x, s(1+δ)) − H(x, s))/(s·δ)       V_s likewise, for V = payload, q_max, n_max, α_max
//! lin(V)(p) = V(p) − V_s·H(p)/H_s             s*(p) ≈ s_p − H(p)/H_s
//! V*(x + h e_i) ≈ V(x) + lin(V)(x + h e_i, s_i) − lin(V)(x, s)
//! ```
//!
//! (δ = [`SCALE_STEP`], s the base's sized scale, V(x) the base's values re-estimated from its
//! own probes, `lin(V)(x, s)`, which the gradient returns as f and c: a line-search trial near
//! x flies its pair near s and is compared with a value of the same kind; compared with the
//! base's record, the line search saw the roughness of H between two linearizations, 0.55 kg on
//! the stationary fit, as a step at α → 0). The two base probes at s
//! and s(1+δ) and one probe per stencil point make 11 flights, all independent, instead of 9
//! sized stencil points of ≈ 3–4 flights each in turn. The derivatives in s are taken at the
//! base, so a stencil point far from its own s* carries the cross term ∂²V/∂x∂s·h·Δs (3 %
//! of the turboramjet inlet's derivative at the initial design, where Δs = 0.2 %): each stencil
//! point is therefore probed at its predicted scale s_i = s + Σ ∂s/∂x_j·Δx_j from the last
//! gradient's scale model, and a gradient without a model (the run's first, or one after a
//! model-less gradient) probes its stencil twice (at s, then at the scales its first pass
//! predicts; 20 flights). `host-sim/tests/probe_gradient.rs` checks both against the sized
//! stencil at the initial design: the worst derivative error, relative to max(|sized|, 5 % of
//! its row's largest), is 3.2e-4 (df/dx) and 6.2e-4 (dc/dx) for the twice-probed first
//! gradient and 2.2e-6 / 2.9e-6 with a model. Where a base probe fails or H_s is not a
//! descent slope, the gradient sizes its whole stencil (warm starts, below); a failed stencil
//! probe is replaced by its backward probe, and where that fails too, that one point is sized.
//! Gradient probes are not written to the history: a resumed run flies them again, to the same
//! bits, and counts them again.
//!
//! (Flying a trial's gradient probes beside its sequential sizing loop, at the scale the model
//! predicts for it, was tried and dropped: on the embedded mission the first trial of a line
//! search was accepted in 5 of 35 line searches, and its sized scale was then 3e-4–5e-3 away
//! from the prediction, so the probes were usable twice. Reusing a linearized trial's probe
//! pair as its gradient's base probes was dropped too: 2 flights fewer per iteration, but the
//! embedded run ended `stalled` at 30,362 kg.)
//!
//! # Trials
//!
//! A line-search trial x needs f and c only, and a sizing loop is sequential. The trial is
//! instead flown as a pair of probes, at the scale s_p the current gradient's scale model
//! predicts for it and at s_p(1 + δ), in parallel, and carried to its sized scale by a Newton
//! step on H with the pair's own slope:
//!
//! ```text
//! H_s = (H(x, s_p(1+δ)) − H(x, s_p))/(s_p·δ)     Δs = −H(x, s_p)/H_s
//! s*(x) ≈ s_p + Δs                               V*(x) ≈ V(x, s_p) + V_s·Δs
//! ```
//!
//! The pair's slope is a forward difference, off by ≈ 3e-3 relative, so one step leaves an
//! error of ≈ 3e-3·Δs (a review measured 37.6 kg of payload and 630 Pa of q_max on the long
//! first steps of the embedded run with that step alone). Where |Δs| > [`REFINE_CHANGE`]·s_p
//! the trial is refined: a probe at the estimate, and a secant step through the last two
//! probes, at most [`MAX_REFINE`] times (each one flight after the other). Measured against
//! the sized evaluation (`host-sim/tests/probe_gradient.rs`, steps of 0.005, 0.05 and 0.15
//! scaled from the initial design): 2.4e-3 kg (the pair alone), 3.8e-3 kg (one refining
//! probe) and 1.0e-4 kg (two), for payload changes of 437, 3,923 and 9,133 kg, within 1 Pa of
//! q_max. The record is marked `linearized` (its `sizing.scale` the estimate, `sizing.slope`
//! the last secant's H_s, its 2–4 flights booked with it) and is the base of the next
//! gradient, whose probes fly around that scale. A long step (beyond
//! [`LINEARIZED_MAX_CHANGE`]·s_p from the pair, both in orbit), or a refining probe that fails
//! or whose step is not a bounded descent step, sends the trial to the sizing loop, its
//! probes' flights booked with it: at most [`TRIAL_MAX_FLIGHTS`] flights from the warm start,
//! without the cold fall-back, an unconverged loop a failed trial (one such trial of the
//! embedded run had taken its pair and 40 sizing flights, warm and then cold, and ended out
//! of orbit). A pair whose flights both failed, one of which reached
//! the orbit and the other not (the mission's status steps within δ of scale), both of which
//! missed it near the estimate, or whose H_s is not a descent slope, makes a failed trial (the
//! line search steps back): sizing such trials took 6–56 flights and ended out of orbit in 10
//! of 15 cases on one embedded run. The run's first gradient base, the initial design, is sized
//! cold; so are the result's two evaluations, so the optimum's payload can differ from the
//! SQP's record of that point (the last line of the trace, a linearized value: 7.2e-3 kg at the
//! embedded optimum, 1.2e-6 kg at the stationary fit's).
//!
//! # Warm starts
//!
//! A design's sizing loop ([`crate::mission::sizing`]) can start from a nearby design's sized
//! vehicle ([`WarmStart`]: scale and last slope of the volume residual) instead of from
//! `initial_scale`. Which start a point gets is fixed by its role in the SQP's sequence of calls:
//!
//! * the initial design: cold (as `ssto simulate`);
//! * a line-search trial ([`sqp::Problem::values`]) whose probes are not usable ("Trials"):
//!   from the current iterate's scale and slope, the scale moved by the current gradient's
//!   model to the point, `s_k + Σ_i ∂s/∂x_i·(x_i − x_k,i)` (the change bounded to
//!   ±[`MAX_PREDICTED_CHANGE`]·s_k), at most [`TRIAL_MAX_FLIGHTS`] flights and no cold
//!   fall-back; cold while there is no model. The current iterate is the
//!   point of the last gradient (the SQP evaluates the gradient at every accepted point before
//!   its next line search);
//! * a sized stencil point `x ± h_i e_i` (where probing fails): from the base's scale and
//!   slope, the scale shifted by the previous gradient's model, `∂s/∂x_i·(±h_i)`.
//!
//! **Determinism.** A sized mission is a fixed sequence of IEEE operations on its design and
//! its start, so a record is a function of (x, start); a probe is a function of (x, s). A start
//! or a probe's scale is computed from records and probes only (the base's, the previous
//! gradient's stencil's) and from the point's role in the sequence of calls, and the records are read and
//! the starts computed serially, in the SQP's fixed call order; only the simulations of one
//! call run in parallel, each independent of the others. By induction over the calls, every
//! request is the same (x, start) for any number of worker threads. The memo keys on the bits
//! of x alone: a design's record is that of its first request (a later request of the same x,
//! trial or stencil, is answered from the memo, also a failed trial's record: a bounded trial
//! sizing that did not converge is a failed record of that x), and since the sequence of
//! requests is fixed, so is which request was first. (Keying on x and start instead would evaluate one design
//! twice, with different bits, in one gradient and the next line search.) A trial's probes do
//! not enter the probe memo: they belong to its record, which carries their flights.
//!
//! **Resume.** The history records every evaluation with its sizing loop's end (scale, slope,
//! converged, linearized; [`super::history`], format 6), bit-exact. A resumed run makes the
//! same calls: the requests the interrupted run had answered are answered from the history
//! with the same records, so the starts and probe scales derived from them are the same bits,
//! and the first request it had not answered is simulated from the start the uninterrupted run
//! used. A batch cut in the middle (some of its records written) is the same: its starts were
//! computed from records before the batch, its written points are replayed and the others
//! simulated from those starts. Older formats (2: records sized cold, without their sizing
//! ends; 3: no linearized trials; 4: unrefined trials) are refused. The gradient probes are not in the history: a
//! resumed run flies them again, at the scales derived from the same records, to the same
//! bits.

use super::history::{History, HistoryError};
use super::memo::{Memo, ProbeMemo};
use super::param::{scale, unscale};
pub use super::problem::Record;
use super::problem::{DesignProblem, Done, Job, Probe, N_CONSTRAINTS};
use super::progress::ProgressReporter;
use super::sqp::{self, PointEval, SqpError, SqpStatus};
use crate::mission::config::Mission;
use crate::mission::evaluate::{evaluate, Evaluation};
use crate::mission::sizing::SizingEnd;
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
    /// Flights of those evaluations: their sizing loops and the line-search trials' own
    /// probes (a resumed run counts its history's flights too).
    pub sizing_flights: u64,
    /// Gradient probe flights (one flight each, at a fixed scale; module docs, "Gradients"); a
    /// resumed run flies and counts them again.
    pub probe_flights: u64,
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

/// The relative step of the scale probe [-]: a gradient's derivatives in the scale are
/// forward differences between the base design flown at s and at s·(1 + `SCALE_STEP`) (module
/// docs, "Gradients"). 1e-3 is above the ≈ 1e-5 roughness of the volume residual in s
/// (`docs/performance.md`) and below the stencil's own scale changes (≈ 1e-3–1e-2).
pub const SCALE_STEP: f64 = 1e-3;

/// The largest Newton step of a line-search trial's probes, relative to the probed scale [-]:
/// beyond it the trial is sized instead (module docs, "Trials").
pub const LINEARIZED_MAX_CHANGE: f64 = 1e-2;

/// A trial's Newton step beyond this fraction of the probed scale [-] is refined by a probe at
/// its estimate and a secant step (module docs, "Trials"): the pair's slope is a forward
/// difference, off by ≈ 3e-3 relative, so one step leaves ≈ 3e-3 of itself.
pub const REFINE_CHANGE: f64 = 1e-4;

/// The most refining probes of one trial [-] (each one flight after the other).
pub const MAX_REFINE: u32 = 2;

/// The most sizing flights of a line-search trial that its probes could not carry [-]: a
/// loop that has not converged by then (or meets a failed flight) makes a failed trial, with
/// no cold fall-back (module docs, "Trials"). The sized trials that converged took 5–6
/// flights from their warm start on the embedded run; one that did not took 40 (a warm loop
/// and its cold fall-back, out of orbit in the end). A trial without a warm start (no scale
/// model yet) is sized as any design, unbounded.
pub const TRIAL_MAX_FLIGHTS: u32 = 8;

/// The largest change of the sized scale a `ScaleModel` predicts, relative to its base [-]:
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
    /// The gradient probes flown so far.
    probes: ProbeMemo,
    /// Probe flights requested so far.
    probe_flights: u64,
}

impl<'a> Optimizer<'a> {
    /// An optimizer of `mission` with its memo, history and progress output, nothing run yet.
    fn new(
        mission: &'a Mission,
        memo: Memo,
        history: History,
        progress: ProgressReporter<'a>,
    ) -> Self {
        Optimizer {
            problem: DesignProblem::new(mission),
            memo,
            history,
            progress,
            write_error: None,
            flights: 0,
            model: None,
            probes: ProbeMemo::default(),
            probe_flights: 0,
        }
    }

    /// Records of many points: memo first, the rest simulated in parallel (point i's sizing
    /// loop from `warm[i]`, cold where that is None or `warm` is shorter), inserted (and
    /// written to the history) in the bit order of x.
    fn records(&mut self, points: &[Vec<f64>], warm: &[Option<WarmStart>]) -> Vec<Record> {
        self.batch(points, warm, &[], None).0
    }

    /// The probes `(x, s)` (probe memo first, the rest flown in parallel).
    fn probes(&mut self, jobs: &[(Vec<f64>, f64)]) -> Vec<Probe> {
        self.batch(&[], &[], jobs, None).1
    }

    /// Sized records of `points` (as [`Self::records`]) and `probes`, the simulations of both
    /// in one parallel batch. `trial = Some(extra)`: the points are line-search trials, sized
    /// as [`Job::SizeTrial`] where they have a warm start (at most [`TRIAL_MAX_FLIGHTS`], no
    /// cold fall-back), and `extra` flights (their unusable probes) are booked with each newly
    /// simulated record.
    fn batch(
        &mut self,
        points: &[Vec<f64>],
        warm: &[Option<WarmStart>],
        probes: &[(Vec<f64>, f64)],
        trial: Option<u32>,
    ) -> (Vec<Record>, Vec<Probe>) {
        let extra = trial.unwrap_or(0);
        let first = self.memo.request(points);
        self.probe_flights += self.probes.request(probes);
        let (missing, missing_probes) = if self.write_error.is_some() {
            (Vec::new(), Vec::new())
        } else {
            (self.memo.missing(points), self.probes.missing(probes))
        };
        let mut jobs: Vec<Job> = missing
            .iter()
            .map(|&i| {
                let (p, w) = (points[i].as_slice(), warm.get(i).copied().flatten());
                match (trial, w) {
                    (Some(_), Some(_)) => Job::SizeTrial(p, w, TRIAL_MAX_FLIGHTS),
                    _ => Job::Size(p, w),
                }
            })
            .collect();
        jobs.extend(
            missing_probes
                .iter()
                .map(|&i| Job::Probe(probes[i].0.as_slice(), probes[i].1)),
        );
        let mut done = self.problem.run(&jobs).into_iter();
        for &i in &missing {
            let mut r = match done.next() {
                Some(Done::Sized(r)) => r,
                _ => Record::FAILED,
            };
            r.sizing.flights = r.sizing.flights.saturating_add(extra);
            if let Err(e) = self.history.append_eval(&points[i], &r) {
                self.write_error.get_or_insert(e);
            }
            self.memo.insert(&points[i], r);
        }
        for &i in &missing_probes {
            let p = match done.next() {
                Some(Done::Probe(p)) => p,
                _ => Probe::FAILED,
            };
            self.probes.insert(&probes[i].0, probes[i].1, p);
        }
        let recs: Vec<Record> = points
            .iter()
            .map(|p| self.memo.get(p).unwrap_or(Record::FAILED))
            .collect();
        for i in first {
            self.flights += u64::from(recs[i].sizing.flights);
        }
        let probed = probes
            .iter()
            .map(|(x, s)| self.probes.get(x, *s).unwrap_or(Probe::FAILED))
            .collect();
        (recs, probed)
    }

    /// A line-search trial's record from its probes (module docs, "Trials"): the pair at `x`,
    /// scale `s` and s·(1 + [`SCALE_STEP`]), then up to [`MAX_REFINE`] refining probes at the
    /// estimates while a step exceeds [`REFINE_CHANGE`]; recorded in the memo and the history
    /// as `x`'s evaluation. `Err(flights)` where the probes cannot be used (a long step,
    /// [`TrialStep::Unusable`]; a refining probe that failed; a step that is not a bounded
    /// descent step): the caller sizes the trial and books those flights with it. The probes bypass the probe
    /// memo (they belong to this evaluation only), so a resumed run, which answers `x` from
    /// its history, flies none of them and counts the same flights.
    fn linearized_trial(&mut self, x: &[f64], s: f64) -> Result<Record, u32> {
        if self.write_error.is_some() {
            return Err(0);
        }
        let su = s * (1.0 + SCALE_STEP);
        let pair = self.fly_probes(&[Job::Probe(x, s), Job::Probe(x, su)]);
        let (p0, pu) = (pair[0], pair[1]);
        let r = match trial_step(&p0, &pu, su - s) {
            TrialStep::Failed => Record {
                linearized: true,
                sizing: SizingEnd {
                    flights: 2,
                    ..Record::FAILED.sizing
                },
                ..Record::FAILED
            },
            TrialStep::Unusable => return Err(2),
            TrialStep::Newton { .. } => {
                // Secant steps from probes at the estimates while a step exceeds
                // REFINE_CHANGE (at most MAX_REFINE of them): the pair's forward slope is off by
                // ≈ 3e-3 relative, and a secant through the last two probes by about half of
                // the curvature over their distance.
                let (mut a, mut b, mut cur, mut flights) = (p0, pu, p0, 2u32);
                for _ in 0..MAX_REFINE {
                    let Some(ds) = secant_step(&a, &b, &cur)
                        .filter(|ds| ds.abs() <= LINEARIZED_MAX_CHANGE * cur.record.sizing.scale)
                    else {
                        return Err(flights);
                    };
                    if ds.abs() <= REFINE_CHANGE * s {
                        break;
                    }
                    let next = self.fly_probes(&[Job::Probe(x, cur.record.sizing.scale + ds)])[0];
                    flights += 1;
                    if !(next.record.ok && next.volume_residual.is_finite()) {
                        return Err(flights);
                    }
                    (a, b, cur) = (cur, next, next);
                }
                trial_record(&a, &b, &cur, flights).ok_or(flights)?
            }
        };
        if !self.memo.request(&[x.to_vec()]).is_empty() {
            self.flights += u64::from(r.sizing.flights);
        }
        if let Err(e) = self.history.append_eval(x, &r) {
            self.write_error.get_or_insert(e);
        }
        self.memo.insert(x, r);
        Ok(r)
    }

    /// Flies probe jobs in parallel, outside the probe memo (a trial's own probes).
    fn fly_probes(&self, jobs: &[Job]) -> Vec<Probe> {
        self.problem
            .run(jobs)
            .into_iter()
            .map(|d| match d {
                Done::Probe(p) => p,
                Done::Sized(_) => Probe::FAILED,
            })
            .collect()
    }

    /// The probes of a gradient at `x` around scale `s`: the base at s and at s·(1 +
    /// [`SCALE_STEP`]), then the stencil points of [`DesignProblem::fd_points`], each at s
    /// moved by the last gradient's scale model (module docs, "Gradients").
    fn probe_jobs(&self, x: &[f64], s: f64) -> Vec<(Vec<f64>, f64)> {
        let points = self.problem.fd_points(x);
        let mut jobs = vec![(x.to_vec(), s), (x.to_vec(), s * (1.0 + SCALE_STEP))];
        jobs.extend(points.into_iter().skip(1).map(|p| {
            let sp = self.stencil_scale(s, x, &p);
            (p, sp)
        }));
        jobs
    }

    /// The scale a stencil point `p` of base `x` is probed at: s moved by the last gradient's
    /// scale model ([`ScaleModel::change`]; s itself without a model).
    fn stencil_scale(&self, s: f64, x: &[f64], p: &[f64]) -> f64 {
        s + self.model.as_ref().map_or(0.0, |m| m.change(x, p))
    }

    /// The gradient at `x` (sized record `base`) from probes at scale `s` (module docs,
    /// "Gradients"); None where the base's probes fail or give no descent slope of H in s
    /// (the caller sizes the stencil instead).
    fn probe_gradient(&mut self, x: &[f64], base: Record, s: f64) -> Option<PointEval> {
        let jobs = self.probe_jobs(x, s);
        let mut pr = self.probes(&jobs);
        let (p0, pu) = (pr[0], pr[1]);
        let ds_probe = jobs[1].1 - s;
        let h_s = (pu.volume_residual - p0.volume_residual) / ds_probe;
        if !(p0.record.ok && pu.record.ok && h_s.is_finite() && h_s < 0.0) {
            return None;
        }
        let mut points = self.problem.fd_points(x);
        // A failed forward probe: the backward one instead (as a sized stencil's retries).
        let probe_recs: Vec<Record> = std::iter::once(base)
            .chain(pr[2..].iter().map(|p| p.record))
            .collect();
        let retry = self.problem.backward_retries(x, &points, &probe_recs);
        if !retry.is_empty() {
            let back: Vec<(Vec<f64>, f64)> = retry
                .iter()
                .map(|r| (r.1.clone(), self.stencil_scale(s, x, &r.1)))
                .collect();
            let rp = self.probes(&back);
            for ((i, xb), p) in retry.into_iter().zip(rp) {
                points[i + 1] = xb;
                pr[i + 2] = p;
            }
        }
        // The base's values as the gradient returns them: re-estimated from its own probes, so
        // that f, c and the derivatives come from one linearization, and a trial near x, whose
        // pair flies near the same scale, is compared with a value of the same kind (a
        // linearized trial's record differs from it by the roughness of H in s, up to ≈ 0.5 kg;
        // compared with the record, the line search saw that offset as a step at α → 0).
        let base = carried(&base, &p0, &pu, ds_probe, h_s);
        let mut recs: Vec<Record> = std::iter::once(base)
            .chain(
                pr[2..]
                    .iter()
                    .map(|p| linearized(&base, &p0, &pu, ds_probe, h_s, p)),
            )
            .collect();
        // A stencil point whose probe (and backward probe) failed is sized, from the base's
        // end shifted by the model, as in a sized stencil: its failure at the probed scale
        // need not be the sized mission's.
        let failed: Vec<usize> = (0..N).filter(|&i| !recs[i + 1].ok).collect();
        if !failed.is_empty() {
            let pts: Vec<Vec<f64>> = failed.iter().map(|&i| points[i + 1].clone()).collect();
            let sized = self.sized_stencil(&base, x, &pts);
            for (&i, r) in failed.iter().zip(sized) {
                recs[i + 1] = r;
            }
        }
        self.model = ScaleModel::of(&points, &recs);
        Some(self.problem.assemble(x, &points, &recs))
    }

    /// Sized records of stencil points `pts` of base `x` (record `base`), each sized from the
    /// base's sizing end shifted by the last gradient's scale model ([`stencil_start`]; cold
    /// where the base offers no warm start).
    fn sized_stencil(&mut self, base: &Record, x: &[f64], pts: &[Vec<f64>]) -> Vec<Record> {
        let warm = base.sizing.warm_start();
        let starts: Vec<Option<WarmStart>> = pts
            .iter()
            .map(|p| warm.map(|w| stencil_start(w, self.model.as_ref(), x, p)))
            .collect();
        self.records(pts, &starts)
    }

    /// The gradient at `x` (sized record `base`) from sized stencil points, each sized from
    /// the base's sizing loop shifted by the previous gradient's scale model (module docs,
    /// "Warm starts"): where probing is not possible.
    fn sized_gradient(&mut self, x: &[f64], base: Record) -> PointEval {
        let mut points = self.problem.fd_points(x);
        let mut recs = vec![base];
        recs.extend(self.sized_stencil(&base, x, &points[1..]));
        // A failed forward point: use the backward one instead.
        let retry = self.problem.backward_retries(x, &points, &recs);
        if !retry.is_empty() {
            let pts: Vec<Vec<f64>> = retry.iter().map(|r| r.1.clone()).collect();
            let rr = self.sized_stencil(&base, x, &pts);
            for ((i, xb), r) in retry.into_iter().zip(rr) {
                points[i + 1] = xb;
                recs[i + 1] = r;
            }
        }
        self.model = ScaleModel::of(&points, &recs);
        self.problem.assemble(x, &points, &recs)
    }
}

/// What a line-search trial's probe pair allows (module docs, "Trials").
#[derive(Debug, Clone, Copy, PartialEq)]
enum TrialStep {
    /// Both flights failed (no volume residual); or both missed the orbit within
    /// [`LINEARIZED_MAX_CHANGE`] of the sized scale's estimate; or one of them missed it; or
    /// H_s is not a descent slope: a failed trial.
    Failed,
    /// The Newton step exceeds [`LINEARIZED_MAX_CHANGE`] (both flights in orbit, or both out
    /// of it that far from the estimate): the trial is sized instead.
    Unusable,
    /// The Newton step `ds` = −H_0/H_s [-] with the pair's slope `h_s` [-].
    Newton {
        /// dH/ds from the pair [-].
        h_s: f64,
        /// The step from the pair's first scale to the Newton estimate [-].
        ds: f64,
    },
}

/// The Newton step of a trial's probe pair `p0` (at s) and `pu` (`ds_probe` above it).
fn trial_step(p0: &Probe, pu: &Probe, ds_probe: f64) -> TrialStep {
    if p0.volume_residual.is_nan() && pu.volume_residual.is_nan() {
        return TrialStep::Failed;
    }
    let h_s = (pu.volume_residual - p0.volume_residual) / ds_probe;
    let ds = -p0.volume_residual / h_s;
    let descent = h_s.is_finite() && h_s < 0.0 && ds.is_finite();
    let near = descent && ds.abs() <= LINEARIZED_MAX_CHANGE * p0.record.sizing.scale;
    match (p0.record.ok, pu.record.ok) {
        (true, true) if near => TrialStep::Newton { h_s, ds },
        // A long step to the sized scale: sized from the model's prediction.
        (true, true) if descent => TrialStep::Unusable,
        // Both flights missed the orbit (or failed) within a linearizable distance of the
        // sized scale's estimate, or one did and the other did not (the status steps within
        // δ of scale), or the tanks' need grows faster than their volume: not accepted (a
        // sized loop across such a step took 6–56 flights and ends out of orbit as often
        // as not); the line search steps back.
        (false, false) if !near && descent => TrialStep::Unusable,
        _ => TrialStep::Failed,
    }
}

/// The Newton step from probe `cur` with the volume residual's slope through probes `a` and
/// `b` [-]; None unless the slope is finite and negative and the step finite.
fn secant_step(a: &Probe, b: &Probe, cur: &Probe) -> Option<f64> {
    let dsab = b.record.sizing.scale - a.record.sizing.scale;
    let h_s = (b.volume_residual - a.volume_residual) / dsab;
    let ds = -cur.volume_residual / h_s;
    (h_s.is_finite() && h_s < 0.0 && ds.is_finite()).then_some(ds)
}

/// The record a trial's probes stand for (module docs, "Trials"): the values V of probe `cur`
/// carried to the scale its tanks need by a Newton step with the slopes through probes `a` and
/// `b`, `Δs = −H_cur/H_s`, `V* = V_cur + V_s·Δs` (`cur` is `a` for the pair alone, `b` after a
/// refining probe); `flights` the evaluation's. None when `cur` missed the orbit or failed, the
/// slope is not a descent slope, or the step exceeds [`LINEARIZED_MAX_CHANGE`].
fn trial_record(a: &Probe, b: &Probe, cur: &Probe, flights: u32) -> Option<Record> {
    let (ra, rb, r) = (&a.record, &b.record, &cur.record);
    let s = r.sizing.scale;
    let ds = secant_step(a, b, cur)?;
    if !(r.ok && ds.abs() <= LINEARIZED_MAX_CHANGE * s) {
        return None;
    }
    let dsab = rb.sizing.scale - ra.sizing.scale;
    let h_s = (b.volume_residual - a.volume_residual) / dsab;
    let lin = |v: f64, va: f64, vb: f64| v + (vb - va) / dsab * ds;
    Some(Record {
        ok: true,
        payload_kg: lin(r.payload_kg, ra.payload_kg, rb.payload_kg),
        q_max_pa: lin(r.q_max_pa, ra.q_max_pa, rb.q_max_pa),
        n_max: lin(r.n_max, ra.n_max, rb.n_max),
        alpha_max_deg: lin(r.alpha_max_deg, ra.alpha_max_deg, rb.alpha_max_deg),
        sizing: SizingEnd {
            scale: s + ds,
            slope: h_s,
            flights,
            converged: true,
            warm: false,
        },
        linearized: true,
    })
}

/// The base record `base` re-estimated from its probes `p0` (at its probe scale) and `pu`
/// (`ds_probe` above): each value V(p0) + V_s·Δs_0 and the scale s_0 + Δs_0, Δs_0 = −H_0/H_s
/// (module docs, "Gradients"); the base itself where p0 did not reach the orbit.
fn carried(base: &Record, p0: &Probe, pu: &Probe, ds_probe: f64, h_s: f64) -> Record {
    let ds = -p0.volume_residual / h_s;
    let (r0, ru) = (&p0.record, &pu.record);
    if !(base.ok && r0.ok && ru.ok && ds.is_finite()) {
        return *base;
    }
    let lin = |v0: f64, vu: f64| v0 + (vu - v0) / ds_probe * ds;
    Record {
        payload_kg: lin(r0.payload_kg, ru.payload_kg),
        q_max_pa: lin(r0.q_max_pa, ru.q_max_pa),
        n_max: lin(r0.n_max, ru.n_max),
        alpha_max_deg: lin(r0.alpha_max_deg, ru.alpha_max_deg),
        sizing: SizingEnd {
            scale: r0.sizing.scale + ds,
            ..base.sizing
        },
        ..*base
    }
}

/// The sized record a stencil probe `p` stands for, to first order in the scale (module docs,
/// "Gradients"). Each value V of a probe is carried to the scale its tanks need,
/// `lin(V) = V − V_s·H/H_s` (H its volume residual; V_s and H_s the derivatives in s from the
/// base's probes `p0` and `pu`, `ds_probe` apart), and the record is the base record `base`
/// (as the gradient returns it, [`carried`]) plus `lin(V_p) − lin(V_0)`; its scale likewise, `s_b + (s_p − H_p/H_s) − (s_0 −
/// H_0/H_s)`. A failed probe is a failed record.
fn linearized(base: &Record, p0: &Probe, pu: &Probe, ds_probe: f64, h_s: f64, p: &Probe) -> Record {
    // The scale changes the tanks need from the probe's scale and from the base probe's.
    let ds_p = -p.volume_residual / h_s;
    let ds_0 = -p0.volume_residual / h_s;
    if !(p.record.ok && ds_p.is_finite() && ds_0.is_finite()) {
        return Record::FAILED;
    }
    let lin = |b: f64, v0: f64, vu: f64, v: f64| {
        let v_s = (vu - v0) / ds_probe;
        b + (v + v_s * ds_p) - (v0 + v_s * ds_0)
    };
    let (r, r0, ru) = (&p.record, &p0.record, &pu.record);
    Record {
        ok: true,
        payload_kg: lin(base.payload_kg, r0.payload_kg, ru.payload_kg, r.payload_kg),
        q_max_pa: lin(base.q_max_pa, r0.q_max_pa, ru.q_max_pa, r.q_max_pa),
        n_max: lin(base.n_max, r0.n_max, ru.n_max, r.n_max),
        alpha_max_deg: lin(
            base.alpha_max_deg,
            r0.alpha_max_deg,
            ru.alpha_max_deg,
            r.alpha_max_deg,
        ),
        sizing: SizingEnd {
            scale: base.sizing.scale + (r.sizing.scale + ds_p) - (r0.sizing.scale + ds_0),
            slope: base.sizing.slope,
            flights: 1,
            converged: true,
            warm: false,
        },
        linearized: true,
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
        // The base point first (in the memo already but at the start: the accepted trial), then
        // the gradient from probes around its sized scale (module docs, "Gradients"); sized
        // stencil points where probing fails.
        let base = self
            .records(&[x.to_vec()], &[])
            .first()
            .copied()
            .unwrap_or(Record::FAILED);
        let Some(w) = base.sizing.warm_start().filter(|_| base.ok) else {
            return self.sized_gradient(x, base);
        };
        let s = w.scale;
        // Without a scale model (the first gradient) every stencil probe is flown at s, and its
        // value's change with s is taken at the base: off by the cross term ∂²V/∂x∂s·h·Δs (3 %
        // of the turboramjet inlet's derivative at the initial design). The first pass's model
        // then moves each stencil probe to its predicted scale, and a second pass (the base's
        // probes from the memo) leaves only the prediction's error in that term.
        let passes = if self.model.is_none() { 2 } else { 1 };
        let mut pe = None;
        for _ in 0..passes {
            pe = self.probe_gradient(x, base, s);
            if pe.is_none() {
                break;
            }
        }
        match pe {
            Some(pe) => pe,
            None => self.sized_gradient(x, base),
        }
    }
    fn values(&mut self, x: &[f64]) -> Option<(f64, Vec<f64>)> {
        // A line-search trial: a pair of probes at the current iterate's scale model's
        // prediction for it, carried to its sized scale by a Newton step and up to two
        // refining secant steps (module docs, "Trials"); sized from that prediction where the
        // probes cannot be used (warm starts).
        let start = self.model.as_ref().map(|m| m.at(x));
        let tried = match (self.memo.get(x), start) {
            (None, Some(w)) => self.linearized_trial(x, w.scale),
            _ => Err(0),
        };
        let r = match tried {
            Ok(r) => r,
            Err(extra) => self
                .batch(&[x.to_vec()], &[start], &[], Some(extra))
                .0
                .first()
                .copied()
                .unwrap_or(Record::FAILED),
        };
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
    let mut opt = Optimizer::new(
        mission,
        Memo::with_records(records),
        history,
        ProgressReporter::new(progress, options.max_iterations),
    );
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
        probe_flights: opt.probe_flights,
        design,
        initial_design,
        initial,
        optimum,
        trace: opt.progress.into_trace(),
        incumbent: out.incumbent,
    })
}

/// A fresh optimizer of `mission` without history or progress output (the benchmarks' and
/// tests' entry points below).
fn bare<'a>(mission: &'a Mission, quiet: &'a mut dyn FnMut(&Progress)) -> Optimizer<'a> {
    Optimizer::new(
        mission,
        Memo::default(),
        History::none(),
        ProgressReporter::new(quiet, 0),
    )
}

/// The objective, constraints and their derivatives at scaled point `x` as the optimizer's
/// gradient computes them (no memo from earlier calls): the base sized cold, then the probes at
/// its sized scale (module docs, "Gradients"; the sized stencil where probing fails). The unit
/// of work of one SQP gradient, for benchmarks; with its flights (sizing, probes).
pub fn gradient_at(mission: &Mission, x: &[f64]) -> (PointEval, u64, u64) {
    let mut quiet = |_: &Progress| {};
    let mut opt = bare(mission, &mut quiet);
    let pe = sqp::Problem::evaluate(&mut opt, x);
    (pe, opt.flights, opt.probe_flights)
}

/// [`gradient_at`] evaluated twice at `x`, the second time with the first one's scale model
/// (as at an iterate after the first, whose stencil probes start at their predicted scales):
/// the second evaluation, with the flights of both.
pub fn gradient_at_with_model(mission: &Mission, x: &[f64]) -> (PointEval, u64, u64) {
    let mut quiet = |_: &Progress| {};
    let mut opt = bare(mission, &mut quiet);
    let _ = sqp::Problem::evaluate(&mut opt, x);
    let pe = sqp::Problem::evaluate(&mut opt, x);
    (pe, opt.flights, opt.probe_flights)
}

/// A line-search trial at `x` after a gradient at `base` (module docs, "Trials"): its record
/// (linearized from its probe pair, or sized where the pair is not usable), with the
/// evaluation's flights. For tests: compare with the sized evaluation of `x`.
pub fn trial_at(mission: &Mission, base: &[f64], x: &[f64]) -> (Record, u64) {
    let mut quiet = |_: &Progress| {};
    let mut opt = bare(mission, &mut quiet);
    let _ = sqp::Problem::evaluate(&mut opt, base);
    let before = opt.flights;
    let _ = sqp::Problem::values(&mut opt, x);
    let r = opt.memo.get(x).unwrap_or(Record::FAILED);
    (r, opt.flights - before)
}

/// The same derivatives from the sized finite-difference stencil (every stencil point sized,
/// warm-started from the base): what [`gradient_at`]'s probes stand for, to compare with it
/// (tests); with its sizing flights.
pub fn sized_gradient_at(mission: &Mission, x: &[f64]) -> (PointEval, u64) {
    let mut quiet = |_: &Progress| {};
    let mut opt = bare(mission, &mut quiet);
    let base = opt
        .records(&[x.to_vec()], &[])
        .first()
        .copied()
        .unwrap_or(Record::FAILED);
    let pe = opt.sized_gradient(x, base);
    (pe, opt.flights)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A probe at scale `s` with volume residual `h` and payload `p` (peaks at fixed values).
    fn probe(s: f64, h: f64, p: f64, ok: bool) -> Probe {
        Probe {
            record: Record {
                ok,
                payload_kg: p,
                q_max_pa: 9.0e4,
                n_max: 1.0,
                alpha_max_deg: 9.0,
                sizing: SizingEnd {
                    scale: s,
                    slope: f64::NAN,
                    flights: 1,
                    converged: false,
                    warm: false,
                },
                linearized: false,
            },
            volume_residual: h,
        }
    }

    #[test]
    fn a_trial_pair_takes_one_newton_step_on_the_volume_residual() {
        // H(s) = 0.005 − 2·(s − 1), payload 100 − 1000·(s − 1): the root is s = 1.0025, where
        // the payload is 97.5 (exact for lines, up to rounding).
        let ds = 1e-3;
        let p0 = probe(1.0, 0.005, 100.0, true);
        let pu = probe(1.0 + ds, 0.005 - 2.0 * ds, 100.0 - 1000.0 * ds, true);
        let TrialStep::Newton { h_s, ds: step } = trial_step(&p0, &pu, ds) else {
            panic!("a usable pair");
        };
        assert!((h_s + 2.0).abs() < 1e-9 && (step - 0.0025).abs() < 1e-12);
        let r = trial_record(&p0, &pu, &p0, 2).unwrap();
        assert!(r.ok && r.linearized && r.sizing.converged);
        assert!(
            (r.sizing.scale - 1.0025).abs() < 1e-12,
            "{}",
            r.sizing.scale
        );
        assert!((r.payload_kg - 97.5).abs() < 1e-9, "{}", r.payload_kg);
        assert!((r.sizing.slope - h_s).abs() < 1e-9);
        assert_eq!((r.q_max_pa, r.sizing.flights), (9.0e4, 2));
        // A step beyond the bound (H_s = −0.25 puts the root at 1.02): sized; a residual that
        // grows with s, one failed or orbit-missing probe: a failed trial.
        let far = probe(1.0 + ds, 0.005 - 0.25 * ds, 99.0, true);
        assert_eq!(trial_step(&p0, &far, ds), TrialStep::Unusable);
        let up = probe(1.0 + ds, 0.005 + 2.0 * ds, 99.0, true);
        assert_eq!(trial_step(&p0, &up, ds), TrialStep::Failed);
        let failed = probe(1.0 + ds, f64::NAN, f64::NAN, false);
        assert_eq!(trial_step(&p0, &failed, ds), TrialStep::Failed);
        let missed = probe(1.0 + ds, 0.005 - 2.0 * ds, 99.0, false);
        assert_eq!(trial_step(&p0, &missed, ds), TrialStep::Failed);
        // Both missed the orbit near the estimate: failed; far from it: sized.
        let missed0 = probe(1.0, 0.005, 100.0, false);
        assert_eq!(trial_step(&missed0, &missed, ds), TrialStep::Failed);
        let missed_far = probe(1.0, 0.2, 100.0, false);
        let missed_faru = probe(1.0 + ds, 0.2 - 2.0 * ds, 99.0, false);
        assert_eq!(
            trial_step(&missed_far, &missed_faru, ds),
            TrialStep::Unusable
        );
        // Both flights failed: a failed trial.
        assert_eq!(trial_step(&failed, &failed, ds), TrialStep::Failed);
    }

    #[test]
    fn a_refining_probe_takes_a_secant_step_from_the_first_estimate() {
        // H(u) = 0.01 − 2u − 50u², u = s − 1: the pair's forward slope (−2.05) is off the
        // slope near the root (−2.45); the root is u* = (√6 − 2)/100 = 0.0044949.
        let h = |u: f64| 0.01 - 2.0 * u - 50.0 * u * u;
        let v = |u: f64| 100.0 - 1000.0 * u;
        let ds = 1e-3;
        let p0 = probe(1.0, h(0.0), v(0.0), true);
        let pu = probe(1.0 + ds, h(ds), v(ds), true);
        let TrialStep::Newton { ds: u1, .. } = trial_step(&p0, &pu, ds) else {
            panic!("a usable pair");
        };
        let root = (6.0f64.sqrt() - 2.0) / 100.0;
        let first = trial_record(&p0, &pu, &p0, 2).unwrap();
        let p1 = probe(1.0 + u1, h(u1), v(u1), true);
        let second = trial_record(&p0, &p1, &p1, 3).unwrap();
        let (e1, e2) = (
            (first.sizing.scale - 1.0 - root).abs(),
            (second.sizing.scale - 1.0 - root).abs(),
        );
        assert!(e1 > 3e-4 && e2 < 0.15 * e1, "errors {e1} {e2}");
        assert_eq!(second.sizing.flights, 3);
        // The payload, linear in s, is exact at the estimate.
        let s2 = second.sizing.scale - 1.0;
        assert!((second.payload_kg - v(s2)).abs() < 1e-9);
    }

    #[test]
    fn a_stencil_probe_is_carried_to_its_scale_relative_to_the_base_probe() {
        // Base sized at s = 1 with payload 50; its probes at s = 1 (H = 0) and 1.001. A stencil
        // probe at s = 1.002 with H = 0.01 and payload 60: its scale moves by −H/H_s = +0.005
        // and its payload by −1000·0.005 = −5 from the probe's, relative to the base probe.
        let ds = 1e-3;
        let p0 = probe(1.0, 0.0, 50.0, true);
        let pu = probe(1.0 + ds, -2.0 * ds, 50.0 - 1000.0 * ds, true);
        let h_s = -2.0;
        let mut base = p0.record;
        base.sizing.converged = true;
        let p = probe(1.002, 0.01, 60.0, true);
        let r = linearized(&base, &p0, &pu, ds, h_s, &p);
        assert!(r.ok && r.linearized);
        assert!((r.payload_kg - 55.0).abs() < 1e-9, "{}", r.payload_kg);
        assert!((r.sizing.scale - 1.007).abs() < 1e-12, "{}", r.sizing.scale);
        // Probes off the base's sized scale (a base probe with H_0 = 0.002, 1e-3 short of its
        // root): the stencil point is carried relative to it, so the same record comes out.
        let q0 = probe(1.0, 0.002, 51.0, true);
        let qu = probe(1.0 + ds, 0.002 - 2.0 * ds, 51.0 - 1000.0 * ds, true);
        let q = probe(1.002, 0.012, 61.0, true);
        let r2 = linearized(&base, &q0, &qu, ds, h_s, &q);
        assert!((r2.payload_kg - 55.0).abs() < 1e-9, "{}", r2.payload_kg);
        assert!(
            (r2.sizing.scale - 1.007).abs() < 1e-12,
            "{}",
            r2.sizing.scale
        );
        let failed = probe(1.0, f64::NAN, f64::NAN, false);
        assert!(!linearized(&base, &p0, &pu, ds, h_s, &failed).ok);
    }
}
