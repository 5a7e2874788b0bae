//! Propellant utilization (PU): tank-aware timing of the pull-up (point C), so that the LH2 and
//! LOX tanks are used in balance under dispersions (issue 13 item 7; docs/montecarlo.md,
//! "Propellant utilization"; equations in docs/model.md, "Propellant utilization").
//!
//! **Why.** The LH2 the vehicle burns before the pull-up is set by the length of the
//! air-breathing cruise (the drag: ±10 % CD moves the pull-up by ±340 s of cruise), the LOX by
//! the rocket burn after it, and the two needs are anti-correlated (a long cruise burns LH2 and
//! leaves a lighter vehicle for the rocket). With the pull-up at a fixed Mach one tank runs short
//! while the other has propellant left. Starting the pull-up earlier (at a lower Mach) leaves
//! more of the Δv to the rocket, which trades LH2 for LOX; later, LOX for LH2.
//!
//! **Onboard LH2 estimate, no new sensor.** Before the rocket lights only the air-breathers burn,
//! and they burn LH2 alone, so the navigated mass gives the LH2 burned as a fraction of the first
//! accepted mass m₀ (a relative mass-navigation bias cancels in the ratio):
//!
//! ```text
//! F = (m₀ − m)/m₀                                  LH2 burned so far, fraction of m₀ [-]
//! F_ref(M) = F_C + s·(M − M_pull)                  the nominal flight's F at Mach M (near C)
//! e = F − F_ref(M)                                 LH2 excess over the nominal flight [-]
//! ΔM = clamp(−g·e/s, ±ΔM_max),  g = g₊ if e < 0, g₋ otherwise
//! point C when M ≥ M_pull + ΔM
//! ```
//!
//! F_C (`pu_lh2_fraction_at_pull`) and s (`pu_lh2_fraction_per_mach`) are the nominal flight's
//! LH2 fraction at M_pull and its slope per Mach in the late cruise (nearly constant there: the
//! reference flight burns 0.0283 of m₀ per Mach from Mach 12 to 15). g₊ (`pu_gain_late`) acts
//! when less LH2 than nominal was burned (a later pull-up), g₋ (`pu_gain_early`) when more (an
//! earlier one); g = 1 moves the pull-up by the whole Mach interval the nominal cruise would need
//! to burn the excess. The two are separate because the directions are not equally cheap: a
//! later pull-up of a low-drag vehicle costs almost no total propellant, an earlier one of a
//! high-drag vehicle about 0.5 kg per kg of LH2 it saves (docs/model.md). ΔM_max
//! (`pu_mach_shift_max`) bounds the shift. **g₊ = g₋ = 0** (the defaults when the keys are
//! absent) return M_pull itself: the kernel is bit for bit the one without PU.
//!
//! The shift is updated on cruise steps whose previous accepted input had nearly the same speed and
//! mass ([`crate::phase::Previous::speed_and_mass_near`]; otherwise the last shift is held), so one
//! outlying mass cannot fire point C (the persistence rule of [`crate::phase`]). Non-finite
//! values keep the last shift. The shift is frozen once the pull-up has begun.

use crate::config::{DesignParameters, LawParameters};
use crate::io::NavInput;
use crate::phase::{Phase, Previous};

/// The PU state: the first accepted mass and the current pull-up Mach shift (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Utilization {
    /// First accepted navigated mass m₀, kg (0 before it).
    mass0_kg: f64,
    /// Current pull-up Mach shift ΔM [-].
    mach_shift: f64,
}

impl Utilization {
    /// The LH2 burned so far as a fraction of m₀ ([`Utilization`] docs) [-]; 0 before the first
    /// input.
    pub fn lh2_fraction(&self, mass_kg: f64) -> f64 {
        if self.mass0_kg > 0.0 {
            (self.mass0_kg - mass_kg) / self.mass0_kg
        } else {
            0.0
        }
    }

    /// The current pull-up Mach shift ΔM [-].
    pub fn mach_shift(&self) -> f64 {
        self.mach_shift
    }

