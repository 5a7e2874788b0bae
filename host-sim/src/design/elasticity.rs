//! Central-difference elasticities of the payload with respect to the design parameters
//! (`ssto elasticity`), and the "smooth" and "stationary" tests of issue 9.
//!
//! # Equations
//!
//! For parameter `x_i` and relative step `h` (Table 1's values are all positive):
//!
//! ```text
//! x_i± = x_i·(1 ± h)                          (the other parameters unchanged)
//! e_i(h) = ((P(x⁺) − P(x⁻)) / P(x)) / ((x_i⁺ − x_i⁻) / x_i)      (dP/P)/(dx/x), central
//! ```
//!
//! with the differences of the representable `x_i±`, so rounding of the step does not bias `e`.
//! Each step costs a pair of sized missions; if either fails (no orbit) the elasticity is a
//! [`Sample::Failed`] naming the side, never a number.
//!
//! - **smooth**: every step gave a value and `max_h e − min_h e ≤ max(0.10·max_h |e|, 0.02)`
//!   ([`SMOOTH_REL`], [`SMOOTH_ABS`]);
//! - **stationary** (the five non-round parameters): `|e(h)| ≤ 0.10` at every step
//!   ([`STATIONARY_MAX`]);
//! - **bound sign** (the four round parameters, [`ROUND`]): the sign of `e` says which range
//!   bound of [`DESIGN_PARAMS`] the payload pulls towards; the KKT condition at a bound holds when
//!   the parameter sits on that bound and the sign points outward (`+` at the upper, `−` at the
//!   lower bound).
//!
//! # Determinism
//!
//! The points (base first, then per parameter and step the `+` and `−` points) are evaluated in
//! parallel with rayon; `collect` keeps their order, and the elasticities are computed serially
//! afterwards, so the output bits do not depend on the number of threads.

use super::param::{DesignParam, DESIGN_PARAMS, N};
use super::problem::Record;
use crate::mission::config::Mission;
use crate::mission::evaluate::evaluate;
use rayon::prelude::*;

/// The relative steps of `ssto elasticity` [-].
pub const STEPS: [f64; 3] = [1e-5, 1e-4, 1e-3];
/// Smoothness: relative agreement of the steps' elasticities [-].
pub const SMOOTH_REL: f64 = 0.10;
/// Smoothness: absolute agreement floor of the steps' elasticities [-].
pub const SMOOTH_ABS: f64 = 0.02;
/// Stationarity: largest |elasticity| of a non-round parameter at the optimum [-].
pub const STATIONARY_MAX: f64 = 0.10;
/// The four parameters whose Table 1 values are round (they may sit on a range bound).
pub const ROUND: [&str; 4] = [
    "q_cruise_pa",
    "rocket_expansion_ratio",
    "rocket_throat_area_m2",
    "ramscramjet_inlet_area_m2",
];

/// True for the parameters of [`ROUND`].
pub fn is_round(name: &str) -> bool {
    ROUND.contains(&name)
}

/// Indices (into [`DESIGN_PARAMS`]) of the five non-round parameters, in Table 1 order.
pub fn non_round_indices() -> Vec<usize> {
    (0..N)
        .filter(|&i| !is_round(DESIGN_PARAMS[i].name))
        .collect()
}

/// One elasticity: a value, or which side of the pair failed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Sample {
    /// The elasticity [-].
    Value(f64),
    /// The `+` and/or `−` point failed.
    Failed {
        /// The `x(1 + h)` point failed.
        plus: bool,
        /// The `x(1 − h)` point failed.
        minus: bool,
    },
}

impl Sample {
    /// The value, if the pair succeeded.
    pub fn value(self) -> Option<f64> {
        match self {
            Sample::Value(v) => Some(v),
            Sample::Failed { .. } => None,
        }
    }
}

/// The points of the stencil: `x` first, then for each index `i` of `indices` and each step `h`
/// of `steps`, `x` with `x_i(1 + h)` and with `x_i(1 − h)`.
pub fn stencil(x: &[f64], indices: &[usize], steps: &[f64]) -> Vec<Vec<f64>> {
    let mut points = vec![x.to_vec()];
    for &i in indices {
        for &h in steps {
            for s in [1.0, -1.0] {
                let mut p = x.to_vec();
                p[i] = x[i] * (1.0 + s * h);
                points.push(p);
            }
        }
    }
    points
}

/// The elasticities `e[k][l]` (index `indices[k]`, step `steps[l]`) from the function values of
/// [`stencil`]'s points (`None` = failed); `None` if the base point failed or is zero.
pub fn reduce(
    x: &[f64],
    indices: &[usize],
    steps: &[f64],
    values: &[Option<f64>],
) -> Option<Vec<Vec<Sample>>> {
    let points = stencil(x, indices, steps);
    let p0 = values.first().copied().flatten().filter(|p| *p != 0.0)?;
    let mut out = Vec::with_capacity(indices.len());
    let mut at = 1;
    for &i in indices {
        let mut row = Vec::with_capacity(steps.len());
        for _ in steps {
            let (vp, vm) = (values[at], values[at + 1]);
            let dx_rel = (points[at][i] - points[at + 1][i]) / x[i];
            row.push(match (vp, vm) {
                (Some(a), Some(b)) => Sample::Value(((a - b) / p0) / dx_rel),
                _ => Sample::Failed {
                    plus: vp.is_none(),
                    minus: vm.is_none(),
                },
            });
            at += 2;
        }
        out.push(row);
    }
    Some(out)
}

