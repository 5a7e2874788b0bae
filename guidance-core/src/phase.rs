//! Flight phases and every transition trigger, in one place ([`transition`]).
//!
//! | from | to | trigger |
//! |---|---|---|
//! | `InitialAscent` | `Cruise` | the 2×2 solve saturates φ at 1 (the paper's point A'), or q ≥ q_cruise |
//! | `Cruise` | `PullUp` | M ≥ M_pull (point C) |
//! | `PullUp` | `OrbitInsertion` | the air-breathing engine reaches an operative limit (point E): q < q_ab,min or M > M_ab,max; the pitch θ = α + γ of that step is latched for the insertion |
//! | `PullUp` (rocket lit) or `OrbitInsertion` | `Coast` | burnout: the cut-off predicate of [`crate::coast`] is confirmed (vacuum and predicted post-drag apogee ≥ target) |
//!
//! **Persistence.** A trigger fires only if it holds on the step's input **and** the previous
//! accepted input was already near it ([`Previous`], margins below): the previous q at least
//! [`PERSIST_Q_FRAC`]·q_cruise or its throttle at least [`PERSIST_PHI`] (point A'), the previous
//! Mach within [`PERSIST_MACH`] of M_pull (point C) or of M_ab,max, the previous q below
//! [`PERSIST_Q_AB_FRAC`]·q_ab,min (point E), the previous vacuum apogee at least
//! [`PERSIST_APOGEE_FRAC`] of the target (burnout). A nominal flight moves far less than these
//! margins in one guidance step, so its transitions fire on the same step as without the check;
//! one outlying input (an accepted sample far from the previous one) cannot fire a transition.
//! On the first accepted input only point A' by φ saturation can fire (the take-off solve of an
//! underpowered vehicle; there is no earlier input to compare with). The engine latches of [`crate::schedule`]
//! use the same rule.
//!
//! The cut-off is armed from rocket ignition: it fires in the pull-up too, and takes precedence
//! over the pull-up's air-breathing limit (point E) on the same step. Transitions only move
//! forward; each is evaluated once per guidance step, and the command of the step that fires a
//! trigger still belongs to the old phase, except burnout: the kernel gives the command of the
//! step whose transition goes to `Coast` the coast configuration (rocket off), from this very
//! decision, persistence included ([`crate::guidance`], stage 4). The apogee is
//! [`crate::orbit::apogee_radius_m`] (the robust element form), the post-drag prediction
//! [`crate::coast::predict`]. The engine switches inside a phase (Mach-3 switch, THR rocket
//! ignition) are in [`crate::schedule`].
//!
//! # Time-tagged events
//!
//! A trigger is sampled once per guidance period, so on its own an event would take effect at
//! the first tick after its threshold is crossed, wherever in the period the crossing fell: the
//! event time, and everything the vehicle does after it, would move in steps of one period as a
//! design parameter moves (the payload piecewise constant in M_pull, THR, …). Instead each
//! event is time-tagged. With the trigger variable x sampled at ticks k−1 and k and the
//! threshold x* crossed between them, the crossing's position in that period is
//!
//! ```text
//! τ = clamp((x* − x_{k−1}) / (x_k − x_{k−1}), 0, 1)       (linear interpolation; NaN → 0)
//! ```
//!
//! ([`crossing_fraction`]; a crossing outside the period — the threshold was passed earlier, a
//! late latch — gives 0, at once) and the event's command carries [`Command::time_tag_periods`]
//! `= τ` ([`event_tag`]: `1 − n·(1 − τ)` over a sampling interval of n ticks after rejected
//! inputs): the host applies it at `(tick + τ)·Δt` and holds the previous command until then.
//! The engine events (Mach-3 switch, THR ignition) change the command of the step that detects
//! them: they take effect one period after the (interpolated) crossing. The phase events
//! (points C and E) change the law from the next step ([`Transition::event_tag_periods`]),
//! whose first command carries the tag: two periods after the crossing. Either latency is
//! constant, and as the crossing moves across a tick the tag goes from 1 on one tick to 0 on
//! the next: nearly the same flown timeline (the held command at τ → 1 is the one of a tick
//! earlier than the fresh one at τ → 0, an O(ċ·Δt²) difference). The pitch latched at point E
//! is interpolated to the crossing, and the pull-up's γ reference is the measured γ
//! extrapolated to the tagged time. Point A' (a solve saturation) and burnout (located inside
//! the step by the host, [`crate::coast`]) are not tagged.
//!
//! [`Command::time_tag_periods`]: crate::Command::time_tag_periods

