//! One Monte Carlo sample: its draws (a pure function of the campaign seed, the sample index
//! and the dispersions), the dispersed flight, and its outcome.
//!
//! # Draws
//!
//! With `key = rng::sample_key(seed, index)`, every dispersion named `n` draws from its own
//! stream `rng::stream_id(n)` (docs of [`crate::montecarlo::rng`]), so a sample's draws depend
//! only on (seed, index, dispersions):
//!
//! ```text
//! scalar:       x = mean + (3σ/3)·N₀                (normal)   or  mean + 3σ·(2U₀ − 1)   (uniform)
//! Mach modes:   a_j = (3σ/3)·sqrt(2/K)·N_j,  ψ_j = 2π·U_j(n.phase)           j = 1..K
//! profile:      b = sqrt(f_b)·N₀,  c_j = sqrt((1 − f_b)·2/K)·N_j,  ψ_j = 2π·U_j(n.phase)
//! wind:         w = (3σ/3)·N₀,  h_j = h_min + (h_max − h_min)·U₀(wind.altitude)
//! navigation:   bias_f = (3σ_b/3)·N₀(navigation.f.bias),  σ_noise,f = 3σ_n/3,
//!               noise key = rng::bits(key, stream_id("navigation.noise"), 0)
//! ```
//!
//! # Outcome
//!
//! After the dispersed flight to the coast exit (120 km), the osculating orbit gives the apogee
//! radius r_a and the angular momentum h. The correction to the 400 km circular target orbit
//! (radius r_t) is two impulses, at apogee then at the opposite apsis:
//!
//! ```text
//! v_a = h/r_a,  Δv₁ = |sqrt(2μ·r_t/(r_a(r_a + r_t))) − v_a|,  Δv₂ = |sqrt(μ/r_t) − sqrt(2μ·r_a/(r_t(r_a + r_t)))|
//! m_corr = rocket propellant of Δv₁ from the exit mass, then of Δv₂ (truth vacuum Isp)
//! loaded_k = m_k,nominal·(1 + r)·(1 + δ_loading)          k = LH2, LOX (the sized tanks' load)
//! margin_k = loaded_k − m_k used to the coast exit − m_corr·share_k   (share by the mixture ratio)
//! margin = margin_LH2 + margin_LOX,  margin/reserve = min_k margin_k/(r·m_k,nominal)
//! ```
//!
//! The plant flies with those tanks ([`crate::mission::flight::Tanks`]): a tank that runs dry
//! before burnout ends the flight (`tank_dry`).
//!
//! (r_a = r_t gives Δv₂ = 0 and Δv₁ = the circularization burn.) A sample **succeeds** when the
//! flight reaches the coast exit, the orbit closes, both margins are ≥ 0 and the peaks of q, n and
//! |α| are within the mission's `[limits]`; otherwise its failure class is the first that
//! applies of: the flight's failure reason (`tank_dry` among them), `orbit_not_closed`, `propellant_short`, `q_limit`,
//! `load_limit`, `alpha_limit`.

use crate::math;
use crate::mission::config::Mission;
use crate::mission::flight::{
    ActuatorResponse, FlightDispersion, FlightSetup, NavErrors, Sample, Trajectory, NAV_FIELDS,
};
use crate::montecarlo::dispersions::{Dispersions, Distribution, Profile, Scalar};
use crate::montecarlo::rng;
use crate::physics::insertion::{apogee_to_circular_dv_m_s, osculating, rocket_propellant_kg};
use crate::physics::truth::{AltitudeProfile, Mode, Modes, TruthDispersion, WindProfile, MODES};
use guidance_core::Planet;
use serde::Serialize;

/// The values drawn for one sample, by dotted name (sorted on output).
pub type Drawn = Vec<(String, f64)>;

fn scalar(key: u64, name: &str, s: &Scalar) -> f64 {
    let stream = rng::stream_id(name);
    match s.distribution {
        Distribution::Normal => s.mean + s.three_sigma / 3.0 * rng::normal(key, stream, 0),
        Distribution::Uniform => {
            s.mean + s.three_sigma * (2.0 * rng::uniform(key, stream, 0) - 1.0)
        }
    }
}

