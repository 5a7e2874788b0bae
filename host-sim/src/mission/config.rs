//! Mission and vehicle files (TOML, serde), with validation that names the offending key.
//!
//! Every key carries its unit in its name (`q_cruise_pa`, `alpha_max_deg`); a key with any other
//! name — including the right quantity in the wrong unit, e.g. `q_cruise_kpa` — is an unknown key
//! and an error. The embedded default is `tables/reference_mission.toml`, the paper's Table 1
//! design at TOGW 416 t.
//!
//! The `[design]` section deserializes straight into the kernel's
//! [`guidance_core::DesignParameters`] (its `serde` feature, `deny_unknown_fields`): one
//! representation of the design parameters from the file to the kernel, the plant and the
//! weights. `--set KEY=VALUE` overrides edit the parsed TOML table, which is then deserialized
//! directly (no re-serialized text). Domain checks happen once, in [`Mission::validate`], with
//! errors naming the file and the dotted key; the kernel still checks its own configuration when
//! it is built ([`guidance_core::GuidanceConfig::validate`]), as flight software must.

use guidance_core::{CruiseThrottle, DesignParameters, LawParameters};
use serde::{Deserialize, Serialize};
use std::path::Path;

mod bounds;
use bounds::in_range;
pub use bounds::{concise, MAX_GUIDANCE_TICKS};

/// The embedded reference mission (the paper's Table 1 design).
pub const REFERENCE_MISSION_TOML: &str = include_str!("../../../tables/reference_mission.toml");

/// The credible mission: the Table 1 design with the in-band calibration (every credible figure
/// in its band except the written exceptions, `host_sim::physics::credible`; docs/model.md).
pub const CREDIBLE_MISSION_TOML: &str = include_str!("../../../tables/credible_mission.toml");

/// Why a TOML input file (mission, dispersions, fit) was refused: the part every such file
/// shares. Each file's own error wraps it (`MissionError::File`, `FitError::File`) or is it
/// (`DispersionError`).
#[derive(Debug, Clone, thiserror::Error, PartialEq, Eq)]
pub enum FileError {
    /// The file could not be read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// File name.
        file: String,
        /// OS message.
        message: String,
    },
    /// TOML syntax or schema error (unknown key, wrong type, missing key).
    #[error("{file}:{line}:{column}: {message}")]
    Parse {
        /// File name.
        file: String,
        /// 1-based line (0 if unknown).
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was wrong (from the TOML reader, names the key).
        message: String,
    },
    /// A value outside its domain.
    #[error("{file}: key `{key}` = {value}: expected {expected}")]
    Invalid {
        /// File name.
        file: String,
        /// Dotted key.
        key: String,
        /// The value found.
        value: String,
        /// What was expected.
        expected: String,
    },
}

/// Why a mission could not be loaded (named `MissionError` so it does not clash with the
/// kernel's [`guidance_core::ConfigError`]).
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum MissionError {
    /// The mission could not be written back as TOML.
    #[error("the mission cannot be written as TOML: {message}")]
    Serialize {
        /// The serializer's message.
        message: String,
    },
    /// The file could not be read, is not valid TOML for its schema, or holds a value outside
    /// its domain.
    #[error(transparent)]
    File(#[from] FileError),
    /// A bad `--set KEY=VALUE`.
    #[error("--set {arg}: {message}")]
    Set {
        /// The argument as given.
        arg: String,
        /// What was wrong.
        message: String,
    },
}

/// Default `[mission] coast_exit_altitude_m`, m (the conventional 120 km entry interface).
fn default_coast_exit_altitude_m() -> f64 {
    120_000.0
}

/// `[mission]`: the mission and initial condition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionSection {
    /// Take-off gross weight, kg.
    pub togw_kg: f64,
    /// Target circular orbit altitude, m.
    pub target_orbit_altitude_m: f64,
    /// Top of the sensible atmosphere, m: the coast after burnout is flown with drag up to it,
    /// then Kepler to apogee (default 120 000 m when the key is absent).
    #[serde(default = "default_coast_exit_altitude_m")]
    pub coast_exit_altitude_m: f64,
    /// Guidance period (one tick), s.
    pub guidance_period_s: f64,
    /// Flight time limit of the atmospheric trajectory, s.
    pub max_flight_time_s: f64,
    /// Initial altitude, m.
    pub initial_altitude_m: f64,
    /// Initial speed relative to the atmosphere, m/s.
    pub initial_speed_m_s: f64,
    /// Initial flight-path angle, deg.
    pub initial_gamma_deg: f64,
}

