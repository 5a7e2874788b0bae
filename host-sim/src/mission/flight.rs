//! The flight loop: the plant ([`crate::physics::plant`]) flown against the guidance kernel.
//!
//! # Integration
//!
//! Fixed-step classical RK4 ([`Plant::rk4`]) with step Δt = the guidance period; the kernel is
//! called once per tick (integer tick counter, time = tick·Δt) and its command is held over the
//! step, as flight software runs. The kernel sees navigation and air data (US76 at the true
//! altitude); the plant flies the [`TruthVehicle`], never the kernel's model of it.
//!
//! A time-tagged command (an engine or phase event, [`Command::time_tag_periods`] τ > 0,
//! `guidance_core::phase` "Time-tagged events") is flown from `(tick + τ)·Δt`: the step is two
//! RK4 steps, the previous flown command over τ·Δt and the new one over (1 − τ)·Δt (`advance`);
//! the event times reported (engine switch, pull-up, ignition, air-breathing shutdown) are the
//! tagged times, and the propellant of the held part is booked to the previous command's phase.
//!
//! # Burnout
//!
//! In any step with the rocket on (pull-up after THR, orbit insertion) burnout is located within
//! the step with the kernel's own cut-off predicate, [`guidance_core::coast::CoastPredictor::cutoff`]
//! (vacuum apogee and the onboard post-drag apogee of the sliced predictor's Δ model at or above
//! the target), on a mirror of the kernel's predictor state: the flight loop advances its own
//! `CoastPredictor` with the kernel's input on every step the kernel advances its own (an armed,
//! accepted step), so it holds the kernel's bits, in process or behind a link. When the predicate
//! holds at the step's end (tick k + 1), the step fraction f ∈ (0, 1] where it starts to hold (at
//! the fractional tick k + f) is bracketed to 2⁻⁴⁰ (what 40 bisections give) by the Illinois
//! method on the predicate's margin `min(h_a,vac, h_a,pred) − h_target` (bisection where a margin
//! is not finite; at most 60 margins, typically about 10; each a fresh RK4 step of length f·Δt
//! from the step's start and a closed form). The engines are then off for
//! good (the plant latches the cut-off: every later command is flown with zero throttles and the
//! rocket off) and the rest of the step is coasted. The kernel confirms the cut-off on the next
//! tick ([`guidance_core::coast::Cutoff::confirmed`]) and flies its coast attitude. A cut-off the
//! kernel decides at tick level (its Coast command) latches the plant at the tick.
//!
//! # Atmospheric coast
//!
//! After burnout the plant keeps integrating (RK4 at the guidance period, engines off, the kernel's
//! coast attitude α = 0) with drag and lift through the US76 atmosphere, until the vehicle reaches
//! the coast exit altitude (`[mission] coast_exit_altitude_m`, 120 km): the flight ends there and
//! the Kepler insertion takes over. The velocity lost to drag on the way is
//! `Δv_eff(burnout) − Δv_eff(exit) = ∫D/m dt` (thrust is zero). If the vehicle falls back (its
//! Kepler apogee drops below the exit altitude before it gets there; a descending burnout coasts on
//! through perigee), the flight fails with [`FailureReason::CoastFellBack`] (or crashes).
//!
//! # Dispersed flights (Monte Carlo)
//!
//! [`fly_dispersed`] flies the same loop with a [`FlightDispersion`]: the plant flies the
//! dispersed truth ([`crate::physics::truth`]); the kernel is handed navigation built from the
//! truth air with [`NavErrors`] (bias + white noise per field) and its commands pass through the
//! [`ActuatorResponse`] (first-order α lag, throttle bias, ram/scramjet ignition delay) before
//! the plant flies them; with [`Tanks`] a flight whose loaded LH2 or LOX is used up before
//! burnout ends with [`FailureReason::TankDry`] (checked at the start of each step, so the last
//! step may overdraw by one step's flow). Burnout is located on the cut-off margin of the kernel's
//! (dispersed) input, with the navigation errors of the step's tick. The kernel's configuration and tables are the nominal ones
//! ([`FlightSetup::guidance`], [`FlightSetup::tables`]) and are never changed. With `None` the
//! loop is exactly the nominal one.
//!
//! Crash (h < 0), stall (V < 30 m/s), non-finite state, propellant exhausted and time limit end
//! the run as a [`Failure`] with its reason and time.

use crate::mission::digest::TrajectoryDigest;
use crate::physics::atmosphere::{us76, AirState};
use crate::physics::plant::{apogee_altitude_m, AlphaTrig, Plant, PlantState, TruthVehicle};
use crate::physics::truth::{TruthDispersion, TruthModel};
use guidance_core::coast;
use guidance_core::model::OnboardTables;
use guidance_core::{Command, Guidance, GuidanceConfig, NavInput, Phase, Planet};
use serde::Serialize;

/// Stall speed floor, m/s.
pub const STALL_SPEED_M_S: f64 = 30.0;

/// Everything a flight needs besides the kernel.
#[derive(Debug, Clone)]
pub struct FlightSetup {
    /// Flight-software (kernel) configuration; the plant never reads it.
    pub guidance: GuidanceConfig,
    /// Truth tables (calibrated), also given to the kernel.
    pub tables: OnboardTables,
    /// The truth vehicle the plant flies (reference area, inlet areas, rocket).
    pub vehicle: TruthVehicle,
    /// The truth planet.
    pub planet: Planet,
    /// Target circular orbit altitude, m: burnout when the osculating apogee reaches it.
    pub target_orbit_altitude_m: f64,
    /// Take-off gross weight, kg.
    pub togw_kg: f64,
    /// Guidance period, s.
    pub dt_s: f64,
    /// Time limit, s.
    pub max_time_s: f64,
    /// Initial altitude, m.
    pub h0_m: f64,
    /// Initial speed, m/s.
    pub v0_m_s: f64,
    /// Initial flight-path angle, rad.
    pub gamma0_rad: f64,
    /// Record a trajectory sample every step.
    pub record: bool,
}

