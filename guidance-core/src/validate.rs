//! Stage 1 of the step: is a [`NavInput`] fit to fly on? Domain, plausibility, air-data
//! consistency and tick checks, each flagged by name in [`Faults`] (table in [`crate::io`]).
//!
//! An input is rejected (the previous command held, [`Faults::INPUT_REJECTED`] raised) when any
//! check below fails:
//!
//! 1. **domain** — every field finite ([`Faults::NONFINITE_INPUT`]), mass > 0
//!    ([`Faults::INVALID_MASS`]), q ≥ 0, M ≥ 0, p ≥ 0, H > 0 ([`Faults::INVALID_AIR_DATA`]),
//!    V ≥ [`MIN_SPEED_M_S`] ([`Faults::LOW_SPEED`]);
//! 2. **plausibility bands** ([`BANDS`]) — one `IMPLAUSIBLE_*` flag per field, e.g. an altitude of
//!    1e300 m or −3e6 m raises [`Faults::IMPLAUSIBLE_ALTITUDE`]. The bands are the envelope of any
//!    ascent vehicle this kernel can fly, orders of magnitude wider than the reference flight
//!    (V ≤ 8 km/s, h ≤ 1000 km, m ≈ 10⁵ kg, M ≤ 30, q ≤ 10⁵ Pa);
//! 3. **air-data consistency** ([`Faults::INCONSISTENT_AIR_DATA`]) — the identities every air-data
//!    computer (and the host's US76 plant) satisfies for a perfect gas with γ = 1.4:
//!
//!    ```text
//!    q = ½ρV² = (γ/2)·p·M²        within Q_REL_TOL relative, Q_ABS_TOL_PA absolute
//!    a = V/M ∈ [A_MIN, A_MAX]     the speed of sound of any standard atmosphere, −5…1000 km
//!    ```
//!
//!    so one sample with a single wrong air-data value (q = 90 kPa or q = 0 at take-off, Mach 50
//!    or V = 8000 m/s at Mach 0.5) cannot reach the phase laws and the transition triggers;
//! 4. **tick** ([`TickGate`]) — the tick must be after the last accepted tick and at most
//!    [`MAX_TICK_JUMP`] ahead of it (the first accepted tick at most [`MAX_TICK_JUMP`]):
//!    [`Faults::TICK_NOT_MONOTONIC`] or [`Faults::TICK_JUMP`] otherwise. A rejected tick does not
//!    move the reference, so `tick = u64::MAX` is refused and the next good tick taken. To survive
//!    a genuine discontinuity (a link outage longer than the jump bound, a restarted tick
//!    counter), [`TICK_RESYNC_SAMPLES`] consecutive inputs whose only fault is the tick and whose
//!    ticks follow one another (each after the previous, within the jump bound) re-anchor the
//!    reference: the last of them is accepted. A lone bad tick never re-anchors, and an input
//!    rejected by checks 1–3 (whatever its tick) breaks the run ([`TickGate::break_run`]): the
//!    count starts again after it.
//!
//! Checks 1–3 are pure functions of the input; check 4 reads the [`TickGate`] state, which only
//! accepted inputs and the re-anchoring run (counted on tick-only rejections, broken by any
//! other rejection) change.

use crate::io::{Faults, NavInput, MIN_SPEED_M_S};

/// Largest forward tick jump accepted from the last accepted tick, in ticks.
pub const MAX_TICK_JUMP: u64 = 1000;
/// Consecutive tick-only-rejected inputs with successive ticks that re-anchor the tick reference.
pub const TICK_RESYNC_SAMPLES: u8 = 3;
/// Ratio of specific heats of the air-data identities [-].
pub const GAMMA_AIR: f64 = 1.4;
/// Relative tolerance of `q = (γ/2)·p·M²` [-].
pub const Q_REL_TOL: f64 = 0.05;
/// Absolute tolerance of `q = (γ/2)·p·M²`, Pa (the near-vacuum floor).
pub const Q_ABS_TOL_PA: f64 = 10.0;
/// Lowest speed of sound accepted for V/M, m/s (US76 minimum is 274 m/s at 86 km).
pub const A_MIN_M_S: f64 = 150.0;
/// Highest speed of sound accepted for V/M, m/s (US76 at 1000 km, light gases, ≈ 1.7 km/s).
pub const A_MAX_M_S: f64 = 3000.0;

