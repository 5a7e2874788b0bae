//! Simulation output of the `ssto` command line: atomic file writes, the trajectory CSV, the
//! `simulate --out` files and the `ssto simulate` text report.
//!
//! Files are written atomically ([`write_atomic`]: a temporary file in the same directory, synced,
//! then renamed), so a failed run never leaves a half-written file behind. The text report puts
//! the model beside the paper's Table 1 ([`host_sim::paper::table`]).

use host_sim::mission::evaluate::Evaluation;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why [`write_outputs`] failed: which file or directory, and the underlying error.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The output directory could not be created.
    #[error("{}: cannot create: {source}", dir.display())]
    CreateDir {
        /// The directory.
        dir: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// An output file could not be written (atomically, see [`write_atomic`]).
    #[error("{}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The summary could not be serialized to JSON.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
}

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
pub fn write_outputs(dir: &Path, ev: &Evaluation) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputError::CreateDir {
        dir: dir.to_path_buf(),
        source,
    })?;
    let json = serde_json::to_string_pretty(&ev.summary)?;
    let write = |name: &str, bytes: &[u8]| {
        let path = dir.join(name);
        write_atomic(&path, bytes).map_err(|source| OutputError::Write { path, source })
    };
    write("trajectory.csv", trajectory_csv(ev).as_bytes())?;
    write("summary.json", json.as_bytes())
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
    let or_nan = |x: Option<f64>| x.unwrap_or(f64::NAN);
    out.push_str(&format!(
        "burnout: {:.0} m, q {:.0} Pa; atmospheric coast {:.1} s, drag loss {:.2} m/s; apogee reached {:.3} km (onboard prediction {:.3} km)\n",
        or_nan(s.burnout_altitude_m),
        or_nan(s.burnout_dynamic_pressure_pa),
        s.atmospheric_coast_time_s,
        s.coast_drag_loss_m_s,
        s.apogee_reached_km,
        or_nan(s.predicted_apogee_km)
    ));
    out
}
