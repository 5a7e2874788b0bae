//! `ssto optimize`, `ssto report` and `ssto sweep`: the command-line side of the design
//! optimizer ([`host_sim::design`]) — the initial design, `result.json`, the text tables, the
//! HTML report of a run directory and the sensitivity sweep table.
//!
//! Every design parameter is enumerated from [`DESIGN_PARAMS`] (the JSON `design` objects, the
//! design tables, the report's design table and the sweep's parameter lookup).

use crate::{report, write_atomic, OutputError, Staging};
use guidance_core::DesignParameters;
use host_sim::design::optimize::{optimize, OptimizeError, OptimizeOptions, Progress};
use host_sim::design::param::{self, design_rows, DESIGN_PARAMS};
use host_sim::mission::config::{Mission, MissionError};
use host_sim::mission::evaluate::{Evaluation, Summary};
use std::path::{Path, PathBuf};

/// Why `ssto optimize`, `ssto report` or `ssto sweep` failed (the CLI prints it and exits 2).
#[derive(Debug)]
pub enum DesignCmdError {
    /// The mission file or a `--set` override is invalid.
    Config(MissionError),
    /// The optimization could not run (run directory, history file).
    Optimize(OptimizeError),
    /// A file could not be read or written.
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// JSON could not be parsed or produced.
    Json {
        /// The file (empty for output on stdout).
        path: PathBuf,
        /// The JSON error.
        source: serde_json::Error,
    },
    /// `result.json` lacks a key.
    MissingKey {
        /// The file.
        path: PathBuf,
        /// What is missing (`mission_toml`, `design.q_cruise_pa`, ...).
        key: String,
    },
    /// The HTML report could not be written.
    Report(report::ReportError),
    /// An output directory could not be staged or moved into place.
    Output(OutputError),
    /// `ssto sweep` got a name that is not a design parameter.
    UnknownParameter {
        /// The name given.
        name: String,
    },
    /// `--points` outside 1..=1000.
    Points,
}

impl std::fmt::Display for DesignCmdError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DesignCmdError::Config(e) => write!(f, "{e}"),
            DesignCmdError::Optimize(e) => write!(f, "{e}"),
            DesignCmdError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            DesignCmdError::Json { path, source } if path.as_os_str().is_empty() => {
                write!(f, "{source}")
            }
            DesignCmdError::Json { path, source } => write!(f, "{}: {source}", path.display()),
            DesignCmdError::MissingKey { path, key } if key == "mission_toml" => {
                write!(f, "{}: no mission_toml", path.display())
            }
            DesignCmdError::MissingKey { path, key } => {
                write!(f, "{}: {key} missing", path.display())
            }
            DesignCmdError::Report(e) => write!(f, "{e}"),
            DesignCmdError::Output(e) => write!(f, "{e}"),
            DesignCmdError::UnknownParameter { name } => write!(
                f,
                "unknown design parameter `{name}`: expected one of {}",
                param::names().join(", ")
            ),
            DesignCmdError::Points => write!(f, "--points must be in 1..=1000"),
        }
    }
}

impl std::error::Error for DesignCmdError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            DesignCmdError::Config(e) => Some(e),
            DesignCmdError::Optimize(e) => Some(e),
            DesignCmdError::Io { source, .. } => Some(source),
            DesignCmdError::Json { source, .. } => Some(source),
            DesignCmdError::Report(e) => Some(e),
            DesignCmdError::Output(e) => Some(e),
            _ => None,
        }
    }
}

impl From<MissionError> for DesignCmdError {
    fn from(e: MissionError) -> Self {
        DesignCmdError::Config(e)
    }
}

impl From<OutputError> for DesignCmdError {
    fn from(e: OutputError) -> Self {
        DesignCmdError::Output(e)
    }
}

impl From<OptimizeError> for DesignCmdError {
    fn from(e: OptimizeError) -> Self {
        DesignCmdError::Optimize(e)
    }
}

/// JSON output on stdout failed.
fn json_out(source: serde_json::Error) -> DesignCmdError {
    DesignCmdError::Json {
        path: PathBuf::new(),
        source,
    }
}

