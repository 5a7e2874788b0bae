//! Golden trajectories: `(guidance_steps, trajectory_digest)` pinned for three missions — the
//! word-wise trajectory digest over the raw bits of every guidance input and command, in order
//! (`host_sim::mission::digest::TrajectoryDigest`).
//!
//! The same digests must come out twice in one process, in separate processes (the `ssto` binary),
//! with 1 and N rayon worker threads, and in debug and release builds (`.ci/run` runs this file in
//! both profiles).
//!
//! **Regenerating a golden.** Run `cargo run --release -- simulate --json <the mission's --set
//! flags>` and copy `guidance_steps` and `trajectory_digest`. That is legitimate only when a change
//! is meant to move trajectories (models, laws, tables, the reference mission, the digest layout);
//! name the cause in the commit. If a golden moves without such a change, `tests/parity.rs` and
//! `guidance-core`'s `parity_*` tests say which operation moved.

use host_sim::mission::config::{Mission, REFERENCE_MISSION_TOML};
use host_sim::mission::evaluate::{evaluate, MissionStatus};
use rayon::prelude::*;
use std::process::Command;

/// (name, `--set` overrides of the reference mission, steps, digest)
const GOLDENS: [(&str, &[&str], u64, &str); 3] = [
    // The paper's Table 1 design (reaches orbit).
    // moved (issue 9, second integration): (a) credible physics, (b) the handover cruise law
    // (the ram/scramjet keeps the turboramjet's acceleration at the switch), (c) the paper-fit
    // calibration refitted for it (tables/reference_mission.toml), (d) the THR persistence rule
    // also asks for the previous speed and mass near the input's, (e) the handover acceleration
    // extrapolated to the switch Mach; then (issue 12) the coast predictor's density-adapted RK4
    // step (apogee 399.999 -> 400.001 km).
    // moved: issue 11 merged (wt-perf: sizing secant to 5e-10, US76 exp·ln, Illinois burnout
    // bracket); same steps.
    // moved (issue 13 item 7): γ tracking and the γ̇-error estimate in the reference mission.
    // moved: issue 12 sliced coast predictor (closed-form Δ-model cut-off; apogee 400.001 ->
    // 399.896 km, one step more).
    // moved: both merged (feedback + sliced predictor; apogee 399.878 km).
    // moved (issue 9 item 5): time-tagged events (Mach-3 switch, THR, points C and E take
    // effect one period after their interpolated crossing; CMD frame carries the tag) and the
    // predictor's density taper above the exit (apogee 399.917 km, three steps fewer); then the
    // review fixes: the pull-up's γ reference extrapolated to the tagged time (same steps).
    // moved (issue 11, wt-perf2): the sizing loop converges to a different s within 5e-10 (secant
    // on the volume residual, Newton first step: 5 flights, s 1.02563782300438 ->
    // 1.0256378230259924, payload 18,937.923663 -> 18,937.923658 kg); same steps.
    // moved (issue 13 item 7): the acceleration feedback of the handover cruise
    // (law.tau_v_dot_bias_s = 30 s): the cruise flies a_h, the flight 74 s shorter (payload 20,186 kg,
    // apogee 399.880 km, 393 steps fewer).
    // moved: both merged (wt-perf2 sizing loop + acceleration feedback; 5 sizing flights).
    // moved (issue 13, campaign wall time): the digest is the word-wise TrajectoryDigest instead
    // of byte-wise FNV-1a, and US76's hydrostatic pressure comes from its Hermite table
    // (relative error <= 1.3e-11); same steps.
    // moved (issue 9): the insertion ends in the target orbit (a trim burn at 400 km books the
    // apogee error, physics::insertion::burn_coast_burn_to): the circularization propellant
    // changes by the 121-m apogee error's cost, so the sized vehicle and one step more (payload
    // 20,185.6 -> 20,183 kg, apogee 399.879 km).
    // moved (issue 11, the sizing residual's steps): the air data's density scale height is
    // continuous across US76's layer bases (lapse rate blended over ±500 m′; at the tropopause
    // it stepped 7,859 -> 6,364 m and the q-hold's γ_q with it), and the V̇-error estimate counts
    // the ram/scramjet's first period by the share flown on its command (1 − τ; the turboramjet's
    // model error had entered it when the Mach-3 switch's tag was near 1). Payload 20,183.0005 ->
    // 20,182.1110 kg, apogee 399.886 km; same steps.
    ("reference", &[], 24380, "9d00915dd96c7772"),
    // A lower cruise q and pull-up Mach (reaches orbit, different sized vehicle).
    (
        "low_q",
        &["q_cruise_pa=80000", "mach_pull=14.0"],
        // moved: as `reference` (a)-(e) and the predictor step (apogee 399.980 km).
        // moved: as `reference`, issue 11 merged.
        // moved: as `reference`, issue 13 item 7 (flight-path feedback).
        // moved: as `reference`, issue 12 sliced coast predictor (apogee 399.980 -> 399.831 km).
        // moved: both merged (apogee 399.765 km).
        // moved: as `reference`, time-tagged events and the taper (apogee 399.800 km), and the
        // γ reference at the tagged time.
        // moved: as `reference`, the sizing loop converges to a different s within 5e-10
        // (s 1.0242827360780289 -> 1.024282736079593); same steps.
        // moved: as `reference`, the acceleration feedback (apogee 399.608 km).
        // moved: both merged (wt-perf2 sizing loop + acceleration feedback).
        // moved: as `reference`, the word-wise digest and the US76 pressure table; same steps.
        // moved: as `reference`, the insertion into the target orbit (apogee 399.605 km); same
        // steps.
        // moved: as `reference`, the continuous air-data scale height and the estimator's first
        // period (apogee 399.597 km, one step more).
        26633,
        "b4bd02a79cf8380b",
    ),
    // Undersized turboramjets: the vehicle cannot leave the transonic region and crashes.
    (
        "crash",
        &["turboramjet_inlet_area_m2=1.0"],
        // moved: the refitted turboramjet C_T (1.304): the crash comes at 49.4 s.
        // moved: issue 11 merged (US76 exp·ln, a few ulp); same steps.
        // moved: issue 13 item 7, the γ tracking in the sinking ascent: the crash comes one step earlier.
        // moved: the digest carries the commands' time tag (issue 9 item 5); same steps.
        // moved: the word-wise digest and the US76 pressure table; same steps.
        246,
        "25f694e4717e9cff",
    ),
];

