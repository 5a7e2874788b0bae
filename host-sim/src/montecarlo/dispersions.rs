//! The dispersions file: every Monte Carlo dispersion with its distribution, 3σ and source
//! (`tables/dispersions.toml`, embedded as [`DEFAULT_DISPERSIONS_TOML`]; docs/montecarlo.md).
//!
//! Parsing is strict: unknown keys, a missing key or a wrong type are a
//! [`FileError::Parse`] naming file, line, column and key; a width outside its domain is a
//! [`FileError::Invalid`] naming the dotted key.
//!
//! # Distributions
//!
//! A scalar `[section.name]` draws `x = mean + (three_sigma/3)·z`, z ~ N(0, 1) (`"normal"`), or
//! `x = mean + three_sigma·(2u − 1)`, u ~ U(0, 1) (`"uniform"`: `three_sigma` is the half-width).
//! Profiles (`[aero.*_mach]`, `[atmosphere.*]`), `[wind]` and `[navigation.*]` are normal.

use crate::mission::config::FileError;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The embedded default dispersions (`tables/dispersions.toml`).
pub const DEFAULT_DISPERSIONS_TOML: &str = include_str!("../../../tables/dispersions.toml");

/// Why a dispersions file was refused: the TOML input-file error the mission file shares
/// ([`FileError`]: unreadable, parse/schema error with line and column, value out of domain).
pub type DispersionError = FileError;

/// A distribution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Distribution {
    /// Normal; `three_sigma` is 3σ.
    Normal,
    /// Uniform; `three_sigma` is the half-width.
    Uniform,
}

/// One scalar dispersion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scalar {
    /// Distribution.
    pub distribution: Distribution,
    /// Mean (in the dispersion's unit; 0 for the relative ones).
    #[serde(default)]
    pub mean: f64,
    /// 3σ (normal) or half-width (uniform), in the dispersion's unit.
    pub three_sigma: f64,
    /// Source or rationale of the width.
    pub source: String,
}

/// A Mach-correlated relative perturbation: random-phase cosine modes in Mach.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MachModes {
    /// Distribution (normal only).
    pub distribution: Distribution,
    /// 3σ of the relative perturbation [-].
    pub three_sigma: f64,
    /// Mode wavelengths in Mach (1 to 4 of them).
    pub wavelengths_mach: Vec<f64>,
    /// Source or rationale.
    pub source: String,
}

/// An altitude perturbation profile (module docs of [`crate::physics::truth`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Distribution (normal only).
    pub distribution: Distribution,
    /// 3σ at sea level [-].
    pub three_sigma: f64,
    /// 3σ at and above `top_altitude_m` [-].
    pub three_sigma_top: f64,
    /// Altitude where the width reaches `three_sigma_top`, m.
    pub top_altitude_m: f64,
    /// Variance share of the height-constant bias, in [0, 1]; the rest is in the modes.
    pub bias_fraction: f64,
    /// Mode wavelengths in altitude, m (1 to 4).
    pub wavelengths_m: Vec<f64>,
    /// Source or rationale.
    pub source: String,
}

/// `[aero]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Aero {
    /// CL multiplier − 1 [-].
    pub cl: Scalar,
    /// CD multiplier − 1 [-].
    pub cd: Scalar,
    /// Mach-correlated relative CL perturbation.
    pub cl_mach: MachModes,
    /// Mach-correlated relative CD perturbation.
    pub cd_mach: MachModes,
}

/// `[propulsion]`: multipliers − 1 [-].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Propulsion {
    /// Turboramjet thrust.
    pub turboramjet_thrust: Scalar,
    /// Turboramjet Isp.
    pub turboramjet_isp: Scalar,
    /// Ram/scramjet thrust.
    pub ramscramjet_thrust: Scalar,
    /// Ram/scramjet Isp.
    pub ramscramjet_isp: Scalar,
    /// Rocket thrust.
    pub rocket_thrust: Scalar,
    /// Rocket Isp.
    pub rocket_isp: Scalar,
}

