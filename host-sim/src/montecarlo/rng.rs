//! The counter-based random numbers of the Monte Carlo campaign.
//!
//! Every random number is a pure function of `(key, stream, counter)`: there is no generator
//! state to carry, so sample `i` of seed `S` draws the same numbers alone, inside a campaign, on
//! any thread and in any shard.
//!
//! ```text
//! key(S, i)               = mix(mix(S ⊕ K₁) + i·K₂)
//! bits(key, stream, c)    = mix(mix(key ⊕ mix(stream ⊕ K₃)) + c·K₂)
//! uniform                 = (⌊bits/2¹¹⌋ + ½)·2⁻⁵³            ∈ (0, 1]  (1 exactly once in 2⁵³)
//! normal (Box–Muller)     = sqrt(−2·ln u₁)·cos(2π·u₂),  u₁ = uniform(c = 2j), u₂ = uniform(c = 2j + 1)
//! normal (inverse CDF)    = Φ⁻¹(uniform(c = j))          (Wichura's AS 241, |error| ≲ 1e-16)
//! ```
//!
//! The per-sample draws use Box–Muller. The per-tick navigation noise, about nine deviates per
//! guidance step, uses the inverse CDF: one uniform per deviate and, for the 85 % of draws with
//! |u − ½| ≤ 0.425, a ratio of two degree-7 polynomials without a transcendental call (the tails
//! take one `ln` and one `sqrt`). M. J. Wichura, *Algorithm AS 241: The percentage points of the
//! normal distribution*, Applied Statistics 37(3), 477–484, 1988 (PPND16).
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

/// The key of stream `stream` under `key`: `mix(key ⊕ mix(stream ⊕ K₃))`, the part of
/// [`bits`] that does not depend on the counter (hoisted out of per-tick loops).
pub fn stream_key(key: u64, stream: u64) -> u64 {
    mix(key ^ mix(stream ^ K3))
}

/// 64 random bits at `(key, stream, counter)`.
pub fn bits(key: u64, stream: u64, counter: u64) -> u64 {
    bits_keyed(stream_key(key, stream), counter)
}

/// [`bits`] from a [`stream_key`]: the same bits.
#[inline(always)]
pub fn bits_keyed(stream_key: u64, counter: u64) -> u64 {
    mix(stream_key.wrapping_add(counter.wrapping_mul(K2)))
}

/// A uniform deviate in (0, 1]: `(⌊bits/2¹¹⌋ + ½)·2⁻⁵³` rounds to exactly 1 for the largest
/// `⌊bits/2¹¹⌋` (once in 2⁵³ draws), never to 0.
pub fn uniform(key: u64, stream: u64, counter: u64) -> f64 {
    uniform_keyed(stream_key(key, stream), counter)
}

/// [`uniform`] from a [`stream_key`]: the same bits.
#[inline(always)]
pub fn uniform_keyed(stream_key: u64, counter: u64) -> f64 {
    ((bits_keyed(stream_key, counter) >> 11) as f64 + 0.5) * (1.0 / 9_007_199_254_740_992.0)
}

/// A standard normal deviate, number `j` of the stream (Box–Muller on counters 2j and 2j + 1).
pub fn normal(key: u64, stream: u64, j: u64) -> f64 {
    let u1 = uniform(key, stream, j.wrapping_mul(2));
    let u2 = uniform(key, stream, j.wrapping_mul(2).wrapping_add(1));
    math::sqrt(-2.0 * math::ln(u1)) * math::cos(2.0 * core::f64::consts::PI * u2)
}

/// Horner's rule for `c[0] + c[1]·x + … + c[7]·x⁷` (no fused multiply-add).
#[inline(always)]
fn poly7(c: &[f64; 8], x: f64) -> f64 {
    let mut v = c[7];
    let mut i = 7;
    while i > 0 {
        i -= 1;
        v = v * x + c[i];
    }
    v
}

