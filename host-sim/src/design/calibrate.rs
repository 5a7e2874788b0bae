//! The calibration fit (`ssto calibrate`): the calibration factors named in a fit file
//! (`tables/calibration_fit.toml`), fitted inside their credible bands by bounded least squares
//! ([`super::lsq`]) to Table 1's performance rows and, optionally, to stationarity at Table 1.
//!
//! # Residuals
//!
//! For factor vector `c` (each factor is a mission key set with `--set KEY=VALUE` semantics):
//!
//! ```text
//! r_row  = w_row · d_row(c) / tol_row        d = (model − paper)/paper (or points for shares),
//!                                            tol the row's tolerance — both from host_sim::paper
//! r_stat = w_stat · e_i(c; h)·P(c)/P₁ / 0.10 e_i the central-difference payload elasticity of
//!                                            each non-round parameter at step h (default 1e-3),
//!                                            P the model's payload, P₁ Table 1's 19,214 kg
//! ```
//!
//! so a residual of magnitude 1 is a row exactly at its tolerance (or |e| = 0.10 at Table 1's
//! payload). The factor P/P₁ makes r_stat the payload's derivative (dP/d ln x)/P₁: with the
//! elasticity itself, a fit lowers every |e| by raising P (e ∝ 1/P at a fixed slope), the
//! direction the first stationarity fits took (payload 20.2 → 39.8 t while |e| fell). At a fit
//! with the payload row in tolerance the two differ by at most that tolerance (±15 %). Rows are
//! evaluated at the mission's `[design]` (the embedded reference mission's is Table 1). A mission
//! that fails (no orbit, or a factor value its validation rejects) is a failed evaluation: the
//! least-squares method never uses it (see [`super::lsq`]).
//!
//! # Fit file
//!
//! ```toml
//! [fit]
//! max_iterations = 12          # bound on the Jacobians
//! stationarity = false         # add the r_stat residuals
//! stationarity_weight = 1.0
//! stationarity_step = 1e-3
//! [[row]]                      # one per fitted row of host_sim::paper::fit_rows
//! name = "payload"
//! weight = 1.0
//! [[factor]]                   # one per calibration factor
//! key = "calibration.drag"     # any mission key (dotted, or bare as for --set)
//! lower = 0.25                 # credible band
//! upper = 0.6
//! fd_step = 0.005              # forward-difference step, in the factor's unit
//! source = "why this band"
//! ```
//!
//! Errors name the file, the line and the key ([`FitError`]). The start is the mission's own
//! value of each factor, clamped into its band.
//!
//! # Determinism and cost
//!
//! A residual evaluation is 1 sized mission (rows only) or 1 + 2·5 (with stationarity); the
//! Jacobian's n + 1 points and the two damping trials are batched and run in parallel, reduced
//! in a fixed order: same inputs, same bits, for any number of threads.

use super::elasticity::{non_round_indices, payload, reduce, stencil, STATIONARY_MAX};
use super::lsq::{self, Fit, Options, Residuals};
use crate::mission::config::{line_col, FileError, Mission, MissionError};
use crate::mission::evaluate::{evaluate, Summary};
use crate::paper;
use rayon::prelude::*;
use serde::Deserialize;
use toml::Spanned;

