//! Tests of the NAV / CMD frames and the CRC: layout pinned against the module docs, bit-exact
//! round trips, error detection (exhaustive up to 4 bits and 32-bit bursts) and decode order.

use super::*;
use crate::Phase;
use proptest::prelude::*;

/// Session nonce of the test frames.
const S: u64 = 0x5E55_1011_C0DE_0001;

// ---------------------------------------------------------------- helpers

fn nav_bits(n: &NavInput) -> [u64; 10] {
    [
        n.tick,
        n.speed_m_s.to_bits(),
        n.gamma_rad.to_bits(),
        n.altitude_m.to_bits(),
        n.range_m.to_bits(),
        n.mass_kg.to_bits(),
        n.mach.to_bits(),
        n.q_pa.to_bits(),
        n.static_pressure_pa.to_bits(),
        n.density_scale_height_m.to_bits(),
    ]
}

fn nav_from_bits(b: [u64; 10]) -> NavInput {
    NavInput {
        tick: b[0],
        speed_m_s: f64::from_bits(b[1]),
        gamma_rad: f64::from_bits(b[2]),
        altitude_m: f64::from_bits(b[3]),
        range_m: f64::from_bits(b[4]),
        mass_kg: f64::from_bits(b[5]),
        mach: f64::from_bits(b[6]),
        q_pa: f64::from_bits(b[7]),
        static_pressure_pa: f64::from_bits(b[8]),
        density_scale_height_m: f64::from_bits(b[9]),
    }
}

/// Every field of a command as integers (f64 as bits).
fn cmd_bits(c: &Command) -> [u64; 17] {
    let t = &c.telemetry;
    [
        c.tick,
        u64::from(c.phase.code()),
        c.alpha_rad.to_bits(),
        c.turboramjet_throttle.to_bits(),
        c.ramscramjet_throttle.to_bits(),
        u64::from(c.rocket_on),
        u64::from(c.faults.bits()),
        t.gamma_dot_cmd_rad_s.to_bits(),
        t.v_dot_cmd_m_s2.to_bits(),
        t.q_dot_cmd_pa_s.to_bits(),
        t.ab_thrust_est_n.to_bits(),
        t.rocket_thrust_est_n.to_bits(),
        t.apogee_altitude_m.to_bits(),
        t.pitch_rad.to_bits(),
        u64::from(t.solve_iterations),
        u64::from(t.solve_status),
        0,
    ]
}

/// A command whose ten f64 fields are `f[0..10]` (command fields, then telemetry in order).
fn cmd_from(
    tick: u64,
    phase: Phase,
    rocket_on: bool,
    faults: u32,
    iters: u32,
    status: u8,
    f: [f64; 10],
) -> Command {
    Command {
        tick,
        phase,
        alpha_rad: f[0],
        turboramjet_throttle: f[1],
        ramscramjet_throttle: f[2],
        rocket_on,
        // A time-tagged command: the tag's bits round-trip like every other f64.
        time_tag_periods: 0.375,
        faults: Faults::from_bits(faults),
        telemetry: Telemetry {
            gamma_dot_cmd_rad_s: f[3],
            v_dot_cmd_m_s2: f[4],
            q_dot_cmd_pa_s: f[5],
            ab_thrust_est_n: f[6],
            rocket_thrust_est_n: f[7],
            apogee_altitude_m: f[8],
            pitch_rad: f[9],
            solve_iterations: iters,
            solve_status: status,
        },
    }
}

fn ordinary_nav() -> NavInput {
    NavInput {
        tick: 12_345,
        speed_m_s: 1_234.5,
        gamma_rad: 0.052_359_877_559_829_89,
        altitude_m: 24_000.25,
        range_m: 310_000.0,
        mass_kg: 398_000.0,
        mach: 4.183,
        q_pa: 89_950.0,
        static_pressure_pa: 2_930.7,
        density_scale_height_m: 6_500.0,
    }
}