/// `[law]`: guidance law parameters (angles in degrees here, radians in the kernel).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LawSection {
    /// q approach time constant, s.
    pub tau_q_s: f64,
    /// Largest commanded |q̇|, Pa/s.
    pub q_dot_max_pa_s: f64,
    /// Flight-path steering time constant, s.
    pub tau_gamma_s: f64,
    /// Largest q-hold flight-path angle, deg.
    pub gamma_q_max_deg: f64,
    /// Turboramjet → ram/scramjet switch Mach [-].
    pub mach_switch: f64,
    /// Air-breathing lowest dynamic pressure, Pa.
    pub q_ab_min_pa: f64,
    /// Air-breathing highest Mach [-].
    pub mach_ab_max: f64,
    /// Lowest angle of attack, deg.
    pub alpha_min_deg: f64,
    /// Highest angle of attack, deg.
    pub alpha_max_deg: f64,
    /// Lowest air-breathing throttle [-].
    pub phi_min: f64,
    /// The cruise's ram/scramjet throttle law: `"handover"` (the paper's, default) or
    /// `"max_effective_isp"` (fuel-optimal); docs/model.md, "The cruise throttle".
    #[serde(default)]
    pub cruise_throttle: CruiseThrottle,
    /// Time constant of the flight-path-angle tracking in the initial ascent and the pull-up,
    /// s; 0 (the default when the key is absent) flies the paper's open-loop laws
    /// (docs/model.md, "Flight-path tracking").
    #[serde(default)]
    pub tau_gamma_track_s: f64,
    /// Time constant of the onboard estimate of the model's γ̇ error (phases 1–3), s; 0 (the
    /// default when the key is absent) = no estimate (docs/model.md, "Flight-path tracking").
    #[serde(default)]
    pub tau_gamma_dot_bias_s: f64,
    /// Propellant utilization: gain of the tank-aware pull-up Mach shift when less LH2 than
    /// nominal was burned (later pull-up) [-]; 0 with `pu_gain_early` 0 (the defaults when the keys
    /// are absent) = the pull-up at M_pull (docs/model.md, "Propellant utilization").
    #[serde(default)]
    pub pu_gain_late: f64,
    /// PU: the gain when more LH2 than nominal was burned (earlier pull-up) [-].
    #[serde(default)]
    pub pu_gain_early: f64,
    /// PU: the nominal flight's LH2 burned at M_pull, fraction of the initial mass [-].
    #[serde(default)]
    pub pu_lh2_fraction_at_pull: f64,
    /// PU: the nominal flight's LH2 burned per Mach in the late cruise, fraction of the initial
    /// mass [1/Mach].
    #[serde(default)]
    pub pu_lh2_fraction_per_mach: f64,
    /// PU: largest shift of the pull-up Mach [-].
    #[serde(default)]
    pub pu_mach_shift_max: f64,
    /// Time constant of the onboard estimate of the model's V̇ error in the ram/scramjet cruise,
    /// s; 0 (the default when the key is absent) = the open-loop handover (docs/model.md,
    /// "Acceleration feedback").
    #[serde(default)]
    pub tau_v_dot_bias_s: f64,
    /// Floor of the insertion's pitch hold, deg; 0 (the default when the key is absent) = none
    /// (docs/model.md, "Insertion pitch floor").
    #[serde(default)]
    pub pitch_hold_min_deg: f64,
    /// Exponent n of the handover cruise's acceleration after the Mach-3 switch,
    /// V̇_c = a_h·(M/M_sw)^n [-]; 0 (the default when the key is absent) = a_h held
    /// (docs/model.md, "The cruise throttle").
    #[serde(default)]
    pub cruise_accel_mach_exponent: f64,
}

