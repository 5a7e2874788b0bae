//! The design optimizer: SQP over the nine Table 1 parameters, maximizing payload at fixed TOGW
//! (the paper's main loop, Fig. 5).
//!
//! # Problem
//!
//! Design vector: the nine parameters of Table 1, each scaled to order one on its sensitivity
//! range, `x_i = (p_i − lo_i)/(hi_i − lo_i)` ([`DESIGN_SPACE`]; ranges from `ssto sweep`, see
//! `docs/model.md`). Objective: minimize `f(x) = −payload(x)/P_ref` with `P_ref = 20 000 kg`.
//! Inequality constraints `c_j(x) ≥ 0` (limits from the mission's `[limits]`):
//!
//! ```text
//! c_orbit = +1 if the mission reaches burnout and the orbit, −1 otherwise
//! c_q     = 1 − δ − q_max/q_limit
//! c_n     = 1 − δ − n_max/n_limit
//! c_α     = 1 − δ − α_max/α_limit          δ = 1e-3 (CONSTRAINT_MARGIN)
//! ```
//!
//! A design whose trajectory fails is a *failed evaluation*: `c_orbit = −1`, the objective is the
//! penalty `f = +5` (payload −100 t), the trajectory limits are taken as violated by 1 — the SQP line
//! search backs off from it; nothing crashes.
//!
//! # Gradients
//!
//! Forward differences with per-parameter steps `h_i` in scaled units ([`DesignSpace::fd_step`]);
//! when the forward point fails (or lies beyond the upper bound) the backward point is used. The
//! base point and its nine perturbations are evaluated in parallel (rayon), and every evaluation is
//! memoized by the exact bits of x, so objective and constraints share one simulation. Cache
//! look-ups and insertions, and the history file, happen serially in the fixed point order, so
//! the results are bit-identical for any number of worker threads.
//!
//! # History and resume
//!
//! Every new evaluation is appended to `history.jsonl` as it is made (one JSON object a line,
//! floats as their exact bits in hex). `--resume` loads the file into the memo and runs the same
//! deterministic optimization again: the evaluations already made are answered from the memo, so an
//! interrupted run loses nothing and ends with the same result bits as an uninterrupted one.

use crate::config::Mission;
use crate::evaluate::{evaluate, Evaluation, Summary};
use crate::sqp;
use guidance_core::DesignParameters;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Number of design parameters.
pub const N: usize = 9;
/// Payload normalization of the objective, kg.
pub const PAYLOAD_REF_KG: f64 = 20_000.0;
/// Back-off of the trajectory constraints (fraction of each limit), so that an optimum the SQP
/// leaves within its feasibility tolerance still respects the mission's limits.
pub const CONSTRAINT_MARGIN: f64 = 1e-3;
/// Step norm (scaled units) below which an iteration counts as stalled; two stalled iterations in
/// a row end the optimization (far below the finite-difference steps: nothing left to resolve).
pub const STALL_STEP: f64 = 1e-5;
/// Objective value of a failed evaluation (payload −100 t).
pub const FAILED_OBJECTIVE: f64 = 5.0;

/// One design parameter's name, unit, range and finite-difference step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameter {
    /// Name (the mission key in `[design]`).
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// Lower end of the range.
    pub lower: f64,
    /// Upper end of the range.
    pub upper: f64,
    /// Finite-difference step in scaled units.
    pub fd_step: f64,
}

/// The design space: the nine parameters in Table 1 order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignSpace {
    /// Parameters.
    pub params: [Parameter; N],
}

