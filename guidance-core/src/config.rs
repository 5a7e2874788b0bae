//! The kernel's configuration: the nine design parameters, the onboard vehicle model, the law
//! parameters and the planet constants, their one validation, and the reference fixture.
//!
//! [`GuidanceConfig`] groups the four parts; [`GuidanceConfig::validate`] is the only place their
//! domains are checked (called once by [`Guidance::new`](crate::Guidance::new)), and a violation is
//! reported as a [`ConfigError`] naming the field and what was expected of it.
//!
//! Domains (all values must be finite):
//!
//! * strictly positive: q_cruise, γ̇_ascent + 1, M_pull, THR, ε, throat and inlet areas, S,
//!   F_vac, both C_T factors, τ_q, q̇_max, τ_γ, γ_q,max, M_switch, M_ab,max, target orbit
//!   altitude, coast exit altitude, guidance period, R_E, μ, g0;
//! * non-negative: γ̇_pull + 1, rocket exit area, q_ab,min, φ_min, τ_γ,track, τ_δ, ω;
//! * `alpha_min_rad < alpha_max_rad` and `phi_min < 1`.
//!
//! The design parameters are those of the seed paper's Table 1; the law parameters are
//! documented in `docs/model.md` (a mission's values come from its file, e.g.
//! `tables/reference_mission.toml`; [`LawParameters::REFERENCE`] is a kernel test fixture, not the
//! mission's); the planet constants are WGS-84 / EGM96 ([`crate::orbit`] holds the same values as
//! plain constants).

use crate::orbit::{EARTH_EQUATORIAL_RADIUS_M, G0_M_S2, MU_EARTH_M3_S2};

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
    /// Rocket ignition parameter THR: air-breathing thrust-to-weight, percent ([`crate::schedule`]).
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
    /// *Effective* rocket exit area η_F·A_e, m²: the nozzle thrust-efficiency factor η_F [-]
    /// times the geometric exit area A_e = ε·A_t, m². It is the area of the ambient-pressure
    /// correction of the onboard estimate `T_rk = max(F_vac − p·η_F·A_e, 0)`, so that estimate
    /// matches the host plant's rocket; the host passes `thrust_efficiency × exit_area_m2`
    /// (`host_sim::mission::evaluate::flight_setup`).
    pub rocket_exit_area_m2: f64,
    /// Calibration factor on the turboramjet C_T table [-].
    pub turboramjet_ct_factor: f64,
    /// Calibration factor on the ram/scramjet C_T table [-].
    pub ramscramjet_ct_factor: f64,
    /// Zero-lift drag coefficient increment of the coast configuration on S [-]: the host's
    /// coast drag beyond the aero table (e.g. the residual drag of closed inlets), added to the
    /// aero table's cd0 by the coast predictor ([`crate::coast::predict`]) so that it flies the
    /// same drag as the plant. Zero with today's plant, which flies the aero table alone (the
    /// host passes 0).
    pub coast_cd0_increment: f64,
}

/// The ram/scramjet throttle law of the cruise (phase 2 after the Mach-3 switch; module docs of
/// [`crate::guidance`], "cruise").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum CruiseThrottle {
    /// The paper's cruise: the ram/scramjet keeps the acceleration the turboramjet had at the
    /// switch (a bumpless handover), its throttle rising until it saturates at 1; never above
    /// the effective-specific-impulse optimum.
    #[default]
    Handover,
    /// The fuel-optimal throttle: φ maximizes the effective specific impulse Isp(φ)·(1 − D/T)
    /// on every step (Heiser & Pratt §2.4.3).
    MaxEffectiveIsp,
}

