//! The kernel's plain-data interface: one [`NavInput`] in, one [`Command`] (with its
//! [`Telemetry`] and [`Faults`]) out, per guidance step.
//!
//! All quantities are SI with the unit in the field name. These types carry no behaviour beyond
//! the fault-flag set; the step that maps one to the other is [`Guidance::step`](crate::Guidance::step),
//! and their wire encoding is [`crate::link`].
//!
//! # Fault flags
//!
//! [`Faults`] is a `u32` bit set (`#[repr(transparent)]`, so its wire and digest form is the plain
//! `u32` of [`Faults::bits`]):
//!
//! | bit | flag | meaning |
//! |---:|---|---|
//! | 0 | [`Faults::NONFINITE_INPUT`] | an input field was NaN or infinite |
//! | 1 | [`Faults::INVALID_MASS`] | mass not positive |
//! | 2 | [`Faults::INVALID_AIR_DATA`] | q < 0, M < 0, p < 0 or H ≤ 0 |
//! | 3 | [`Faults::TICK_NOT_MONOTONIC`] | the tick did not increase |
//! | 4 | [`Faults::TABLE_OUT_OF_RANGE`] | Mach outside the aerodynamic table (clamped) |
//! | 5 | [`Faults::SOLVE_FALLBACK`] | a solve did not converge: fallback command |
//! | 6 | [`Faults::ALPHA_LIMITED`] | α hit a limit: the commanded rate is not reachable |
//! | 7 | [`Faults::INPUT_REJECTED`] | the input was rejected and the previous command held |
//! | 8 | [`Faults::LOW_SPEED`] | speed below [`MIN_SPEED_M_S`] (the equations divide by V) |
//! | 9 | [`Faults::IMPLAUSIBLE_SPEED`] | speed above its band ([`crate::validate::BANDS`]) |
//! | 10 | [`Faults::IMPLAUSIBLE_GAMMA`] | flight-path angle outside its band |
//! | 11 | [`Faults::IMPLAUSIBLE_ALTITUDE`] | altitude outside its band |
//! | 12 | [`Faults::IMPLAUSIBLE_RANGE`] | ground range outside its band |
//! | 13 | [`Faults::IMPLAUSIBLE_MASS`] | mass outside its band |
//! | 14 | [`Faults::IMPLAUSIBLE_MACH`] | Mach number outside its band |
//! | 15 | [`Faults::IMPLAUSIBLE_Q`] | dynamic pressure outside its band |
//! | 16 | [`Faults::IMPLAUSIBLE_PRESSURE`] | static pressure outside its band |
//! | 17 | [`Faults::IMPLAUSIBLE_SCALE_HEIGHT`] | density scale height outside its band |
//! | 18 | [`Faults::INCONSISTENT_AIR_DATA`] | q ≠ (γ/2)·p·M² or V/M not a speed of sound ([`crate::validate`]) |
//! | 19 | [`Faults::TICK_JUMP`] | the tick jumped more than [`crate::validate::MAX_TICK_JUMP`] ahead |
//!
//! Bits 0–3, 8–19 reject the input ([`crate::validate`] gives every check and its band); a
//! rejected input never changes the kernel's state, apart from the tick re-anchoring run of
//! [`crate::validate::TickGate`].

use crate::law::SolveStatus;
use crate::phase::Phase;
use core::fmt;
use core::ops::{BitOr, BitOrAssign};

/// Lowest speed the laws accept, m/s.
pub const MIN_SPEED_M_S: f64 = 1.0;

/// Navigation and air-data input of one guidance step (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavInput {
    /// Guidance tick (integer time: tick × guidance period), strictly increasing, at most
    /// [`crate::validate::MAX_TICK_JUMP`] ahead of the last accepted tick.
    pub tick: u64,
    /// Speed relative to the atmosphere, m/s.
    pub speed_m_s: f64,
    /// Flight-path angle, rad.
    pub gamma_rad: f64,
    /// Geometric altitude, m.
    pub altitude_m: f64,
    /// Ground range from the start, m.
    pub range_m: f64,
    /// Vehicle mass, kg.
    pub mass_kg: f64,
    /// Flight Mach number [-].
    pub mach: f64,
    /// Dynamic pressure, Pa.
    pub q_pa: f64,
    /// Static (ambient) pressure, Pa.
    pub static_pressure_pa: f64,
    /// Local density scale height from the air-data computer's atmosphere model, m.
    pub density_scale_height_m: f64,
}

