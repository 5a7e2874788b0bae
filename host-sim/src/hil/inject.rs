//! Seeded, deterministic link-fault injection on the plant side.
//!
//! For every NAV frame sent, each configured `--inject KIND:RATE` draws, in the order given, one
//! uniform `u ∈ [0, 1)` and one 64-bit word from a splitmix64 generator (Steele, Lea & Flood,
//! "Fast splittable pseudorandom number generators", OOPSLA 2014) seeded with `--seed`. The kind
//! fires when `u < RATE`; a corruption flips bit `word mod (8 · 100)` (the NAV frame length) of the frame. Both draws are
//! made whether or not the kind fires, so the sequence of faults depends only on the seed, the
//! injections and the number of frames sent: the fault counters of a run are reproducible.

use super::error::OptionError;
use guidance_core::link::NAV_FRAME_LEN;
use serde::Serialize;

/// A kind of injected link fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// Frame not sent.
    Drop,
    /// One bit flipped.
    Corrupt,
    /// Frame sent twice.
    Duplicate,
    /// Previous frame re-sent before this one.
    Reorder,
    /// Reply read after its deadline.
    Late,
}

/// One `--inject KIND:RATE`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Injection {
    /// Fault kind.
    pub kind: FaultKind,
    /// Probability per frame, [0, 1].
    pub rate: f64,
}

impl std::str::FromStr for Injection {
    type Err = OptionError;
    fn from_str(s: &str) -> Result<Self, OptionError> {
        let (k, r) = s
            .split_once(':')
            .ok_or_else(|| OptionError::InjectSyntax { spec: s.into() })?;
        let kind = match k {
            "drop" => FaultKind::Drop,
            "corrupt" => FaultKind::Corrupt,
            "duplicate" => FaultKind::Duplicate,
            "reorder" => FaultKind::Reorder,
            "late" => FaultKind::Late,
            _ => {
                return Err(OptionError::UnknownFaultKind {
                    spec: s.into(),
                    kind: k.into(),
                })
            }
        };
        let rate: f64 = r.parse().map_err(|_| OptionError::RateNotANumber {
            spec: s.into(),
            rate: r.into(),
        })?;
        if !(0.0..=1.0).contains(&rate) {
            return Err(OptionError::RateOutOfRange {
                spec: s.into(),
                rate,
            });
        }
        Ok(Injection { kind, rate })
    }
}

/// splitmix64 (Steele, Lea & Flood 2014): the harness's deterministic random numbers.
#[derive(Debug, Clone, Copy)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// Seeded generator.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// What the injector decided for one NAV frame.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FaultPlan {
    /// Do not send the frame.
    pub drop: bool,
    /// Flip this bit of the frame (bit `b` is bit `b mod 8` of byte `b / 8`), if any.
    pub corrupt_bit: Option<u64>,
    /// Send the frame twice (the copy uncorrupted).
    pub duplicate: bool,
    /// Send the previous step's frame first.
    pub reorder: bool,
    /// Read the reply only after the attempt deadline.
    pub late: bool,
}

impl FaultPlan {
    /// `frame` with the planned bit flipped (unchanged when no corruption is planned).
    pub fn corrupted(&self, frame: [u8; NAV_FRAME_LEN]) -> [u8; NAV_FRAME_LEN] {
        let mut f = frame;
        if let Some(b) = self.corrupt_bit {
            if let Some(byte) = f.get_mut((b / 8) as usize) {
                *byte ^= 1 << (b % 8);
            }
        }
        f
    }
}

/// The seeded fault injector of one run.
#[derive(Debug, Clone)]
pub struct Injector {
    rng: SplitMix64,
    injections: Vec<Injection>,
}

impl Injector {
    /// An injector drawing from splitmix64 seeded with `seed` for `injections`, in that order.
    pub fn new(seed: u64, injections: Vec<Injection>) -> Self {
        Self {
            rng: SplitMix64::new(seed),
            injections,
        }
    }

    /// Draw the faults of the next NAV frame; `has_previous` says whether a previous step's frame
    /// exists to be reordered (a reorder without one does not fire).
    pub fn plan(&mut self, has_previous: bool) -> FaultPlan {
        let mut p = FaultPlan::default();
        for inj in &self.injections {
            let fire = self.rng.next_f64() < inj.rate;
            let bit = self.rng.next_u64();
            if !fire {
                continue;
            }
            match inj.kind {
                FaultKind::Drop => p.drop = true,
                FaultKind::Corrupt => p.corrupt_bit = Some(bit % (8 * NAV_FRAME_LEN as u64)),
                FaultKind::Duplicate => p.duplicate = true,
                FaultKind::Reorder => p.reorder = has_previous,
                FaultKind::Late => p.late = true,
            }
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn injection_parsing() {
        let i: Injection = "corrupt:0.05".parse().unwrap();
        assert_eq!((i.kind, i.rate), (FaultKind::Corrupt, 0.05));
        assert!("bogus:0.1".parse::<Injection>().is_err());
        assert!("drop:2".parse::<Injection>().is_err());
        assert!("drop".parse::<Injection>().is_err());
    }

    #[test]
    fn injection_errors_keep_their_messages() {
        let msg = |s: &str| s.parse::<Injection>().unwrap_err().to_string();
        assert_eq!(
            msg("drop"),
            "--inject drop: expected KIND:RATE, e.g. drop:0.01"
        );
        assert_eq!(
            msg("gremlins:0.1"),
            "--inject gremlins:0.1: unknown kind `gremlins`: expected drop, corrupt, duplicate, reorder or late"
        );
        assert_eq!(msg("drop:x"), "--inject drop:x: rate `x` is not a number");
        assert_eq!(msg("drop:2"), "--inject drop:2: rate must be in [0, 1]");
    }

    #[test]
    fn splitmix_is_deterministic_and_uniformish() {
        let mut a = SplitMix64::new(7);
        let mut b = SplitMix64::new(7);
        let xs: Vec<f64> = (0..1000).map(|_| a.next_f64()).collect();
        assert!(xs
            .iter()
            .zip((0..1000).map(|_| b.next_f64()))
            .all(|(x, y)| x.to_bits() == y.to_bits()));
        let mean = xs.iter().sum::<f64>() / 1000.0;
        assert!((mean - 0.5).abs() < 0.05);
    }

    #[test]
    fn plans_draw_two_numbers_per_injection_whether_or_not_they_fire() {
        let inj = vec![
            Injection {
                kind: FaultKind::Drop,
                rate: 0.0,
            },
            Injection {
                kind: FaultKind::Corrupt,
                rate: 1.0,
            },
        ];
        let mut i = Injector::new(11, inj);
        let mut r = SplitMix64::new(11);
        for _ in 0..50 {
            let p = i.plan(false);
            r.next_u64();
            r.next_u64();
            r.next_u64();
            let bit = r.next_u64() % (8 * NAV_FRAME_LEN as u64);
            assert_eq!(
                p,
                FaultPlan {
                    corrupt_bit: Some(bit),
                    ..FaultPlan::default()
                }
            );
            let f = [0u8; NAV_FRAME_LEN];
            let g = p.corrupted(f);
            let flipped: u32 = g.iter().map(|b| b.count_ones()).sum();
            assert_eq!(flipped, 1);
        }
    }
}
