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
        let ev = evaluate(mission, false);
        let s = ev.summary.vehicle_scale;
        let raw = guidance_core::reference::tables().map_err(|_| CampaignError::BadTables)?;
        let tables = calibrated_tables(mission, &raw);
        let setup = flight_setup(mission, &tables, s, false);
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
                    reserve_fraction: mission.propellant.reserve_fraction,
                },
                guidance_steps: ev.summary.guidance_steps,
                trajectory_digest: ev.summary.trajectory_digest,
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