/// Φ⁻¹(p), the standard normal quantile of `p` in (0, 1) (Wichura's AS 241, PPND16; module
/// docs). `p` outside (0, 1) or NaN gives 0 ([`uniform`] returns exactly 1 once in 2⁵³ draws: a
/// deviate of 0 then).
// The coefficients as Wichura printed them (20 digits); each reads to the nearest f64.
#[allow(clippy::excessive_precision)]
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 8] = [
        3.387_132_872_796_366_608,
        1.331_416_678_917_843_774_5e2,
        1.971_590_950_306_551_442_7e3,
        1.373_169_376_550_946_112_5e4,
        4.592_195_393_154_987_145_7e4,
        6.726_577_092_700_870_085_3e4,
        3.343_057_558_358_812_810_5e4,
        2.509_080_928_730_122_672_7e3,
    ];
    const B: [f64; 8] = [
        1.0,
        4.231_333_070_160_091_125_2e1,
        6.871_870_074_920_579_083e2,
        5.394_196_021_424_751_107_7e3,
        2.121_379_430_158_659_586_7e4,
        3.930_789_580_009_271_061e4,
        2.872_908_573_572_194_267_4e4,
        5.226_495_278_852_854_561e3,
    ];
    const C: [f64; 8] = [
        1.423_437_110_749_683_577_34,
        4.630_337_846_156_545_295_9,
        5.769_497_221_460_691_405_5,
        3.647_848_324_763_204_605_04,
        1.270_458_252_452_368_382_58,
        2.417_807_251_774_506_117_7e-1,
        2.272_384_498_926_918_458_33e-2,
        7.745_450_142_783_414_076_4e-4,
    ];
    const D: [f64; 8] = [
        1.0,
        2.053_191_626_637_758_821_87,
        1.676_384_830_183_803_849_4,
        6.897_673_349_851_000_045_5e-1,
        1.481_039_764_274_800_745_9e-1,
        1.519_866_656_361_645_719_66e-2,
        5.475_938_084_995_344_946e-4,
        1.050_750_071_644_416_843_24e-9,
    ];
    const E: [f64; 8] = [
        6.657_904_643_501_103_777_2,
        5.463_784_911_164_114_369_9,
        1.784_826_539_917_291_335_8,
        2.965_605_718_285_048_912_3e-1,
        2.653_218_952_657_612_309_3e-2,
        1.242_660_947_388_078_438_6e-3,
        2.711_555_568_743_487_578_15e-5,
        2.010_334_399_292_288_132_65e-7,
    ];
    const F: [f64; 8] = [
        1.0,
        5.998_322_065_558_879_376_9e-1,
        1.369_298_809_227_358_053_1e-1,
        1.487_536_129_085_061_485_25e-2,
        7.868_691_311_456_132_591e-4,
        1.846_318_317_510_054_681_8e-5,
        1.421_511_758_316_445_888_7e-7,
        2.044_263_103_389_939_785_64e-15,
    ];
    if !(p > 0.0 && p < 1.0) {
        return 0.0;
    }
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180_625 - q * q;
        return q * poly7(&A, r) / poly7(&B, r);
    }
    let tail = if q < 0.0 { p } else { 1.0 - p };
    let r = math::sqrt(-math::ln(tail));
    let z = if r <= 5.0 {
        let r = r - 1.6;
        poly7(&C, r) / poly7(&D, r)
    } else {
        let r = r - 5.0;
        poly7(&E, r) / poly7(&F, r)
    };
    if q < 0.0 {
        -z
    } else {
        z
    }
}

/// A standard normal deviate, number `j` of the stream, by the inverse CDF on counter `j`
/// ([`normal_quantile`]; module docs): the per-tick navigation noise.
pub fn normal_icdf(key: u64, stream: u64, j: u64) -> f64 {
    normal_icdf_keyed(stream_key(key, stream), j)
}

/// [`normal_icdf`] from a [`stream_key`]: the same bits.
#[inline(always)]
pub fn normal_icdf_keyed(stream_key: u64, j: u64) -> f64 {
    normal_quantile(uniform_keyed(stream_key, j))
}

