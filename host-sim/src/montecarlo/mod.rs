//! Monte Carlo dispersion campaigns (project issue 13): does the guidance still reach orbit when
//! the real vehicle and air differ from the onboard model?
//!
//! - [`dispersions`]: the dispersions file (distribution, 3σ, source of each; embedded default).
//! - [`rng`]: the counter-based generator; every number a function of (seed, index, name, counter).
//! - [`sample`]: one sample's draws, its dispersed flight setup and its outcome.
//! - [`stats`]: the statistics of a set of sample lines and their digest.
//!
//! # A campaign
//!
//! [`Campaign::new`] sizes the nominal design once (the sizing loop of
//! [`crate::mission::evaluate::evaluate`]) and keeps its flight setup at the sized scale s and its
//! propellant budget; every sample is then **one flight** at that fixed scale
//! ([`Campaign::fly`]). The kernel is built from the nominal setup's configuration and tables
//! ([`crate::mission::flight::kernel_for`]); the dispersions reach only the plant (its
//! [`crate::physics::truth::TruthDispersion`]), the navigation it hands the kernel, the actuators
//! and the truth initial state and mass. The tanks hold the nominal design's LH2 and LOX plus
//! reserve (times the loading dispersion); a sample that empties one before burnout fails
//! (`tank_dry`). A nominal design that does not reach orbit gives unlimited tanks.
//!
//! Under the dispersions file's `[policy]` ([`dispersions::Policy`]) the campaign's vehicle is
//! the mission re-sized with the policy's per-tank reserves (PU off), its nominal flight is
//! recorded once to derive the PU reference (F_C, s) of that design ([`pu_reference`]), and the
//! samples (and the reported nominal flight) fly with the policy's PU gains and that reference.
//!
//! [`Campaign::run`] flies a list of sample indices in parallel (rayon) and returns their JSON
//! lines in the order of the list, so the output is the same bytes for any thread count and any
//! split into shards; a sample flown alone ([`Campaign::fly`]) gives the same line.

pub mod dispersions;
pub mod rng;
pub mod sample;
pub mod stats;

use crate::mission::config::Mission;
use crate::mission::evaluate::{calibrated_tables, evaluate, flight_setup, MissionStatus};
use crate::mission::flight::{
    failed_trajectory, fly_dispersed, kernel_for, FailureReason, FlightDispersion,
};
use dispersions::Dispersions;
use rayon::prelude::*;
use sample::{Budget, Flown};
use serde::Serialize;

/// Why a campaign could not be prepared.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CampaignError {
    /// The compiled-in reference tables were rejected.
    #[error("compiled-in reference tables rejected")]
    BadTables,
}

/// Width of the PU slope's Mach interval below M_pull [-]: `s = (F(M_pull) − F(M_pull − ΔM))/ΔM`.
pub const PU_SLOPE_MACH_INTERVAL: f64 = 2.0;

/// The PU reference of a recorded nominal flight (`crate::mission::flight::Sample`s): the LH2
/// burned as a fraction of the first sample's mass, `F = (m₀ − m)/m₀`, interpolated linearly in
/// Mach over the cruise samples (phase 2; only LH2 burns there), at `mach_pull` (F_C) and its
/// slope per Mach over the [`PU_SLOPE_MACH_INTERVAL`] below it (s): `(F_C, s)`, or `None` when
/// the cruise does not span that interval.
pub fn pu_reference(
    samples: &[crate::mission::flight::Sample],
    mach_pull: f64,
) -> Option<(f64, f64)> {
    let m0 = samples.first()?.mass_kg;
    let cruise: Vec<(f64, f64)> = samples
        .iter()
        .filter(|x| x.phase == 2)
        .map(|x| (x.mach, (m0 - x.mass_kg) / m0))
        .collect();
    let at = |m: f64| -> Option<f64> {
        cruise.windows(2).find_map(|w| {
            let ((a, fa), (b, fb)) = (w[0], w[1]);
            (a <= m && m <= b && b > a).then(|| fa + (fb - fa) * (m - a) / (b - a))
        })
    };
    let f_c = at(mach_pull)?;
    let f_lo = at(mach_pull - PU_SLOPE_MACH_INTERVAL)?;
    let s = (f_c - f_lo) / PU_SLOPE_MACH_INTERVAL;
    (f_c.is_finite() && s.is_finite() && s > 0.0).then_some((f_c, s))
}

/// The mission under a policy, the PU-off sizing's evaluation and the PU reference (F_C, s).
type PolicyMission = (
    Mission,
    crate::mission::evaluate::Evaluation,
    Option<(f64, f64)>,
);

/// The mission a campaign flies under a `[policy]` (module docs): the reserves set, PU off,
/// sized; the sized design's nominal flight gives the PU reference; then the PU gains on.
/// Returns the mission (PU on when the nominal flight gave a reference: one that does not cruise
/// through M_pull, e.g. a shortened test mission, flies without PU), the PU-off sizing's
/// evaluation (the tanks) and the reference.
fn policy_mission(mission: &Mission, p: &dispersions::Policy) -> PolicyMission {
    let mut m = *mission;
    m.propellant.reserve_fraction = p.lh2_reserve_fraction;
    m.propellant.lox_reserve_fraction = Some(p.lox_reserve_fraction);
    m.law.pu_gain_late = 0.0;
    m.law.pu_gain_early = 0.0;
    // Recorded: the sizing loop's reported flight (at the sized scale) gives the PU reference.
    let ev = evaluate(&m, true);
    let reference = pu_reference(&ev.samples, m.design.mach_pull);
    if let Some((f_c, s)) = reference {
        m.law.pu_gain_late = p.pu_gain_late;
        m.law.pu_gain_early = p.pu_gain_early;
        m.law.pu_lh2_fraction_at_pull = f_c;
        m.law.pu_lh2_fraction_per_mach = s;
    }
    (m, ev, reference)
}

