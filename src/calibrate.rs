//! `ssto elasticity` and `ssto calibrate`: the command-line side of
//! [`host_sim::design::elasticity`] and [`host_sim::design::calibrate`] — the `--at` design, the
//! `--steps` list, the text and JSON tables, and the `[calibration]` block of `--write`.

use crate::write_atomic;
use guidance_core::DesignParameters;
use host_sim::design::calibrate::{self, Calibration, FitError, FitSpec, ResidualRow};
use host_sim::design::elasticity::{self, ElasticityError, Sample, Table};
use host_sim::design::param::DESIGN_PARAMS;
use host_sim::mission::config::{Mission, MissionError};
use std::path::{Path, PathBuf};

/// The embedded fit definition (`tables/calibration_fit.toml`).
pub const CALIBRATION_FIT_TOML: &str = include_str!("../tables/calibration_fit.toml");

/// Why `ssto elasticity` or `ssto calibrate` failed (the CLI prints it and exits 2).
#[derive(Debug, thiserror::Error)]
pub enum CalibrateCmdError {
    /// The mission file or a `--set` override is invalid.
    #[error(transparent)]
    Mission(#[from] MissionError),
    /// The fit file is invalid, or the fit cannot start.
    #[error(transparent)]
    Fit(#[from] FitError),
    /// The elasticity table cannot be made.
    #[error(transparent)]
    Elasticity(#[from] ElasticityError),
    /// `--at FILE` / `--from FILE`: a `result.json` that cannot be read or has no design value.
    #[error("{option} {path}: {message} (expected table1, initial, a result.json of `ssto optimize` or a mission file)", path = path.display())]
    At {
        /// The option that named the file (`--at`, `--from`).
        option: &'static str,
        /// The file.
        path: PathBuf,
        /// What was wrong.
        message: String,
    },
    /// `--steps` is not a comma-separated list of numbers.
    #[error("--steps {value}: expected comma-separated relative steps, e.g. 1e-5,1e-4,1e-3")]
    Steps {
        /// The argument as given.
        value: String,
    },
    /// A file could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// JSON could not be produced.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
}

/// The design named by `--at`: `table1` (the paper's), `initial` (the optimizer's embedded
/// initial design), a `result.json` of `ssto optimize` (its `design`), or a mission file (its
/// `[design]`).
pub fn at_design(at: &str) -> Result<DesignParameters, CalibrateCmdError> {
    design_named("--at", at)
}

/// [`at_design`] for the command-line option `option` (named in its errors).
pub fn design_named(option: &'static str, at: &str) -> Result<DesignParameters, CalibrateCmdError> {
    match at {
        "table1" => Ok(host_sim::paper::DESIGN),
        "initial" => Ok(host_sim::design::optimize::INITIAL_DESIGN),
        file if file.ends_with(".json") => {
            let path = PathBuf::from(file);
            let err = |message: String| CalibrateCmdError::At {
                option,
                path: path.clone(),
                message,
            };
            let text = std::fs::read_to_string(&path).map_err(|e| err(e.to_string()))?;
            let v: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| err(e.to_string()))?;
            let mut d = host_sim::paper::DESIGN;
            for p in &DESIGN_PARAMS {
                let x = v["design"][p.name]
                    .as_f64()
                    .ok_or_else(|| err(format!("design.{} missing", p.name)))?;
                (p.set)(&mut d, x);
            }
            Ok(d)
        }
        file => Ok(Mission::from_file(Path::new(file), &[])?.design_parameters()),
    }
}

/// Parses `--steps`.
pub fn parse_steps(value: &str) -> Result<Vec<f64>, CalibrateCmdError> {
    let steps: Option<Vec<f64>> = value
        .split(',')
        .map(|s| s.trim().parse::<f64>().ok())
        .collect();
    match steps {
        Some(s) if !s.is_empty() => Ok(s),
        _ => Err(CalibrateCmdError::Steps {
            value: value.to_string(),
        }),
    }
}

fn sample_text(s: &Sample) -> String {
    match s {
        Sample::Value(v) => format!("{v:+.3}"),
        Sample::Failed {
            plus: true,
            minus: true,
        } => "fail±".into(),
        Sample::Failed { plus: true, .. } => "fail+".into(),
        Sample::Failed { .. } => "fail−".into(),
    }
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

/// The text table of an elasticity [`Table`] at design `label`.
pub fn elasticity_text(t: &Table, label: &str) -> String {
    let mut out = format!(
        "payload elasticities (dP/P)/(dx/x), central differences, at {label}: payload {:.1} kg\n\n",
        t.payload_kg
    );
    out.push_str(&format!("{:<34} {:>12}", "parameter", "value"));
    for h in &t.steps {
        out.push_str(&format!(" {:>9}", format!("h={h:e}")));
    }
    out.push_str(&format!(
        "  {:<6}  {}\n",
        "smooth", "stationary (|e|<=0.10) / bound sign"
    ));
    for r in &t.rows {
        let value = if r.value.abs() < 0.01 {
            format!("{:.4e}", r.value)
        } else {
            format!("{:.6}", r.value)
        };
        out.push_str(&format!(
            "{:<34} {:>12}",
            format!("{} [{}]", r.name, r.unit),
            value
        ));
        for (_, s) in &r.samples {
            out.push_str(&format!(" {:>9}", sample_text(s)));
        }
        let last = match (&r.stationary, &r.bound) {
            (Some(st), _) => yes(*st).to_string(),
            (None, Some(b)) => match b.sign {
                0 => "no sign (round)".to_string(),
                s => format!(
                    "{} -> {} bound, {} (round)",
                    if s > 0 { "+" } else { "-" },
                    b.toward,
                    if b.kkt {
                        "on it: KKT ok"
                    } else {
                        "interior: not KKT"
                    }
                ),
            },
            (None, None) => String::new(),
        };
        out.push_str(&format!("  {:<6}  {last}\n", yes(r.smooth)));
    }
    let smooth = t.rows.iter().filter(|r| r.smooth).count();
    let stat = t.rows.iter().filter(|r| r.stationary == Some(true)).count();
    let kkt = t
        .rows
        .iter()
        .filter(|r| r.bound.is_some_and(|b| b.kkt))
        .count();
    out.push_str(&format!(
        "\nsmooth {smooth}/{}, stationary {stat}/5, round on their bound with outward sign {kkt}/4\n",
        t.rows.len()
    ));
    out
}

/// `ssto elasticity`: the table (text or JSON) of `mission` (its `[design]` replaced by `--at`).
pub fn run_elasticity(
    mission: &Mission,
    at: Option<&str>,
    steps: &str,
    json: bool,
) -> Result<String, CalibrateCmdError> {
    let steps = parse_steps(steps)?;
    let mut m = *mission;
    if let Some(a) = at {
        m.design = at_design(a)?;
    }
    let label = at.unwrap_or("the mission's [design]");
    let t = elasticity::table(&m, &steps)?;
    if json {
        let v = serde_json::json!({ "at": label, "table": t });
        Ok(format!("{}\n", serde_json::to_string_pretty(&v)?))
    } else {
        Ok(elasticity_text(&t, label))
    }
}

fn residual_table(before: &[ResidualRow], after: &[ResidualRow]) -> String {
    let mut out = format!(
        "{:<36} {:>12} {:>12} {:>12} {:>9} {:>9}\n",
        "residual", "paper", "before", "after", "r before", "r after"
    );
    let f = |x: f64| {
        if x.abs() >= 100.0 {
            format!("{x:.0}")
        } else {
            format!("{x:.4}")
        }
    };
    for (i, b) in before.iter().enumerate() {
        let a = after.get(i);
        out.push_str(&format!(
            "{:<36} {:>12} {:>12} {:>12} {:>+9.3} {:>9}\n",
            b.label,
            f(b.paper),
            f(b.model),
            a.map_or("fail".into(), |a| f(a.model)),
            b.residual,
            a.map_or("fail".into(), |a| format!("{:+.3}", a.residual)),
        ));
    }
    let cost =
        |rows: &[ResidualRow]| 0.5 * rows.iter().fold(0.0, |s, r| s + r.residual * r.residual);
    out.push_str(&format!(
        "F = ½Σr²: before {:.6}, after {:.6}\n",
        cost(before),
        cost(after)
    ));
    out
}

/// The text report of a [`Calibration`].
pub fn calibrate_text(spec: &FitSpec, c: &Calibration) -> String {
    let mut out = format!(
        "ssto calibrate ({}): {} after {} iterations, {} evaluations ({} sized mission(s) per evaluation)\n\n",
        spec.file,
        c.fit.status.as_str(),
        c.fit.iterations,
        c.fit.evaluations,
        if spec.stationarity.is_some() { 11 } else { 1 },
    );
    let held = c.fit.log.last().map_or(0, |i| i.held_columns);
    if held > 0 {
        out.push_str(&format!(
            "{held} factor(s) held in the last iteration: their Jacobian columns failed both ways\n\n"
        ));
    }
    out.push_str(&format!(
        "{:<34} {:>9} {:>9} {:>12} {:>12}  {}\n",
        "factor", "lower", "upper", "start", "fitted", "at bound"
    ));
    for (i, f) in spec.factors.iter().enumerate() {
        let x = c.fit.x[i];
        let at = if x <= f.lower {
            "lower"
        } else if x >= f.upper {
            "upper"
        } else {
            ""
        };
        out.push_str(&format!(
            "{:<34} {:>9} {:>9} {:>12.6} {:>12.6}  {at}\n",
            f.key, f.lower, f.upper, c.start[i], x
        ));
    }
    out.push('\n');
    out.push_str(&residual_table(&c.before, &c.after));
    out
}

/// The JSON object of a [`Calibration`].
pub fn calibrate_json(spec: &FitSpec, c: &Calibration) -> serde_json::Value {
    let factors: Vec<serde_json::Value> = spec
        .factors
        .iter()
        .enumerate()
        .map(|(i, f)| {
            serde_json::json!({
                "key": f.key, "lower": f.lower, "upper": f.upper, "fd_step": f.fd_step,
                "source": f.source, "start": c.start[i], "fitted": c.fit.x[i],
            })
        })
        .collect();
    serde_json::json!({
        "fit_file": spec.file,
        "status": c.fit.status.as_str(),
        "iterations": c.fit.iterations,
        "evaluations": c.fit.evaluations,
        "cost_before": 0.5 * c.fit.r0.iter().fold(0.0, |s, r| s + r * r),
        "cost_after": c.fit.cost,
        "factors": factors,
        "before": c.before,
        "after": c.after,
        "log": c.fit.log,
        "block": calibrate::block(spec, &c.fit.x),
    })
}

/// The fit definition: `fit` (a file) or the embedded `tables/calibration_fit.toml`.
pub fn load_fit(fit: Option<&Path>, mission: &Mission) -> Result<FitSpec, CalibrateCmdError> {
    Ok(match fit {
        Some(p) => calibrate::load(p, mission)?,
        None => calibrate::parse(
            CALIBRATION_FIT_TOML,
            "<embedded tables/calibration_fit.toml>",
            mission,
        )?,
    })
}

/// `ssto calibrate`: runs the fit; returns the stdout text (the report, or JSON), and writes
/// `DIR/calibration.json` (and with `write`, `DIR/calibration.toml`) when `out` is given.
pub fn run_calibrate(
    mission: &Mission,
    fit: Option<&Path>,
    out: Option<&Path>,
    json: bool,
    write: bool,
) -> Result<String, CalibrateCmdError> {
    let spec = load_fit(fit, mission)?;
    let c = calibrate::calibrate(mission, &spec)?;
    let v = calibrate_json(&spec, &c);
    let block = calibrate::block(&spec, &c.fit.x);
    if let Some(dir) = out {
        let io = |path: PathBuf| move |source| CalibrateCmdError::Io { path, source };
        std::fs::create_dir_all(dir).map_err(io(dir.to_path_buf()))?;
        let p = dir.join("calibration.json");
        let text = serde_json::to_string_pretty(&v)?;
        write_atomic(&p, text.as_bytes()).map_err(io(p.clone()))?;
        if write {
            let p = dir.join("calibration.toml");
            write_atomic(&p, block.as_bytes()).map_err(io(p.clone()))?;
        }
    }
    if json {
        return Ok(format!("{}\n", serde_json::to_string_pretty(&v)?));
    }
    let mut text = calibrate_text(&spec, &c);
    if write {
        match out {
            Some(dir) => text.push_str(&format!(
                "\nwrote {}\n",
                dir.join("calibration.toml").display()
            )),
            None => {
                text.push('\n');
                text.push_str(&block);
            }
        }
    }
    Ok(text)
}
