//! Stages 2 and 3 of the step ([`super`] module docs): the engine schedule with the onboard model
//! at the input, and one function per phase law, each returning a [`LawOutput`].
//!
//! Equations: [`crate::law`] (commanded rates and solves), [`crate::model`] (forces, equations of
//! motion), [`crate::schedule`] (engine switch and THR). Every expression is evaluated in the
//! order written (no fused multiply-add, transcendentals via [`crate::math`]), so the command
//! bits are reproducible.

use super::clamp;
use crate::config::{CruiseThrottle, GuidanceConfig, LawParameters};
use crate::io::NavInput;
use crate::law::{self, AlphaTrig, Limits, QHold, RateCommand, SolveStatus};
use crate::math;
use crate::model::{self, FlightCondition, ForceModel, GammaTrig, OnboardTables};
use crate::phase::{self, Phase, Previous};
use crate::schedule::{AirBreather, Schedule};

/// Stage 2's output: the scheduled engines and the onboard model at the input, which every phase
/// law reads.
pub(super) struct Scheduled {
    /// The air-breather selected for this step.
    pub(super) engine: AirBreather,
    /// Full-throttle air-breathing thrust estimate, N.
    pub(super) ab_full_thrust_n: f64,
    /// Its thrust-to-weight ratio 100·T_ab,est/(m·g0), % (the THR trigger's).
    pub(super) ab_thrust_to_weight_pct: f64,
    /// Rocket lit this step (before the coast cut).
    pub(super) rocket_on: bool,
    /// Onboard rocket thrust estimate, N.
    pub(super) rocket_thrust_n: f64,
    /// The aerodynamic table was sampled outside its Mach range.
    pub(super) table_out_of_range: bool,
    /// Radius r = R_E + h, m.
    pub(super) radius_m: f64,
    /// sin γ and cos γ of the input's γ, taken once for the step's solve, its apogee and its
    /// coast predictor.
    pub(super) trig: GammaTrig,
    /// Flight condition of the equations of motion.
    pub(super) fc: FlightCondition,
    /// Forces of the equations of motion.
    pub(super) fm: ForceModel,
    /// Actuator limits of the solves.
    pub(super) limits: Limits,
    /// Dynamic pressure floored at 1 Pa for divisions, Pa.
    pub(super) q_safe_pa: f64,
    /// Commanded q̇, Pa/s.
    pub(super) q_dot_cmd_pa_s: f64,
    /// The cruise's q-hold steering law.
    pub(super) qhold: QHold,
    /// sin(γ_q,max) of the q-hold law ([`super::Guidance`] takes it once).
    pub(super) sin_gamma_q_max: f64,
    /// Heat-release parameter x₁ = f_st·h_PR/(c_p·T_t0) of the onboard Isp model, from the air
    /// data ([`crate::model`], "Isp at part throttle") [-].
    pub(super) heat_release_x1: f64,
    /// Time tag of an engine event this step latched (Mach-3 switch, THR ignition), in guidance
    /// periods [0, 1]: the crossing's position in the sampling period ([`crate::phase`],
    /// "Time-tagged events"); 0 when no event.
    pub(super) event_tag_periods: f64,
    /// The onboard estimate ε̂ of the model's V̇ error ([`VDotBias`]), m/s²; set by the step
    /// after the schedule (0 here), read by the handover cruise.
    pub(super) v_dot_bias_m_s2: f64,
}

/// What a phase law returns: controls before the actuator clamp, and the commanded rates.
pub(super) struct LawOutput {
    /// Angle of attack, rad.
    pub(super) alpha_rad: f64,
    /// Air-breathing throttle [-].
    pub(super) phi: f64,
    /// How the solve ended.
    pub(super) status: SolveStatus,
    /// Newton iterations used.
    pub(super) iterations: u32,
    /// Commanded γ̇, rad/s.
    pub(super) gamma_dot_cmd_rad_s: f64,
    /// V̇ reported in telemetry, m/s²: the commanded V̇_c of a 2×2 solve (even when it saturates
    /// φ), the model's V̇ at the returned α of a 1-D solve, 0 for the open-loop laws.
    pub(super) v_dot_cmd_m_s2: f64,
    /// The model's γ̇ at the returned controls, rad/s (0 for the open-loop laws): what the
    /// γ̇-error estimate ([`GammaDotBias`]) compares the next measured γ̇ with.
    pub(super) gamma_dot_model_rad_s: f64,
    /// The model's V̇ at the returned controls, m/s² (0 for the open-loop laws): what the
    /// V̇-error estimate ([`VDotBias`]) compares the next measured V̇ with.
    pub(super) v_dot_model_m_s2: f64,
}