/// Why a mission failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureReason {
    /// Altitude below zero.
    Crash,
    /// Speed below the stall floor.
    Stall,
    /// Time limit reached before burnout.
    Timeout,
    /// The state became non-finite.
    NonFinite,
    /// Mass fell below 5% of TOGW.
    PropellantExhausted,
    /// After burnout the vehicle's apogee fell below the coast exit altitude before it left the
    /// sensible atmosphere.
    CoastFellBack,
    /// Kernel configuration rejected.
    BadConfig,
    /// The compiled-in reference tables could not be loaded.
    BadTables,
    /// The link to an out-of-process guidance node was lost.
    LinkLost,
    /// A propellant tank ran dry before burnout (dispersed flights with [`Tanks`] only).
    TankDry,
}

impl FailureReason {
    /// Human-readable reason.
    pub fn describe(self) -> &'static str {
        match self {
            FailureReason::Crash => "crashed (altitude below zero)",
            FailureReason::Stall => "stalled (speed below 30 m/s)",
            FailureReason::Timeout => "time limit reached before burnout",
            FailureReason::NonFinite => "state became non-finite",
            FailureReason::PropellantExhausted => "propellant exhausted (mass below 5% of TOGW)",
            FailureReason::CoastFellBack => {
                "coast fell back (or its apogee was below the exit altitude) before leaving the sensible atmosphere"
            }
            FailureReason::BadConfig => "guidance configuration rejected",
            FailureReason::BadTables => "compiled-in reference tables rejected",
            FailureReason::LinkLost => "link to the guidance node lost",
            FailureReason::TankDry => "a propellant tank ran dry before burnout",
        }
    }
}

impl core::fmt::Display for FailureReason {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.describe())
    }
}

impl std::error::Error for FailureReason {}

/// A failed mission: reason, time and phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, thiserror::Error)]
#[error("{reason} at t = {time_s} s in {phase}")]
pub struct Failure {
    /// Reason.
    pub reason: FailureReason,
    /// Time of the failure, s.
    pub time_s: f64,
    /// Phase at the failure.
    pub phase: &'static str,
}

/// One trajectory sample (per guidance step).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Time, s.
    pub t_s: f64,
    /// Phase code.
    pub phase: u8,
    /// Altitude, m.
    pub h_m: f64,
    /// Speed, m/s.
    pub v_m_s: f64,
    /// Mach.
    pub mach: f64,
    /// Dynamic pressure, Pa.
    pub q_pa: f64,
    /// Flight-path angle, deg.
    pub gamma_deg: f64,
    /// Angle of attack, deg.
    pub alpha_deg: f64,
    /// Air-breathing throttle φ.
    pub phi: f64,
    /// Turboramjet thrust, N.
    pub thrust_turboramjet_n: f64,
    /// Ram/scramjet thrust, N.
    pub thrust_ramscramjet_n: f64,
    /// Rocket thrust, N.
    pub thrust_rocket_n: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Load factor.
    pub load_factor: f64,
}

/// Propellant by phase, kg.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PhasePropellant {
    /// Initial ascent.
    pub initial_ascent: f64,
    /// Cruise.
    pub cruise: f64,
    /// Pull-up.
    pub pull_up: f64,
    /// Constant-pitch insertion.
    pub constant_pitch: f64,
    /// Circularization burn (filled by the insertion).
    pub circularization: f64,
}

/// Result of the atmospheric trajectory up to burnout.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// `None` on success (burnout reached), else the failure.
    pub failure: Option<Failure>,
    /// Burnout (or failure) time, s.
    pub burnout_time_s: f64,
    /// Plant state at the coast exit altitude (or at the failure).
    pub state: PlantState,
    /// Plant state at burnout (default before burnout).
    pub burnout_state: PlantState,
    /// Dynamic pressure at burnout, Pa (NaN before burnout).
    pub burnout_q_pa: f64,
    /// Onboard predicted post-drag apogee altitude at burnout, m (NaN before burnout).
    pub predicted_apogee_altitude_m: f64,
    /// Time the coast reached the exit altitude, s (NaN if it did not).
    pub coast_exit_time_s: f64,
    /// Propellant by phase, kg.
    pub by_phase: PhasePropellant,
    /// Peak dynamic pressure, Pa.
    pub max_q_pa: f64,
    /// Peak load factor.
    pub max_load_factor: f64,
    /// Peak |α|, rad.
    pub max_alpha_rad: f64,
    /// Peak turboramjet thrust, N.
    pub max_trj_thrust_n: f64,
    /// Stagnation heat-load proxy ∫q̇ dt (Sutton–Graves, 1 m nose radius) up to burnout, J/m².
    pub heat_load_j_m2: f64,
    /// Peak ram/scramjet thrust, N.
    pub max_sj_thrust_n: f64,
    /// Rocket ignition time, s (NaN if never).
    pub rocket_ignition_s: f64,
    /// Air-breathing shutdown (point E) time, s.
    pub ab_shutdown_s: f64,
    /// Pull-up start time, s.
    pub pull_up_start_s: f64,
    /// Turboramjet → ram/scramjet switch time, s.
    pub switch_time_s: f64,
    /// Mach at the switch.
    pub switch_mach: f64,
    /// First cruise step with the ram/scramjet at full throttle, s (NaN if never): the paper's
    /// third thrust maximum (Fig. 8).
    pub sj_saturation_s: f64,
    /// Mach at the end of cruise.
    pub cruise_end_mach: f64,
    /// Scramjet + rocket overlap duration, s.
    pub overlap_s: f64,
    /// Guidance steps taken.
    pub steps: u64,
    /// Kernel fault flags seen (OR over the flight).
    pub faults_seen: guidance_core::Faults,
    /// The trajectory digest over every guidance input and command (`mission::digest`).
    pub digest: TrajectoryDigest,
    /// Samples (if recorded).
    pub samples: Vec<Sample>,
    /// Why the guidance link was lost, when it was.
    pub link_error: Option<String>,
}

/// Why a guidance link was lost for good: the link's own message (for a node behind a wire link,
/// the Display of its typed error, which the link keeps; see `hil::RemoteGuidance::take_error`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct LinkLost {
    /// What happened, naming the step (e.g. "guidance node closed the link at step 50").
    pub message: String,
}

