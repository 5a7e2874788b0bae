//! The guidance kernel: [`Guidance`] = configuration + tables + run state ([`GuidanceState`]), and
//! its one step.
//!
//! [`Guidance::step`] is a pure function of the state and the input (PX4-style `update()` over
//! small per-mode functions), in four stages:
//!
//! 1. **validate** the [`NavInput`] ([`crate::validate`]): a non-finite field, a value outside its
//!    plausibility band, air data out of their domain or contradicting each other, speed below
//!    [`crate::io::MIN_SPEED_M_S`], or a tick not after the last accepted one or more than
//!    [`validate::MAX_TICK_JUMP`] ahead rejects the input: the previous command is held with
//!    [`Faults::INPUT_REJECTED`] plus the reasons ([`crate::io`] lists the flags). A rejected
//!    input changes nothing but the tick re-anchoring run ([`validate::TickGate`]: a tick-only
//!    rejection extends it, any other rejection breaks it);
//! 2. **schedule** the engines ([`crate::schedule`]: Mach-3 switch, THR rocket ignition) and build
//!    the onboard model at the input ([`crate::model`]): full air-breathing thrust
//!    `T_ab = C_T(M)·k_T·q·A_inlet`, rocket estimate `T_rk = max(F_vac − p·A_exit, 0)` (A_exit
//!    the effective exit area η_F·A_e, [`crate::VehicleModel::rocket_exit_area_m2`]), the q
//!    command `q̇_c = clamp((q_cruise − q)/τ_q, ±q̇_max)`;
//! 3. run the **phase law** of the current phase, one private function each in the private
//!    submodule `laws`, each returning a named `LawOutput` (equations in
//!    [`crate::law`]): initial ascent (2×2 solve at `γ̇_ascent`,
//!    `V̇_c = (V/2)·(q̇_c/q + V·sinγ/H)`), cruise (q-hold, 2×2 while the ram/scramjet throttle is
//!    free, 1-D at φ = 1 once saturated; the turboramjet cruise is always at φ = 1), pull-up (1-D
//!    at `γ̇_pull`), orbit insertion (`α = θ_hold − γ`) and coast (α = 0 clamped); then the
//!    actuator clamp, the telemetry and the onboard apogee ([`crate::orbit::apogee_radius_m`]);
//!    with the rocket lit (pull-up after THR, orbit insertion) the cut-off predicate of
//!    [`crate::coast`] (vacuum apogee, and the post-drag coast prediction near the target);
//! 4. **transition** ([`crate::phase::transition`]): the next phase, with point C at the
//!    propellant-utilization pull-up Mach of [`crate::pu`] (M_pull itself when its gains are 0).
//!    The command keeps the step's phase, except on burnout: the burnout transition, decided
//!    once (a confirmed cut-off *and* the persistence rule), already gives this step's command
//!    the coast configuration (phase `Coast`, every engine off, the coast attitude
//!    [`crate::coast::coast_alpha_rad`]): the rocket is cut in the step that takes the
//!    transition, not one tick late, and never in a step that does not (a coast command is
//!    final for the host, which latches its engines off on it). Every trigger and engine latch
//!    needs the previous accepted input near it (the persistence rule of [`crate::phase`]), so
//!    one outlying input cannot change the phase, latch an engine, or cut the rocket.
//!
//! **Time tags.** An engine event latched in stage 2 (Mach-3 switch, THR ignition) tags this
//! step's command, a phase event of stage 4 (points C and E) the new phase's first command, with
//! the crossing's position in the sampling period ([`Command::time_tag_periods`],
//! [`crate::phase`] "Time-tagged events"); every other command has tag 0.
//!
//! Every telemetry field is finite (a non-finite value is reported as 0, the apogee as 1e12 m).
//!
//! The whole state has the fixed size [`GUIDANCE_STATE_BYTES`]; nothing allocates, nothing
//! panics, every comparison takes the safe branch on NaN.

mod laws;

use crate::coast;
use crate::config::{ConfigError, DesignParameters, GuidanceConfig, LawParameters};
use crate::io::{Command, Faults, NavInput, Telemetry};
use crate::law::{AlphaTrig, SolveStatus};
use crate::math;
use crate::model::OnboardTables;
use crate::orbit;
use crate::phase::{self, Phase, Previous, TransitionInput};
use crate::pu;
use crate::reference;
use crate::schedule::{AirBreather, Schedule};
use crate::validate::{self, TickGate};
use laws::{coast, cruise, initial_ascent, orbit_insertion, pull_up, schedule};