impl LawOutput {
    /// A command that needs no solve: α and φ as given, converged, zero rates.
    fn open_loop(alpha_rad: f64, status: SolveStatus) -> Self {
        Self {
            alpha_rad,
            phi: 0.0,
            status,
            iterations: 0,
            gamma_dot_cmd_rad_s: 0.0,
            v_dot_cmd_m_s2: 0.0,
            gamma_dot_model_rad_s: 0.0,
            v_dot_model_m_s2: 0.0,
        }
    }

    fn from_solution(s: &law::Solution, phi: f64, v_dot_cmd_m_s2: f64) -> Self {
        Self {
            alpha_rad: s.alpha_rad,
            phi,
            status: s.status,
            iterations: s.iterations,
            gamma_dot_cmd_rad_s: s.gamma_dot_cmd_rad_s,
            v_dot_cmd_m_s2,
            gamma_dot_model_rad_s: s.rates.gamma_dot_rad_s,
            v_dot_model_m_s2: s.rates.v_dot_m_s2,
        }
    }
}

/// Stage 2: engine schedule and onboard model at `nav` (mutates only the latched schedule and the
/// tables' remembered brackets).
#[cfg_attr(not(target_os = "none"), inline(always))]
pub(super) fn schedule(
    cfg: &GuidanceConfig,
    tables: &mut OnboardTables,
    sched: &mut Schedule,
    phase: Phase,
    nav: &NavInput,
    previous: Option<&Previous>,
    sin_gamma_q_max: f64,
) -> Scheduled {
    // By reference: the configuration is read where it is used, not copied.
    let planet = &cfg.planet;
    let law = &cfg.law;
    let design = &cfg.design;
    let radius = planet.radius_m + nav.altitude_m;
    let engine_before = sched.air_breather;
    let engine = sched.select(phase, nav.mach, previous.map(|p| p.mach), law.mach_switch);
    // The aerodynamics and the scheduled air-breather's C_T (the other engine's is not read).
    let sample = tables.sample_engines_at(
        nav.mach,
        nav.speed_m_s,
        engine == AirBreather::Turboramjet,
        engine == AirBreather::RamScramjet,
    );
    let mut event_tag = 0.0;
    if engine_before == AirBreather::Turboramjet && engine == AirBreather::RamScramjet {
        if let Some(p) = previous {
            event_tag = phase::event_tag(
                phase::crossing_fraction(p.mach, nav.mach, law.mach_switch),
                nav.tick.saturating_sub(p.tick),
            );
        }
    }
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
    // Persistence: the previous estimate near THR, from a sample of nearly the same speed and
    // mass (one outlying V or m cannot light the rocket; crate::phase::PERSIST_SPEED_MASS_FRAC).
    let prev_pct = previous
        .filter(|p| p.speed_and_mass_near(nav.speed_m_s, nav.mass_kg))
        .map(|p| p.ab_thrust_to_weight_pct);
    let lit_before = sched.rocket_lit;
    let rocket_on = sched.thr_trigger(phase, tw_pct, prev_pct, design.thr);
    if phase == Phase::PullUp && rocket_on && !lit_before {
        if let (Some(p), Some(prev)) = (prev_pct, previous) {
            event_tag = phase::event_tag(
                phase::crossing_fraction(p, tw_pct, design.thr),
                nav.tick.saturating_sub(prev.tick),
            );
        }
    }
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
    let q_safe = if nav.q_pa > 1.0 { nav.q_pa } else { 1.0 };
    // Onboard free-stream stagnation temperature: T0 = p/(ρR), ρ = 2q/V², T_t0 = T0·(1 + 0.2·M²).
    let t_static =
        model::static_temperature_from_air_data_k(nav.static_pressure_pa, nav.q_pa, nav.speed_m_s);
    let x1 = model::heat_release_parameter(model::stagnation_temperature_k(t_static, nav.mach));
    let q_dot_cmd = clamp(
        (design.q_cruise_pa - nav.q_pa) / law.tau_q_s,
        -law.q_dot_max_pa_s,
        law.q_dot_max_pa_s,
    );
    Scheduled {
        engine,
        ab_full_thrust_n: ab_full,
        ab_thrust_to_weight_pct: tw_pct,
        rocket_on,
        rocket_thrust_n: rocket_thrust,
        table_out_of_range: sample.aero_out_of_range,
        radius_m: radius,
        trig: GammaTrig::of(nav.gamma_rad),
        fc: FlightCondition {
            speed_m_s: nav.speed_m_s,
            gamma_rad: nav.gamma_rad,
            radius_m: radius,
            mass_kg: nav.mass_kg,
            q_pa: nav.q_pa,
            mu_m3_s2: planet.mu_m3_s2,
            omega_rad_s: planet.omega_rad_s,
        },
        fm: ForceModel {
            aero: sample.aero,
            reference_area_m2: cfg.vehicle.reference_area_m2,
            ab_full_thrust_n: ab_full,
            rocket_thrust_n: rocket_thrust,
        },
        limits: Limits {
            alpha_min_rad: law.alpha_min_rad,
            alpha_max_rad: law.alpha_max_rad,
            phi_min: law.phi_min,
        },
        q_safe_pa: q_safe,
        q_dot_cmd_pa_s: q_dot_cmd,
        qhold: QHold {
            q_dot_cmd_pa_s: q_dot_cmd,
            q_pa: q_safe,
            scale_height_m: nav.density_scale_height_m,
            speed_m_s: nav.speed_m_s,
            gamma_rad: nav.gamma_rad,
            tau_gamma_s: law.tau_gamma_s,
            gamma_max_rad: law.gamma_q_max_rad,
            gamma_dot_bias_rad_s: 0.0,
        },
        sin_gamma_q_max,
        heat_release_x1: x1,
        event_tag_periods: event_tag,
        v_dot_bias_m_s2: 0.0,
    }
}

