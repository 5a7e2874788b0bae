//! Issue 10 (kernel): regression tests for each defect, proptest cases and a bounded fuzz test.
//!
//! Everything here uses the kernel's public API only. The flight is a synthetic, open-loop but
//! self-consistent profile ([`profile`]): Mach ramps 0.4 → 28 over [`PROFILE_TICKS`] ticks,
//! q rises to just above q_cruise, is held through the cruise, then decays; the altitude follows
//! from an exponential atmosphere (p = p0·exp(−h/H)), `q = (γ/2)·p·M²` and `V = a·M` with
//! a = 295.07 m/s, so every sample satisfies the air-data identities a real air-data computer
//! (and the host plant) satisfies. A clean kernel flown along it passes every phase.
//!
//! The fuzz test ([`bounded_fuzz_single_outliers_never_wedge_or_advance_the_kernel`]) starts
//! [`SNAPSHOTS`] clones of that clean kernel at evenly spaced ticks, and from each runs
//! [`SEQS_PER_SNAPSHOT`] windows of [`WINDOW`] steps in which single bad samples (bad tick,
//! absurd value, NaN, trigger outlier: q = 90 kPa, Mach 50, q = 0, V = 8000 m/s, q = 1e308) are
//! injected at least 3 steps apart, side by side with a twin kernel that sees the clean samples.
//! It checks: every command finite and within limits; every absurd or non-finite sample rejected;
//! a clean sample after a bad one accepted (never wedged); the faulted kernel never ahead of its
//! twin (phase, Mach-3 switch, rocket) for more than 2 steps, and back in its twin's phase at the
//! end. Deterministic (xorshift seed), bounded: about 1000 sequences, 1.3·10⁵ kernel steps, under 10 s in debug.

use guidance_core::phase::PERSIST_APOGEE_FRAC;
use guidance_core::reference::{config, tables};
use guidance_core::schedule::AirBreather;
use guidance_core::{Command, Faults, Guidance, NavInput, Phase};
use proptest::prelude::*;

/// Speed of sound of the synthetic atmosphere, m/s.
const A_M_S: f64 = 295.07;
/// Density scale height of the synthetic atmosphere, m.
const H_M: f64 = 7000.0;
/// Sea-level pressure, Pa.
const P0_PA: f64 = 101_325.0;
/// Length of the synthetic flight, ticks.
const PROFILE_TICKS: u64 = 8000;
/// Fuzz: snapshots of the clean flight.
const SNAPSHOTS: u64 = 128;
/// Fuzz: sequences per snapshot.
const SEQS_PER_SNAPSHOT: u64 = 8;
/// Fuzz: steps per sequence.
const WINDOW: u64 = 64;

fn kernel() -> Guidance {
    Guidance::new(config(), tables().unwrap()).unwrap()
}

/// The clean sample of the synthetic flight at `tick` (module docs).
fn profile(tick: u64) -> NavInput {
    let k = tick as f64 / PROFILE_TICKS as f64;
    let mach = 0.4 + 27.6 * k;
    let q = if mach < 3.0 {
        10_000.0 + (95_000.0 - 10_000.0) * (mach - 0.4) / 2.6
    } else if mach < 15.4 {
        95_000.0
    } else {
        95_000.0 * (-(mach - 15.4) / 1.2).exp()
    };
    let p = (q / (0.7 * mach * mach)).min(P0_PA);
    let h = -H_M * (p / P0_PA).ln();
    let v = mach * A_M_S;
    NavInput {
        tick,
        speed_m_s: v,
        gamma_rad: 0.05 - 0.04 * k,
        altitude_m: h,
        range_m: 0.5 * v * tick as f64 * 0.2,
        mass_kg: 416_000.0 - 266_000.0 * k,
        mach,
        q_pa: 0.7 * p * mach * mach,
        static_pressure_pa: p,
        density_scale_height_m: H_M,
    }
}

