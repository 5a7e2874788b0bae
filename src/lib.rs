//! Output helpers of the `ssto` command-line program (atomic writes, text reports, the HTML report).

pub mod report;

use host_sim::evaluate::Evaluation;
use std::io::Write;
use std::path::Path;

/// Write `bytes` to `path` atomically: a temporary file in the same directory, then a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// The trajectory CSV text.
pub fn trajectory_csv(ev: &Evaluation) -> String {
    let mut s = String::from(
        "t_s,phase,h_m,v_m_s,mach,q_pa,gamma_deg,alpha_deg,phi,thrust_turboramjet_n,thrust_ramscramjet_n,thrust_rocket_n,mass_kg,load_factor\n",
    );
    for x in &ev.samples {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            x.t_s,
            x.phase,
            x.h_m,
            x.v_m_s,
            x.mach,
            x.q_pa,
            x.gamma_deg,
            x.alpha_deg,
            x.phi,
            x.thrust_turboramjet_n,
            x.thrust_ramscramjet_n,
            x.thrust_rocket_n,
            x.mass_kg,
            x.load_factor
        ));
    }
    s
}

/// Write `trajectory.csv` and `summary.json` into `dir` (created if needed), each atomically.
pub fn write_outputs(dir: &Path, ev: &Evaluation) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    let json = serde_json::to_string_pretty(&ev.summary).map_err(|e| e.to_string())?;
    write_atomic(&dir.join("trajectory.csv"), trajectory_csv(ev).as_bytes())
        .map_err(|e| format!("{}: {e}", dir.join("trajectory.csv").display()))?;
    write_atomic(&dir.join("summary.json"), json.as_bytes())
        .map_err(|e| format!("{}: {e}", dir.join("summary.json").display()))?;
    Ok(())
}

/// The `ssto simulate` text report: status, side-by-side table, shape facts.
pub fn simulate_report(ev: &Evaluation) -> String {
    let s = &ev.summary;
    let mut out = String::new();
    out.push_str(&format!(
        "status: {}{}\n",
        s.status,
        s.failure
            .map(|f| format!(
                " — {} at t = {:.1} s in {}",
                f.reason.describe(),
                f.time_s,
                f.phase
            ))
            .unwrap_or_default()
    ));
    out.push_str(&format!(
        "vehicle scale s = {:.4} ({} sizing iterations{}), guidance steps {}, digest {}\n\n",
        s.vehicle_scale,
        s.sizing_iterations,
        if s.sizing_converged {
            ""
        } else {
            ", NOT converged"
        },
        s.guidance_steps,
        s.trajectory_digest
    ));
    out.push_str(&host_sim::paper::table(s));
    let b = &s.dry_mass_breakdown_kg;
    out.push_str(&format!(
        "\ndry mass: structure {:.0} kg, TPS {:.0} kg, tanks {:.0} kg, engines {:.0} kg, subsystems {:.0} kg\n",
        b.structure, b.tps, b.tanks, b.engines, b.subsystems
    ));
    let p = &s.propellant_by_phase_kg;
    out.push_str(&format!(
        "propellant by phase: ascent {:.0}, cruise {:.0}, pull-up {:.0}, constant pitch {:.0}, circularization {:.0} kg\n",
        p.initial_ascent, p.cruise, p.pull_up, p.constant_pitch, p.circularization
    ));
    let t = |x: Option<f64>| x.map(|v| format!("{v:.1} s")).unwrap_or_else(|| "-".into());
    out.push_str(&format!(
        "events: engine switch {} (M {:.2}), pull-up {}, rocket ignition {}, air-breathing shutdown {}, overlap {:.1} s\n",
        t(s.engine_switch_time_s),
        s.engine_switch_mach.unwrap_or(f64::NAN),
        t(s.pull_up_start_time_s),
        t(s.rocket_ignition_time_s),
        t(s.airbreathing_shutdown_time_s),
        s.scramjet_rocket_overlap_s
    ));
    out.push_str(&format!(
        "peaks: q {:.0} Pa, load factor {:.2}, alpha {:.2} deg; circularization dv {:.1} m/s, perigee {:.1} km\n",
        s.max_dynamic_pressure_pa,
        s.max_load_factor,
        s.max_alpha_deg,
        s.circularization_dv_m_s,
        s.perigee_altitude_m / 1000.0
    ));
    out
}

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
