//! One design evaluation: size, fly, insert, weigh — the optimizer's one call.
//!
//! [`evaluate`] runs the sizing inner loop ([`crate::mission::sizing`]) over flights of the
//! mission ([`crate::mission::flight`]), completes the last flight with the burn-coast-burn
//! insertion ([`crate::physics::insertion`]), weighs the sized vehicle
//! ([`crate::physics::weights`]) and reports a [`Summary`] with a typed [`MissionStatus`].
//!
//! # Payload
//!
//! ```text
//! m_prop = m_LH2 + m_LOX (atmospheric burn + circularization)
//! m_reserve = r·m_prop          (residuals and reserves: the paper's ≈ 5.5 t, 2% of 275.9 t)
//! payload = TOGW − m_dry − m_prop − m_reserve
//! ```
//!
//! # Reported ratios
//!
//! mass ratio = TOGW/(TOGW − m_prop); structural ratio = m_dry/(m_dry + m_prop); propellant ratio =
//! m_prop/TOGW; payload ratio = payload/TOGW.
//!
//! Average specific impulse is the mission's *effective* average (Heiser & Pratt, *Hypersonic
//! Airbreathing Propulsion*, AIAA 1994: effective specific impulse I_eff = Isp·(1 − D/T)),
//! averaged through the rocket equation — the constant Isp that delivers the mission's effective
//! velocity increment with its mass ratio:
//!
//! ```text
//! Δv_eff = ∫ (T·cosα − D)/m dt  +  Δv_circ          average_isp = Δv_eff / (g0·ln(TOGW/m_burnout))
//! ```
//!
//! The impulse-weighted average `total impulse/(g0·m_prop)` (circularization counted at vacuum
//! Isp) is reported too, as `impulse_average_isp_s`; it credits the air-breathers with thrust that
//! only overcomes drag. The paper's 699 s with its mass ratio of 2.968 is consistent with the
//! effective definition (7.46 km/s, about what a 400 km transfer orbit needs from take-off).

use crate::math;
use crate::mission::config::Mission;
use crate::mission::flight::{
    failed_trajectory, fly_with, Failure, FailureReason, FlightSetup, GuidanceLink,
    PhasePropellant, Sample, Trajectory,
};
use crate::mission::sizing::{evaluate_with, probe, size_with, SizingEnd, WarmStart};
use crate::mission::tables::scale_column;
use crate::physics::inlet::closed_inlet_coast_coefficient;
use crate::physics::insertion::{burn_coast_burn_to, Insertion};
use crate::physics::plant::TruthVehicle;
use crate::physics::rocket::{RocketEngine, RocketPerformance};
use crate::physics::weights::{estimate, DryMassBreakdown, WeightFactors, WeightInputs};
use guidance_core::model::OnboardTables;
use guidance_core::{GuidanceConfig, Planet, VehicleModel};
use serde::Serialize;

/// Band around the target orbit altitude within which the apogee reached counts as a guided
/// insertion, m (±10 km). The insertion always ends in the target orbit
/// ([`crate::physics::insertion::burn_coast_burn_to`]: a trim burn at the target altitude books
/// the apogee error's cost, ≈ 0.3 m/s per km either side); beyond the band the cut-off has failed and the
/// mission is [`MissionStatus::ApogeeMissed`]. (It was ±1 km with the circularization at the
/// apogee reached, so an apogee 1.1 km off cost the whole mission: a cliff in the payload for
/// the optimizer and the calibration fit, issue 9.)
pub const APOGEE_BAND_M: f64 = 10_000.0;

/// How a mission ended; serializes (JSON, CSV) as `"orbit"` / `"apogee_missed"` / `"failed"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MissionStatus {
    /// Burnout reached, the coast left the atmosphere and the burn-coast-burn insertion closed
    /// with the apogee within [`APOGEE_BAND_M`] of the target: in the target orbit.
    Orbit,
    /// The flight and the insertion closed, but the apogee reached is outside [`APOGEE_BAND_M`]
    /// of the target ([`Summary::apogee_reached_km`] says where).
    ApogeeMissed,
    /// The flight failed ([`Summary::failure`] says why) or the insertion did not close.
    Failed,
}