/// Ranges from the sensitivity sweeps (`ssto sweep`, `docs/model.md`): each spans the region where
/// the reference mission reaches orbit with a positive payload, around the Table 1 value.
pub const DESIGN_SPACE: DesignSpace = DesignSpace {
    params: [
        Parameter {
            name: "q_cruise_pa",
            unit: "Pa",
            lower: 50_000.0,
            upper: 110_000.0,
            fd_step: 0.01,
        },
        Parameter {
            name: "ascent_gamma_rate_rad_s",
            unit: "rad/s",
            lower: 3e-4,
            upper: 3e-3,
            fd_step: 0.02,
        },
        Parameter {
            name: "pullup_gamma_rate_rad_s",
            unit: "rad/s",
            lower: 2e-6,
            upper: 1e-4,
            fd_step: 0.01,
        },
        Parameter {
            name: "mach_pull",
            unit: "-",
            lower: 12.0,
            upper: 17.0,
            fd_step: 0.01,
        },
        Parameter {
            name: "thr",
            unit: "%",
            lower: 10.0,
            upper: 45.0,
            fd_step: 0.01,
        },
        Parameter {
            name: "rocket_expansion_ratio",
            unit: "-",
            lower: 20.0,
            upper: 120.0,
            fd_step: 0.01,
        },
        Parameter {
            name: "rocket_throat_area_m2",
            unit: "m^2",
            lower: 0.05,
            upper: 0.15,
            fd_step: 0.01,
        },
        Parameter {
            name: "turboramjet_inlet_area_m2",
            unit: "m^2",
            lower: 3.0,
            upper: 10.0,
            fd_step: 0.01,
        },
        Parameter {
            name: "ramscramjet_inlet_area_m2",
            unit: "m^2",
            lower: 16.0,
            upper: 34.0,
            fd_step: 0.01,
        },
    ],
};

fn get(d: &DesignParameters, i: usize) -> f64 {
    match i {
        0 => d.q_cruise_pa,
        1 => d.ascent_gamma_rate_rad_s,
        2 => d.pullup_gamma_rate_rad_s,
        3 => d.mach_pull,
        4 => d.thr,
        5 => d.rocket_expansion_ratio,
        6 => d.rocket_throat_area_m2,
        7 => d.turboramjet_inlet_area_m2,
        _ => d.ramscramjet_inlet_area_m2,
    }
}

fn set(d: &mut DesignParameters, i: usize, v: f64) {
    match i {
        0 => d.q_cruise_pa = v,
        1 => d.ascent_gamma_rate_rad_s = v,
        2 => d.pullup_gamma_rate_rad_s = v,
        3 => d.mach_pull = v,
        4 => d.thr = v,
        5 => d.rocket_expansion_ratio = v,
        6 => d.rocket_throat_area_m2 = v,
        7 => d.turboramjet_inlet_area_m2 = v,
        _ => d.ramscramjet_inlet_area_m2 = v,
    }
}

impl DesignSpace {
    /// Scaled vector of a design.
    pub fn scale(&self, d: &DesignParameters) -> [f64; N] {
        let mut x = [0.0; N];
        for (i, p) in self.params.iter().enumerate() {
            x[i] = (get(d, i) - p.lower) / (p.upper - p.lower);
        }
        x
    }
    /// Design of a scaled vector.
    pub fn unscale(&self, x: &[f64], base: &DesignParameters) -> DesignParameters {
        let mut d = *base;
        for (i, p) in self.params.iter().enumerate() {
            set(&mut d, i, p.lower + x[i] * (p.upper - p.lower));
        }
        d
    }
    /// Value of parameter `i` of a design.
    pub fn value(&self, d: &DesignParameters, i: usize) -> f64 {
        get(d, i)
    }
}

/// What the optimizer keeps of one evaluation (exact bits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    /// The mission reached the orbit.
    pub ok: bool,
    /// Payload, kg.
    pub payload_kg: f64,
    /// Peak dynamic pressure, Pa.
    pub q_max_pa: f64,
    /// Peak load factor.
    pub n_max: f64,
    /// Peak angle of attack, deg.
    pub alpha_max_deg: f64,
}

