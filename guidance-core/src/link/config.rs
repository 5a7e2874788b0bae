//! The configuration blob: a kernel configuration ([`GuidanceConfig`]) and its onboard tables
//! ([`OnboardTables`]) as one fixed-length, CRC-protected byte block, sent once by a plant to a
//! node that has no mission file of its own (the processor-in-the-loop firmware,
//! `targets/mps2-an386`), before the session's HELLO.
//!
//! Layout ([`CONFIG_BLOB_LEN`] = 1,891 bytes, little-endian, every `f64` as its bit pattern so the
//! node's kernel is configured bit for bit like the host's):
//!
//! | offset | size | field |
//! |---:|---:|---|
//! | 0 | 4 | magic [`CONFIG_MAGIC`] = `b"SGCF"` |
//! | 4 | 344 | the 43 `f64` of [`GuidanceConfig`] in declaration order (design, vehicle, law, planet) |
//! | 348 | 1 + 768 | aero table: row count `u8`, then 16 rows of (Mach, 5 columns), unused rows 0 |
//! | 1117 | 1 + 384 | turboramjet table: row count, 16 rows of (Mach, 2 columns) |
//! | 1502 | 1 + 384 | ram/scramjet table: same |
//! | 1887 | 4 | CRC-32 of bytes 0..1887 ([`crc32`]) |
//!
//! Decoding is bounded and panic-free; a bad magic, CRC, table or cruise-law code (the one
//! `f64` that is an enum: [`CruiseThrottle::code`], 0 or 1) is a typed [`LinkError`].

use super::{crc32, LinkError};
use crate::config::{
    CruiseThrottle, DesignParameters, GuidanceConfig, LawParameters, Planet, VehicleModel,
};
use crate::model::{AeroTable, EngineTable, OnboardTables, TABLE_CAPACITY};
use crate::table::Table1;

/// First four bytes of a configuration blob.
pub const CONFIG_MAGIC: [u8; 4] = *b"SGCF";
/// Number of `f64` fields of [`GuidanceConfig`], count.
const CONFIG_F64S: usize = 43;
/// Length of a configuration blob, bytes.
pub const CONFIG_BLOB_LEN: usize =
    4 + CONFIG_F64S * 8 + (1 + TABLE_CAPACITY * 6 * 8) + 2 * (1 + TABLE_CAPACITY * 3 * 8) + 4;

const _: () = assert!(CONFIG_BLOB_LEN == 1891);

fn config_fields(c: &GuidanceConfig) -> [f64; CONFIG_F64S] {
    let (d, v, l, p) = (&c.design, &c.vehicle, &c.law, &c.planet);
    [
        d.q_cruise_pa,
        d.ascent_gamma_rate_rad_s,
        d.pullup_gamma_rate_rad_s,
        d.mach_pull,
        d.thr,
        d.rocket_expansion_ratio,
        d.rocket_throat_area_m2,
        d.turboramjet_inlet_area_m2,
        d.ramscramjet_inlet_area_m2,
        v.reference_area_m2,
        v.rocket_vacuum_thrust_n,
        v.rocket_exit_area_m2,
        v.turboramjet_ct_factor,
        v.ramscramjet_ct_factor,
        v.coast_cd0_increment,
        l.tau_q_s,
        l.q_dot_max_pa_s,
        l.tau_gamma_s,
        l.gamma_q_max_rad,
        l.mach_switch,
        l.q_ab_min_pa,
        l.mach_ab_max,
        l.alpha_min_rad,
        l.alpha_max_rad,
        l.phi_min,
        l.cruise_throttle.code(),
        l.target_orbit_altitude_m,
        l.coast_exit_altitude_m,
        l.guidance_period_s,
        l.tau_gamma_track_s,
        l.tau_gamma_dot_bias_s,
        l.pu_gain_late,
        l.pu_gain_early,
        l.pu_lh2_fraction_at_pull,
        l.pu_lh2_fraction_per_mach,
        l.pu_mach_shift_max,
        l.tau_v_dot_bias_s,
        l.pitch_hold_min_rad,
        l.cruise_accel_mach_exponent,
        p.radius_m,
        p.mu_m3_s2,
        p.omega_rad_s,
        p.g0_m_s2,
    ]
}