impl MissionStatus {
    /// True for [`MissionStatus::Orbit`].
    pub fn is_orbit(self) -> bool {
        self == MissionStatus::Orbit
    }
    /// The status as written in the JSON and CSV output.
    pub fn as_str(self) -> &'static str {
        match self {
            MissionStatus::Orbit => "orbit",
            MissionStatus::ApogeeMissed => "apogee_missed",
            MissionStatus::Failed => "failed",
        }
    }
}

impl core::fmt::Display for MissionStatus {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The dry-mass breakdown in the summary, kg.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct DryBreakdown {
    /// Body structure + thrust structure + landing gear.
    pub structure: f64,
    /// Thermal protection.
    pub tps: f64,
    /// LH2 + LOX tanks.
    pub tanks: f64,
    /// Turboramjets + ram/scramjets + rocket.
    pub engines: f64,
    /// Hydraulics, avionics, electrical.
    pub subsystems: f64,
}

/// Summary of one evaluation (the `--json` object).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Orbit or failed (serialized `"orbit"` / `"failed"`).
    pub status: MissionStatus,
    /// Failure, if any.
    pub failure: Option<Failure>,
    /// Payload, kg.
    pub payload_kg: f64,
    /// Take-off gross weight, kg.
    pub togw_kg: f64,
    /// Dry mass, kg.
    pub dry_mass_kg: f64,
    /// Propellant consumed (incl. circularization), kg.
    pub propellant_kg: f64,
    /// Reserves and residuals, kg.
    pub reserve_kg: f64,
    /// LH2 consumed, kg.
    pub lh2_kg: f64,
    /// LOX consumed, kg.
    pub lox_kg: f64,
    /// Burnout + coast, s.
    pub total_flight_time_s: f64,
    /// Take-off to burnout, s.
    pub atmospheric_flight_time_s: f64,
    /// Coast to apogee (atmospheric coast + Kepler), s.
    pub coast_time_s: f64,
    /// Apogee reached after the atmospheric coast (the final orbit's altitude), km; 0 on failure.
    pub apogee_reached_km: f64,
    /// Onboard predicted post-drag apogee at burnout, km (None before burnout).
    pub predicted_apogee_km: Option<f64>,
    /// Burnout altitude, m (None before burnout).
    pub burnout_altitude_m: Option<f64>,
    /// Dynamic pressure at burnout, Pa (None before burnout).
    pub burnout_dynamic_pressure_pa: Option<f64>,
    /// Velocity lost to drag in the atmospheric coast, ∫D/m dt from burnout to the exit, m/s.
    pub coast_drag_loss_m_s: f64,
    /// Atmospheric coast, burnout to the exit altitude, s.
    pub atmospheric_coast_time_s: f64,
    /// Effective average Isp Δv_eff/(g0·ln MR), s (module docs).
    pub average_isp_s: f64,
    /// Impulse-weighted average Isp, total impulse/(g0·propellant), s.
    pub impulse_average_isp_s: f64,
    /// Effective velocity increment ∫(T·cosα − D)/m dt + Δv_circ, m/s.
    pub effective_dv_m_s: f64,
    /// payload / TOGW.
    pub payload_ratio: f64,
    /// TOGW / burnout mass.
    pub mass_ratio: f64,
    /// dry / (dry + propellant).
    pub structural_ratio: f64,
    /// propellant / TOGW.
    pub propellant_ratio: f64,
    /// Vehicle length, m.
    pub vehicle_length_m: f64,
    /// Geometric scale s of the sized vehicle.
    pub vehicle_scale: f64,
    /// Sizing iterations used.
    pub sizing_iterations: u32,
    /// True if the sizing loop met its tolerance.
    pub sizing_converged: bool,
    /// Propellant by phase, kg.
    pub propellant_by_phase_kg: PhasePropellant,
    /// Dry mass breakdown, kg.
    pub dry_mass_breakdown_kg: DryBreakdown,
    /// Peak dynamic pressure, Pa.
    pub max_dynamic_pressure_pa: f64,
    /// Peak turboramjet thrust (all units), N.
    pub max_turboramjet_thrust_n: f64,
    /// Stagnation heat-load proxy up to burnout (Sutton–Graves, R_n = 1 m), J/m².
    pub heat_load_j_m2: f64,
    /// LH2 tank volume (burned + reserve + ullage), m³.
    pub lh2_tank_volume_m3: f64,
    /// LOX tank volume (burned + reserve + ullage), m³.
    pub lox_tank_volume_m3: f64,
    /// Peak load factor.
    pub max_load_factor: f64,
    /// Peak angle of attack, deg.
    pub max_alpha_deg: f64,
    /// Rocket ignition, s.
    pub rocket_ignition_time_s: Option<f64>,
    /// Air-breathing shutdown, s.
    pub airbreathing_shutdown_time_s: Option<f64>,
    /// Pull-up start, s.
    pub pull_up_start_time_s: Option<f64>,
    /// Turboramjet → ram/scramjet switch time, s.
    pub engine_switch_time_s: Option<f64>,
    /// Mach at the switch.
    pub engine_switch_mach: Option<f64>,
    /// First cruise step with the ram/scramjet at full throttle, s (the paper's third thrust
    /// maximum, Fig. 8; `None` if it never saturates in the cruise).
    pub scramjet_saturation_time_s: Option<f64>,
    /// Mach at the end of cruise.
    pub cruise_end_mach: Option<f64>,
    /// Scramjet + rocket overlap, s.
    pub scramjet_rocket_overlap_s: f64,
    /// Circularization Δv, m/s.
    pub circularization_dv_m_s: f64,
    /// Transfer orbit perigee altitude, m.
    pub perigee_altitude_m: f64,
    /// Guidance steps of the final flight.
    pub guidance_steps: u64,
    /// Trajectory digest of the final flight (`mission::digest::TrajectoryDigest`, 16 hex digits).
    pub trajectory_digest: String,
}

