//! Instruction-count benchmarks (gungraun, on valgrind's callgrind): figures that hold on a noisy
//! machine, where the criterion benches (`benches/guidance.rs`, `benches/mission.rs`) give wall
//! time.
//!
//! What is measured (callgrind `Ir`, the instructions executed inside the benchmark function; the
//! setup functions run outside the measurement):
//!
//! * `kernel_step::step::<phase>`: one `Guidance::step` of the kernel in each flight phase, on the
//!   reference flight itself. The setup sizes the reference mission, flies it at the sized scale
//!   with its guidance inputs and commands logged (`host_sim::mission::flight::fly_logged`),
//!   replays the logged inputs into a fresh kernel up to the middle step of the phase (checking
//!   every replayed command against the logged one bit for bit, so the kernel is in exactly the
//!   state it had in flight), and hands that kernel and the step's input to the benchmark.
//! * `kernel_step::replay_flight`: every kernel step of the reference flight in order (the logged
//!   inputs into a fresh kernel); divided by the step count it is the mean kernel step.
//! * `mission::trajectory`: one atmospheric trajectory (`fly`) of the reference mission at the sized
//!   scale, kernel, plant and digest included.
//! * `mission::evaluation`: one design evaluation (`evaluate`: the sizing loop with all its
//!   flights, the insertion, the weights).
//!
//! Run with `cargo bench --bench instructions` (needs valgrind and `gungraun-runner` of the same
//! version as the `gungraun` crate: `cargo install gungraun-runner --version 0.20.1 --locked`).
//! `docs/performance.md` keeps the figures and the commit they were measured at.

use guidance_core::{Command, Guidance, NavInput, Phase};
use gungraun::{library_benchmark, library_benchmark_group, main};
use host_sim::mission::config::Mission;
use host_sim::mission::evaluate::{calibrated_tables, evaluate, flight_setup};
use host_sim::mission::flight::{fly, fly_logged, kernel_for, FlightSetup};
use std::hint::black_box;

/// The reference mission and the flight setup at its sized scale.
fn reference_setup() -> (Mission, FlightSetup) {
    let m = Mission::reference().expect("the embedded reference mission loads");
    let s = evaluate(&m, false).summary.vehicle_scale;
    let raw = guidance_core::reference::tables().expect("reference tables");
    let tables = calibrated_tables(&m, &raw);
    let setup = flight_setup(&m, &tables, s, false);
    (m, setup)
}

/// A kernel in flight and the input of the step to measure.
struct Prepared {
    kernel: Guidance,
    input: NavInput,
}

/// The kernel of the sized reference flight replayed up to the middle step of `phase` (the phase
/// of the logged command), checked bit for bit against the logged commands.
fn kernel_in(phase: Phase) -> Prepared {
    let (_, setup) = reference_setup();
    let (traj, log) = fly_logged(&setup);
    assert!(traj.failure.is_none(), "reference flight failed: {traj:?}");
    let steps = log.steps();
    let in_phase: Vec<usize> = (0..steps.len())
        .filter(|&i| steps[i].1.phase == phase)
        .collect();
    assert!(!in_phase.is_empty(), "no step in {phase:?}");
    let at = in_phase[in_phase.len() / 2];
    let mut kernel = kernel_for(&setup).expect("reference kernel configuration");
    for (nav, cmd) in &steps[..at] {
        let c = kernel.step(nav);
        assert!(same_bits(&c, cmd), "replay diverged at tick {}", nav.tick);
    }
    Prepared {
        kernel,
        input: steps[at].0,
    }
}

/// Two commands with the same bits (the kernel is deterministic; `PartialEq` would call NaN
/// telemetry different).
fn same_bits(a: &Command, b: &Command) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

/// The logged inputs of the sized reference flight and a fresh kernel.
fn flight_inputs() -> (Guidance, Vec<NavInput>) {
    let (_, setup) = reference_setup();
    let (traj, log) = fly_logged(&setup);
    assert!(traj.failure.is_none(), "reference flight failed: {traj:?}");
    let kernel = kernel_for(&setup).expect("reference kernel configuration");
    (kernel, log.steps().iter().map(|(n, _)| *n).collect())
}

#[library_benchmark]
#[bench::initial_ascent(args = (Phase::InitialAscent), setup = kernel_in)]
#[bench::cruise(args = (Phase::Cruise), setup = kernel_in)]
#[bench::pull_up(args = (Phase::PullUp), setup = kernel_in)]
#[bench::orbit_insertion(args = (Phase::OrbitInsertion), setup = kernel_in)]
#[bench::coast(args = (Phase::Coast), setup = kernel_in)]
fn step(mut p: Prepared) -> Command {
    black_box(p.kernel.step(black_box(&p.input)))
}

#[library_benchmark]
#[bench::reference(setup = flight_inputs)]
fn replay_flight(input: (Guidance, Vec<NavInput>)) -> u64 {
    let (mut kernel, navs) = input;
    let mut ticks = 0;
    for nav in &navs {
        ticks += black_box(kernel.step(black_box(nav))).tick;
    }
    ticks
}

#[library_benchmark]
#[bench::reference(setup = reference_setup)]
fn trajectory(input: (Mission, FlightSetup)) -> u64 {
    let traj = black_box(fly(black_box(&input.1)));
    traj.steps
}

fn reference_mission() -> Mission {
    Mission::reference().expect("the embedded reference mission loads")
}

#[library_benchmark]
#[bench::reference(setup = reference_mission)]
fn evaluation(m: Mission) -> f64 {
    black_box(evaluate(black_box(&m), false)).summary.payload_kg
}

library_benchmark_group!(
    name = kernel_step;
    benchmarks = step, replay_flight
);

library_benchmark_group!(
    name = mission;
    benchmarks = trajectory, evaluation
);

main!(library_benchmark_groups = kernel_step, mission);