fn assert_command_sane(c: &Command) {
    let l = config().law;
    assert!(c.alpha_rad.is_finite() && c.alpha_rad >= l.alpha_min_rad);
    assert!(c.alpha_rad <= l.alpha_max_rad, "{c:?}");
    assert!((0.0..=1.0).contains(&c.turboramjet_throttle), "{c:?}");
    assert!((0.0..=1.0).contains(&c.ramscramjet_throttle), "{c:?}");
    let t = c.telemetry;
    for x in [
        t.gamma_dot_cmd_rad_s,
        t.v_dot_cmd_m_s2,
        t.q_dot_cmd_pa_s,
        t.ab_thrust_est_n,
        t.rocket_thrust_est_n,
        t.apogee_altitude_m,
        t.pitch_rad,
    ] {
        assert!(x.is_finite(), "telemetry not finite: {t:?}");
    }
}

/// The clean kernel flown to `tick` (exclusive), and its phase changes (tick, new phase).
fn flown_to(tick: u64) -> (Guidance, Vec<(u64, Phase)>) {
    let mut g = kernel();
    let mut events = Vec::new();
    for t in 0..tick {
        let before = g.phase();
        let c = g.step(&profile(t));
        assert!(!c.faults.contains(Faults::INPUT_REJECTED), "{t}: {c:?}");
        if g.phase() != before {
            events.push((t, g.phase()));
        }
    }
    (g, events)
}

/// First tick of `phase` in the clean flight.
fn phase_start(phase: Phase) -> u64 {
    if phase == Phase::InitialAscent {
        return 0;
    }
    let (_, events) = flown_to(PROFILE_TICKS);
    events
        .iter()
        .find(|(_, p)| *p == phase)
        .map(|(t, _)| t + 1)
        .unwrap()
}

#[test]
fn the_clean_profile_flies_every_phase_with_no_rejection() {
    let (g, events) = flown_to(PROFILE_TICKS);
    let phases: Vec<Phase> = events.iter().map(|e| e.1).collect();
    assert_eq!(
        phases,
        [
            Phase::Cruise,
            Phase::PullUp,
            Phase::OrbitInsertion,
            Phase::Coast
        ],
        "{events:?}"
    );
    assert_eq!(g.phase(), Phase::Coast);
}

// ---- Defect 1: one bad tick wedges the kernel -------------------------------------------------

#[test]
fn a_tick_of_u64_max_is_rejected_and_does_not_wedge_the_kernel() {
    let (mut g, _) = flown_to(100);
    let mut bad = profile(100);
    bad.tick = u64::MAX;
    let c = g.step(&bad);
    assert!(c.faults.contains(Faults::INPUT_REJECTED), "{c:?}");
    for t in 101..110 {
        let c = g.step(&profile(t));
        assert!(!c.faults.contains(Faults::INPUT_REJECTED), "{t}: {c:?}");
    }
}

#[test]
fn a_tick_of_u64_max_first_is_rejected_and_does_not_wedge_the_kernel() {
    let mut g = kernel();
    let mut bad = profile(0);
    bad.tick = u64::MAX;
    assert!(g.step(&bad).faults.contains(Faults::INPUT_REJECTED));
    let c = g.step(&profile(1));
    assert!(!c.faults.contains(Faults::INPUT_REJECTED), "{c:?}");
}

// ---- Defect 2: transitions trust single samples -----------------------------------------------

/// The command and the kernel agree on the phase: a command in `Coast` (rocket off) only from a
/// kernel that has taken the burnout transition, the command of any other phase only from a
/// kernel not in `Coast` (the host latches its engines off on the first coast command).
fn assert_command_matches_kernel(c: &Command, g: &Guidance) {
    assert_eq!(
        c.phase == Phase::Coast,
        g.phase() == Phase::Coast,
        "command phase {:?}, kernel phase {:?}: {c:?}",
        c.phase,
        g.phase()
    );
}