/// The embedded initial design of `ssto optimize` (the reference mission with
/// [`host_sim::design::optimize::INITIAL_DESIGN`]), or a mission file whose `[design]` is the
/// initial design.
pub fn load_initial(mission: &Option<PathBuf>, sets: &[String]) -> Result<Mission, MissionError> {
    match mission {
        Some(p) => Mission::from_file(p, sets),
        None => {
            let mut base = Mission::reference()?;
            base.design = host_sim::design::optimize::INITIAL_DESIGN;
            let text = base.to_toml_string()?;
            Mission::from_toml_str(&text, "<embedded initial design>", sets)
        }
    }
}

/// The mission of [`load_initial`] (without `sets`) with its `[design]` replaced by the design
/// named by `from` ([`crate::design_named`]: `table1`, `initial`, a `result.json` or a mission
/// file), then `sets` applied: `ssto optimize --from`.
pub fn load_from(
    mission: &Option<PathBuf>,
    from: &str,
    sets: &[String],
) -> Result<Mission, crate::CalibrateCmdError> {
    let mut base = load_initial(mission, &[])?;
    base.design = crate::design_named("--from", from)?;
    let text = base.to_toml_string()?;
    let origin = format!("<--from {from}>");
    Ok(Mission::from_toml_str(&text, &origin, sets)?)
}

/// The design as a JSON object `{name: value}` (values in each parameter's unit).
fn design_json(d: &DesignParameters) -> serde_json::Value {
    let mut o = serde_json::Map::new();
    for p in &DESIGN_PARAMS {
        o.insert(p.name.to_string(), serde_json::json!(p.value(d)));
    }
    serde_json::Value::Object(o)
}

/// The three-column table: optimum, paper, initial design.
pub fn optimize_table(opt: &Summary, init: &Summary) -> String {
    let ro = host_sim::paper::rows(opt);
    let ri = host_sim::paper::rows(init);
    let mut s = format!(
        "{:<34} {:>14} {:>14} {:>14}\n",
        "quantity", "optimum", "paper", "initial"
    );
    let f = |x: f64| {
        if x.abs() >= 100.0 {
            format!("{x:.0}")
        } else {
            format!("{x:.4}")
        }
    };
    for (o, i) in ro.iter().zip(ri.iter()) {
        s.push_str(&format!(
            "{:<34} {:>14} {:>14} {:>14}\n",
            format!("{} [{}]", o.name, o.unit),
            f(o.model),
            f(o.paper),
            f(i.model)
        ));
    }
    s
}