fn modes(key: u64, name: &str, amplitude_scale: f64, wavelengths: &[f64]) -> Modes {
    let stream = rng::stream_id(name);
    let phase_stream = rng::stream_id(&format!("{name}.phase"));
    let k = wavelengths.len().clamp(1, MODES) as f64;
    let mut out = Modes::ZERO;
    for (j, (m, &lambda)) in out.modes.iter_mut().zip(wavelengths).enumerate() {
        let j = j as u64 + 1;
        *m = Mode {
            amplitude: amplitude_scale * math::sqrt(2.0 / k) * rng::normal(key, stream, j),
            wavelength: lambda,
            phase_rad: 2.0 * core::f64::consts::PI * rng::uniform(key, phase_stream, j),
        };
    }
    out
}

fn profile(key: u64, name: &str, p: &Profile) -> AltitudeProfile {
    let sigma0 = p.three_sigma / 3.0;
    let sigma1 = p.three_sigma_top / 3.0;
    if sigma0 == 0.0 && sigma1 == 0.0 {
        return AltitudeProfile::ZERO;
    }
    let stream = rng::stream_id(name);
    AltitudeProfile {
        sigma_sea_level: sigma0,
        sigma_top: sigma1,
        top_altitude_m: p.top_altitude_m,
        bias: math::sqrt(p.bias_fraction) * rng::normal(key, stream, 0),
        modes: modes(
            key,
            name,
            math::sqrt(1.0 - p.bias_fraction),
            &p.wavelengths_m,
        ),
    }
}

/// Everything drawn for one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// The flight dispersions (plant truth, navigation, actuators).
    pub flight: FlightDispersion,
    /// Initial altitude offset, m.
    pub altitude_offset_m: f64,
    /// Initial speed offset, m/s.
    pub speed_offset_m_s: f64,
    /// Initial flight-path angle offset, deg.
    pub gamma_offset_deg: f64,
    /// TOGW relative offset [-].
    pub togw_offset: f64,
    /// Propellant loading relative offset [-].
    pub loading_offset: f64,
    /// The drawn values by name (for the sample's JSON line).
    pub drawn: Drawn,
}