/// A full evaluation: summary plus the final trajectory.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// Summary.
    pub summary: Summary,
    /// Final trajectory samples (if recorded).
    pub samples: Vec<Sample>,
    /// Dry mass breakdown (item by item).
    pub dry: DryMassBreakdown,
    /// Why the guidance link was lost, when it was.
    pub link_error: Option<String>,
}

fn opt(x: f64) -> Option<f64> {
    if x.is_finite() {
        Some(x)
    } else {
        None
    }
}

/// Calibrated truth tables from the raw ones (C_T, Isp and drag factors applied).
pub fn calibrated_tables(mission: &Mission, raw: &OnboardTables) -> OnboardTables {
    let c = &mission.calibration;
    // Separate factors on cd0 (column 0) and on the induced-drag factor ckk (column 2), so the
    // polar keeps its shape: the optimal CL moves by sqrt(k_0/k_i) (docs/model.md).
    let aero = scale_column(
        &scale_column(&raw.aero, &[0], c.drag_cd0),
        &[2],
        c.drag_induced,
    );
    let trj = scale_column(
        &scale_column(&raw.turboramjet, &[0], c.turboramjet_ct),
        &[1],
        c.turboramjet_isp,
    );
    let sj = scale_column(
        &scale_column(&raw.ramscramjet, &[0], c.ramscramjet_ct),
        &[1],
        c.ramscramjet_isp,
    );
    OnboardTables::new(aero, trj, sj)
}