/// Elasticities of `f` at `x` (see [`stencil`] and [`reduce`]), the points in parallel.
pub fn elasticities<F>(
    f: &F,
    x: &[f64],
    indices: &[usize],
    steps: &[f64],
) -> Option<Vec<Vec<Sample>>>
where
    F: Fn(&[f64]) -> Option<f64> + Sync,
{
    let points = stencil(x, indices, steps);
    let values: Vec<Option<f64>> = points.par_iter().map(|p| f(p)).collect();
    reduce(x, indices, steps, &values)
}

/// True when every sample has a value and they agree within `max(0.10·max|e|, 0.02)`.
pub fn smooth(samples: &[Sample]) -> bool {
    let v: Vec<f64> = samples.iter().filter_map(|s| s.value()).collect();
    if v.len() != samples.len() || v.is_empty() {
        return false;
    }
    let hi = v.iter().fold(f64::NEG_INFINITY, |a, b| a.max(*b));
    let lo = v.iter().fold(f64::INFINITY, |a, b| a.min(*b));
    let mag = v.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    hi - lo <= (SMOOTH_REL * mag).max(SMOOTH_ABS)
}

/// True when every sample has a value with `|e| ≤ 0.10`.
pub fn stationary(samples: &[Sample]) -> bool {
    !samples.is_empty()
        && samples
            .iter()
            .all(|s| s.value().is_some_and(|v| v.abs() <= STATIONARY_MAX))
}

/// The sign of a round parameter's elasticity with respect to its range bounds.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BoundSign {
    /// +1 (payload grows towards the upper bound), −1 (towards the lower), 0 (no sign: the samples
    /// are zero, disagree in sign or failed).
    pub sign: i8,
    /// The bound the sign points to (`"upper"`, `"lower"`, or `"none"`).
    pub toward: &'static str,
    /// The parameter sits on that bound (within 1e-9 relative).
    pub at_bound: bool,
    /// KKT at a bound: on the bound the sign points outward of.
    pub kkt: bool,
}

/// The bound sign of `p` at `value` from its samples.
pub fn bound_sign(p: &DesignParam, value: f64, samples: &[Sample]) -> BoundSign {
    let v: Vec<f64> = samples.iter().filter_map(|s| s.value()).collect();
    let sign = if v.len() == samples.len() && !v.is_empty() && v.iter().all(|e| *e > 0.0) {
        1
    } else if v.len() == samples.len() && !v.is_empty() && v.iter().all(|e| *e < 0.0) {
        -1
    } else {
        0
    };
    let on = |b: f64| (value - b).abs() <= 1e-9 * b.abs().max(1e-300);
    let (toward, at_bound) = match sign {
        1 => ("upper", on(p.upper)),
        -1 => ("lower", on(p.lower)),
        _ => ("none", false),
    };
    BoundSign {
        sign,
        toward,
        at_bound,
        kkt: at_bound,
    }
}

/// One row of the elasticity table.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Row {
    /// Parameter name (the `[design]` key).
    pub name: &'static str,
    /// Unit of `value`.
    pub unit: &'static str,
    /// The parameter's value at the design, in `unit`.
    pub value: f64,
    /// One of [`ROUND`].
    pub round: bool,
    /// `(step, sample)` per relative step.
    pub samples: Vec<(f64, Sample)>,
    /// [`smooth`].
    pub smooth: bool,
    /// [`stationary`] (non-round parameters only).
    pub stationary: Option<bool>,
    /// [`bound_sign`] (round parameters only).
    pub bound: Option<BoundSign>,
}

/// The elasticity table of a design.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Table {
    /// Payload at the design, kg.
    pub payload_kg: f64,
    /// The relative steps [-].
    pub steps: Vec<f64>,
    /// One row per design parameter, Table 1 order.
    pub rows: Vec<Row>,
}

/// Why the elasticity table could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ElasticityError {
    /// The design itself fails (no orbit) or has zero payload.
    #[error("the base design does not reach orbit with a nonzero payload (status {status})")]
    BaseFailed {
        /// The mission status of the base design.
        status: String,
    },
    /// A step outside (0, 0.5).
    #[error("relative step {step}: expected a value in (0, 0.5)")]
    Step {
        /// The step given.
        step: f64,
    },
}

/// The design vector (in each parameter's unit, [`DESIGN_PARAMS`] order) of `mission`.
pub fn design_vector(mission: &Mission) -> [f64; N] {
    let d = mission.design_parameters();
    DESIGN_PARAMS.map(|p| p.value(&d))
}

