//! The counter-based random numbers of the Monte Carlo campaign.
//!
//! Every random number is a pure function of `(key, stream, counter)`: there is no generator
//! state to carry, so sample `i` of seed `S` draws the same numbers alone, inside a campaign, on
//! any thread and in any shard.
//!
//! ```text
//! key(S, i)               = mix(mix(S ⊕ K₁) + i·K₂)
//! bits(key, stream, c)    = mix(mix(key ⊕ mix(stream ⊕ K₃)) + c·K₂)
//! uniform                 = (⌊bits/2¹¹⌋ + ½)·2⁻⁵³            ∈ (0, 1)
//! normal (Box–Muller)     = sqrt(−2·ln u₁)·cos(2π·u₂),  u₁ = uniform(c = 2j), u₂ = uniform(c = 2j + 1)
//! ```
//!
//! `mix` is the SplitMix64 finalizer (G. Steele, D. Lea, C. Flood, *Fast splittable pseudorandom
//! number generators*, OOPSLA 2014), a bijection of `u64` with full avalanche; three rounds make
//! this a keyed hash in the spirit of the counter-based generators of Salmon et al. (*Parallel
//! random numbers: as easy as 1, 2, 3*, SC 2011). Not cryptographic. `ln`, `sqrt` and `cos` are
//! the crate's libm door ([`crate::math`]), so the deviates are the same bits on every platform.
//! Streams are named: [`stream_id`] is the FNV-1a 64 of the dispersion's dotted name, so adding
//! a dispersion does not change the numbers the others draw.

use crate::math;

const K1: u64 = 0x243F_6A88_85A3_08D3;
const K2: u64 = 0x9E37_79B9_7F4A_7C15;
const K3: u64 = 0xB7E1_5162_8AED_2A6B;

/// The SplitMix64 finalizer.
pub fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The key of sample `index` of a campaign with seed `seed`.
pub fn sample_key(seed: u64, index: u64) -> u64 {
    mix(mix(seed ^ K1).wrapping_add(index.wrapping_mul(K2)))
}

/// 64 random bits at `(key, stream, counter)`.
pub fn bits(key: u64, stream: u64, counter: u64) -> u64 {
    mix(mix(key ^ mix(stream ^ K3)).wrapping_add(counter.wrapping_mul(K2)))
}

/// A uniform deviate in the open interval (0, 1).
pub fn uniform(key: u64, stream: u64, counter: u64) -> f64 {
    ((bits(key, stream, counter) >> 11) as f64 + 0.5) * (1.0 / 9_007_199_254_740_992.0)
}

/// A standard normal deviate, number `j` of the stream (Box–Muller on counters 2j and 2j + 1).
pub fn normal(key: u64, stream: u64, j: u64) -> f64 {
    let u1 = uniform(key, stream, j.wrapping_mul(2));
    let u2 = uniform(key, stream, j.wrapping_mul(2).wrapping_add(1));
    math::sqrt(-2.0 * math::ln(u1)) * math::cos(2.0 * core::f64::consts::PI * u2)
}

/// The stream id of a dotted name (FNV-1a 64 of its bytes).
pub fn stream_id(name: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_deviates_have_zero_mean_and_unit_variance() {
        let key = sample_key(1, 7);
        let s = stream_id("test");
        let n = 20_000u64;
        let (mut m, mut v) = (0.0, 0.0);
        for j in 0..n {
            let z = normal(key, s, j);
            m += z;
            v += z * z;
        }
        m /= n as f64;
        v = v / n as f64 - m * m;
        assert!(m.abs() < 0.03, "mean {m}");
        assert!((v - 1.0).abs() < 0.04, "variance {v}");
    }

    #[test]
    fn uniform_is_open_and_keys_differ() {
        for c in 0..1000 {
            let u = uniform(3, 4, c);
            assert!(u > 0.0 && u < 1.0);
        }
        assert_ne!(sample_key(1, 0), sample_key(1, 1));
        assert_ne!(sample_key(1, 0), sample_key(2, 0));
        assert_ne!(bits(1, 2, 3), bits(1, 3, 2));
        // A pure function: the same arguments, the same bits.
        assert_eq!(normal(5, 6, 7).to_bits(), normal(5, 6, 7).to_bits());
    }
}
