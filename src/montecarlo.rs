//! `ssto montecarlo`: dispersion campaigns, shards, merges and re-flown samples (issue 13;
//! docs/montecarlo.md, docs/cluster.md).
//!
//! A run directory holds `campaign.json` (seed, sample count, shard, the resolved mission and
//! dispersions text, the nominal design, informational wall time and threads),
//! `samples.jsonl` (one line per sample, index order) and `statistics.json`
//! ([`host_sim::montecarlo::stats`]). All three are written together or not at all
//! ([`crate::Staging`]). `merge` reads run directories of one campaign (same seed, sample
//! count, mission and dispersions) and writes the same three files for the union.

use crate::{OutputError, Staging};
use host_sim::mission::config::{Mission, MissionError};
use host_sim::montecarlo::dispersions::{DispersionError, Dispersions, DEFAULT_DISPERSIONS_TOML};
use host_sim::montecarlo::stats::{sort_lines, statistics, Statistics, StatsError};
use host_sim::montecarlo::{shard_indices, Campaign, CampaignError};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Why a Monte Carlo command failed.
#[derive(Debug, thiserror::Error)]
pub enum MonteCarloCmdError {
    /// Mission file or `--set`.
    #[error(transparent)]
    Mission(#[from] MissionError),
    /// Dispersions file.
    #[error(transparent)]
    Dispersions(#[from] DispersionError),
    /// `--shard` is not `K/N` with `K < N`.
    #[error("--shard {value}: expected K/N with 0 <= K < N (e.g. 0/4)")]
    Shard {
        /// The argument.
        value: String,
    },
    /// `--sample` outside `--samples`.
    #[error("--sample {index}: expected an index below --samples {samples}")]
    SampleIndex {
        /// The index.
        index: u64,
        /// The sample count.
        samples: u64,
    },
    /// `--threads` could not build a pool.
    #[error("--threads {threads}: {message}")]
    Threads {
        /// The argument.
        threads: usize,
        /// Why.
        message: String,
    },
    /// The campaign could not be prepared.
    #[error(transparent)]
    Campaign(#[from] CampaignError),
    /// A file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A JSON file is malformed or misses a key.
    #[error("{}: {message}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// What was wrong.
        message: String,
    },
    /// Run directories of different campaigns.
    #[error("{}: not the same campaign as {}: {what} differs", dir.display(), first.display())]
    Mismatch {
        /// The directory.
        dir: PathBuf,
        /// The first directory.
        first: PathBuf,
        /// What differs.
        what: &'static str,
    },
    /// Sample lines.
    #[error(transparent)]
    Stats(#[from] StatsError),
    /// Output.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// The options of one `ssto montecarlo` run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Total sample count of the campaign.
    pub samples: u64,
    /// Seed.
    pub seed: u64,
    /// `(k, n)` of `--shard`.
    pub shard: Option<(u64, u64)>,
    /// Re-fly this one sample with its trajectory.
    pub sample: Option<u64>,
    /// Output directory.
    pub out: PathBuf,
    /// Worker threads (None: rayon's default).
    pub threads: Option<usize>,
    /// Print JSON.
    pub json: bool,
}

/// `K/N` → `(K, N)`.
pub fn parse_shard(s: &str) -> Result<(u64, u64), MonteCarloCmdError> {
    let bad = || MonteCarloCmdError::Shard {
        value: s.to_string(),
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: u64 = k.trim().parse().map_err(|_| bad())?;
    let n: u64 = n.trim().parse().map_err(|_| bad())?;
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok((k, n))
}

/// The dispersions: a file, or the embedded defaults; with their text.
pub fn load_dispersions(path: Option<&Path>) -> Result<(Dispersions, String), MonteCarloCmdError> {
    match path {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| DispersionError::Io {
                file: p.display().to_string(),
                message: e.to_string(),
            })?;
            Ok((
                Dispersions::from_toml_str(&text, &p.display().to_string())?,
                text,
            ))
        }
        None => Ok((
            Dispersions::embedded()?,
            DEFAULT_DISPERSIONS_TOML.to_string(),
        )),
    }
}

fn with_threads<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> Result<T, MonteCarloCmdError> {
    match threads {
        None => Ok(f()),
        Some(t) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(|e| MonteCarloCmdError::Threads {
                    threads: t,
                    message: e.to_string(),
                })?;
            Ok(pool.install(f))
        }
    }
}

/// Progress: a bar on a terminal, a line per 5 % otherwise (stderr).
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    done: AtomicU64,
    total: u64,
}