impl Record {
    fn of(s: &Summary) -> Self {
        Self {
            ok: s.status.is_orbit() && s.payload_kg.is_finite(),
            payload_kg: s.payload_kg,
            q_max_pa: s.max_dynamic_pressure_pa,
            n_max: s.max_load_factor,
            alpha_max_deg: s.max_alpha_deg,
        }
    }
    /// Objective f (to minimize) and constraints c (≥ 0 feasible) for `mission`'s limits.
    pub fn f_c(&self, mission: &Mission) -> (f64, [f64; 4]) {
        if !self.ok {
            return (FAILED_OBJECTIVE, [-1.0; 4]);
        }
        let l = &mission.limits;
        (
            -self.payload_kg / PAYLOAD_REF_KG,
            [
                1.0,
                1.0 - CONSTRAINT_MARGIN - self.q_max_pa / l.max_dynamic_pressure_pa,
                1.0 - CONSTRAINT_MARGIN - self.n_max / l.max_load_factor,
                1.0 - CONSTRAINT_MARGIN - self.alpha_max_deg / l.max_alpha_deg,
            ],
        )
    }
}

fn key(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

fn hex(x: f64) -> String {
    format!("{:016x}", x.to_bits())
}

fn unhex(v: &serde_json::Value) -> Option<f64> {
    v.as_str()
        .and_then(|s| u64::from_str_radix(s, 16).ok())
        .map(f64::from_bits)
}

/// One optimizer iteration, for progress reporting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Iteration number (0 = initial design).
    pub iteration: u32,
    /// Payload at the iterate, kg.
    pub payload_kg: f64,
    /// Largest constraint violation (≥ 0).
    pub max_violation: f64,
    /// Step norm in scaled units.
    pub step: f64,
    /// Simulations run or answered from the history so far.
    pub evaluations: u32,
    /// Wall time since the start, s.
    pub elapsed_s: f64,
    /// Iteration bound.
    pub max_iterations: u32,
}

/// The optimization problem: mission, memo, history file.
pub struct DesignProblem<'a> {
    mission: &'a Mission,
    space: DesignSpace,
    memo: BTreeMap<Vec<u64>, Record>,
    requested: std::collections::BTreeSet<Vec<u64>>,
    history: Option<std::fs::File>,
    /// Distinct designs evaluated in this optimization (each a full sized mission, answered by a
    /// simulation or from the resumed history).
    pub evaluations: u32,
    /// Payload per iteration (iteration, kg).
    pub trace: Vec<(u32, f64)>,
    started: Instant,
    stalled: u32,
    max_iterations: u32,
    progress: &'a mut dyn FnMut(&Progress),
}

fn design_mission(mission: &Mission, space: &DesignSpace, x: &[f64]) -> Mission {
    let mut m = *mission;
    m.design = space.unscale(x, &mission.design_parameters());
    m
}

/// The embedded initial design of `ssto optimize`: the paper's Table 1 design with an oversized
/// ram/scramjet inlet (34 m², the top of its range) — a physically sensible first guess (it reaches
/// orbit with 26.8 t of payload, about half of the optimum found from it); `docs/model.md`.
pub const INITIAL_DESIGN: DesignParameters = DesignParameters {
    ramscramjet_inlet_area_m2: 34.0,
    ..DesignParameters::TABLE_1
};

impl DesignProblem<'_> {
    /// Evaluate many points: memo first, the rest in parallel, insert in order.
    fn records(&mut self, points: &[Vec<f64>]) -> Vec<Record> {
        for p in points {
            if self.requested.insert(key(p)) {
                self.evaluations += 1;
            }
        }
        let missing: Vec<Vec<f64>> = {
            let mut seen = BTreeMap::new();
            for p in points {
                if !self.memo.contains_key(&key(p)) {
                    seen.entry(key(p)).or_insert_with(|| p.clone());
                }
            }
            // BTreeMap order is the bit order of x: fixed, independent of threads.
            seen.into_values().collect()
        };
        let (mission, space) = (*self.mission, self.space);
        let new: Vec<Record> = missing
            .par_iter()
            .map(|p| Record::of(&evaluate(&design_mission(&mission, &space, p), false).summary))
            .collect();
        for (p, r) in missing.iter().zip(new) {
            if let Some(h) = self.history.as_mut() {
                let line = serde_json::json!({
                    "type": "eval",
                    "x": p.iter().map(|v| hex(*v)).collect::<Vec<_>>(),
                    "ok": r.ok,
                    "payload_kg": hex(r.payload_kg),
                    "q_max_pa": hex(r.q_max_pa),
                    "n_max": hex(r.n_max),
                    "alpha_max_deg": hex(r.alpha_max_deg),
                    "payload_kg_value": r.payload_kg,
                });
                let _ = writeln!(h, "{line}").and_then(|_| h.flush());
            }
            self.memo.insert(key(p), r);
        }
        points.iter().map(|p| self.memo[&key(p)]).collect()
    }
}