/// The draws of sample `index` of a campaign with `seed` (module docs).
pub fn draw(d: &Dispersions, seed: u64, index: u64) -> Draw {
    let key = rng::sample_key(seed, index);
    let mut drawn: Drawn = Vec::new();
    let mut x = std::collections::BTreeMap::new();
    for (name, s) in d.all_scalars() {
        let v = scalar(key, name, s);
        x.insert(name, v);
        drawn.push((name.to_string(), v));
    }
    let get = |n: &str| x.get(n).copied().unwrap_or(0.0);
    let cl_mach = if d.aero.cl_mach.three_sigma == 0.0 {
        Modes::ZERO
    } else {
        modes(
            key,
            "aero.cl_mach",
            d.aero.cl_mach.three_sigma / 3.0,
            &d.aero.cl_mach.wavelengths_mach,
        )
    };
    let cd_mach = if d.aero.cd_mach.three_sigma == 0.0 {
        Modes::ZERO
    } else {
        modes(
            key,
            "aero.cd_mach",
            d.aero.cd_mach.three_sigma / 3.0,
            &d.aero.cd_mach.wavelengths_mach,
        )
    };
    let density = profile(key, "atmosphere.density", &d.atmosphere.density);
    let temperature = profile(key, "atmosphere.temperature", &d.atmosphere.temperature);
    let w = &d.wind;
    let wind = if w.three_sigma == 0.0 {
        WindProfile::ZERO
    } else {
        WindProfile {
            peak_m_s: w.three_sigma / 3.0 * rng::normal(key, rng::stream_id("wind"), 0),
            peak_altitude_m: w.altitude_min_m
                + (w.altitude_max_m - w.altitude_min_m)
                    * rng::uniform(key, rng::stream_id("wind.altitude"), 0),
            width_m: w.width_m,
        }
    };
    let truth = TruthDispersion {
        cl_factor: 1.0 + get("aero.cl"),
        cd_factor: 1.0 + get("aero.cd"),
        cl_mach,
        cd_mach,
        turboramjet_thrust_factor: 1.0 + get("propulsion.turboramjet_thrust"),
        turboramjet_isp_factor: 1.0 + get("propulsion.turboramjet_isp"),
        ramscramjet_thrust_factor: 1.0 + get("propulsion.ramscramjet_thrust"),
        ramscramjet_isp_factor: 1.0 + get("propulsion.ramscramjet_isp"),
        rocket_thrust_factor: 1.0 + get("propulsion.rocket_thrust"),
        rocket_isp_factor: 1.0 + get("propulsion.rocket_isp"),
        density,
        temperature,
        wind,
    };
    let mut nav = NavErrors {
        key: rng::bits(key, rng::stream_id("navigation.noise"), 0),
        ..NavErrors::default()
    };
    for (i, (field, e)) in NAV_FIELDS.iter().zip(d.navigation.entries()).enumerate() {
        let name = format!("navigation.{field}.bias");
        nav.bias[i] = e.bias_three_sigma / 3.0 * rng::normal(key, rng::stream_id(&name), 0);
        nav.noise_sigma[i] = e.noise_three_sigma / 3.0;
        drawn.push((name, nav.bias[i]));
    }
    let actuator = ActuatorResponse {
        alpha_lag_s: get("actuator.alpha_lag_s").max(0.0),
        throttle_bias: get("actuator.throttle_bias"),
        switch_delay_s: get("actuator.engine_switch_delay_s").max(0.0),
    };
    // Derived values that drive the outcome (for the scatter plots and the worst-case tables).
    drawn.push((
        "atmosphere.density_at_30km".into(),
        truth.density.value_slope(30_000.0).0,
    ));
    drawn.push((
        "atmosphere.temperature_at_30km".into(),
        truth.temperature.value_slope(30_000.0).0,
    ));
    drawn.push(("wind.peak_m_s".into(), wind.peak_m_s));
    drawn.push(("wind.peak_altitude_m".into(), wind.peak_altitude_m));
    drawn.sort_by(|a, b| a.0.cmp(&b.0));
    Draw {
        flight: FlightDispersion {
            truth,
            nav,
            actuator,
            // The tanks come from the campaign's nominal budget (Campaign::fly).
            tanks: None,
        },
        altitude_offset_m: get("initial.altitude_m"),
        speed_offset_m_s: get("initial.speed_m_s"),
        gamma_offset_deg: get("initial.gamma_deg"),
        togw_offset: get("mass.togw"),
        loading_offset: get("mass.propellant_loading"),
        drawn,
    }
}

/// The flight setup of a sample: the nominal setup with the truth initial state and mass
/// dispersed. The kernel's configuration and tables are the nominal ones, untouched.
pub fn dispersed_setup(nominal: &FlightSetup, draw: &Draw, record: bool) -> FlightSetup {
    FlightSetup {
        h0_m: nominal.h0_m + draw.altitude_offset_m,
        v0_m_s: nominal.v0_m_s + draw.speed_offset_m_s,
        gamma0_rad: nominal.gamma0_rad + draw.gamma_offset_deg.to_radians(),
        togw_kg: nominal.togw_kg * (1.0 + draw.togw_offset),
        record,
        ..nominal.clone()
    }
}

/// Event times of a sample, s (None: did not happen).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Events {
    /// Turboramjet → ram/scramjet switch.
    pub engine_switch_s: Option<f64>,
    /// Pull-up start.
    pub pull_up_start_s: Option<f64>,
    /// Rocket ignition.
    pub rocket_ignition_s: Option<f64>,
    /// Air-breathing shutdown.
    pub airbreathing_shutdown_s: Option<f64>,
    /// Burnout (engine cut-off).
    pub burnout_s: Option<f64>,
    /// Coast exit altitude reached.
    pub coast_exit_s: Option<f64>,
}

/// A peak and its limit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// Peak value.
    pub peak: f64,
    /// Limit (`[limits]`).
    pub limit: f64,
}

impl Peak {
    /// True when the peak is above its limit (or not a number).
    pub fn exceeded(&self) -> bool {
        self.peak.is_nan() || self.peak > self.limit
    }
}