/// A closed band `[lo, hi]` of one input field (SI units of that field).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// Lowest plausible value.
    pub lo: f64,
    /// Highest plausible value.
    pub hi: f64,
}

impl Band {
    /// True if `x` is in the band (false for NaN).
    pub fn contains(&self, x: f64) -> bool {
        x >= self.lo && x <= self.hi
    }
}

/// The plausibility band of every [`NavInput`] field (module docs, check 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bands {
    /// Speed, m/s (below [`MIN_SPEED_M_S`] is [`Faults::LOW_SPEED`] instead).
    pub speed_m_s: Band,
    /// Flight-path angle, rad.
    pub gamma_rad: Band,
    /// Geometric altitude, m.
    pub altitude_m: Band,
    /// Ground range, m.
    pub range_m: Band,
    /// Mass, kg.
    pub mass_kg: Band,
    /// Mach number [-].
    pub mach: Band,
    /// Dynamic pressure, Pa.
    pub q_pa: Band,
    /// Static pressure, Pa.
    pub static_pressure_pa: Band,
    /// Density scale height, m.
    pub density_scale_height_m: Band,
}

/// The bands the kernel applies.
pub const BANDS: Bands = Bands {
    speed_m_s: Band {
        lo: MIN_SPEED_M_S,
        hi: 20_000.0,
    },
    gamma_rad: Band {
        lo: -core::f64::consts::PI,
        hi: core::f64::consts::PI,
    },
    altitude_m: Band {
        lo: -20_000.0,
        hi: 5.0e6,
    },
    range_m: Band {
        lo: -1.0e8,
        hi: 1.0e8,
    },
    mass_kg: Band { lo: 1.0, hi: 1.0e8 },
    mach: Band { lo: 0.0, hi: 100.0 },
    q_pa: Band { lo: 0.0, hi: 2.0e6 },
    static_pressure_pa: Band { lo: 0.0, hi: 2.5e5 },
    density_scale_height_m: Band {
        lo: 100.0,
        hi: 1.0e7,
    },
};

/// Checks 1–3 (module docs): the reasons to reject `nav` whatever its tick (empty if none).
///
/// An input with every field inside its band ([`BANDS`]: finite bounds, so the field is finite;
/// each lower bound at or above its domain limit of check 1) passes checks 1 and 2, and only
/// check 3 is left: that case is tested first, the same flags as [`all_sample_checks`].
// Inlined into the kernel step on the host (flash bound on the bare-metal target).
#[cfg_attr(not(target_os = "none"), inline(always))]
pub fn sample_faults(nav: &NavInput) -> Faults {
    let b = BANDS;
    if b.speed_m_s.contains(nav.speed_m_s)
        && b.gamma_rad.contains(nav.gamma_rad)
        && b.altitude_m.contains(nav.altitude_m)
        && b.range_m.contains(nav.range_m)
        && b.mass_kg.contains(nav.mass_kg)
        && b.mach.contains(nav.mach)
        && b.q_pa.contains(nav.q_pa)
        && b.static_pressure_pa.contains(nav.static_pressure_pa)
        && b.density_scale_height_m
            .contains(nav.density_scale_height_m)
    {
        return if air_data_consistent(nav) {
            Faults::empty()
        } else {
            Faults::INCONSISTENT_AIR_DATA
        };
    }
    all_sample_checks(nav)
}