/// Where the guidance commands come from: the kernel in this process, or a node behind a link.
pub trait GuidanceLink {
    /// One guidance step; `Err` when the link is lost for good (the flight then ends with
    /// [`FailureReason::LinkLost`] and the message in [`Trajectory::link_error`]).
    fn step(&mut self, nav: &NavInput) -> Result<Command, LinkLost>;
}

impl GuidanceLink for Guidance {
    fn step(&mut self, nav: &NavInput) -> Result<Command, LinkLost> {
        Ok(Guidance::step(self, nav))
    }
}

/// The kernel a flight setup configures (the same one a guidance node builds).
pub fn kernel_for(setup: &FlightSetup) -> Result<Guidance, guidance_core::ConfigError> {
    Guidance::new(setup.guidance, setup.tables.clone())
}

fn phase_slot(by: &mut PhasePropellant, phase: Phase) -> &mut f64 {
    match phase {
        Phase::InitialAscent => &mut by.initial_ascent,
        Phase::Cruise => &mut by.cruise,
        Phase::PullUp => &mut by.pull_up,
        Phase::OrbitInsertion | Phase::Coast => &mut by.constant_pitch,
    }
}

/// Fly the atmospheric trajectory from the initial condition to burnout (or failure), with the
/// kernel in this process.
pub fn fly(setup: &FlightSetup) -> Trajectory {
    match kernel_for(setup) {
        Ok(mut k) => fly_with(setup, &mut k),
        Err(_) => failed_trajectory(FailureReason::BadConfig),
    }
}

/// A trajectory that failed before the first step (at t = 0 s, in the initial ascent).
pub fn failed_trajectory(reason: FailureReason) -> Trajectory {
    let mut t = empty_trajectory();
    t.failure = Some(Failure {
        reason,
        time_s: 0.0,
        phase: Phase::InitialAscent.name(),
    });
    t
}

fn empty_trajectory() -> Trajectory {
    Trajectory {
        failure: None,
        burnout_time_s: 0.0,
        state: PlantState::default(),
        burnout_state: PlantState::default(),
        burnout_q_pa: f64::NAN,
        predicted_apogee_altitude_m: f64::NAN,
        coast_exit_time_s: f64::NAN,
        by_phase: PhasePropellant::default(),
        max_q_pa: 0.0,
        max_load_factor: 0.0,
        max_alpha_rad: 0.0,
        max_trj_thrust_n: 0.0,
        heat_load_j_m2: 0.0,
        max_sj_thrust_n: 0.0,
        rocket_ignition_s: f64::NAN,
        ab_shutdown_s: f64::NAN,
        pull_up_start_s: f64::NAN,
        sj_saturation_s: f64::NAN,
        switch_time_s: f64::NAN,
        switch_mach: f64::NAN,
        cruise_end_mach: f64::NAN,
        overlap_s: 0.0,
        steps: 0,
        faults_seen: guidance_core::Faults::empty(),
        digest: TrajectoryDigest::new(),
        samples: Vec::new(),
        link_error: None,
    }
}

/// The navigation input of plant state `y` at `tick` (perfect navigation, US76 air data).
pub fn nav_of(y: &PlantState, tick: u64) -> NavInput {
    nav_from_air(y, tick, &us76(y.altitude_m))
}

/// The navigation input of plant state `y` at `tick` with air data from `air`.
pub fn nav_from_air(y: &PlantState, tick: u64, air: &AirState) -> NavInput {
    NavInput {
        tick,
        speed_m_s: y.speed_m_s,
        gamma_rad: y.gamma_rad,
        altitude_m: y.altitude_m,
        range_m: y.range_m,
        mass_kg: y.mass_kg,
        mach: y.speed_m_s / air.speed_of_sound_m_s,
        q_pa: 0.5 * air.density_kg_m3 * y.speed_m_s * y.speed_m_s,
        static_pressure_pa: air.pressure_pa,
        density_scale_height_m: air.density_scale_height_m,
    }
}

/// The kernel's cut-off predicate ([`coast::CoastPredictor::cutoff`]) at plant state `y` and
/// fractional tick `tick`, with the kernel's predictor state `predictor` and the flight
/// software's configuration.
pub fn cutoff_at(
    setup: &FlightSetup,
    predictor: &coast::CoastPredictor,
    y: &PlantState,
    tick: f64,
) -> coast::Cutoff {
    predictor.cutoff(&nav_of(y, 0), tick, &setup.guidance)
}

/// The names of the [`NavInput`] fields navigation errors apply to, in [`NavErrors`] order.
pub const NAV_FIELDS: [&str; 9] = [
    "speed_m_s",
    "gamma_rad",
    "altitude_m",
    "range_m",
    "mass_kg",
    "mach",
    "q_pa",
    "static_pressure_pa",
    "density_scale_height_m",
];

/// The noise stream of each [`NAV_FIELDS`] entry ([`crate::montecarlo::rng::stream_id`] of its
/// name, hashed at compile time).
const NAV_STREAMS: [u64; 9] = {
    let mut s = [0u64; 9];
    let mut i = 0;
    while i < 9 {
        s[i] = crate::montecarlo::rng::stream_id(NAV_FIELDS[i]);
        i += 1;
    }
    s
};

/// Whether the error of each [`NAV_FIELDS`] entry is relative (true: `x·(1 + e)`) or absolute
/// (false: `x + e`, in the field's unit).
pub const NAV_RELATIVE: [bool; 9] = [false, false, false, false, true, true, true, true, true];

/// Navigation errors: a bias and a white noise per [`NAV_FIELDS`] entry (absolute in the field's
/// unit, or relative, [`NAV_RELATIVE`]); the noise of tick k is `σ·N(0, 1)` from the counter-based
/// generator ([`crate::montecarlo::rng::normal_icdf`]) at `(key, field, k)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NavErrors {
    /// Bias per field.
    pub bias: [f64; 9],
    /// Noise 1σ per field.
    pub noise_sigma: [f64; 9],
    /// Generator key of the noise.
    pub key: u64,
}

impl NavErrors {
    /// `nav` with the errors of `counter` (the tick) applied.
    pub fn apply(&self, nav: &NavInput, counter: u64) -> NavInput {
        self.apply_keyed(&self.stream_keys(), nav, counter)
    }

