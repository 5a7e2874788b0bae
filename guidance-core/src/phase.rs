//! Flight phases and every transition trigger, in one place ([`transition`]).
//!
//! | from | to | trigger |
//! |---|---|---|
//! | `InitialAscent` | `Cruise` | the 2×2 solve saturates φ at 1 (the paper's point A'), or q ≥ q_cruise |
//! | `Cruise` | `PullUp` | M ≥ M_pull (point C) |
//! | `PullUp` | `OrbitInsertion` | the air-breathing engine reaches an operative limit (point E): q < q_ab,min or M > M_ab,max; the pitch θ = α + γ of that step is latched for the insertion |
//! | `PullUp` (rocket lit) or `OrbitInsertion` | `Coast` | burnout: the cut-off predicate of [`crate::coast`] is confirmed (vacuum and predicted post-drag apogee ≥ target) |
//!
//! The cut-off is armed from rocket ignition: it fires in the pull-up too, and takes precedence
//! over the pull-up's air-breathing limit (point E) on the same step. Transitions only move
//! forward; each is evaluated once per guidance step, after the step's command, so the command of
//! the step that fires a trigger still belongs to the old phase. The apogee is
//! [`crate::orbit::apogee_radius_m`] (the robust element form), the post-drag prediction
//! [`crate::coast::predict`]. The engine switches inside a phase (Mach-3 switch, THR rocket
//! ignition) are in [`crate::schedule`].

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
}

/// Outcome of [`transition`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    /// The phase of the next step.
    pub next: Phase,
    /// The pitch to hold through the orbit insertion, rad: `Some` only on entry to
    /// [`Phase::OrbitInsertion`].
    pub pitch_hold_rad: Option<f64>,
}

/// The phase after a step in `phase` (module docs' table); thresholds from the design and law
/// parameters. Every comparison is written so that NaN does not fire a trigger.
pub fn transition(
    phase: Phase,
    input: &TransitionInput,
    design: &DesignParameters,
    law: &LawParameters,
) -> Transition {
    let stay = Transition {
        next: phase,
        pitch_hold_rad: None,
    };
    let to = |next: Phase| Transition {
        next,
        pitch_hold_rad: None,
    };
    match phase {
        Phase::InitialAscent
            if input.solve_status == SolveStatus::PhiSaturated
                || input.q_pa >= design.q_cruise_pa =>
        {
            to(Phase::Cruise)
        }
        Phase::Cruise if input.mach >= design.mach_pull => to(Phase::PullUp),
        Phase::PullUp | Phase::OrbitInsertion if input.rocket_on && input.cutoff => {
            to(Phase::Coast)
        }
        Phase::PullUp if input.q_pa < law.q_ab_min_pa || input.mach > law.mach_ab_max => {
            Transition {
                next: Phase::OrbitInsertion,
                pitch_hold_rad: Some(input.pitch_rad),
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
        }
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