/// `ssto optimize`: run (or resume) the optimization, print and write the results.
pub fn run_optimize(
    m: &Mission,
    out: &Path,
    resume: Option<&Path>,
    report: Option<&Path>,
    max_iterations: u32,
    json: bool,
) -> Result<(), DesignCmdError> {
    use std::io::IsTerminal;
    let dir = resume.unwrap_or(out).to_path_buf();
    let options = OptimizeOptions {
        max_iterations,
        tolerance: 1e-4,
        dir: Some(dir.clone()),
        resume: resume.is_some(),
    };
    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(u64::from(max_iterations));
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} iterations {msg} [{elapsed}]",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let mut progress = |p: &Progress| {
        let line = format!(
            "iter {:>3}  payload {:>10.1} kg  max violation {:>9.3e}  step {:>9.3e}  evaluations {:>4}  {:>7.1} s",
            p.iteration, p.payload_kg, p.max_violation, p.step, p.evaluations, p.elapsed_s
        );
        if bar.is_hidden() {
            eprintln!("{line}");
        } else {
            bar.println(line);
            bar.set_position(u64::from(p.iteration));
            bar.set_message(format!("payload {:.0} kg", p.payload_kg));
        }
    };
    let r = optimize(m, &options, &mut progress)?;
    bar.finish_and_clear();
    let result = serde_json::json!({
        "status": r.status.as_str(),
        "status_detail": r.status_detail(),
        "initial": r.initial.summary,
        "optimum": r.optimum.summary,
        "design": design_json(&r.design),
        "initial_design": design_json(&r.initial_design),
        "iterations": r.iterations,
        "evaluations": r.evaluations,
        "sizing_flights": r.sizing_flights,
        "probe_flights": r.probe_flights,
        "incumbent_iteration": r.incumbent,
        "trace": r.trace,
        "mission_toml": m.to_toml_string()?,
    });
    let text = serde_json::to_string_pretty(&result).map_err(json_out)?;
    // The report is staged first, so that neither it nor result.json is left half done.
    let staged = match report {
        Some(rd) => Some(stage_optimize_report(
            rd,
            &r.optimum,
            &r.initial.summary,
            &r.trace,
            &r.initial_design,
            &r.design,
            None,
        )?),
        None => None,
    };
    let result_path = dir.join("result.json");
    write_atomic(&result_path, text.as_bytes()).map_err(|source| DesignCmdError::Io {
        path: result_path.clone(),
        source,
    })?;
    if let Some(staging) = staged {
        staging.commit()?;
    }
    if json {
        let mut v = result;
        if let Some(o) = v.as_object_mut() {
            o.remove("trace");
            o.remove("mission_toml");
            o.remove("initial_design");
        }
        println!("{}", serde_json::to_string_pretty(&v).map_err(json_out)?);
    } else {
        println!(
            "ssto optimize: {} ({}) after {} iterations, {} evaluations ({} flights, {} gradient probe flights); payload {:.0} kg (initial {:.0} kg, x{:.2})\n",
            r.status,
            r.status_detail(),
            r.iterations,
            r.evaluations,
            r.sizing_flights,
            r.probe_flights,
            r.optimum.summary.payload_kg,
            r.initial.summary.payload_kg,
            r.optimum.summary.payload_kg / r.initial.summary.payload_kg
        );
        print!("{}", optimize_table(&r.optimum.summary, &r.initial.summary));
        println!(
            "\n{:<28} {:>14} {:>14}",
            "design parameter", "initial", "optimum"
        );
        for row in design_rows(&r.initial_design, &r.design) {
            println!(
                "{:<28} {:>14.6} {:>14.6}",
                format!("{} [{}]", row.name, row.unit),
                row.initial,
                row.optimum
            );
        }
        println!("\nrun directory: {}", dir.display());
    }
    Ok(())
}

/// Writes the HTML report of an optimization into a [`Staging`] directory for `dir` (moved into
/// place by [`Staging::commit`], removed if dropped).
fn stage_optimize_report(
    dir: &Path,
    optimum: &Evaluation,
    initial: &Summary,
    trace: &[(u32, f64)],
    d0: &DesignParameters,
    d1: &DesignParameters,
    pil: Option<&report::PilSection>,
) -> Result<Staging, DesignCmdError> {
    let design = design_rows(d0, d1);
    let staging = Staging::new(dir)?;
    report::write_report(
        staging.path(),
        &report::ReportInput {
            optimum,
            initial,
            history: trace,
            design: &design,
            pil,
        },
    )
    .map_err(DesignCmdError::Report)?;
    Ok(staging)
}

/// The PIL section of `ssto report` from `path`: the JSON of `ssto pil --json`, or a directory
/// holding it as `pil.json`.
///
/// # Errors
///
/// [`DesignCmdError::Io`], [`DesignCmdError::Json`], or [`DesignCmdError::MissingKey`] naming
/// the dotted key that is missing or mistyped.
pub fn load_pil_section(path: &Path) -> Result<report::PilSection, DesignCmdError> {
    let path = if path.is_dir() {
        path.join("pil.json")
    } else {
        path.to_path_buf()
    };
    let text = std::fs::read_to_string(&path).map_err(|source| DesignCmdError::Io {
        path: path.clone(),
        source,
    })?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|source| DesignCmdError::Json {
            path: path.clone(),
            source,
        })?;
    report::PilSection::from_json(&v).map_err(|key| DesignCmdError::MissingKey { path, key })
}