    /// The noise generator's stream keys, one per field ([`crate::montecarlo::rng::stream_key`]).
    pub fn stream_keys(&self) -> [u64; 9] {
        NAV_STREAMS.map(|s| crate::montecarlo::rng::stream_key(self.key, s))
    }

    /// [`NavErrors::apply`] with the stream keys computed once ([`NavErrors::stream_keys`]):
    /// the same bits.
    pub fn apply_keyed(&self, keys: &[u64; 9], nav: &NavInput, counter: u64) -> NavInput {
        let mut v = nav.fields();
        for (i, x) in v.iter_mut().enumerate() {
            let mut e = self.bias[i];
            if self.noise_sigma[i] != 0.0 {
                e += self.noise_sigma[i]
                    * crate::montecarlo::rng::normal_icdf_keyed(keys[i], counter);
            }
            if e != 0.0 {
                *x = if NAV_RELATIVE[i] {
                    *x * (1.0 + e)
                } else {
                    *x + e
                };
            }
        }
        NavInput::from_fields(nav.tick, v)
    }
}

/// The actuators and engines as they respond to the commands (truth, not known to the kernel).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorResponse {
    /// First-order angle-of-attack lag τ, s (0: α follows at once):
    /// `α_k = α_{k−1} + (α_cmd − α_{k−1})·(1 − exp(−Δt/τ))`, held over the step.
    pub alpha_lag_s: f64,
    /// Throttle bias added to each lit air-breather's commanded throttle, clamped to [0, 1] [-].
    pub throttle_bias: f64,
    /// Ram/scramjet ignition delay after the kernel first commands it, s (rounded to ticks).
    pub switch_delay_s: f64,
}

/// The propellant loaded in the tanks, kg: a tank that runs dry before burnout ends the flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tanks {
    /// LH2 loaded, kg (air-breathers and rocket).
    pub lh2_kg: f64,
    /// LOX loaded, kg (rocket).
    pub lox_kg: f64,
}

/// A dispersed flight: plant truth, navigation errors and actuator response (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlightDispersion {
    /// The plant's truth dispersions.
    pub truth: TruthDispersion,
    /// Navigation errors.
    pub nav: NavErrors,
    /// Actuator response.
    pub actuator: ActuatorResponse,
    /// The loaded propellant (None: unlimited, as the nominal sizing flights).
    pub tanks: Option<Tanks>,
}

/// A [`FlightDispersion`] as flown: the description and its truth model, built once per flight
/// ([`TruthModel`]: the plant's air and the kernel's air data are the same function).
struct Flown<'a> {
    disp: &'a FlightDispersion,
    truth: TruthModel,
    /// The navigation noise's stream keys ([`NavErrors::stream_keys`]).
    nav_keys: [u64; 9],
    /// The α lag's per-step gain `1 − exp(−Δt/τ)` ([`Actuators::respond`]).
    alpha_gain: f64,
}

impl<'a> Flown<'a> {
    fn new(disp: &'a FlightDispersion, dt_s: f64) -> Self {
        let tau = disp.actuator.alpha_lag_s;
        Self {
            disp,
            truth: TruthModel::new(&disp.truth),
            nav_keys: disp.nav.stream_keys(),
            alpha_gain: if tau > 0.0 {
                1.0 - crate::math::exp(-dt_s / tau)
            } else {
                1.0
            },
        }
    }

    /// The navigation errors of tick `counter` applied to `nav`.
    fn nav(&self, nav: &NavInput, counter: u64) -> NavInput {
        self.disp.nav.apply_keyed(&self.nav_keys, nav, counter)
    }
}

/// The kernel's input at state `y`: perfect US76 navigation (`None`), or truth air data with
/// the navigation errors of tick `counter`.
fn nav_at(disp: Option<&Flown>, y: &PlantState, tick: u64, counter: u64) -> NavInput {
    match disp {
        None => nav_of(y, tick),
        Some(f) => f.nav(&nav_from_air(y, tick, &f.truth.air(y.altitude_m)), counter),
    }
}

/// The actuator state of a dispersed flight.
#[derive(Debug, Clone, Copy, Default)]
struct Actuators {
    alpha_rad: Option<f64>,
    sj_first_tick: Option<u64>,
}

impl Actuators {
    /// The command the plant flies at `tick` for the kernel's `cmd`.
    /// `alpha_gain`: `1 − exp(−dt/τ)` of the α lag τ ([`Flown`]).
    fn respond(
        &mut self,
        a: &ActuatorResponse,
        alpha_gain: f64,
        cmd: &Command,
        tick: u64,
        dt: f64,
    ) -> Command {
        let alpha = match self.alpha_rad {
            Some(prev) if a.alpha_lag_s > 0.0 => prev + (cmd.alpha_rad - prev) * alpha_gain,
            _ => cmd.alpha_rad,
        };
        self.alpha_rad = Some(alpha);
        let bias = |phi: f64| {
            if phi > 0.0 {
                (phi + a.throttle_bias).clamp(0.0, 1.0)
            } else {
                phi
            }
        };
        let mut sj = bias(cmd.ramscramjet_throttle);
        if cmd.ramscramjet_throttle > 0.0 {
            let first = *self.sj_first_tick.get_or_insert(tick);
            let delay = crate::math::round(a.switch_delay_s.max(0.0) / dt) as u64;
            if tick < first + delay {
                sj = 0.0;
            }
        }
        Command {
            alpha_rad: alpha,
            turboramjet_throttle: bias(cmd.turboramjet_throttle),
            ramscramjet_throttle: sj,
            ..*cmd
        }
    }
}

