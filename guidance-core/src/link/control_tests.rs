//! Tests of the BYE / STATS control frames: wire layout pinned against a hand-built frame,
//! round trips, cross-kind rejection and error detection.

use super::tests::assert_syndromes_detect_up_to_4_bits;
use super::*;

/// Session nonce of the test frames.
const S: u64 = 0x5E55_1011_C0DE_0001;

fn stats() -> NodeStats {
    NodeStats {
        steps: 21_384,
        step_min_ns: 1_200,
        step_median_ns: 2_500,
        step_p99_ns: 9_000,
        step_max_ns: u64::MAX,
        overruns: 3,
        budget_ns: 1_000_000,
        corrupt_frames: 17,
        stale_frames: 0x0123_4567_89AB_CDEF,
        foreign_frames: 5,
        step_mean_ns: 4_321,
        stack_high_water_bytes: 2_088,
    }
}

fn flip(f: &[u8], bit: usize) -> Vec<u8> {
    let mut g = f.to_vec();
    g[bit / 8] ^= 1 << (bit % 8);
    g
}

fn resealed(mut f: Vec<u8>, edit: impl FnOnce(&mut [u8])) -> Vec<u8> {
    edit(&mut f);
    seal(&mut f);
    f
}

/// The layout the HIL harness used before these frames moved here, built by hand: "SG",
/// version, kind, zero sequence number, `u64` LE fields from offset 8, zeros, CRC-32 LE.
fn legacy(kind: u8, len: usize, body: &[u64]) -> Vec<u8> {
    let mut f = vec![0u8; len];
    f[0..2].copy_from_slice(b"SG");
    f[2] = 3;
    f[3] = kind;
    f[8..16].copy_from_slice(&S.to_le_bytes());
    for (i, v) in body.iter().enumerate() {
        f[16 + 8 * i..24 + 8 * i].copy_from_slice(&v.to_le_bytes());
    }
    let crc = crc32(&f[..len - 4]);
    f[len - 4..].copy_from_slice(&crc.to_le_bytes());
    f
}

#[test]
fn bye_round_trip_and_wire_layout() {
    for seq in [0u32, 1, 0xDEAD_BEEF, u32::MAX] {
        let f = encode_bye(S, seq);
        assert_eq!(f.len(), BYE_FRAME_LEN);
        assert_eq!(crc32(&f), CRC32_RESIDUE);
        assert_eq!(decode_bye(&f, S), Ok(seq));
    }
    assert_eq!(
        encode_bye(S, 0).to_vec(),
        legacy(KIND_BYE, NAV_FRAME_LEN, &[])
    );
}

#[test]
fn stats_round_trip_and_wire_layout() {
    let s = stats();
    for seq in [0u32, 7, u32::MAX] {
        let f = encode_stats(S, seq, &s);
        assert_eq!(f.len(), STATS_FRAME_LEN);
        assert_eq!(crc32(&f), CRC32_RESIDUE);
        assert_eq!(decode_stats(&f, S), Ok((seq, s)));
    }
    let body = [
        s.steps,
        s.step_min_ns,
        s.step_median_ns,
        s.step_p99_ns,
        s.step_max_ns,
        s.overruns,
        s.budget_ns,
        s.corrupt_frames,
        s.stale_frames,
        s.foreign_frames,
        s.step_mean_ns,
        s.stack_high_water_bytes,
    ];
    assert_eq!(
        encode_stats(S, 0, &s).to_vec(),
        legacy(KIND_STATS, CMD_FRAME_LEN, &body)
    );
    let z = NodeStats::default();
    assert_eq!(decode_stats(&encode_stats(S, 0, &z), S), Ok((0, z)));
}

#[test]
fn control_frames_never_pass_as_data_frames_or_each_other() {
    let bye = encode_bye(S, 0);
    let st = encode_stats(S, 0, &stats());
    assert_eq!(
        decode_nav(&bye, S).map(|_| ()),
        Err(LinkError::Kind { found: KIND_BYE })
    );
    assert_eq!(
        decode_cmd(&st, S).map(|_| ()),
        Err(LinkError::Kind { found: KIND_STATS })
    );
    let nav = encode_nav(
        S,
        1,
        &NavInput {
            tick: 1,
            speed_m_s: 0.0,
            gamma_rad: 0.0,
            altitude_m: 0.0,
            range_m: 0.0,
            mass_kg: 0.0,
            mach: 0.0,
            q_pa: 0.0,
            static_pressure_pa: 0.0,
            density_scale_height_m: 0.0,
        },
    );
    assert_eq!(
        decode_bye(&nav, S),
        Err(LinkError::Kind { found: KIND_NAV })
    );
    assert!(matches!(
        decode_stats(&bye, S),
        Err(LinkError::Length { .. })
    ));
    assert!(matches!(decode_bye(&st, S), Err(LinkError::Length { .. })));
}