fn ordinary_cmd() -> Command {
    cmd_from(
        12_345,
        Phase::Cruise,
        false,
        (Faults::ALPHA_LIMITED | Faults::TABLE_OUT_OF_RANGE).bits(),
        7,
        2,
        [
            0.0523, 0.0, 0.87, 1.18e-3, 1.0, -12.5, 1.9e6, 0.0, 81_000.0, 0.1047,
        ],
    )
}

/// Special f64 bit patterns: NaN payloads (quiet, signalling, negative), ±0, ±∞, subnormals,
/// extremes.
const SPECIAL: [u64; 14] = [
    0x7FF8_0000_0000_0000, // canonical quiet NaN
    0x7FF8_DEAD_BEEF_0001, // quiet NaN with payload
    0x7FF0_0000_0000_0001, // signalling NaN, smallest payload
    0x7FF7_FFFF_FFFF_FFFF, // signalling NaN, largest payload
    0xFFF8_0000_0000_0000, // negative quiet NaN
    0xFFFF_FFFF_FFFF_FFFF, // negative NaN, all ones
    0x8000_0000_0000_0000, // -0.0
    0x0000_0000_0000_0000, // +0.0
    0x7FF0_0000_0000_0000, // +inf
    0xFFF0_0000_0000_0000, // -inf
    0x0000_0000_0000_0001, // smallest subnormal
    0x800F_FFFF_FFFF_FFFF, // largest negative subnormal
    0x7FEF_FFFF_FFFF_FFFF, // f64::MAX
    0xFFEF_FFFF_FFFF_FFFF, // f64::MIN
];

const TICKS: [u64; 5] = [0, 1, u64::MAX, u64::MAX - 1, 1 << 63];

fn flip(frame: &[u8], bit: usize) -> Vec<u8> {
    let mut f = frame.to_vec();
    f[bit / 8] ^= 1 << (bit % 8);
    f
}

// ---------------------------------------------------------------- CRC

#[test]
fn crc32_check_values() {
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    assert_eq!(crc32(b""), 0);
    assert_eq!(crc32(b"a"), 0xE8B7_BE43);
    assert_eq!(
        crc32(b"The quick brown fox jumps over the lazy dog"),
        0x414F_A339
    );
    assert_eq!(crc32(&[0u8; 32]), 0x190A_55AD);
    assert_eq!(crc32(&[0xFFu8; 32]), 0xFF6C_AB0B);
}

#[test]
fn crc_over_whole_frame_is_the_residue() {
    assert_eq!(crc32(&encode_nav(S, 7, &ordinary_nav())), CRC32_RESIDUE);
    assert_eq!(crc32(&encode_cmd(S, 7, &ordinary_cmd())), CRC32_RESIDUE);
    let mut data = b"123456789".to_vec();
    data.extend_from_slice(&crc32(b"123456789").to_le_bytes());
    assert_eq!(crc32(&data), CRC32_RESIDUE);
}

// ---------------------------------------------------------------- layout

#[test]
fn frame_lengths() {
    assert_eq!(NAV_FRAME_LEN, 100);
    assert_eq!(CMD_FRAME_LEN, 128);
    assert_eq!(encode_nav(S, 0, &ordinary_nav()).len(), NAV_FRAME_LEN);
    assert_eq!(encode_cmd(S, 0, &ordinary_cmd()).len(), CMD_FRAME_LEN);
}

fn at<const N: usize>(f: &[u8], off: usize) -> [u8; N] {
    f[off..off + N].try_into().unwrap()
}

