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

/// Parse the `ssto hil` options.
pub fn hil_options(
    transport: &str,
    injections: &[String],
    seed: u64,
    timeout_ms: u64,
    budget_us: u64,
) -> Result<host_sim::hil::HilOptions, String> {
    let injections = injections
        .iter()
        .map(|s| s.parse::<host_sim::hil::Injection>())
        .collect::<Result<Vec<_>, _>>()?;
    if timeout_ms == 0 {
        return Err("--timeout-ms must be at least 1".into());
    }
    Ok(host_sim::hil::HilOptions {
        transport: transport.parse()?,
        injections,
        seed,
        attempt_timeout: std::time::Duration::from_millis(timeout_ms),
        budget_us,
        ..host_sim::hil::HilOptions::default()
    })
}

/// What `ssto hil` prints.
pub struct HilReport {
    /// The text report.
    pub text: String,
    /// The JSON object (summary + `hil`).
    pub json: String,
}

/// Size and fly the mission in process, then fly the final flight against a guidance node over
/// the link and compare the digests.
pub fn run_hil(
    m: &host_sim::config::Mission,
    mission_file: Option<&Path>,
    sets: &[String],
    options: host_sim::hil::HilOptions,
    node_exit_after: Option<u64>,
) -> Result<HilReport, String> {
    use host_sim::evaluate::{evaluate, evaluate_flight};
    use host_sim::hil::RemoteGuidance;
    let local = evaluate(m, false).summary;
    let exe =
        std::env::current_exe().map_err(|e| format!("cannot find the ssto executable: {e}"))?;
    let mut args: Vec<String> = Vec::new();
    if let Some(f) = mission_file {
        args.push("--mission".into());
        args.push(f.display().to_string());
    }
    for s in sets {
        args.push("--set".into());
        args.push(s.clone());
    }
    args.push("--scale-bits".into());
    args.push(format!("{:016x}", local.vehicle_scale.to_bits()));
    args.push("--budget-us".into());
    args.push(options.budget_us.to_string());
    if let Some(n) = node_exit_after {
        args.push("--exit-after".into());
        args.push(n.to_string());
    }
    let transport = options.transport;
    let mut remote = RemoteGuidance::start(&exe, &args, options)?;
    let ev = evaluate_flight(
        m,
        local.vehicle_scale,
        (local.sizing_iterations, local.sizing_converged),
        &mut remote,
        false,
    );
    if let Some(e) = ev.link_error {
        remote.kill();
        return Err(e);
    }
    let (link, kernel, rtt) = remote.finish()?;
    let matches = ev.summary.trajectory_digest == local.trajectory_digest
        && ev.summary.guidance_steps == local.guidance_steps;
    let mut v = serde_json::to_value(&ev.summary).map_err(|e| e.to_string())?;
    if let Some(o) = v.as_object_mut() {
        o.insert(
            "hil".into(),
            serde_json::json!({
                "transport": transport,
                "in_process_digest": local.trajectory_digest,
                "digest_matches_in_process": matches,
                "link": link,
                "kernel_step_timing_ns": kernel,
                "round_trip_timing_ns": rtt,
            }),
        );
    }
    let json = serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?;
    let mut text = String::new();
    text.push_str(&format!(
        "ssto hil over {}: status {}, {} guidance steps\n",
        transport.name(),
        ev.summary.status,
        ev.summary.guidance_steps
    ));
    text.push_str(&format!(
        "digest {} (in-process {}): {}\n\n",
        ev.summary.trajectory_digest,
        local.trajectory_digest,
        if matches { "identical" } else { "DIFFERENT" }
    ));
    text.push_str(&format!(
        "{:<22} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}\n",
        "per-step timing", "count", "min us", "median us", "p99 us", "max us", "overruns"
    ));
    for (name, t) in [("kernel step (node)", kernel), ("round trip (plant)", rtt)] {
        text.push_str(&format!(
            "{:<22} {:>10} {:>10.3} {:>10.3} {:>10.3} {:>10.3} {:>10}\n",
            name,
            t.count,
            t.min_ns as f64 / 1e3,
            t.median_ns as f64 / 1e3,
            t.p99_ns as f64 / 1e3,
            t.max_ns as f64 / 1e3,
            t.overruns
        ));
    }
    text.push_str(&format!(
        "budget {} us per step\n\n",
        kernel.budget_ns / 1000
    ));
    text.push_str(&format!(
        "link: sent {} received {} retransmissions {} timeouts {}\n\
         injected: drop {} corrupt {} duplicate {} reorder {} late {}\n\
         detected: plant bad replies {} stale replies {} late replies {}; node corrupt frames {} stale frames {}\n",
        link.frames_sent, link.frames_received, link.retransmissions, link.timeouts,
        link.injected_drop, link.injected_corrupt, link.injected_duplicate, link.injected_reorder, link.injected_late,
        link.bad_replies, link.stale_replies, link.late_replies, link.node_corrupt_frames, link.node_stale_frames
    ));
    Ok(HilReport { text, json })
}

pub mod optimize;
pub use optimize::*;