/// Why a fit file could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// The mission could not be written as TOML (the fit re-reads it with each factor set).
    #[error(transparent)]
    Mission(crate::mission::config::MissionError),
    /// The file could not be read, or is not valid TOML for the fit's schema.
    #[error(transparent)]
    File(#[from] FileError),
    /// A value the fit cannot use.
    #[error("{file}:{line}: `{key}`: {message}")]
    Invalid {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// The key (`factor.lower`, `row.name`, ...) or the mission key.
        key: String,
        /// What was wrong.
        message: String,
    },
    /// The mission at the start point fails.
    #[error("the mission fails at the start point (status {status})")]
    StartFailed {
        /// Mission status.
        status: String,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FitToml {
    #[serde(default)]
    fit: FitSection,
    #[serde(default)]
    row: Vec<RowToml>,
    factor: Vec<FactorToml>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, default)]
struct FitSection {
    max_iterations: Spanned<u32>,
    stationarity: bool,
    stationarity_weight: Spanned<f64>,
    stationarity_step: Spanned<f64>,
}

impl Default for FitSection {
    fn default() -> Self {
        FitSection {
            max_iterations: Spanned::new(0..0, 12),
            stationarity: false,
            stationarity_weight: Spanned::new(0..0, 1.0),
            stationarity_step: Spanned::new(0..0, 1e-3),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RowToml {
    name: Spanned<String>,
    #[serde(default = "one")]
    weight: Spanned<f64>,
}

fn one() -> Spanned<f64> {
    Spanned::new(0..0, 1.0)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FactorToml {
    key: Spanned<String>,
    lower: Spanned<f64>,
    upper: Spanned<f64>,
    fd_step: Spanned<f64>,
    source: String,
}

/// One calibration factor of the fit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Factor {
    /// The dotted mission key (`calibration.drag`).
    pub key: String,
    /// Lower end of the credible band, in the factor's unit.
    pub lower: f64,
    /// Upper end of the credible band.
    pub upper: f64,
    /// Forward-difference step, in the factor's unit.
    pub fd_step: f64,
    /// Why this band (source).
    pub source: String,
    /// The mission's value (the fit's start before clamping).
    pub start: f64,
}

/// One fitted row.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RowSpec {
    /// Row name in [`paper::fit_rows`].
    pub name: String,
    /// Weight [-].
    pub weight: f64,
    /// Line in the fit file (for the error of an unknown name).
    #[serde(skip)]
    pub line: usize,
}

/// A validated fit definition.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FitSpec {
    /// The fit file's name.
    pub file: String,
    /// The factors.
    pub factors: Vec<Factor>,
    /// The fitted rows.
    pub rows: Vec<RowSpec>,
    /// Stationarity residuals: `(weight, relative step)`, if on.
    pub stationarity: Option<(f64, f64)>,
    /// Bound on the Jacobians.
    pub max_iterations: u32,
}

/// The dotted form of mission key `key` and its value in `mission`; the lookup of bare keys is
/// that of `--set` (`[design]` first, then each section in file order).
pub fn mission_value(mission: &Mission, key: &str) -> Option<(String, f64)> {
    let v = toml::Value::try_from(mission).ok()?;
    let t = v.as_table()?;
    let (section, name) = match key.split_once('.') {
        Some((s, n)) => (s.to_string(), n.to_string()),
        None => {
            let order = [
                "design",
                "mission",
                "law",
                "vehicle",
                "rocket",
                "propellant",
                "calibration",
                "limits",
                "sizing",
            ];
            let s = order.iter().find(|s| {
                t.get(**s)
                    .and_then(|x| x.as_table())
                    .is_some_and(|x| x.contains_key(key))
            })?;
            (s.to_string(), key.to_string())
        }
    };
    let x = t.get(&section)?.as_table()?.get(&name)?;
    let value = x.as_float().or_else(|| x.as_integer().map(|i| i as f64))?;
    Some((format!("{section}.{name}"), value))
}

/// The `--set` arguments of factor values `c`.
pub fn sets(spec: &FitSpec, c: &[f64]) -> Vec<String> {
    spec.factors
        .iter()
        .zip(c)
        .map(|(f, v)| format!("{}={v:?}", f.key))
        .collect()
}

/// `mission` with the factor values `c`.
pub fn with_factors(mission: &Mission, spec: &FitSpec, c: &[f64]) -> Result<Mission, MissionError> {
    Mission::from_toml_str(&mission.to_toml_string()?, "<calibration>", &sets(spec, c))
}

/// Parses and checks fit-file text `text` (named `file`) against `mission`.
pub fn parse(text: &str, file: &str, mission: &Mission) -> Result<FitSpec, FitError> {
    let raw: FitToml = toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((0, 0), |s| line_col(text, s.start));
        FitError::from(FileError::Parse {
            file: file.to_string(),
            line,
            column,
            message: e.message().trim().to_string(),
        })
    })?;
    let bad = |span: std::ops::Range<usize>, key: &str, message: String| FitError::Invalid {
        file: file.to_string(),
        line: line_col(text, span.start).0,
        key: key.to_string(),
        message,
    };
    let mut factors: Vec<Factor> = Vec::new();
    for f in &raw.factor {
        let key = f.key.get_ref();
        let (dotted, start) = mission_value(mission, key)
            .ok_or_else(|| bad(f.key.span(), key, "not a numeric key of the mission".into()))?;
        if factors.iter().any(|g| g.key == dotted) {
            return Err(bad(f.key.span(), key, "factor given twice".into()));
        }
        let (lo, hi, h) = (*f.lower.get_ref(), *f.upper.get_ref(), *f.fd_step.get_ref());
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(bad(
                f.upper.span(),
                "factor.upper",
                format!("band [{lo}, {hi}] of `{dotted}`: expected finite lower < upper"),
            ));
        }
        if !(h > 0.0 && h < hi - lo) {
            return Err(bad(
                f.fd_step.span(),
                "factor.fd_step",
                format!("{h} for `{dotted}`: expected 0 < fd_step < upper − lower"),
            ));
        }
        factors.push(Factor {
            key: dotted,
            lower: lo,
            upper: hi,
            fd_step: h,
            source: f.source.clone(),
            start,
        });
    }
    if factors.is_empty() {
        return Err(bad(0..0, "factor", "no [[factor]] given".into()));
    }
    let mut rows = Vec::new();
    for r in &raw.row {
        let w = *r.weight.get_ref();
        if !(w.is_finite() && w > 0.0) {
            return Err(bad(
                r.weight.span(),
                "row.weight",
                format!("{w}: expected > 0"),
            ));
        }
        rows.push(RowSpec {
            name: r.name.get_ref().clone(),
            weight: w,
            line: line_col(text, r.name.span().start).0,
        });
    }
    let fit = &raw.fit;
    let stationarity = if fit.stationarity {
        let (w, h) = (
            *fit.stationarity_weight.get_ref(),
            *fit.stationarity_step.get_ref(),
        );
        if !(w.is_finite() && w > 0.0) {
            let s = fit.stationarity_weight.span();
            return Err(bad(
                s,
                "fit.stationarity_weight",
                format!("{w}: expected > 0"),
            ));
        }
        if !(h > 0.0 && h < 0.5) {
            let s = fit.stationarity_step.span();
            return Err(bad(
                s,
                "fit.stationarity_step",
                format!("{h}: expected in (0, 0.5)"),
            ));
        }
        Some((w, h))
    } else {
        None
    };
    if rows.is_empty() && stationarity.is_none() {
        return Err(bad(
            0..0,
            "row",
            "no [[row]] and no stationarity: nothing to fit".into(),
        ));
    }
    let spec = FitSpec {
        file: file.to_string(),
        factors,
        rows,
        stationarity,
        max_iterations: *fit.max_iterations.get_ref(),
    };
    // Both ends of every band must give a valid mission.
    for (k, f) in spec.factors.iter().enumerate() {
        for v in [f.lower, f.upper] {
            let mut c: Vec<f64> = spec.factors.iter().map(|g| g.start).collect();
            c[k] = v;
            if let Err(e) = with_factors(mission, &spec, &c) {
                let span = raw.factor[k].key.span();
                return Err(bad(span, &f.key, format!("band end {v} is rejected: {e}")));
            }
        }
    }
    Ok(spec)
}