/// The byte layout tables of the module docs, offset by offset.
#[test]
fn nav_layout_matches_docs() {
    let n = ordinary_nav();
    let f = encode_nav(S, 0xA1B2_C3D4, &n);
    assert_eq!(&f[0..2], b"SG");
    assert_eq!(f[2], 3);
    assert_eq!(f[3], b'N');
    assert_eq!(at::<4>(&f, 4), 0xA1B2_C3D4u32.to_le_bytes());
    assert_eq!(at::<8>(&f, 8), S.to_le_bytes());
    assert_eq!(at::<8>(&f, 16), n.tick.to_le_bytes());
    let fields = [
        n.speed_m_s,
        n.gamma_rad,
        n.altitude_m,
        n.range_m,
        n.mass_kg,
        n.mach,
        n.q_pa,
        n.static_pressure_pa,
        n.density_scale_height_m,
    ];
    for (i, v) in fields.iter().enumerate() {
        assert_eq!(
            at::<8>(&f, 24 + 8 * i),
            v.to_bits().to_le_bytes(),
            "field {i}"
        );
    }
    assert_eq!(at::<4>(&f, 96), crc32(&f[..96]).to_le_bytes());
}

#[test]
fn cmd_layout_matches_docs() {
    let c = cmd_from(
        0x0102_0304_0506_0708,
        Phase::PullUp,
        true,
        0xDEAD_BEEF,
        0x1122_3344,
        0x5A,
        [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0],
    );
    let f = encode_cmd(S, 9, &c);
    assert_eq!(&f[0..2], b"SG");
    assert_eq!(f[2], 3);
    assert_eq!(f[3], b'C');
    assert_eq!(at::<4>(&f, 4), 9u32.to_le_bytes());
    assert_eq!(at::<8>(&f, 8), S.to_le_bytes());
    assert_eq!(at::<8>(&f, 16), c.tick.to_le_bytes());
    let t = &c.telemetry;
    let fields = [
        (24, c.alpha_rad),
        (32, c.turboramjet_throttle),
        (40, c.ramscramjet_throttle),
        (48, t.gamma_dot_cmd_rad_s),
        (56, t.v_dot_cmd_m_s2),
        (64, t.q_dot_cmd_pa_s),
        (72, t.ab_thrust_est_n),
        (80, t.rocket_thrust_est_n),
        (88, t.apogee_altitude_m),
        (96, t.pitch_rad),
        (104, c.time_tag_periods),
    ];
    for (off, v) in fields {
        assert_eq!(at::<8>(&f, off), v.to_bits().to_le_bytes(), "offset {off}");
    }
    assert_eq!(at::<4>(&f, 112), 0xDEAD_BEEFu32.to_le_bytes());
    assert_eq!(at::<4>(&f, 116), 0x1122_3344u32.to_le_bytes());
    assert_eq!(f[120], 3);
    assert_eq!(f[121], 1);
    assert_eq!(f[122], 0x5A);
    assert_eq!(f[123], 0);
    assert_eq!(at::<4>(&f, 124), crc32(&f[..124]).to_le_bytes());
}

// ---------------------------------------------------------------- round trips

#[test]
fn nav_round_trip_ordinary() {
    let n = ordinary_nav();
    for seq in [0, 1, 0x8000_0000, u32::MAX] {
        let (s, d) = decode_nav(&encode_nav(S, seq, &n), S).unwrap();
        assert_eq!(s, seq);
        assert_eq!(d, n);
        assert_eq!(nav_bits(&d), nav_bits(&n));
    }
}

#[test]
fn cmd_round_trip_ordinary() {
    let c = ordinary_cmd();
    for seq in [0, 1, 0x8000_0000, u32::MAX] {
        let (s, d) = decode_cmd(&encode_cmd(S, seq, &c), S).unwrap();
        assert_eq!(s, seq);
        assert_eq!(d, c);
        assert_eq!(cmd_bits(&d), cmd_bits(&c));
    }
}

#[test]
fn nav_round_trip_special_values_bit_exact() {
    for (k, &tick) in TICKS.iter().enumerate() {
        // every special pattern in every f64 field (rotated so each field sees each pattern)
        for r in 0..SPECIAL.len() {
            let mut b = [0u64; 10];
            b[0] = tick;
            for (i, slot) in b.iter_mut().enumerate().skip(1) {
                *slot = SPECIAL[(i + r + k) % SPECIAL.len()];
            }
            let n = nav_from_bits(b);
            let (s, d) = decode_nav(&encode_nav(S, r as u32, &n), S).unwrap();
            assert_eq!(s, r as u32);
            assert_eq!(nav_bits(&d), b);
        }
    }
}