impl sqp::Problem for DesignProblem<'_> {
    fn dim(&self) -> usize {
        N
    }
    fn n_ineq(&self) -> usize {
        4
    }
    fn evaluate(&mut self, x: &[f64]) -> sqp::Evaluation {
        let mut points = vec![x.to_vec()];
        for (i, p) in self.space.params.iter().enumerate() {
            let mut xp = x.to_vec();
            xp[i] = if x[i] + p.fd_step <= 1.0 {
                x[i] + p.fd_step
            } else {
                x[i] - p.fd_step
            };
            points.push(xp);
        }
        let mut recs = self.records(&points);
        // A failed forward point: use the backward one instead.
        let mut retry = Vec::new();
        for (i, p) in self.space.params.iter().enumerate() {
            if !recs[i + 1].ok && recs[0].ok && points[i + 1][i] > x[i] && x[i] - p.fd_step >= 0.0 {
                let mut xb = x.to_vec();
                xb[i] = x[i] - p.fd_step;
                retry.push((i, xb));
            }
        }
        if !retry.is_empty() {
            let pts: Vec<Vec<f64>> = retry.iter().map(|r| r.1.clone()).collect();
            let rr = self.records(&pts);
            for ((i, xb), r) in retry.into_iter().zip(rr) {
                points[i + 1] = xb;
                recs[i + 1] = r;
            }
        }
        let (f0, c0) = recs[0].f_c(self.mission);
        let mut grad = vec![0.0; N];
        let mut jac = vec![vec![0.0; N]; 4];
        for i in 0..N {
            let (fi, ci) = recs[i + 1].f_c(self.mission);
            let h = points[i + 1][i] - x[i];
            grad[i] = (fi - f0) / h;
            for j in 0..4 {
                jac[j][i] = (ci[j] - c0[j]) / h;
            }
        }
        // The orbit constraint is a step, not a slope: its FD derivative says nothing useful.
        jac[0] = vec![0.0; N];
        sqp::Evaluation {
            f: f0,
            grad,
            c: c0.to_vec(),
            jac,
        }
    }
    fn values(&mut self, x: &[f64]) -> Option<(f64, Vec<f64>)> {
        let r = self.records(&[x.to_vec()])[0];
        let (f, c) = r.f_c(self.mission);
        Some((f, c.to_vec()))
    }
    fn iteration(&mut self, it: u32, x: &[f64], f: f64, viol: f64, step: f64) -> bool {
        let r = self.memo.get(&key(x)).copied();
        let payload = r.map(|r| r.payload_kg).unwrap_or(-f * PAYLOAD_REF_KG);
        self.trace.push((it, payload));
        let p = Progress {
            iteration: it,
            payload_kg: payload,
            max_violation: viol,
            step,
            evaluations: self.evaluations,
            elapsed_s: self.started.elapsed().as_secs_f64(),
            max_iterations: self.max_iterations,
        };
        if let Some(h) = self.history.as_mut() {
            let line = serde_json::json!({
                "type": "iteration", "iteration": it, "payload_kg": payload,
                "max_violation": viol, "step": step, "evaluations": self.evaluations,
            });
            let _ = writeln!(h, "{line}").and_then(|_| h.flush());
        }
        (self.progress)(&p);
        self.stalled = if it > 0 && step < STALL_STEP {
            self.stalled + 1
        } else {
            0
        };
        self.stalled < 2
    }
}