impl Progress {
    fn new(total: u64, quiet: bool) -> Self {
        use std::io::IsTerminal;
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::new(total);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "montecarlo {bar:40} {pos}/{len} samples, {elapsed} (eta {eta})",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        });
        Self {
            bar,
            done: AtomicU64::new(0),
            total,
        }
    }

    fn tick(&self, quiet: bool) {
        let d = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        match &self.bar {
            Some(b) => b.inc(1),
            None if !quiet => {
                let step = (self.total / 20).max(1);
                if d % step == 0 || d == self.total {
                    eprintln!("montecarlo: {d}/{} samples", self.total);
                }
            }
            None => {}
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// The text summary of statistics.
pub fn statistics_text(s: &Statistics) -> String {
    let f = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3}"));
    let mut t = format!(
        "samples {}, successes {}, success rate {:.2} %\n",
        s.samples,
        s.successes,
        100.0 * s.success_rate
    );
    if !s.failure_classes.is_empty() {
        t.push_str("failure classes:");
        for (k, v) in &s.failure_classes {
            t.push_str(&format!(" {k} {v};"));
        }
        t.push('\n');
    }
    for (name, p) in [
        ("propellant margin [kg]", &s.propellant_margin_kg),
        ("LH2 margin [kg]", &s.lh2_margin_kg),
        ("LOX margin [kg]", &s.lox_margin_kg),
        ("min margin / its reserve [-]", &s.margin_over_reserve),
        ("apogee error [km]", &s.apogee_error_km),
        ("correction dv [m/s]", &s.correction_dv_m_s),
    ] {
        t.push_str(&format!(
            "{name:<30} n {:>5}  min {:>10}  P1 {:>10}  P50 {:>10}  P99 {:>10}  max {:>10}\n",
            p.count,
            f(p.min),
            f(p.p1),
            f(p.p50),
            f(p.p99),
            f(p.max)
        ));
    }
    t.push_str("worst samples (lowest margin):");
    for w in &s.worst {
        t.push_str(&format!(
            " #{} {}{};",
            w.index,
            f(w.propellant_margin_kg),
            w.failure_class
                .as_ref()
                .map(|c| format!(" ({c})"))
                .unwrap_or_default()
        ));
    }
    t.push('\n');
    t.push_str(&format!(
        "samples digest {}, statistics digest {}\n",
        s.samples_digest, s.digest
    ));
    t
}

fn write_dir(
    out: &Path,
    campaign: &serde_json::Value,
    lines: &[(u64, String)],
    stats: &Statistics,
) -> Result<(), MonteCarloCmdError> {
    let mut jsonl = String::new();
    for (_, l) in lines {
        jsonl.push_str(l);
        jsonl.push('\n');
    }
    let staging = Staging::new(out)?;
    staging.write(
        "campaign.json",
        serde_json::to_string_pretty(campaign)
            .map_err(OutputError::from)?
            .as_bytes(),
    )?;
    staging.write("samples.jsonl", jsonl.as_bytes())?;
    staging.write(
        "statistics.json",
        serde_json::to_string_pretty(stats)
            .map_err(OutputError::from)?
            .as_bytes(),
    )?;
    staging.commit()?;
    Ok(())
}

/// `ssto montecarlo`: run a campaign (or a shard of it, or re-fly one sample); returns the text
/// to print on stdout.
pub fn run_montecarlo(
    mission: &Mission,
    dispersions_path: Option<&Path>,
    opts: &RunOptions,
) -> Result<String, MonteCarloCmdError> {
    let (disp, disp_text) = load_dispersions(dispersions_path)?;
    if let Some(i) = opts.sample {
        if i >= opts.samples {
            return Err(MonteCarloCmdError::SampleIndex {
                index: i,
                samples: opts.samples,
            });
        }
    }
    let mission_toml = mission.to_toml_string()?;
    let t0 = std::time::Instant::now();
    let campaign = with_threads(opts.threads, || Campaign::new(mission, &disp, opts.seed))??;
    if let Some(i) = opts.sample {
        let flown = campaign.fly(i, true);
        let line = serde_json::to_string(&flown.outcome).map_err(OutputError::from)?;
        let staging = Staging::new(&opts.out)?;
        staging.write("sample.json", format!("{line}\n").as_bytes())?;
        staging.write(
            "trajectory.csv",
            crate::samples_csv(&flown.samples).as_bytes(),
        )?;
        staging.commit()?;
        return Ok(format!("{line}\n"));
    }
    let indices = match opts.shard {
        Some((k, n)) => shard_indices(opts.samples, k, n),
        None => (0..opts.samples).collect(),
    };
    let progress = Progress::new(indices.len() as u64, false);
    let lines = with_threads(opts.threads, || {
        campaign.run(&indices, &|| progress.tick(false))
    })?;
    progress.finish();
    let lines: Vec<(u64, String)> = indices.into_iter().zip(lines).collect();
    let stats = statistics(&lines)?;
    let wall = t0.elapsed().as_secs_f64();
    let meta = serde_json::json!({
        "version": env!("CARGO_PKG_VERSION"),
        "seed": opts.seed,
        "samples": opts.samples,
        "shard": opts.shard.map(|(k, n)| [k, n]),
        "mission_toml": mission_toml,
        "dispersions_toml": disp_text,
        "nominal": campaign.nominal(),
        "informational": {
            "wall_time_s": wall,
            "threads": rayon_threads(opts.threads),
        },
    });
    write_dir(&opts.out, &meta, &lines, &stats)?;
    eprintln!(
        "ssto montecarlo: {} samples in {wall:.1} s on {} threads -> {}",
        lines.len(),
        rayon_threads(opts.threads),
        opts.out.display()
    );
    if opts.json {
        Ok(serde_json::to_string_pretty(&stats).map_err(OutputError::from)? + "\n")
    } else {
        let n = campaign.nominal();
        let policy = match (&disp.policy, n.pu_reference) {
            (Some(p), Some((f_c, s))) => format!(
                "; policy: reserves LH2 {:.1} %, LOX {:.1} %, PU gains {}/{} (F_C {f_c:.5}, s {s:.5}/Mach)",
                100.0 * p.lh2_reserve_fraction,
                100.0 * p.lox_reserve_fraction,
                p.pu_gain_late,
                p.pu_gain_early,
            ),
            (Some(p), None) => format!(
                "; policy: reserves LH2 {:.1} %, LOX {:.1} %, PU off (the nominal flight does not cruise through M_pull)",
                100.0 * p.lh2_reserve_fraction,
                100.0 * p.lox_reserve_fraction,
            ),
            (None, _) => String::new(),
        };
        Ok(format!(
            "nominal design: payload {:.0} kg, scale {:.4}{policy}\n{}",
            n.payload_kg,
            n.vehicle_scale,
            statistics_text(&stats)
        ))
    }
}

fn rayon_threads(t: Option<usize>) -> usize {
    t.unwrap_or_else(rayon::current_num_threads)
}

/// A run directory read back.
pub struct RunDir {
    /// `campaign.json`.
    pub campaign: serde_json::Value,
    /// Sample lines with their source and line number.
    pub lines: Vec<(String, String, usize)>,
}

/// Read `campaign.json` and `samples.jsonl` of a run directory.
pub fn read_run_dir(dir: &Path) -> Result<RunDir, MonteCarloCmdError> {
    let read = |name: &str| {
        let path = dir.join(name);
        std::fs::read_to_string(&path).map_err(|source| MonteCarloCmdError::Io { path, source })
    };
    let cpath = dir.join("campaign.json");
    let campaign: serde_json::Value =
        serde_json::from_str(&read("campaign.json")?).map_err(|e| MonteCarloCmdError::Json {
            path: cpath,
            message: e.to_string(),
        })?;
    let src = dir.join("samples.jsonl").display().to_string();
    let lines = read("samples.jsonl")?
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(n, l)| (src.clone(), l.to_string(), n + 1))
        .collect();
    Ok(RunDir { campaign, lines })
}

