//! Simulation output of the `ssto` command line: atomic file writes, the trajectory CSV, the
//! `simulate --out` files and the `ssto simulate` text report.
//!
//! Output is all or nothing. One file is written atomically ([`write_atomic`]: a temporary file
//! in the same directory, synced, then renamed; the temporary is removed on every error). A set
//! of files ([`write_outputs`], the HTML report) is written into a [`Staging`] directory next to
//! the target and moved into place by [`Staging::commit`]: a new target directory is the staging
//! directory renamed; into an existing one each file is renamed over its target, the replaced
//! files kept aside until every rename succeeded and put back if one fails. Whatever fails, the
//! staging directory is removed (on drop), so a failed run leaves nothing behind. The text report
//! puts the model beside the paper's Table 1 ([`host_sim::paper::table`]).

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
    /// An output path exists and is not a regular file (e.g. a directory named `summary.json`).
    #[error("{}: exists and is not a regular file", path.display())]
    NotAFile {
        /// The path.
        path: PathBuf,
    },
    /// A write failed and a previous output file could not be put back: the previous files are
    /// kept in `backup` (not deleted).
    #[error("{}: a write failed and previous outputs could not be restored; they are kept here", backup.display())]
    RestoreFailed {
        /// The directory holding the previous files.
        backup: PathBuf,
    },
    /// The summary could not be serialized to JSON.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
}

/// Write `bytes` to `path` atomically: a temporary file in the same directory, synced, then a
/// rename; on any error the temporary file is removed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// A staging directory for the files of one output directory (see the module docs): fill
/// [`Staging::path`], then [`Staging::commit`]; dropped uncommitted, it is removed.
#[derive(Debug)]
pub struct Staging {
    /// The target directory.
    target: PathBuf,
    /// The staging directory.
    path: PathBuf,
    /// The target did not exist: the staging directory becomes it.
    fresh: bool,
    /// Committed (nothing to remove).
    done: bool,
}

/// Name of the directory that keeps replaced files during a commit (inside the staging one).
const BACKUP: &str = ".replaced";

impl Staging {
    /// A staging directory for `target`: a sibling `.NAME.tmpPID` if `target` does not exist
    /// yet (its parent is created), else `target/.ssto-staging.tmpPID`.
    pub fn new(target: &Path) -> Result<Self, OutputError> {
        let create = |source| OutputError::CreateDir {
            dir: target.to_path_buf(),
            source,
        };
        let pid = std::process::id();
        let (path, fresh) = match std::fs::metadata(target) {
            Ok(m) if m.is_dir() => (target.join(format!(".ssto-staging.tmp{pid}")), false),
            Ok(_) => {
                return Err(OutputError::NotAFile {
                    path: target.to_path_buf(),
                })
            }
            Err(_) => {
                let parent = match target.parent() {
                    Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
                    _ => PathBuf::from("."),
                };
                std::fs::create_dir_all(&parent).map_err(create)?;
                let name = target
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                (parent.join(format!(".{name}.tmp{pid}")), true)
            }
        };
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir(&path).map_err(create)?;
        Ok(Staging {
            target: target.to_path_buf(),
            path,
            fresh,
            done: false,
        })
    }

    /// The staging directory to write into.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes one file into the staging directory (synced).
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
        let path = self.path.join(name);
        let io = |source| OutputError::Write {
            path: self.target.join(name),
            source,
        };
        let mut f = std::fs::File::create(&path).map_err(io)?;
        f.write_all(bytes).map_err(io)?;
        f.sync_all().map_err(io)
    }

    /// Moves the staged files into the target directory, all or nothing.
    pub fn commit(mut self) -> Result<(), OutputError> {
        if self.fresh {
            std::fs::rename(&self.path, &self.target).map_err(|source| OutputError::Write {
                path: self.target.clone(),
                source,
            })?;
            self.done = true;
            return Ok(());
        }
        let read = |source| OutputError::Write {
            path: self.path.clone(),
            source,
        };
        let mut names = Vec::new();
        for entry in std::fs::read_dir(&self.path).map_err(read)? {
            let name = entry.map_err(read)?.file_name();
            if name != BACKUP {
                names.push(name);
            }
        }
        names.sort();
        // Refuse before moving anything if a target is a directory or another non-file.
        for name in &names {
            let target = self.target.join(name);
            if let Ok(m) = std::fs::symlink_metadata(&target) {
                if !m.is_file() {
                    return Err(OutputError::NotAFile { path: target });
                }
            }
        }
        let backup = self.path.join(BACKUP);
        std::fs::create_dir(&backup).map_err(read)?;
        let mut moved: Vec<(PathBuf, Option<PathBuf>)> = Vec::new();
        let mut result = Ok(());
        // A previous file that could not be put back stays in the staging directory's backup,
        // which is then kept (not deleted) and named in the error.
        let mut restore_failed = false;
        for name in &names {
            let target = self.target.join(name);
            let kept = backup.join(name);
            let had_old = target.exists();
            if had_old {
                if let Err(source) = std::fs::rename(&target, &kept) {
                    result = Err(OutputError::Write {
                        path: target,
                        source,
                    });
                    break;
                }
            }
            if let Err(source) = std::fs::rename(self.path.join(name), &target) {
                if had_old && std::fs::rename(&kept, &target).is_err() {
                    restore_failed = true;
                }
                result = Err(OutputError::Write {
                    path: target,
                    source,
                });
                break;
            }
            moved.push((target, had_old.then_some(kept)));
        }
        if result.is_err() {
            for (target, kept) in moved.into_iter().rev() {
                match kept {
                    Some(k) => {
                        if std::fs::rename(&k, &target).is_err() {
                            restore_failed = true;
                        }
                    }
                    None => {
                        let _ = std::fs::remove_file(&target);
                    }
                }
            }
        }
        if restore_failed {
            self.done = true;
            return Err(OutputError::RestoreFailed { backup });
        }
        result
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.path);
        }
    }
}

/// The trajectory CSV text.
pub fn trajectory_csv(ev: &Evaluation) -> String {
    samples_csv(&ev.samples)
}

/// The trajectory CSV text of `samples` (the columns of `trajectory.csv`).
pub fn samples_csv(samples: &[host_sim::mission::flight::Sample]) -> String {
    let mut s = String::from(
        "t_s,phase,h_m,v_m_s,mach,q_pa,gamma_deg,alpha_deg,phi,thrust_turboramjet_n,thrust_ramscramjet_n,thrust_rocket_n,mass_kg,load_factor\n",
    );
    for x in samples {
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

/// Write `trajectory.csv` and `summary.json` into `dir` (created if needed), both or neither
/// (through a [`Staging`] directory).
pub fn write_outputs(dir: &Path, ev: &Evaluation) -> Result<(), OutputError> {
    let json = serde_json::to_string_pretty(&ev.summary)?;
    // Refuse a target that is not a file before writing megabytes of trajectory.
    for name in ["trajectory.csv", "summary.json"] {
        let path = dir.join(name);
        if std::fs::symlink_metadata(&path).is_ok_and(|m| !m.is_file()) {
            return Err(OutputError::NotAFile { path });
        }
    }
    let staging = Staging::new(dir)?;
    staging.write("trajectory.csv", trajectory_csv(ev).as_bytes())?;
    staging.write("summary.json", json.as_bytes())?;
    staging.commit()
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
        "ram/scramjet at full throttle in cruise: {} (paper: about {:.0} s, Fig. 8's third thrust maximum)\n",
        t(s.scramjet_saturation_time_s),
        host_sim::paper::SCRAMJET_SATURATION_TIME_S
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