/// Reads and checks fit file `path` against `mission`.
pub fn load(path: &std::path::Path, mission: &Mission) -> Result<FitSpec, FitError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| FileError::Io {
        file: file.clone(),
        message: e.to_string(),
    })?;
    parse(&text, &file, mission)
}

/// One residual's label and normalized value.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ResidualRow {
    /// Row name, or `elasticity <parameter>`.
    pub label: String,
    /// The paper's value (0 for an elasticity).
    pub paper: f64,
    /// The model's value (the elasticity for a stationarity residual).
    pub model: f64,
    /// The normalized residual `w·d/tol` (or `w·e/0.10`).
    pub residual: f64,
}

/// The calibration problem: the mission, the fit, the residuals.
pub struct Problem<'a> {
    mission: &'a Mission,
    spec: &'a FitSpec,
    text: String,
}

impl<'a> Problem<'a> {
    /// The problem of `spec` around `mission`.
    pub fn new(mission: &'a Mission, spec: &'a FitSpec) -> Result<Self, FitError> {
        Ok(Problem {
            mission,
            spec,
            text: mission.to_toml_string().map_err(FitError::Mission)?,
        })
    }

    fn mission_at(&self, c: &[f64]) -> Option<Mission> {
        Mission::from_toml_str(&self.text, "<calibration>", &sets(self.spec, c)).ok()
    }

