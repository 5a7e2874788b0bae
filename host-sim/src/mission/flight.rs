//! One mission: the plant (truth models + equations of motion) flown against the guidance kernel.
//!
//! # Plant
//!
//! State `y = (V, γ, h, x, m, m_LH2, m_LOX, I, Δv_eff)`: speed relative to the atmosphere [m/s],
//! flight-path angle [rad], altitude [m], ground range [m], mass [kg], LH2 and LOX consumed [kg],
//! total impulse delivered [N·s], effective velocity increment `Δv_eff = ∫(T·cosα − D)/m dt` [m/s]. The equations of motion are those of [`guidance_core::model`]
//! (Vinh, equatorial, eastward, rotating spherical Earth, inverse-square gravity), here with the
//! *truth* forces:
//!
//! ```text
//! air:     US76 (crate::atmosphere) at h → ρ, p, a;  q = ½ρV², M = V/a
//! aero:    CL = cla0 + cla·α_deg;  CD = k_D·(cd0 + ckk·(CL − cl0)²);  L = qS·CL, D = qS·CD
//! air-breathers: T_i = φ_i·C_T,i(M)·q·A_i;  ṁ_i = T_i/(g0·Isp_i(M))     (LH2)
//! rocket:  F(p) and ṁ from the nozzle relations (crate::rocket); ṁ_LH2 = ṁ/(1+OF), ṁ_LOX = ṁ·OF/(1+OF)
//! dm/dt = −(ṁ_trj + ṁ_sj + ṁ_rk),  dI/dt = T_trj + T_sj + T_rk
//! load factor n = (L·cosα + D·sinα)/(m·g0)      (aerodynamic normal force)
//! ```
//!
//! # Integration
//!
//! Fixed-step classical RK4 with step Δt = the guidance period; the kernel is called once per
//! tick (integer tick counter, time = tick·Δt) and its command is held over the step, as flight
//! software runs. Burnout is located within the step: when the osculating apogee after a step
//! passes the target, the step fraction f ∈ (0, 1] with apogee(y(f)) = target is found by 40
//! bisections (each a fresh RK4 step of length f·Δt from the step's start). Crash (h < 0),
//! stall (V < 30 m/s), non-finite state, propellant exhausted and time limit end the run as a
//! [`Failure`] with its reason and time.

use crate::atmosphere::us76;
use crate::digest::Fnv1a64;
use crate::math;
use crate::rocket::RocketEngine;
use guidance_core::model::{AeroCoefficients, OnboardTables};
use guidance_core::table::Cursor;
use guidance_core::{Command, Guidance, GuidanceConfig, NavInput, Phase};
use serde::Serialize;

/// Number of state components.
pub const NY: usize = 9;
/// Stall speed floor, m/s.
pub const STALL_SPEED_M_S: f64 = 30.0;

/// Rocket performance with the design exit pressure solved once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RocketPerformance {
    /// The engine.
    pub engine: RocketEngine,
    /// Vacuum thrust, N.
    pub vacuum_thrust_n: f64,
    /// Vacuum specific impulse, s.
    pub vacuum_isp_s: f64,
    /// Mass flow, kg/s.
    pub mass_flow_kg_s: f64,
    /// Design exit pressure, Pa.
    pub design_exit_pressure_pa: f64,
    /// Exit area ε·A_t, m².
    pub exit_area_m2: f64,
}

impl RocketPerformance {
    /// Solve the engine's design point once.
    pub fn new(engine: RocketEngine) -> Self {
        Self {
            engine,
            vacuum_thrust_n: engine.vacuum_thrust_n(),
            vacuum_isp_s: engine.vacuum_isp_s(),
            mass_flow_kg_s: engine.mass_flow_kg_s(),
            design_exit_pressure_pa: engine.design_exit_pressure_ratio()
                * engine.chamber_pressure_pa,
            exit_area_m2: engine.expansion_ratio * engine.throat_area_m2,
        }
    }
    /// Thrust at ambient pressure `p_pa`: fixed-ε line below the design exit pressure (exact
    /// rewrite of the nozzle relation there, F = F_vac − η·A_e·p), the plug model above it.
    pub fn thrust_n(&self, p_pa: f64) -> f64 {
        if p_pa <= self.design_exit_pressure_pa {
            let p = if p_pa > 0.0 { p_pa } else { 0.0 };
            self.vacuum_thrust_n - self.engine.thrust_efficiency * self.exit_area_m2 * p
        } else {
            self.engine.thrust_n(p_pa)
        }
    }
}

