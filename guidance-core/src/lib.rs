//! # guidance-core — the onboard four-phase ascent guidance kernel
//!
//! A `no_std`, allocation-free, panic-free kernel implementing the ascent guidance law of the DMA /
//! La Sapienza SSTO design tool (seed paper, sections "Vehicle reference configuration" and "Ascent
//! strategy"): initial ascent at constant γ̇, constant-q cruise, pull-up with rocket ignition at
//! the THR trigger, constant-pitch orbit insertion with onboard burnout (apogee) cut-off.
//!
//! One call, [`Guidance::step`], takes a plain [`NavInput`] (integer tick, V, γ, h, range, mass, air
//! data) and returns a plain [`Command`] (α, each engine's throttle, rocket on/off, phase, fault
//! flags, telemetry). The kernel has no I/O, no clock and no allocation; its whole state is the
//! [`Guidance`] value, whose size is the compile-time constant [`GUIDANCE_STATE_BYTES`].
//!
//! * Equations of motion the laws invert: [`model`].
//! * Commanded rates and the bounded (α, φ) solve: [`law`].
//! * Phases and transition triggers: [`phase`]; engine scheduling and THR: [`schedule`].
//! * Onboard apogee for cut-off: [`orbit`]. Tables: [`table`], [`table_text`], [`reference`].
//!
//! **Totality.** Every input, NaN and infinities included, gives a finite command within the
//! actuator limits: an input that fails validation is rejected, the previous valid command is held
//! and [`faults::INPUT_REJECTED`] plus the reason are raised. **Determinism.** All transcendental math
//! goes through [`math`] (libm), no fused multiply-add, fixed iteration bounds: identical inputs give
//! identical output bits on every target.
#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
// `!(x > y)` is used on purpose throughout: it is true for NaN, which must take the safe branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

pub mod law;
pub mod link;
pub mod math;
pub mod model;
pub mod orbit;
pub mod phase;
pub mod schedule;
pub mod table;
pub mod table_text;

/// The reference tables of `tables/`, compiled in by the build script (bit-exact constants).
pub mod reference {
    include!(concat!(env!("OUT_DIR"), "/reference_tables.rs"));

    use crate::model::{AeroTable, EngineTable, OnboardTables};
    use crate::table::TableError;

    /// The compiled-in aerodynamic table.
    pub fn aero() -> Result<AeroTable, TableError> {
        AeroTable::new(&AERO_X, &AERO_Y)
    }
    /// The compiled-in turboramjet table.
    pub fn turboramjet() -> Result<EngineTable, TableError> {
        EngineTable::new(&TURBORAMJET_X, &TURBORAMJET_Y)
    }
    /// The compiled-in ram/scramjet table.
    pub fn ramscramjet() -> Result<EngineTable, TableError> {
        EngineTable::new(&RAMSCRAMJET_X, &RAMSCRAMJET_Y)
    }
    /// All three, ready for the kernel.
    pub fn tables() -> Result<OnboardTables, TableError> {
        Ok(OnboardTables::new(aero()?, turboramjet()?, ramscramjet()?))
    }
}

use law::{GammaRateCommand, Limits, QHold, SolveStatus};
use model::{FlightCondition, ForceModel, OnboardTables};
pub use phase::Phase;
use schedule::{AirBreather, Schedule};

/// Fault flag bits of [`Command::faults`].
pub mod faults {
    /// An input field was NaN or infinite.
    pub const NONFINITE_INPUT: u32 = 1 << 0;
    /// Mass not positive.
    pub const INVALID_MASS: u32 = 1 << 1;
    /// Air data out of its physical domain (q < 0, M < 0, p < 0, H ≤ 0).
    pub const INVALID_AIR_DATA: u32 = 1 << 2;
    /// The tick did not increase.
    pub const TICK_NOT_MONOTONIC: u32 = 1 << 3;
    /// The Mach number was outside the aerodynamic table (clamped).
    pub const TABLE_OUT_OF_RANGE: u32 = 1 << 4;
    /// A solve did not converge: fallback command.
    pub const SOLVE_FALLBACK: u32 = 1 << 5;
    /// α hit a limit: the commanded rate is not reachable.
    pub const ALPHA_LIMITED: u32 = 1 << 6;
    /// The input was rejected and the previous command held.
    pub const INPUT_REJECTED: u32 = 1 << 7;
    /// Speed below the kernel's minimum (the equations divide by V).
    pub const LOW_SPEED: u32 = 1 << 8;
}