/// The rocket engine of a mission.
pub fn rocket_engine(mission: &Mission) -> RocketEngine {
    let r = &mission.rocket;
    RocketEngine {
        chamber_pressure_pa: r.chamber_pressure_pa,
        gamma: r.gamma,
        c_star_m_s: r.c_star_m_s,
        throat_area_m2: mission.design.rocket_throat_area_m2,
        expansion_ratio: mission.design.rocket_expansion_ratio,
        thrust_efficiency: r.thrust_efficiency,
        mixture_ratio: r.mixture_ratio,
    }
}

/// The flight setup of a mission at vehicle scale `s`: the kernel's configuration and the truth
/// vehicle (reference area `S_ref·s²`, the `[design]` inlet areas, the rocket) filled from the
/// same numbers, the truth planet, the target orbit and the initial condition.
pub fn flight_setup(
    mission: &Mission,
    tables: &OnboardTables,
    s: f64,
    record: bool,
) -> FlightSetup {
    let rocket = RocketPerformance::new(rocket_engine(mission));
    let aero_area = mission.vehicle.reference_aero_area_m2 * s * s;
    // The coast predictor flies the plant's coast drag: both inlets closed (physics::inlet).
    let inlet_area =
        mission.design.turboramjet_inlet_area_m2 + mission.design.ramscramjet_inlet_area_m2;
    let coast_cd0_increment = if aero_area > 0.0 {
        closed_inlet_coast_coefficient() * inlet_area / aero_area
    } else {
        0.0
    };
    FlightSetup {
        guidance: GuidanceConfig {
            design: mission.design_parameters(),
            vehicle: VehicleModel {
                reference_area_m2: aero_area,
                rocket_vacuum_thrust_n: rocket.vacuum_thrust_n,
                rocket_exit_area_m2: rocket.engine.thrust_efficiency * rocket.exit_area_m2,
                turboramjet_ct_factor: 1.0,
                ramscramjet_ct_factor: 1.0,
                coast_cd0_increment,
            },
            law: mission.law_parameters(),
            planet: Planet::EARTH,
        },
        tables: tables.clone(),
        vehicle: TruthVehicle {
            reference_area_m2: aero_area,
            turboramjet_inlet_area_m2: mission.design.turboramjet_inlet_area_m2,
            ramscramjet_inlet_area_m2: mission.design.ramscramjet_inlet_area_m2,
            rocket,
        },
        planet: Planet::EARTH,
        target_orbit_altitude_m: mission.mission.target_orbit_altitude_m,
        togw_kg: mission.mission.togw_kg,
        dt_s: mission.mission.guidance_period_s,
        max_time_s: mission.mission.max_flight_time_s,
        h0_m: mission.mission.initial_altitude_m,
        v0_m_s: mission.mission.initial_speed_m_s,
        gamma0_rad: mission.initial_gamma_rad(),
        record,
    }
}

/// Evaluate a mission with the compiled-in reference tables (sizing loop from
/// `vehicle.initial_scale`). If those tables cannot be loaded the evaluation is a failed one
/// ([`FailureReason::BadTables`]) rather than a panic.
pub fn evaluate(mission: &Mission, record: bool) -> Evaluation {
    match guidance_core::reference::tables() {
        Ok(raw) => evaluate_with(mission, &raw, record, None),
        Err(_) => failed_evaluation(
            mission,
            mission.vehicle.initial_scale,
            (0, false),
            FailureReason::BadTables,
        ),
    }
}

/// [`evaluate`] with the sizing loop's end ([`SizingEnd`]), optionally warm-started from a
/// nearby design's sized vehicle ([`crate::mission::sizing::size`]; without `warm` the bits of
/// [`evaluate`]); with `fallback` false an unconverged warm loop is the result
/// ([`crate::mission::sizing::size_with`]).
pub fn evaluate_sized(
    mission: &Mission,
    record: bool,
    warm: Option<WarmStart>,
    fallback: bool,
) -> (Evaluation, SizingEnd) {
    match guidance_core::reference::tables() {
        Ok(raw) => size_with(mission, &raw, record, warm, fallback),
        Err(_) => {
            let s = mission.vehicle.initial_scale;
            let ev = failed_evaluation(mission, s, (0, false), FailureReason::BadTables);
            let end = SizingEnd {
                scale: s,
                slope: f64::NAN,
                flights: 0,
                converged: false,
                warm: false,
            };
            (ev, end)
        }
    }
}