/// The kernel's run state: everything [`Guidance::step`] changes, apart from the tables'
/// remembered lookup brackets (kept in [`OnboardTables`]) and the solves' `sin α`, `cos α` memo
/// (kept in [`Guidance`]): they change only the cost, not any value. The configuration never
/// changes after [`Guidance::new`].
#[derive(Debug, Clone)]
pub struct GuidanceState {
    /// Current flight phase.
    phase: Phase,
    /// Latched engine schedule.
    schedule: Schedule,
    /// Last command returned (held on a rejected input).
    last: Command,
    /// The tick reference: last accepted tick and re-anchoring run.
    ticks: TickGate,
    /// What the previous accepted step saw (persistence rule of [`crate::phase`]).
    previous: Option<Previous>,
    /// True once the cruise's ram/scramjet throttle has saturated (then α alone holds q).
    sj_saturated: bool,
    /// The previous accepted cruise step asked for full ram/scramjet throttle (the saturation
    /// latch needs two in a row).
    sat_pending: bool,
    /// The last two turboramjet cruise steps, (Mach [-], model V̇ m/s²), newest last (the
    /// ram/scramjet keeps the acceleration extrapolated from them to the switch Mach: the
    /// bumpless handover of [`laws`]'s cruise); zeros before.
    handover: laws::Handover,
    /// Pitch θ held through the orbit insertion, rad (latched at point E).
    pitch_hold_rad: f64,
    /// Throttle guess for the next 2×2 solve (last throttle of phases 1–2) [-].
    phi_guess: f64,
    /// The flight-path-angle reference of the γ tracking (initial ascent and pull-up), latched
    /// on the phase's first accepted input ([`laws::GammaTrack`]).
    gamma_track: laws::GammaTrack,
    /// The onboard estimate of the model's γ̇ error in phases 1–3 ([`laws::GammaDotBias`]).
    gamma_dot_bias: laws::GammaDotBias,
    /// The onboard estimate of the model's V̇ error in the ram/scramjet cruise
    /// ([`laws::VDotBias`]).
    v_dot_bias: laws::VDotBias,
    /// The time-sliced coast predictor of the cut-off (advanced on armed steps).
    predictor: coast::CoastPredictor,
    /// Time tag of the current phase's first command, in guidance periods [0, 1]: set by the
    /// transition into the phase (points C and E, [`crate::phase`] "Time-tagged events"),
    /// consumed by that first command.
    pending_tag_periods: f64,
    /// Propellant utilization: the tank-aware pull-up Mach ([`crate::pu`]).
    pu: pu::Utilization,
}

impl GuidanceState {
    /// State at take-off: phase 1, turboramjets, α = 0 (clamped to the limits), φ = φ_min.
    fn take_off(law: &LawParameters) -> Self {
        let alpha0 = clamp(0.0, law.alpha_min_rad, law.alpha_max_rad);
        Self {
            phase: Phase::InitialAscent,
            schedule: Schedule::new(),
            last: Command {
                tick: 0,
                phase: Phase::InitialAscent,
                alpha_rad: alpha0,
                turboramjet_throttle: law.phi_min,
                ramscramjet_throttle: 0.0,
                rocket_on: false,
                time_tag_periods: 0.0,
                faults: Faults::empty(),
                telemetry: Telemetry::default(),
            },
            ticks: TickGate::default(),
            previous: None,
            sj_saturated: false,
            sat_pending: false,
            handover: laws::Handover::default(),
            pitch_hold_rad: 0.0,
            phi_guess: 0.5,
            gamma_track: laws::GammaTrack::default(),
            gamma_dot_bias: laws::GammaDotBias::default(),
            v_dot_bias: laws::VDotBias::default(),
            predictor: coast::CoastPredictor::new(),
            pending_tag_periods: 0.0,
            pu: pu::Utilization::default(),
        }
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }
    /// The latched engine schedule.
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }
    /// The last command returned.
    pub fn last_command(&self) -> &Command {
        &self.last
    }
    /// Tick of the last accepted input (`None` before the first).
    pub fn last_tick(&self) -> Option<u64> {
        self.ticks.last()
    }
    /// What the previous accepted step saw (`None` before the first).
    pub fn previous(&self) -> Option<&Previous> {
        self.previous.as_ref()
    }
    /// Pitch held through the orbit insertion, rad (0 before point E).
    pub fn pitch_hold_rad(&self) -> f64 {
        self.pitch_hold_rad
    }
    /// The time-sliced coast predictor (the host mirrors it: [`crate::coast`]).
    pub fn predictor(&self) -> &coast::CoastPredictor {
        &self.predictor
    }
}