/// `[atmosphere]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Atmosphere {
    /// Relative density perturbation.
    pub density: Profile,
    /// Relative temperature perturbation.
    pub temperature: Profile,
}

/// `[wind]`: an along-track jet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wind {
    /// Distribution of the peak (normal only).
    pub distribution: Distribution,
    /// 3σ of the peak wind, m/s.
    pub three_sigma: f64,
    /// Lowest altitude of the peak, m (uniform between the two).
    pub altitude_min_m: f64,
    /// Highest altitude of the peak, m.
    pub altitude_max_m: f64,
    /// Half-width of the jet, m.
    pub width_m: f64,
    /// Source or rationale.
    pub source: String,
}

/// `[initial]`: additive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// Initial altitude, m.
    pub altitude_m: Scalar,
    /// Initial speed, m/s.
    pub speed_m_s: Scalar,
    /// Initial flight-path angle, deg.
    pub gamma_deg: Scalar,
}

/// `[mass]`: relative.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mass {
    /// Take-off gross weight − 1 [-].
    pub togw: Scalar,
    /// Propellant loaded − 1 [-].
    pub propellant_loading: Scalar,
}

/// One navigation error: normal bias (drawn once) and white noise (every tick).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NavError {
    /// 3σ of the bias (the field's unit, or relative).
    pub bias_three_sigma: f64,
    /// 3σ of the noise.
    pub noise_three_sigma: f64,
    /// Source or rationale.
    pub source: String,
}

/// `[navigation]`: one entry per `NavInput` field (absolute or relative as
/// [`crate::mission::flight::NAV_RELATIVE`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Navigation {
    /// Speed, m/s.
    pub speed_m_s: NavError,
    /// Flight-path angle, rad.
    pub gamma_rad: NavError,
    /// Altitude, m.
    pub altitude_m: NavError,
    /// Range, m.
    pub range_m: NavError,
    /// Mass, relative.
    pub mass_kg: NavError,
    /// Mach, relative.
    pub mach: NavError,
    /// Dynamic pressure, relative.
    pub q_pa: NavError,
    /// Static pressure, relative.
    pub static_pressure_pa: NavError,
    /// Density scale height, relative.
    pub density_scale_height_m: NavError,
}

impl Navigation {
    /// The entries in [`crate::mission::flight::NAV_FIELDS`] order.
    pub fn entries(&self) -> [&NavError; 9] {
        [
            &self.speed_m_s,
            &self.gamma_rad,
            &self.altitude_m,
            &self.range_m,
            &self.mass_kg,
            &self.mach,
            &self.q_pa,
            &self.static_pressure_pa,
            &self.density_scale_height_m,
        ]
    }
}

/// `[actuator]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Actuator {
    /// α lag time constant, s (drawn values below 0 are 0).
    pub alpha_lag_s: Scalar,
    /// Air-breathing throttle bias [-].
    pub throttle_bias: Scalar,
    /// Ram/scramjet ignition delay at the engine switch, s (drawn values below 0 are 0).
    pub engine_switch_delay_s: Scalar,
}

/// `[policy]`: the flight-performance reserve and propellant-utilization policy the campaign's
/// vehicle is sized and flown with (docs/montecarlo.md, "Reserve policy"). The reserve that
/// covers a set of dispersions is a product of the dispersion analysis, so it lives beside them;
/// absent = the mission as given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Policy {
    /// LH2 tank's reserve, fraction of the LH2 burned [-] (`propellant.reserve_fraction`).
    pub lh2_reserve_fraction: f64,
    /// LOX tank's reserve, fraction of the LOX burned [-] (`propellant.lox_reserve_fraction`).
    pub lox_reserve_fraction: f64,
    /// PU gain for a later pull-up [-] (`law.pu_gain_late`); its nominal-flight constants are
    /// derived by the campaign from the sized design's own nominal flight.
    pub pu_gain_late: f64,
    /// PU gain for an earlier pull-up [-] (`law.pu_gain_early`).
    pub pu_gain_early: f64,
    /// Where the values come from.
    pub source: String,
}

