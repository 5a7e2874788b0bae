//! Trajectory digest: FNV-1a 64 over the raw bits of every guidance input and command, in order.
//!
//! FNV-1a (Fowler–Noll–Vo, IETF draft-eastlake-fnv): `h = 0xcbf29ce484222325`; for each byte b,
//! `h = (h XOR b) · 0x100000001b3 (mod 2⁶⁴)`. Each step feeds the [`NavInput`] fields (tick as
//! u64 LE, then each f64's `to_bits()` LE, in declaration order) followed by the [`Command`]
//! fields (tick, phase code, α, throttles, rocket byte, faults u32 LE, telemetry f64s, solve
//! iterations u32, solve status u8). Printed as 16 lowercase hex digits.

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
    /// Feed one guidance input.
    pub fn nav(&mut self, n: &NavInput) {
        self.bytes(&n.tick.to_le_bytes());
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
        self.bytes(&c.tick.to_le_bytes());
        self.bytes(&[c.phase.code()]);
        self.f64(c.alpha_rad);
        self.f64(c.turboramjet_throttle);
        self.f64(c.ramscramjet_throttle);
        self.bytes(&[u8::from(c.rocket_on)]);
        self.f64(c.time_tag_periods);
        self.bytes(&c.faults.bits().to_le_bytes());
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
        self.bytes(&t.solve_iterations.to_le_bytes());
        self.bytes(&[t.solve_status]);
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
}