    /// The design points of one residual evaluation (base first, then the stencil).
    fn design_points(&self) -> (Vec<f64>, Vec<usize>, Vec<Vec<f64>>) {
        let x = super::elasticity::design_vector(self.mission).to_vec();
        let idx = non_round_indices();
        let pts = match self.spec.stationarity {
            Some((_, h)) => stencil(&x, &idx, &[h]),
            None => vec![x.clone()],
        };
        (x, idx, pts)
    }

    /// The residual rows at `c` (`None` if an evaluation failed).
    pub fn detail(&self, c: &[f64]) -> Option<Vec<ResidualRow>> {
        self.details(&[c.to_vec()]).into_iter().next().flatten()
    }

    /// The residual rows at each point of `cs`, every mission of the batch in parallel.
    pub fn details(&self, cs: &[Vec<f64>]) -> Vec<Option<Vec<ResidualRow>>> {
        let (x, idx, pts) = self.design_points();
        let missions: Vec<Option<Mission>> = cs.iter().map(|c| self.mission_at(c)).collect();
        let jobs: Vec<(usize, usize)> = (0..cs.len())
            .flat_map(|i| (0..pts.len()).map(move |k| (i, k)))
            .collect();
        let out: Vec<(Option<f64>, Option<Summary>)> = jobs
            .par_iter()
            .map(|&(i, k)| match &missions[i] {
                None => (None, None),
                Some(m) if k == 0 => {
                    let s = evaluate(&with_design(m, &pts[0]), false).summary;
                    let ok = super::problem::reached_orbit(&s) && s.payload_kg.is_finite();
                    (ok.then_some(s.payload_kg), Some(s))
                }
                Some(m) => (payload(m, &pts[k]), None),
            })
            .collect();
        let mut res = Vec::with_capacity(cs.len());
        for i in 0..cs.len() {
            let chunk = &out[i * pts.len()..(i + 1) * pts.len()];
            res.push(self.assemble(&x, &idx, chunk));
        }
        res
    }

    fn assemble(
        &self,
        x: &[f64],
        idx: &[usize],
        chunk: &[(Option<f64>, Option<Summary>)],
    ) -> Option<Vec<ResidualRow>> {
        chunk.first()?.0?;
        let s = chunk.first()?.1.as_ref()?;
        let table = paper::fit_rows(s);
        let mut out = Vec::new();
        for spec in &self.spec.rows {
            let row = table.iter().find(|r| r.name == spec.name)?;
            let r = spec.weight * row.difference() / row.tolerance;
            if !r.is_finite() {
                return None;
            }
            out.push(ResidualRow {
                label: row.name.to_string(),
                paper: row.paper,
                model: row.model,
                residual: r,
            });
        }
        if let Some((w, h)) = self.spec.stationarity {
            let scale = s.payload_kg / paper::PAYLOAD_KG.value;
            let values: Vec<Option<f64>> = chunk.iter().map(|c| c.0).collect();
            let e = reduce(x, idx, &[h], &values)?;
            for (k, &i) in idx.iter().enumerate() {
                let v = e[k].first()?.value()?;
                let r = w * v * scale / STATIONARY_MAX;
                if !r.is_finite() {
                    return None;
                }
                out.push(ResidualRow {
                    label: format!("elasticity {}", super::param::DESIGN_PARAMS[i].name),
                    paper: 0.0,
                    model: v,
                    residual: r,
                });
            }
        }
        Some(out)
    }