/// One sample's outcome: the JSON line of `samples.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    /// Sample index.
    pub index: u64,
    /// True when the sample succeeded (module docs).
    pub success: bool,
    /// Failure class (None on success).
    pub failure_class: Option<String>,
    /// Where the flight failed, if it did.
    pub failure_phase: Option<&'static str>,
    /// Apogee after the coast, km (None if the orbit did not close).
    pub apogee_km: Option<f64>,
    /// Apogee − target altitude, km.
    pub apogee_error_km: Option<f64>,
    /// Perigee of the transfer orbit, km.
    pub perigee_km: Option<f64>,
    /// Correction Δv to the target circular orbit, m/s.
    pub correction_dv_m_s: Option<f64>,
    /// Propellant of the correction, kg.
    pub correction_propellant_kg: Option<f64>,
    /// Propellant used up to the coast exit (or the failure), kg.
    pub propellant_used_kg: f64,
    /// LH2 used, kg.
    pub lh2_used_kg: f64,
    /// LOX used, kg.
    pub lox_used_kg: f64,
    /// Propellant loaded, kg.
    pub propellant_loaded_kg: f64,
    /// LH2 + LOX margins, loaded − used − correction, kg (None if the orbit did not close).
    pub propellant_margin_kg: Option<f64>,
    /// LH2 margin, kg.
    pub lh2_margin_kg: Option<f64>,
    /// LOX margin, kg.
    pub lox_margin_kg: Option<f64>,
    /// The smaller margin over its nominal reserve [-] (1 = the reserves untouched).
    pub margin_over_reserve: Option<f64>,
    /// Peak dynamic pressure, Pa.
    pub q_pa: Peak,
    /// Peak load factor [-].
    pub load_factor: Peak,
    /// Peak |α|, deg.
    pub alpha_deg: Peak,
    /// Event times.
    pub events: Events,
    /// Guidance steps.
    pub guidance_steps: u64,
    /// Kernel fault flags seen (OR over the flight, hex).
    pub faults_seen: String,
    /// Trajectory digest (kernel inputs and commands).
    pub digest: String,
    /// The drawn values by name.
    pub drawn: serde_json::Map<String, serde_json::Value>,
}

fn opt(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The nominal design's propellant budget the samples fly with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Budget {
    /// Nominal propellant used (atmospheric + circularization), kg.
    pub propellant_kg: f64,
    /// Nominal reserve, kg.
    pub reserve_kg: f64,
    /// Nominal LH2 used, kg.
    pub lh2_kg: f64,
    /// Nominal LOX used, kg.
    pub lox_kg: f64,
    /// LH2 tank's reserve fraction r [-].
    pub reserve_fraction: f64,
    /// LOX tank's reserve fraction [-] (= `reserve_fraction` unless the mission sets
    /// `propellant.lox_reserve_fraction`).
    pub lox_reserve_fraction: f64,
}

impl Budget {
    /// The tanks loaded for a propellant-loading offset `loading` [-].
    pub fn tanks(&self, loading: f64) -> crate::mission::flight::Tanks {
        crate::mission::flight::Tanks {
            lh2_kg: self.lh2_kg * ((1.0 + self.reserve_fraction) * (1.0 + loading)),
            lox_kg: self.lox_kg * ((1.0 + self.lox_reserve_fraction) * (1.0 + loading)),
        }
    }
}