/// Optimizer settings.
#[derive(Debug, Clone)]
pub struct OptimizeOptions {
    /// Iteration bound of the SQP.
    pub max_iterations: u32,
    /// SQP tolerance.
    pub tolerance: f64,
    /// Directory of `history.jsonl` (None: no history).
    pub dir: Option<PathBuf>,
    /// Load the existing history first.
    pub resume: bool,
}

/// Result of an optimization.
#[derive(Debug, Clone)]
pub struct OptimizeResult {
    /// Exit status: converged, stalled (line search failed at the gradient's noise level),
    /// max_iterations or failed.
    pub status: String,
    /// What ended the run.
    pub status_detail: String,
    /// SQP iterations.
    pub iterations: u32,
    /// Distinct designs evaluated.
    pub evaluations: u32,
    /// The optimum design.
    pub design: DesignParameters,
    /// The initial design.
    pub initial_design: DesignParameters,
    /// The initial design's evaluation.
    pub initial: Evaluation,
    /// The optimum's evaluation (trajectory recorded).
    pub optimum: Evaluation,
    /// Payload per iteration.
    pub trace: Vec<(u32, f64)>,
}

/// Load a history file into a memo (a truncated last line from an interrupted run is ignored).
pub fn load_history(path: &Path) -> Result<BTreeMap<Vec<u64>, Record>, String> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(BTreeMap::new()),
        Err(e) => return Err(format!("{}: {e}", path.display())),
    };
    let mut memo = BTreeMap::new();
    for (n, line) in text.lines().enumerate() {
        let Ok(v) = serde_json::from_str::<serde_json::Value>(line) else {
            if n + 1 == text.lines().count() {
                break;
            }
            return Err(format!("{}:{}: not a JSON object", path.display(), n + 1));
        };
        if v["type"] != "eval" {
            continue;
        }
        let x: Option<Vec<f64>> = v["x"]
            .as_array()
            .map(|a| a.iter().filter_map(unhex).collect());
        let (Some(x), Some(p), Some(q), Some(nm), Some(a)) = (
            x,
            unhex(&v["payload_kg"]),
            unhex(&v["q_max_pa"]),
            unhex(&v["n_max"]),
            unhex(&v["alpha_max_deg"]),
        ) else {
            return Err(format!(
                "{}:{}: malformed evaluation record",
                path.display(),
                n + 1
            ));
        };
        memo.insert(
            key(&x),
            Record {
                ok: v["ok"].as_bool().unwrap_or(false),
                payload_kg: p,
                q_max_pa: q,
                n_max: nm,
                alpha_max_deg: a,
            },
        );
    }
    Ok(memo)
}