/// The flight-path-angle reference of the γ tracking in the initial ascent and the pull-up
/// ([`LawParameters::tau_gamma_track_s`]; SI units, ticks as the kernel's integer time).
///
/// On the first accepted input of a tracked phase the reference is latched at the measured γ,
/// `γ_ref(k) = γ_entry + γ̇_design·(k − k_entry − τ_tag)·Δt` (τ_tag the time tag of the phase's
/// first command: the reference starts when the phase takes effect, [`crate::phase`],
/// "Time-tagged events"), and the phase law commands
/// `γ̇_c = γ̇_design + clamp((γ_ref − γ)/τ, ±γ_q,max/τ)`. The open-loop laws integrate the
/// model's γ̇ only: a lift or mass error of a few per cent makes the real γ̇ differ from
/// γ̇_design by more than γ̇_design itself (−4.5 % lift at 250 m/s: −1.8e-3 rad/s against
/// +1.18e-3 rad/s commanded, the initial ascent sinks; +1.6 % lift in the pull-up: +2.4e-5 rad/s
/// against +1.02e-5, the vehicle climbs out of the air-breathing corridor). With the feedback
/// the error is bounded by `τ·Δγ̇_model`. `τ = 0` keeps the open-loop law bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GammaTrack {
    /// Phase code the reference belongs to (0: none latched yet).
    phase_code: u8,
    /// Tick of the phase's first accepted input.
    tick0: u64,
    /// Time tag of that input's command, in guidance periods [0, 1].
    tag0_periods: f64,
    /// Measured γ at that input, rad.
    gamma0_rad: f64,
}

impl GammaTrack {
    /// The commanded γ̇ of `tracked` when the step's `phase` is that phase, rad/s: `rate_rad_s`
    /// plus the tracking correction (module docs of [`GammaTrack`]); `rate_rad_s` itself when
    /// tracking is off (τ = 0) or the phase is another one. Latches the reference on the
    /// phase's first input, whose command carries the time tag `entry.tag_periods`: γ_entry is
    /// then the measured γ extrapolated to the tagged time along the slope from `entry.previous`
    /// ([`PhaseEntry`]). Non-finite intermediate values give the design rate.
    pub fn rate_command_rad_s(
        &mut self,
        phase: Phase,
        tracked: Phase,
        rate_rad_s: f64,
        nav: &NavInput,
        law: &LawParameters,
        entry: PhaseEntry,
    ) -> f64 {
        let tau = law.tau_gamma_track_s;
        if phase != tracked || !(tau > 0.0) {
            return rate_rad_s;
        }
        if self.phase_code != tracked.code() {
            *self = Self {
                phase_code: tracked.code(),
                tick0: nav.tick,
                tag0_periods: entry.tag_periods,
                gamma0_rad: gamma_at_tag(nav, entry.tag_periods, entry.previous),
            };
        }
        let dt = (nav.tick.saturating_sub(self.tick0) as f64 - self.tag0_periods)
            * law.guidance_period_s;
        let gamma_ref = self.gamma0_rad + rate_rad_s * dt;
        let bound = law.gamma_q_max_rad / tau;
        let correction = clamp((gamma_ref - nav.gamma_rad) / tau, -bound, bound);
        let c = rate_rad_s + correction;
        if c.is_finite() {
            c
        } else {
            rate_rad_s
        }
    }
}