fn config_from(f: &[f64; CONFIG_F64S]) -> Option<GuidanceConfig> {
    let [q_cruise_pa, ascent_gamma_rate_rad_s, pullup_gamma_rate_rad_s, mach_pull, thr, rocket_expansion_ratio, rocket_throat_area_m2, turboramjet_inlet_area_m2, ramscramjet_inlet_area_m2, reference_area_m2, rocket_vacuum_thrust_n, rocket_exit_area_m2, turboramjet_ct_factor, ramscramjet_ct_factor, coast_cd0_increment, tau_q_s, q_dot_max_pa_s, tau_gamma_s, gamma_q_max_rad, mach_switch, q_ab_min_pa, mach_ab_max, alpha_min_rad, alpha_max_rad, phi_min, cruise_throttle, target_orbit_altitude_m, coast_exit_altitude_m, guidance_period_s, tau_gamma_track_s, tau_gamma_dot_bias_s, pu_gain_late, pu_gain_early, pu_lh2_fraction_at_pull, pu_lh2_fraction_per_mach, pu_mach_shift_max, tau_v_dot_bias_s, pitch_hold_min_rad, cruise_accel_mach_exponent, radius_m, mu_m3_s2, omega_rad_s, g0_m_s2] =
        *f;
    Some(GuidanceConfig {
        design: DesignParameters {
            q_cruise_pa,
            ascent_gamma_rate_rad_s,
            pullup_gamma_rate_rad_s,
            mach_pull,
            thr,
            rocket_expansion_ratio,
            rocket_throat_area_m2,
            turboramjet_inlet_area_m2,
            ramscramjet_inlet_area_m2,
        },
        vehicle: VehicleModel {
            reference_area_m2,
            rocket_vacuum_thrust_n,
            rocket_exit_area_m2,
            turboramjet_ct_factor,
            ramscramjet_ct_factor,
            coast_cd0_increment,
        },
        law: LawParameters {
            tau_q_s,
            q_dot_max_pa_s,

            tau_gamma_s,
            gamma_q_max_rad,
            mach_switch,
            q_ab_min_pa,
            mach_ab_max,
            alpha_min_rad,
            alpha_max_rad,
            phi_min,
            cruise_throttle: CruiseThrottle::from_code(cruise_throttle)?,
            target_orbit_altitude_m,
            coast_exit_altitude_m,
            guidance_period_s,
            tau_gamma_track_s,
            tau_gamma_dot_bias_s,
            pu_gain_late,
            pu_gain_early,
            pu_lh2_fraction_at_pull,
            pu_lh2_fraction_per_mach,
            pu_mach_shift_max,
            tau_v_dot_bias_s,
            pitch_hold_min_rad,
            cruise_accel_mach_exponent,
        },
        planet: Planet {
            radius_m,
            mu_m3_s2,
            omega_rad_s,
            g0_m_s2,
        },
    })
}

/// A bounded little-endian writer over the blob.
struct Put<'a> {
    buf: &'a mut [u8],
    at: usize,
}

impl Put<'_> {
    fn bytes(&mut self, b: &[u8]) {
        if let Some(dst) = self.buf.get_mut(self.at..self.at + b.len()) {
            dst.copy_from_slice(b);
        }
        self.at += b.len();
    }
    fn f64(&mut self, v: f64) {
        self.bytes(&v.to_bits().to_le_bytes());
    }
    fn table<const C: usize>(&mut self, t: &Table1<TABLE_CAPACITY, C>) {
        self.bytes(&[t.len() as u8]);
        for i in 0..TABLE_CAPACITY {
            let x = t.breakpoints().get(i).copied().unwrap_or(0.0);
            let y = t.rows().get(i).copied().unwrap_or([0.0; C]);
            self.f64(x);
            for v in y {
                self.f64(v);
            }
        }
    }
}

/// A bounded little-endian reader over the blob.
struct Get<'a> {
    buf: &'a [u8],
    at: usize,
}

impl Get<'_> {
    fn u8(&mut self) -> Result<u8, LinkError> {
        let v = *self.buf.get(self.at).ok_or(LinkError::Field)?;
        self.at += 1;
        Ok(v)
    }
    fn f64(&mut self) -> Result<f64, LinkError> {
        let mut b = [0u8; 8];
        b.copy_from_slice(self.buf.get(self.at..self.at + 8).ok_or(LinkError::Field)?);
        self.at += 8;
        Ok(f64::from_bits(u64::from_le_bytes(b)))
    }
    fn table<const C: usize>(&mut self) -> Result<Table1<TABLE_CAPACITY, C>, LinkError> {
        let n = usize::from(self.u8()?);
        let mut x = [0.0; TABLE_CAPACITY];
        let mut y = [[0.0; C]; TABLE_CAPACITY];
        for (xi, yi) in x.iter_mut().zip(y.iter_mut()) {
            *xi = self.f64()?;
            for v in yi.iter_mut() {
                *v = self.f64()?;
            }
        }
        let (x, y) = (
            x.get(..n).ok_or(LinkError::Field)?,
            y.get(..n).ok_or(LinkError::Field)?,
        );
        Table1::new(x, y).map_err(|_| LinkError::Field)
    }
}

