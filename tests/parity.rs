//! Parity: the outputs of the math wrappers (every libm function the project uses) on fixed
//! inputs, pinned bit for bit. When a golden trajectory moves, this test says whether a math
//! operation moved (a libm update, a wrapper change) and which one; `guidance-core`'s
//! `parity_kernel_step_*` tests pin one kernel step per phase.
//!
//! There is one set of wrappers, `guidance_core::math`; `host_sim::math` re-exports it.
//! `host_math_is_the_kernel_math` checks that at compile time: each host path must name the very
//! same function item as the kernel path (a twin implementation, even a bit-identical one, would
//! not compile there).
//!
//! Regenerate (only for a deliberate libm or wrapper change): print the bits of each wrapper on
//! `INPUTS` and paste them into `PINNED`.

use guidance_core::math as k;
use host_sim::math as h;

/// (name, kernel wrapper)
type Wrapper = (&'static str, fn(f64) -> f64);

const INPUTS: [f64; 4] = [0.3, 1.7, -2.5, 12.0];

const PINNED: [(&str, [u64; 4]); 14] = [
    (
        "sin",
        [
            0x3fd2e9cd95baba33,
            0x3fefbbb7d72f98b6,
            0xbfe326af0dcfcab0,
            0xbfe12b9af7d765a5,
        ],
    ),
    (
        "cos",
        [
            0x3fee921dd42f09ba,
            0xbfc07df9f4a26c86,
            0xbfe9a2f7ef858b7d,
            0x3feb00da046b65e3,
        ],
    ),
    (
        "tan",
        [
            0x3fd3cc2a44e29998,
            0xc01ec952123d33f2,
            0x3fe7e79b4e00bb15,
            0xbfe458f6ebce073b,
        ],
    ),
    (
        "atan",
        [
            0x3fd2a73a661eaf06,
            0x3ff0a00a3bce369f,
            0xbff30b6d796a4da8,
            0x3ff7cd6f6dc59db4,
        ],
    ),
    (
        "exp",
        [
            0x3ff599058c8c1a96,
            0x4015e552770df8a6,
            0x3fb50385c094f425,
            0x4103de1654d37c9a,
        ],
    ),
    (
        "tanh",
        [
            0x3fd2a4dda7d914f9,
            0x3fedeedf00d3e7f5,
            0xbfef9258260a71c2,
            0x3feffffffff59f7c,
        ],
    ),
    (
        "floor",
        [
            0x0000000000000000,
            0x3ff0000000000000,
            0xc008000000000000,
            0x4028000000000000,
        ],
    ),
    (
        "round",
        [
            0x0000000000000000,
            0x4000000000000000,
            0xc008000000000000,
            0x4028000000000000,
        ],
    ),
    (
        "sqrt",
        [
            0x3fe186f174f88472,
            0x3ff4dc87d61451da,
            0x3ff94c583ada5b53,
            0x400bb67ae8584caa,
        ],
    ),
    (
        "ln",
        [
            0xbff34378fcbda721,
            0x3fe0fae81914a991,
            0x3fed5240f0e0e078,
            0x4003e116bcd39e7d,
        ],
    ),
    (
        "asin",
        [
            0x3f97a20394b1358b,
            0x3fc0c95a99a053fc,
            0xbfc8c50a5096d505,
            0x3ff2d0ead6066396,
        ],
    ),
    (
        "acos",
        [
            0x3ff8c37345f16842,
            0x3ff708d001102299,
            0x3ffc3a9c9e5707b9,
            0x3fd94441f8f72609,
        ],
    ),
    (
        "atan2",
        [
            0x4007517f6a2ae17f,
            0x4001ca0551b12412,
            0xc000670be0095cbe,
            0x3ffadbfdc668f008,
        ],
    ),
    (
        "pow",
        [
            0x3fc8989969094b0a,
            0x40008cde4f5fcd11,
            0x400c12570e081699,
            0x403e1809131b9ab8,
        ],
    ),
];

#[test]
fn parity_math_wrappers_pinned() {
    let uns: [Wrapper; 14] = [
        ("sin", k::sin),
        ("cos", k::cos),
        ("tan", k::tan),
        ("atan", k::atan),
        ("exp", k::exp),
        ("tanh", k::tanh),
        ("floor", k::floor),
        ("round", k::round),
        ("sqrt", |x: f64| k::sqrt(x.abs())),
        ("ln", |x: f64| k::ln(x.abs())),
        ("asin", |x: f64| k::asin(x / 13.0)),
        ("acos", |x: f64| k::acos(x / 13.0)),
        ("atan2", |x: f64| k::atan2(x, -1.3)),
        ("pow", |x: f64| k::pow(x.abs(), 1.37)),
    ];
    for ((name, fk), (pname, bits)) in uns.iter().zip(PINNED.iter()) {
        assert_eq!(name, pname);
        for (x, b) in INPUTS.iter().zip(bits.iter()) {
            assert_eq!(
                fk(*x).to_bits(),
                *b,
                "{name}({x}) moved: {} (0x{:016x})",
                fk(*x),
                fk(*x).to_bits()
            );
        }
    }
}

/// Compiles only if `a` and `b` are the same function item: every function item has its own
/// type, so two distinct functions (even with equal bodies) cannot both be `F`.
fn same_item<F>(_a: F, _b: F) {}

#[test]
fn host_math_is_the_kernel_math() {
    same_item(k::sin, h::sin);
    same_item(k::cos, h::cos);
    same_item(k::tan, h::tan);
    same_item(k::asin, h::asin);
    same_item(k::acos, h::acos);
    same_item(k::atan, h::atan);
    same_item(k::atan2, h::atan2);
    same_item(k::exp, h::exp);
    same_item(k::ln, h::ln);
    same_item(k::sqrt, h::sqrt);
    same_item(k::pow, h::pow);
    same_item(k::tanh, h::tanh);
    same_item(k::floor, h::floor);
    same_item(k::round, h::round);
}

#[test]
fn sin_cos_is_sin_and_cos_bit_for_bit() {
    // One argument reduction for both (libm's sincos) must give the bits of sin and cos called
    // apart, so that a hot path may switch to it without moving any golden. Inputs: the special
    // values, every threshold of the two algorithms' branches (tiny, |x| ≤ π/4, the medium and
    // large reductions) and a dense deterministic sweep over ±1e6 rad plus huge arguments.
    let mut xs: Vec<f64> = vec![
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        -f64::MAX,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        core::f64::consts::FRAC_PI_4,
        core::f64::consts::PI,
        1e300,
    ];
    // Around the branch thresholds of sin/cos/sincos (high words 0x3e46a09e, 0x3e500000,
    // 0x3fe921fb, 0x400f6a7a, 0x4012d97c, 0x413921fb).
    for hw in [
        0x3e46a09eu64,
        0x3e500000,
        0x3fe921fb,
        0x400f6a7a,
        0x4012d97c,
        0x413921fb,
    ] {
        for lo in [0u64, 1, 0x7fff_ffff, 0xffff_ffff] {
            for d in [-1i64, 0, 1] {
                let b = ((hw << 32) | lo) as i64 + d;
                xs.push(f64::from_bits(b as u64));
                xs.push(-f64::from_bits(b as u64));
            }
        }
    }
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    for i in 0..200_000u32 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let u = (state >> 11) as f64 / (1u64 << 53) as f64;
        let scale = [1e-9, 1.0, 10.0, 1e3, 1e6, 1e15][(i % 6) as usize];
        xs.push((2.0 * u - 1.0) * scale);
    }
    for x in xs {
        let (s, c) = k::sin_cos(x);
        assert_eq!(s.to_bits(), k::sin(x).to_bits(), "sin({x:e})");
        assert_eq!(c.to_bits(), k::cos(x).to_bits(), "cos({x:e})");
    }
}