/// The cut-off margin at plant state `y` and fractional tick `tick`, m: non-negative exactly
/// where `cutoff_at(setup, predictor, y, tick).reached()` holds ([`coast::Cutoff::reached`]:
/// vacuum and predicted apogee at or above the target), `min(vacuum, predicted apogee) − target`
/// there; below the target the vacuum apogee's own margin (the cut-off cannot hold); −∞ before
/// the kernel's predictor has completed a prediction, NaN for a non-finite state (never
/// reached). A closed form: the kernel's Δ model (`predictor`, the host's mirror of the
/// kernel's predictor state) at the state, no coast is integrated.
///
/// With dispersions the margin is the one of the kernel's input at `y` ([`nav_at`] with the
/// navigation errors of tick `counter`), as the kernel would see it; `None` is exactly the
/// margin of the perfect navigation [`cutoff_at`] uses.
fn cutoff_margin(
    setup: &FlightSetup,
    predictor: &coast::CoastPredictor,
    disp: Option<&Flown>,
    y: &PlantState,
    counter: u64,
    tick: f64,
) -> f64 {
    match disp {
        None => margin_of(
            setup,
            predictor,
            tick,
            y.speed_m_s,
            y.gamma_rad,
            y.altitude_m,
            || nav_of(y, 0),
        ),
        Some(_) => {
            let nav = nav_at(disp, y, 0, counter);
            margin_of(
                setup,
                predictor,
                tick,
                nav.speed_m_s,
                nav.gamma_rad,
                nav.altitude_m,
                || nav,
            )
        }
    }
}

/// The cut-off margin ([`cutoff_margin`]) of the guidance input `nav()` whose speed, flight-path
/// angle and altitude are `v_m_s`, `gamma_rad`, `h_m` (the input is built only when the vacuum
/// apogee reaches the target).
fn margin_of(
    setup: &FlightSetup,
    predictor: &coast::CoastPredictor,
    tick: f64,
    v_m_s: f64,
    gamma_rad: f64,
    h_m: f64,
    nav: impl FnOnce() -> NavInput,
) -> f64 {
    let planet = setup.guidance.planet;
    let target = setup.guidance.law.target_orbit_altitude_m;
    let vac = guidance_core::orbit::apogee_radius_m(
        v_m_s,
        gamma_rad,
        planet.radius_m + h_m,
        planet.omega_rad_s,
        planet.mu_m3_s2,
    ) - planet.radius_m;
    if vac < target || vac.is_nan() {
        return vac - target;
    }
    let c = predictor.cutoff(&nav(), tick, &setup.guidance);
    let (v, p) = (c.vacuum_apogee_altitude_m, c.predicted_apogee_altitude_m);
    if v.is_nan() || p.is_nan() {
        return f64::NAN;
    }
    (if p < v { p } else { v }) - target
}

/// Width of the burnout bracket in step fractions: 2⁻⁴⁰ (what 40 bisections of the step give).
const BURNOUT_BRACKET: f64 = 1.0 / 1_099_511_627_776.0;
/// Bound on the margin evaluations of one burnout location.
const BURNOUT_MAX_EVALUATIONS: u32 = 60;

/// The burnout fraction of a step: the upper end `hi` of a bracket `[lo, hi]` of width ≤
/// [`BURNOUT_BRACKET`] with the cut-off not reached at `lo` and reached at `hi` (`margin(f) ≥ 0`),
/// from `m0 = margin(0) < 0` (or NaN when unknown) and `m1 = margin(1) ≥ 0`. Illinois (modified
/// regula falsi: the function value of an end kept twice in a row is halved, so both ends
/// converge), with a bisection whenever an end's margin is not finite or the interpolated point is
/// not inside the bracket; at most [`BURNOUT_MAX_EVALUATIONS`] margins, then the current `hi`.
/// A fixed sequence of operations on the margins: deterministic.
fn burnout_fraction(mut margin: impl FnMut(f64) -> f64, m0: f64, m1: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let (mut m_lo, mut m_hi) = (m0, m1);
    // Which end the previous point replaced: +1 hi, −1 lo, 0 none yet.
    let mut last = 0i8;
    for _ in 0..BURNOUT_MAX_EVALUATIONS {
        if hi - lo <= BURNOUT_BRACKET {
            break;
        }
        let mid = 0.5 * (lo + hi);
        let x = if m_lo.is_finite() && m_hi.is_finite() && m_hi > m_lo {
            let x = lo + (hi - lo) * (-m_lo / (m_hi - m_lo));
            if x > lo && x < hi {
                x
            } else {
                mid
            }
        } else {
            mid
        };
        let m = margin(x);
        if m >= 0.0 {
            hi = x;
            m_hi = m;
            if last == 1 {
                m_lo *= 0.5;
            }
            last = 1;
        } else {
            lo = x;
            m_lo = m;
            if last == -1 {
                m_hi *= 0.5;
            }
            last = -1;
        }
    }
    hi
}

/// The previous period's command, held for the first `tag_periods` of a time-tagged step.
#[derive(Debug, Clone, Copy)]
struct Held {
    cmd: Command,
    tag_periods: f64,
}

/// The plant state `h_s` into a guidance period of length `dt_s` from `y`, under `cmd` (its
/// first RK4 stage `k1` at `y`) — or, for a time-tagged command, under the held previous
/// command up to `tag·dt_s` and `cmd` after it (guidance_core::phase, "Time-tagged events"),
/// with the state where the held part ended (`Some` only when `h_s` goes past it). Without a
/// hold this is exactly `plant.rk4_from(y, cmd, h_s, k1, trig)`.
#[allow(clippy::too_many_arguments)]
fn advance(
    plant: &mut Plant<'_>,
    y: &PlantState,
    cmd: &Command,
    k1: &PlantState,
    trig: AlphaTrig,
    hold: Option<Held>,
    h_s: f64,
    dt_s: f64,
) -> (PlantState, Option<PlantState>) {
    match hold {
        None => (plant.rk4_from(y, cmd, h_s, k1, trig), None),
        Some(held) => {
            let h0 = held.tag_periods * dt_s;
            if h_s <= h0 {
                (plant.rk4(y, &held.cmd, h_s), None)
            } else {
                let ya = plant.rk4(y, &held.cmd, h0);
                (plant.rk4(&ya, cmd, h_s - h0), Some(ya))
            }
        }
    }
}

/// `cmd` with every engine off (the plant's latched cut-off).
fn engines_off(cmd: &Command) -> Command {
    Command {
        turboramjet_throttle: 0.0,
        ramscramjet_throttle: 0.0,
        rocket_on: false,
        ..*cmd
    }
}