/// Lowest speed the laws accept, m/s.
pub const MIN_SPEED_M_S: f64 = 1.0;

/// The nine design parameters of the paper's Table 1 (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct DesignParameters {
    /// Cruise dynamic pressure q_cruise, Pa.
    pub q_cruise_pa: f64,
    /// Initial-ascent flight-path-angle rate, rad/s.
    pub ascent_gamma_rate_rad_s: f64,
    /// Pull-up flight-path-angle rate, rad/s.
    pub pullup_gamma_rate_rad_s: f64,
    /// Pull-up Mach number M_pull [-].
    pub mach_pull: f64,
    /// Rocket ignition parameter THR: air-breathing thrust-to-weight, percent ([`schedule`]).
    pub thr: f64,
    /// Rocket nozzle expansion ratio ε [-].
    pub rocket_expansion_ratio: f64,
    /// Rocket throat area, m².
    pub rocket_throat_area_m2: f64,
    /// Turboramjet inlet (capture) area, all 8 units, m².
    pub turboramjet_inlet_area_m2: f64,
    /// Ram/scramjet inlet (cowl) area, all 3 units, m².
    pub ramscramjet_inlet_area_m2: f64,
}

impl DesignParameters {
    /// The optimum of the paper's Table 1.
    pub const TABLE_1: DesignParameters = DesignParameters {
        q_cruise_pa: 90_000.0,
        ascent_gamma_rate_rad_s: 1.18e-3,
        pullup_gamma_rate_rad_s: 1.02e-5,
        mach_pull: 14.919,
        thr: 27.277,
        rocket_expansion_ratio: 60.0,
        rocket_throat_area_m2: 0.1,
        turboramjet_inlet_area_m2: 6.578,
        ramscramjet_inlet_area_m2: 24.0,
    };
}

/// Vehicle quantities the onboard model needs (from the sized vehicle; SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct VehicleModel {
    /// Aerodynamic reference area S, m².
    pub reference_area_m2: f64,
    /// Rocket vacuum thrust, N.
    pub rocket_vacuum_thrust_n: f64,
    /// Rocket nozzle exit area, m² (for the ambient-pressure correction).
    pub rocket_exit_area_m2: f64,
    /// Calibration factor on the turboramjet C_T table [-].
    pub turboramjet_ct_factor: f64,
    /// Calibration factor on the ram/scramjet C_T table [-].
    pub ramscramjet_ct_factor: f64,
}

/// Parameters of the guidance laws that are not design parameters (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct LawParameters {
    /// Time constant of the q approach to q_cruise, s.
    pub tau_q_s: f64,
    /// Largest commanded |q̇|, Pa/s.
    pub q_dot_max_pa_s: f64,
    /// Commanded acceleration in cruise while the throttle is free, m/s².
    pub cruise_accel_m_s2: f64,
    /// Time constant of the flight-path-angle steering in cruise, s.
    pub tau_gamma_s: f64,
    /// Largest |γ_q| the q-hold may ask for, rad.
    pub gamma_q_max_rad: f64,
    /// Turboramjet → ram/scramjet switch Mach number [-].
    pub mach_switch: f64,
    /// Air-breathing operative limit: lowest dynamic pressure, Pa.
    pub q_ab_min_pa: f64,
    /// Air-breathing operative limit: highest Mach number [-].
    pub mach_ab_max: f64,
    /// Lowest angle of attack, rad.
    pub alpha_min_rad: f64,
    /// Highest angle of attack, rad.
    pub alpha_max_rad: f64,
    /// Lowest throttle of a running air-breather [-].
    pub phi_min: f64,
    /// Target circular orbit altitude, m.
    pub target_orbit_altitude_m: f64,
}

