//! The design problem: a point of the scaled design space plus the mission give one sized
//! mission evaluation ([`Record`]), and from it the objective f and the constraints c; the
//! finite-difference stencil of the gradients.
//!
//! ```text
//! f(x)    = −payload(x)/P_ref                   P_ref = 20 000 kg (PAYLOAD_REF_KG)
//! c_orbit = +1 if the mission reaches burnout and the orbit, −1 otherwise
//! c_q     = 1 − δ − q_max/q_limit
//! c_n     = 1 − δ − n_max/n_limit
//! c_α     = 1 − δ − α_max/α_limit               δ = 1e-3 (CONSTRAINT_MARGIN)
//! ```
//!
//! A design whose trajectory fails scores `f = +5` ([`FAILED_OBJECTIVE`], payload −100 t) with
//! every constraint at −1. Gradients are forward differences with the per-parameter steps
//! [`DesignParam::fd_step`](super::param::DesignParam::fd_step) (scaled units), backward when
//! the forward point lies beyond the upper bound or fails; the orbit constraint's derivative is
//! set to 0 (a step, not a slope).

use super::param::{unscale, DESIGN_PARAMS, N};
use super::sqp::PointEval;
use crate::mission::config::Mission;
use crate::mission::evaluate::{evaluate_probe, evaluate_sized, Summary};
use crate::mission::sizing::{SizingEnd, WarmStart};
use rayon::prelude::*;

/// Payload normalization of the objective, kg.
pub const PAYLOAD_REF_KG: f64 = 20_000.0;
/// Back-off of the trajectory constraints (fraction of each limit), so that an optimum the SQP
/// leaves within its feasibility tolerance still respects the mission's limits.
pub const CONSTRAINT_MARGIN: f64 = 1e-3;
/// Objective value of a failed evaluation (payload −100 t).
pub const FAILED_OBJECTIVE: f64 = 5.0;
/// Number of inequality constraints: orbit, dynamic pressure, load factor, angle of attack.
pub const N_CONSTRAINTS: usize = 4;

/// The one place that decides whether a mission summary counts as "in orbit".
pub fn reached_orbit(s: &Summary) -> bool {
    s.status.is_orbit()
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
    /// Peak load factor [-].
    pub n_max: f64,
    /// Peak angle of attack, deg.
    pub alpha_max_deg: f64,
    /// How its sizing loop ended: the scale and slope a neighbour's warm start takes, the
    /// flights it cost (`optimize`'s module docs, "Warm starts").
    pub sizing: SizingEnd,
    /// Not sized by the loop but carried to its sized scale from its probes (a line-search
    /// trial, `optimize`'s module docs, "Trials": a pair and up to two refining probes, Newton
    /// and secant steps on the volume residual): `sizing.scale` is the estimate of the sized
    /// scale, `sizing.slope` the last secant's dH/ds, `sizing.flights` the probes' (2–4). A
    /// failed trial (`ok` false) from its pair is marked too, with 2 flights.
    pub linearized: bool,
}

impl Record {
    /// A failed evaluation (no orbit, NaN values).
    pub const FAILED: Record = Record {
        ok: false,
        payload_kg: f64::NAN,
        q_max_pa: f64::NAN,
        n_max: f64::NAN,
        alpha_max_deg: f64::NAN,
        sizing: SizingEnd {
            scale: f64::NAN,
            slope: f64::NAN,
            flights: 0,
            converged: false,
            warm: false,
        },
        linearized: false,
    };

