//! `ssto` — design and ascent-guidance prototyping tool for air-breathing SSTO spaceplanes.
//!
//! Exit codes: 0 on success; [`BAD_INPUT`] (2) for a bad mission file, `--set` value or option,
//! and for the failures of `simulate`, `optimize`, `report`, `sweep`, `elasticity` and
//! `calibrate`; [`RUNTIME`] (1) when a
//! `hil` run or the guidance node fails. Errors go to stderr as `error: …` (`guidance node: …`
//! for the node), and nothing is written on stdout.

use clap::{Parser, Subcommand};
use host_sim::mission::config::Mission;
use host_sim::mission::evaluate::evaluate;
use std::fmt::Display;
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit code of a bad input (mission file, `--set`, option value) and of a failed command.
const BAD_INPUT: u8 = 2;
/// Exit code of a failed `hil` run or guidance node.
const RUNTIME: u8 = 1;

/// Errors of the command line itself (inputs it parses before handing over to a command).
#[derive(Debug, thiserror::Error)]
enum CliError {
    /// The mission file or a `--set` override is invalid (the message names file and key).
    #[error(transparent)]
    Mission(#[from] host_sim::mission::config::MissionError),
    /// `--scale-bits` is not the 16 hex digits of an f64.
    #[error("--scale-bits {value}: expected 16 hex digits")]
    ScaleBits {
        /// The argument as given.
        value: String,
    },
    /// `--transport` is not pipe, udp or tcp.
    #[error(transparent)]
    Transport(#[from] host_sim::hil::OptionError),
    /// The summary could not be serialized to JSON.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
}

/// Print `error: {e}` on stderr and return exit code `code`.
fn fail(e: impl Display, code: u8) -> ExitCode {
    fail_as("error", e, code)
}

/// Print `{who}: {e}` on stderr and return exit code `code`.
fn fail_as(who: &str, e: impl Display, code: u8) -> ExitCode {
    eprintln!("{who}: {e}");
    ExitCode::from(code)
}

/// The mission: a mission file, or the embedded reference mission, with the `--set` overrides.
fn load(mission: &Option<PathBuf>, sets: &[String]) -> Result<Mission, CliError> {
    Ok(match mission {
        Some(p) => Mission::from_file(p, sets)?,
        None => Mission::from_toml_str(
            host_sim::mission::config::REFERENCE_MISSION_TOML,
            "<embedded reference mission>",
            sets,
        )?,
    })
}

/// The node's link and vehicle scale from `--transport` and `--scale-bits`.
fn node_link(
    transport: &str,
    scale_bits: &str,
) -> Result<(host_sim::hil::Transport, f64), CliError> {
    let transport = transport.parse::<host_sim::hil::Transport>()?;
    let bits = u64::from_str_radix(scale_bits, 16).map_err(|_| CliError::ScaleBits {
        value: scale_bits.to_string(),
    })?;
    Ok((transport, f64::from_bits(bits)))
}

#[derive(Parser)]
#[command(
    name = "ssto",
    version,
    about = "Air-breathing SSTO design and ascent guidance tool"
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Fly one mission (default: the embedded reference mission, Table 1 design) and compare with the paper.
    Simulate {
        /// Mission TOML file (default: embedded reference mission).
        #[arg(long)]
        mission: Option<PathBuf>,
        /// Override one parameter: KEY=VALUE (e.g. q_cruise_pa=85000 or law.tau_q_s=40). Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Write trajectory.csv and summary.json into this directory.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the summary JSON on stdout and nothing else.
        #[arg(long)]
        json: bool,
        /// Also list the physical figures the calibration implies, each against its credible band.
        #[arg(long)]
        credible: bool,
    },
    /// Processor-in-the-loop: fly the mission against the guidance firmware on an emulated
    /// Cortex-M4F (qemu mps2-an386), in lockstep over its UART.
    Pil {
        /// Mission TOML file (default: embedded reference mission).
        #[arg(long)]
        mission: Option<PathBuf>,
        /// Override one parameter: KEY=VALUE. Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Inject link faults: KIND:RATE with KIND drop|corrupt|duplicate|reorder|late. Repeatable.
        #[arg(long = "inject", value_name = "KIND:RATE")]
        injections: Vec<String>,
        /// Seed of the fault injector.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Reply timeout before a retransmission, ms (emulation is slower than a host node).
        #[arg(long, default_value_t = 250)]
        timeout_ms: u64,
        /// The qemu executable.
        #[arg(long, default_value = "qemu-system-arm")]
        qemu: PathBuf,
        /// Firmware ELF to run (default: build targets/mps2-an386 with `cargo build --release`).
        #[arg(long)]
        elf: Option<PathBuf>,
        /// Print the summary JSON (with a `hil` object) on stdout and nothing else.
        #[arg(long)]
        json: bool,
    },
    /// Fly the mission against a guidance node in a separate process, in lockstep over the wire protocol.
    Hil {
        /// Mission TOML file (default: embedded reference mission).
        #[arg(long)]
        mission: Option<PathBuf>,
        /// Override one parameter: KEY=VALUE. Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Link: pipe (child stdin/stdout), udp or tcp (loopback).
        #[arg(long, default_value = "pipe")]
        transport: String,
        /// Inject link faults: KIND:RATE with KIND drop|corrupt|duplicate|reorder|late. Repeatable.
        #[arg(long = "inject", value_name = "KIND:RATE")]
        injections: Vec<String>,
        /// Seed of the fault injector.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Reply timeout before a retransmission, ms.
        #[arg(long, default_value_t = 25)]
        timeout_ms: u64,
        /// Kernel step budget for the overrun count, µs.
        #[arg(long, default_value_t = 1000)]
        budget_us: u64,
        /// Print the summary JSON (with a `hil` object) on stdout and nothing else.
        #[arg(long)]
        json: bool,
        /// Testing hook: the node exits abruptly after this many steps.
        #[arg(long, hide = true)]
        node_exit_after: Option<u64>,
        /// Testing hook: after this many steps the node sends commands with a NaN angle of attack.
        #[arg(long, hide = true)]
        node_bad_command_after: Option<u64>,
    },
    /// Optimize the nine design parameters for payload (SQP), from the embedded initial design.
    Optimize {
        /// Mission TOML file; its [design] is the initial design (default: the embedded initial design).
        #[arg(long)]
        mission: Option<PathBuf>,
        /// Override one parameter of the initial design or mission: KEY=VALUE. Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Start from another design than the mission's [design]: table1 (the paper's), initial
        /// (the embedded initial design), a result.json of `ssto optimize`, or a mission file (its
        /// [design]); --set still applies on top.
        #[arg(long, value_name = "table1|initial|FILE")]
        from: Option<String>,
        /// Run directory: history.jsonl (appended as it goes) and result.json.
        #[arg(long, default_value = "ssto-optimize")]
        out: PathBuf,
        /// Continue an interrupted run from DIR/history.jsonl (same result bits as uninterrupted).
        #[arg(long, value_name = "DIR")]
        resume: Option<PathBuf>,
        /// Also write an HTML report with SVG figures into this directory.
        #[arg(long, value_name = "DIR")]
        report: Option<PathBuf>,
        /// SQP iteration bound.
        #[arg(long, default_value_t = 40)]
        max_iterations: u32,
        /// Print one JSON object on stdout and nothing else.
        #[arg(long)]
        json: bool,
    },
    /// Write the HTML report of a finished `ssto optimize` or `ssto montecarlo` run directory.
    Report {
        /// The run directory (with result.json, or a Monte Carlo campaign.json).
        dir: PathBuf,
        /// Where to write the report (default: DIR/report).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Add the processor-in-the-loop section: the JSON of `ssto pil --json`, or a directory
        /// with it as pil.json (default: DIR/pil.json if it exists).
        #[arg(long, value_name = "PATH")]
        pil: Option<PathBuf>,
    },
    /// Monte Carlo dispersion campaign: N dispersed flights of the sized nominal design
    /// (docs/montecarlo.md); `merge DIR...` merges shards.
    #[command(args_conflicts_with_subcommands = true)]
    Montecarlo {
        /// `merge DIR...`.
        #[command(subcommand)]
        merge: Option<McSub>,
        /// Mission TOML file (default: embedded reference mission).
        #[arg(long)]
        mission: Option<PathBuf>,
        /// Override one mission parameter: KEY=VALUE. Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Number of samples of the campaign.
        #[arg(long, default_value_t = 200)]
        samples: u64,
        /// Campaign seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Dispersions TOML file (default: the embedded tables/dispersions.toml).
        #[arg(long)]
        dispersions: Option<PathBuf>,
        /// Fly only shard K of N (0-based): the samples i with i mod N = K.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Re-fly sample I alone and write its line and trajectory into --out.
        #[arg(long, value_name = "I")]
        sample: Option<u64>,
        /// Output directory (campaign.json, samples.jsonl, statistics.json).
        #[arg(long, default_value = "ssto-montecarlo")]
        out: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Print the statistics JSON on stdout and nothing else.
        #[arg(long)]
        json: bool,
    },
    /// Sensitivity sweep: payload and peaks over one design parameter's range.
    Sweep {
        /// Design parameter name (a [design] key, e.g. q_cruise_pa).
        param: String,
        /// Mission TOML file (default: embedded reference mission).
        #[arg(long)]
        mission: Option<PathBuf>,
        /// Override: KEY=VALUE. Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Start of the range (default: the optimizer's lower bound).
        #[arg(long)]
        from: Option<f64>,
        /// End of the range (default: the optimizer's upper bound).
        #[arg(long)]
        to: Option<f64>,
        /// Number of points.
        #[arg(long, default_value_t = 11)]
        points: usize,
    },
    /// Central-difference payload elasticities of the nine design parameters (smooth/stationary tests).
    Elasticity {
        /// Mission TOML file (default: embedded reference mission, Table 1 design).
        #[arg(long)]
        mission: Option<PathBuf>,
        /// Override: KEY=VALUE. Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Design: table1, initial, a result.json of `ssto optimize`, or a mission file (default: the mission's [design]).
        #[arg(long, value_name = "table1|initial|FILE")]
        at: Option<String>,
        /// Relative steps, comma-separated.
        #[arg(long, default_value = "1e-5,1e-4,1e-3")]
        steps: String,
        /// Print one JSON object on stdout and nothing else.
        #[arg(long)]
        json: bool,
    },
    /// Fit the calibration factors inside their bands to Table 1 (bounded least squares).
    Calibrate {
        /// Fit definition (default: the embedded tables/calibration_fit.toml).
        #[arg(long)]
        fit: Option<PathBuf>,
        /// Mission TOML file (default: embedded reference mission).
        #[arg(long)]
        mission: Option<PathBuf>,
        /// Override: KEY=VALUE. Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Write calibration.json (and with --write calibration.toml) into this directory.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print one JSON object on stdout and nothing else.
        #[arg(long)]
        json: bool,
        /// Print (or with --out write to DIR/calibration.toml) the fitted mission-file block.
        #[arg(long)]
        write: bool,
    },
    /// Run the guidance kernel as a node behind the wire protocol (started by `ssto hil`).
    Node {
        /// Mission TOML file (default: embedded reference mission).
        #[arg(long)]
        mission: Option<PathBuf>,
        /// Override one parameter: KEY=VALUE. Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// pipe, udp or tcp.
        #[arg(long, default_value = "pipe")]
        transport: String,
        /// Vehicle scale as the 16 hex digits of its f64 bits.
        #[arg(long)]
        scale_bits: String,
        /// Kernel step budget, µs.
        #[arg(long, default_value_t = 1000)]
        budget_us: u64,
        /// Address a socket node binds (default loopback).
        #[arg(long, default_value = "127.0.0.1")]
        bind: std::net::IpAddr,
        /// Read the session nonce the plant will open from stdin (`SESSION <16 hex digits>`);
        /// without it the first valid HELLO opens the session.
        #[arg(long)]
        session_stdin: bool,
        /// Testing hook: exit abruptly after this many steps.
        #[arg(long)]
        exit_after: Option<u64>,
        /// Testing hook: after this many steps send commands with a NaN angle of attack.
        #[arg(long, hide = true)]
        bad_command_after: Option<u64>,
    },
}

/// `ssto montecarlo` subcommands.
#[derive(Subcommand)]
enum McSub {
    /// Merge run directories (shards) of one campaign.
    Merge {
        /// Run directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory of the merged campaign.
        #[arg(long, default_value = "ssto-montecarlo-merged")]
        out: PathBuf,
        /// Print the statistics JSON on stdout and nothing else.
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Cmd::Optimize {
            mission,
            sets,
            from,
            out,
            resume,
            report,
            max_iterations,
            json,
        } => {
            let m = match &from {
                None => ssto::load_initial(&mission, &sets).map_err(ssto::CalibrateCmdError::from),
                Some(at) => ssto::load_from(&mission, at, &sets),
            };
            let m = match m {
                Ok(m) => m,
                Err(e) => return fail(e, BAD_INPUT),
            };
            match ssto::run_optimize(
                &m,
                &out,
                resume.as_deref(),
                report.as_deref(),
                max_iterations,
                json,
            ) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => fail(e, BAD_INPUT),
            }
        }
        Cmd::Montecarlo {
            merge: Some(McSub::Merge { dirs, out, json }),
            ..
        } => match ssto::run_merge(&dirs, &out, json) {
            Ok(text) => {
                print!("{text}");
                ExitCode::SUCCESS
            }
            Err(e) => fail(e, BAD_INPUT),
        },
        Cmd::Montecarlo {
            merge: None,
            mission,
            sets,
            samples,
            seed,
            dispersions,
            shard,
            sample,
            out,
            threads,
            json,
        } => {
            let m = match load(&mission, &sets) {
                Ok(m) => m,
                Err(e) => return fail(e, BAD_INPUT),
            };
            let shard = match shard.as_deref().map(ssto::parse_shard).transpose() {
                Ok(s) => s,
                Err(e) => return fail(e, BAD_INPUT),
            };
            let opts = ssto::RunOptions {
                samples,
                seed,
                shard,
                sample,
                out,
                threads,
                json,
            };
            match ssto::run_montecarlo(&m, dispersions.as_deref(), &opts) {
                Ok(text) => {
                    print!("{text}");
                    ExitCode::SUCCESS
                }
                Err(e) => fail(e, BAD_INPUT),
            }
        }
        Cmd::Report { dir, out, .. } if dir.join("campaign.json").is_file() => {
            match ssto::run_montecarlo_report(&dir, out.as_deref()) {
                Ok(p) => {
                    println!("report written to {}", p.display());
                    ExitCode::SUCCESS
                }
                Err(e) => fail(e, BAD_INPUT),
            }
        }
        Cmd::Report { dir, out, pil } => {
            match ssto::run_report(&dir, out.as_deref(), pil.as_deref()) {
                Ok(p) => {
                    println!("report written to {}", p.display());
                    ExitCode::SUCCESS
                }
                Err(e) => fail(e, BAD_INPUT),
            }
        }
        Cmd::Sweep {
            param,
            mission,
            sets,
            from,
            to,
            points,
        } => {
            let m = match load(&mission, &sets) {
                Ok(m) => m,
                Err(e) => return fail(e, BAD_INPUT),
            };
            match ssto::run_sweep(&m, &param, from, to, points) {
                Ok(text) => {
                    print!("{text}");
                    ExitCode::SUCCESS
                }
                Err(e) => fail(e, BAD_INPUT),
            }
        }
        Cmd::Elasticity {
            mission,
            sets,
            at,
            steps,
            json,
        } => {
            let m = match load(&mission, &sets) {
                Ok(m) => m,
                Err(e) => return fail(e, BAD_INPUT),
            };
            match ssto::run_elasticity(&m, at.as_deref(), &steps, json) {
                Ok(text) => {
                    print!("{text}");
                    ExitCode::SUCCESS
                }
                Err(e) => fail(e, BAD_INPUT),
            }
        }
        Cmd::Calibrate {
            fit,
            mission,
            sets,
            out,
            json,
            write,
        } => {
            let m = match load(&mission, &sets) {
                Ok(m) => m,
                Err(e) => return fail(e, BAD_INPUT),
            };
            let t0 = std::time::Instant::now();
            match ssto::run_calibrate(&m, fit.as_deref(), out.as_deref(), json, write) {
                Ok(text) => {
                    print!("{text}");
                    eprintln!("ssto calibrate: {:.1} s", t0.elapsed().as_secs_f64());
                    ExitCode::SUCCESS
                }
                Err(e) => fail(e, BAD_INPUT),
            }
        }
        Cmd::Pil {
            mission,
            sets,
            injections,
            seed,
            timeout_ms,
            qemu,
            elf,
            json,
        } => {
            let m = match load(&mission, &sets) {
                Ok(m) => m,
                Err(e) => return fail(e, BAD_INPUT),
            };
            let options = match ssto::hil_options("pipe", &injections, seed, timeout_ms, 1000) {
                Ok(o) => o,
                Err(e) => return fail(e, BAD_INPUT),
            };
            if let Err(e) = ssto::check_qemu(&qemu) {
                return fail(e, RUNTIME);
            }
            let elf = match elf.map_or_else(ssto::build_firmware, Ok) {
                Ok(e) => e,
                Err(e) => return fail(e, RUNTIME),
            };
            let t0 = std::time::Instant::now();
            match ssto::run_pil(&m, &qemu, &elf, options) {
                Ok(report) => {
                    if json {
                        println!("{}", report.json);
                    } else {
                        print!("{}", report.text);
                    }
                    eprintln!("ssto pil: {:.1} s", t0.elapsed().as_secs_f64());
                    ExitCode::SUCCESS
                }
                Err(e) => fail(e, RUNTIME),
            }
        }
        Cmd::Hil {
            mission,
            sets,
            transport,
            injections,
            seed,
            timeout_ms,
            budget_us,
            json,
            node_exit_after,
            node_bad_command_after,
        } => {
            let m = match load(&mission, &sets) {
                Ok(m) => m,
                Err(e) => return fail(e, BAD_INPUT),
            };
            let options =
                match ssto::hil_options(&transport, &injections, seed, timeout_ms, budget_us) {
                    Ok(o) => o,
                    Err(e) => return fail(e, BAD_INPUT),
                };
            let hooks = (node_exit_after, node_bad_command_after);
            match ssto::run_hil(&m, mission.as_deref(), &sets, options, hooks) {
                Ok(report) => {
                    if json {
                        println!("{}", report.json);
                    } else {
                        print!("{}", report.text);
                    }
                    ExitCode::SUCCESS
                }
                Err(e) => fail(e, RUNTIME),
            }
        }
        Cmd::Node {
            mission,
            sets,
            transport,
            scale_bits,
            budget_us,
            bind,
            session_stdin,
            exit_after,
            bad_command_after,
        } => {
            let m = match load(&mission, &sets) {
                Ok(m) => m,
                Err(e) => return fail(e, BAD_INPUT),
            };
            let (transport, scale) = match node_link(&transport, &scale_bits) {
                Ok(x) => x,
                Err(e) => return fail(e, BAD_INPUT),
            };
            let session = if session_stdin {
                match host_sim::hil::read_session_line(std::io::stdin().lock()) {
                    Ok(n) => Some(n),
                    Err(e) => return fail_as("guidance node", e, BAD_INPUT),
                }
            } else {
                None
            };
            let opts = host_sim::hil::NodeOptions {
                transport,
                scale,
                budget_us,
                bind,
                session,
                exit_after,
                bad_command_after,
            };
            match host_sim::hil::run_node(&m, &opts) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => fail_as("guidance node", e, RUNTIME),
            }
        }
        Cmd::Simulate {
            mission,
            sets,
            out,
            json,
            credible,
        } => {
            let m = match load(&mission, &sets) {
                Ok(m) => m,
                Err(e) => return fail(e, BAD_INPUT),
            };
            let ev = evaluate(&m, out.is_some());
            if let Some(dir) = &out {
                if let Err(e) = ssto::write_outputs(dir, &ev) {
                    return fail(e, BAD_INPUT);
                }
            }
            if json {
                match serde_json::to_string_pretty(&ev.summary) {
                    Ok(s) => println!("{s}"),
                    Err(e) => return fail(CliError::from(e), BAD_INPUT),
                }
            } else {
                print!("{}", ssto::simulate_report(&ev));
                if credible {
                    print!("{}", host_sim::physics::credible::report_for(&m, &ev));
                }
            }
            ExitCode::SUCCESS
        }
    }
}
