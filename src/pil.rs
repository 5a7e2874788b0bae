//! `ssto pil`: processor-in-the-loop. The guidance kernel runs as firmware
//! (`targets/mps2-an386`, built for `thumbv7em-none-eabihf`) on an emulated Cortex-M4F
//! (`qemu-system-arm -machine mps2-an386 -cpu cortex-m4`), behind the `guidance_core::link`
//! protocol on the board's CMSDK UART0, which qemu connects to its stdio; the plant flies the
//! mission against it in closed-loop lockstep exactly as `ssto hil --transport pipe` does (same
//! framing, recovery and fault injection), and the digest is compared with the in-process one.
//!
//! Before the session the plant sends the configuration blob
//! ([`guidance_core::link::encode_config`]: the kernel configuration and calibrated onboard
//! tables of the sized mission, as `f64` bits), so the firmware needs no mission file.
//!
//! Measurements (the firmware's, over the link, and the ELF's): Thumb-2 instructions per step
//! (qemu runs with `-icount shift=0`, 1 ns of virtual time per instruction; the firmware reads
//! SysTick, 40 ns = 40 instructions per tick, so ±40), the painted-stack high-water mark of the
//! step path, and flash / static RAM from `llvm-size -A` when it is installed; the instruction
//! counts also per flight phase (the phase a step began in: the per-phase STATS frames of the
//! firmware). Cycle estimate:
//! instructions × 1.25–1.5 cycles per instruction (an assumption for a Cortex-M4F running the
//! soft-float `f64` routines from zero-wait-state memory) at 168 MHz.
//!
//! What it proves: the kernel compiled for the M4F, where every `f64` operation is a soft-float
//! `__aeabi_*` call, produces the host's command bits step for step. Limits: qemu is an
//! instruction-set emulator, not a cycle model; wall-clock timing of the node is not measured
//! (the STATS timing fields are 0).

use crate::hil::{fly_remote, Extra, HilReport};
use host_sim::hil::{HilError, HilOptions, LinkStats, RemoteGuidance, TimingStats};
use host_sim::mission::config::Mission;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Name of the firmware's binary (its Cargo package and ELF).
pub const FIRMWARE_NAME: &str = "ssto-pil-mps2-an386";