/// `ssto montecarlo merge DIR...`: merge the shards into `out`; returns the text to print.
pub fn run_merge(dirs: &[PathBuf], out: &Path, json: bool) -> Result<String, MonteCarloCmdError> {
    let mut first: Option<(PathBuf, serde_json::Value)> = None;
    let mut all = Vec::new();
    for d in dirs {
        let r = read_run_dir(d)?;
        if let Some((fdir, fc)) = &first {
            for (key, what) in [
                ("seed", "the seed"),
                ("samples", "the sample count"),
                ("mission_toml", "the mission"),
                ("dispersions_toml", "the dispersions"),
                ("version", "the program version"),
            ] {
                if fc[key] != r.campaign[key] {
                    return Err(MonteCarloCmdError::Mismatch {
                        dir: d.clone(),
                        first: fdir.clone(),
                        what,
                    });
                }
            }
        } else {
            first = Some((d.clone(), r.campaign.clone()));
        }
        all.extend(r.lines);
    }
    let Some((_, mut meta)) = first else {
        return Err(MonteCarloCmdError::Json {
            path: out.to_path_buf(),
            message: "no run directory given".into(),
        });
    };
    let lines = sort_lines(all)?;
    let stats = statistics(&lines)?;
    let expected = meta["samples"].as_u64().unwrap_or(0);
    if (lines.len() as u64) < expected {
        eprintln!(
            "ssto montecarlo merge: {} of {expected} samples present",
            lines.len()
        );
    }
    meta["shard"] = serde_json::Value::Null;
    meta["merged_from"] = serde_json::json!(dirs
        .iter()
        .map(|d| d.display().to_string())
        .collect::<Vec<_>>());
    write_dir(out, &meta, &lines, &stats)?;
    if json {
        Ok(serde_json::to_string_pretty(&stats).map_err(OutputError::from)? + "\n")
    } else {
        Ok(statistics_text(&stats))
    }
}