impl LawParameters {
    /// The reference law parameters (documented in `docs/model.md`; calibrated on the
    /// reference mission).
    pub const REFERENCE: LawParameters = LawParameters {
        tau_q_s: 60.0,
        q_dot_max_pa_s: 1_000.0,
        cruise_accel_m_s2: 1.0,
        tau_gamma_s: 20.0,
        gamma_q_max_rad: 0.35,
        mach_switch: 3.0,
        q_ab_min_pa: 10_000.0,
        mach_ab_max: 24.0,
        alpha_min_rad: -0.087_266_462_599_716_48,
        alpha_max_rad: 0.261_799_387_799_149_4,
        phi_min: 0.0,
        target_orbit_altitude_m: 400_000.0,
    };
}

/// Planet constants (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Planet {
    /// Equatorial radius, m.
    pub radius_m: f64,
    /// Gravitational parameter μ, m³/s².
    pub mu_m3_s2: f64,
    /// Rotation rate ω, rad/s.
    pub omega_rad_s: f64,
    /// Standard gravity g0, m/s².
    pub g0_m_s2: f64,
}

impl Planet {
    /// WGS-84 equatorial radius, EGM96 μ, sidereal rotation rate, standard g0.
    pub const EARTH: Planet = Planet {
        radius_m: 6_378_137.0,
        mu_m3_s2: 3.986_004_418e14,
        omega_rad_s: 7.292_115e-5,
        g0_m_s2: 9.806_65,
    };
}

/// Everything the kernel is configured with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceConfig {
    /// Design parameters (Table 1).
    pub design: DesignParameters,
    /// Onboard vehicle model.
    pub vehicle: VehicleModel,
    /// Law parameters.
    pub law: LawParameters,
    /// Planet constants.
    pub planet: Planet,
}

/// A configuration value outside its domain: which field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConfigError {
    /// Name of the offending field.
    pub field: &'static str,
    /// What was expected of it.
    pub expected: &'static str,
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "guidance config `{}`: expected {}",
            self.field, self.expected
        )
    }
}

impl GuidanceConfig {
    /// Check every field's domain.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let d = &self.design;
        let v = &self.vehicle;
        let l = &self.law;
        let p = &self.planet;
        let pos: [(&'static str, f64); 22] = [
            ("q_cruise_pa", d.q_cruise_pa),
            ("ascent_gamma_rate_rad_s", d.ascent_gamma_rate_rad_s + 1.0),
            ("mach_pull", d.mach_pull),
            ("thr", d.thr),
            ("rocket_expansion_ratio", d.rocket_expansion_ratio),
            ("rocket_throat_area_m2", d.rocket_throat_area_m2),
            ("turboramjet_inlet_area_m2", d.turboramjet_inlet_area_m2),
            ("ramscramjet_inlet_area_m2", d.ramscramjet_inlet_area_m2),
            ("reference_area_m2", v.reference_area_m2),
            ("rocket_vacuum_thrust_n", v.rocket_vacuum_thrust_n),
            ("turboramjet_ct_factor", v.turboramjet_ct_factor),
            ("ramscramjet_ct_factor", v.ramscramjet_ct_factor),
            ("tau_q_s", l.tau_q_s),
            ("q_dot_max_pa_s", l.q_dot_max_pa_s),
            ("tau_gamma_s", l.tau_gamma_s),
            ("gamma_q_max_rad", l.gamma_q_max_rad),
            ("mach_switch", l.mach_switch),
            ("mach_ab_max", l.mach_ab_max),
            ("target_orbit_altitude_m", l.target_orbit_altitude_m),
            ("radius_m", p.radius_m),
            ("mu_m3_s2", p.mu_m3_s2),
            ("g0_m_s2", p.g0_m_s2),
        ];
        for (field, value) in pos {
            if !(value.is_finite() && value > 0.0) {
                return Err(ConfigError {
                    field,
                    expected: "a finite number > 0",
                });
            }
        }
        let nonneg: [(&'static str, f64); 6] = [
            ("pullup_gamma_rate_rad_s", d.pullup_gamma_rate_rad_s + 1.0),
            ("rocket_exit_area_m2", v.rocket_exit_area_m2),
            ("cruise_accel_m_s2", l.cruise_accel_m_s2),
            ("q_ab_min_pa", l.q_ab_min_pa),
            ("phi_min", l.phi_min),
            ("omega_rad_s", p.omega_rad_s),
        ];
        for (field, value) in nonneg {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ConfigError {
                    field,
                    expected: "a finite number >= 0",
                });
            }
        }
        if !(l.alpha_min_rad.is_finite()
            && l.alpha_max_rad.is_finite()
            && l.alpha_min_rad < l.alpha_max_rad)
        {
            return Err(ConfigError {
                field: "alpha_min_rad",
                expected: "finite alpha_min_rad < alpha_max_rad",
            });
        }
        if l.phi_min >= 1.0 {
            return Err(ConfigError {
                field: "phi_min",
                expected: "a number in [0, 1)",
            });
        }
        Ok(())
    }
}