#[test]
fn cmd_round_trip_special_values_bit_exact() {
    let phases = [
        Phase::InitialAscent,
        Phase::Cruise,
        Phase::PullUp,
        Phase::OrbitInsertion,
        Phase::Coast,
    ];
    for (k, &tick) in TICKS.iter().enumerate() {
        for r in 0..SPECIAL.len() {
            let mut f = [0.0f64; 10];
            for (i, slot) in f.iter_mut().enumerate() {
                *slot = f64::from_bits(SPECIAL[(i + r + k) % SPECIAL.len()]);
            }
            let c = cmd_from(
                tick,
                phases[(r + k) % phases.len()],
                r % 2 == 0,
                [0, u32::MAX, 0x8000_0001][r % 3],
                [0, u32::MAX, 17][k % 3],
                [0, 5, u8::MAX][r % 3],
                f,
            );
            let (s, d) = decode_cmd(&encode_cmd(S, u32::MAX - r as u32, &c), S).unwrap();
            assert_eq!(s, u32::MAX - r as u32);
            assert_eq!(cmd_bits(&d), cmd_bits(&c));
        }
    }
}

#[test]
fn negative_zero_and_infinities_keep_their_sign() {
    let mut n = ordinary_nav();
    n.gamma_rad = -0.0;
    n.speed_m_s = f64::INFINITY;
    n.altitude_m = f64::NEG_INFINITY;
    let (_, d) = decode_nav(&encode_nav(S, 1, &n), S).unwrap();
    assert!(d.gamma_rad == 0.0 && d.gamma_rad.is_sign_negative());
    assert_eq!(d.speed_m_s, f64::INFINITY);
    assert_eq!(d.altitude_m, f64::NEG_INFINITY);
    let mut c = ordinary_cmd();
    c.alpha_rad = -0.0;
    c.telemetry.apogee_altitude_m = f64::INFINITY;
    c.telemetry.pitch_rad = f64::NEG_INFINITY;
    let (_, d) = decode_cmd(&encode_cmd(S, 1, &c), S).unwrap();
    assert!(d.alpha_rad == 0.0 && d.alpha_rad.is_sign_negative());
    assert_eq!(d.telemetry.apogee_altitude_m, f64::INFINITY);
    assert_eq!(d.telemetry.pitch_rad, f64::NEG_INFINITY);
}

/// Whole loop as the HIL rig runs it: NAV over the link, one kernel step, CMD back over the link.
#[test]
fn kernel_step_through_the_link() {
    let config = crate::reference::config();
    let mut g = crate::Guidance::with_reference_tables(config).unwrap();
    let mut n = ordinary_nav();
    for seq in 0..5u32 {
        n.tick = u64::from(seq) + 1;
        let (rs, rn) = decode_nav(&encode_nav(S, seq, &n), S).unwrap();
        assert_eq!(rs, seq);
        let direct = g.clone().step(&n);
        let cmd = g.step(&rn);
        assert_eq!(cmd_bits(&cmd), cmd_bits(&direct));
        let (cs, rc) = decode_cmd(&encode_cmd(S, rs, &cmd), S).unwrap();
        assert_eq!(cs, seq);
        assert_eq!(cmd_bits(&rc), cmd_bits(&cmd));
    }
}