/// Optimize `mission`'s design (its `[design]` is the initial design).
pub fn optimize(
    mission: &Mission,
    options: &OptimizeOptions,
    progress: &mut dyn FnMut(&Progress),
) -> Result<OptimizeResult, String> {
    let space = DESIGN_SPACE;
    let initial_design = mission.design_parameters();
    let x0 = space.scale(&initial_design);
    let mut memo = BTreeMap::new();
    let mut history = None;
    if let Some(dir) = &options.dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
        let path = dir.join("history.jsonl");
        if options.resume {
            memo = load_history(&path)?;
            // Rewrite the history without a possibly truncated last line, then append.
            let kept: String = std::fs::read_to_string(&path)
                .unwrap_or_default()
                .lines()
                .filter(|l| serde_json::from_str::<serde_json::Value>(l).is_ok())
                .map(|l| format!("{l}\n"))
                .collect();
            std::fs::write(&path, kept).map_err(|e| format!("{}: {e}", path.display()))?;
            history = Some(
                std::fs::OpenOptions::new()
                    .append(true)
                    .open(&path)
                    .map_err(|e| format!("{}: {e}", path.display()))?,
            );
        } else {
            history =
                Some(std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?);
        }
    }
    let mut problem = DesignProblem {
        mission,
        space,
        memo,
        requested: std::collections::BTreeSet::new(),
        history,
        evaluations: 0,
        trace: Vec::new(),
        started: Instant::now(),
        stalled: 0,
        max_iterations: options.max_iterations,
        progress,
    };
    // Iteration 0: the initial design.
    let r0 = problem.records(&[x0.to_vec()])[0];
    let (_, c0) = r0.f_c(mission);
    let v0 = c0.iter().fold(0.0f64, |a, c| a.max(-c));
    sqp::Problem::iteration(&mut problem, 0, &x0, r0.f_c(mission).0, v0, 0.0);
    let lower = vec![0.0; N];
    let upper = vec![1.0; N];
    let out = sqp::minimize(
        &mut problem,
        &x0,
        &lower,
        &upper,
        &sqp::Options {
            max_iterations: options.max_iterations,
            tolerance: options.tolerance,
            ..sqp::Options::default()
        },
    );
    let design = space.unscale(&out.x, &initial_design);
    let mut m_opt = *mission;
    m_opt.design = design;
    let optimum = evaluate(&m_opt, true);
    let initial = evaluate(mission, true);
    Ok(OptimizeResult {
        status: match &out.status {
            sqp::Status::Converged => "converged".to_string(),
            sqp::Status::Stopped => "converged".to_string(),
            sqp::Status::MaxIterations => "max_iterations".to_string(),
            sqp::Status::Failed(m) if m.contains("line search failed") => "stalled".to_string(),
            sqp::Status::Failed(_) => "failed".to_string(),
        },
        status_detail: match &out.status {
            sqp::Status::Converged => "SQP KKT test met".to_string(),
            sqp::Status::Stopped => {
                format!("step below {STALL_STEP} (scaled) in two successive iterations")
            }
            sqp::Status::MaxIterations => "iteration bound reached".to_string(),
            sqp::Status::Failed(m) => m.clone(),
        },
        iterations: out.iterations,
        evaluations: problem.evaluations,
        design,
        initial_design,
        initial,
        optimum,
        trace: problem.trace,
    })
}

/// Sensitivity sweep of one design parameter over `from..=to` in `points` steps (the others at the
/// mission's values); evaluations run in parallel, results in sweep order.
pub fn sweep(
    mission: &Mission,
    index: usize,
    from: f64,
    to: f64,
    points: usize,
) -> Vec<(f64, Summary)> {
    let base = mission.design_parameters();
    let values: Vec<f64> = (0..points)
        .map(|k| {
            if points <= 1 {
                from
            } else {
                from + (to - from) * k as f64 / (points - 1) as f64
            }
        })
        .collect();
    values
        .par_iter()
        .map(|v| {
            let mut d = base;
            set(&mut d, index, *v);
            let mut m = *mission;
            m.design = d;
            (*v, evaluate(&m, false).summary)
        })
        .collect()
}

/// Index of a design parameter by name.
pub fn parameter_index(name: &str) -> Option<usize> {
    DESIGN_SPACE.params.iter().position(|p| p.name == name)
}

/// The objective, constraints and their finite-difference derivatives at scaled point `x` (one
/// base evaluation plus the nine perturbed ones, in parallel, no memo from earlier calls): the
/// unit of work of one SQP gradient, for benchmarks.
pub fn gradient_at(mission: &Mission, x: &[f64]) -> sqp::Evaluation {
    let mut quiet = |_: &Progress| {};
    let mut p = DesignProblem {
        mission,
        space: DESIGN_SPACE,
        memo: BTreeMap::new(),
        requested: std::collections::BTreeSet::new(),
        history: None,
        evaluations: 0,
        trace: Vec::new(),
        started: Instant::now(),
        stalled: 0,
        max_iterations: 0,
        progress: &mut quiet,
    };
    sqp::Problem::evaluate(&mut p, x)
}