/// `[vehicle]`: reference geometry at scale s = 1 and engine counts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSection {
    /// Body length at s = 1, m.
    pub reference_length_m: f64,
    /// Internal volume at s = 1, m³.
    pub reference_volume_m3: f64,
    /// Wetted area at s = 1, m².
    pub reference_wetted_area_m2: f64,
    /// Aerodynamic reference area at s = 1, m².
    pub reference_aero_area_m2: f64,
    /// Fraction of the wetted area covered by TPS [-].
    pub tps_area_fraction: f64,
    /// Fraction of the internal volume that is LH2 tank [-].
    pub lh2_volume_fraction: f64,
    /// Fraction of the internal volume that is LOX tank [-].
    pub lox_volume_fraction: f64,
    /// Ultimate load factor for the structure WER [-].
    pub ultimate_load_factor: f64,
    /// Starting scale of the sizing loop [-].
    pub initial_scale: f64,
    /// Number of turboramjets.
    pub turboramjet_count: u32,
    /// Number of ram/scramjet modules.
    pub scramjet_count: u32,
    /// Width/height of one scramjet inlet [-].
    pub scramjet_module_aspect_ratio: f64,
}

/// `[rocket]`: LOX/LH2 rocket engine.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RocketSection {
    /// Chamber pressure, Pa.
    pub chamber_pressure_pa: f64,
    /// Ratio of specific heats [-].
    pub gamma: f64,
    /// Characteristic velocity, m/s.
    pub c_star_m_s: f64,
    /// Thrust efficiency η_F [-].
    pub thrust_efficiency: f64,
    /// Mixture ratio O/F by mass [-].
    pub mixture_ratio: f64,
}

/// `[propellant]`: densities, ullage and reserves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PropellantSection {
    /// LH2 density, kg/m³.
    pub lh2_density_kg_m3: f64,
    /// LOX density, kg/m³.
    pub lox_density_kg_m3: f64,
    /// Tank ullage as a fraction of the propellant volume [-].
    pub ullage_fraction: f64,
    /// Reserve/residual propellant as a fraction of the propellant burned [-]: the LH2 tank's,
    /// and the LOX tank's too unless `lox_reserve_fraction` is given.
    pub reserve_fraction: f64,
    /// LOX tank's flight-performance reserve as a fraction of the LOX burned [-]; absent = the
    /// same as `reserve_fraction` (docs/montecarlo.md, "Reserve policy").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lox_reserve_fraction: Option<f64>,
}

impl PropellantSection {
    /// The LH2 tank's reserve fraction [-].
    pub fn lh2_reserve(&self) -> f64 {
        self.reserve_fraction
    }

    /// The LOX tank's reserve fraction [-]: `lox_reserve_fraction`, else `reserve_fraction`.
    pub fn lox_reserve(&self) -> f64 {
        self.lox_reserve_fraction.unwrap_or(self.reserve_fraction)
    }
}

/// `[calibration]`: every calibration factor, in one place (docs/model.md gives the reasons).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSection {
    /// Factor on the turboramjet C_T table [-].
    pub turboramjet_ct: f64,
    /// Factor on the ram/scramjet C_T table [-].
    pub ramscramjet_ct: f64,
    /// Factor on the turboramjet Isp table [-].
    pub turboramjet_isp: f64,
    /// Factor on the ram/scramjet Isp table [-].
    pub ramscramjet_isp: f64,
    /// Factor k_0 on the zero-lift drag coefficient cd0 [-].
    pub drag_cd0: f64,
    /// Factor k_i on the induced-drag factor ckk [-].
    pub drag_induced: f64,
    /// Body structure WER factor [-].
    pub body_structure: f64,
    /// TPS areal mass at zero heat load, kg/m² of protected area.
    pub tps_base_kg_m2: f64,
    /// Growth of the TPS areal mass with the stagnation heat-load proxy, (kg/m²) per (GJ/m²).
    pub tps_kg_m2_per_gj_m2: f64,
    /// LH2 tank WER factor [-].
    pub lh2_tank: f64,
    /// LOX tank WER factor [-].
    pub lox_tank: f64,
    /// Turboramjet WER factor [-].
    pub turboramjets: f64,
    /// Ram/scramjet areal mass, kg per m² of inlet (cowl) area.
    pub scramjet_kg_per_inlet_m2: f64,
    /// Rocket engine thrust-to-weight without its nozzle extension/plug, F_vac/(m·g0) [-].
    pub rocket_core_thrust_to_weight: f64,
    /// Nozzle extension/plug areal mass, kg per m² of exit area ε·A_t.
    pub nozzle_kg_per_exit_m2: f64,
    /// Thrust structure WER factor [-].
    pub thrust_structure: f64,
    /// Landing gear WER factor [-].
    pub landing_gear: f64,
    /// Subsystems (hydraulics, avionics, electrical) WER factor [-].
    pub subsystems: f64,
}