/// One flight of `mission` at the fixed scale `s` with the embedded tables, not sized
/// ([`crate::mission::sizing::probe`]): its evaluation and volume residual H(s) [-] (NaN when
/// the flight failed or the tables do not load).
pub fn evaluate_probe(mission: &Mission, s: f64) -> (Evaluation, f64) {
    match guidance_core::reference::tables() {
        Ok(raw) => probe(mission, &raw, s),
        Err(_) => (
            failed_evaluation(mission, s, (0, false), FailureReason::BadTables),
            f64::NAN,
        ),
    }
}

/// The evaluation of a mission that failed before its first step, at scale `s`.
fn failed_evaluation(
    mission: &Mission,
    s: f64,
    sizing: (u32, bool),
    reason: FailureReason,
) -> Evaluation {
    let flown = Flown {
        traj: failed_trajectory(reason),
        insertion: None,
        lh2: 0.0,
        lox: 0.0,
    };
    summarize(mission, s, sizing.0, sizing.1, flown)
}

/// A flown trajectory with its insertion and propellant totals.
#[derive(Debug, Clone)]
pub struct Flown {
    /// The atmospheric trajectory.
    pub traj: Trajectory,
    /// The burn-coast-burn insertion (None on failure).
    pub insertion: Option<Insertion>,
    /// LH2 consumed including circularization, kg.
    pub lh2: f64,
    /// LOX consumed including circularization, kg.
    pub lox: f64,
}

/// Complete a flown trajectory with the analytic insertion and the propellant totals.
pub fn insert(mission: &Mission, setup: &FlightSetup, traj: Trajectory) -> Flown {
    let of = mission.rocket.mixture_ratio;
    if traj.failure.is_some() {
        let (lh2, lox) = (traj.state.lh2_used_kg, traj.state.lox_used_kg);
        return Flown {
            traj,
            insertion: None,
            lh2,
            lox,
        };
    }
    let y = &traj.state;
    let r = Planet::EARTH.radius_m + y.altitude_m;
    let vr = y.speed_m_s * math::sin(y.gamma_rad);
    let vt = y.speed_m_s * math::cos(y.gamma_rad) + Planet::EARTH.omega_rad_s * r;
    // Into the target orbit itself: the apogee burn and, when the apogee reached is off the
    // target, the trim burn at the target (physics::insertion, burn_coast_burn_to).
    let ins = burn_coast_burn_to(
        r,
        vr,
        vt,
        y.mass_kg,
        setup.vehicle.rocket.vacuum_isp_s,
        Planet::EARTH.radius_m,
        Planet::EARTH.radius_m + mission.mission.target_orbit_altitude_m,
        Planet::EARTH.mu_m3_s2,
    )
    .ok()
    .map(|(i, _)| i);
    let circ = ins.map(|i| i.circularization_propellant_kg).unwrap_or(0.0);
    let lh2 = traj.state.lh2_used_kg + circ / (1.0 + of);
    let lox = traj.state.lox_used_kg + circ * of / (1.0 + of);
    Flown {
        traj,
        insertion: ins,
        lh2,
        lox,
    }
}

/// Summarize one flight at fixed scale `s` flown by `guidance` (in-process or a remote node);
/// `sizing` = (iterations, converged) of the sizing loop that chose `s`.
pub fn evaluate_flight(
    mission: &Mission,
    s: f64,
    sizing: (u32, bool),
    guidance: &mut dyn GuidanceLink,
    record: bool,
) -> Evaluation {
    let raw = match guidance_core::reference::tables() {
        Ok(t) => t,
        Err(_) => return failed_evaluation(mission, s, sizing, FailureReason::BadTables),
    };
    let tables = calibrated_tables(mission, &raw);
    let setup = flight_setup(mission, &tables, s, record);
    let flown = insert(mission, &setup, fly_with(&setup, guidance));
    summarize(mission, s, sizing.0, sizing.1, flown)
}