fn mission(sets: &[&str]) -> Mission {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Mission::from_toml_str(REFERENCE_MISSION_TOML, "reference", &sets).unwrap()
}

fn digest(sets: &[&str]) -> (u64, String) {
    let s = evaluate(&mission(sets), false).summary;
    (s.guidance_steps, s.trajectory_digest)
}

#[test]
fn golden_digests_match_twice_in_one_process() {
    for (name, sets, steps, d) in GOLDENS {
        for _ in 0..2 {
            assert_eq!(
                digest(sets),
                (steps, d.to_string()),
                "golden `{name}` moved"
            );
        }
    }
}

#[test]
fn golden_digests_match_with_1_and_n_worker_threads() {
    for threads in [1, 2, 4] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let got: Vec<(u64, String)> =
            pool.install(|| GOLDENS.par_iter().map(|g| digest(g.1)).collect());
        for ((name, _, steps, d), g) in GOLDENS.iter().zip(got) {
            assert_eq!(
                g,
                (*steps, d.to_string()),
                "golden `{name}` with {threads} threads"
            );
        }
    }
}

#[test]
fn golden_digests_match_in_separate_processes() {
    for (name, sets, steps, d) in GOLDENS {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_ssto"));
        cmd.args(["simulate", "--json"]);
        for s in sets {
            cmd.args(["--set", s]);
        }
        let out = cmd.output().unwrap();
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["guidance_steps"].as_u64().unwrap(), steps, "{name}");
        assert_eq!(v["trajectory_digest"].as_str().unwrap(), d, "{name}");
    }
}

#[test]
fn golden_failed_mission_reports_reason_and_time() {
    let s = evaluate(&mission(GOLDENS[2].1), false).summary;
    assert_eq!(s.status, MissionStatus::Failed);
    let f = s.failure.unwrap();
    assert_eq!(f.phase, "cruise");
    assert!(f.time_s > 10.0 && f.time_s < 300.0, "{}", f.time_s);
}