/// `[limits]`: trajectory constraint limits (the optimizer's inequality constraints).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSection {
    /// Peak dynamic pressure, Pa.
    pub max_dynamic_pressure_pa: f64,
    /// Peak load factor [-].
    pub max_load_factor: f64,
    /// Peak angle of attack, deg.
    pub max_alpha_deg: f64,
}

/// `[sizing]`: the inner loop's stopping rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SizingSection {
    /// Relative change of the scale s that ends the loop [-].
    pub tolerance: f64,
    /// Iteration bound.
    pub max_iterations: u32,
}

/// A whole mission file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mission {
    /// `[mission]`.
    pub mission: MissionSection,
    /// `[design]`: the kernel's own design parameters (same keys, same units).
    pub design: DesignParameters,
    /// `[law]`.
    pub law: LawSection,
    /// `[vehicle]`.
    pub vehicle: VehicleSection,
    /// `[rocket]`.
    pub rocket: RocketSection,
    /// `[propellant]`.
    pub propellant: PropellantSection,
    /// `[calibration]`.
    pub calibration: CalibrationSection,
    /// `[limits]`.
    pub limits: LimitsSection,
    /// `[sizing]`.
    pub sizing: SizingSection,
}

/// The 1-based (line, column) of byte `offset` in `text` (for TOML error spans).
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut line = 1;
    let mut col = 1;
    for (i, ch) in text.char_indices() {
        if i >= offset {
            break;
        }
        if ch == '\n' {
            line += 1;
            col = 1;
        } else {
            col += 1;
        }
    }
    (line, col)
}

/// Keys that were once part of the mission file, with why they went: `(section, key, reason)`.
/// They are unknown keys like any other (`deny_unknown_fields`), and the error says why.
pub const REMOVED_KEYS: [(&str, &str, &str); 1] = [(
    "law",
    "cruise_accel_m_s2",
    "the fixed cruise acceleration was removed (issue 9): the ram/scramjet cruise now keeps the \
     turboramjet's acceleration at the switch, or maximizes the effective specific impulse \
     (law.cruise_throttle; docs/model.md, \"The cruise throttle\"); delete the key",
)];

/// "`section.key` was removed: reason" when `name` is a removed key.
fn removed_reason(name: &str) -> Option<String> {
    REMOVED_KEYS
        .iter()
        .find(|(_, key, _)| *key == name)
        .map(|(section, key, reason)| format!("`{section}.{key}` was removed: {reason}"))
}

/// An unknown-key message with the reason appended when `name` is a removed key.
fn unknown_key(message: String, name: &str) -> String {
    match removed_reason(name) {
        Some(why) => format!("{message}\n{why}"),
        None => message,
    }
}

/// The TOML reader's message, with the reason appended when it names a removed key.
fn explain_removed(message: &str) -> String {
    let m = message.trim();
    for (_, key, _) in REMOVED_KEYS {
        if m.contains(&format!("unknown field `{key}`")) {
            return unknown_key(m.to_string(), key);
        }
    }
    m.to_string()
}