/// How a phase's first command starts (for [`GammaTrack`]'s latch).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PhaseEntry {
    /// The command's time tag, guidance periods [0, 1].
    pub tag_periods: f64,
    /// The previous accepted input's (tick, γ rad), if any.
    pub previous: Option<(u64, f64)>,
}

/// The measured γ of `nav` extrapolated `tag_periods` of a period ahead along the slope from
/// `previous` ((tick, γ rad) of the previous accepted input), rad; γ itself without a tag, a
/// previous input, or a finite result.
fn gamma_at_tag(nav: &NavInput, tag_periods: f64, previous: Option<(u64, f64)>) -> f64 {
    match previous {
        Some((tick, gamma)) if tag_periods > 0.0 && nav.tick > tick => {
            let slope = (nav.gamma_rad - gamma) / (nav.tick - tick) as f64;
            let g = nav.gamma_rad + tag_periods * slope;
            if g.is_finite() {
                g
            } else {
                nav.gamma_rad
            }
        }
        _ => nav.gamma_rad,
    }
}

/// The onboard estimate δ̂ of the model's γ̇ error in phases 1–3
/// ([`LawParameters::tau_gamma_dot_bias_s`]; SI units).
///
/// ```text
/// γ̇_meas = (γ_k − γ_{k−1})/Δt,   Δt = (k − k_prev)·Δt_tick
/// δ̂ ← clamp(δ̂ + min(Δt/τ_δ, 1)·(γ̇_meas − γ̇_model,k−1 − δ̂), ±γ_q,max/τ_γ)
/// ```
///
/// with γ̇_model,k−1 the model's γ̇ at the previous accepted step's controls. The laws then ask
/// the model for `γ̇_desired − δ̂`, so the *real* γ̇ follows the law: an integral action on the
/// flight-path rate that removes the steady error a lift (or mass) mismatch leaves in the
/// P-type q-hold (−5 % lift at Mach 3: a 0.6° γ lag, q 13–25 kPa above q_cruise). The
/// filter's time constant averages the differenced navigation noise. The estimate is frozen
/// outside phases 1–3 and on the first input of the flight; `τ_δ = 0` keeps δ̂ = 0.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GammaDotBias {
    /// The estimate of the γ̇ error (rad/s) over γ (rad).
    est: RateError,
}

impl GammaDotBias {
    /// Update δ̂ with the step's input (phases 1–3 only) and return the δ̂ to use this step,
    /// rad/s (0 when the estimator is off).
    pub fn update(&mut self, phase: Phase, nav: &NavInput, law: &LawParameters) -> f64 {
        let tau = law.tau_gamma_dot_bias_s;
        if !(tau > 0.0) || phase > Phase::PullUp {
            return 0.0;
        }
        let bound = law.gamma_q_max_rad / law.tau_gamma_s;
        self.est
            .update(nav.tick, nav.gamma_rad, tau, law.guidance_period_s, bound)
    }

    /// Remember the step's input and the model's γ̇ at its command (counted in the estimate in
    /// phases 1–3 only; kept with weight 0 after them, [`RateError`]). A command
    /// with time tag τ (`tag_periods`) is flown only for the last (1 − τ) of the period, the
    /// previous one before it: the model's γ̇ over the period is the blend
    /// `γ̇_model + τ·(γ̇_model,prev − γ̇_model)` ([`crate::phase`], "Time-tagged events").
    pub fn record(
        &mut self,
        phase: Phase,
        nav: &NavInput,
        gamma_dot_model_rad_s: f64,
        tag_periods: f64,
    ) {
        self.est.record(
            phase <= Phase::PullUp,
            nav.tick,
            nav.gamma_rad,
            gamma_dot_model_rad_s,
            tag_periods,
        );
    }
}

/// The first-order estimate shared by [`GammaDotBias`] and [`VDotBias`]: of the error of a
/// model rate ẋ_model against the measured one, `(x_k − x_{k−1})/Δt`, low-pass filtered with
/// gain `w·min(Δt/τ, 1)` and bounded (units: those of ẋ). `w` is the share of the measured
/// period flown inside the estimator's segment: 1, except on the segment's first period when
/// its first command is time-tagged (τ), which is flown on the previous segment's command for
/// its first τ: `w = 1 − τ` ([`RateError::record`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct RateError {
    /// The previous step ([`RateSample`]), active or not.
    previous: Option<RateSample>,
    /// The estimate.
    estimate: f64,
}