/// The guidance kernel: configuration, tables and run state. Fixed size, no allocation.
#[derive(Debug, Clone)]
pub struct Guidance {
    config: GuidanceConfig,
    tables: OnboardTables,
    state: GuidanceState,
    /// sin(γ_q,max) of the q-hold law, rad → [-]: a constant of the configuration, taken once
    /// here instead of in every cruise solve (the same libm call on the same argument).
    sin_gamma_q_max: f64,
    /// `sin α`, `cos α` of the last α a solve evaluated the rates at ([`crate::law`]'s memo):
    /// a step's solve starts from the previous command's α, where the previous step's solve
    /// ended, so its first evaluation takes no `sin_cos` (the same bits: cost only).
    alpha_trig: AlphaTrig,
}

/// Size of the kernel's whole state ([`Guidance`]: configuration, tables and run state) in bytes
/// on the build target.
pub const GUIDANCE_STATE_BYTES: usize = core::mem::size_of::<Guidance>();
// The kernel's state must stay small enough for a flight computer's static RAM budget.
const _: () = assert!(GUIDANCE_STATE_BYTES < 4096);

/// `x` limited to `[lo, hi]`; NaN gives `lo`.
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
        Ok(Self {
            config,
            tables,
            state: GuidanceState::take_off(&config.law),
            sin_gamma_q_max: math::sin(config.law.gamma_q_max_rad),
            alpha_trig: AlphaTrig::new(),
        })
    }

    /// A kernel with the compiled-in reference tables ([`reference::tables`]).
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

    /// The run state.
    pub fn state(&self) -> &GuidanceState {
        &self.state
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.state.phase
    }

    /// The last command returned.
    pub fn last_command(&self) -> &Command {
        &self.state.last
    }

    /// Hold the last command, answering `tick`, with `flags` and [`Faults::INPUT_REJECTED`].
    fn reject(&mut self, tick: u64, flags: Faults) -> Command {
        let mut c = self.state.last;
        c.tick = tick;
        // A held command is flown for the whole period (its event, if any, has taken effect).
        c.time_tag_periods = 0.0;
        c.faults = flags | Faults::INPUT_REJECTED;
        self.state.last.faults = c.faults;
        c
    }

    /// One guidance step: navigation input in, command out (module docs; equations in
    /// [`crate::law`], [`crate::phase`], [`crate::schedule`]). Total and deterministic.
    // On the bare-metal target the step is inlined into its caller, so its locals share the
    // caller's frame (the PIL firmware's serve loop reuses the dead configuration blob's slot
    // for them): the painted stack of `targets/mps2-an386` measures the step path below that
    // frame (docs/architecture.md, "Processor-in-the-loop").
    #[cfg_attr(target_os = "none", inline(always))]
    pub fn step(&mut self, nav: &NavInput) -> Command {
        let bad = validate::sample_faults(nav);
        let tick_bad = self.state.ticks.check(nav.tick);
        if !bad.is_empty() {
            // Not a tick-only rejection: it ends any re-anchoring run (validate, check 4).
            self.state.ticks.break_run();
            return self.reject(nav.tick, bad | tick_bad);
        }
        // A sound input with a bad tick: rejected, unless it completes a re-anchoring run.
        if !tick_bad.is_empty() && !self.state.ticks.tick_rejected(nav.tick) {
            return self.reject(nav.tick, tick_bad);
        }
        self.state.ticks.accept(nav.tick);
        let cmd = self.update(nav);
        self.state.last = cmd;
        cmd
    }

    /// Stages 2–4 on an accepted input.
    #[cfg_attr(target_os = "none", inline(always))]
    fn update(&mut self, nav: &NavInput) -> Command {
        // By reference, not by copy: the step's frame is on the flight path's stack (PIL).
        let cfg = &self.config;
        let planet = &cfg.planet;
        let law_p = &cfg.law;
        let design = &cfg.design;
        let st = &mut self.state;
        let phase = st.phase;
        // By reference: the previous step's record is replaced only at the end of the step.
        let previous = st.previous.as_ref();
        let bias = st.gamma_dot_bias.update(phase, nav, law_p);
        let mut s = schedule(
            cfg,
            &mut self.tables,
            &mut st.schedule,
            phase,
            nav,
            previous,
            self.sin_gamma_q_max,
        );
        s.qhold.gamma_dot_bias_rad_s = bias;
        s.v_dot_bias_m_s2 = st.v_dot_bias.update(phase, s.engine, nav, law_p);
        // This step's time tag: the phase event that started the phase on the previous step, or
        // an engine event of this step (crate::phase, "Time-tagged events").
        let phase_tag = st.pending_tag_periods;
        st.pending_tag_periods = 0.0;
        let tag = if s.event_tag_periods > phase_tag {
            s.event_tag_periods
        } else {
            phase_tag
        };
        let mut flags = Faults::empty();
        if s.table_out_of_range {
            flags |= Faults::TABLE_OUT_OF_RANGE;
        }
        let alpha_prev = st.last.alpha_rad;
        let guess = (alpha_prev, st.phi_guess);
        // The model is asked for the desired γ̇ minus the estimated model error (exactly the
        // desired rate when there is no estimate).
        let unbias = |rate: f64| if bias == 0.0 { rate } else { rate - bias };
        let entry = laws::PhaseEntry {
            tag_periods: phase_tag,
            previous: previous.map(|p| (p.tick, p.gamma_rad)),
        };
        let gamma_dot_ascent = unbias(st.gamma_track.rate_command_rad_s(
            phase,
            Phase::InitialAscent,
            design.ascent_gamma_rate_rad_s,
            nav,
            law_p,
            entry,
        ));
        let gamma_dot_pull = unbias(st.gamma_track.rate_command_rad_s(
            phase,
            Phase::PullUp,
            design.pullup_gamma_rate_rad_s,
            nav,
            law_p,
            entry,
        ));
        let out = match phase {
            Phase::InitialAscent => {
                initial_ascent(&s, nav, gamma_dot_ascent, guess, &mut self.alpha_trig)
            }
            Phase::Cruise => cruise(
                &s,
                nav.mach,
                law_p,
                guess,
                &mut st.sj_saturated,
                &mut st.sat_pending,
                &mut st.handover,
                &mut self.alpha_trig,
            ),
            Phase::PullUp => pull_up(&s, gamma_dot_pull, alpha_prev, &mut self.alpha_trig),
            Phase::OrbitInsertion => orbit_insertion(nav, law_p, st.pitch_hold_rad),
            Phase::Coast => coast(law_p),
        };
        match out.status {
            SolveStatus::Fallback => flags |= Faults::SOLVE_FALLBACK,
            SolveStatus::AlphaLimited => flags |= Faults::ALPHA_LIMITED,
            _ => {}
        }
        // Actuator limits (the solve already respects them; this is the last line of defence).
        let alpha = clamp(out.alpha_rad, law_p.alpha_min_rad, law_p.alpha_max_rad);
        let phi = if s.engine == AirBreather::Off || phase >= Phase::OrbitInsertion {
            0.0
        } else {
            clamp(out.phi, law_p.phi_min, 1.0)
        };
        if phase <= Phase::Cruise {
            st.phi_guess = phi;
        }
        // The cut-off is armed from rocket ignition: the predicate is the closed form of the
        // sliced predictor's Δ model as it stood after the previous step, then the predictor
        // advances by its bounded slice (crate::coast, "Sliced predictor").
        let armed = s.rocket_on && (phase == Phase::PullUp || phase == Phase::OrbitInsertion);
        let (apogee_alt, cutoff) = if armed {
            let c = st.predictor.step_trig(nav, s.trig, cfg, &self.tables.aero);
            (c.vacuum_apogee_altitude_m, c.confirmed())
        } else {
            let ra = orbit::apogee_radius_trig_m(
                nav.speed_m_s,
                s.trig.sin,
                s.trig.cos,
                s.radius_m,
                planet.omega_rad_s,
                planet.mu_m3_s2,
            );
            (ra - planet.radius_m, false)
        };
        let pitch = alpha + nav.gamma_rad;
        // Propellant utilization: point C at the tank-aware pull-up Mach (crate::pu; exactly
        // design.mach_pull when PU is off).
        // The design itself when the Mach is its own (same bits): no copy of the parameters.
        let mach_pull = st.pu.pull_mach(phase, nav, previous, design, law_p);
        let moved_c;
        let design_c = if mach_pull.to_bits() == design.mach_pull.to_bits() {
            design
        } else {
            moved_c = DesignParameters {
                mach_pull,
                ..*design
            };
            &moved_c
        };
        // Stage 4: the transition (phase module docs). It reads nothing of the command but the
        // pitch above, so it is decided here, once: the burnout it takes (confirmed cut-off
        // *and* the persistence rule) is the very decision that gives this step's own command
        // the coast configuration (phase Coast, every engine off, the coast attitude), not one
        // tick late. A cut-off the persistence rule refuses (one outlying input) gives neither:
        // the host latches its engines off on the first coast command, so the command must
        // never coast while the kernel does not.
        let t = phase::transition(
            phase,
            &TransitionInput {
                solve_status: out.status,
                q_pa: nav.q_pa,
                mach: nav.mach,
                rocket_on: s.rocket_on,
                cutoff,
                pitch_rad: pitch,
                tick: nav.tick,
                previous: previous.copied(),
            },
            design_c,
            law_p,
        );
        let cut_now = phase != Phase::Coast && t.next == Phase::Coast;
        let (cmd_phase, alpha, phi) = if cut_now {
            (Phase::Coast, coast::coast_alpha_rad(law_p), 0.0)
        } else {
            (phase, alpha, phi)
        };
        let finite_or_zero = |x: f64| if x.is_finite() { x } else { 0.0 };
        let telemetry = Telemetry {
            gamma_dot_cmd_rad_s: finite_or_zero(out.gamma_dot_cmd_rad_s),
            v_dot_cmd_m_s2: finite_or_zero(out.v_dot_cmd_m_s2),
            q_dot_cmd_pa_s: finite_or_zero(s.q_dot_cmd_pa_s),
            ab_thrust_est_n: finite_or_zero(phi * s.ab_full_thrust_n),
            rocket_thrust_est_n: finite_or_zero(s.rocket_thrust_n),
            apogee_altitude_m: if apogee_alt.is_finite() {
                apogee_alt
            } else {
                1e12
            },
            pitch_rad: finite_or_zero(pitch),
            solve_iterations: out.iterations,
            solve_status: out.status.code(),
        };
        let cmd = Command {
            tick: nav.tick,
            phase: cmd_phase,
            alpha_rad: alpha,
            turboramjet_throttle: if s.engine == AirBreather::Turboramjet {
                phi
            } else {
                0.0
            },
            ramscramjet_throttle: if s.engine == AirBreather::RamScramjet {
                phi
            } else {
                0.0
            },
            rocket_on: s.rocket_on && cmd_phase != Phase::Coast,
            // The burnout command is never tagged (the host locates the cut-off in the step).
            time_tag_periods: if cut_now { 0.0 } else { tag },
            faults: flags,
            telemetry,
        };
        if let Some(p) = t.pitch_hold_rad {
            // The pitch latched at point E, floored at θ_min when one is set (LawParameters).
            let floor = law_p.pitch_hold_min_rad;
            st.pitch_hold_rad = if floor > 0.0 && p < floor { floor } else { p };
        }
        st.gamma_dot_bias.record(
            cmd_phase,
            nav,
            out.gamma_dot_model_rad_s,
            cmd.time_tag_periods,
        );
        st.v_dot_bias.record(
            cmd_phase,
            s.engine,
            nav,
            out.v_dot_model_m_s2,
            cmd.time_tag_periods,
        );
        if t.next != phase {
            st.pending_tag_periods = t.event_tag_periods;
        }
        st.phase = t.next;
        st.previous = Some(Previous {
            q_pa: nav.q_pa,
            mach: nav.mach,
            phi,
            ab_thrust_to_weight_pct: s.ab_thrust_to_weight_pct,
            apogee_altitude_m: telemetry.apogee_altitude_m,
            speed_m_s: nav.speed_m_s,
            mass_kg: nav.mass_kg,
            pitch_rad: pitch,
            gamma_rad: nav.gamma_rad,
            tick: nav.tick,
        });
        cmd
    }
}

#[cfg(test)]
mod tests;