fn parse_error(file: &str, text: &str, e: &toml::de::Error) -> MissionError {
    let (line, column) = e.span().map(|s| line_col(text, s.start)).unwrap_or((0, 0));
    FileError::Parse {
        file: file.to_string(),
        line,
        column,
        message: explain_removed(e.message()),
    }
    .into()
}

/// Parse a value given on the command line as one TOML value (number, bool, string): anything
/// else after it (a newline and more TOML, a second key) is refused.
fn parse_set_value(raw: &str) -> Option<toml::Value> {
    if raw.contains(['\n', '\r']) {
        return None;
    }
    let doc = format!("v = {raw}");
    let t: toml::Table = toml::from_str(&doc).ok()?;
    if t.len() != 1 {
        return None;
    }
    t.get("v").cloned()
}

impl Mission {
    /// The embedded reference mission (`tables/reference_mission.toml`; a unit test checks that
    /// it loads, so the error arm is for builds that skipped the tests).
    pub fn reference() -> Result<Self, MissionError> {
        Self::from_toml_str(REFERENCE_MISSION_TOML, "<embedded reference mission>", &[])
    }

    /// The embedded credible mission (`tables/credible_mission.toml`, [`CREDIBLE_MISSION_TOML`]).
    pub fn credible() -> Result<Self, MissionError> {
        Self::from_toml_str(CREDIBLE_MISSION_TOML, "<embedded credible mission>", &[])
    }

    /// Read a mission file, apply `--set KEY=VALUE` overrides, validate.
    pub fn from_file(path: &Path, sets: &[String]) -> Result<Self, MissionError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| FileError::Io {
            file: file.clone(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text, &file, sets)
    }

    /// Parse mission TOML text (named `file` in errors), apply overrides, validate.
    ///
    /// An override `KEY=VALUE` names a dotted key (`design.q_cruise_pa`) or a bare design key
    /// (`q_cruise_pa`, looked up in `[design]` first, then in every section).
    pub fn from_toml_str(text: &str, file: &str, sets: &[String]) -> Result<Self, MissionError> {
        let mut table: toml::Table =
            toml::from_str(text).map_err(|e| parse_error(file, text, &e))?;
        for arg in sets {
            apply_set(&mut table, arg)?;
        }
        let mission: Mission = if sets.is_empty() {
            toml::from_str(text).map_err(|e| parse_error(file, text, &e))?
        } else {
            toml::Value::Table(table)
                .try_into()
                .map_err(|e: toml::de::Error| MissionError::Set {
                    arg: sets.join(" "),
                    message: explain_removed(e.message()),
                })?
        };
        mission.validate(file)?;
        Ok(mission)
    }