/// The outcome of a flown sample (module docs).
pub fn outcome(
    mission: &Mission,
    setup: &FlightSetup,
    budget: &Budget,
    index: u64,
    draw: &Draw,
    traj: &Trajectory,
) -> Outcome {
    let planet = Planet::EARTH;
    let limits = &mission.limits;
    let y = &traj.state;
    let used = y.lh2_used_kg + y.lox_used_kg;
    let tanks = budget.tanks(draw.loading_offset);
    let loaded = tanks.lh2_kg + tanks.lox_kg;
    let of = mission.rocket.mixture_ratio;
    let target_r = planet.radius_m + mission.mission.target_orbit_altitude_m;
    let orbit = if traj.failure.is_none() {
        let r = planet.radius_m + y.altitude_m;
        let vr = y.speed_m_s * math::sin(y.gamma_rad);
        let vt = y.speed_m_s * math::cos(y.gamma_rad) + planet.omega_rad_s * r;
        osculating(r, vr, vt, planet.mu_m3_s2).ok()
    } else {
        None
    };
    let isp = setup.vehicle.rocket.vacuum_isp_s * draw.flight.truth.rocket_isp_factor;
    let correction = orbit.map(|o| {
        let (dv1, dv2) = apogee_to_circular_dv_m_s(&o, target_r, planet.mu_m3_s2);
        let (dv1, dv2) = (dv1.abs(), dv2.abs());
        let m1 = rocket_propellant_kg(y.mass_kg, dv1, isp);
        let m2 = rocket_propellant_kg(y.mass_kg - m1, dv2, isp);
        (dv1 + dv2, m1 + m2, o)
    });
    let margins = correction.map(|(_, m, _)| {
        (
            tanks.lh2_kg - y.lh2_used_kg - m / (1.0 + of),
            tanks.lox_kg - y.lox_used_kg - m * of / (1.0 + of),
        )
    });
    let margin = margins.map(|(a, b)| a + b);
    let (r, r_lox) = (budget.reserve_fraction, budget.lox_reserve_fraction);
    let over_reserve = margins.map(|(a, b)| {
        let ra = if budget.lh2_kg > 0.0 {
            a / (r * budget.lh2_kg)
        } else {
            0.0
        };
        let rb = if budget.lox_kg > 0.0 {
            b / (r_lox * budget.lox_kg)
        } else {
            0.0
        };
        ra.min(rb)
    });
    let q = Peak {
        peak: traj.max_q_pa,
        limit: limits.max_dynamic_pressure_pa,
    };
    let n = Peak {
        peak: traj.max_load_factor,
        limit: limits.max_load_factor,
    };
    let a = Peak {
        peak: traj.max_alpha_rad.to_degrees(),
        limit: limits.max_alpha_deg,
    };
    let class: Option<String> = if let Some(f) = traj.failure {
        Some(
            serde_json::to_value(f.reason)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_else(|| "failed".into()),
        )
    } else if correction.is_none() {
        Some("orbit_not_closed".into())
    } else if margins.is_some_and(|(a, b)| a.is_nan() || b.is_nan() || a < 0.0 || b < 0.0) {
        Some("propellant_short".into())
    } else if q.exceeded() {
        Some("q_limit".into())
    } else if n.exceeded() {
        Some("load_limit".into())
    } else if a.exceeded() {
        Some("alpha_limit".into())
    } else {
        None
    };
    let mut drawn = serde_json::Map::new();
    for (k, v) in &draw.drawn {
        drawn.insert(k.clone(), serde_json::json!(v));
    }
    let apogee_m = correction.map(|(_, _, o)| o.apogee_radius_m - planet.radius_m);
    Outcome {
        index,
        success: class.is_none(),
        failure_class: class,
        failure_phase: traj.failure.map(|f| f.phase),
        apogee_km: apogee_m.map(|a| a / 1000.0),
        apogee_error_km: apogee_m.map(|a| (a - mission.mission.target_orbit_altitude_m) / 1000.0),
        perigee_km: correction.map(|(_, _, o)| (o.perigee_radius_m - planet.radius_m) / 1000.0),
        correction_dv_m_s: correction.map(|c| c.0),
        correction_propellant_kg: correction.map(|c| c.1),
        propellant_used_kg: used,
        lh2_used_kg: y.lh2_used_kg,
        lox_used_kg: y.lox_used_kg,
        propellant_loaded_kg: loaded,
        propellant_margin_kg: margin,
        lh2_margin_kg: margins.map(|m| m.0),
        lox_margin_kg: margins.map(|m| m.1),
        margin_over_reserve: over_reserve,
        q_pa: q,
        load_factor: n,
        alpha_deg: a,
        events: Events {
            engine_switch_s: opt(traj.switch_time_s),
            pull_up_start_s: opt(traj.pull_up_start_s),
            rocket_ignition_s: opt(traj.rocket_ignition_s),
            airbreathing_shutdown_s: opt(traj.ab_shutdown_s),
            burnout_s: traj.burnout_q_pa.is_finite().then_some(traj.burnout_time_s),
            coast_exit_s: opt(traj.coast_exit_time_s),
        },
        guidance_steps: traj.steps,
        faults_seen: format!("{:08x}", traj.faults_seen.bits()),
        digest: traj.digest.hex(),
        drawn,
    }
}

/// A re-flown sample with its trajectory samples.
#[derive(Debug, Clone)]
pub struct Flown {
    /// The outcome.
    pub outcome: Outcome,
    /// The recorded trajectory (empty unless recorded).
    pub samples: Vec<Sample>,
}