/// `ssto report DIR [--pil PATH]`: rebuild the report of a finished run from DIR/result.json,
/// with the processor-in-the-loop section of `PATH` (see [`load_pil_section`]; default
/// DIR/pil.json when it exists).
pub fn run_report(
    dir: &Path,
    out: Option<&Path>,
    pil: Option<&Path>,
) -> Result<PathBuf, DesignCmdError> {
    let default_pil = dir.join("pil.json");
    let pil = match pil {
        Some(p) => Some(load_pil_section(p)?),
        None if default_pil.is_file() => Some(load_pil_section(&default_pil)?),
        None => None,
    };
    let path = dir.join("result.json");
    let text = std::fs::read_to_string(&path).map_err(|source| DesignCmdError::Io {
        path: path.clone(),
        source,
    })?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|source| DesignCmdError::Json {
            path: path.clone(),
            source,
        })?;
    let toml = v["mission_toml"]
        .as_str()
        .ok_or_else(|| DesignCmdError::MissingKey {
            path: path.clone(),
            key: "mission_toml".into(),
        })?;
    let m0 = Mission::from_toml_str(toml, &path.display().to_string(), &[])?;
    let mut m1 = m0;
    let mut d1 = m0.design_parameters();
    for (i, p) in DESIGN_PARAMS.iter().enumerate() {
        let val = v["design"][p.name]
            .as_f64()
            .ok_or_else(|| DesignCmdError::MissingKey {
                path: path.clone(),
                key: format!("design.{}", p.name),
            })?;
        d1 = set_param(d1, i, val);
    }
    m1.design = d1;
    let optimum = host_sim::mission::evaluate::evaluate(&m1, true);
    let initial = host_sim::mission::evaluate::evaluate(&m0, false).summary;
    let trace: Vec<(u32, f64)> = serde_json::from_value(v["trace"].clone()).unwrap_or_default();
    let out = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| dir.join("report"));
    stage_optimize_report(
        &out,
        &optimum,
        &initial,
        &trace,
        &m0.design_parameters(),
        &d1,
        pil.as_ref(),
    )?
    .commit()?;
    Ok(out.join("index.html"))
}

/// `d` with parameter `i` set to `v`, through the scaled vector (scale, replace entry `i`,
/// unscale — the round trip of the original `ssto report`, kept bit for bit).
fn set_param(d: DesignParameters, i: usize, v: f64) -> DesignParameters {
    let mut x = param::scale(&d);
    if let (Some(xi), Some(p)) = (x.get_mut(i), DESIGN_PARAMS.get(i)) {
        *xi = p.scaled(v);
    }
    param::unscale(&x, &d)
}

/// `ssto sweep PARAM`: payload and peaks over a parameter's range.
pub fn run_sweep(
    m: &Mission,
    param: &str,
    from: Option<f64>,
    to: Option<f64>,
    points: usize,
) -> Result<String, DesignCmdError> {
    let (_, p) = param::by_name(param).ok_or_else(|| DesignCmdError::UnknownParameter {
        name: param.to_string(),
    })?;
    if points == 0 || points > 1000 {
        return Err(DesignCmdError::Points);
    }
    let rows = host_sim::design::sweep::sweep(
        m,
        p,
        from.unwrap_or(p.lower),
        to.unwrap_or(p.upper),
        points,
    );
    let mut s = format!(
        "{:>14} {:>8} {:>12} {:>10} {:>8} {:>8} {:>10}\n",
        format!("{} [{}]", p.name, p.unit),
        "status",
        "payload kg",
        "q_max Pa",
        "n_max",
        "a_max",
        "length m"
    );
    for (v, r) in rows {
        s.push_str(&format!(
            "{:>14.6} {:>8} {:>12.1} {:>10.0} {:>8.3} {:>8.2} {:>10.2}\n",
            v,
            r.status,
            r.payload_kg,
            r.max_dynamic_pressure_pa,
            r.max_load_factor,
            r.max_alpha_deg,
            r.vehicle_length_m
        ));
    }
    Ok(s)
}