    /// Check every value's domain; the error names the key.
    pub fn validate(&self, file: &str) -> Result<(), MissionError> {
        let bad = |key: &str, value: f64, expected: &str| {
            MissionError::from(FileError::Invalid {
                file: file.to_string(),
                key: key.to_string(),
                value: concise(value),
                expected: expected.to_string(),
            })
        };
        let m = &self.mission;
        let d = &self.design;
        let l = &self.law;
        let v = &self.vehicle;
        let r = &self.rocket;
        let p = &self.propellant;
        let positive: Vec<(&str, f64)> = vec![
            ("mission.togw_kg", m.togw_kg),
            ("mission.target_orbit_altitude_m", m.target_orbit_altitude_m),
            ("mission.coast_exit_altitude_m", m.coast_exit_altitude_m),
            ("mission.guidance_period_s", m.guidance_period_s),
            ("mission.max_flight_time_s", m.max_flight_time_s),
            ("mission.initial_speed_m_s", m.initial_speed_m_s),
            ("design.mach_pull", d.mach_pull),
            ("design.thr", d.thr),
            ("design.rocket_expansion_ratio", d.rocket_expansion_ratio),
            ("design.rocket_throat_area_m2", d.rocket_throat_area_m2),
            (
                "design.turboramjet_inlet_area_m2",
                d.turboramjet_inlet_area_m2,
            ),
            (
                "design.ramscramjet_inlet_area_m2",
                d.ramscramjet_inlet_area_m2,
            ),
            ("law.tau_q_s", l.tau_q_s),
            ("law.q_dot_max_pa_s", l.q_dot_max_pa_s),
            ("law.tau_gamma_s", l.tau_gamma_s),
            ("law.gamma_q_max_deg", l.gamma_q_max_deg),
            ("law.mach_switch", l.mach_switch),
            ("law.mach_ab_max", l.mach_ab_max),
            ("vehicle.reference_length_m", v.reference_length_m),
            ("vehicle.reference_volume_m3", v.reference_volume_m3),
            (
                "vehicle.reference_wetted_area_m2",
                v.reference_wetted_area_m2,
            ),
            ("vehicle.reference_aero_area_m2", v.reference_aero_area_m2),
            ("vehicle.lh2_volume_fraction", v.lh2_volume_fraction),
            ("vehicle.lox_volume_fraction", v.lox_volume_fraction),
            ("vehicle.ultimate_load_factor", v.ultimate_load_factor),
            ("vehicle.initial_scale", v.initial_scale),
            (
                "vehicle.scramjet_module_aspect_ratio",
                v.scramjet_module_aspect_ratio,
            ),
            ("rocket.chamber_pressure_pa", r.chamber_pressure_pa),
            ("rocket.c_star_m_s", r.c_star_m_s),
            ("rocket.thrust_efficiency", r.thrust_efficiency),
            ("rocket.mixture_ratio", r.mixture_ratio),
            ("propellant.lh2_density_kg_m3", p.lh2_density_kg_m3),
            ("propellant.lox_density_kg_m3", p.lox_density_kg_m3),
            ("sizing.tolerance", self.sizing.tolerance),
        ];
        for (k, x) in positive {
            if !(x.is_finite() && x > 0.0) {
                return Err(bad(k, x, "a finite number > 0"));
            }
        }
        let c = &self.calibration;
        let factors = [
            ("calibration.turboramjet_ct", c.turboramjet_ct),
            ("calibration.ramscramjet_ct", c.ramscramjet_ct),
            ("calibration.turboramjet_isp", c.turboramjet_isp),
            ("calibration.ramscramjet_isp", c.ramscramjet_isp),
            ("calibration.drag_cd0", c.drag_cd0),
            ("calibration.drag_induced", c.drag_induced),
            ("calibration.body_structure", c.body_structure),
            ("calibration.lh2_tank", c.lh2_tank),
            ("calibration.lox_tank", c.lox_tank),
            ("calibration.turboramjets", c.turboramjets),
            ("calibration.thrust_structure", c.thrust_structure),
            ("calibration.landing_gear", c.landing_gear),
            ("calibration.subsystems", c.subsystems),
        ];
        for (k, x) in factors {
            if !(x.is_finite() && x > 0.0 && x <= 10.0) {
                return Err(bad(k, x, "a calibration factor in (0, 10]"));
            }
        }
        let unit_masses = [
            ("calibration.tps_base_kg_m2", c.tps_base_kg_m2),
            (
                "calibration.scramjet_kg_per_inlet_m2",
                c.scramjet_kg_per_inlet_m2,
            ),
            (
                "calibration.rocket_core_thrust_to_weight",
                c.rocket_core_thrust_to_weight,
            ),
            ("calibration.nozzle_kg_per_exit_m2", c.nozzle_kg_per_exit_m2),
        ];
        for (k, x) in unit_masses {
            if !(x.is_finite() && x > 0.0) {
                return Err(bad(k, x, "a finite number > 0"));
            }
        }
        if !(c.tps_kg_m2_per_gj_m2.is_finite() && c.tps_kg_m2_per_gj_m2 >= 0.0) {
            return Err(bad(
                "calibration.tps_kg_m2_per_gj_m2",
                c.tps_kg_m2_per_gj_m2,
                "a finite number >= 0",
            ));
        }
        let ranges: [(&str, f64, f64, f64); 25] = [
            ("design.q_cruise_pa", d.q_cruise_pa, 10_000.0, 200_000.0),
            (
                "design.ascent_gamma_rate_rad_s",
                d.ascent_gamma_rate_rad_s,
                0.0,
                0.05,
            ),
            (
                "design.pullup_gamma_rate_rad_s",
                d.pullup_gamma_rate_rad_s,
                -0.01,
                0.05,
            ),
            (
                "mission.initial_gamma_deg",
                m.initial_gamma_deg,
                -10.0,
                45.0,
            ),
            (
                "mission.initial_altitude_m",
                m.initial_altitude_m,
                0.0,
                30_000.0,
            ),
            ("law.q_ab_min_pa", l.q_ab_min_pa, 0.0, 200_000.0),
            ("law.alpha_min_deg", l.alpha_min_deg, -30.0, 0.0),
            ("law.alpha_max_deg", l.alpha_max_deg, 0.0, 45.0),
            ("law.phi_min", l.phi_min, 0.0, 0.99),
            ("law.tau_gamma_track_s", l.tau_gamma_track_s, 0.0, 1e5),
            ("law.tau_gamma_dot_bias_s", l.tau_gamma_dot_bias_s, 0.0, 1e5),
            ("law.pu_gain_late", l.pu_gain_late, 0.0, 10.0),
            ("law.pu_gain_early", l.pu_gain_early, 0.0, 10.0),
            (
                "law.pu_lh2_fraction_at_pull",
                l.pu_lh2_fraction_at_pull,
                0.0,
                1.0,
            ),
            (
                "law.pu_lh2_fraction_per_mach",
                l.pu_lh2_fraction_per_mach,
                0.0,
                1.0,
            ),
            ("law.pu_mach_shift_max", l.pu_mach_shift_max, 0.0, 10.0),
            ("law.tau_v_dot_bias_s", l.tau_v_dot_bias_s, 0.0, 1e5),
            ("law.pitch_hold_min_deg", l.pitch_hold_min_deg, 0.0, 45.0),
            (
                "law.cruise_accel_mach_exponent",
                l.cruise_accel_mach_exponent,
                0.0,
                4.0,
            ),
            ("vehicle.tps_area_fraction", v.tps_area_fraction, 0.0, 1.0),
            ("rocket.gamma", r.gamma, 1.01, 1.67),
            ("propellant.ullage_fraction", p.ullage_fraction, 0.0, 0.5),
            ("propellant.reserve_fraction", p.reserve_fraction, 0.0, 0.5),
            ("propellant.lox_reserve_fraction", p.lox_reserve(), 0.0, 0.5),
            ("mission.togw_kg", m.togw_kg, 1_000.0, 10_000_000.0),
        ];
        for (k, x, lo, hi) in ranges {
            if !(x.is_finite() && x >= lo && x <= hi) {
                return Err(bad(k, x, &in_range(lo, hi)));
            }
        }
        if v.lh2_volume_fraction + v.lox_volume_fraction > 0.95 {
            return Err(bad(
                "vehicle.lh2_volume_fraction",
                v.lh2_volume_fraction,
                "lh2_volume_fraction + lox_volume_fraction <= 0.95",
            ));
        }
        if self.sizing.max_iterations == 0 || self.sizing.max_iterations > 200 {
            return Err(bad(
                "sizing.max_iterations",
                f64::from(self.sizing.max_iterations),
                "an integer in [1, 200]",
            ));
        }
        if v.turboramjet_count == 0 || v.scramjet_count == 0 {
            return Err(bad(
                "vehicle.turboramjet_count",
                f64::from(v.turboramjet_count.min(v.scramjet_count)),
                "at least one engine of each kind",
            ));
        }
        self.validate_bounds(file)?;
        self.validate_kernel_config(file)
    }