/// One step remembered by [`RateError`] (SI units, those of x and ẋ).
#[derive(Debug, Clone, Copy, PartialEq)]
struct RateSample {
    /// Tick of the step's input [guidance ticks].
    tick: u64,
    /// The measured x of the step's input.
    x: f64,
    /// The model's ẋ over the step's period (blended over a tagged period).
    model: f64,
    /// Share of the step's period that counts in the estimate [0, 1]: 0 outside the
    /// estimator's segment (and on a first step tagged τ = 1, whose period is all the previous
    /// segment's: the step after it then counts as the segment's first again, which only
    /// matters if it is tagged too).
    weight: f64,
}

impl RateError {
    /// One update from the input's (tick, x) with time constant `tau_s` (> 0), tick period
    /// `period_s` and bound ±`bound`; returns the estimate.
    fn update(&mut self, tick: u64, x: f64, tau_s: f64, period_s: f64, bound: f64) -> f64 {
        if let Some(p) = self.previous {
            let dt = tick.saturating_sub(p.tick) as f64 * period_s;
            if p.weight > 0.0 && dt > 0.0 {
                let measured = (x - p.x) / dt;
                let gain = clamp(dt / tau_s, 0.0, 1.0) * p.weight;
                let raw = self.estimate + gain * (measured - p.model - self.estimate);
                // A non-finite update (it cannot come from a validated input) is skipped, not
                // clamped: the clamp maps NaN to its lower bound.
                if raw.is_finite() {
                    self.estimate = clamp(raw, -bound, bound);
                }
            }
        }
        self.estimate
    }

    /// Remember (tick, x) and the model's rate at the step's command, blended over a tagged
    /// period with the previous step's (`ẋ_model + τ·(ẋ_model,prev − ẋ_model)`, the previous
    /// step inside the segment or not); its period counts in the next update only when
    /// `active`, with weight 1 − τ on the segment's first step (the part of the period flown
    /// on this step's command: continuous as the crossing moves across a tick, where τ goes
    /// from 1 on one tick to 0 on the next) and 1 after it.
    fn record(&mut self, active: bool, tick: u64, x: f64, model: f64, tag_periods: f64) {
        let (model, weight) = match self.previous {
            Some(p) if tag_periods > 0.0 => (
                model + tag_periods * (p.model - model),
                if p.weight > 0.0 {
                    1.0
                } else {
                    1.0 - tag_periods.min(1.0)
                },
            ),
            _ => (model, 1.0),
        };
        self.previous = if model.is_finite() {
            Some(RateSample {
                tick,
                x,
                model,
                weight: if active { weight } else { 0.0 },
            })
        } else {
            None
        };
    }
}

/// Bound of the onboard V̇-error estimate ([`VDotBias`]), m/s²: about twice the handover
/// acceleration of the reference mission (1.09 m/s²), far above what a ±10 % drag error leaves
/// at the cruise's drag (≈ 0.2 m/s²), so it only limits a runaway of a faulty input.
pub const V_DOT_BIAS_MAX_M_S2: f64 = 2.0;

/// The onboard estimate ε̂ of the model's V̇ error in the ram/scramjet cruise
/// ([`LawParameters::tau_v_dot_bias_s`]; SI units): the acceleration feedback of the handover
/// cruise.
///
/// ```text
/// V̇_meas = (V_k − V_{k−1})/Δt,   Δt = (k − k_prev)·Δt_tick
/// ε̂ ← clamp(ε̂ + min(Δt/τ_v, 1)·(V̇_meas − V̇_model,k−1 − ε̂), ±V_DOT_BIAS_MAX_M_S2)
/// ```
///
/// with V̇_model,k−1 the model's V̇ at the previous accepted step's controls. The handover
/// cruise then asks the model for `a_h − ε̂`, so the *real* acceleration holds a_h (the
/// open-loop law held the model's: a vehicle with 10 % more drag than its onboard model cruised
/// ≈ 18 % slower, and the longer cruise, not the drag itself, burned most of its extra LH2).
/// The estimate runs only while the ram/scramjet flies the cruise: it starts from 0 at the
/// engine switch (the turboramjet's error is another engine's; the switch's first period, flown
/// on the turboramjet for its tag τ, counts with weight 1 − τ, [`RateError`]) and is frozen elsewhere;
/// `τ_v = 0` keeps ε̂ = 0 (the paper's law bit for bit).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VDotBias {
    /// The estimate of the V̇ error (m/s²) over V (m/s).
    est: RateError,
}