impl NavInput {
    /// The nine `f64` fields in declaration order (speed m/s, γ rad, h m, range m, mass kg,
    /// Mach [-], q Pa, p Pa, H m), for checks and errors applied field by field.
    pub fn fields(&self) -> [f64; 9] {
        [
            self.speed_m_s,
            self.gamma_rad,
            self.altitude_m,
            self.range_m,
            self.mass_kg,
            self.mach,
            self.q_pa,
            self.static_pressure_pa,
            self.density_scale_height_m,
        ]
    }

    /// The input at `tick` with the nine fields `f` in the order of [`NavInput::fields`].
    pub fn from_fields(tick: u64, f: [f64; 9]) -> Self {
        let [speed_m_s, gamma_rad, altitude_m, range_m, mass_kg, mach, q_pa, static_pressure_pa, density_scale_height_m] =
            f;
        NavInput {
            tick,
            speed_m_s,
            gamma_rad,
            altitude_m,
            range_m,
            mass_kg,
            mach,
            q_pa,
            static_pressure_pa,
            density_scale_height_m,
        }
    }
}

/// Values worth logging from one step (SI units; 0 where not applicable).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Telemetry {
    /// Commanded γ̇, rad/s.
    pub gamma_dot_cmd_rad_s: f64,
    /// V̇ of the phase law, m/s². The 2×2 (α, φ) solve of the initial ascent reports its
    /// commanded `V̇_c = (V/2)·(q̇_c/q + V·sinγ/H)`, even on a tick where it saturates φ; the
    /// cruise's handover 2×2 solve reports its commanded a_h likewise. The 1-D α solves at fixed
    /// φ report the model's V̇ at the returned α: the cruise (at φ = 1 for the turboramjet and the
    /// saturated ram/scramjet, at the effective-Isp throttle otherwise) and the pull-up. 0 in the
    /// orbit insertion and coast, and when the value is not finite.
    pub v_dot_cmd_m_s2: f64,
    /// Commanded q̇, Pa/s.
    pub q_dot_cmd_pa_s: f64,
    /// Onboard air-breathing thrust estimate at the commanded throttle, N.
    pub ab_thrust_est_n: f64,
    /// Onboard rocket thrust estimate, N.
    pub rocket_thrust_est_n: f64,
    /// Osculating apogee altitude, m (infinite orbits reported as 1e12 m).
    pub apogee_altitude_m: f64,
    /// Pitch angle θ = α + γ, rad.
    pub pitch_rad: f64,
    /// Newton iterations of this step's solve.
    pub solve_iterations: u32,
    /// Solve status code, [`SolveStatus::code`] of this step's solve: 1 converged, 2 φ saturated,
    /// 3 φ at minimum, 4 α limited, 5 fallback; 0 "no solve" (only in [`Telemetry::default`],
    /// e.g. the command held when the very first input is rejected). Kept as the raw `u8` because
    /// the wire format and the digest carry it; [`Telemetry::solve_status()`] gives it typed.
    pub solve_status: u8,
}

impl Telemetry {
    /// The typed solve status, [`SolveStatus::from_code`] of the `solve_status` field: `None`
    /// for 0 ("no solve") or any code that names no status (possible on a decoded CMD frame,
    /// which carries the byte unjudged).
    #[must_use]
    pub fn solve_status(&self) -> Option<SolveStatus> {
        SolveStatus::from_code(self.solve_status)
    }
}

/// Command of one guidance step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Tick of the input this command answers.
    pub tick: u64,
    /// Phase the command belongs to.
    pub phase: Phase,
    /// Angle of attack, rad (within the configured limits).
    pub alpha_rad: f64,
    /// Turboramjet throttle φ [0, 1].
    pub turboramjet_throttle: f64,
    /// Ram/scramjet throttle φ [0, 1].
    pub ramscramjet_throttle: f64,
    /// Rocket on (full thrust) or off.
    pub rocket_on: bool,
    /// Time tag of the command within its guidance period, in periods, [0, 1]: the command takes
    /// effect at `(tick + time_tag_periods)·Δt`; until then the previous command holds. 0 (every
    /// ordinary step, and every held command) means at once. An engine or phase event (Mach-3
    /// switch, THR ignition, points C and E) carries the position in the sampling period at which
    /// its trigger crossed its threshold ([`crate::phase`], "Time-tagged events"): the event then
    /// takes effect a fixed latency after the crossing (one period for the engine events, two
    /// for the phase events), wherever the crossing falls between two ticks, so the flight is
    /// continuous in the design parameters.
    pub time_tag_periods: f64,
    /// Fault flags ([`Faults`]; module docs).
    pub faults: Faults,
    /// Telemetry.
    pub telemetry: Telemetry,
}