use crate::config::{DesignParameters, LawParameters};
use crate::law::SolveStatus;

/// Flight phase of the ascent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u8)]
pub enum Phase {
    /// Phase 1 (A–A'): constant γ̇, q driven towards q_cruise.
    InitialAscent = 1,
    /// Phase 2 (A'–C): constant dynamic pressure.
    Cruise = 2,
    /// Phase 3 (C–E): constant γ̇ through α; rocket ignition at the THR trigger.
    PullUp = 3,
    /// Phase 4 (E–burnout): constant pitch, rocket only.
    OrbitInsertion = 4,
    /// After burnout: all engines off, coasting on the transfer orbit.
    Coast = 5,
}

impl Phase {
    /// The phase as its wire/log code (1..=5).
    pub fn code(self) -> u8 {
        self as u8
    }
    /// The phase from its code; `None` for an unknown code.
    pub fn from_code(code: u8) -> Option<Self> {
        match code {
            1 => Some(Phase::InitialAscent),
            2 => Some(Phase::Cruise),
            3 => Some(Phase::PullUp),
            4 => Some(Phase::OrbitInsertion),
            5 => Some(Phase::Coast),
            _ => None,
        }
    }
    /// Short snake_case name.
    pub fn name(self) -> &'static str {
        match self {
            Phase::InitialAscent => "initial_ascent",
            Phase::Cruise => "cruise",
            Phase::PullUp => "pull_up",
            Phase::OrbitInsertion => "constant_pitch",
            Phase::Coast => "coast",
        }
    }
}

/// Point A': the previous q must be at least this fraction of q_cruise [-].
pub const PERSIST_Q_FRAC: f64 = 0.8;
/// Point A': or the previous throttle at least this [-].
pub const PERSIST_PHI: f64 = 0.8;
/// Mach triggers (Mach-3 switch, point C, M_ab,max): the previous Mach within this of the
/// threshold [-].
pub const PERSIST_MACH: f64 = 1.0;
/// Point E: the previous q below this multiple of q_ab,min [-].
pub const PERSIST_Q_AB_FRAC: f64 = 1.5;
/// Burnout: the previous vacuum apogee altitude at least this fraction of the target [-].
pub const PERSIST_APOGEE_FRAC: f64 = 0.9;
/// THR ignition: the previous thrust-to-weight estimate at most this multiple of THR [-].
pub const PERSIST_THR_FRAC: f64 = 1.5;
/// THR ignition: the previous accepted speed and mass within this relative distance of the
/// input's [-]. The thrust-to-weight estimate carries the local-speed factor M·a_ref/V and the
/// mass, so one outlying speed or mass could pull it far below THR on its own (the bounded fuzz
/// test, `guidance-core/tests/fuzz_bounded.rs`); a nominal flight changes V and m by less than
/// 0.1 % per guidance step.
pub const PERSIST_SPEED_MASS_FRAC: f64 = 0.01;

/// What the previous accepted step saw (SI units), for the persistence rule (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Previous {
    /// Dynamic pressure, Pa.
    pub q_pa: f64,
    /// Mach number [-].
    pub mach: f64,
    /// Commanded air-breathing throttle (0 outside phases 1–3) [-].
    pub phi: f64,
    /// Full-throttle air-breathing thrust-to-weight estimate, % ([`crate::schedule`]).
    pub ab_thrust_to_weight_pct: f64,
    /// Vacuum apogee altitude, m (the step's apogee telemetry).
    pub apogee_altitude_m: f64,
    /// Speed, m/s.
    pub speed_m_s: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Commanded pitch θ = α + γ, rad (point E's latched pitch is interpolated from it).
    pub pitch_rad: f64,
    /// Flight-path angle, rad (the pull-up's γ reference is extrapolated from it).
    pub gamma_rad: f64,
    /// Tick of the input [guidance ticks] (the time tags' sampling interval).
    pub tick: u64,
}

/// Position τ ∈ [0, 1] of the crossing of `threshold` within the sampling period from the value
/// `previous` to `now` (module docs, "Time-tagged events"): the linear interpolant's root; 0 when
/// it cannot be located (NaN, no change) or lies outside the period (the threshold was passed
/// before it: a late latch acts at once).
pub fn crossing_fraction(previous: f64, now: f64, threshold: f64) -> f64 {
    let tau = (threshold - previous) / (now - previous);
    if tau > 0.0 && tau <= 1.0 {
        tau
    } else {
        0.0
    }
}