impl VDotBias {
    /// Update ε̂ with the step's input (the ram/scramjet cruise only) and return the ε̂ to use
    /// this step, m/s² (0 when the estimator is off or outside that segment).
    pub fn update(
        &mut self,
        phase: Phase,
        engine: AirBreather,
        nav: &NavInput,
        law: &LawParameters,
    ) -> f64 {
        let tau = law.tau_v_dot_bias_s;
        if !(tau > 0.0) || phase != Phase::Cruise || engine != AirBreather::RamScramjet {
            return 0.0;
        }
        self.est.update(
            nav.tick,
            nav.speed_m_s,
            tau,
            law.guidance_period_s,
            V_DOT_BIAS_MAX_M_S2,
        )
    }

    /// Remember the step's input and the model's V̇ at its command (counted in the estimate in
    /// the ram/scramjet cruise only; elsewhere kept with weight 0, so that the switch's tagged
    /// first period can be blended with the turboramjet's model, [`RateError`]). A tagged
    /// command's period is flown partly on the
    /// previous command: the model's V̇ over it is the blend
    /// `V̇_model + τ·(V̇_model,prev − V̇_model)`, as in [`GammaDotBias::record`].
    pub fn record(
        &mut self,
        phase: Phase,
        engine: AirBreather,
        nav: &NavInput,
        v_dot_model_m_s2: f64,
        tag_periods: f64,
    ) {
        self.est.record(
            phase == Phase::Cruise && engine == AirBreather::RamScramjet,
            nav.tick,
            nav.speed_m_s,
            v_dot_model_m_s2,
            tag_periods,
        );
    }
}

/// Phase 1: γ̇_c = γ̇_ascent (with the γ tracking of [`GammaTrack`] when on) and
/// `V̇_c = (V/2)·(q̇_c/q + V·sinγ/H)`, 2×2 solve for (α, φ).
#[cfg_attr(not(target_os = "none"), inline(always))]
pub(super) fn initial_ascent(
    s: &Scheduled,
    nav: &NavInput,
    gamma_dot_cmd_rad_s: f64,
    guess: (f64, f64),
    alpha_trig: &mut AlphaTrig,
) -> LawOutput {
    let q_dot_cmd = s.q_dot_cmd_pa_s;
    let q_safe = s.q_safe_pa;
    let v_dot_cmd = 0.5
        * nav.speed_m_s
        * (q_dot_cmd / q_safe + nav.speed_m_s * s.trig.sin / nav.density_scale_height_m);
    let sol = law::solve_alpha_phi_cmd(
        &s.fc,
        &s.fm,
        &RateCommand::fixed(gamma_dot_cmd_rad_s),
        v_dot_cmd,
        guess,
        &s.limits,
        s.trig,
        alpha_trig,
    );
    LawOutput::from_solution(&sol, sol.phi, v_dot_cmd)
}

/// The turboramjet's last two cruise samples, for the handover acceleration (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Handover {
    /// (Mach [-], V̇ m/s²) of the step before the last turboramjet cruise step.
    pub previous: (f64, f64),
    /// (Mach [-], V̇ m/s²) of the last turboramjet cruise step.
    pub last: (f64, f64),
}

impl Handover {
    /// Record a turboramjet cruise step at `mach` with the model's `v_dot_m_s2` (non-finite
    /// values are not recorded).
    pub fn record(&mut self, mach: f64, v_dot_m_s2: f64) {
        if mach.is_finite() && v_dot_m_s2.is_finite() {
            self.previous = self.last;
            self.last = (mach, v_dot_m_s2);
        }
    }

    /// The acceleration at the switch Mach `mach_switch`, m/s²: the last two samples
    /// extrapolated linearly in Mach, `a = a₁ + (a₁ − a₀)·r`, `r = (M_sw − M₁)/(M₁ − M₀)`
    /// clamped to [0, 2] (the last sample, when the two do not bracket a usable slope). This
    /// makes the handover independent of where the last guidance tick falls before the switch
    /// (a tick-sampled value moved the payload in steps: docs/model.md, "The cruise throttle").
    pub fn accel_at_switch_m_s2(&self, mach_switch: f64) -> f64 {
        let ((m0, a0), (m1, a1)) = (self.previous, self.last);
        let dm = m1 - m0;
        if !(dm > 0.0) || !(m0 > 0.0) {
            return a1;
        }
        let r = clamp((mach_switch - m1) / dm, 0.0, 2.0);
        let a = a1 + (a1 - a0) * r;
        if a.is_finite() {
            a
        } else {
            a1
        }
    }
}