impl CruiseThrottle {
    /// The law as a number for the configuration blob: 0 handover, 1 max effective Isp [-].
    pub fn code(self) -> f64 {
        match self {
            CruiseThrottle::Handover => 0.0,
            CruiseThrottle::MaxEffectiveIsp => 1.0,
        }
    }
    /// The law from [`CruiseThrottle::code`]; `None` for any other value.
    pub fn from_code(code: f64) -> Option<Self> {
        if code == 0.0 {
            Some(CruiseThrottle::Handover)
        } else if code == 1.0 {
            Some(CruiseThrottle::MaxEffectiveIsp)
        } else {
            None
        }
    }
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
    /// The cruise's ram/scramjet throttle law.
    pub cruise_throttle: CruiseThrottle,
    /// Target circular orbit altitude, m.
    pub target_orbit_altitude_m: f64,
    /// Top of the sensible atmosphere, m: the onboard coast predictor ([`crate::coast`])
    /// integrates the unpowered flight with drag up to it, Kepler takes over above.
    pub coast_exit_altitude_m: f64,
    /// Guidance period (one tick of [`crate::NavInput::tick`]), s: the time base of the
    /// flight-path-angle reference of the γ tracking (`tau_gamma_track_s`).
    pub guidance_period_s: f64,
    /// Time constant of the flight-path-angle **tracking** in the initial ascent and the pull-up,
    /// s; 0 = the paper's open-loop laws. With τ > 0 those phases command
    /// `γ̇_c = γ̇_design + clamp((γ_ref − γ)/τ, ±γ_q,max/τ)`, `γ_ref = γ_entry + γ̇_design·(k −
    /// k_entry)·Δt` latched on the phase's first accepted input ([`crate::guidance`] module docs;
    /// docs/model.md, "Flight-path tracking").
    pub tau_gamma_track_s: f64,
    /// Time constant of the onboard estimate δ̂ of the model's γ̇ error in phases 1–3, s; 0 = no
    /// estimate (the paper's laws). With τ_δ > 0 every step updates
    /// `δ̂ ← δ̂ + min(Δt/τ_δ, 1)·((γ_k − γ_{k−1})/Δt − γ̇_model,k−1 − δ̂)` (γ̇_model,k−1 the model's
    /// γ̇ at the previous command), bounded by ±γ_q,max/τ_γ, and the laws command the model
    /// `γ̇_desired − δ̂` ([`crate::guidance`] module docs; docs/model.md, "Flight-path tracking").
    pub tau_gamma_dot_bias_s: f64,
    /// Propellant-utilization gain g₊ of the tank-aware pull-up (point C) when the LH2 burned is
    /// below the nominal (the pull-up moves later) [-]. With g₊ or g₋ > 0 point C is at
    /// `M_pull + clamp(−g·(F − F_ref(M))/s, ±ΔM_max)`, g = g₊ for a later and g₋ for an earlier
    /// pull-up, F the LH2 burned so far as a fraction of the first navigated mass
    /// ([`crate::pu`]; docs/model.md, "Propellant utilization"); both 0 = the pull-up at M_pull.
    #[cfg_attr(feature = "serde", serde(default))]
    pub pu_gain_late: f64,
    /// PU gain g₋ when the LH2 burned is above the nominal (the pull-up moves earlier) [-].
    #[cfg_attr(feature = "serde", serde(default))]
    pub pu_gain_early: f64,
    /// F_C: the nominal flight's LH2 burned at M_pull, fraction of the initial mass [-] (PU).
    #[cfg_attr(feature = "serde", serde(default))]
    pub pu_lh2_fraction_at_pull: f64,
    /// s: the nominal flight's LH2 burned per Mach in the late cruise, fraction of the initial
    /// mass [1/Mach] (PU; must be > 0 when a PU gain is > 0).
    #[cfg_attr(feature = "serde", serde(default))]
    pub pu_lh2_fraction_per_mach: f64,
    /// ΔM_max: largest PU shift of the pull-up Mach [-].
    #[cfg_attr(feature = "serde", serde(default))]
    pub pu_mach_shift_max: f64,
    /// Time constant of the onboard estimate ε̂ of the model's V̇ error in the cruise, s; 0 = no
    /// estimate (the paper's open-loop handover). With τ_v > 0 every cruise step updates
    /// `ε̂ ← ε̂ + min(Δt/τ_v, 1)·((V_k − V_{k−1})/Δt − V̇_model,k−1 − ε̂)`, bounded by
    /// ±[`crate::guidance`]'s `V_DOT_BIAS_MAX_M_S2`, and the ram/scramjet's handover cruise asks
    /// the model for `a_h − ε̂`, so the vehicle's real acceleration holds a_h
    /// ([`crate::guidance`] module docs; docs/model.md, "Acceleration feedback").
    #[cfg_attr(feature = "serde", serde(default))]
    pub tau_v_dot_bias_s: f64,
    /// Floor of the insertion's pitch hold, rad; 0 = none (the paper's pitch latched at point E).
    /// With θ_min > 0 the constant-pitch phase holds `max(θ_E, θ_min)`: a point E that comes late
    /// (the air-breather ran on in dense air) latches a flat pitch, and the rocket then reaches
    /// orbital speed low in the air, where the cut-off's drag-loss prediction is least accurate
    /// (docs/model.md, "Insertion pitch floor").
    #[cfg_attr(feature = "serde", serde(default))]
    pub pitch_hold_min_rad: f64,
    /// Exponent n of the handover cruise's acceleration after the switch, V̇_c = a_h·(M/M_sw)^n
    /// [-]: 0 = the turboramjet's acceleration at the switch held (the default), 2 = the
    /// acceleration that holds q at the switch's flight-path angle in an isothermal layer
    /// (docs/model.md, "The cruise throttle").
    #[cfg_attr(feature = "serde", serde(default))]
    pub cruise_accel_mach_exponent: f64,
}