/// Checks 1–3 one by one ([`sample_faults`] without its in-band shortcut).
fn all_sample_checks(nav: &NavInput) -> Faults {
    let fields = nav.fields();
    let mut bad = Faults::empty();
    if fields.iter().any(|x| !x.is_finite()) {
        bad |= Faults::NONFINITE_INPUT;
    }
    if !(nav.mass_kg > 0.0) {
        bad |= Faults::INVALID_MASS;
    }
    if !(nav.q_pa >= 0.0
        && nav.mach >= 0.0
        && nav.static_pressure_pa >= 0.0
        && nav.density_scale_height_m > 0.0)
    {
        bad |= Faults::INVALID_AIR_DATA;
    }
    if !(nav.speed_m_s >= MIN_SPEED_M_S) {
        bad |= Faults::LOW_SPEED;
    }
    let b = BANDS;
    let checks = [
        (nav.speed_m_s, b.speed_m_s, Faults::IMPLAUSIBLE_SPEED),
        (nav.gamma_rad, b.gamma_rad, Faults::IMPLAUSIBLE_GAMMA),
        (nav.altitude_m, b.altitude_m, Faults::IMPLAUSIBLE_ALTITUDE),
        (nav.range_m, b.range_m, Faults::IMPLAUSIBLE_RANGE),
        (nav.mass_kg, b.mass_kg, Faults::IMPLAUSIBLE_MASS),
        (nav.mach, b.mach, Faults::IMPLAUSIBLE_MACH),
        (nav.q_pa, b.q_pa, Faults::IMPLAUSIBLE_Q),
        (
            nav.static_pressure_pa,
            b.static_pressure_pa,
            Faults::IMPLAUSIBLE_PRESSURE,
        ),
        (
            nav.density_scale_height_m,
            b.density_scale_height_m,
            Faults::IMPLAUSIBLE_SCALE_HEIGHT,
        ),
    ];
    for (x, band, flag) in checks {
        // NaN and ±∞ are already NONFINITE_INPUT; the band flags name finite absurd values.
        if x.is_finite() && !band.contains(x) {
            bad |= flag;
        }
    }
    if bad.is_empty() && !air_data_consistent(nav) {
        bad |= Faults::INCONSISTENT_AIR_DATA;
    }
    bad
}

/// Check 3 on an input that passed checks 1–2 (finite, in band): `q ≈ (γ/2)·p·M²` and
/// `A_MIN·M ≤ V ≤ A_MAX·M`.
fn air_data_consistent(nav: &NavInput) -> bool {
    let q_from_p = 0.5 * GAMMA_AIR * nav.static_pressure_pa * nav.mach * nav.mach;
    let scale = if nav.q_pa > q_from_p {
        nav.q_pa
    } else {
        q_from_p
    };
    let q_ok = !((nav.q_pa - q_from_p).abs() > Q_REL_TOL * scale + Q_ABS_TOL_PA);
    let a_ok = nav.speed_m_s >= A_MIN_M_S * nav.mach && nav.speed_m_s <= A_MAX_M_S * nav.mach;
    q_ok && a_ok
}

/// The tick reference (module docs, check 4): the last accepted tick and the current run of
/// consecutive tick-only rejections.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TickGate {
    /// Tick of the last accepted input (`None` before the first).
    last: Option<u64>,
    /// Last tick of the current re-anchoring run and its length.
    run: Option<(u64, u8)>,
}

impl TickGate {
    /// Tick of the last accepted input (`None` before the first).
    pub fn last(&self) -> Option<u64> {
        self.last
    }

    /// The tick fault of `tick` against the reference (empty if it may be accepted).
    pub fn check(&self, tick: u64) -> Faults {
        match self.last {
            Some(t) if tick <= t => Faults::TICK_NOT_MONOTONIC,
            Some(t) if tick - t > MAX_TICK_JUMP => Faults::TICK_JUMP,
            None if tick > MAX_TICK_JUMP => Faults::TICK_JUMP,
            _ => Faults::empty(),
        }
    }

    /// Record an input whose only fault is its tick; true if it completes a re-anchoring run
    /// of [`TICK_RESYNC_SAMPLES`] (then it is to be accepted, [`TickGate::accept`]).
    pub fn tick_rejected(&mut self, tick: u64) -> bool {
        let n = match self.run {
            Some((t, n)) if tick > t && tick - t <= MAX_TICK_JUMP => n.saturating_add(1),
            _ => 1,
        };
        self.run = Some((tick, n));
        n >= TICK_RESYNC_SAMPLES
    }

    /// End any re-anchoring run without moving the reference: an input rejected for a fault of
    /// its sample (checks 1–3), whatever its tick, is not a tick-only rejection, so the run of
    /// consecutive tick-only rejections starts again after it.
    pub fn break_run(&mut self) {
        self.run = None;
    }