#[test]
fn every_single_bit_flip_of_a_control_frame_is_detected() {
    let bye = encode_bye(S, 0);
    for bit in 0..BYE_FRAME_LEN * 8 {
        let e = decode_bye(&flip(&bye, bit), S);
        assert!(
            matches!(e, Err(LinkError::Crc { .. })),
            "bye bit {bit}: {e:?}"
        );
    }
    let h = encode_hello(S, 0);
    let w = encode_welcome(S, 0);
    for bit in 0..HELLO_FRAME_LEN * 8 {
        assert!(matches!(
            decode_hello(&flip(&h, bit)),
            Err(LinkError::Crc { .. })
        ));
    }
    for bit in 0..WELCOME_FRAME_LEN * 8 {
        assert!(matches!(
            decode_welcome(&flip(&w, bit), S),
            Err(LinkError::Crc { .. })
        ));
    }
    let st = encode_stats(S, 0, &stats());
    for bit in 0..STATS_FRAME_LEN * 8 {
        let e = decode_stats(&flip(&st, bit), S);
        assert!(
            matches!(e, Err(LinkError::Crc { .. })),
            "stats bit {bit}: {e:?}"
        );
    }
}

/// Every error of 1 to 4 flipped bits anywhere in `frame` (CRC field included) is detected.
fn assert_errors_up_to_4_bits_detected(frame: &[u8]) {
    let base = crc32(frame);
    let s: Vec<u32> = (0..frame.len() * 8)
        .map(|bit| crc32(&flip(frame, bit)) ^ base)
        .collect();
    assert_syndromes_detect_up_to_4_bits(&s, &format!("a {}-byte control frame", frame.len()));
}

#[test]
fn all_errors_up_to_4_bits_are_detected_in_control_frames() {
    assert_errors_up_to_4_bits_detected(&encode_bye(S, 0));
    assert_errors_up_to_4_bits_detected(&encode_stats(S, 0, &stats()));
    assert_errors_up_to_4_bits_detected(&encode_hello(S, 0));
    assert_errors_up_to_4_bits_detected(&encode_welcome(S, 0));
}

#[test]
fn control_frame_header_and_reserved_errors() {
    let f = resealed(encode_bye(S, 0).to_vec(), |f| f[0] = b'X');
    assert_eq!(decode_bye(&f, S), Err(LinkError::Magic));
    let f = resealed(encode_bye(S, 0).to_vec(), |f| f[2] = 1);
    assert_eq!(decode_bye(&f, S), Err(LinkError::Version { found: 1 }));
    for i in [16, 50, BYE_FRAME_LEN - 5] {
        let f = resealed(encode_bye(S, 0).to_vec(), |f| f[i] = 1);
        assert_eq!(decode_bye(&f, S), Err(LinkError::Field), "byte {i}");
    }
    for i in [112, 114, STATS_FRAME_LEN - 5] {
        let f = resealed(encode_stats(S, 0, &stats()).to_vec(), |f| f[i] = 0x80);
        assert_eq!(decode_stats(&f, S), Err(LinkError::Field), "byte {i}");
    }
    assert_eq!(
        decode_stats(&[0u8; 3], S),
        Err(LinkError::Length {
            expected: STATS_FRAME_LEN,
            found: 3
        })
    );
}

#[test]
fn hello_and_welcome_round_trip_and_wire_layout() {
    for seq in [0u32, 1, u32::MAX] {
        let h = encode_hello(S, seq);
        assert_eq!(h.len(), HELLO_FRAME_LEN);
        assert_eq!(crc32(&h), CRC32_RESIDUE);
        assert_eq!(decode_hello(&h), Ok((seq, S)));
        let w = encode_welcome(S, seq);
        assert_eq!(w.len(), WELCOME_FRAME_LEN);
        assert_eq!(decode_welcome(&w, S), Ok(seq));
    }
    assert_eq!(
        encode_hello(S, 0).to_vec(),
        legacy(KIND_HELLO, NAV_FRAME_LEN, &[])
    );
    assert_eq!(
        encode_welcome(S, 0).to_vec(),
        legacy(KIND_WELCOME, CMD_FRAME_LEN, &[])
    );
}

#[test]
fn session_nonce_is_checked_by_every_decoder_but_hello() {
    let other = S ^ 0x8000_0000_0000_0000;
    let wrong: Result<(), LinkError> = Err(LinkError::Session {
        expected: other,
        found: S,
    });
    assert_eq!(decode_bye(&encode_bye(S, 0), other).map(|_| ()), wrong);
    assert_eq!(
        decode_welcome(&encode_welcome(S, 0), other).map(|_| ()),
        wrong
    );
    assert_eq!(
        decode_stats(&encode_stats(S, 0, &stats()), other).map(|_| ()),
        wrong
    );
    // a zero nonce proposes no session; reserved bytes are checked
    assert_eq!(decode_hello(&encode_hello(0, 0)), Err(LinkError::Field));
    let h = resealed(encode_hello(S, 0).to_vec(), |f| f[40] = 1);
    assert_eq!(decode_hello(&h), Err(LinkError::Field));
    let w = resealed(encode_welcome(S, 0).to_vec(), |f| f[40] = 1);
    assert_eq!(decode_welcome(&w, S), Err(LinkError::Field));
    // cross-kind: a HELLO is never a NAV or a BYE, a WELCOME never a CMD or STATS
    assert_eq!(
        decode_nav(&encode_hello(S, 0), S).map(|_| ()),
        Err(LinkError::Kind { found: KIND_HELLO })
    );
    assert_eq!(
        decode_bye(&encode_hello(S, 0), S),
        Err(LinkError::Kind { found: KIND_HELLO })
    );
    assert_eq!(
        decode_cmd(&encode_welcome(S, 0), S).map(|_| ()),
        Err(LinkError::Kind {
            found: KIND_WELCOME
        })
    );
    assert_eq!(
        decode_hello(&encode_bye(S, 0)),
        Err(LinkError::Kind { found: KIND_BYE })
    );
}