/// The time tag [guidance periods, 0..=1] of an event whose trigger crossed at fraction `tau`
/// ([`crossing_fraction`]) of a sampling interval of `ticks` guidance periods (more than one
/// after rejected inputs): the event takes effect one period after the crossing, so the tag is
/// `1 − ticks·(1 − τ)`, clamped to [0, 1] (module docs, "Time-tagged events").
pub fn event_tag(tau: f64, ticks: u64) -> f64 {
    let tag = 1.0 - ticks as f64 * (1.0 - tau);
    if tag > 0.0 && tag <= 1.0 {
        tag
    } else {
        0.0
    }
}

impl Previous {
    /// True when `speed_m_s` and `mass_kg` are both within [`PERSIST_SPEED_MASS_FRAC`] of this
    /// sample's (false on NaN).
    pub fn speed_and_mass_near(&self, speed_m_s: f64, mass_kg: f64) -> bool {
        let near = |a: f64, b: f64| (a - b).abs() <= PERSIST_SPEED_MASS_FRAC * b.abs();
        near(speed_m_s, self.speed_m_s) && near(mass_kg, self.mass_kg)
    }
}

/// What one step saw that the transition triggers read (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransitionInput {
    /// How this step's solve ended.
    pub solve_status: SolveStatus,
    /// Dynamic pressure of the step's input, Pa.
    pub q_pa: f64,
    /// Mach number of the step's input [-].
    pub mach: f64,
    /// The rocket is lit this step (the cut-off is armed).
    pub rocket_on: bool,
    /// The cut-off predicate of the step is confirmed ([`crate::coast::Cutoff::confirmed`]).
    pub cutoff: bool,
    /// Commanded pitch θ = α + γ of the step, rad.
    pub pitch_rad: f64,
    /// Tick of the step's input [guidance ticks].
    pub tick: u64,
    /// The previous accepted step (`None` on the first): the persistence rule (module docs).
    pub previous: Option<Previous>,
}

/// Outcome of [`transition`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    /// The phase of the next step.
    pub next: Phase,
    /// The pitch to hold through the orbit insertion, rad: `Some` only on entry to
    /// [`Phase::OrbitInsertion`].
    pub pitch_hold_rad: Option<f64>,
    /// Time tag of the new phase's first command, in guidance periods [0, 1]: the crossing's
    /// position in the sampling period for points C and E (module docs, "Time-tagged events"),
    /// 0 for every other outcome.
    pub event_tag_periods: f64,
}