/// Encode `config` and `tables` as one configuration blob (module docs).
pub fn encode_config(config: &GuidanceConfig, tables: &OnboardTables) -> [u8; CONFIG_BLOB_LEN] {
    let mut out = [0u8; CONFIG_BLOB_LEN];
    let mut w = Put {
        buf: &mut out,
        at: 0,
    };
    w.bytes(&CONFIG_MAGIC);
    for v in config_fields(config) {
        w.f64(v);
    }
    w.table(&tables.aero);
    w.table(&tables.turboramjet);
    w.table(&tables.ramscramjet);
    let body = CONFIG_BLOB_LEN - 4;
    let crc = crc32(out.get(..body).unwrap_or_default());
    if let Some(dst) = out.get_mut(body..) {
        dst.copy_from_slice(&crc.to_le_bytes());
    }
    out
}

/// Decode a configuration blob.
///
/// # Errors
///
/// [`LinkError::Length`] if `blob` is not [`CONFIG_BLOB_LEN`] bytes, [`LinkError::Magic`] without
/// [`CONFIG_MAGIC`], [`LinkError::Crc`] if corrupt, [`LinkError::Field`] for a bad table or an
/// unknown cruise-law code.
pub fn decode_config(blob: &[u8]) -> Result<(GuidanceConfig, OnboardTables), LinkError> {
    if blob.len() != CONFIG_BLOB_LEN {
        return Err(LinkError::Length {
            expected: CONFIG_BLOB_LEN,
            found: blob.len(),
        });
    }
    if blob.get(..4) != Some(&CONFIG_MAGIC[..]) {
        return Err(LinkError::Magic);
    }
    let body = CONFIG_BLOB_LEN - 4;
    let expected = crc32(blob.get(..body).unwrap_or_default());
    let mut c = [0u8; 4];
    c.copy_from_slice(blob.get(body..).unwrap_or(&[0; 4]));
    let found = u32::from_le_bytes(c);
    if expected != found {
        return Err(LinkError::Crc { expected, found });
    }
    let mut r = Get { buf: blob, at: 4 };
    let mut f = [0.0; CONFIG_F64S];
    for v in f.iter_mut() {
        *v = r.f64()?;
    }
    let aero: AeroTable = r.table()?;
    let trj: EngineTable = r.table()?;
    let sj: EngineTable = r.table()?;
    let config = config_from(&f).ok_or(LinkError::Field)?;
    Ok((config, OnboardTables::new(aero, trj, sj)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_blob_round_trips_bit_for_bit() {
        let tables = crate::reference::tables().unwrap();
        let config = crate::reference::config();
        let blob = encode_config(&config, &tables);
        let (c, t) = decode_config(&blob).unwrap();
        assert_eq!(
            config_fields(&c).map(f64::to_bits),
            config_fields(&config).map(f64::to_bits)
        );
        // The propellant-utilization keys travel too (zero in the fixture).
        let mut pu = config;
        pu.law.pu_gain_late = 0.75;
        pu.law.pu_gain_early = 0.25;
        pu.law.pu_lh2_fraction_at_pull = 0.33194;
        pu.law.pu_lh2_fraction_per_mach = 0.02835;
        pu.law.pu_mach_shift_max = 2.0;
        let (c, _) = decode_config(&encode_config(&pu, &tables)).unwrap();
        assert_eq!(c, pu);
        assert_eq!(t.aero, tables.aero);
        assert_eq!(t.turboramjet, tables.turboramjet);
        assert_eq!(t.ramscramjet, tables.ramscramjet);
        let mut bad = blob;
        bad[100] ^= 1;
        assert!(matches!(decode_config(&bad), Err(LinkError::Crc { .. })));
        assert!(matches!(
            decode_config(&blob[..10]),
            Err(LinkError::Length { .. })
        ));
    }

    #[test]
    fn config_blob_carries_the_cruise_law_and_refuses_an_unknown_code() {
        let tables = crate::reference::tables().unwrap();
        let mut config = crate::reference::config();
        config.law.cruise_throttle = CruiseThrottle::MaxEffectiveIsp;
        let blob = encode_config(&config, &tables);
        let (c, _) = decode_config(&blob).unwrap();
        assert_eq!(c.law.cruise_throttle, CruiseThrottle::MaxEffectiveIsp);
        // The cruise-law code is the 26th f64 (index 25, after phi_min); CRC recomputed.
        let at = 4 + 25 * 8;
        for code in [2.0, f64::NAN, -1.0] {
            let mut bad = blob;
            bad[at..at + 8].copy_from_slice(&code.to_bits().to_le_bytes());
            let body = CONFIG_BLOB_LEN - 4;
            let crc = crc32(&bad[..body]);
            bad[body..].copy_from_slice(&crc.to_le_bytes());
            assert!(
                matches!(decode_config(&bad), Err(LinkError::Field)),
                "code {code}"
            );
        }
    }
}