proptest! {
    #[test]
    fn nav_round_trip_any_bits(seq in any::<u32>(), b in any::<[u64; 10]>()) {
        let (s, d) = decode_nav(&encode_nav(S, seq, &nav_from_bits(b)), S).unwrap();
        prop_assert_eq!(s, seq);
        prop_assert_eq!(nav_bits(&d), b);
    }

    #[test]
    fn cmd_round_trip_any_bits(
        seq in any::<u32>(),
        tick in any::<u64>(),
        code in 1u8..=5,
        rocket_on in any::<bool>(),
        faults in any::<u32>(),
        iters in any::<u32>(),
        status in any::<u8>(),
        f in any::<[u64; 10]>(),
    ) {
        let c = cmd_from(tick, Phase::from_code(code).unwrap(), rocket_on, faults, iters, status, f.map(f64::from_bits));
        let (s, d) = decode_cmd(&encode_cmd(S, seq, &c), S).unwrap();
        prop_assert_eq!(s, seq);
        prop_assert_eq!(cmd_bits(&d), cmd_bits(&c));
    }

    #[test]
    fn decoders_are_total_on_arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        let _ = decode_nav(&bytes, S);
        let _ = decode_cmd(&bytes, S);
    }
}

// ---------------------------------------------------------------- error detection

#[test]
fn every_single_bit_flip_of_a_nav_frame_is_detected() {
    let f = encode_nav(S, 0x0BAD_F00D, &ordinary_nav());
    for bit in 0..NAV_FRAME_LEN * 8 {
        let e = decode_nav(&flip(&f, bit), S);
        assert!(matches!(e, Err(LinkError::Crc { .. })), "bit {bit}: {e:?}");
    }
    // and with special values in the payload
    let f = encode_nav(
        S,
        u32::MAX,
        &nav_from_bits([
            u64::MAX,
            SPECIAL[1],
            SPECIAL[2],
            SPECIAL[6],
            0,
            1,
            2,
            3,
            4,
            5,
        ]),
    );
    for bit in 0..NAV_FRAME_LEN * 8 {
        assert!(
            matches!(decode_nav(&flip(&f, bit), S), Err(LinkError::Crc { .. })),
            "bit {bit}"
        );
    }
}

#[test]
fn every_single_bit_flip_of_a_cmd_frame_is_detected() {
    let f = encode_cmd(S, 0x0BAD_F00D, &ordinary_cmd());
    for bit in 0..CMD_FRAME_LEN * 8 {
        let e = decode_cmd(&flip(&f, bit), S);
        assert!(matches!(e, Err(LinkError::Crc { .. })), "bit {bit}: {e:?}");
    }
    let mut c = ordinary_cmd();
    c.rocket_on = true;
    c.phase = Phase::Coast;
    c.alpha_rad = f64::NAN;
    let f = encode_cmd(S, 0, &c);
    for bit in 0..CMD_FRAME_LEN * 8 {
        assert!(
            matches!(decode_cmd(&flip(&f, bit), S), Err(LinkError::Crc { .. })),
            "bit {bit}"
        );
    }
}

/// Syndrome of flipping bit `bit` (transmission order: byte by byte, LSB first) in a frame of
/// `len` bytes: the change it makes to the whole-frame CRC. By linearity, an error pattern is
/// undetected iff the XOR of the syndromes of its bits is 0.
fn syndromes(len: usize) -> Vec<u32> {
    let mut frame = vec![0u8; len];
    frame[..len - 4]
        .iter_mut()
        .enumerate()
        .for_each(|(i, b)| *b = (i * 37 + 11) as u8);
    let crc = crc32(&frame[..len - 4]);
    frame[len - 4..].copy_from_slice(&crc.to_le_bytes());
    let base = crc32(&frame); // CRC32_RESIDUE for this polynomial
    (0..len * 8)
        .map(|bit| crc32(&flip(&frame, bit)) ^ base)
        .collect()
}

/// Exhaustive proof that every error of 1, 2, 3 or 4 flipped bits anywhere in a frame of
/// `len` bytes (CRC field included) is detected, i.e. Hamming distance ≥ 5.
fn assert_hamming_distance_at_least_5(len: usize) {
    let s = syndromes(len);
    // linearity spot check: a 3-bit error's syndrome is the XOR of the single-bit ones
    let mut frame = vec![0u8; len];
    frame[..len - 4]
        .iter_mut()
        .enumerate()
        .for_each(|(i, b)| *b = (i * 37 + 11) as u8);
    let crc = crc32(&frame[..len - 4]);
    frame[len - 4..].copy_from_slice(&crc.to_le_bytes());
    let e = flip(&flip(&flip(&frame, 3), 200), len * 8 - 1);
    assert_eq!(crc32(&e) ^ crc32(&frame), s[3] ^ s[200] ^ s[len * 8 - 1]);
    assert_syndromes_detect_up_to_4_bits(&s, &format!("a {len}-byte frame"));
}