    /// The kernel's law parameters from `[law]` and the target orbit.
    pub fn law_parameters(&self) -> LawParameters {
        let l = &self.law;
        let rad = core::f64::consts::PI / 180.0;
        LawParameters {
            tau_q_s: l.tau_q_s,
            q_dot_max_pa_s: l.q_dot_max_pa_s,
            tau_gamma_s: l.tau_gamma_s,
            gamma_q_max_rad: l.gamma_q_max_deg * rad,
            mach_switch: l.mach_switch,
            q_ab_min_pa: l.q_ab_min_pa,
            mach_ab_max: l.mach_ab_max,
            alpha_min_rad: l.alpha_min_deg * rad,
            alpha_max_rad: l.alpha_max_deg * rad,
            phi_min: l.phi_min,
            cruise_throttle: l.cruise_throttle,
            target_orbit_altitude_m: self.mission.target_orbit_altitude_m,
            coast_exit_altitude_m: self.mission.coast_exit_altitude_m,
            guidance_period_s: self.mission.guidance_period_s,
            tau_gamma_track_s: l.tau_gamma_track_s,
            tau_gamma_dot_bias_s: l.tau_gamma_dot_bias_s,
            pu_gain_late: l.pu_gain_late,
            pu_gain_early: l.pu_gain_early,
            pu_lh2_fraction_at_pull: l.pu_lh2_fraction_at_pull,
            pu_lh2_fraction_per_mach: l.pu_lh2_fraction_per_mach,
            pu_mach_shift_max: l.pu_mach_shift_max,
            tau_v_dot_bias_s: l.tau_v_dot_bias_s,
            pitch_hold_min_rad: l.pitch_hold_min_deg * rad,
            cruise_accel_mach_exponent: l.cruise_accel_mach_exponent,
        }
    }