/// Navigation and air-data input of one guidance step (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavInput {
    /// Guidance tick (integer time: tick × guidance period), strictly increasing.
    pub tick: u64,
    /// Speed relative to the atmosphere, m/s.
    pub speed_m_s: f64,
    /// Flight-path angle, rad.
    pub gamma_rad: f64,
    /// Geometric altitude, m.
    pub altitude_m: f64,
    /// Ground range from the start, m.
    pub range_m: f64,
    /// Vehicle mass, kg.
    pub mass_kg: f64,
    /// Flight Mach number [-].
    pub mach: f64,
    /// Dynamic pressure, Pa.
    pub q_pa: f64,
    /// Static (ambient) pressure, Pa.
    pub static_pressure_pa: f64,
    /// Local density scale height from the air-data computer's atmosphere model, m.
    pub density_scale_height_m: f64,
}

/// Values worth logging from one step (SI units; 0 where not applicable).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Telemetry {
    /// Commanded γ̇, rad/s.
    pub gamma_dot_cmd_rad_s: f64,
    /// Commanded V̇ (or the model's V̇ when the throttle is saturated), m/s².
    pub v_dot_cmd_m_s2: f64,
    /// Commanded q̇, Pa/s.
    pub q_dot_cmd_pa_s: f64,
    /// Onboard air-breathing thrust estimate at the commanded throttle, N.
    pub ab_thrust_est_n: f64,
    /// Onboard rocket thrust estimate, N.
    pub rocket_thrust_est_n: f64,
    /// Osculating apogee altitude, m (infinite orbits reported as 1e12 m).
    pub apogee_altitude_m: f64,
    /// Pitch angle θ = α + γ, rad.
    pub pitch_rad: f64,
    /// Newton iterations of this step's solve.
    pub solve_iterations: u32,
    /// Solve status code: 0 none, 1 converged, 2 φ saturated, 3 φ at minimum, 4 α limited, 5 fallback.
    pub solve_status: u8,
}

/// Command of one guidance step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Tick of the input this command answers.
    pub tick: u64,
    /// Phase the command belongs to.
    pub phase: Phase,
    /// Angle of attack, rad (within the configured limits).
    pub alpha_rad: f64,
    /// Turboramjet throttle φ [0, 1].
    pub turboramjet_throttle: f64,
    /// Ram/scramjet throttle φ [0, 1].
    pub ramscramjet_throttle: f64,
    /// Rocket on (full thrust) or off.
    pub rocket_on: bool,
    /// Fault flags ([`faults`]).
    pub faults: u32,
    /// Telemetry.
    pub telemetry: Telemetry,
}

/// The guidance kernel: configuration, tables and run state. Fixed size, no allocation.
#[derive(Debug, Clone)]
pub struct Guidance {
    config: GuidanceConfig,
    tables: OnboardTables,
    phase: Phase,
    schedule: Schedule,
    last: Command,
    last_tick: Option<u64>,
    sj_saturated: bool,
    pitch_hold_rad: f64,
    phi_guess: f64,
}

/// Size of the kernel's whole state ([`Guidance`]) in bytes on the build target.
pub const GUIDANCE_STATE_BYTES: usize = core::mem::size_of::<Guidance>();
// The kernel's state must stay small enough for a flight computer's static RAM budget.
const _: () = assert!(GUIDANCE_STATE_BYTES < 4096);

fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x.is_nan() || x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