/// Given the single-bit error syndromes `s` of a frame (CRC of the flipped frame XOR the CRC of
/// the frame), asserts that every error of 1 to 4 flipped bits is detected: by linearity a
/// pattern passes the check iff the XOR of its bits' syndromes is 0, so the syndromes must be
/// non-zero (1 bit) and pairwise distinct (2 bits), no pair may XOR to a single (3 bits) and no
/// two pairs may XOR alike (4 bits). Shared by the NAV/CMD and the control-frame tests.
pub(super) fn assert_syndromes_detect_up_to_4_bits(s: &[u32], what: &str) {
    assert!(
        s.iter().all(|&x| x != 0),
        "undetected 1-bit error in {what}"
    );
    let mut singles = s.to_vec();
    singles.sort_unstable();
    assert!(
        singles.windows(2).all(|w| w[0] != w[1]),
        "undetected 2-bit error in {what}"
    );
    let mut pairs = Vec::with_capacity(s.len() * (s.len() - 1) / 2);
    for i in 0..s.len() {
        for j in i + 1..s.len() {
            let x = s[i] ^ s[j];
            assert!(
                singles.binary_search(&x).is_err(),
                "undetected 3-bit error in {what}"
            );
            pairs.push(x);
        }
    }
    pairs.sort_unstable();
    assert!(
        pairs.windows(2).all(|w| w[0] != w[1]),
        "undetected 4-bit error in {what}"
    );
}

#[test]
fn all_errors_up_to_4_bits_are_detected_nav() {
    assert_hamming_distance_at_least_5(NAV_FRAME_LEN);
}

#[test]
fn all_errors_up_to_4_bits_are_detected_cmd() {
    assert_hamming_distance_at_least_5(CMD_FRAME_LEN);
}

/// Exhaustive proof that every burst of up to 32 bits (in transmission order) is detected: for
/// every window of 32 consecutive bit positions, the 32 syndromes are linearly independent over
/// GF(2), so no non-zero error pattern confined to the window has syndrome 0.
fn assert_bursts_up_to_32_detected(len: usize) {
    let s = syndromes(len);
    for start in 0..=s.len() - 32 {
        let mut basis = [0u32; 32]; // basis[b] has leading bit b
        for &v in &s[start..start + 32] {
            let mut x = v;
            while x != 0 {
                let top = 31 - x.leading_zeros() as usize;
                if basis[top] == 0 {
                    basis[top] = x;
                    break;
                }
                x ^= basis[top];
            }
            assert_ne!(
                x, 0,
                "undetected burst ≤ 32 bits at bit {start} of a {len}-byte frame"
            );
        }
    }
}

#[test]
fn all_bursts_up_to_32_bits_are_detected() {
    assert_bursts_up_to_32_detected(NAV_FRAME_LEN);
    assert_bursts_up_to_32_detected(CMD_FRAME_LEN);
}

#[test]
fn byte_errors_and_garbage_frames_are_detected() {
    let f = encode_cmd(S, 3, &ordinary_cmd());
    for i in 0..CMD_FRAME_LEN {
        for v in [0x00u8, 0xFF, 0x55] {
            let mut g = f.to_vec();
            if g[i] == v {
                continue;
            }
            g[i] = v;
            assert!(matches!(decode_cmd(&g, S), Err(LinkError::Crc { .. })));
        }
    }
    assert!(matches!(
        decode_nav(&[0u8; NAV_FRAME_LEN], S),
        Err(LinkError::Crc { .. })
    ));
    assert!(matches!(
        decode_cmd(&[0xFFu8; CMD_FRAME_LEN], S),
        Err(LinkError::Crc { .. })
    ));
}

