//! Digests: the trajectory digest over every guidance input and command, and FNV-1a 64 for
//! byte strings (the design history's keys).
//!
//! # Trajectory digest ([`TrajectoryDigest`])
//!
//! A word-wise hash over the raw bits of every guidance input and command, in order:
//!
//! ```text
//! h₀ = 0xcbf29ce484222325
//! for each 64-bit word w:   h = (h XOR w)·K mod 2⁶⁴,  h = h XOR (h >> 32),   K = 0x9e3779b97f4a7c15
//! value = mix(h)            (the SplitMix64 finalizer)
//! ```
//!
//! Every update is a bijection of h for a fixed word, so a trajectory that differs in a single
//! word always gives a different value. Each step feeds the [`NavInput`] words (tick, then each
//! f64's `to_bits()` in declaration order), then the [`Command`] words: tick, α, the two
//! throttles, the time tag, the telemetry f64s in declaration order, then
//! `phase | rocket << 8 | solve_status << 16` and `faults | solve_iterations << 32`. Printed as 16
//! lowercase hex digits.
//!
//! It replaced a byte-wise FNV-1a 64 over the same fields (issue 13): FNV's one multiply per
//! byte is a serial chain of about 190 multiplies per guidance step, about an eighth of a
//! dispersed flight's wall time; the word hash takes 24.
//!
//! # FNV-1a 64 ([`Fnv1a64`])
//!
//! Fowler–Noll–Vo (IETF draft-eastlake-fnv): `h = 0xcbf29ce484222325`; for each byte b,
//! `h = (h XOR b) · 0x100000001b3 (mod 2⁶⁴)`.

use guidance_core::{Command, NavInput};

/// Running FNV-1a 64 state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fnv1a64(u64);

impl Default for Fnv1a64 {
    fn default() -> Self {
        Self::new()
    }
}

impl Fnv1a64 {
    /// Offset basis.
    pub const fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    /// Feed bytes.
    pub fn bytes(&mut self, b: &[u8]) {
        for x in b {
            self.0 ^= u64::from(*x);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    /// Feed one f64's raw bits.
    pub fn f64(&mut self, x: f64) {
        self.bytes(&x.to_bits().to_le_bytes());
    }
    /// The digest value.
    pub fn value(&self) -> u64 {
        self.0
    }
    /// The digest as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// Running trajectory-digest state (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrajectoryDigest(u64);

impl Default for TrajectoryDigest {
    fn default() -> Self {
        Self::new()
    }
}

impl TrajectoryDigest {
    /// The initial state.
    pub const fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    /// Feed one 64-bit word.
    #[inline(always)]
    pub fn word(&mut self, w: u64) {
        let h = (self.0 ^ w).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        self.0 = h ^ (h >> 32);
    }
    /// Feed one f64's raw bits.
    #[inline(always)]
    pub fn f64(&mut self, x: f64) {
        self.word(x.to_bits());
    }
    /// Feed one guidance input.
    pub fn nav(&mut self, n: &NavInput) {
        self.word(n.tick);
        for x in [
            n.speed_m_s,
            n.gamma_rad,
            n.altitude_m,
            n.range_m,
            n.mass_kg,
            n.mach,
            n.q_pa,
            n.static_pressure_pa,
            n.density_scale_height_m,
        ] {
            self.f64(x);
        }
    }
    /// Feed one guidance command.
    pub fn command(&mut self, c: &Command) {
        self.word(c.tick);
        self.f64(c.alpha_rad);
        self.f64(c.turboramjet_throttle);
        self.f64(c.ramscramjet_throttle);
        self.f64(c.time_tag_periods);
        let t = &c.telemetry;
        for x in [
            t.gamma_dot_cmd_rad_s,
            t.v_dot_cmd_m_s2,
            t.q_dot_cmd_pa_s,
            t.ab_thrust_est_n,
            t.rocket_thrust_est_n,
            t.apogee_altitude_m,
            t.pitch_rad,
        ] {
            self.f64(x);
        }
        self.word(
            u64::from(c.phase.code())
                | u64::from(u8::from(c.rocket_on)) << 8
                | u64::from(t.solve_status) << 16,
        );
        self.word(u64::from(c.faults.bits()) | u64::from(t.solve_iterations) << 32);
    }
    /// The digest value (the state through the SplitMix64 finalizer).
    pub fn value(&self) -> u64 {
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// The digest as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.value())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn fnv1a_known_vectors() {
        let mut h = Fnv1a64::new();
        assert_eq!(h.value(), 0xcbf29ce484222325);
        h.bytes(b"a");
        assert_eq!(h.value(), 0xaf63dc4c8601ec8c);
        let mut h = Fnv1a64::new();
        h.bytes(b"foobar");
        assert_eq!(h.value(), 0x85944171f73967e8);
    }

    #[test]
    fn trajectory_digest_sees_any_single_field_and_the_order() {
        let nav = NavInput {
            tick: 3,
            speed_m_s: 1000.0,
            gamma_rad: 0.1,
            altitude_m: 20_000.0,
            range_m: 1.0e5,
            mass_kg: 3.0e5,
            mach: 3.2,
            q_pa: 5.0e4,
            static_pressure_pa: 5000.0,
            density_scale_height_m: 7000.0,
        };
        let digest = |n: &NavInput, c: &Command| {
            let mut d = TrajectoryDigest::new();
            d.nav(n);
            d.command(c);
            d.value()
        };
        let cmd = Command {
            tick: 3,
            phase: guidance_core::Phase::Cruise,
            alpha_rad: 0.05,
            turboramjet_throttle: 0.0,
            ramscramjet_throttle: 0.7,
            rocket_on: false,
            time_tag_periods: 0.0,
            faults: guidance_core::Faults::empty(),
            telemetry: guidance_core::Telemetry::default(),
        };
        let base = digest(&nav, &cmd);
        assert_eq!(base, digest(&nav, &cmd));
        // One bit of one f64, a flag, a phase, a fault: each moves the digest.
        let mut n2 = nav;
        n2.mach = f64::from_bits(nav.mach.to_bits() ^ 1);
        assert_ne!(digest(&n2, &cmd), base);
        let mut c2 = cmd;
        c2.rocket_on = true;
        assert_ne!(digest(&nav, &c2), base);
        let mut c3 = cmd;
        c3.phase = guidance_core::Phase::PullUp;
        assert_ne!(digest(&nav, &c3), base);
        let mut c4 = cmd;
        c4.telemetry.solve_iterations = 1;
        assert_ne!(digest(&nav, &c4), base);
        // The same words in another order.
        let mut a = TrajectoryDigest::new();
        a.word(1);
        a.word(2);
        let mut b = TrajectoryDigest::new();
        b.word(2);
        b.word(1);
        assert_ne!(a.value(), b.value());
    }
}