/// Why a PIL run failed.
#[derive(Debug, thiserror::Error)]
pub enum PilError {
    /// qemu cannot be run.
    #[error(
        "cannot run `{qemu} --version` ({source}): install qemu-system-arm \
         (Debian/Ubuntu: apt-get install -y qemu-system-arm) or pass --qemu PATH"
    )]
    QemuMissing {
        /// The qemu executable tried.
        qemu: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The firmware crate is not where it was looked for.
    #[error("firmware crate not found at {dir} (expected targets/mps2-an386 of the ssto checkout; pass --elf PATH)")]
    NoFirmwareCrate {
        /// Directory looked in.
        dir: PathBuf,
    },
    /// `cargo build --release` of the firmware could not be started.
    #[error("cannot run cargo to build the firmware in {dir}: {source}")]
    FirmwareCargo {
        /// The firmware crate's directory.
        dir: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// `cargo build --release` of the firmware failed.
    #[error("building the firmware in {dir} failed ({status}); it needs `rustup target add thumbv7em-none-eabihf`")]
    FirmwareBuild {
        /// The firmware crate's directory.
        dir: PathBuf,
        /// Cargo's exit status.
        status: std::process::ExitStatus,
    },
    /// The ELF given or built does not exist.
    #[error("firmware ELF {elf} does not exist")]
    NoElf {
        /// The path.
        elf: PathBuf,
    },
    /// The run over the emulated UART failed.
    #[error(transparent)]
    Hil(#[from] HilError),
}

/// The firmware crate directory of this checkout.
pub fn firmware_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("targets/mps2-an386")
}

/// Check that `qemu` runs (`--version`).
///
/// # Errors
///
/// [`PilError::QemuMissing`].
pub fn check_qemu(qemu: &Path) -> Result<(), PilError> {
    let status = Command::new(qemu)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status();
    match status {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => Err(PilError::QemuMissing {
            qemu: qemu.to_path_buf(),
            source: std::io::Error::other(format!("exit status {s}")),
        }),
        Err(source) => Err(PilError::QemuMissing {
            qemu: qemu.to_path_buf(),
            source,
        }),
    }
}

/// Build the firmware (`cargo build --release` in [`firmware_dir`], output on stderr) and return
/// its ELF.
///
/// # Errors
///
/// [`PilError::NoFirmwareCrate`], [`PilError::FirmwareBuild`], [`PilError::NoElf`].
pub fn build_firmware() -> Result<PathBuf, PilError> {
    let dir = firmware_dir();
    if !dir.join("Cargo.toml").is_file() {
        return Err(PilError::NoFirmwareCrate { dir });
    }
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(cargo)
        .args(["build", "--release", "--quiet"])
        .current_dir(&dir)
        // The firmware is its own workspace with its own target dir and .cargo/config.toml.
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_BUILD_TARGET")
        .stdout(Stdio::null())
        .status();
    match status {
        Ok(s) if s.success() => {}
        Ok(status) => return Err(PilError::FirmwareBuild { dir, status }),
        Err(source) => return Err(PilError::FirmwareCargo { dir, source }),
    }
    let elf = dir
        .join("target/thumbv7em-none-eabihf/release")
        .join(FIRMWARE_NAME);
    if elf.is_file() {
        Ok(elf)
    } else {
        Err(PilError::NoElf { elf })
    }
}

/// Size and fly `m` in process, then fly its final flight against the firmware `elf` on `qemu`
/// and compare the digests (the report of `ssto hil`, link named `qemu-mps2-an386-uart`, plus
/// `firmware_elf` in the JSON).
///
/// # Errors
///
/// [`PilError`]: qemu missing, no ELF, or [`HilError`] (kernel not configurable, link lost).
pub fn run_pil(
    m: &Mission,
    qemu: &Path,
    elf: &Path,
    mut options: HilOptions,
) -> Result<HilReport, PilError> {
    use host_sim::mission::evaluate::{calibrated_tables, evaluate, flight_setup};
    check_qemu(qemu)?;
    if !elf.is_file() {
        return Err(PilError::NoElf {
            elf: elf.to_path_buf(),
        });
    }
    let local = evaluate(m, false).summary;
    let raw = guidance_core::reference::tables().map_err(|error| HilError::Tables { error })?;
    let setup = flight_setup(m, &calibrated_tables(m, &raw), local.vehicle_scale, false);
    setup
        .guidance
        .validate()
        .map_err(|error| HilError::Kernel { error })?;
    let law = setup.guidance.law;
    options.command_limits = host_sim::hil::CommandLimits {
        alpha_min_rad: law.alpha_min_rad,
        alpha_max_rad: law.alpha_max_rad,
    };
    let blob = guidance_core::link::encode_config(&setup.guidance, &setup.tables);
    let remote = RemoteGuidance::start_qemu(qemu, elf, &blob, options)?;
    let footprint = footprint(elf);
    let elf_name = elf.display().to_string();
    let extra: Extra<'_> = Box::new(move |kernel: &TimingStats, link: &LinkStats| {
        measurements(&elf_name, footprint, kernel, link)
    });
    Ok(fly_remote(
        m,
        &local,
        remote,
        "qemu-mps2-an386-uart",
        Some(extra),
    )?)
}

/// Clock of the cycle estimate, Hz (a 168 MHz STM32F4-class Cortex-M4F).
pub const ESTIMATE_CLOCK_HZ: f64 = 168e6;
/// Cycles per instruction of the estimate, low and high (an assumption, module docs).
pub const ESTIMATE_CPI: (f64, f64) = (1.25, 1.5);

/// Names of the flight phases in the per-phase report, by phase code − 1 (the phase a step
/// began in).
pub const PHASE_NAMES: [&str; 5] = [
    "initial ascent",
    "cruise",
    "pull-up",
    "orbit insertion",
    "coast",
];

/// Flash and static RAM of the firmware, bytes (`llvm-size -A` section sizes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Footprint {
    /// `.vector_table` + `.text` + `.rodata` + `.data` (its load image), bytes.
    pub flash_bytes: u64,
    /// `.data` + `.bss` + `.uninit`, bytes (the kernel state lives on the stack, see the stack
    /// high-water mark).
    pub static_ram_bytes: u64,
}

/// The footprint from `llvm-size -A ELF`, or `None` if it cannot be run or read.
pub fn footprint(elf: &Path) -> Option<Footprint> {
    let out = Command::new("llvm-size").arg("-A").arg(elf).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let size = |name: &str| -> u64 {
        text.lines()
            .filter_map(|l| {
                let mut w = l.split_whitespace();
                (w.next() == Some(name))
                    .then(|| w.next().and_then(|v| v.parse::<u64>().ok()))
                    .flatten()
            })
            .sum()
    };
    let data = size(".data");
    Some(Footprint {
        flash_bytes: size(".vector_table") + size(".text") + size(".rodata") + data,
        static_ram_bytes: data + size(".bss") + size(".uninit"),
    })
}