/// The coast command after an in-step cut-off: every engine off and the kernel's coast
/// attitude ([`coast::coast_alpha_rad`]), which the kernel commands from the next tick on and
/// its coast predictor flies from the cut-off on (the cut-off is time-tagged like the engine
/// events; the plant's attitude follows its command at once everywhere).
fn coast_command(cmd: &Command, setup: &FlightSetup) -> Command {
    Command {
        alpha_rad: coast::coast_alpha_rad(&setup.guidance.law),
        ..engines_off(cmd)
    }
}

/// Record burnout at time `t_s` in state `y` (the plant latches its engines off).
fn record_burnout(
    traj: &mut Trajectory,
    setup: &FlightSetup,
    t_s: f64,
    y: &PlantState,
    nav: &NavInput,
) {
    let nav = *nav;
    traj.burnout_time_s = t_s;
    traj.burnout_state = *y;
    traj.burnout_q_pa = nav.q_pa;
    traj.predicted_apogee_altitude_m =
        coast::predict(&nav, &setup.guidance, &setup.tables.aero).apogee_altitude_m;
}

/// Fly the atmospheric trajectory with commands from `guidance` (in-process or over a link):
/// take-off to burnout, then the atmospheric coast to the exit altitude (module docs).
pub fn fly_with(setup: &FlightSetup, guidance: &mut dyn GuidanceLink) -> Trajectory {
    fly_traced(setup, guidance, None, None)
}

/// [`fly_with`] with the dispersions `disp` (module docs, "Dispersed flights"); `None` is
/// exactly [`fly_with`].
pub fn fly_dispersed(
    setup: &FlightSetup,
    guidance: &mut dyn GuidanceLink,
    disp: Option<&FlightDispersion>,
) -> Trajectory {
    fly_traced(setup, guidance, disp, None)
}

/// The guidance inputs and commands of one flight, in order: the trajectory digest's input,
/// kept so that the digest is computed only for the flight that reports it.
#[derive(Debug, Clone, Default)]
pub struct StepLog {
    steps: Vec<(NavInput, Command)>,
}

impl StepLog {
    /// The trajectory digest of the logged flight (the value [`fly_with`] computes as it flies).
    pub fn digest(&self) -> TrajectoryDigest {
        let mut d = TrajectoryDigest::new();
        for (nav, cmd) in &self.steps {
            d.nav(nav);
            d.command(cmd);
        }
        d
    }
    /// The logged (guidance input, command) pairs, in flight order.
    pub fn steps(&self) -> &[(NavInput, Command)] {
        &self.steps
    }
    /// Number of logged guidance steps.
    pub fn len(&self) -> usize {
        self.steps.len()
    }
    /// True if no step was logged.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }
}

/// Fly with the kernel in this process (as [`fly`]), logging every guidance input and command
/// instead of digesting it: the trajectory's `digest` is left at its initial state, and
/// `log.digest()` is its value (bit for bit the one [`fly`] reports). A copy of two small structs per
/// step costs less than digesting them, so a sizing loop digests only the flight it reports.
pub fn fly_logged(setup: &FlightSetup) -> (Trajectory, StepLog) {
    let mut log = StepLog::default();
    let traj = match kernel_for(setup) {
        Ok(mut k) => fly_traced(setup, &mut k, None, Some(&mut log)),
        Err(_) => failed_trajectory(FailureReason::BadConfig),
    };
    (traj, log)
}