/// The stream id of a dotted name (FNV-1a 64 of its bytes); `const`, so fixed names are
/// hashed at compile time.
pub const fn stream_id(name: &str) -> u64 {
    let b = name.as_bytes();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut i = 0;
    while i < b.len() {
        h ^= b[i] as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
        i += 1;
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mean, variance and the fraction beyond ±2σ of 20,000 deviates `z(j)` of one stream: 0, 1
    /// and 4.55 % for a standard normal (the bounds are about 4 standard errors).
    fn assert_standard_normal(z: impl Fn(u64) -> f64) {
        let n = 20_000u64;
        let (mut m, mut v, mut tail) = (0.0, 0.0, 0u32);
        for j in 0..n {
            let x = z(j);
            m += x;
            v += x * x;
            tail += u32::from(x.abs() > 2.0);
        }
        m /= n as f64;
        v = v / n as f64 - m * m;
        let tail = f64::from(tail) / n as f64;
        assert!(m.abs() < 0.03, "mean {m}");
        assert!((v - 1.0).abs() < 0.04, "variance {v}");
        assert!((tail - 0.0455).abs() < 0.006, "beyond 2 sigma {tail}");
    }

    #[test]
    fn normal_deviates_have_zero_mean_and_unit_variance() {
        let (key, s) = (sample_key(1, 7), stream_id("test"));
        assert_standard_normal(|j| normal(key, s, j));
    }

    #[test]
    fn inverse_cdf_deviates_match_the_normal_quantiles_and_moments() {
        // Φ⁻¹ at known points (references: mpmath, 50 digits, root of Φ(z) = p).
        for (p, z) in [
            (0.5, 0.0),
            (0.975, 1.959_963_984_540_054),
            (0.025, -1.959_963_984_540_054),
            (0.841_344_746_068_542_9, 0.999_999_999_999_999_9),
            (1e-10, -6.361_340_902_404_056),
            (1e-300, -37.047_096_299_361_2),
            (0.9, 1.281_551_565_544_600_4),
        ] {
            let got = normal_quantile(p);
            assert!(
                (got - z).abs() <= 1e-13 * z.abs().max(1.0),
                "p {p}: {got} vs {z}"
            );
        }
        assert_eq!(normal_quantile(f64::NAN), 0.0);
        assert_eq!(normal_quantile(0.0), 0.0);
        assert_eq!(normal_quantile(1.0), 0.0);
        let (key, s) = (sample_key(1, 7), stream_id("test"));
        assert_standard_normal(|j| normal_icdf(key, s, j));
        // The hoisted stream key gives the same bits.
        let sk = stream_key(key, s);
        for j in [0, 1, 77, 1 << 40] {
            assert_eq!(bits(key, s, j), bits_keyed(sk, j));
            assert_eq!(
                normal_icdf(key, s, j).to_bits(),
                normal_icdf_keyed(sk, j).to_bits()
            );
        }
    }

    #[test]
    fn stream_id_is_fnv1a_64() {
        // FNV-1a 64 test vectors.
        assert_eq!(stream_id(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(stream_id("a"), 0xaf63_dc4c_8601_ec8c);
        const S: u64 = stream_id("foobar");
        assert_eq!(S, 0x8594_4171_f739_67e8);
    }

    #[test]
    fn uniform_is_in_the_half_open_interval_and_keys_differ() {
        for c in 0..1000 {
            let u = uniform(3, 4, c);
            assert!(u > 0.0 && u < 1.0);
        }
        // The ends of the map: the smallest bits give 2⁻⁵⁴, the largest round to exactly 1.
        let u = |b: u64| ((b >> 11) as f64 + 0.5) * (1.0 / 9_007_199_254_740_992.0);
        assert_eq!(u(0), 0.5 / 9_007_199_254_740_992.0);
        assert_eq!(u(u64::MAX), 1.0);
        assert_ne!(sample_key(1, 0), sample_key(1, 1));
        assert_ne!(sample_key(1, 0), sample_key(2, 0));
        assert_ne!(bits(1, 2, 3), bits(1, 3, 2));
        // A pure function: the same arguments, the same bits.
        assert_eq!(normal(5, 6, 7).to_bits(), normal(5, 6, 7).to_bits());
    }
}