impl Guidance {
    /// A kernel ready at take-off (phase 1), or the first invalid configuration field.
    pub fn new(config: GuidanceConfig, tables: OnboardTables) -> Result<Self, ConfigError> {
        config.validate()?;
        let alpha0 = clamp(0.0, config.law.alpha_min_rad, config.law.alpha_max_rad);
        Ok(Self {
            config,
            tables,
            phase: Phase::InitialAscent,
            schedule: Schedule::new(),
            last: Command {
                tick: 0,
                phase: Phase::InitialAscent,
                alpha_rad: alpha0,
                turboramjet_throttle: config.law.phi_min,
                ramscramjet_throttle: 0.0,
                rocket_on: false,
                faults: 0,
                telemetry: Telemetry::default(),
            },
            last_tick: None,
            sj_saturated: false,
            pitch_hold_rad: 0.0,
            phi_guess: 0.5,
        })
    }

    /// A kernel with the compiled-in reference tables.
    pub fn with_reference_tables(config: GuidanceConfig) -> Result<Self, ConfigError> {
        let tables = reference::tables().map_err(|_| ConfigError {
            field: "tables",
            expected: "valid compiled-in reference tables",
        })?;
        Self::new(config, tables)
    }

    /// The configuration.
    pub fn config(&self) -> &GuidanceConfig {
        &self.config
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The last command returned.
    pub fn last_command(&self) -> &Command {
        &self.last
    }

    fn reject(&mut self, tick: u64, flags: u32) -> Command {
        let mut c = self.last;
        c.tick = tick;
        c.faults = flags | faults::INPUT_REJECTED;
        self.last.faults = c.faults;
        c
    }

    /// One guidance step: navigation input in, command out (module docs of [`law`], [`phase`],
    /// [`schedule`]). Total and deterministic.
    pub fn step(&mut self, nav: &NavInput) -> Command {
        let fields = [
            nav.speed_m_s,
            nav.gamma_rad,
            nav.altitude_m,
            nav.range_m,
            nav.mass_kg,
            nav.mach,
            nav.q_pa,
            nav.static_pressure_pa,
            nav.density_scale_height_m,
        ];
        let mut bad = 0u32;
        if fields.iter().any(|x| !x.is_finite()) {
            bad |= faults::NONFINITE_INPUT;
        }
        if !(nav.mass_kg > 0.0) {
            bad |= faults::INVALID_MASS;
        }
        if !(nav.q_pa >= 0.0
            && nav.mach >= 0.0
            && nav.static_pressure_pa >= 0.0
            && nav.density_scale_height_m > 0.0)
        {
            bad |= faults::INVALID_AIR_DATA;
        }
        if !(nav.speed_m_s >= MIN_SPEED_M_S) {
            bad |= faults::LOW_SPEED;
        }
        if !(nav.altitude_m > -self.config.planet.radius_m * 0.5) {
            bad |= faults::NONFINITE_INPUT;
        }
        if let Some(t) = self.last_tick {
            if nav.tick <= t {
                bad |= faults::TICK_NOT_MONOTONIC;
            }
        }
        if bad != 0 {
            return self.reject(nav.tick, bad);
        }
        self.last_tick = Some(nav.tick);
        let cmd = self.law_step(nav);
        self.last = cmd;
        cmd
    }

    fn law_step(&mut self, nav: &NavInput) -> Command {
        let cfg = self.config;
        let planet = cfg.planet;
        let law = cfg.law;
        let design = cfg.design;
        let mut flags = 0u32;
        let radius = planet.radius_m + nav.altitude_m;
        let sample = self.tables.sample(nav.mach);
        if sample.aero_out_of_range {
            flags |= faults::TABLE_OUT_OF_RANGE;
        }
        let phase = self.phase;
        let engine = self.schedule.select(phase, nav.mach, law.mach_switch);
        let ab_full = match engine {
            AirBreather::Turboramjet => {
                sample.trj_ct
                    * cfg.vehicle.turboramjet_ct_factor
                    * nav.q_pa
                    * design.turboramjet_inlet_area_m2
            }
            AirBreather::RamScramjet => {
                sample.sj_ct
                    * cfg.vehicle.ramscramjet_ct_factor
                    * nav.q_pa
                    * design.ramscramjet_inlet_area_m2
            }
            AirBreather::Off => 0.0,
        };
        let weight = nav.mass_kg * planet.g0_m_s2;
        let tw_pct = 100.0 * ab_full / weight;
        let rocket_on = self.schedule.thr_trigger(phase, tw_pct, design.thr);
        let rocket_thrust = if rocket_on {
            let f = cfg.vehicle.rocket_vacuum_thrust_n
                - nav.static_pressure_pa * cfg.vehicle.rocket_exit_area_m2;
            if f > 0.0 {
                f
            } else {
                0.0
            }
        } else {
            0.0
        };
        let fc = FlightCondition {
            speed_m_s: nav.speed_m_s,
            gamma_rad: nav.gamma_rad,
            radius_m: radius,
            mass_kg: nav.mass_kg,
            q_pa: nav.q_pa,
            mu_m3_s2: planet.mu_m3_s2,
            omega_rad_s: planet.omega_rad_s,
        };
        let fm = ForceModel {
            aero: sample.aero,
            reference_area_m2: cfg.vehicle.reference_area_m2,
            ab_full_thrust_n: ab_full,
            rocket_thrust_n: rocket_thrust,
        };
        let limits = Limits {
            alpha_min_rad: law.alpha_min_rad,
            alpha_max_rad: law.alpha_max_rad,
            phi_min: law.phi_min,
        };
        let q_safe = if nav.q_pa > 1.0 { nav.q_pa } else { 1.0 };
        let q_dot_cmd = clamp(
            (design.q_cruise_pa - nav.q_pa) / law.tau_q_s,
            -law.q_dot_max_pa_s,
            law.q_dot_max_pa_s,
        );
        let qhold = QHold {
            q_dot_cmd_pa_s: q_dot_cmd,
            q_pa: q_safe,
            scale_height_m: nav.density_scale_height_m,
            speed_m_s: nav.speed_m_s,
            gamma_rad: nav.gamma_rad,
            tau_gamma_s: law.tau_gamma_s,
            gamma_max_rad: law.gamma_q_max_rad,
        };
        let alpha_prev = self.last.alpha_rad;
        let mut telemetry = Telemetry {
            q_dot_cmd_pa_s: q_dot_cmd,
            rocket_thrust_est_n: rocket_thrust,
            ..Telemetry::default()
        };
        let (alpha, phi, status, iterations, gdot_cmd, vdot_cmd) = match phase {
            Phase::InitialAscent => {
                let v_dot_cmd = 0.5
                    * nav.speed_m_s
                    * (q_dot_cmd / q_safe
                        + nav.speed_m_s * math::sin(nav.gamma_rad) / nav.density_scale_height_m);
                let s = law::solve_alpha_phi(
                    &fc,
                    &fm,
                    GammaRateCommand::Fixed(design.ascent_gamma_rate_rad_s),
                    v_dot_cmd,
                    (alpha_prev, self.phi_guess),
                    &limits,
                );
                (
                    s.alpha_rad,
                    s.phi,
                    s.status,
                    s.iterations,
                    s.gamma_dot_cmd_rad_s,
                    v_dot_cmd,
                )
            }
            Phase::Cruise => {
                let saturated = match engine {
                    AirBreather::Turboramjet => true,
                    AirBreather::RamScramjet => self.sj_saturated,
                    AirBreather::Off => true,
                };
                if saturated {
                    let s = law::solve_alpha(
                        &fc,
                        &fm,
                        GammaRateCommand::QHold(qhold),
                        1.0,
                        alpha_prev,
                        &limits,
                    );
                    (
                        s.alpha_rad,
                        1.0,
                        s.status,
                        s.iterations,
                        s.gamma_dot_cmd_rad_s,
                        s.rates.v_dot_m_s2,
                    )
                } else {
                    let s = law::solve_alpha_phi(
                        &fc,
                        &fm,
                        GammaRateCommand::QHold(qhold),
                        law.cruise_accel_m_s2,
                        (alpha_prev, self.phi_guess),
                        &limits,
                    );
                    if s.status == SolveStatus::PhiSaturated {
                        self.sj_saturated = true;
                    }
                    (
                        s.alpha_rad,
                        s.phi,
                        s.status,
                        s.iterations,
                        s.gamma_dot_cmd_rad_s,
                        law.cruise_accel_m_s2,
                    )
                }
            }
            Phase::PullUp => {
                let phi = if engine == AirBreather::Off { 0.0 } else { 1.0 };
                let s = law::solve_alpha(
                    &fc,
                    &fm,
                    GammaRateCommand::Fixed(design.pullup_gamma_rate_rad_s),
                    phi,
                    alpha_prev,
                    &limits,
                );
                (
                    s.alpha_rad,
                    phi,
                    s.status,
                    s.iterations,
                    s.gamma_dot_cmd_rad_s,
                    s.rates.v_dot_m_s2,
                )
            }
            Phase::OrbitInsertion => {
                let a = clamp(
                    self.pitch_hold_rad - nav.gamma_rad,
                    law.alpha_min_rad,
                    law.alpha_max_rad,
                );
                let st = if a == self.pitch_hold_rad - nav.gamma_rad {
                    SolveStatus::Converged
                } else {
                    SolveStatus::AlphaLimited
                };
                (a, 0.0, st, 0, 0.0, 0.0)
            }
            Phase::Coast => (
                clamp(0.0, law.alpha_min_rad, law.alpha_max_rad),
                0.0,
                SolveStatus::Converged,
                0,
                0.0,
                0.0,
            ),
        };
        match status {
            SolveStatus::Fallback => flags |= faults::SOLVE_FALLBACK,
            SolveStatus::AlphaLimited => flags |= faults::ALPHA_LIMITED,
            _ => {}
        }
        // Actuator limits (the solve already respects them; this is the last line of defence).
        let alpha = clamp(alpha, law.alpha_min_rad, law.alpha_max_rad);
        let phi = if engine == AirBreather::Off || phase >= Phase::OrbitInsertion {
            0.0
        } else {
            clamp(phi, law.phi_min, 1.0)
        };
        if phase <= Phase::Cruise {
            self.phi_guess = phi;
        }
        telemetry.gamma_dot_cmd_rad_s = if gdot_cmd.is_finite() { gdot_cmd } else { 0.0 };
        telemetry.v_dot_cmd_m_s2 = if vdot_cmd.is_finite() { vdot_cmd } else { 0.0 };
        telemetry.ab_thrust_est_n = phi * ab_full;
        telemetry.pitch_rad = alpha + nav.gamma_rad;
        telemetry.solve_iterations = iterations;
        telemetry.solve_status = match status {
            SolveStatus::Converged => 1,
            SolveStatus::PhiSaturated => 2,
            SolveStatus::PhiAtMinimum => 3,
            SolveStatus::AlphaLimited => 4,
            SolveStatus::Fallback => 5,
        };
        let ra = orbit::apogee_radius_m(
            nav.speed_m_s,
            nav.gamma_rad,
            radius,
            planet.omega_rad_s,
            planet.mu_m3_s2,
        );
        let apogee_alt = ra - planet.radius_m;
        telemetry.apogee_altitude_m = if apogee_alt.is_finite() {
            apogee_alt
        } else {
            1e12
        };
        let cmd = Command {
            tick: nav.tick,
            phase,
            alpha_rad: alpha,
            turboramjet_throttle: if engine == AirBreather::Turboramjet {
                phi
            } else {
                0.0
            },
            ramscramjet_throttle: if engine == AirBreather::RamScramjet {
                phi
            } else {
                0.0
            },
            rocket_on: rocket_on && phase != Phase::Coast,
            faults: flags,
            telemetry,
        };
        // Transitions (phase module docs), after the command.
        self.phase = match phase {
            Phase::InitialAscent
                if status == SolveStatus::PhiSaturated || nav.q_pa >= design.q_cruise_pa =>
            {
                Phase::Cruise
            }
            Phase::Cruise if nav.mach >= design.mach_pull => Phase::PullUp,
            Phase::PullUp if nav.q_pa < law.q_ab_min_pa || nav.mach > law.mach_ab_max => {
                self.pitch_hold_rad = alpha + nav.gamma_rad;
                Phase::OrbitInsertion
            }
            Phase::OrbitInsertion if apogee_alt >= law.target_orbit_altitude_m => Phase::Coast,
            p => p,
        };
        cmd
    }
}

#[cfg(test)]
mod tests;
