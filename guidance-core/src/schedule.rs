//! Engine scheduling: which engine runs, at what throttle, as a function of phase, Mach and the
//! THR trigger.
//!
//! * Turboramjet (8 units) from take-off until M ≥ M_switch (= 3, the paper's switch Mach).
//! * Ram/scramjet (3 units) from M_switch until the operative limit (point E: q < q_ab,min or
//!   M > M_ab,max). The switch is latched: once the ram/scramjet runs, the turboramjet stays off.
//! * Rocket ignition (point D) in the pull-up when the onboard estimate of the air-breathing
//!   thrust-to-weight ratio falls to the THR parameter, read as a percentage:
//!
//!   ```text
//!   100 · T_ab,est / (m · g0) ≤ THR          T_ab,est = C_T(M)·k_T·q·A_inlet
//!   ```
//!
//!   T_ab,est is the **full-throttle** (φ = 1) thrust of the selected air-breather, whatever its
//!   commanded throttle: C_T from the engine table, k_T its calibration factor
//!   ([`VehicleModel`](crate::VehicleModel) `*_ct_factor`), q the input dynamic pressure and
//!   A_inlet the engine's inlet area (design parameter); m·g0 is the weight, N. A NaN ratio
//!   counts as "fallen to THR" (the rocket lights).
//!
//!   With THR = 27.277 the rocket lights once the scramjet's thrust has decayed to 27% of the
//!   vehicle's weight, which happens during the pull-up as the air thins. The rocket is also lit
//!   at point E if THR never fired, and always runs in the orbit insertion.
//! * Scramjet and rocket overlap between D and E (the paper's Fig. 8, t ≈ 4000–4200 s).
//! * Everything off after burnout.
//! * **Persistence** ([`crate::phase`] module docs): the Mach-3 switch needs the previous
//!   accepted Mach within [`PERSIST_MACH`] of M_switch, the THR ignition the previous
//!   thrust-to-weight estimate at most [`PERSIST_THR_FRAC`]·THR, from a sample of nearly the
//!   same speed and mass ([`crate::phase::PERSIST_SPEED_MASS_FRAC`]); neither latches on the first
//!   accepted input, so one outlying input cannot latch an engine.

use crate::phase::{Phase, PERSIST_MACH, PERSIST_THR_FRAC};

/// Which air-breathing engine is selected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AirBreather {
    /// The turboramjets.
    Turboramjet,
    /// The dual-mode ram/scramjets.
    RamScramjet,
    /// None (shut down at point E or after).
    Off,
}

/// Latched scheduling state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Schedule {
    /// The air-breather currently selected.
    pub air_breather: AirBreather,
    /// True once the rocket has ignited (stays true until burnout).
    pub rocket_lit: bool,
}

impl Default for Schedule {
    fn default() -> Self {
        Self::new()
    }
}

impl Schedule {
    /// Take-off configuration: turboramjets, rocket off.
    pub const fn new() -> Self {
        Self {
            air_breather: AirBreather::Turboramjet,
            rocket_lit: false,
        }
    }

    /// Select the air-breather for this step (the Mach-3 switch); `mach_prev` is the previous
    /// accepted input's Mach (`None` on the first), for the persistence rule (module docs).
    pub fn select(
        &mut self,
        phase: Phase,
        mach: f64,
        mach_prev: Option<f64>,
        mach_switch: f64,
    ) -> AirBreather {
        let persistent = mach_prev.is_some_and(|m| m >= mach_switch - PERSIST_MACH);
        if phase >= Phase::OrbitInsertion {
            self.air_breather = AirBreather::Off;
        } else if self.air_breather == AirBreather::Turboramjet && mach >= mach_switch && persistent
        {
            self.air_breather = AirBreather::RamScramjet;
        }
        self.air_breather
    }

    /// Apply the THR trigger: `ab_thrust_to_weight_pct` is 100·T_ab,est/(m·g0), `prev_pct` the
    /// previous accepted input's (`None` on the first), for the persistence rule (module docs).
    pub fn thr_trigger(
        &mut self,
        phase: Phase,
        ab_thrust_to_weight_pct: f64,
        prev_pct: Option<f64>,
        thr: f64,
    ) -> bool {
        let persistent = prev_pct.is_some_and(|p| !(p > PERSIST_THR_FRAC * thr));
        if phase == Phase::PullUp
            && !self.rocket_lit
            && !(ab_thrust_to_weight_pct > thr)
            && persistent
        {
            self.rocket_lit = true;
        }
        if phase == Phase::OrbitInsertion {
            self.rocket_lit = true;
        }
        if phase == Phase::Coast {
            self.rocket_lit = false;
        }
        self.rocket_lit
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn switch_at_mach_3_is_latched() {
        let mut s = Schedule::new();
        let p = Some(2.99);
        assert_eq!(
            s.select(Phase::Cruise, 2.99, p, 3.0),
            AirBreather::Turboramjet
        );
        // one Mach-50 sample after Mach 0.5, or on the first input, does not latch
        assert_eq!(
            s.select(Phase::Cruise, 50.0, Some(0.5), 3.0),
            AirBreather::Turboramjet
        );
        assert_eq!(
            s.select(Phase::Cruise, 50.0, None, 3.0),
            AirBreather::Turboramjet
        );
        assert_eq!(
            s.select(Phase::Cruise, 3.0, p, 3.0),
            AirBreather::RamScramjet
        );
        assert_eq!(
            s.select(Phase::Cruise, 2.9, p, 3.0),
            AirBreather::RamScramjet
        );
        assert_eq!(
            s.select(Phase::OrbitInsertion, 20.0, p, 3.0),
            AirBreather::Off
        );
    }

    #[test]
    fn thr_fires_only_in_pull_up_and_at_threshold() {
        let mut s = Schedule::new();
        let p = Some(27.3);
        assert!(!s.thr_trigger(Phase::Cruise, 10.0, p, 27.277));
        assert!(!s.thr_trigger(Phase::PullUp, 27.3, p, 27.277));
        assert!(
            !s.thr_trigger(Phase::PullUp, 0.0, Some(80.0), 27.277),
            "one outlier"
        );
        assert!(
            !s.thr_trigger(Phase::PullUp, 0.0, None, 27.277),
            "first input"
        );
        assert!(s.thr_trigger(Phase::PullUp, 27.277, p, 27.277));
        assert!(s.thr_trigger(Phase::PullUp, 80.0, p, 27.277), "latched");
        assert!(!s.thr_trigger(Phase::Coast, 0.0, p, 27.277));
        let mut n = Schedule::new();
        assert!(
            n.thr_trigger(Phase::PullUp, f64::NAN, p, 27.277),
            "NaN estimate lights the rocket"
        );
    }
}