/// Phase 2: q-hold, the paper's cruise ("φ keeps increasing along the flight path until it
/// saturates, then α alone holds q").
///
/// * Turboramjet (and no air-breather): φ = 1, a 1-D solve for α with the model's own V̇; that
///   V̇ is recorded in `handover` every such step ([`Handover`]: the acceleration the vehicle
///   has when the Mach-3 switch comes, extrapolated to the switch Mach).
/// * Ram/scramjet, not saturated, [`CruiseThrottle::Handover`] (the default): a **bumpless
///   handover**. The new engine keeps the acceleration the turboramjet had at the switch,
///   `V̇_c = a_h` (times `(M/M_sw)^n` with `n = cruise_accel_mach_exponent`, M/M_sw floored at 1;
///   n = 0 is a_h itself, bit for bit), with a 2×2 solve for (α, φ) at q-hold. φ follows the thrust the vehicle needs
///   for a_h (it rises as C_T(M) falls, dips where the drag falls faster); when it reaches 1 the
///   law is saturated (the paper's third thrust maximum; α alone holds q from then on). The
///   throttle never exceeds the effective-specific-impulse optimum φ* ([`law::cruise_throttle`],
///   drag at the current α, `guess.0`) on any exit of the 2×2 solve: if φ* is lower, or the 2×2
///   solve saturates while φ* < 1, φ = φ* with a 1-D solve for α. Without a usable handover
///   acceleration (non-finite or ≤ 0: the switch did not happen in the cruise), φ = φ*. A
///   small positive a_h flies a slow, fuel-hungry cruise (T ≈ D): the design pays for it, and the
///   payload is continuous in a_h down to 0 but jumps there to the φ* law.
/// * Ram/scramjet, not saturated, [`CruiseThrottle::MaxEffectiveIsp`]: φ = φ* on every step, a
///   1-D solve for α (the fuel-optimal cruise at fixed q).
///
/// Saturation latches `sj_saturated` only when the law asks for φ = 1 on two consecutive
/// accepted steps (`sat_pending` remembers the first): one outlying input cannot latch it (the
/// persistence rule of [`crate::phase`]). Status: the solve's, reported as `PhiSaturated` when φ
/// is 1 on this tick and `PhiAtMinimum` when φ* sits at φ_min.
#[allow(clippy::too_many_arguments)]
#[cfg_attr(not(target_os = "none"), inline(always))]
pub(super) fn cruise(
    s: &Scheduled,
    mach: f64,
    law_p: &LawParameters,
    guess: (f64, f64),
    sj_saturated: &mut bool,
    sat_pending: &mut bool,
    handover: &mut Handover,
    alpha_trig: &mut AlphaTrig,
) -> LawOutput {
    let v_dot_bias_m_s2 = s.v_dot_bias_m_s2;
    let qhold = RateCommand::qhold(s.qhold, s.sin_gamma_q_max);
    if s.engine != AirBreather::RamScramjet || *sj_saturated {
        let sol = law::solve_alpha_cmd(
            &s.fc, &s.fm, &qhold, 1.0, guess.0, &s.limits, s.trig, alpha_trig,
        );
        if s.engine == AirBreather::Turboramjet && sol.status == SolveStatus::Converged {
            handover.record(mach, sol.rates.v_dot_m_s2);
        }
        return LawOutput::from_solution(&sol, 1.0, sol.rates.v_dot_m_s2);
    }
    let a = if guess.0.is_finite() { guess.0 } else { 0.0 };
    let cl = s.fm.aero.cl(a);
    let drag_model = s.fc.q_pa * s.fm.reference_area_m2 * s.fm.aero.cd(cl);
    // The fuel-optimal cap φ* sees the estimated V̇ error as extra drag (m·(−ε̂)): the drag the
    // vehicle actually flies against, as far as the estimate can tell thrust and drag apart.
    let drag = if v_dot_bias_m_s2 == 0.0 {
        drag_model
    } else {
        drag_model - s.fc.mass_kg * v_dot_bias_m_s2
    };
    let phi_opt = law::cruise_throttle(
        drag,
        s.fm.ab_full_thrust_n,
        s.heat_release_x1,
        s.limits.phi_min,
    );
    // The acceleration asked of the ram/scramjet: the handover's a_h at the switch, growing
    // as (M/M_sw)^n after it (n = `cruise_accel_mach_exponent`; n = 0 is a_h itself, the same
    // bits; n = 2 is the acceleration that holds q at the switch's flight-path angle in an
    // isothermal layer, V̇ = V²·sinγ/(2H)).
    let a_sw = handover.accel_at_switch_m_s2(law_p.mach_switch);
    let n = law_p.cruise_accel_mach_exponent;
    let a_h = if n == 0.0 {
        a_sw
    } else {
        a_sw * math::pow((mach / law_p.mach_switch).max(1.0), n)
    };
    // The model is asked for a_h minus its estimated V̇ error (VDotBias; a_h itself without one).
    let a_model = if v_dot_bias_m_s2 == 0.0 {
        a_h
    } else {
        a_h - v_dot_bias_m_s2
    };
    let mut held: Option<LawOutput> = None;
    let mut saturating = false;
    if law_p.cruise_throttle == CruiseThrottle::Handover && a_h.is_finite() && a_h > 0.0 {
        let sol = law::solve_alpha_phi_cmd(
            &s.fc, &s.fm, &qhold, a_model, guess, &s.limits, s.trig, alpha_trig,
        );
        if sol.status == SolveStatus::PhiSaturated {
            if phi_opt >= 1.0 {
                held = Some(LawOutput::from_solution(&sol, 1.0, a_model));
                saturating = true;
            }
        } else if sol.phi <= phi_opt {
            held = Some(LawOutput::from_solution(&sol, sol.phi, a_model));
        }
    }
    let out = match held {
        Some(out) => out,
        None => {
            let sol = law::solve_alpha_cmd(
                &s.fc, &s.fm, &qhold, phi_opt, guess.0, &s.limits, s.trig, alpha_trig,
            );
            let mut out = LawOutput::from_solution(&sol, phi_opt, sol.rates.v_dot_m_s2);
            if phi_opt >= 1.0 {
                saturating = true;
                if sol.status == SolveStatus::Converged {
                    out.status = SolveStatus::PhiSaturated;
                }
            } else if phi_opt <= s.limits.phi_min && sol.status == SolveStatus::Converged {
                out.status = SolveStatus::PhiAtMinimum;
            }
            out
        }
    };
    if saturating {
        if *sat_pending {
            *sj_saturated = true;
        }
        *sat_pending = true;
    } else {
        *sat_pending = false;
    }
    out
}

