//! The `ssto` command-line program's library: simulation output ([`output`], re-exported at the
//! crate root), the HTML report ([`report`]), and the `hil`, `optimize`, `report` and `sweep`
//! commands.
#![deny(missing_docs)]

pub mod output;
pub mod report;

pub use output::*;

use std::path::Path;

pub mod hil;
pub use hil::*;

/// The embedded initial design of `ssto optimize` (the reference mission with
/// [`host_sim::optimize::INITIAL_DESIGN`]), or a mission file whose `[design]` is the initial design.
pub fn load_initial(
    mission: &Option<std::path::PathBuf>,
    sets: &[String],
) -> Result<host_sim::config::Mission, String> {
    use host_sim::config::Mission;
    match mission {
        Some(p) => Mission::from_file(p, sets).map_err(|e| e.to_string()),
        None => {
            let mut base = Mission::reference().map_err(|e| e.to_string())?;
            base.design = host_sim::optimize::INITIAL_DESIGN;
            let text = base.to_toml_string();
            Mission::from_toml_str(&text, "<embedded initial design>", sets)
                .map_err(|e| e.to_string())
        }
    }
}

fn design_json(d: &guidance_core::DesignParameters) -> serde_json::Value {
    let space = host_sim::optimize::DESIGN_SPACE;
    let mut o = serde_json::Map::new();
    for (i, p) in space.params.iter().enumerate() {
        o.insert(p.name.to_string(), serde_json::json!(space.value(d, i)));
    }
    serde_json::Value::Object(o)
}

/// The three-column table: optimum, paper, initial design.
pub fn optimize_table(
    opt: &host_sim::evaluate::Summary,
    init: &host_sim::evaluate::Summary,
) -> String {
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
    m: &host_sim::config::Mission,
    out: &Path,
    resume: Option<&Path>,
    report: Option<&Path>,
    max_iterations: u32,
    json: bool,
) -> Result<(), String> {
    use host_sim::optimize::{optimize, OptimizeOptions, Progress};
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
        "status": r.status,
        "status_detail": r.status_detail,
        "initial": r.initial.summary,
        "optimum": r.optimum.summary,
        "design": design_json(&r.design),
        "initial_design": design_json(&r.initial_design),
        "iterations": r.iterations,
        "evaluations": r.evaluations,
        "trace": r.trace,
        "mission_toml": m.to_toml_string(),
    });
    let text = serde_json::to_string_pretty(&result).map_err(|e| e.to_string())?;
    write_atomic(&dir.join("result.json"), text.as_bytes())
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    if let Some(rd) = report {
        write_optimize_report(
            rd,
            &r.optimum,
            &r.initial.summary,
            &r.trace,
            &r.initial_design,
            &r.design,
        )?;
    }
    if json {
        let mut v = result;
        if let Some(o) = v.as_object_mut() {
            o.remove("trace");
            o.remove("mission_toml");
            o.remove("initial_design");
        }
        println!(
            "{}",
            serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?
        );
    } else {
        println!(
            "ssto optimize: {} ({}) after {} iterations, {} evaluations; payload {:.0} kg (initial {:.0} kg, x{:.2})\n",
            r.status,
            r.status_detail,
            r.iterations,
            r.evaluations,
            r.optimum.summary.payload_kg,
            r.initial.summary.payload_kg,
            r.optimum.summary.payload_kg / r.initial.summary.payload_kg
        );
        print!("{}", optimize_table(&r.optimum.summary, &r.initial.summary));
        println!(
            "\n{:<28} {:>14} {:>14}",
            "design parameter", "initial", "optimum"
        );
        let space = host_sim::optimize::DESIGN_SPACE;
        for (i, p) in space.params.iter().enumerate() {
            println!(
                "{:<28} {:>14.6} {:>14.6}",
                format!("{} [{}]", p.name, p.unit),
                space.value(&r.initial_design, i),
                space.value(&r.design, i)
            );
        }
        println!("\nrun directory: {}", dir.display());
    }
    Ok(())
}

fn write_optimize_report(
    dir: &Path,
    optimum: &host_sim::evaluate::Evaluation,
    initial: &host_sim::evaluate::Summary,
    trace: &[(u32, f64)],
    d0: &guidance_core::DesignParameters,
    d1: &guidance_core::DesignParameters,
) -> Result<(), String> {
    let space = host_sim::optimize::DESIGN_SPACE;
    let design: Vec<(String, String, f64, f64)> = space
        .params
        .iter()
        .enumerate()
        .map(|(i, p)| {
            (
                p.name.to_string(),
                p.unit.to_string(),
                space.value(d0, i),
                space.value(d1, i),
            )
        })
        .collect();
    report::write_report(
        dir,
        &report::ReportInput {
            optimum,
            initial,
            history: trace,
            design: &design,
        },
    )
    .map_err(|e| e.to_string())
}

/// `ssto report DIR`: rebuild the report of a finished run from DIR/result.json.
pub fn run_report(dir: &Path, out: Option<&Path>) -> Result<std::path::PathBuf, String> {
    use host_sim::config::Mission;
    let path = dir.join("result.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let toml = v["mission_toml"]
        .as_str()
        .ok_or_else(|| format!("{}: no mission_toml", path.display()))?;
    let m0 = Mission::from_toml_str(toml, &path.display().to_string(), &[])
        .map_err(|e| e.to_string())?;
    let mut m1 = m0;
    let space = host_sim::optimize::DESIGN_SPACE;
    let mut d1 = m0.design_parameters();
    for (i, p) in space.params.iter().enumerate() {
        let val = v["design"][p.name]
            .as_f64()
            .ok_or_else(|| format!("{}: design.{} missing", path.display(), p.name))?;
        d1 = set_param(d1, i, val);
    }
    m1.design = d1;
    let optimum = host_sim::evaluate::evaluate(&m1, true);
    let initial = host_sim::evaluate::evaluate(&m0, false).summary;
    let trace: Vec<(u32, f64)> = serde_json::from_value(v["trace"].clone()).unwrap_or_default();
    let out = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| dir.join("report"));
    write_optimize_report(
        &out,
        &optimum,
        &initial,
        &trace,
        &m0.design_parameters(),
        &d1,
    )?;
    Ok(out.join("index.html"))
}

fn set_param(
    d: guidance_core::DesignParameters,
    i: usize,
    v: f64,
) -> guidance_core::DesignParameters {
    let space = host_sim::optimize::DESIGN_SPACE;
    let mut x = space.scale(&d);
    let p = space.params[i];
    x[i] = (v - p.lower) / (p.upper - p.lower);
    space.unscale(&x, &d)
}

/// `ssto sweep PARAM`: payload and peaks over a parameter's range.
pub fn run_sweep(
    m: &host_sim::config::Mission,
    param: &str,
    from: Option<f64>,
    to: Option<f64>,
    points: usize,
) -> Result<String, String> {
    use host_sim::optimize::{parameter_index, sweep, DESIGN_SPACE};
    let i = parameter_index(param).ok_or_else(|| {
        let names: Vec<&str> = DESIGN_SPACE.params.iter().map(|p| p.name).collect();
        format!(
            "unknown design parameter `{param}`: expected one of {}",
            names.join(", ")
        )
    })?;
    if points == 0 || points > 1000 {
        return Err("--points must be in 1..=1000".into());
    }
    let p = DESIGN_SPACE.params[i];
    let rows = sweep(m, i, from.unwrap_or(p.lower), to.unwrap_or(p.upper), points);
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