/// `ssto report DIR` on a Monte Carlo run directory: re-flies the first
/// [`crate::report::montecarlo::FAN_SAMPLES`] samples with their trajectories for the fans and
/// writes the HTML report (default `DIR/report`); returns the report directory.
pub fn run_montecarlo_report(
    dir: &Path,
    out: Option<&Path>,
) -> Result<PathBuf, MonteCarloCmdError> {
    let r = read_run_dir(dir)?;
    let cpath = dir.join("campaign.json");
    let text = |key: &str| {
        r.campaign[key]
            .as_str()
            .map(str::to_string)
            .ok_or_else(|| MonteCarloCmdError::Json {
                path: cpath.clone(),
                message: format!("missing key `{key}`"),
            })
    };
    let mission =
        Mission::from_toml_str(&text("mission_toml")?, &cpath.display().to_string(), &[])?;
    let disp =
        Dispersions::from_toml_str(&text("dispersions_toml")?, &cpath.display().to_string())?;
    let seed = r.campaign["seed"].as_u64().unwrap_or(1);
    let lines = sort_lines(r.lines)?;
    let stats = statistics(&lines)?;
    let campaign = Campaign::new(&mission, &disp, seed)?;
    let outcomes: Vec<serde_json::Value> = lines
        .iter()
        .filter_map(|(_, l)| serde_json::from_str(l).ok())
        .collect();
    let fan_indices: Vec<u64> = lines
        .iter()
        .map(|x| x.0)
        .take(crate::report::montecarlo::FAN_SAMPLES)
        .collect();
    use rayon::prelude::*;
    let fans: Vec<Vec<host_sim::mission::flight::Sample>> = fan_indices
        .par_iter()
        .map(|&i| campaign.fly(i, true).samples)
        .collect();
    let out = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| dir.join("report"));
    let staging = Staging::new(&out)?;
    crate::report::montecarlo::write_report(
        staging.path(),
        &crate::report::montecarlo::McInput {
            stats: &stats,
            outcomes: &outcomes,
            fans: &fans,
            seed,
            limits: &mission.limits,
        },
    )
    .map_err(|e| MonteCarloCmdError::Json {
        path: out.clone(),
        message: e.to_string(),
    })?;
    staging.commit()?;
    Ok(out)
}