/// Fault flags of one [`Command`]: a set of the named bits below (module docs), stored as a `u32`.
///
/// Any `u32` is a valid value: [`Faults::from_bits`] keeps bits that have no name (the link
/// carries them unjudged), and [`fmt::Display`] prints them as a hexadecimal remainder.
#[repr(transparent)]
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Faults(u32);

impl Faults {
    /// An input field was NaN or infinite.
    pub const NONFINITE_INPUT: Faults = Faults(1 << 0);
    /// Mass not positive.
    pub const INVALID_MASS: Faults = Faults(1 << 1);
    /// Air data out of its physical domain (q < 0, M < 0, p < 0, H ≤ 0).
    pub const INVALID_AIR_DATA: Faults = Faults(1 << 2);
    /// The tick did not increase.
    pub const TICK_NOT_MONOTONIC: Faults = Faults(1 << 3);
    /// The Mach number was outside the aerodynamic table (clamped).
    pub const TABLE_OUT_OF_RANGE: Faults = Faults(1 << 4);
    /// A solve did not converge: fallback command.
    pub const SOLVE_FALLBACK: Faults = Faults(1 << 5);
    /// α hit a limit: the commanded rate is not reachable.
    pub const ALPHA_LIMITED: Faults = Faults(1 << 6);
    /// The input was rejected and the previous command held.
    pub const INPUT_REJECTED: Faults = Faults(1 << 7);
    /// Speed below the kernel's minimum [`MIN_SPEED_M_S`] (the equations divide by V).
    pub const LOW_SPEED: Faults = Faults(1 << 8);
    /// Speed (finite) above its plausibility band, m/s ([`crate::validate::BANDS`]).
    pub const IMPLAUSIBLE_SPEED: Faults = Faults(1 << 9);
    /// Flight-path angle (finite) outside its plausibility band, rad.
    pub const IMPLAUSIBLE_GAMMA: Faults = Faults(1 << 10);
    /// Altitude (finite) outside its plausibility band, m.
    pub const IMPLAUSIBLE_ALTITUDE: Faults = Faults(1 << 11);
    /// Ground range (finite) outside its plausibility band, m.
    pub const IMPLAUSIBLE_RANGE: Faults = Faults(1 << 12);
    /// Mass (finite) outside its plausibility band, kg.
    pub const IMPLAUSIBLE_MASS: Faults = Faults(1 << 13);
    /// Mach number (finite) outside its plausibility band.
    pub const IMPLAUSIBLE_MACH: Faults = Faults(1 << 14);
    /// Dynamic pressure (finite) outside its plausibility band, Pa.
    pub const IMPLAUSIBLE_Q: Faults = Faults(1 << 15);
    /// Static pressure (finite) outside its plausibility band, Pa.
    pub const IMPLAUSIBLE_PRESSURE: Faults = Faults(1 << 16);
    /// Density scale height (finite) outside its plausibility band, m.
    pub const IMPLAUSIBLE_SCALE_HEIGHT: Faults = Faults(1 << 17);
    /// In-band air data that contradict each other: q ≠ (γ/2)·p·M², or V/M is not a speed of
    /// sound ([`crate::validate`]).
    pub const INCONSISTENT_AIR_DATA: Faults = Faults(1 << 18);
    /// The tick jumped more than [`crate::validate::MAX_TICK_JUMP`] ahead of the last accepted one.
    pub const TICK_JUMP: Faults = Faults(1 << 19);