/// The kernel flown clean to the start of `phase` + 5, then `bad` at the next tick (its command
/// returned too), then clean.
fn one_outlier(phase: Phase, bad: impl Fn(&mut NavInput)) -> (Guidance, Command) {
    let t0 = phase_start(phase) + 5;
    let (mut g, _) = flown_to(t0);
    let mut n = profile(t0);
    bad(&mut n);
    let c = g.step(&n);
    assert_command_sane(&c);
    assert_eq!(g.phase(), phase, "one outlier changed the phase: {n:?}");
    // The returned command stays in the phase too (not only the kernel's next phase).
    assert_eq!(
        c.phase, phase,
        "one outlier changed the command's phase: {c:?}"
    );
    assert_command_matches_kernel(&c, &g);
    (g, c)
}

#[test]
fn q_of_90_kpa_in_one_sample_does_not_end_the_initial_ascent() {
    one_outlier(Phase::InitialAscent, |n| n.q_pa = 90_000.0);
}

#[test]
fn mach_50_in_one_sample_neither_ends_the_cruise_nor_latches_the_scramjet() {
    let (g, _) = one_outlier(Phase::InitialAscent, |n| n.mach = 50.0);
    assert_eq!(g.state().schedule().air_breather, AirBreather::Turboramjet);
    one_outlier(Phase::Cruise, |n| n.mach = 50.0);
}

#[test]
fn q_of_0_in_one_sample_does_not_reach_point_e() {
    one_outlier(Phase::PullUp, |n| n.q_pa = 0.0);
}

#[test]
fn v_of_8000_in_one_sample_does_not_cut_off() {
    let (mut g, c) = one_outlier(Phase::OrbitInsertion, |n| n.speed_m_s = 8000.0);
    assert!(g.state().schedule().rocket_lit);
    // The outlier's own command keeps the rocket lit: the host latches burnout on the first
    // coast command, so a coast command the kernel does not follow would end the ascent.
    assert!(c.phase != Phase::Coast && c.rocket_on, "{c:?}");
    let t = c.tick + 1;
    let c = g.step(&profile(t));
    assert!(c.phase != Phase::Coast && c.rocket_on, "{c:?}");
}

#[test]
fn v_of_8000_in_one_sample_late_in_the_insertion_does_not_cut_off() {
    // Close to the clean burnout, with the vacuum apogee already rising fast towards the target,
    // while the previous input's apogee is still below the persistence margin: no cut-off, in
    // the kernel or in the command. Once the previous apogee is within the margin the outlier
    // may confirm the cut-off (the persistence rule reads the previous input only), but then the
    // kernel takes the burnout transition with the command: they never disagree.
    let target = config().law.target_orbit_altitude_m;
    let margin = PERSIST_APOGEE_FRAC * target;
    let burnout = phase_start(Phase::Coast) - 1;
    let mut below = 0;
    for t0 in (burnout - 60..burnout).step_by(3) {
        let (mut g, _) = flown_to(t0);
        let prev_apogee = g.last_command().telemetry.apogee_altitude_m;
        let mut n = profile(t0);
        n.speed_m_s = 8000.0;
        let c = g.step(&n);
        assert_command_sane(&c);
        assert_command_matches_kernel(&c, &g);
        if prev_apogee < margin {
            below += 1;
            assert!(
                c.phase == Phase::OrbitInsertion && c.rocket_on,
                "t{t0} (previous apogee {prev_apogee} m): {c:?}"
            );
            let c = g.step(&profile(t0 + 1));
            assert!(c.phase != Phase::Coast && c.rocket_on, "t{t0}: {c:?}");
        }
    }
    assert!(below >= 10, "{below}");
}

#[test]
fn the_four_outliers_in_a_row_do_not_take_a_launched_kernel_to_coast() {
    let (mut g, _) = flown_to(10);
    let bad: [fn(&mut NavInput); 4] = [
        |n| n.q_pa = 90_000.0,
        |n| n.mach = 50.0,
        |n| n.q_pa = 0.0,
        |n| n.speed_m_s = 8000.0,
    ];
    for (i, f) in bad.iter().enumerate() {
        let mut n = profile(10 + i as u64);
        f(&mut n);
        let c = g.step(&n);
        assert_command_sane(&c);
        assert_command_matches_kernel(&c, &g);
    }
    assert_eq!(g.phase(), Phase::InitialAscent);
    assert_eq!(g.state().schedule().air_breather, AirBreather::Turboramjet);
    let c = g.step(&profile(14));
    assert!(!c.faults.contains(Faults::INPUT_REJECTED), "{c:?}");
}