/// Tank volume (m³) for `burned_kg` of a propellant of density `rho_kg_m3` with the tank's
/// reserve fraction `reserve` [-]: the burned mass plus the reserve, plus ullage,
/// `V = m·(1 + r)·(1 + u)/ρ` (the sizing loop's requirement).
pub fn tank_volume_m3(mission: &Mission, burned_kg: f64, rho_kg_m3: f64, reserve: f64) -> f64 {
    let p = &mission.propellant;
    burned_kg * (1.0 + reserve) * (1.0 + p.ullage_fraction) / rho_kg_m3
}

/// TPS areal mass (kg/m²) from the flight's stagnation heat-load proxy `heat_load_j_m2`
/// (Sutton–Graves, J/m²): `σ_TPS = σ_0 + k_Q·Q`, Q in GJ/m² (docs/model.md, Calibration).
pub fn tps_unit_mass_kg_m2(mission: &Mission, heat_load_j_m2: f64) -> f64 {
    let c = &mission.calibration;
    c.tps_base_kg_m2 + c.tps_kg_m2_per_gj_m2 * heat_load_j_m2.max(0.0) * 1e-9
}

/// Weigh the vehicle at scale `s` and summarize one flown mission (`iterations`, `converged`:
/// the sizing loop that chose `s`).
pub(crate) fn summarize(
    mission: &Mission,
    s: f64,
    iterations: u32,
    converged: bool,
    flown: Flown,
) -> Evaluation {
    let Flown {
        traj,
        insertion: ins,
        lh2,
        lox,
    } = flown;
    let v = &mission.vehicle;
    let c = &mission.calibration;
    let togw = mission.mission.togw_kg;
    let rocket = RocketPerformance::new(rocket_engine(mission));
    let g0 = Planet::EARTH.g0_m_s2;
    let volume = v.reference_volume_m3 * s * s * s;
    let wetted = v.reference_wetted_area_m2 * s * s;
    let d = &mission.design;
    let a0 = 340.294;
    let inputs = WeightInputs {
        togw_kg: togw,
        body_length_m: v.reference_length_m * s,
        body_volume_m3: volume,
        wetted_area_m2: wetted,
        tps_area_m2: v.tps_area_fraction * wetted,
        q_max_pa: traj.max_q_pa.max(1.0),
        ultimate_load_factor: v.ultimate_load_factor,
        // Tanks sized to what the mission burns plus reserve and ullage (the body may hold more
        // volume than one of them needs: the sizing loop scales on the larger requirement).
        lh2_volume_m3: tank_volume_m3(
            mission,
            lh2,
            mission.propellant.lh2_density_kg_m3,
            mission.propellant.lh2_reserve(),
        ),
        lox_volume_m3: tank_volume_m3(
            mission,
            lox,
            mission.propellant.lox_density_kg_m3,
            mission.propellant.lox_reserve(),
        ),
        turboramjet_count: v.turboramjet_count,
        turboramjet_airflow_kg_s: 1.225 * 0.8 * a0 * d.turboramjet_inlet_area_m2
            / f64::from(v.turboramjet_count),
        turboramjet_thrust_n: traj.max_trj_thrust_n,
        scramjet_count: v.scramjet_count,
        scramjet_inlet_area_m2: d.ramscramjet_inlet_area_m2,
        scramjet_thrust_n: traj.max_sj_thrust_n,
        rocket_count: 1,
        rocket_vacuum_thrust_n: rocket.vacuum_thrust_n,
        rocket_exit_area_m2: rocket.exit_area_m2,
    };
    let factors = WeightFactors {
        body_structure_factor: c.body_structure,
        tps_unit_mass_kg_m2: tps_unit_mass_kg_m2(mission, traj.heat_load_j_m2),
        lh2_tank_factor: c.lh2_tank,
        lox_tank_factor: c.lox_tank,
        turboramjets_factor: c.turboramjets,
        scramjet_kg_per_inlet_m2: c.scramjet_kg_per_inlet_m2,
        rocket_core_thrust_to_weight: c.rocket_core_thrust_to_weight,
        nozzle_kg_per_exit_m2: c.nozzle_kg_per_exit_m2,
        thrust_structure_factor: c.thrust_structure,
        landing_gear_factor: c.landing_gear,
        hydraulics_factor: c.subsystems,
        avionics_factor: c.subsystems,
        electrical_factor: c.subsystems,
        ..WeightFactors::default()
    };
    let dry = estimate(&inputs, &factors);
    let dry_kg = dry.total_kg();
    let ok = traj.failure.is_none() && ins.is_some();
    let circ = ins.map(|i| i.circularization_propellant_kg).unwrap_or(0.0);
    let prop = lh2 + lox;
    // Each tank's reserve (the same fraction of both unless `lox_reserve_fraction` is set: then
    // exactly `reserve_fraction · (lh2 + lox)` as before).
    let reserve = if mission.propellant.lox_reserve_fraction.is_none() {
        mission.propellant.reserve_fraction * prop
    } else {
        mission.propellant.lh2_reserve() * lh2 + mission.propellant.lox_reserve() * lox
    };
    let payload = togw - dry_kg - prop - reserve;
    let impulse = traj.state.impulse_n_s + circ * g0 * rocket.vacuum_isp_s;
    let atm_coast = if traj.coast_exit_time_s.is_finite() {
        traj.coast_exit_time_s - traj.burnout_time_s
    } else {
        0.0
    };
    let coast = atm_coast + ins.map(|i| i.coast_time_s).unwrap_or(0.0);
    let apogee_m = ins.map(|i| i.apogee_altitude_m).filter(|_| ok);
    let on_target = apogee_m
        .is_some_and(|a| (a - mission.mission.target_orbit_altitude_m).abs() <= APOGEE_BAND_M);
    let burnt = traj.burnout_q_pa.is_finite();
    let dv_eff = traj.state.effective_dv_m_s + ins.map(|i| i.circularization_dv_m_s).unwrap_or(0.0);
    let mut by_phase = traj.by_phase;
    by_phase.circularization = circ;
    let summary = Summary {
        status: if ok && on_target {
            MissionStatus::Orbit
        } else if ok {
            MissionStatus::ApogeeMissed
        } else {
            MissionStatus::Failed
        },
        failure: traj.failure,
        payload_kg: payload,
        togw_kg: togw,
        dry_mass_kg: dry_kg,
        propellant_kg: prop,
        reserve_kg: reserve,
        lh2_kg: lh2,
        lox_kg: lox,
        total_flight_time_s: traj.burnout_time_s + coast,
        atmospheric_flight_time_s: traj.burnout_time_s,
        coast_time_s: coast,
        apogee_reached_km: apogee_m.unwrap_or(0.0) / 1000.0,
        predicted_apogee_km: opt(traj.predicted_apogee_altitude_m / 1000.0),
        burnout_altitude_m: Some(traj.burnout_state.altitude_m).filter(|_| burnt),
        burnout_dynamic_pressure_pa: opt(traj.burnout_q_pa),
        coast_drag_loss_m_s: if burnt && ok {
            traj.burnout_state.effective_dv_m_s - traj.state.effective_dv_m_s
        } else {
            0.0
        },
        atmospheric_coast_time_s: atm_coast,
        average_isp_s: if prop > 0.0 {
            dv_eff / (g0 * math::ln(togw / (togw - prop)))
        } else {
            0.0
        },
        impulse_average_isp_s: if prop > 0.0 {
            impulse / (g0 * prop)
        } else {
            0.0
        },
        effective_dv_m_s: dv_eff,
        payload_ratio: payload / togw,
        mass_ratio: togw / (togw - prop),
        structural_ratio: dry_kg / (dry_kg + prop),
        propellant_ratio: prop / togw,
        vehicle_length_m: v.reference_length_m * s,
        vehicle_scale: s,
        sizing_iterations: iterations,
        sizing_converged: converged,
        propellant_by_phase_kg: by_phase,
        dry_mass_breakdown_kg: DryBreakdown {
            structure: dry.structure_kg(),
            tps: dry.tps_kg,
            tanks: dry.tanks_kg(),
            engines: dry.engines_kg(),
            subsystems: dry.subsystems_kg(),
        },
        max_dynamic_pressure_pa: traj.max_q_pa,
        max_turboramjet_thrust_n: traj.max_trj_thrust_n,
        heat_load_j_m2: traj.heat_load_j_m2,
        lh2_tank_volume_m3: inputs.lh2_volume_m3,
        lox_tank_volume_m3: inputs.lox_volume_m3,
        max_load_factor: traj.max_load_factor,
        max_alpha_deg: traj.max_alpha_rad.to_degrees(),
        rocket_ignition_time_s: opt(traj.rocket_ignition_s),
        airbreathing_shutdown_time_s: opt(traj.ab_shutdown_s),
        pull_up_start_time_s: opt(traj.pull_up_start_s),
        engine_switch_time_s: opt(traj.switch_time_s),
        engine_switch_mach: opt(traj.switch_mach),
        scramjet_saturation_time_s: opt(traj.sj_saturation_s),
        cruise_end_mach: opt(traj.cruise_end_mach),
        scramjet_rocket_overlap_s: traj.overlap_s,
        circularization_dv_m_s: ins.map(|i| i.circularization_dv_m_s).unwrap_or(0.0),
        perigee_altitude_m: ins.map(|i| i.perigee_altitude_m).unwrap_or(0.0),
        guidance_steps: traj.steps,
        trajectory_digest: traj.digest.hex(),
    };
    Evaluation {
        summary,
        samples: traj.samples,
        dry,
        link_error: traj.link_error,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mission_status_serializes_as_the_old_strings() {
        for (st, text) in [
            (MissionStatus::Orbit, "orbit"),
            (MissionStatus::ApogeeMissed, "apogee_missed"),
            (MissionStatus::Failed, "failed"),
        ] {
            assert_eq!(serde_json::to_string(&st).unwrap(), format!("\"{text}\""));
            assert_eq!(st.to_string(), text);
            assert_eq!(st.as_str(), text);
        }
        assert!(MissionStatus::Orbit.is_orbit());
        assert!(!MissionStatus::Failed.is_orbit());
    }

    #[test]
    fn truth_vehicle_is_filled_from_the_mission_not_read_from_the_kernel_config() {
        let m = Mission::reference().unwrap();
        let raw = guidance_core::reference::tables().unwrap();
        let setup = flight_setup(&m, &calibrated_tables(&m, &raw), 1.25, false);
        let v = &setup.vehicle;
        assert_eq!(
            v.reference_area_m2,
            m.vehicle.reference_aero_area_m2 * 1.25 * 1.25
        );
        assert_eq!(
            v.reference_area_m2,
            setup.guidance.vehicle.reference_area_m2
        );
        assert_eq!(
            v.turboramjet_inlet_area_m2,
            m.design.turboramjet_inlet_area_m2
        );
        assert_eq!(
            v.ramscramjet_inlet_area_m2,
            m.design.ramscramjet_inlet_area_m2
        );
        assert_eq!(
            setup.target_orbit_altitude_m,
            setup.guidance.law.target_orbit_altitude_m
        );
        assert_eq!(setup.planet, setup.guidance.planet);
    }
}