    /// Every named flag with its name, in bit order.
    pub const NAMED: [(&'static str, Faults); 20] = [
        ("NONFINITE_INPUT", Faults::NONFINITE_INPUT),
        ("INVALID_MASS", Faults::INVALID_MASS),
        ("INVALID_AIR_DATA", Faults::INVALID_AIR_DATA),
        ("TICK_NOT_MONOTONIC", Faults::TICK_NOT_MONOTONIC),
        ("TABLE_OUT_OF_RANGE", Faults::TABLE_OUT_OF_RANGE),
        ("SOLVE_FALLBACK", Faults::SOLVE_FALLBACK),
        ("ALPHA_LIMITED", Faults::ALPHA_LIMITED),
        ("INPUT_REJECTED", Faults::INPUT_REJECTED),
        ("LOW_SPEED", Faults::LOW_SPEED),
        ("IMPLAUSIBLE_SPEED", Faults::IMPLAUSIBLE_SPEED),
        ("IMPLAUSIBLE_GAMMA", Faults::IMPLAUSIBLE_GAMMA),
        ("IMPLAUSIBLE_ALTITUDE", Faults::IMPLAUSIBLE_ALTITUDE),
        ("IMPLAUSIBLE_RANGE", Faults::IMPLAUSIBLE_RANGE),
        ("IMPLAUSIBLE_MASS", Faults::IMPLAUSIBLE_MASS),
        ("IMPLAUSIBLE_MACH", Faults::IMPLAUSIBLE_MACH),
        ("IMPLAUSIBLE_Q", Faults::IMPLAUSIBLE_Q),
        ("IMPLAUSIBLE_PRESSURE", Faults::IMPLAUSIBLE_PRESSURE),
        ("IMPLAUSIBLE_SCALE_HEIGHT", Faults::IMPLAUSIBLE_SCALE_HEIGHT),
        ("INCONSISTENT_AIR_DATA", Faults::INCONSISTENT_AIR_DATA),
        ("TICK_JUMP", Faults::TICK_JUMP),
    ];

    /// No fault.
    pub const fn empty() -> Self {
        Faults(0)
    }
    /// The raw bits (the wire and digest form).
    pub const fn bits(self) -> u32 {
        self.0
    }
    /// The set with exactly these bits, named or not (total: every `u32` is accepted).
    pub const fn from_bits(bits: u32) -> Self {
        Faults(bits)
    }
    /// True if every flag of `other` is set in `self` (true for an empty `other`).
    pub const fn contains(self, other: Faults) -> bool {
        self.0 & other.0 == other.0
    }
    /// Set every flag of `other`.
    pub fn insert(&mut self, other: Faults) {
        self.0 |= other.0;
    }
    /// True if no flag is set.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }
}

impl BitOr for Faults {
    type Output = Faults;
    fn bitor(self, rhs: Faults) -> Faults {
        Faults(self.0 | rhs.0)
    }
}

impl BitOrAssign for Faults {
    fn bitor_assign(&mut self, rhs: Faults) {
        self.0 |= rhs.0;
    }
}

/// The set flags' names joined by ` | ` in bit order, then any unnamed bits as `0x…`; `NONE` for
/// the empty set.
impl fmt::Display for Faults {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            return f.write_str("NONE");
        }
        let mut rest = self.0;
        let mut first = true;
        for (name, flag) in Faults::NAMED {
            if self.contains(flag) {
                if !first {
                    f.write_str(" | ")?;
                }
                f.write_str(name)?;
                first = false;
                rest &= !flag.0;
            }
        }
        if rest != 0 {
            if !first {
                f.write_str(" | ")?;
            }
            write!(f, "{rest:#x}")?;
        }
        Ok(())
    }
}

/// `Faults(NAME | NAME …)`, as [`fmt::Display`].
impl fmt::Debug for Faults {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Faults({self})")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flag_bits_are_the_wire_values() {
        let bits: [u32; 20] = Faults::NAMED.map(|(_, f)| f.bits());
        let expected: [u32; 20] = core::array::from_fn(|i| 1 << i);
        assert_eq!(bits, expected);
        assert_eq!(Faults::default(), Faults::empty());
        assert_eq!(core::mem::size_of::<Faults>(), 4);
    }

    #[test]
    fn set_operations() {
        let mut f = Faults::empty();
        assert!(f.is_empty());
        assert!(f.contains(Faults::empty()));
        f.insert(Faults::ALPHA_LIMITED);
        f |= Faults::TABLE_OUT_OF_RANGE;
        assert!(f.contains(Faults::ALPHA_LIMITED | Faults::TABLE_OUT_OF_RANGE));
        assert!(!f.contains(Faults::ALPHA_LIMITED | Faults::LOW_SPEED));
        assert_eq!(f.bits(), 0x50);
        assert_eq!(Faults::from_bits(u32::MAX).bits(), u32::MAX);
    }

    #[test]
    fn display_and_debug_list_names() {
        let f = Faults::INPUT_REJECTED | Faults::NONFINITE_INPUT;
        assert_eq!(f.to_string(), "NONFINITE_INPUT | INPUT_REJECTED");
        assert_eq!(format!("{f:?}"), "Faults(NONFINITE_INPUT | INPUT_REJECTED)");
        assert_eq!(Faults::empty().to_string(), "NONE");
        assert_eq!(
            Faults::from_bits(0x100_0001).to_string(),
            "NONFINITE_INPUT | 0x1000000"
        );
        assert_eq!(Faults::from_bits(0x10_0000).to_string(), "0x100000");
    }
}