/// The whole dispersions file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dispersions {
    /// `[aero]`.
    pub aero: Aero,
    /// `[propulsion]`.
    pub propulsion: Propulsion,
    /// `[atmosphere]`.
    pub atmosphere: Atmosphere,
    /// `[wind]`.
    pub wind: Wind,
    /// `[initial]`.
    pub initial: Initial,
    /// `[mass]`.
    pub mass: Mass,
    /// `[navigation]`.
    pub navigation: Navigation,
    /// `[actuator]`.
    pub actuator: Actuator,
    /// `[policy]` (optional): the reserve and PU policy of the campaign's vehicle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub policy: Option<Policy>,
}

impl Dispersions {
    /// The embedded defaults.
    pub fn embedded() -> Result<Self, DispersionError> {
        Self::from_toml_str(DEFAULT_DISPERSIONS_TOML, "<embedded dispersions>")
    }

    /// Read and check a dispersions file.
    pub fn from_file(path: &Path) -> Result<Self, DispersionError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| DispersionError::Io {
            file: file.clone(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text, &file)
    }

    /// Parse and check dispersions text (named `file` in errors).
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, DispersionError> {
        let d: Dispersions = toml::from_str(text).map_err(|e: toml::de::Error| {
            let (line, column) = e
                .span()
                .map(|s| crate::mission::config::line_col(text, s.start))
                .unwrap_or((0, 0));
            DispersionError::Parse {
                file: file.to_string(),
                line,
                column,
                message: e.message().trim().to_string(),
            }
        })?;
        d.validate(file)?;
        Ok(d)
    }