/// The flight loop of [`fly_with`] and [`fly_dispersed`] (dispersions `disp`); each guidance
/// input and command goes to `log` when given, to the trajectory digest otherwise.
fn fly_traced(
    setup: &FlightSetup,
    guidance: &mut dyn GuidanceLink,
    disp: Option<&FlightDispersion>,
    mut log: Option<&mut StepLog>,
) -> Trajectory {
    let mut traj = empty_trajectory();
    let flown = disp.map(|d| Flown::new(d, setup.dt_s));
    let disp = flown.as_ref();
    let mut plant =
        Plant::new(&setup.vehicle, &setup.tables, &setup.planet).with_truth(disp.map(|f| &f.truth));
    let mut actuators = Actuators::default();
    let dt = setup.dt_s;
    let exit_alt = setup.guidance.law.coast_exit_altitude_m;
    let mut y = PlantState::initial(setup.v0_m_s, setup.gamma0_rad, setup.h0_m, setup.togw_kg);
    let max_ticks = (setup.max_time_s / dt) as u64 + 1;
    let mut tick: u64 = 0;
    let mut prev_phase = Phase::InitialAscent;
    let mut cut = false;
    // The host's mirror of the kernel's sliced coast predictor: advanced with the kernel's own
    // input on every step the kernel advances its own (an armed, accepted step), so that it
    // holds the kernel's predictor state bit for bit, also for a kernel behind a link.
    let mut predictor = coast::CoastPredictor::new();
    // The command flown in the previous period (held until a time-tagged command takes effect).
    let mut flown_prev: Option<Command> = None;
    loop {
        let t = tick as f64 * dt;
        let fail = |reason| Failure {
            reason,
            time_s: t,
            phase: prev_phase.name(),
        };
        if !y.is_finite() {
            traj.failure = Some(fail(FailureReason::NonFinite));
            break;
        }
        if y.altitude_m < 0.0 {
            traj.failure = Some(fail(FailureReason::Crash));
            break;
        }
        if y.speed_m_s < STALL_SPEED_M_S {
            traj.failure = Some(fail(FailureReason::Stall));
            break;
        }
        if y.mass_kg < 0.05 * setup.togw_kg {
            traj.failure = Some(fail(FailureReason::PropellantExhausted));
            break;
        }
        if let Some(t) = disp.and_then(|f| f.disp.tanks) {
            if !cut && (y.lh2_used_kg >= t.lh2_kg || y.lox_used_kg >= t.lox_kg) {
                traj.failure = Some(fail(FailureReason::TankDry));
                break;
            }
        }
        if cut {
            if y.altitude_m >= exit_alt {
                traj.coast_exit_time_s = t;
                break;
            }
            let apogee = apogee_altitude_m(&y, &setup.planet);
            if apogee.is_nan() || apogee < exit_alt {
                traj.failure = Some(fail(FailureReason::CoastFellBack));
                break;
            }
        }
        if tick >= max_ticks {
            traj.failure = Some(fail(FailureReason::Timeout));
            break;
        }
        // The truth air at y, once: the kernel's air data and the plant's first RK4 stage.
        let air = plant.air(y.altitude_m);
        let nav = match disp {
            None => nav_from_air(&y, tick, &air),
            Some(f) => f.nav(&nav_from_air(&y, tick, &air), tick),
        };
        let cmd = match guidance.step(&nav) {
            Ok(c) => c,
            Err(e) => {
                traj.failure = Some(fail(FailureReason::LinkLost));
                traj.link_error = Some(e.message);
                break;
            }
        };
        match log.as_deref_mut() {
            Some(l) => l.steps.push((nav, cmd)),
            None => {
                traj.digest.nav(&nav);
                traj.digest.command(&cmd);
            }
        }
        traj.steps += 1;
        traj.faults_seen |= cmd.faults;
        let armed =
            cmd.rocket_on && (cmd.phase == Phase::PullUp || cmd.phase == Phase::OrbitInsertion);
        if armed && !cmd.faults.contains(guidance_core::Faults::INPUT_REJECTED) {
            predictor.step(&nav, &setup.guidance, &setup.tables.aero);
        }
        if cmd.phase == Phase::Coast && !cut {
            // The kernel cut off at the start of this step.
            let nb = nav_at(disp, &y, 0, tick);
            record_burnout(&mut traj, setup, t, &y, &nb);
            cut = true;
        }
        let cmd = if cut { engines_off(&cmd) } else { cmd };
        let cmd = match disp {
            Some(f) => actuators.respond(&f.disp.actuator, f.alpha_gain, &cmd, tick, dt),
            None => cmd,
        };
        // A time-tagged command (an engine or phase event) takes effect `tag·dt` into the
        // period; the previous command is flown until then (guidance_core::phase, "Time-tagged
        // events"). Untagged steps (all but a few per flight) take the single-command path.
        let tag = cmd.time_tag_periods;
        let hold = match flown_prev {
            Some(p) if !cut && tag > 0.0 && tag <= 1.0 => Some(Held {
                cmd: p,
                tag_periods: tag,
            }),
            _ => None,
        };
        let tag = hold.map_or(0.0, |h| h.tag_periods);
        let t_eff = t + tag * dt;
        // The plant at y under the flown command, once: the step's peaks and samples and RK4's
        // first stage.
        let trig = AlphaTrig::of(&cmd);
        let ev = plant.eval_with(&y, &cmd, &air, trig);
        if cmd.phase != prev_phase {
            match cmd.phase {
                Phase::PullUp => {
                    traj.pull_up_start_s = t_eff;
                    traj.cruise_end_mach = nav.mach;
                }
                Phase::OrbitInsertion => traj.ab_shutdown_s = t_eff,
                _ => {}
            }
            prev_phase = cmd.phase;
        }
        if traj.switch_time_s.is_nan() && cmd.ramscramjet_throttle > 0.0 {
            traj.switch_time_s = t_eff;
            traj.switch_mach = nav.mach;
        }
        if traj.sj_saturation_s.is_nan()
            && cmd.phase == Phase::Cruise
            && cmd.ramscramjet_throttle >= 1.0
        {
            traj.sj_saturation_s = t;
        }
        if cmd.rocket_on && traj.rocket_ignition_s.is_nan() {
            traj.rocket_ignition_s = t_eff;
        }
        let overlap = |c: &Command| c.rocket_on && c.ramscramjet_throttle > 0.0;
        if overlap(&cmd) {
            traj.overlap_s += (1.0 - tag) * dt;
        }
        if let Some(h) = hold.filter(|h| overlap(&h.cmd)) {
            traj.overlap_s += h.tag_periods * dt;
        }
        traj.max_q_pa = traj.max_q_pa.max(ev.q_pa);
        traj.max_load_factor = traj.max_load_factor.max(ev.load_factor);
        traj.max_alpha_rad = traj.max_alpha_rad.max(cmd.alpha_rad.abs());
        traj.max_trj_thrust_n = traj.max_trj_thrust_n.max(ev.turboramjet_thrust_n);
        traj.heat_load_j_m2 +=
            crate::physics::weights::stagnation_heat_flux_w_m2(ev.q_pa, y.speed_m_s) * dt;
        traj.max_sj_thrust_n = traj.max_sj_thrust_n.max(ev.ramscramjet_thrust_n);
        if setup.record {
            traj.samples.push(Sample {
                t_s: t,
                phase: cmd.phase.code(),
                h_m: y.altitude_m,
                v_m_s: y.speed_m_s,
                mach: ev.mach,
                q_pa: ev.q_pa,
                gamma_deg: y.gamma_rad.to_degrees(),
                alpha_deg: cmd.alpha_rad.to_degrees(),
                phi: cmd.turboramjet_throttle + cmd.ramscramjet_throttle,
                thrust_turboramjet_n: ev.turboramjet_thrust_n,
                thrust_ramscramjet_n: ev.ramscramjet_thrust_n,
                thrust_rocket_n: ev.rocket_thrust_n,
                mass_kg: y.mass_kg,
                load_factor: ev.load_factor,
            });
        }
        let (mut y1, held_end) = advance(&mut plant, &y, &cmd, &ev.rates, trig, hold, dt, dt);
        let burning =
            cmd.rocket_on && (cmd.phase == Phase::PullUp || cmd.phase == Phase::OrbitInsertion);
        let tk = tick as f64;
        let m1 = if burning {
            cutoff_margin(setup, &predictor, disp, &y1, tick, tk + 1.0)
        } else {
            f64::NAN
        };
        if burning && m1 >= 0.0 {
            // Locate burnout within the step with the kernel's predicate and the kernel's
            // predictor state after this step (what its next tick decides with).
            let m0 = cutoff_margin(setup, &predictor, disp, &y, tick, tk);
            let hi = burnout_fraction(
                |f| {
                    let (yf, _) = advance(&mut plant, &y, &cmd, &ev.rates, trig, hold, f * dt, dt);
                    cutoff_margin(setup, &predictor, disp, &yf, tick, tk + f)
                },
                m0,
                m1,
            );
            let (yb, _) = advance(&mut plant, &y, &cmd, &ev.rates, trig, hold, hi * dt, dt);
            let nb = nav_at(disp, &yb, 0, tick);
            record_burnout(&mut traj, setup, t + hi * dt, &yb, &nb);
            cut = true;
            y1 = plant.rk4(&yb, &coast_command(&cmd, setup), (1.0 - hi) * dt);
        }
        match (hold, held_end) {
            // The held part of the period belongs to the previous command's phase.
            (Some(h), Some(ya)) if h.cmd.phase != cmd.phase && !cut => {
                *phase_slot(&mut traj.by_phase, h.cmd.phase) += y.mass_kg - ya.mass_kg;
                *phase_slot(&mut traj.by_phase, cmd.phase) += ya.mass_kg - y1.mass_kg;
            }
            _ => *phase_slot(&mut traj.by_phase, cmd.phase) += y.mass_kg - y1.mass_kg,
        }
        flown_prev = Some(cmd);
        y = y1;
        tick += 1;
    }
    if traj.failure.is_some() {
        traj.burnout_time_s = tick as f64 * dt;
    }
    traj.state = y;
    traj
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `burnout_fraction` on `margin`, counting the evaluations.
    fn locate(margin: impl Fn(f64) -> f64, m0: f64) -> (f64, u32) {
        let mut n = 0;
        let hi = burnout_fraction(
            |f| {
                n += 1;
                margin(f)
            },
            m0,
            margin(1.0),
        );
        (hi, n)
    }

    /// The reference mission's flight setup at scale 1.
    fn reference_setup() -> FlightSetup {
        use crate::mission::config::{Mission, REFERENCE_MISSION_TOML};
        use crate::mission::evaluate::{calibrated_tables, flight_setup};
        let m = Mission::from_toml_str(REFERENCE_MISSION_TOML, "reference", &[]).unwrap();
        let raw = guidance_core::reference::tables().unwrap();
        flight_setup(&m, &calibrated_tables(&m, &raw), 1.0, false)
    }

    #[test]
    fn cutoff_margin_is_the_kernels_predicate_on_its_dispersed_input() {
        let setup = reference_setup();
        // The kernel's predictor after two completed predictions from one burnout-like state.
        let mut p = coast::CoastPredictor::new();
        // (The reference flight's burnout: 57.2 km, γ 0.0226 rad, about 143 t.)
        let y0 = PlantState::initial(7_500.0, 0.0226, 57_200.0, 143_000.0);
        let mut n = 0;
        while p.older().is_none() {
            assert!(n < 200, "two predictions in 200 steps: {p:?}");
            p.step(&nav_of(&y0, n), &setup.guidance, &setup.tables.aero);
            n += 1;
        }
        // A speed bias and a noisy altitude: the kernel's input is not the plant's state.
        let mut d = FlightDispersion::default();
        d.nav.bias[0] = 5.0;
        d.nav.noise_sigma[2] = 40.0;
        d.nav.key = 7;
        let (mut differ, mut reached, mut reached_nominal) = (0, 0, 0);
        for i in 0..24 {
            // Burnout-like states across the predicted apogee's crossing of the 400 km target.
            let v = 7_495.0 + f64::from(i);
            let y = PlantState::initial(v, 0.0226, 57_200.0, 143_000.0);
            let k = n + i as u64;
            let t = k as f64;
            let f = Flown::new(&d, setup.dt_s);
            let kernel = p.cutoff(&nav_at(Some(&f), &y, 0, k), t, &setup.guidance);
            let m = cutoff_margin(&setup, &p, Some(&f), &y, k, t);
            assert_eq!(m >= 0.0, kernel.reached(), "v {v}: margin {m}, {kernel:?}");
            reached += usize::from(kernel.reached());
            let nominal = cutoff_margin(&setup, &p, None, &y, k, t);
            assert_eq!(
                nominal >= 0.0,
                cutoff_at(&setup, &p, &y, t).reached(),
                "v {v}"
            );
            reached_nominal += usize::from(nominal >= 0.0);
            differ += usize::from((m >= 0.0) != (nominal >= 0.0));
            // None is the perfect-navigation margin, whatever the counter.
            assert_eq!(
                nominal.to_bits(),
                cutoff_margin(&setup, &p, None, &y, 0, t).to_bits()
            );
        }
        // The sweep crosses the target.
        assert!(reached > 0 && reached < 24, "{reached}");
        assert!(
            reached_nominal > 0 && reached_nominal < 24,
            "{reached_nominal}"
        );
        assert!(differ > 0, "the bias moves the crossing");
        // Before any completed prediction the cut-off never holds.
        let y = PlantState::initial(7_600.0, 0.0226, 57_200.0, 143_000.0);
        let none = coast::CoastPredictor::new();
        assert_eq!(
            cutoff_margin(&setup, &none, None, &y, 0, 0.0),
            f64::NEG_INFINITY
        );
    }

    #[test]
    fn burnout_fraction_brackets_a_smooth_root_to_2_pow_40_in_few_margins() {
        // A curved margin with its root at f = 0.3 (h in m, as the apogee margins).
        let m = |f: f64| 4_000.0 * (f - 0.3) + 900.0 * (f - 0.3) * (f + 0.2);
        let (hi, n) = locate(m, m(0.0));
        assert!(
            m(hi) >= 0.0 && hi >= 0.3 && hi - 0.3 <= 2.0 * BURNOUT_BRACKET,
            "{hi}"
        );
        assert!(n <= 25, "{n} margins (40 bisections before)");
    }

    #[test]
    fn burnout_fraction_bisects_where_margins_are_not_finite() {
        // No coast exit (−∞) below 0.6, a finite margin above; unknown margin at the start.
        let m = |f: f64| if f < 0.6 { f64::NEG_INFINITY } else { f - 0.6 };
        let (hi, n) = locate(m, f64::NAN);
        assert!(hi >= 0.6 && hi - 0.6 <= 2.0 * BURNOUT_BRACKET, "{hi}");
        assert!(n <= BURNOUT_MAX_EVALUATIONS);
        // Reached at the start already: the bracket closes on 0 from above.
        let (hi, _) = locate(|f| f + 1.0, 1.0);
        assert!(hi > 0.0 && hi <= 2.0 * BURNOUT_BRACKET, "{hi}");
    }
}