// ---- Defect 3: absurd but finite values pass with no flag -------------------------------------

fn rejected_at_cruise(bad: impl Fn(&mut NavInput)) -> Command {
    let t0 = 2000;
    let (mut g, _) = flown_to(t0);
    let mut n = profile(t0);
    bad(&mut n);
    let c = g.step(&n);
    assert!(
        c.faults.contains(Faults::INPUT_REJECTED),
        "{n:?} accepted: {c:?}"
    );
    assert_command_sane(&c);
    let c2 = g.step(&profile(t0 + 1));
    assert!(!c2.faults.contains(Faults::INPUT_REJECTED), "{c2:?}");
    c
}

#[test]
fn absurd_altitudes_are_rejected() {
    rejected_at_cruise(|n| n.altitude_m = 1e300);
    rejected_at_cruise(|n| n.altitude_m = -3e6);
}

#[test]
fn absurd_masses_are_rejected() {
    rejected_at_cruise(|n| n.mass_kg = 1e-300);
    rejected_at_cruise(|n| n.mass_kg = f64::MAX);
}

#[test]
fn an_absurd_flight_path_angle_is_rejected() {
    rejected_at_cruise(|n| n.gamma_rad = 1e300);
}

#[test]
fn an_altitude_below_minus_half_the_radius_is_not_labelled_nonfinite() {
    let c = rejected_at_cruise(|n| n.altitude_m = -4.0e6);
    assert!(!c.faults.contains(Faults::NONFINITE_INPUT), "{c:?}");
}

// ---- Defect 4: telemetry not always finite ----------------------------------------------------

#[test]
fn q_of_1e308_gives_finite_telemetry() {
    for t0 in [10, 2000] {
        let (mut g, _) = flown_to(t0);
        let mut n = profile(t0);
        n.q_pa = 1e308;
        assert_command_sane(&g.step(&n));
    }
}

// ---- proptest cases ---------------------------------------------------------------------------

/// A finite value that no sensor of this vehicle can produce for the field `i` (0..9).
fn absurd(i: usize, x: f64) -> f64 {
    let big = 1e12 + x.abs() * 1e290;
    match i {
        0 => big,          // speed
        1 => 100.0 + big,  // gamma
        2 => -3e6 - big,   // altitude
        3 => 1e15 + big,   // range
        4 => 1e-300,       // mass
        5 => 1e6 + big,    // mach
        6 => 1e9 + big,    // q
        7 => 1e9 + big,    // static pressure
        _ => 1e-300 + 0.0, // scale height
    }
}