// ---------------------------------------------------------------- error variants

fn resealed(mut f: Vec<u8>, edit: impl FnOnce(&mut [u8])) -> Vec<u8> {
    edit(&mut f);
    seal(&mut f);
    f
}

#[test]
fn wrong_length_is_reported() {
    let n = encode_nav(S, 1, &ordinary_nav());
    let c = encode_cmd(S, 1, &ordinary_cmd());
    assert_eq!(
        decode_nav(&[], S),
        Err(LinkError::Length {
            expected: 100,
            found: 0
        })
    );
    assert_eq!(
        decode_nav(&n[..99], S),
        Err(LinkError::Length {
            expected: 100,
            found: 99
        })
    );
    let mut long = n.to_vec();
    long.push(0);
    assert_eq!(
        decode_nav(&long, S),
        Err(LinkError::Length {
            expected: 100,
            found: 101
        })
    );
    assert_eq!(
        decode_cmd(&c[..127], S),
        Err(LinkError::Length {
            expected: 128,
            found: 127
        })
    );
    // the kinds differ in length: a NAV frame fed to decode_cmd is a length error, and back
    assert_eq!(
        decode_cmd(&n, S),
        Err(LinkError::Length {
            expected: 128,
            found: 100
        })
    );
    assert_eq!(
        decode_nav(&c, S),
        Err(LinkError::Length {
            expected: 100,
            found: 128
        })
    );
}

#[test]
fn crc_error_reports_computed_and_carried_values() {
    let f = encode_nav(S, 1, &ordinary_nav());
    let mut g = f.to_vec();
    g[20] ^= 0x10;
    let computed = crc32(&g[..96]);
    let carried = u32::from_le_bytes(g[96..100].try_into().unwrap());
    assert_ne!(computed, carried);
    assert_eq!(
        decode_nav(&g, S),
        Err(LinkError::Crc {
            expected: computed,
            found: carried
        })
    );
}

#[test]
fn wrong_magic_is_reported() {
    let f = resealed(encode_nav(S, 1, &ordinary_nav()).to_vec(), |f| f[0] = b'X');
    assert_eq!(decode_nav(&f, S), Err(LinkError::Magic));
    let f = resealed(encode_cmd(S, 1, &ordinary_cmd()).to_vec(), |f| f[1] = b'g');
    assert_eq!(decode_cmd(&f, S), Err(LinkError::Magic));
}

#[test]
fn wrong_version_is_reported() {
    for v in [0u8, 1, 2, 0xFF] {
        let f = resealed(encode_nav(S, 1, &ordinary_nav()).to_vec(), |f| f[2] = v);
        assert_eq!(decode_nav(&f, S), Err(LinkError::Version { found: v }));
        let f = resealed(encode_cmd(S, 1, &ordinary_cmd()).to_vec(), |f| f[2] = v);
        assert_eq!(decode_cmd(&f, S), Err(LinkError::Version { found: v }));
    }
}

#[test]
fn wrong_kind_is_reported() {
    // a CMD-length frame labelled NAV, and a NAV-length frame labelled CMD
    let f = resealed(encode_cmd(S, 1, &ordinary_cmd()).to_vec(), |f| {
        f[3] = KIND_NAV
    });
    assert_eq!(decode_cmd(&f, S), Err(LinkError::Kind { found: KIND_NAV }));
    let f = resealed(encode_nav(S, 1, &ordinary_nav()).to_vec(), |f| {
        f[3] = KIND_CMD
    });
    assert_eq!(decode_nav(&f, S), Err(LinkError::Kind { found: KIND_CMD }));
    // NAV payload padded to CMD length, correctly sealed: still a NAV frame, so Kind
    let mut n = encode_nav(S, 1, &ordinary_nav()).to_vec();
    n.resize(CMD_FRAME_LEN, 0);
    let f = resealed(n, |_| {});
    assert_eq!(decode_cmd(&f, S), Err(LinkError::Kind { found: KIND_NAV }));
    let f = resealed(encode_nav(S, 1, &ordinary_nav()).to_vec(), |f| f[3] = 0);
    assert_eq!(decode_nav(&f, S), Err(LinkError::Kind { found: 0 }));
}