/// Phase 3: γ̇_c = γ̇_pull (with the γ tracking of [`GammaTrack`] when on) at full throttle
/// (φ = 0 once the air-breather is off), 1-D solve for α.
#[cfg_attr(not(target_os = "none"), inline(always))]
pub(super) fn pull_up(
    s: &Scheduled,
    gamma_dot_cmd_rad_s: f64,
    alpha_prev_rad: f64,
    alpha_trig: &mut AlphaTrig,
) -> LawOutput {
    let phi = if s.engine == AirBreather::Off {
        0.0
    } else {
        1.0
    };
    let sol = law::solve_alpha_cmd(
        &s.fc,
        &s.fm,
        &RateCommand::fixed(gamma_dot_cmd_rad_s),
        phi,
        alpha_prev_rad,
        &s.limits,
        s.trig,
        alpha_trig,
    );
    LawOutput::from_solution(&sol, phi, sol.rates.v_dot_m_s2)
}

/// Phase 4: constant pitch, `α = θ_hold − γ` within the α limits (α-limited otherwise).
pub(super) fn orbit_insertion(
    nav: &NavInput,
    law_p: &LawParameters,
    pitch_hold_rad: f64,
) -> LawOutput {
    let a = clamp(
        pitch_hold_rad - nav.gamma_rad,
        law_p.alpha_min_rad,
        law_p.alpha_max_rad,
    );
    let st = if a == pitch_hold_rad - nav.gamma_rad {
        SolveStatus::Converged
    } else {
        SolveStatus::AlphaLimited
    };
    LawOutput::open_loop(a, st)
}

/// After burnout: α = 0 (clamped to the limits), everything off.
pub(super) fn coast(law_p: &LawParameters) -> LawOutput {
    LawOutput::open_loop(
        clamp(0.0, law_p.alpha_min_rad, law_p.alpha_max_rad),
        SolveStatus::Converged,
    )
}