fn set_field(n: &mut NavInput, i: usize, x: f64) {
    match i {
        0 => n.speed_m_s = x,
        1 => n.gamma_rad = x,
        2 => n.altitude_m = x,
        3 => n.range_m = x,
        4 => n.mass_kg = x,
        5 => n.mach = x,
        6 => n.q_pa = x,
        7 => n.static_pressure_pa = x,
        _ => n.density_scale_height_m = x,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Any bad tick (not after the last, or far ahead) is rejected and the next good tick taken.
    #[test]
    fn prop_bad_tick_is_rejected_and_recovered(
        t0 in 1u64..PROFILE_TICKS - 2,
        back in 0u64..1000,
        ahead in 1_000_000u64..=u64::MAX / 2,
        forward in prop::bool::ANY,
    ) {
        let mut g = kernel();
        for t in t0.saturating_sub(3)..t0 {
            g.step(&profile(t));
        }
        let mut n = profile(t0);
        n.tick = if forward { t0.saturating_add(ahead) } else { (t0 - 1).saturating_sub(back) };
        prop_assert!(g.step(&n).faults.contains(Faults::INPUT_REJECTED));
        let c = g.step(&profile(t0 + 1));
        prop_assert!(!c.faults.contains(Faults::INPUT_REJECTED), "{:?}", c);
    }

    /// Any absurd finite value in any field is rejected, and does not poison the next step.
    #[test]
    fn prop_absurd_value_is_rejected(
        t0 in 1u64..PROFILE_TICKS - 2,
        field in 0usize..9,
        x in -1.0f64..1.0,
    ) {
        let mut g = kernel();
        for t in t0.saturating_sub(3)..t0 {
            g.step(&profile(t));
        }
        let mut n = profile(t0);
        set_field(&mut n, field, absurd(field, x));
        let c = g.step(&n);
        prop_assert!(c.faults.contains(Faults::INPUT_REJECTED), "{:?} {:?}", n, c);
        let c = g.step(&profile(t0 + 1));
        prop_assert!(!c.faults.contains(Faults::INPUT_REJECTED), "{:?}", c);
    }

    /// One sample with any one air-data field replaced by a value far from the flight's
    /// never changes the phase or latches an engine.
    #[test]
    fn prop_single_outlier_never_changes_phase(
        t0 in 3u64..PROFILE_TICKS - 2,
        field in prop::sample::select(vec![0usize, 5, 6]),
        value in prop::sample::select(vec![0.0, 1.0, 8000.0, 50.0, 90_000.0, 1e5, 1e308]),
    ) {
        let (mut g, events) = flown_to(t0);
        let mut twin = g.clone();
        let before = (g.phase(), *g.state().schedule());
        // The state changed phase in the step before t0: the command a rejected input holds is
        // that step's, which still names the old phase (t0 = 4210, the step after the pull-up's
        // point C, is such a case); only the state is compared then.
        let just_changed = events.last().is_some_and(|e| e.0 + 1 == t0);
        let mut n = profile(t0);
        set_field(&mut n, field, value);
        let c = g.step(&n);
        assert_command_sane(&c);
        assert_command_matches_kernel(&c, &g);
        let tc = twin.step(&profile(t0));
        let after = (g.phase(), *g.state().schedule());
        // Only if the clean sample itself fires the transition may the state move. A time-tagged
        // event (issue 9 item 5: points C and E, THR, the Mach-3 switch) fires in the clean
        // step's command while the state follows a period later: the clean command announcing a
        // new phase or a lit rocket counts as firing (t0 = 4210, the pull-up's point C, is such
        // a step; the rejected outlier only delays the event by one period).
        let clean_fires = tc.phase != before.0 || tc.rocket_on != before.1.rocket_lit;
        if !clean_fires && twin.phase() == before.0 && *twin.state().schedule() == before.1 {
            prop_assert_eq!(after, before, "{:?}", n);
            // ... and the command (its phase and rocket) stay those of the clean sample.
            if !just_changed {
                prop_assert_eq!((c.phase, c.rocket_on), (tc.phase, tc.rocket_on), "{:?}", n);
            }
        }
    }
}

// ---- bounded fuzz -----------------------------------------------------------------------------

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// How far the faulted kernel is ahead of its twin: phase, Mach-3 switch, rocket.
fn ahead(f: &Guidance, c: &Guidance) -> bool {
    let sw = |g: &Guidance| g.state().schedule().air_breather != AirBreather::Turboramjet;
    f.phase() > c.phase()
        || (sw(f) && !sw(c))
        || (f.state().schedule().rocket_lit && !c.state().schedule().rocket_lit)
}

/// A bad version of `n`; returns whether it must be rejected.
fn corrupt(rng: &mut Rng, n: &mut NavInput, last_tick: u64) -> bool {
    let kind = rng.below(14);
    match kind {
        0 => n.tick = u64::MAX,
        1 => n.tick = last_tick,
        2 => n.tick = 0,
        3 => n.tick = last_tick.saturating_add(1 << 40),
        4 => set_field(n, rng.below(9) as usize, f64::NAN),
        5 => {
            let i = rng.below(9) as usize;
            set_field(n, i, absurd(i, (rng.below(1000) as f64) / 1000.0));
        }
        6 => set_field(n, rng.below(9) as usize, f64::INFINITY),
        7 => n.q_pa = 90_000.0,
        8 => n.mach = 50.0,
        9 => n.q_pa = 0.0,
        10 => n.speed_m_s = 8000.0,
        11 => n.q_pa = 1e308,
        12 => n.altitude_m = -3e6,
        _ => n.mass_kg = if rng.below(2) == 0 { 1e-300 } else { f64::MAX },
    }
    // the bad-tick, non-finite and absurd kinds must be rejected; the trigger outliers
    // (q = 90 kPa, Mach 50, q = 0, V = 8000 m/s) need only not change the phase
    !(7..=10).contains(&kind)
}

#[test]
fn bounded_fuzz_single_outliers_never_wedge_or_advance_the_kernel() {
    let (mut clean, _) = (kernel(), ());
    let mut snaps = Vec::new();
    let every = PROFILE_TICKS / SNAPSHOTS;
    for t in 0..PROFILE_TICKS {
        if t % every == 0 && t > 0 {
            snaps.push((t, clean.clone()));
        }
        clean.step(&profile(t));
    }
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut steps, mut bad_inputs, mut sequences, mut wedged, mut ran_ahead) =
        (0u64, 0u64, 0u64, 0u64, 0u64);
    let mut failures: Vec<String> = Vec::new();
    for (t0, snap) in &snaps {
        for _ in 0..SEQS_PER_SNAPSHOT {
            sequences += 1;
            let (mut f, mut c) = (snap.clone(), snap.clone());
            let mut cool = 0u64;
            let mut ahead_streak = 0u64;
            let mut was_bad = false;
            let end = (t0 + WINDOW).min(PROFILE_TICKS);
            for t in *t0..end {
                let clean_n = profile(t);
                let cc = c.step(&clean_n);
                assert_command_sane(&cc);
                let inject = cool == 0 && t + 6 < end && rng.below(3) == 0;
                let mut n = clean_n;
                let must_reject = inject && corrupt(&mut rng, &mut n, t - 1);
                let fc = f.step(&n);
                steps += 2;
                assert_command_sane(&fc);
                assert_command_matches_kernel(&cc, &c);
                if fc.phase == Phase::Coast && f.phase() != Phase::Coast {
                    failures.push(format!("t{t}: coast command, kernel in {:?}", f.phase()));
                }
                if inject {
                    bad_inputs += 1;
                    cool = 3;
                    if must_reject && !fc.faults.contains(Faults::INPUT_REJECTED) {
                        failures.push(format!("t{t}: accepted {n:?}"));
                    }
                } else {
                    cool = cool.saturating_sub(1);
                    if was_bad && fc.faults.contains(Faults::INPUT_REJECTED) {
                        wedged += 1;
                        failures.push(format!(
                            "t{t}: clean input rejected after a bad one: {fc:?}"
                        ));
                    }
                }
                was_bad = inject;
                if ahead(&f, &c) {
                    ahead_streak += 1;
                    if ahead_streak == 3 {
                        ran_ahead += 1;
                        failures.push(format!("t{t}: ahead of twin after {n:?}"));
                    }
                } else {
                    ahead_streak = 0;
                }
            }
            if f.phase() != c.phase() {
                failures.push(format!(
                    "from t{t0}: ended in {:?}, twin {:?}",
                    f.phase(),
                    c.phase()
                ));
            }
        }
    }
    println!(
        "fuzz: {sequences} sequences, {steps} kernel steps, {bad_inputs} bad inputs; \
         {wedged} wedged, {ran_ahead} ran ahead, {} failures",
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} failures, first: {:?}",
        failures.len(),
        &failures[..failures.len().min(8)]
    );
}