#[test]
fn bad_phase_code_with_valid_crc_is_a_field_error() {
    for code in [0u8, 6, 0x80, 0xFF] {
        let f = resealed(encode_cmd(S, 1, &ordinary_cmd()).to_vec(), |f| {
            f[120] = code
        });
        assert_eq!(crc32(&f), CRC32_RESIDUE);
        assert_eq!(decode_cmd(&f, S), Err(LinkError::Field));
    }
    for code in 1u8..=5 {
        let f = resealed(encode_cmd(S, 1, &ordinary_cmd()).to_vec(), |f| {
            f[120] = code
        });
        assert_eq!(
            decode_cmd(&f, S).unwrap().1.phase,
            Phase::from_code(code).unwrap()
        );
    }
}

#[test]
fn bad_bool_and_reserved_bytes_are_field_errors() {
    for b in [2u8, 0x80, 0xFF] {
        let f = resealed(encode_cmd(S, 1, &ordinary_cmd()).to_vec(), |f| f[121] = b);
        assert_eq!(decode_cmd(&f, S), Err(LinkError::Field));
        let f = resealed(encode_cmd(S, 1, &ordinary_cmd()).to_vec(), |f| f[123] = b);
        assert_eq!(decode_cmd(&f, S), Err(LinkError::Field));
    }
}

#[test]
fn checks_run_in_the_documented_order() {
    // bad magic, version, kind and phase with a bad CRC: the CRC is reported
    let mut f = encode_cmd(S, 1, &ordinary_cmd()).to_vec();
    f[0] = 0;
    f[2] = 9;
    f[3] = 0;
    f[8] ^= 1;
    f[120] = 0;
    assert!(matches!(decode_cmd(&f, S), Err(LinkError::Crc { .. })));
    // resealed: magic before version before kind before fields
    let f = resealed(f, |_| {});
    assert_eq!(decode_cmd(&f, S), Err(LinkError::Magic));
    let f = resealed(f, |f| f[0..2].copy_from_slice(b"SG"));
    assert_eq!(decode_cmd(&f, S), Err(LinkError::Version { found: 9 }));
    let f = resealed(f, |f| f[2] = PROTOCOL_VERSION);
    assert_eq!(decode_cmd(&f, S), Err(LinkError::Kind { found: 0 }));
    let f = resealed(f, |f| f[3] = KIND_CMD);
    assert_eq!(
        decode_cmd(&f, S),
        Err(LinkError::Session {
            expected: S,
            found: S ^ 1
        })
    );
    let f = resealed(f, |f| f[8] ^= 1);
    assert_eq!(decode_cmd(&f, S), Err(LinkError::Field));
    // wrong length wins over everything
    assert!(matches!(
        decode_cmd(&f[..100], S),
        Err(LinkError::Length { .. })
    ));
}

#[test]
fn errors_display() {
    let all = [
        LinkError::Length {
            expected: 100,
            found: 3,
        },
        LinkError::Magic,
        LinkError::Version { found: 7 },
        LinkError::Kind { found: 0x43 },
        LinkError::Crc {
            expected: 0xCBF4_3926,
            found: 1,
        },
        LinkError::Session {
            expected: 1,
            found: 2,
        },
        LinkError::Field,
    ];
    let texts: Vec<String> = all.iter().map(|e| e.to_string()).collect();
    assert!(texts.iter().all(|t| !t.is_empty()));
    assert!(texts[0].contains("100") && texts[0].contains('3'));
    assert!(texts[2].contains('7'));
    assert!(texts[3].contains("0x43"));
    assert!(texts[4].contains("0xCBF43926") && texts[4].contains("0x00000001"));
    let mut unique: Vec<&String> = texts.iter().collect();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), all.len());
}