    /// The design parameters (the `[design]` section).
    pub fn design_parameters(&self) -> DesignParameters {
        self.design
    }

    /// Initial flight-path angle, rad.
    pub fn initial_gamma_rad(&self) -> f64 {
        self.mission.initial_gamma_deg * core::f64::consts::PI / 180.0
    }

    /// The mission as TOML text (for `--out`, `result.json` and the history identity); an error
    /// (never seen for a loaded mission: the round-trip test covers the layout) is a value, not an
    /// empty text.
    pub fn to_toml_string(&self) -> Result<String, MissionError> {
        toml::to_string(self).map_err(|e| MissionError::Serialize {
            message: e.to_string(),
        })
    }
}

fn apply_set(table: &mut toml::Table, arg: &str) -> Result<(), MissionError> {
    let err = |message: String| MissionError::Set {
        arg: arg.to_string(),
        message,
    };
    let (key, raw) = arg
        .split_once('=')
        .ok_or_else(|| err("expected KEY=VALUE".to_string()))?;
    let key = key.trim();
    let value = parse_set_value(raw.trim()).ok_or_else(|| {
        err(format!(
            "value `{}` is not a TOML number, bool or string",
            raw.trim()
        ))
    })?;
    let (section, name) = match key.split_once('.') {
        Some((s, n)) => (s.to_string(), n.to_string()),
        None => {
            let mut found = None;
            for s in [
                "design",
                "mission",
                "law",
                "vehicle",
                "rocket",
                "propellant",
                "calibration",
                "limits",
                "sizing",
            ] {
                if table
                    .get(s)
                    .and_then(|t| t.as_table())
                    .is_some_and(|t| t.contains_key(key))
                {
                    found = Some(s.to_string());
                    break;
                }
            }
            let s = found.ok_or_else(|| err(unknown_key(format!("unknown key `{key}`"), key)))?;
            (s, key.to_string())
        }
    };
    let sec = table
        .get_mut(&section)
        .and_then(|t| t.as_table_mut())
        .ok_or_else(|| err(format!("unknown section `{section}`")))?;
    let old = sec.get(&name).ok_or_else(|| {
        err(unknown_key(
            format!("unknown key `{section}.{name}`"),
            &name,
        ))
    })?;
    // Keep the type of the original (an integer given for a float key is widened).
    let value = match (old, value) {
        (toml::Value::Float(_), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
        (toml::Value::Integer(_), toml::Value::Float(f)) => {
            return Err(err(format!(
                "`{section}.{name}` is an integer, got {}",
                concise(f)
            )))
        }
        (_, v) => v,
    };
    sec.insert(name, value);
    Ok(())
}

#[cfg(test)]
mod tests;
