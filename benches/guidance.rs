//! Criterion benchmarks of the onboard guidance kernel (`guidance-core`).
//!
//! Configuration: the shared reference fixture `guidance_core::reference::config()` (the one the
//! kernel's own tests use) with the compiled-in reference tables.
//!
//! What is measured:
//!
//! * `step/<phase>`: the cost of one [`Guidance::step`] call in each flight phase
//!   (`initial_ascent`, `cruise_turboramjet` at Mach < 3, `cruise_scramjet_free` at Mach > 3 with
//!   the ram/scramjet throttle free, `pull_up`, `orbit_insertion`). The phase cannot be set from
//!   outside the kernel, so each phase is reached by driving one kernel through public `step`
//!   calls along a representative ascent (the transition triggers of `guidance_core::phase`; air
//!   data from the kernel tests' simple model, a = 295.07 m/s, H = 6500 m); the kernel is cloned at
//!   each checkpoint. Every measured iteration steps a fresh clone of that checkpoint once, with
//!   a tick one above the checkpoint's last tick, so the tick always strictly increases and every
//!   iteration sees the same state. The clone is made outside the timing
//!   (`iter_batched_ref`, `BatchSize::SmallInput`). Before timing, each benchmark checks once that
//!   the command belongs to the intended phase (and engine regime), so it cannot silently measure
//!   the wrong law, and prints one line per phase (α, throttles, rocket, solve status and
//!   iterations) describing the step being measured.
//! * `table/aero_lookup_cursor`: one `AeroTable::lookup` with a remembered `Cursor` along a slowly
//!   increasing Mach sweep (0.4 to 24 in steps of 0.001, the way Mach moves between guidance
//!   ticks), i.e. the amortized O(1) bracket walk the kernel uses.
//! * `table/aero_lookup_fresh`: one `AeroTable::eval` (throw-away cursor, bracket walked from the
//!   first breakpoint) over the same sweep.
//!
//! Run with `cargo bench --bench guidance` (about 20 s: 0.5 s warm-up and 2 s measurement per
//! benchmark). A single benchmark or group: `cargo bench --bench guidance -- step/pull_up`.

use std::hint::black_box;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkGroup, Criterion};
use guidance_core::model::AeroTable;
use guidance_core::table::Cursor;
use guidance_core::{reference, Command, Faults, Guidance, NavInput, Phase};

/// Speed of sound of the benchmark's air-data model, m/s (as in the kernel's unit tests).
const SOUND_SPEED_M_S: f64 = 295.07;

/// Navigation input with the kernel tests' simple air data (a = 295.07 m/s, H = 6500 m).
fn nav(tick: u64, v: f64, gamma: f64, h: f64, m: f64, q: f64) -> NavInput {
    let mach = v / SOUND_SPEED_M_S;
    NavInput {
        tick,
        speed_m_s: v,
        gamma_rad: gamma,
        altitude_m: h,
        range_m: 0.0,
        mass_kg: m,
        mach,
        q_pa: q,
        static_pressure_pa: 2.0 * q / (1.4 * mach * mach),
        density_scale_height_m: 6500.0,
    }
}

/// A kernel prepared in one phase and the input of the step to measure from it.
struct Checkpoint {
    kernel: Guidance,
    input: NavInput,
}

/// Kernels at the start of every benchmarked phase, reached through public `step` calls only.
struct Checkpoints {
    initial_ascent: Checkpoint,
    cruise_turboramjet: Checkpoint,
    cruise_scramjet_free: Checkpoint,
    pull_up: Checkpoint,
    orbit_insertion: Checkpoint,
}

/// Step `g` once and check the command was accepted and the kernel is now in `after`.
fn drive(g: &mut Guidance, n: &NavInput, after: Phase) -> Command {
    let c = g.step(n);
    assert!(
        !c.faults.contains(Faults::INPUT_REJECTED),
        "preparation step {} rejected: {c:?}",
        n.tick
    );
    assert_eq!(g.phase(), after, "after preparation step {}: {c:?}", n.tick);
    c
}