/// Everything a flight needs besides the kernel.
#[derive(Debug, Clone)]
pub struct FlightSetup {
    /// Kernel configuration.
    pub guidance: GuidanceConfig,
    /// Truth tables (calibrated), also given to the kernel.
    pub tables: OnboardTables,
    /// Drag calibration factor k_D (already applied to the tables; kept for reporting).
    pub rocket: RocketPerformance,
    /// Aerodynamic reference area, m².
    pub aero_area_m2: f64,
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
    /// Kernel configuration rejected.
    BadConfig,
    /// The link to an out-of-process guidance node was lost.
    LinkLost,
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
            FailureReason::BadConfig => "guidance configuration rejected",
            FailureReason::LinkLost => "link to the guidance node lost",
        }
    }
}

/// A failed mission: reason, time and phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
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
    /// State at burnout.
    pub y: [f64; NY],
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
    /// Mach at the end of cruise.
    pub cruise_end_mach: f64,
    /// Scramjet + rocket overlap duration, s.
    pub overlap_s: f64,
    /// Guidance steps taken.
    pub steps: u64,
    /// Kernel fault flags seen (OR over the flight).
    pub faults_seen: u32,
    /// FNV-1a 64 over every guidance input and command.
    pub digest: Fnv1a64,
    /// Samples (if recorded).
    pub samples: Vec<Sample>,
    /// Why the guidance link was lost, when it was.
    pub link_error: Option<String>,
}

/// Where the guidance commands come from: the kernel in this process, or a node behind a link.
pub trait GuidanceLink {
    /// One guidance step; `Err` (with a clear message) when the link is lost for good.
    fn step(&mut self, nav: &NavInput) -> Result<Command, String>;
}

impl GuidanceLink for Guidance {
    fn step(&mut self, nav: &NavInput) -> Result<Command, String> {
        Ok(Guidance::step(self, nav))
    }
}

/// The kernel a flight setup configures (the same one a guidance node builds).
pub fn kernel_for(setup: &FlightSetup) -> Result<Guidance, guidance_core::ConfigError> {
    Guidance::new(setup.guidance, setup.tables.clone())
}

struct Plant<'a> {
    setup: &'a FlightSetup,
    aero_cursor: Cursor,
    trj_cursor: Cursor,
    sj_cursor: Cursor,
}

/// Forces and flows at one state under one command.
#[derive(Debug, Clone, Copy, Default)]
struct Eval {
    dy: [f64; NY],
    q_pa: f64,
    mach: f64,
    t_trj: f64,
    t_sj: f64,
    t_rk: f64,
    load_factor: f64,
}