    /// The record of a mission summary (its sizing from the summary, without a slope).
    pub fn of(s: &Summary) -> Self {
        Self::sized(
            s,
            SizingEnd {
                scale: s.vehicle_scale,
                slope: f64::NAN,
                flights: s.sizing_iterations,
                converged: s.sizing_converged,
                warm: false,
            },
        )
    }
    /// The record of a mission summary and the end of its sizing loop.
    pub fn sized(s: &Summary, sizing: SizingEnd) -> Self {
        Self {
            ok: reached_orbit(s) && s.payload_kg.is_finite(),
            payload_kg: s.payload_kg,
            q_max_pa: s.max_dynamic_pressure_pa,
            n_max: s.max_load_factor,
            alpha_max_deg: s.max_alpha_deg,
            sizing,
            linearized: false,
        }
    }
    /// Objective f (to minimize, [-]) and constraints c (≥ 0 feasible, [-]) for `mission`'s
    /// limits.
    pub fn f_c(&self, mission: &Mission) -> (f64, [f64; N_CONSTRAINTS]) {
        if !self.ok {
            return (FAILED_OBJECTIVE, [-1.0; N_CONSTRAINTS]);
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

/// One flight of a design at a fixed vehicle scale, not sized: a gradient probe (`optimize`'s
/// module docs, "Gradients").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probe {
    /// The evaluation of the vehicle at that scale (payload, peaks, status; `sizing.scale` the
    /// scale flown, `sizing.converged` false).
    pub record: Record,
    /// Its volume residual H(s) = v(s) − s³ [-] (`mission::sizing`; NaN when the flight failed).
    pub volume_residual: f64,
}

impl Probe {
    /// A probe whose flight failed.
    pub const FAILED: Probe = Probe {
        record: Record::FAILED,
        volume_residual: f64::NAN,
    };
}

/// One simulation of a batch: a sized mission (from its warm start, cold without) or a probe
/// at a fixed scale.
#[derive(Debug, Clone, Copy)]
pub enum Job<'a> {
    /// Size and evaluate the scaled point.
    Size(&'a [f64], Option<WarmStart>),
    /// Size and evaluate the scaled point as a line-search trial: at most the given number of
    /// flights, and a warm loop that does not converge is the record (not converged, so a
    /// failed trial) without the cold fall-back.
    SizeTrial(&'a [f64], Option<WarmStart>, u32),
    /// Fly the scaled point at the scale [-].
    Probe(&'a [f64], f64),
}

/// The result of a [`Job`].
#[derive(Debug, Clone, Copy)]
pub enum Done {
    /// A sized mission's record.
    Sized(Record),
    /// A probe.
    Probe(Probe),
}

/// The design problem: the mission whose `[design]` is replaced by the unscaled design vector.
#[derive(Debug, Clone, Copy)]
pub struct DesignProblem<'a> {
    mission: &'a Mission,
}

impl<'a> DesignProblem<'a> {
    /// The problem around `mission` (its `[design]` is the base of [`unscale`]).
    pub fn new(mission: &'a Mission) -> Self {
        DesignProblem { mission }
    }
    /// The mission.
    pub fn mission(&self) -> &'a Mission {
        self.mission
    }
    /// The mission with the design of scaled point `x`.
    pub fn design_mission(&self, x: &[f64]) -> Mission {
        let mut m = *self.mission;
        m.design = unscale(x, &self.mission.design_parameters());
        m
    }
    /// Runs a batch of sized missions and probes in parallel; results in order.
    pub fn run(&self, jobs: &[Job]) -> Vec<Done> {
        jobs.par_iter()
            .map(|&job| match job {
                Job::Size(p, warm) => {
                    let (ev, end) = evaluate_sized(&self.design_mission(p), false, warm, true);
                    Done::Sized(Record::sized(&ev.summary, end))
                }
                Job::SizeTrial(p, warm, max_flights) => {
                    let mut m = self.design_mission(p);
                    m.sizing.max_iterations = m.sizing.max_iterations.min(max_flights.max(1));
                    let (ev, end) = evaluate_sized(&m, false, warm, false);
                    let r = Record::sized(&ev.summary, end);
                    Done::Sized(Record {
                        ok: r.ok && end.converged,
                        ..r
                    })
                }
                Job::Probe(p, s) => {
                    let (ev, h) = evaluate_probe(&self.design_mission(p), s);
                    let end = SizingEnd {
                        scale: s,
                        slope: f64::NAN,
                        flights: 1,
                        converged: false,
                        warm: false,
                    };
                    Done::Probe(Probe {
                        record: Record::sized(&ev.summary, end),
                        volume_residual: h,
                    })
                }
            })
            .collect()
    }
    /// Objective and constraints of a record.
    pub fn f_c(&self, r: &Record) -> (f64, [f64; N_CONSTRAINTS]) {
        r.f_c(self.mission)
    }
    /// The base point `x` and its `N` forward perturbations (backward at the upper bound).
    pub fn fd_points(&self, x: &[f64]) -> Vec<Vec<f64>> {
        let mut points = vec![x.to_vec()];
        for (i, p) in DESIGN_PARAMS.iter().enumerate() {
            let mut xp = x.to_vec();
            xp[i] = if x[i] + p.fd_step <= 1.0 {
                x[i] + p.fd_step
            } else {
                x[i] - p.fd_step
            };
            points.push(xp);
        }
        points
    }
    /// The backward points `(i, x − h_i e_i)` to use where the forward point failed but the
    /// base point did not (and the backward point is inside the range).
    pub fn backward_retries(
        &self,
        x: &[f64],
        points: &[Vec<f64>],
        recs: &[Record],
    ) -> Vec<(usize, Vec<f64>)> {
        let mut retry = Vec::new();
        for (i, p) in DESIGN_PARAMS.iter().enumerate() {
            if !recs[i + 1].ok && recs[0].ok && points[i + 1][i] > x[i] && x[i] - p.fd_step >= 0.0 {
                let mut xb = x.to_vec();
                xb[i] = x[i] - p.fd_step;
                retry.push((i, xb));
            }
        }
        retry
    }
    /// f, c and their finite-difference derivatives from the records of the stencil `points`
    /// (base point first).
    pub fn assemble(&self, x: &[f64], points: &[Vec<f64>], recs: &[Record]) -> PointEval {
        let (f0, c0) = self.f_c(&recs[0]);
        let mut grad = vec![0.0; N];
        let mut jac = vec![vec![0.0; N]; N_CONSTRAINTS];
        for i in 0..N {
            let (fi, ci) = self.f_c(&recs[i + 1]);
            let h = points[i + 1][i] - x[i];
            grad[i] = (fi - f0) / h;
            for j in 0..N_CONSTRAINTS {
                jac[j][i] = (ci[j] - c0[j]) / h;
            }
        }
        // The orbit constraint is a step, not a slope: its FD derivative says nothing useful.
        jac[0] = vec![0.0; N];
        PointEval {
            f: f0,
            grad,
            c: c0.to_vec(),
            jac,
        }
    }
}