/// The PIL measurements: JSON object and text (module docs).
pub(crate) fn measurements(
    elf: &str,
    footprint: Option<Footprint>,
    kernel: &TimingStats,
    link: &LinkStats,
) -> (serde_json::Value, String) {
    // Virtual ns at -icount shift=0 are instructions.
    let worst_us = |insns: u64| {
        let us = |cpi: f64| insns as f64 * cpi / ESTIMATE_CLOCK_HZ * 1e6;
        (us(ESTIMATE_CPI.0), us(ESTIMATE_CPI.1))
    };
    let (max_lo_us, max_hi_us) = worst_us(kernel.max_ns);
    let phases: Vec<(&str, &TimingStats)> = PHASE_NAMES
        .iter()
        .zip(link.node_phase_timing.iter())
        .filter(|(_, t)| t.count > 0)
        .map(|(n, t)| (*n, t))
        .collect();
    let phase_json: Vec<serde_json::Value> = phases
        .iter()
        .map(|(name, t)| {
            let (mean_lo, mean_hi) = worst_us(t.mean_ns);
            let (max_lo, max_hi) = worst_us(t.max_ns);
            serde_json::json!({
                "phase": name,
                "count": t.count,
                "min": t.min_ns,
                "median": t.median_ns,
                "p99": t.p99_ns,
                "max": t.max_ns,
                "mean": t.mean_ns,
                "over_64000": t.overruns,
                "mean_estimate_us": [mean_lo, mean_hi],
                "max_estimate_us": [max_lo, max_hi],
            })
        })
        .collect();
    let json = serde_json::json!({
        "firmware_elf": elf,
        "target": "thumbv7em-none-eabihf on qemu mps2-an386 (cortex-m4), -icount shift=0",
        "thumb2_instructions_per_step": {
            "count": kernel.count,
            "min": kernel.min_ns,
            "median": kernel.median_ns,
            "p99": kernel.p99_ns,
            "max": kernel.max_ns,
            "mean": kernel.mean_ns,
            "resolution": 40,
            "over_64000": kernel.overruns,
        },
        "thumb2_instructions_per_phase": phase_json,
        "stack_high_water_bytes": link.node_stack_high_water_bytes,
        "footprint": footprint.map(|f| serde_json::json!({
            "flash_bytes": f.flash_bytes,
            "static_ram_bytes": f.static_ram_bytes,
        })),
        "worst_step_estimate_us": {
            "clock_hz": ESTIMATE_CLOCK_HZ,
            "cpi_low": ESTIMATE_CPI.0,
            "cpi_high": ESTIMATE_CPI.1,
            "low": max_lo_us,
            "high": max_hi_us,
        },
        "note": "qemu counts instructions, not cycles; the estimate assumes the CPI and clock given",
    });
    let mut phase_text = String::new();
    if !phases.is_empty() {
        phase_text.push_str(&format!(
            "{:<16} {:>7} {:>9} {:>9} {:>10} {:>9} {:>15}\n",
            "per phase", "steps", "mean", "p99", "max", ">64,000", "max ms (est.)"
        ));
        for (name, t) in &phases {
            let (lo, hi) = worst_us(t.max_ns);
            phase_text.push_str(&format!(
                "{:<16} {:>7} {:>9} {:>9} {:>10} {:>9} {:>7.3}-{:<7.3}\n",
                name,
                t.count,
                t.mean_ns,
                t.p99_ns,
                t.max_ns,
                t.overruns,
                lo / 1e3,
                hi / 1e3
            ));
        }
    }
    let mut text = format!(
        "\nprocessor-in-the-loop ({elf}):\n\
         Thumb-2 instructions per step (qemu -icount shift=0, +-40): min {} median {} p99 {} max {} mean {} ({} steps over 64,000)\n\
         worst step at {:.0} MHz and {}-{} cycles/instruction (assumed): {:.2}-{:.2} ms (qemu counts instructions, not cycles)\n\
         stack high-water of the step path (painted): {} bytes\n",
        kernel.min_ns,
        kernel.median_ns,
        kernel.p99_ns,
        kernel.max_ns,
        kernel.mean_ns,
        kernel.overruns,
        ESTIMATE_CLOCK_HZ / 1e6,
        ESTIMATE_CPI.0,
        ESTIMATE_CPI.1,
        max_lo_us / 1e3,
        max_hi_us / 1e3,
        link.node_stack_high_water_bytes,
    );
    text.push_str(&phase_text);
    match footprint {
        Some(f) => text.push_str(&format!(
            "flash {} bytes, static RAM {} bytes (llvm-size)\n",
            f.flash_bytes, f.static_ram_bytes
        )),
        None => text.push_str("flash / RAM: llvm-size not available\n"),
    }
    (json, text)
}