    /// Make `tick` the reference (an accepted input) and end any re-anchoring run.
    pub fn accept(&mut self, tick: u64) {
        self.last = Some(tick);
        self.run = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn in_band_shortcut_gives_the_flags_of_every_check() {
        // Band ends, just outside them, the domain limits of check 1, non-finite values, and a
        // consistent reference sample; each field varied alone and in pairs.
        let base = nav(2.0, 0.5 * GAMMA_AIR * 3.0e4 * 4.0);
        let f0 = base.fields();
        let b = BANDS;
        let bands = [
            b.speed_m_s,
            b.gamma_rad,
            b.altitude_m,
            b.range_m,
            b.mass_kg,
            b.mach,
            b.q_pa,
            b.static_pressure_pa,
            b.density_scale_height_m,
        ];
        let values = |band: Band| {
            let (lo, hi) = (band.lo, band.hi);
            [
                lo,
                hi,
                lo - lo.abs().max(1.0) * 1e-9,
                hi + hi.abs() * 1e-9,
                0.0,
                -0.0,
                1.0,
                MIN_SPEED_M_S,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                0.5 * (lo + hi),
            ]
        };
        let mut checked = 0;
        for (i, &bi) in bands.iter().enumerate() {
            for x in values(bi) {
                for (j, &bj) in bands.iter().enumerate() {
                    for y in values(bj) {
                        let mut f = f0;
                        f[i] = x;
                        f[j] = y;
                        let n = NavInput::from_fields(1, f);
                        assert_eq!(sample_faults(&n), all_sample_checks(&n), "{f:?}");
                        checked += 1;
                    }
                }
            }
        }
        assert_eq!(sample_faults(&base), Faults::empty());
        assert!(checked > 10_000);
    }

    fn nav(mach: f64, q: f64) -> NavInput {
        NavInput {
            tick: 1,
            speed_m_s: mach * 295.07,
            gamma_rad: 0.02,
            altitude_m: 1000.0,
            range_m: 0.0,
            mass_kg: 4e5,
            mach,
            q_pa: q,
            static_pressure_pa: q / (0.7 * mach * mach),
            density_scale_height_m: 7000.0,
        }
    }

    #[test]
    fn consistent_input_passes_and_each_outlier_is_named() {
        assert_eq!(sample_faults(&nav(0.5, 20_000.0)), Faults::empty());
        let mut n = nav(0.5, 20_000.0);
        n.q_pa = 90_000.0;
        assert_eq!(sample_faults(&n), Faults::INCONSISTENT_AIR_DATA);
        let mut n = nav(0.5, 20_000.0);
        n.mach = 50.0;
        assert_eq!(sample_faults(&n), Faults::INCONSISTENT_AIR_DATA);
        let mut n = nav(0.5, 20_000.0);
        n.altitude_m = -3e6;
        assert_eq!(sample_faults(&n), Faults::IMPLAUSIBLE_ALTITUDE);
        n.mass_kg = 1e-300;
        assert_eq!(
            sample_faults(&n),
            Faults::IMPLAUSIBLE_ALTITUDE | Faults::IMPLAUSIBLE_MASS
        );
    }

    #[test]
    fn tick_gate_rejects_without_moving_and_resyncs_on_a_run() {
        let mut g = TickGate::default();
        assert_eq!(g.check(u64::MAX), Faults::TICK_JUMP);
        assert_eq!(g.check(0), Faults::empty());
        g.accept(10);
        assert_eq!(g.check(10), Faults::TICK_NOT_MONOTONIC);
        assert_eq!(g.check(10 + MAX_TICK_JUMP), Faults::empty());
        assert_eq!(g.check(11 + MAX_TICK_JUMP), Faults::TICK_JUMP);
        assert!(!g.tick_rejected(u64::MAX));
        assert!(!g.tick_rejected(50_000));
        assert!(!g.tick_rejected(50_001));
        assert!(g.tick_rejected(50_002));
        g.accept(50_002);
        assert_eq!(g.last(), Some(50_002));
        assert_eq!(g.check(50_003), Faults::empty());
        // A broken run starts again: two, broken, two more do not re-anchor; a third does.
        assert!(!g.tick_rejected(90_000));
        assert!(!g.tick_rejected(90_001));
        g.break_run();
        assert!(!g.tick_rejected(90_002));
        assert!(!g.tick_rejected(90_003));
        assert_eq!(g.last(), Some(50_002));
        assert!(g.tick_rejected(90_004));
    }
}