    /// Row names of the fit that [`paper::fit_rows`] does not have (checked on summary `s`).
    pub fn unknown_rows(&self, s: &Summary) -> Option<&RowSpec> {
        let table = paper::fit_rows(s);
        self.spec
            .rows
            .iter()
            .find(|r| !table.iter().any(|t| t.name == r.name))
    }
}

/// `m` with the design vector `x` ([`super::param::DESIGN_PARAMS`] order, each in its unit).
fn with_design(m: &Mission, x: &[f64]) -> Mission {
    let mut m = *m;
    for (p, v) in super::param::DESIGN_PARAMS.iter().zip(x) {
        (p.set)(&mut m.design, *v);
    }
    m
}

impl Residuals for Problem<'_> {
    fn residuals(&self, points: &[Vec<f64>]) -> Vec<Option<Vec<f64>>> {
        self.details(points)
            .into_iter()
            .map(|d| d.map(|rows| rows.iter().map(|r| r.residual).collect()))
            .collect()
    }
}

/// The result of `ssto calibrate`.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The least-squares result (x = fitted factor values, in fit-file order).
    pub fit: Fit,
    /// The start (the mission's values clamped into the bands).
    pub start: Vec<f64>,
    /// Residual rows at the start.
    pub before: Vec<ResidualRow>,
    /// Residual rows at the fitted factors.
    pub after: Vec<ResidualRow>,
}

/// Runs the fit of `spec` on `mission`.
pub fn calibrate(mission: &Mission, spec: &FitSpec) -> Result<Calibration, FitError> {
    let problem = Problem::new(mission, spec)?;
    let start: Vec<f64> = spec
        .factors
        .iter()
        .map(|f| f.start.clamp(f.lower, f.upper))
        .collect();
    // Check the row names and the start before the fit.
    let m0 = problem
        .mission_at(&start)
        .ok_or_else(|| FitError::StartFailed {
            status: "invalid mission".into(),
        })?;
    let s0 = evaluate(&m0, false).summary;
    if let Some(r) = problem.unknown_rows(&s0) {
        let names: Vec<&str> = paper::fit_rows(&s0).iter().map(|t| t.name).collect();
        return Err(FitError::Invalid {
            file: spec.file.clone(),
            line: r.line,
            key: "row.name".into(),
            message: format!("`{}`: expected one of {}", r.name, names.join(", ")),
        });
    }
    let before = problem
        .detail(&start)
        .ok_or_else(|| FitError::StartFailed {
            status: s0.status.as_str().to_string(),
        })?;
    let opts = Options::new(
        spec.factors.iter().map(|f| f.lower).collect(),
        spec.factors.iter().map(|f| f.upper).collect(),
        spec.factors.iter().map(|f| f.fd_step).collect(),
        spec.max_iterations,
    );
    let fit = lsq::solve(&problem, &start, &opts);
    let after = problem.detail(&fit.x).unwrap_or_default();
    Ok(Calibration {
        fit,
        start,
        before,
        after,
    })
}

/// The mission-file block of the fitted factors: one `[section]` per section, in fit order.
pub fn block(spec: &FitSpec, c: &[f64]) -> String {
    let mut sections: Vec<(&str, Vec<(&str, f64)>)> = Vec::new();
    for (f, v) in spec.factors.iter().zip(c) {
        let (s, n) = f
            .key
            .split_once('.')
            .unwrap_or(("calibration", f.key.as_str()));
        match sections.iter_mut().find(|(t, _)| *t == s) {
            Some((_, keys)) => keys.push((n, *v)),
            None => sections.push((s, vec![(n, *v)])),
        }
    }
    let mut out = format!(
        "# fitted by `ssto calibrate` ({}); paste into the mission file\n",
        spec.file
    );
    for (s, keys) in sections {
        out.push_str(&format!("[{s}]\n"));
        for (n, v) in keys {
            out.push_str(&format!("{n} = {v:?}\n"));
        }
    }
    out
}