/// The nominal design a campaign flies.
#[derive(Debug, Clone, Serialize)]
pub struct Nominal {
    /// Status of the nominal (sized) mission.
    pub status: MissionStatus,
    /// Sized vehicle scale s.
    pub vehicle_scale: f64,
    /// Its propellant budget.
    pub budget: Budget,
    /// Guidance steps of the nominal final flight.
    pub guidance_steps: u64,
    /// Its trajectory digest.
    pub trajectory_digest: String,
    /// Payload of the sized nominal design, kg (under the campaign's `[policy]` when it has one).
    pub payload_kg: f64,
    /// The PU reference (F_C [-], s [1/Mach]) derived from the nominal flight under a `[policy]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pu_reference: Option<(f64, f64)>,
}

/// A Monte Carlo campaign: mission, dispersions, seed and the sized nominal design.
#[derive(Debug, Clone)]
pub struct Campaign {
    mission: Mission,
    dispersions: Dispersions,
    seed: u64,
    nominal: Nominal,
    setup: crate::mission::flight::FlightSetup,
}

impl Campaign {
    /// Size the nominal design of `mission` once and prepare the campaign.
    pub fn new(
        mission: &Mission,
        dispersions: &Dispersions,
        seed: u64,
    ) -> Result<Self, CampaignError> {
        let (mission, ev, pu) = match &dispersions.policy {
            Some(p) => policy_mission(mission, p),
            None => (*mission, evaluate(mission, false), None),
        };
        let mission = &mission;
        let s = ev.summary.vehicle_scale;
        let raw = guidance_core::reference::tables().map_err(|_| CampaignError::BadTables)?;
        let tables = calibrated_tables(mission, &raw);
        let setup = flight_setup(mission, &tables, s, false);
        // Under a policy with PU on the nominal flight is the sized design flown with it (what a
        // zero-dispersion sample flies); otherwise the sizing loop's final flight.
        let (steps, digest) = if pu.is_some() {
            let t = crate::mission::flight::fly(&setup);
            (t.steps, t.digest.hex())
        } else {
            (
                ev.summary.guidance_steps,
                ev.summary.trajectory_digest.clone(),
            )
        };
        Ok(Self {
            mission: *mission,
            dispersions: dispersions.clone(),
            seed,
            nominal: Nominal {
                status: ev.summary.status,
                vehicle_scale: s,
                budget: Budget {
                    propellant_kg: ev.summary.propellant_kg,
                    reserve_kg: ev.summary.reserve_kg,
                    lh2_kg: ev.summary.lh2_kg,
                    lox_kg: ev.summary.lox_kg,
                    reserve_fraction: mission.propellant.lh2_reserve(),
                    lox_reserve_fraction: mission.propellant.lox_reserve(),
                },
                guidance_steps: steps,
                trajectory_digest: digest,
                payload_kg: ev.summary.payload_kg,
                pu_reference: pu,
            },
            setup,
        })
    }

    /// The nominal design.
    pub fn nominal(&self) -> &Nominal {
        &self.nominal
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The nominal flight setup (the kernel's configuration and tables of every sample).
    pub fn nominal_setup(&self) -> &crate::mission::flight::FlightSetup {
        &self.setup
    }

    /// The flight setup and kernel of sample `index` (for tests: the kernel is the nominal one).
    pub fn sample_setup(&self, index: u64) -> crate::mission::flight::FlightSetup {
        let d = sample::draw(&self.dispersions, self.seed, index);
        sample::dispersed_setup(&self.setup, &d, false)
    }

    /// Fly sample `index` (recording its trajectory if `record`).
    pub fn fly(&self, index: u64, record: bool) -> Flown {
        let d = sample::draw(&self.dispersions, self.seed, index);
        let setup = sample::dispersed_setup(&self.setup, &d, record);
        let flight = FlightDispersion {
            // A nominal design that does not reach orbit has no meaningful tank load: unlimited.
            tanks: self
                .nominal
                .status
                .is_orbit()
                .then(|| self.nominal.budget.tanks(d.loading_offset)),
            ..d.flight
        };
        let traj = match kernel_for(&setup) {
            Ok(mut k) => fly_dispersed(&setup, &mut k, Some(&flight)),
            Err(_) => failed_trajectory(FailureReason::BadConfig),
        };
        let outcome = sample::outcome(
            &self.mission,
            &setup,
            &self.nominal.budget,
            index,
            &d,
            &traj,
        );
        Flown {
            outcome,
            samples: traj.samples,
        }
    }

    /// The JSON line of sample `index`.
    pub fn line(&self, index: u64) -> String {
        serde_json::to_string(&self.fly(index, false).outcome)
            .unwrap_or_else(|e| format!("{{\"index\":{index},\"error\":\"{e}\"}}"))
    }

    /// Fly `indices` in parallel; the lines come back in the order of `indices`. `progress` is
    /// called once per finished sample (from any thread).
    pub fn run(&self, indices: &[u64], progress: &(dyn Fn() + Sync)) -> Vec<String> {
        indices
            .par_iter()
            .map(|&i| {
                let l = self.line(i);
                progress();
                l
            })
            .collect()
    }
}

/// The sample indices of shard `k` of `n` (0-based, k < n) among `samples`: i ≡ k (mod n).
pub fn shard_indices(samples: u64, k: u64, n: u64) -> Vec<u64> {
    (0..samples).filter(|i| n > 0 && i % n == k).collect()
}