fn checkpoints() -> Checkpoints {
    let a = SOUND_SPEED_M_S;
    let mut g =
        Guidance::with_reference_tables(reference::config()).expect("reference configuration");

    // Phase 1: climb on the turboramjets with the throttle free (the 2x2 (alpha, phi) solve
    // converges below full throttle), q still below q_cruise.
    drive(
        &mut g,
        &nav(1, 250.0, 0.02, 1_500.0, 416_000.0, 60_000.0),
        Phase::InitialAscent,
    );
    let initial_ascent = Checkpoint {
        kernel: g.clone(),
        input: nav(2, 250.5, 0.0201, 1_505.0, 415_990.0, 60_050.0),
    };

    // q reaches q_cruise at Mach 2.4: Cruise from the next step on.
    drive(
        &mut g,
        &nav(2, 700.0, 0.05, 11_000.0, 400_000.0, 90_000.0),
        Phase::Cruise,
    );
    drive(
        &mut g,
        &nav(3, 735.0, 0.04, 11_500.0, 399_000.0, 90_000.0),
        Phase::Cruise,
    );
    let cruise_turboramjet = Checkpoint {
        kernel: g.clone(),
        input: nav(4, 738.0, 0.04, 11_600.0, 398_900.0, 90_000.0),
    };

    // Past the Mach-3 switch: the ram/scramjet holds q with its throttle free.
    drive(
        &mut g,
        &nav(4, 3.5 * a, 0.02, 20_000.0, 385_000.0, 90_000.0),
        Phase::Cruise,
    );
    drive(
        &mut g,
        &nav(5, 4.0 * a, 0.0, 25_000.0, 380_000.0, 90_000.0),
        Phase::Cruise,
    );
    let cruise_scramjet_free = Checkpoint {
        kernel: g.clone(),
        input: nav(6, 4.01 * a, 0.0, 25_010.0, 379_950.0, 90_000.0),
    };

    // Mach reaches M_pull = 14.919: PullUp from the next step on.
    drive(
        &mut g,
        &nav(6, 14.92 * a, 0.01, 33_000.0, 260_000.0, 90_000.0),
        Phase::PullUp,
    );
    drive(
        &mut g,
        &nav(7, 14.95 * a, 0.01, 33_200.0, 259_000.0, 85_000.0),
        Phase::PullUp,
    );
    let pull_up = Checkpoint {
        kernel: g.clone(),
        input: nav(8, 14.96 * a, 0.0101, 33_300.0, 258_900.0, 84_000.0),
    };

    // q falls below the air-breathing limit (10 kPa): OrbitInsertion from the next step on.
    drive(
        &mut g,
        &nav(8, 15.5 * a, 0.01, 45_000.0, 250_000.0, 9_000.0),
        Phase::OrbitInsertion,
    );
    drive(
        &mut g,
        &nav(9, 15.6 * a, 0.012, 45_500.0, 249_000.0, 8_000.0),
        Phase::OrbitInsertion,
    );
    let orbit_insertion = Checkpoint {
        kernel: g.clone(),
        input: nav(10, 15.7 * a, 0.013, 46_000.0, 248_000.0, 7_000.0),
    };

    Checkpoints {
        initial_ascent,
        cruise_turboramjet,
        cruise_scramjet_free,
        pull_up,
        orbit_insertion,
    }
}

/// One step of a clone of the checkpoint, outside any timing: the command to check.
fn probe(cp: &Checkpoint) -> Command {
    let c = cp.kernel.clone().step(&cp.input);
    assert!(
        !c.faults.contains(Faults::INPUT_REJECTED),
        "input rejected: {c:?}"
    );
    assert!(
        !c.faults.contains(Faults::SOLVE_FALLBACK),
        "solve fallback: {c:?}"
    );
    eprintln!(
        "{:>16}: tick {} M {:.2} alpha {:.4} phi_trj {:.3} phi_sj {:.3} rocket {} solve status {} iterations {}",
        c.phase.name(),
        c.tick,
        cp.input.mach,
        c.alpha_rad,
        c.turboramjet_throttle,
        c.ramscramjet_throttle,
        c.rocket_on,
        c.telemetry.solve_status,
        c.telemetry.solve_iterations
    );
    c
}