impl Plant<'_> {
    fn eval(&mut self, y: &[f64; NY], c: &Command) -> Eval {
        let s = self.setup;
        let p = &s.guidance.planet;
        let [v, gamma, h, _x, m, _lh2, _lox, _imp, _dv] = *y;
        let air = us76(h);
        let q = 0.5 * air.density_kg_m3 * v * v;
        let mach = v / air.speed_of_sound_m_s;
        let a_row = s.tables.aero.lookup(&mut self.aero_cursor, mach).values;
        let aero = AeroCoefficients::from_row(a_row);
        let cl = aero.cl(c.alpha_rad);
        let qs = q * s.aero_area_m2;
        let lift = qs * cl;
        let drag = qs * aero.cd(cl);
        let d = &s.guidance.design;
        let (t_trj, mdot_trj) = if c.turboramjet_throttle > 0.0 {
            let r = s
                .tables
                .turboramjet
                .lookup(&mut self.trj_cursor, mach)
                .values;
            let t = c.turboramjet_throttle * r[0] * q * d.turboramjet_inlet_area_m2;
            (t, t / (p.g0_m_s2 * r[1]))
        } else {
            (0.0, 0.0)
        };
        let (t_sj, mdot_sj) = if c.ramscramjet_throttle > 0.0 {
            let r = s
                .tables
                .ramscramjet
                .lookup(&mut self.sj_cursor, mach)
                .values;
            let t = c.ramscramjet_throttle * r[0] * q * d.ramscramjet_inlet_area_m2;
            (t, t / (p.g0_m_s2 * r[1]))
        } else {
            (0.0, 0.0)
        };
        let (t_rk, mdot_rk) = if c.rocket_on {
            (s.rocket.thrust_n(air.pressure_pa), s.rocket.mass_flow_kg_s)
        } else {
            (0.0, 0.0)
        };
        let of = s.rocket.engine.mixture_ratio;
        let thrust = t_trj + t_sj + t_rk;
        let (sa, ca) = (math::sin(c.alpha_rad), math::cos(c.alpha_rad));
        let (sg, cg) = (math::sin(gamma), math::cos(gamma));
        let r = p.radius_m + h;
        let g = p.mu_m3_s2 / (r * r);
        let w = p.omega_rad_s;
        let v_dot = (thrust * ca - drag) / m - g * sg + w * w * r * sg;
        let gamma_dot =
            ((thrust * sa + lift) / m - g * cg + (v * v / r) * cg + 2.0 * w * v + w * w * r * cg)
                / v;
        let mdot = mdot_trj + mdot_sj + mdot_rk;
        Eval {
            dy: [
                v_dot,
                gamma_dot,
                v * sg,
                v * cg * p.radius_m / r,
                -mdot,
                mdot_trj + mdot_sj + mdot_rk / (1.0 + of),
                mdot_rk * of / (1.0 + of),
                thrust,
                (thrust * ca - drag) / m,
            ],
            q_pa: q,
            mach,
            t_trj,
            t_sj,
            t_rk,
            load_factor: (lift * ca + drag * sa) / (m * p.g0_m_s2),
        }
    }

    fn rk4(&mut self, y: &[f64; NY], c: &Command, h: f64) -> [f64; NY] {
        let k1 = self.eval(y, c).dy;
        let y2 = add(y, &k1, 0.5 * h);
        let k2 = self.eval(&y2, c).dy;
        let y3 = add(y, &k2, 0.5 * h);
        let k3 = self.eval(&y3, c).dy;
        let y4 = add(y, &k3, h);
        let k4 = self.eval(&y4, c).dy;
        let mut out = *y;
        for i in 0..NY {
            out[i] = y[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out
    }
}

fn add(y: &[f64; NY], k: &[f64; NY], h: f64) -> [f64; NY] {
    let mut o = *y;
    for i in 0..NY {
        o[i] = y[i] + h * k[i];
    }
    o
}

/// Osculating apogee altitude (m) of a plant state.
pub fn apogee_altitude_m(y: &[f64; NY], cfg: &GuidanceConfig) -> f64 {
    let p = &cfg.planet;
    let r = p.radius_m + y[2];
    guidance_core::orbit::apogee_radius_m(y[0], y[1], r, p.omega_rad_s, p.mu_m3_s2) - p.radius_m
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
        Err(_) => {
            let mut t = empty_trajectory();
            t.failure = Some(Failure {
                reason: FailureReason::BadConfig,
                time_s: 0.0,
                phase: Phase::InitialAscent.name(),
            });
            t
        }
    }
}

fn empty_trajectory() -> Trajectory {
    Trajectory {
        failure: None,
        burnout_time_s: 0.0,
        y: [0.0; NY],
        by_phase: PhasePropellant::default(),
        max_q_pa: 0.0,
        max_load_factor: 0.0,
        max_alpha_rad: 0.0,
        max_trj_thrust_n: 0.0,
        max_sj_thrust_n: 0.0,
        rocket_ignition_s: f64::NAN,
        ab_shutdown_s: f64::NAN,
        pull_up_start_s: f64::NAN,
        switch_time_s: f64::NAN,
        switch_mach: f64::NAN,
        cruise_end_mach: f64::NAN,
        overlap_s: 0.0,
        steps: 0,
        faults_seen: 0,
        digest: Fnv1a64::new(),
        samples: Vec::new(),
        link_error: None,
    }
}