    /// The Mach of point C for this step (module docs): `design.mach_pull` itself when PU is off
    /// (g = 0), `M_pull + ΔM` with ΔM updated from this input otherwise.
    // Inlined into the kernel step on the host (flash bound on the bare-metal target).
    #[cfg_attr(not(target_os = "none"), inline(always))]
    pub fn pull_mach(
        &mut self,
        phase: Phase,
        nav: &NavInput,
        previous: Option<&Previous>,
        design: &DesignParameters,
        law: &LawParameters,
    ) -> f64 {
        if !(law.pu_gain_late > 0.0 || law.pu_gain_early > 0.0) {
            return design.mach_pull;
        }
        if !(self.mass0_kg > 0.0) && nav.mass_kg.is_finite() && nav.mass_kg > 0.0 {
            self.mass0_kg = nav.mass_kg;
        }
        let steady = previous.is_some_and(|p| p.speed_and_mass_near(nav.speed_m_s, nav.mass_kg));
        if phase == Phase::Cruise && steady && self.mass0_kg > 0.0 {
            let s = law.pu_lh2_fraction_per_mach;
            let f_ref = law.pu_lh2_fraction_at_pull + s * (nav.mach - design.mach_pull);
            let excess = self.lh2_fraction(nav.mass_kg) - f_ref;
            // Less LH2 burned than nominal (excess < 0): a later pull-up, gain g₊; more: g₋.
            let g = if excess < 0.0 {
                law.pu_gain_late
            } else {
                law.pu_gain_early
            };
            let shift = -g * excess / s;
            if shift.is_finite() {
                let max = law.pu_mach_shift_max;
                self.mach_shift = if shift < -max {
                    -max
                } else if shift > max {
                    max
                } else {
                    shift
                };
            }
        }
        design.mach_pull + self.mach_shift
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nav(mach: f64, mass_kg: f64) -> NavInput {
        NavInput {
            tick: 1,
            speed_m_s: 4000.0,
            gamma_rad: 0.0,
            altitude_m: 30_000.0,
            range_m: 0.0,
            mass_kg,
            mach,
            q_pa: 90_000.0,
            static_pressure_pa: 1000.0,
            density_scale_height_m: 7000.0,
        }
    }

    fn prev(mass_kg: f64) -> Previous {
        Previous {
            q_pa: 90_000.0,
            mach: 14.0,
            phi: 1.0,
            ab_thrust_to_weight_pct: 40.0,
            apogee_altitude_m: 100_000.0,
            speed_m_s: 4000.0,
            mass_kg,
            pitch_rad: 0.0,
            gamma_rad: 0.0,
            tick: 0,
        }
    }

    #[test]
    fn gain_zero_is_the_design_mach_and_an_excess_pulls_up_earlier() {
        let d = DesignParameters::TABLE_1;
        let mut l = LawParameters::REFERENCE;
        let mut u = Utilization::default();
        assert_eq!(
            u.pull_mach(Phase::Cruise, &nav(14.0, 1000.0), None, &d, &l),
            d.mach_pull
        );
        l.pu_gain_late = 1.0;
        l.pu_gain_early = 1.0;
        l.pu_lh2_fraction_at_pull = 0.3;
        l.pu_lh2_fraction_per_mach = 0.03;
        l.pu_mach_shift_max = 1.0;
        // m0 = 1000 kg latched on the first input (no previous: no shift yet).
        assert_eq!(
            u.pull_mach(Phase::InitialAscent, &nav(1.0, 1000.0), None, &d, &l),
            d.mach_pull
        );
        // At M_pull with F = 0.306 (0.006 over F_C): ΔM = −0.2.
        let m = d.mach_pull;
        let p = prev(694.0);
        let c = u.pull_mach(Phase::Cruise, &nav(m, 694.0), Some(&p), &d, &l);
        assert!((c - (m - 0.2)).abs() < 1e-9, "{c}");
        // Under-burned by 0.1 (3.3 Mach): bounded at +1.
        let p = prev(800.0);
        let c = u.pull_mach(Phase::Cruise, &nav(m, 800.0), Some(&p), &d, &l);
        assert_eq!(c, m + 1.0);
        // One outlying mass (previous far away) holds the last shift; pull-up freezes it.
        let c = u.pull_mach(Phase::Cruise, &nav(m, 100.0), Some(&p), &d, &l);
        assert_eq!(c, m + 1.0);
        let c = u.pull_mach(Phase::PullUp, &nav(m, 600.0), Some(&prev(600.0)), &d, &l);
        assert_eq!(c, m + 1.0);
        // NaN mass: the shift is held.
        let c = u.pull_mach(Phase::Cruise, &nav(m, f64::NAN), Some(&p), &d, &l);
        assert_eq!(c, m + 1.0);
    }
}