/// The payload (kg) of `mission` with the design vector `x`, or `None` if it fails.
pub fn payload(mission: &Mission, x: &[f64]) -> Option<f64> {
    let mut m = *mission;
    for (p, v) in DESIGN_PARAMS.iter().zip(x) {
        (p.set)(&mut m.design, *v);
    }
    let r = Record::of(&evaluate(&m, false).summary);
    r.ok.then_some(r.payload_kg)
}

/// The elasticity table of `mission`'s design at the relative `steps`.
pub fn table(mission: &Mission, steps: &[f64]) -> Result<Table, ElasticityError> {
    if let Some(&step) = steps.iter().find(|h| !(**h > 0.0 && **h < 0.5)) {
        return Err(ElasticityError::Step { step });
    }
    let x = design_vector(mission);
    let indices: Vec<usize> = (0..N).collect();
    let f = |p: &[f64]| payload(mission, p);
    let points = stencil(&x, &indices, steps);
    let values: Vec<Option<f64>> = points.par_iter().map(|p| f(p)).collect();
    let base_failed = || ElasticityError::BaseFailed {
        status: evaluate(mission, false).summary.status.as_str().to_string(),
    };
    let p0 = values.first().copied().flatten().ok_or_else(base_failed)?;
    let e = reduce(&x, &indices, steps, &values).ok_or_else(base_failed)?;
    let rows = DESIGN_PARAMS
        .iter()
        .zip(e)
        .zip(x)
        .map(|((p, s), v)| {
            let round = is_round(p.name);
            Row {
                name: p.name,
                unit: p.unit,
                value: v,
                round,
                samples: steps.iter().copied().zip(s.iter().copied()).collect(),
                smooth: smooth(&s),
                stationary: (!round).then(|| stationary(&s)),
                bound: round.then(|| bound_sign(p, v, &s)),
            }
        })
        .collect();
    Ok(Table {
        payload_kg: p0,
        steps: steps.to_vec(),
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_names_are_design_parameters_and_five_are_left() {
        for n in ROUND {
            assert!(super::super::param::by_name(n).is_some(), "{n}");
        }
        assert_eq!(non_round_indices().len(), 5);
    }

    #[test]
    fn elasticity_of_a_power_law_is_its_exponent() {
        // P = x0² · x1^(−1/2) · (3 + 0·x2): elasticities 2, −1/2, 0.
        let f = |x: &[f64]| Some(x[0] * x[0] / crate::math::sqrt(x[1]) * (3.0 + 0.0 * x[2]));
        let x = [1.7, 4.0, 2.0];
        let e = elasticities(&f, &x, &[0, 1, 2], &STEPS).unwrap();
        for (k, want) in [2.0, -0.5, 0.0].iter().enumerate() {
            for s in &e[k] {
                let v = s.value().unwrap();
                assert!((v - want).abs() < 1e-5, "{k}: {v} vs {want}");
            }
            assert!(smooth(&e[k]));
        }
        assert!(!stationary(&e[0]) && stationary(&e[2]));
    }

    #[test]
    fn failed_points_are_reported_not_used() {
        let f = |x: &[f64]| (x[0] < 1.0005).then_some(x[0]);
        let e = elasticities(&f, &[1.0], &[0], &STEPS).unwrap();
        assert!(e[0][0].value().is_some() && e[0][1].value().is_some());
        assert_eq!(
            e[0][2],
            Sample::Failed {
                plus: true,
                minus: false
            }
        );
        assert!(!smooth(&e[0]) && !stationary(&e[0]));
        assert!(elasticities(&|_: &[f64]| None, &[1.0], &[0], &STEPS).is_none());
    }

    #[test]
    fn smooth_uses_the_larger_of_ten_percent_and_two_hundredths() {
        let s = |v: &[f64]| v.iter().map(|x| Sample::Value(*x)).collect::<Vec<_>>();
        assert!(smooth(&s(&[1.0, 1.09, 0.995])));
        assert!(!smooth(&s(&[1.0, 1.2, 1.0])));
        assert!(smooth(&s(&[0.0, 0.019, 0.01])));
        assert!(!smooth(&s(&[0.0, 0.03, 0.0])));
    }

    #[test]
    fn bound_sign_is_kkt_only_on_the_bound_it_points_out_of() {
        let (_, p) = super::super::param::by_name("q_cruise_pa").unwrap();
        let up = [Sample::Value(0.3); 3];
        let down = [Sample::Value(-0.3); 3];
        assert!(bound_sign(p, p.upper, &up).kkt);
        assert!(!bound_sign(p, p.lower, &up).kkt);
        assert!(bound_sign(p, p.lower, &down).kkt);
        let mid = bound_sign(p, 0.5 * (p.lower + p.upper), &down);
        assert_eq!((mid.sign, mid.toward, mid.kkt), (-1, "lower", false));
        let mixed = [Sample::Value(0.3), Sample::Value(-0.1), Sample::Value(0.2)];
        assert_eq!(bound_sign(p, p.upper, &mixed).sign, 0);
    }
}