/// The phase after a step in `phase` (module docs' table); thresholds from the design and law
/// parameters. Every comparison is written so that NaN does not fire a trigger. Only the
/// triggers of `phase` are evaluated.
// Inlined into the kernel step on the host (the input is then never built in memory); one
// function on the bare-metal target (code size: the flash bound of tests/pil.rs).
#[cfg_attr(not(target_os = "none"), inline(always))]
pub fn transition(
    phase: Phase,
    input: &TransitionInput,
    design: &DesignParameters,
    law: &LawParameters,
) -> Transition {
    let stay = Transition {
        next: phase,
        pitch_hold_rad: None,
        event_tag_periods: 0.0,
    };
    let to = |next: Phase| Transition {
        next,
        pitch_hold_rad: None,
        event_tag_periods: 0.0,
    };
    let saturated = input.solve_status == SolveStatus::PhiSaturated;
    let Some(prev) = input.previous else {
        // The first accepted input has nothing to persist from: only the take-off's own solve
        // (φ saturated at once, an underpowered vehicle) may end the initial ascent.
        return if phase == Phase::InitialAscent && saturated {
            to(Phase::Cruise)
        } else {
            stay
        };
    };
    // The triggers, each evaluated only in the phase it ends (pure comparisons).
    let point_a = || {
        (saturated || input.q_pa >= design.q_cruise_pa)
            && (prev.q_pa >= PERSIST_Q_FRAC * design.q_cruise_pa || prev.phi >= PERSIST_PHI)
    };
    let point_c = || input.mach >= design.mach_pull && prev.mach >= design.mach_pull - PERSIST_MACH;
    let burnout = || {
        input.rocket_on
            && input.cutoff
            && prev.apogee_altitude_m >= PERSIST_APOGEE_FRAC * law.target_orbit_altitude_m
    };
    let point_e_q =
        || input.q_pa < law.q_ab_min_pa && prev.q_pa < PERSIST_Q_AB_FRAC * law.q_ab_min_pa;
    let point_e_mach =
        || input.mach > law.mach_ab_max && prev.mach > law.mach_ab_max - PERSIST_MACH;
    match phase {
        Phase::InitialAscent if point_a() => to(Phase::Cruise),
        Phase::Cruise if point_c() => Transition {
            event_tag_periods: event_tag(
                crossing_fraction(prev.mach, input.mach, design.mach_pull),
                input.tick.saturating_sub(prev.tick),
            ),
            ..to(Phase::PullUp)
        },
        Phase::PullUp | Phase::OrbitInsertion if burnout() => to(Phase::Coast),
        Phase::PullUp => {
            let (point_e_q, point_e_mach) = (point_e_q(), point_e_mach());
            if !(point_e_q || point_e_mach) {
                return stay;
            }
            // The earlier crossing when both limits fired in the period.
            let tau_q = crossing_fraction(prev.q_pa, input.q_pa, law.q_ab_min_pa);
            let tau_m = crossing_fraction(prev.mach, input.mach, law.mach_ab_max);
            let tau = match (point_e_q, point_e_mach) {
                (true, true) if tau_m < tau_q => tau_m,
                (true, _) => tau_q,
                _ => tau_m,
            };
            // The pitch at the crossing (module docs); the step's own pitch if not finite.
            let pitch = prev.pitch_rad + tau * (input.pitch_rad - prev.pitch_rad);
            Transition {
                next: Phase::OrbitInsertion,
                pitch_hold_rad: Some(if pitch.is_finite() {
                    pitch
                } else {
                    input.pitch_rad
                }),
                event_tag_periods: event_tag(tau, input.tick.saturating_sub(prev.tick)),
            }
        }
        _ => stay,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(rocket_on: bool, cutoff: bool, q_pa: f64) -> TransitionInput {
        TransitionInput {
            solve_status: SolveStatus::Converged,
            q_pa,
            mach: 15.0,
            rocket_on,
            cutoff,
            pitch_rad: 0.2,
            tick: 10,
            previous: Some(Previous {
                q_pa,
                mach: 15.0,
                phi: 1.0,
                ab_thrust_to_weight_pct: 20.0,
                apogee_altitude_m: 400_000.0,
                speed_m_s: 4400.0,
                mass_kg: 300_000.0,
                pitch_rad: 0.2,
                gamma_rad: 0.0,
                tick: 9,
            }),
        }
    }

    #[test]
    fn speed_and_mass_nearness_rejects_one_outlier_and_nan() {
        let p = input(false, false, 95_000.0).previous.unwrap();
        assert!(p.speed_and_mass_near(4400.0 * 1.005, 300_000.0 * 0.995));
        assert!(!p.speed_and_mass_near(8000.0, 300_000.0), "speed outlier");
        assert!(!p.speed_and_mass_near(4400.0, 600_000.0), "mass outlier");
        assert!(!p.speed_and_mass_near(f64::NAN, 300_000.0));
    }

    #[test]
    fn one_outlying_input_fires_no_transition() {
        let (d, l) = (DesignParameters::TABLE_1, LawParameters::REFERENCE);
        let mut i = input(false, false, 95_000.0);
        // point A' on q, the previous q far below: stay; near: fire; first input: stay
        i.previous = i.previous.map(|p| Previous {
            q_pa: 20_000.0,
            phi: 0.3,
            ..p
        });
        assert_eq!(
            transition(Phase::InitialAscent, &i, &d, &l).next,
            Phase::InitialAscent
        );
        i.previous = i.previous.map(|p| Previous {
            q_pa: 89_000.0,
            ..p
        });
        assert_eq!(
            transition(Phase::InitialAscent, &i, &d, &l).next,
            Phase::Cruise
        );
        i.previous = None;
        assert_eq!(
            transition(Phase::InitialAscent, &i, &d, &l).next,
            Phase::InitialAscent
        );
        // point C on a Mach-50 sample after Mach 2
        let mut i = input(false, false, 90_000.0);
        i.mach = 50.0;
        i.previous = i.previous.map(|p| Previous { mach: 2.0, ..p });
        assert_eq!(transition(Phase::Cruise, &i, &d, &l).next, Phase::Cruise);
        // point E on a q = 0 sample after 50 kPa
        let mut i = input(true, false, 0.0);
        i.previous = i.previous.map(|p| Previous {
            q_pa: 50_000.0,
            ..p
        });
        assert_eq!(transition(Phase::PullUp, &i, &d, &l).next, Phase::PullUp);
        // burnout with the previous apogee far below the target
        let mut i = input(true, true, 1.0);
        i.previous = i.previous.map(|p| Previous {
            apogee_altitude_m: 90_000.0,
            ..p
        });
        assert_eq!(
            transition(Phase::OrbitInsertion, &i, &d, &l).next,
            Phase::OrbitInsertion
        );
    }

    #[test]
    fn crossing_fraction_interpolates_and_is_total() {
        assert_eq!(crossing_fraction(2.9, 3.1, 3.0), 0.5);
        // decreasing variable (point E's q, THR's thrust-to-weight)
        assert_eq!(crossing_fraction(6_000.0, 4_000.0, 5_500.0), 0.25);
        // outside the period clamps; no change or NaN gives 0 (at once)
        assert_eq!(crossing_fraction(2.0, 2.5, 3.0), 0.0);
        assert_eq!(crossing_fraction(2.5, 3.0, 3.0), 1.0);
        assert_eq!(crossing_fraction(3.1, 3.2, 3.0), 0.0);
        assert_eq!(crossing_fraction(3.0, 3.0, 3.0), 0.0);
        assert_eq!(crossing_fraction(f64::NAN, 3.0, 3.0), 0.0);
        assert_eq!(crossing_fraction(1.0, f64::INFINITY, 3.0), 0.0);
        // the tag: one period after the crossing, over a sampling interval of n ticks
        assert_eq!(event_tag(0.5, 1), 0.5);
        assert_eq!(event_tag(0.75, 2), 0.5);
        assert_eq!(event_tag(0.2, 2), 0.0);
        assert_eq!(event_tag(1.0, 3), 1.0);
        assert_eq!(event_tag(f64::NAN, 1), 0.0);
    }

    #[test]
    fn points_c_and_e_carry_the_crossing_as_their_time_tag() {
        let (d, l) = (DesignParameters::TABLE_1, LawParameters::REFERENCE);
        // point C: M_pull crossed 3/4 of the way from the previous Mach to this one
        let mut i = input(false, false, 90_000.0);
        let dm = 0.004;
        i.mach = d.mach_pull + 0.25 * dm;
        i.previous = i.previous.map(|p| Previous {
            mach: d.mach_pull - 0.75 * dm,
            ..p
        });
        let t = transition(Phase::Cruise, &i, &d, &l);
        assert_eq!(t.next, Phase::PullUp);
        assert!((t.event_tag_periods - 0.75).abs() < 1e-9, "{t:?}");
        // point E: q fell through q_ab,min 40 % into the period; the pitch is interpolated
        let mut i = input(true, false, l.q_ab_min_pa - 60.0);
        i.pitch_rad = 0.30;
        i.previous = i.previous.map(|p| Previous {
            q_pa: l.q_ab_min_pa + 40.0,
            pitch_rad: 0.20,
            ..p
        });
        let t = transition(Phase::PullUp, &i, &d, &l);
        assert_eq!(t.next, Phase::OrbitInsertion);
        assert!((t.event_tag_periods - 0.4).abs() < 1e-9, "{t:?}");
        assert!((t.pitch_hold_rad.unwrap() - 0.24).abs() < 1e-9, "{t:?}");
        // no event: no tag
        let t = transition(Phase::OrbitInsertion, &input(true, false, 1.0), &d, &l);
        assert_eq!((t.next, t.event_tag_periods), (Phase::OrbitInsertion, 0.0));
    }

    #[test]
    fn pull_up_with_the_rocket_lit_cuts_off_to_coast_before_point_e() {
        let (d, l) = (DesignParameters::TABLE_1, LawParameters::REFERENCE);
        // Cut-off in pull-up, even on the step where the air-breathers also reach their limit.
        for q in [50_000.0, 1.0] {
            let t = transition(Phase::PullUp, &input(true, true, q), &d, &l);
            assert_eq!(t.next, Phase::Coast);
            assert_eq!(t.pitch_hold_rad, None);
        }
        // Not armed before rocket ignition.
        let t = transition(Phase::PullUp, &input(false, true, 50_000.0), &d, &l);
        assert_eq!(t.next, Phase::PullUp);
        // Point E without cut-off.
        let t = transition(Phase::PullUp, &input(true, false, 1.0), &d, &l);
        assert_eq!(t.next, Phase::OrbitInsertion);
        assert_eq!(t.pitch_hold_rad, Some(0.2));
        // Orbit insertion cuts off on the predicate only.
        let t = transition(Phase::OrbitInsertion, &input(true, false, 1.0), &d, &l);
        assert_eq!(t.next, Phase::OrbitInsertion);
        let t = transition(Phase::OrbitInsertion, &input(true, true, 1.0), &d, &l);
        assert_eq!(t.next, Phase::Coast);
    }
}
