//! The sizing inner loop: the vehicle scale s at which the tanks hold what the mission burns.
//!
//! The reference geometry is scaled linearly by s: length `L = L_ref·s`, areas (wetted, aero
//! reference, TPS) `∝ s²`, volumes `V = V_ref·s³`, the LH2 and LOX tank volumes being fixed fractions
//! of V (the reference configuration's volumetric ratios are preserved). The tanks must hold the
//! propellant the mission actually burns plus reserves and ullage:
//!
//! ```text
//! V_LH2,req = m_LH2·(1 + r)·(1 + u)/ρ_LH2,   V_LOX,req = m_LOX·(1 + r)·(1 + u)/ρ_LOX
//! s_next = max( (V_LH2,req/(f_LH2·V_ref))^(1/3), (V_LOX,req/(f_LOX·V_ref))^(1/3) )
//! ```
//!
//! (r reserve fraction, u ullage fraction). Each iteration flies the whole mission with the
//! vehicle at the current s (the aero reference area changes the trajectory); the loop stops when
//! |s_next − s| ≤ tol·s, after at most `max_iterations` flights (at least one), warm-started from
//! `initial_scale` (or a caller-supplied s, e.g. the previous design's). A failed flight ends the
//! loop at once (not converged).

use crate::math;
use crate::mission::config::Mission;
use crate::mission::evaluate::{calibrated_tables, flight_setup, insert, summarize, Evaluation};
use crate::mission::flight::fly;
use guidance_core::model::OnboardTables;

/// Evaluate a mission with the given raw tables, optionally warm-started at scale `s0`.
pub fn evaluate_with(
    mission: &Mission,
    raw: &OnboardTables,
    record: bool,
    s0: Option<f64>,
) -> Evaluation {
    let tables = calibrated_tables(mission, raw);
    let p = &mission.propellant;
    let v = &mission.vehicle;
    let mut s = s0.unwrap_or(v.initial_scale);
    let mut iterations: u32 = 0;
    loop {
        iterations += 1;
        let setup = flight_setup(mission, &tables, s, record);
        let flown = insert(mission, &setup, fly(&setup));
        if flown.traj.failure.is_some() {
            return summarize(mission, s, iterations, false, flown);
        }
        let (lh2, lox) = (flown.lh2, flown.lox);
        let k = (1.0 + p.reserve_fraction) * (1.0 + p.ullage_fraction);
        let s_lh2 = math::pow(
            lh2 * k / p.lh2_density_kg_m3 / (v.lh2_volume_fraction * v.reference_volume_m3),
            1.0 / 3.0,
        );
        let s_lox = math::pow(
            lox * k / p.lox_density_kg_m3 / (v.lox_volume_fraction * v.reference_volume_m3),
            1.0 / 3.0,
        );
        let s_next = s_lh2.max(s_lox);
        let done = (s_next - s).abs() <= mission.sizing.tolerance * s;
        if done || !s_next.is_finite() || iterations >= mission.sizing.max_iterations {
            return summarize(mission, s, iterations, done, flown);
        }
        s = s_next;
    }
}