/// Benchmark one step of a fresh clone of `cp` per iteration.
fn bench_step(group: &mut BenchmarkGroup<'_, WallTime>, name: &str, cp: &Checkpoint) {
    group.bench_function(name, |b| {
        b.iter_batched_ref(
            || cp.kernel.clone(),
            |g| g.step(black_box(&cp.input)),
            BatchSize::SmallInput,
        )
    });
}

fn step_benches(c: &mut Criterion) {
    let cps = checkpoints();

    let ia = probe(&cps.initial_ascent);
    assert_eq!(ia.phase, Phase::InitialAscent, "{ia:?}");
    assert!(
        ia.turboramjet_throttle > 0.0 && ia.turboramjet_throttle < 1.0,
        "throttle not free: {ia:?}"
    );

    let ct = probe(&cps.cruise_turboramjet);
    assert_eq!(ct.phase, Phase::Cruise, "{ct:?}");
    assert!(cps.cruise_turboramjet.input.mach < 3.0);
    assert!(
        ct.turboramjet_throttle > 0.0 && ct.ramscramjet_throttle == 0.0,
        "{ct:?}"
    );

    let cs = probe(&cps.cruise_scramjet_free);
    assert_eq!(cs.phase, Phase::Cruise, "{cs:?}");
    assert!(cps.cruise_scramjet_free.input.mach > 3.0);
    assert_eq!(cs.turboramjet_throttle, 0.0, "{cs:?}");
    assert!(
        cs.ramscramjet_throttle > 0.0 && cs.ramscramjet_throttle < 1.0,
        "scramjet throttle not free: {cs:?}"
    );

    let pu = probe(&cps.pull_up);
    assert_eq!(pu.phase, Phase::PullUp, "{pu:?}");
    assert_eq!(pu.ramscramjet_throttle, 1.0, "{pu:?}");

    let oi = probe(&cps.orbit_insertion);
    assert_eq!(oi.phase, Phase::OrbitInsertion, "{oi:?}");
    assert!(oi.rocket_on, "{oi:?}");

    let mut group = c.benchmark_group("step");
    bench_step(&mut group, "initial_ascent", &cps.initial_ascent);
    bench_step(&mut group, "cruise_turboramjet", &cps.cruise_turboramjet);
    bench_step(
        &mut group,
        "cruise_scramjet_free",
        &cps.cruise_scramjet_free,
    );
    bench_step(&mut group, "pull_up", &cps.pull_up);
    bench_step(&mut group, "orbit_insertion", &cps.orbit_insertion);
    group.finish();
}

/// Mach 0.4 to 24 in steps of 0.001: how Mach moves between guidance ticks along the ascent.
fn mach_sweep() -> Vec<f64> {
    (0..=23_600).map(|i| 0.4 + 0.001 * f64::from(i)).collect()
}

fn table_benches(c: &mut Criterion) {
    let aero: AeroTable = guidance_core::reference::aero().expect("reference aero table");
    let sweep = mach_sweep();
    assert!(sweep
        .iter()
        .all(|&m| m >= aero.x_min() && m <= aero.x_max()));
    {
        let mut cursor = Cursor::new();
        for &m in &sweep {
            assert_eq!(
                aero.lookup(&mut cursor, m),
                aero.eval(m),
                "cursor lookup at Mach {m}"
            );
        }
    }

    let mut group = c.benchmark_group("table");
    group.bench_function("aero_lookup_cursor", |b| {
        let mut cursor = Cursor::new();
        let mut i = 0;
        b.iter(|| {
            if i == sweep.len() {
                // Back to the start of the sweep: a new cursor, as at a new take-off.
                i = 0;
                cursor = Cursor::new();
            }
            let m = sweep[i];
            i += 1;
            black_box(&aero).lookup(&mut cursor, black_box(m))
        })
    });
    group.bench_function("aero_lookup_fresh", |b| {
        let mut i = 0;
        b.iter(|| {
            if i == sweep.len() {
                i = 0;
            }
            let m = sweep[i];
            i += 1;
            black_box(&aero).eval(black_box(m))
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(500));
    targets = step_benches, table_benches
}
criterion_main!(benches);