/// Fly the atmospheric trajectory with commands from `guidance` (in-process or over a link).
pub fn fly_with(setup: &FlightSetup, guidance: &mut dyn GuidanceLink) -> Trajectory {
    let mut traj = empty_trajectory();
    let mut plant = Plant {
        setup,
        aero_cursor: Cursor::new(),
        trj_cursor: Cursor::new(),
        sj_cursor: Cursor::new(),
    };
    let dt = setup.dt_s;
    let target = setup.guidance.law.target_orbit_altitude_m;
    let mut y = [
        setup.v0_m_s,
        setup.gamma0_rad,
        setup.h0_m,
        0.0,
        setup.togw_kg,
        0.0,
        0.0,
        0.0,
        0.0,
    ];
    let max_ticks = (setup.max_time_s / dt) as u64 + 1;
    let mut tick: u64 = 0;
    let mut prev_phase = Phase::InitialAscent;
    loop {
        let t = tick as f64 * dt;
        let fail = |reason| Failure {
            reason,
            time_s: t,
            phase: prev_phase.name(),
        };
        if y.iter().any(|v| !v.is_finite()) {
            traj.failure = Some(fail(FailureReason::NonFinite));
            break;
        }
        if y[2] < 0.0 {
            traj.failure = Some(fail(FailureReason::Crash));
            break;
        }
        if y[0] < STALL_SPEED_M_S {
            traj.failure = Some(fail(FailureReason::Stall));
            break;
        }
        if y[4] < 0.05 * setup.togw_kg {
            traj.failure = Some(fail(FailureReason::PropellantExhausted));
            break;
        }
        if tick >= max_ticks {
            traj.failure = Some(fail(FailureReason::Timeout));
            break;
        }
        let air = us76(y[2]);
        let nav = NavInput {
            tick,
            speed_m_s: y[0],
            gamma_rad: y[1],
            altitude_m: y[2],
            range_m: y[3],
            mass_kg: y[4],
            mach: y[0] / air.speed_of_sound_m_s,
            q_pa: 0.5 * air.density_kg_m3 * y[0] * y[0],
            static_pressure_pa: air.pressure_pa,
            density_scale_height_m: air.density_scale_height_m,
        };
        let cmd = match guidance.step(&nav) {
            Ok(c) => c,
            Err(e) => {
                traj.failure = Some(fail(FailureReason::LinkLost));
                traj.link_error = Some(e);
                break;
            }
        };
        traj.digest.nav(&nav);
        traj.digest.command(&cmd);
        traj.steps += 1;
        traj.faults_seen |= cmd.faults;
        if cmd.phase == Phase::Coast {
            // The kernel cut off at the start of this step.
            traj.burnout_time_s = t;
            break;
        }
        let ev = plant.eval(&y, &cmd);
        if cmd.phase != prev_phase {
            match cmd.phase {
                Phase::PullUp => {
                    traj.pull_up_start_s = t;
                    traj.cruise_end_mach = nav.mach;
                }
                Phase::OrbitInsertion => traj.ab_shutdown_s = t,
                _ => {}
            }
            prev_phase = cmd.phase;
        }
        if traj.switch_time_s.is_nan() && cmd.ramscramjet_throttle > 0.0 {
            traj.switch_time_s = t;
            traj.switch_mach = nav.mach;
        }
        if cmd.rocket_on && traj.rocket_ignition_s.is_nan() {
            traj.rocket_ignition_s = t;
        }
        if cmd.rocket_on && cmd.ramscramjet_throttle > 0.0 {
            traj.overlap_s += dt;
        }
        traj.max_q_pa = traj.max_q_pa.max(ev.q_pa);
        traj.max_load_factor = traj.max_load_factor.max(ev.load_factor);
        traj.max_alpha_rad = traj.max_alpha_rad.max(cmd.alpha_rad.abs());
        traj.max_trj_thrust_n = traj.max_trj_thrust_n.max(ev.t_trj);
        traj.max_sj_thrust_n = traj.max_sj_thrust_n.max(ev.t_sj);
        if setup.record {
            traj.samples.push(Sample {
                t_s: t,
                phase: cmd.phase.code(),
                h_m: y[2],
                v_m_s: y[0],
                mach: ev.mach,
                q_pa: ev.q_pa,
                gamma_deg: y[1].to_degrees(),
                alpha_deg: cmd.alpha_rad.to_degrees(),
                phi: cmd.turboramjet_throttle + cmd.ramscramjet_throttle,
                thrust_turboramjet_n: ev.t_trj,
                thrust_ramscramjet_n: ev.t_sj,
                thrust_rocket_n: ev.t_rk,
                mass_kg: y[4],
                load_factor: ev.load_factor,
            });
        }
        let mut y1 = plant.rk4(&y, &cmd, dt);
        let mut done = false;
        if cmd.phase == Phase::OrbitInsertion
            && cmd.rocket_on
            && apogee_altitude_m(&y1, &setup.guidance) >= target
        {
            // Locate burnout within the step.
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                let ym = plant.rk4(&y, &cmd, mid * dt);
                if apogee_altitude_m(&ym, &setup.guidance) >= target {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            y1 = plant.rk4(&y, &cmd, hi * dt);
            traj.burnout_time_s = t + hi * dt;
            done = true;
        }
        *phase_slot(&mut traj.by_phase, cmd.phase) += y[4] - y1[4];
        y = y1;
        tick += 1;
        if done {
            break;
        }
    }
    if traj.failure.is_some() {
        traj.burnout_time_s = tick as f64 * dt;
    }
    traj.y = y;
    traj
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::flight_setup;

    fn ballistic_setup() -> FlightSetup {
        let m = crate::config::Mission::reference();
        let mut s = flight_setup(&m, &guidance_core::reference::tables().unwrap(), 1.0, false);
        s.aero_area_m2 = 0.0; // drag and lift off
        s
    }

    fn off() -> Command {
        Command {
            tick: 0,
            phase: Phase::Coast,
            alpha_rad: 0.0,
            turboramjet_throttle: 0.0,
            ramscramjet_throttle: 0.0,
            rocket_on: false,
            faults: 0,
            telemetry: guidance_core::Telemetry::default(),
        }
    }

    fn invariants(y: &[f64; NY], p: &guidance_core::Planet) -> (f64, f64) {
        let r = p.radius_m + y[2];
        let vr = y[0] * y[1].sin();
        let vt = y[0] * y[1].cos() + p.omega_rad_s * r;
        (0.5 * (vr * vr + vt * vt) - p.mu_m3_s2 / r, r * vt)
    }

    fn coast(dt: f64, t_end: f64) -> [f64; NY] {
        let s = ballistic_setup();
        let mut plant = Plant {
            setup: &s,
            aero_cursor: Cursor::new(),
            trj_cursor: Cursor::new(),
            sj_cursor: Cursor::new(),
        };
        let mut y = [7500.0, 0.05, 100_000.0, 0.0, 1000.0, 0.0, 0.0, 0.0, 0.0];
        let n = (t_end / dt).round() as usize;
        for _ in 0..n {
            y = plant.rk4(&y, &off(), dt);
        }
        y
    }

    #[test]
    fn energy_and_angular_momentum_conserved_with_thrust_and_drag_off() {
        let p = guidance_core::Planet::EARTH;
        let y0 = [7500.0, 0.05, 100_000.0, 0.0, 1000.0, 0.0, 0.0, 0.0, 0.0];
        let (e0, h0) = invariants(&y0, &p);
        let y = coast(0.2, 2000.0);
        let (e1, h1) = invariants(&y, &p);
        assert!(((e1 - e0) / e0).abs() < 1e-9, "energy {e0} -> {e1}");
        assert!(
            ((h1 - h0) / h0).abs() < 1e-9,
            "angular momentum {h0} -> {h1}"
        );
    }

    #[test]
    fn rk4_is_fourth_order() {
        // Error against a fine reference falls 16x per halving of the step.
        let reference = coast(0.25, 1000.0);
        let e = |dt: f64| {
            let y = coast(dt, 1000.0);
            (y[2] - reference[2]).abs() + 1e3 * (y[1] - reference[1]).abs()
        };
        let (e1, e2) = (e(8.0), e(4.0));
        let ratio = e1 / e2;
        assert!(
            ratio > 12.0 && ratio < 20.0,
            "error ratio {ratio} ({e1} / {e2})"
        );
    }
}