impl LawParameters {
    /// A fixed set of law constants for the kernel's tests, parity pins and benchmark (through
    /// [`crate::reference::config`]); **not** the reference mission's `[law]` section. The
    /// mission (`tables/reference_mission.toml`, read by the host) flies τ_q = 100 s,
    /// q̇_max = 300 Pa/s, γ_q,max = 20° and q_ab,min = 60 kPa, where this
    /// fixture has τ_q = 60 s, q̇_max = 1000 Pa/s, γ_q,max = 0.35 rad and
    /// q_ab,min = 10 kPa (τ_γ, M_switch, M_ab,max, the α limits −5°/15°, φ_min and the 400 km
    /// target agree; the fixture keeps the open-loop laws, τ_γ,track = 0 and τ_δ = 0, where the
    /// mission tracks γ and estimates the γ̇ error). The pinned kernel tests depend on these values; do not change them.
    pub const REFERENCE: LawParameters = LawParameters {
        tau_q_s: 60.0,
        q_dot_max_pa_s: 1_000.0,
        tau_gamma_s: 20.0,
        gamma_q_max_rad: 0.35,
        mach_switch: 3.0,
        q_ab_min_pa: 10_000.0,
        mach_ab_max: 24.0,
        alpha_min_rad: -0.087_266_462_599_716_48,
        alpha_max_rad: 0.261_799_387_799_149_4,
        phi_min: 0.0,
        cruise_throttle: CruiseThrottle::Handover,
        target_orbit_altitude_m: 400_000.0,
        coast_exit_altitude_m: 120_000.0,
        guidance_period_s: 0.2,
        tau_gamma_track_s: 0.0,
        tau_gamma_dot_bias_s: 0.0,
        pu_gain_late: 0.0,
        pu_gain_early: 0.0,
        pu_lh2_fraction_at_pull: 0.0,
        pu_lh2_fraction_per_mach: 0.0,
        pu_mach_shift_max: 0.0,
        tau_v_dot_bias_s: 0.0,
        pitch_hold_min_rad: 0.0,
        cruise_accel_mach_exponent: 0.0,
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
    /// WGS-84 equatorial radius, EGM96 μ, sidereal rotation rate, standard g0 (the first, second
    /// and fourth are [`crate::orbit`]'s constants, so the two homes cannot drift apart).
    pub const EARTH: Planet = Planet {
        radius_m: EARTH_EQUATORIAL_RADIUS_M,
        mu_m3_s2: MU_EARTH_M3_S2,
        omega_rad_s: 7.292_115e-5,
        g0_m_s2: G0_M_S2,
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
        let pos: [(&'static str, f64); 24] = [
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
            ("coast_exit_altitude_m", l.coast_exit_altitude_m),
            ("guidance_period_s", l.guidance_period_s),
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
        let nonneg: [(&'static str, f64); 16] = [
            ("pullup_gamma_rate_rad_s", d.pullup_gamma_rate_rad_s + 1.0),
            ("rocket_exit_area_m2", v.rocket_exit_area_m2),
            ("coast_cd0_increment", v.coast_cd0_increment),
            ("q_ab_min_pa", l.q_ab_min_pa),
            ("phi_min", l.phi_min),
            ("tau_gamma_track_s", l.tau_gamma_track_s),
            ("tau_gamma_dot_bias_s", l.tau_gamma_dot_bias_s),
            ("pu_gain_late", l.pu_gain_late),
            ("pu_gain_early", l.pu_gain_early),
            ("pu_lh2_fraction_at_pull", l.pu_lh2_fraction_at_pull),
            ("pu_lh2_fraction_per_mach", l.pu_lh2_fraction_per_mach),
            ("pu_mach_shift_max", l.pu_mach_shift_max),
            ("tau_v_dot_bias_s", l.tau_v_dot_bias_s),
            ("pitch_hold_min_rad", l.pitch_hold_min_rad),
            ("cruise_accel_mach_exponent", l.cruise_accel_mach_exponent),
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
        if (l.pu_gain_late > 0.0 || l.pu_gain_early > 0.0) && !(l.pu_lh2_fraction_per_mach > 0.0) {
            return Err(ConfigError {
                field: "pu_lh2_fraction_per_mach",
                expected: "a number > 0 when a PU gain is > 0",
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