    fn validate(&self, file: &str) -> Result<(), DispersionError> {
        let bad = |key: &str, value: f64, expected: &str| DispersionError::Invalid {
            file: file.to_string(),
            key: key.to_string(),
            value: format!("{value}"),
            expected: expected.to_string(),
        };
        let width = |key: String, v: f64| -> Result<(), DispersionError> {
            if v.is_finite() && (0.0..=1e6).contains(&v) {
                Ok(())
            } else {
                Err(bad(&key, v, "a finite width in [0, 1e6]"))
            }
        };
        let normal_only = |key: &str, d: Distribution| -> Result<(), DispersionError> {
            if d == Distribution::Normal {
                Ok(())
            } else {
                Err(DispersionError::Invalid {
                    file: file.to_string(),
                    key: format!("{key}.distribution"),
                    value: "\"uniform\"".into(),
                    expected: "\"normal\" (profiles, wind and navigation are normal)".into(),
                })
            }
        };
        let wavelengths = |key: String, w: &[f64]| -> Result<(), DispersionError> {
            if w.is_empty() || w.len() > crate::physics::truth::MODES {
                return Err(DispersionError::Invalid {
                    file: file.to_string(),
                    key,
                    value: format!("{} wavelengths", w.len()),
                    expected: format!("1 to {} wavelengths", crate::physics::truth::MODES),
                });
            }
            for &x in w {
                if !(x.is_finite() && x > 0.0) {
                    return Err(bad(&key, x, "positive finite wavelengths"));
                }
            }
            Ok(())
        };
        if let Some(p) = &self.policy {
            for (key, v, hi) in [
                ("policy.lh2_reserve_fraction", p.lh2_reserve_fraction, 0.5),
                ("policy.lox_reserve_fraction", p.lox_reserve_fraction, 0.5),
                ("policy.pu_gain_late", p.pu_gain_late, 10.0),
                ("policy.pu_gain_early", p.pu_gain_early, 10.0),
            ] {
                if !(v.is_finite() && (0.0..=hi).contains(&v)) {
                    return Err(bad(key, v, &format!("a finite number in [0, {hi}]")));
                }
            }
        }
        for (name, s) in self.all_scalars() {
            width(format!("{name}.three_sigma"), s.three_sigma)?;
            if !s.mean.is_finite() || s.mean.abs() > 1e6 {
                return Err(bad(&format!("{name}.mean"), s.mean, "a finite mean"));
            }
        }
        for (name, m) in [
            ("aero.cl_mach", &self.aero.cl_mach),
            ("aero.cd_mach", &self.aero.cd_mach),
        ] {
            normal_only(name, m.distribution)?;
            width(format!("{name}.three_sigma"), m.three_sigma)?;
            wavelengths(format!("{name}.wavelengths_mach"), &m.wavelengths_mach)?;
        }
        for (name, p) in [
            ("atmosphere.density", &self.atmosphere.density),
            ("atmosphere.temperature", &self.atmosphere.temperature),
        ] {
            normal_only(name, p.distribution)?;
            for (k, v) in [
                ("three_sigma", p.three_sigma),
                ("three_sigma_top", p.three_sigma_top),
            ] {
                if !(v.is_finite() && (0.0..=0.9).contains(&v)) {
                    return Err(bad(&format!("{name}.{k}"), v, "a relative 3σ in [0, 0.9]"));
                }
            }
            if !(p.top_altitude_m.is_finite() && p.top_altitude_m > 0.0) {
                return Err(bad(
                    &format!("{name}.top_altitude_m"),
                    p.top_altitude_m,
                    "a positive altitude",
                ));
            }
            if !(p.bias_fraction.is_finite() && (0.0..=1.0).contains(&p.bias_fraction)) {
                return Err(bad(
                    &format!("{name}.bias_fraction"),
                    p.bias_fraction,
                    "a fraction in [0, 1]",
                ));
            }
            wavelengths(format!("{name}.wavelengths_m"), &p.wavelengths_m)?;
        }
        let w = &self.wind;
        normal_only("wind", w.distribution)?;
        width("wind.three_sigma".into(), w.three_sigma)?;
        if !(w.altitude_min_m.is_finite()
            && w.altitude_max_m.is_finite()
            && w.altitude_min_m <= w.altitude_max_m)
        {
            return Err(bad(
                "wind.altitude_max_m",
                w.altitude_max_m,
                "finite altitudes with altitude_min_m <= altitude_max_m",
            ));
        }
        if !(w.width_m.is_finite() && w.width_m > 0.0) {
            return Err(bad("wind.width_m", w.width_m, "a positive width"));
        }
        for (name, e) in crate::mission::flight::NAV_FIELDS
            .iter()
            .zip(self.navigation.entries())
        {
            width(
                format!("navigation.{name}.bias_three_sigma"),
                e.bias_three_sigma,
            )?;
            width(
                format!("navigation.{name}.noise_three_sigma"),
                e.noise_three_sigma,
            )?;
        }
        Ok(())
    }

    /// Every scalar dispersion with its dotted name (16 of them, file order).
    pub fn all_scalars(&self) -> [(&'static str, &Scalar); 16] {
        let d = self;
        [
            ("aero.cl", &d.aero.cl),
            ("aero.cd", &d.aero.cd),
            (
                "propulsion.turboramjet_thrust",
                &d.propulsion.turboramjet_thrust,
            ),
            ("propulsion.turboramjet_isp", &d.propulsion.turboramjet_isp),
            (
                "propulsion.ramscramjet_thrust",
                &d.propulsion.ramscramjet_thrust,
            ),
            ("propulsion.ramscramjet_isp", &d.propulsion.ramscramjet_isp),
            ("propulsion.rocket_thrust", &d.propulsion.rocket_thrust),
            ("propulsion.rocket_isp", &d.propulsion.rocket_isp),
            ("initial.altitude_m", &d.initial.altitude_m),
            ("initial.speed_m_s", &d.initial.speed_m_s),
            ("initial.gamma_deg", &d.initial.gamma_deg),
            ("mass.togw", &d.mass.togw),
            ("mass.propellant_loading", &d.mass.propellant_loading),
            ("actuator.alpha_lag_s", &d.actuator.alpha_lag_s),
            ("actuator.throttle_bias", &d.actuator.throttle_bias),
            (
                "actuator.engine_switch_delay_s",
                &d.actuator.engine_switch_delay_s,
            ),
        ]
    }
}
