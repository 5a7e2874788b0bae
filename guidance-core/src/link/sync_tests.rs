//! Tests of the resynchronizing stream scanner: stray bytes, garbage runs, truncated and
//! corrupted frames, false sync words, byte-at-a-time delivery.

use super::*;

const S: u64 = 0x5E55_1011_C0DE_0001;

fn nav(tick: u64) -> NavInput {
    NavInput {
        tick,
        speed_m_s: 1000.0 + tick as f64,
        gamma_rad: 0.01,
        altitude_m: 20_000.0,
        range_m: 1.0e5,
        mass_kg: 2.0e5,
        mach: 4.0,
        q_pa: 5.0e4,
        static_pressure_pa: 5.0e3,
        density_scale_height_m: 7000.0,
    }
}

/// Feed `stream` in chunks of `chunk` bytes; the frames found (as byte vectors) and the bytes
/// skipped.
fn run(stream: &[u8], chunk: usize) -> (Vec<Vec<u8>>, usize) {
    let mut sc = FrameScanner::new();
    let mut out = [0u8; MAX_FRAME_LEN];
    let (mut frames, mut skipped) = (Vec::new(), 0);
    for piece in stream.chunks(chunk) {
        let mut rest = piece;
        while !rest.is_empty() {
            let n = sc.push(rest);
            rest = &rest[n..];
            loop {
                match sc.scan(&mut out) {
                    Scan::Frame(n) => frames.push(out[..n].to_vec()),
                    Scan::Skipped(n) => skipped += n,
                    Scan::NeedMore => break,
                }
            }
        }
    }
    (frames, skipped + sc.buffered())
}

/// Tiny deterministic generator for the garbage.
fn lcg(state: &mut u64) -> u8 {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    (*state >> 56) as u8
}

#[test]
fn clean_stream_is_split_into_its_frames_whatever_the_chunking() {
    let mut stream = Vec::new();
    let mut want = Vec::new();
    for i in 0..20u32 {
        let f = encode_nav(S, i + 1, &nav(u64::from(i)));
        stream.extend_from_slice(&f);
        want.push(f.to_vec());
    }
    stream.extend_from_slice(&encode_bye(S, 0));
    want.push(encode_bye(S, 0).to_vec());
    for chunk in [1, 3, 7, 99, 100, 101, 1000] {
        let (frames, skipped) = run(&stream, chunk);
        assert_eq!(frames, want, "chunk {chunk}");
        assert_eq!(skipped, 0);
    }
}

#[test]
fn a_stray_byte_costs_nothing_and_garbage_runs_cost_only_themselves() {
    // 200 frames, each preceded by 0..=150 garbage bytes (one stray byte for the first)
    let mut rng = 7u64;
    let mut stream = vec![0x55u8];
    let mut garbage = 1usize;
    for i in 0..200u32 {
        if i > 0 {
            let n = usize::from(lcg(&mut rng)) % 151;
            for _ in 0..n {
                stream.push(lcg(&mut rng));
            }
            garbage += n;
        }
        stream.extend_from_slice(&encode_nav(S, i + 1, &nav(u64::from(i))));
    }
    for chunk in [1, 64, 4096] {
        let (frames, skipped) = run(&stream, chunk);
        assert_eq!(frames.len(), 200, "chunk {chunk}");
        for (i, f) in frames.iter().enumerate() {
            assert_eq!(decode_nav(f, S).map(|(s, _)| s), Ok(i as u32 + 1));
        }
        assert_eq!(skipped, garbage);
    }
}

#[test]
fn corrupted_truncated_and_false_sync_frames_do_not_hide_the_next_one() {
    let good = encode_nav(S, 2, &nav(2));
    let mut bad = encode_nav(S, 1, &nav(1));
    bad[40] ^= 0x04;
    let mut stream = bad.to_vec(); // corrupted: skipped whole
    stream.extend_from_slice(&good[..50]); // truncated
    stream.extend_from_slice(&[b'S', b'G', PROTOCOL_VERSION, KIND_NAV, 9, 9]); // false sync
    stream.extend_from_slice(&good);
    stream.extend_from_slice(&good[..3]); // a sync word at the end: still waiting
    let (frames, skipped) = run(&stream, 13);
    assert_eq!(frames, vec![good.to_vec()]);
    assert_eq!(skipped, NAV_FRAME_LEN + 50 + 6 + 3);
}

#[test]
fn every_single_bit_flip_of_a_frame_in_a_stream_is_skipped_and_the_next_found() {
    let next = encode_welcome(S, 8);
    let prev = encode_stats(S, 7, &NodeStats::default());
    for bit in 0..CMD_FRAME_LEN * 8 {
        let mut f = prev.to_vec();
        f[bit / 8] ^= 1 << (bit % 8);
        f.extend_from_slice(&next);
        let (frames, skipped) = run(&f, 4096);
        assert_eq!(frames, vec![next.to_vec()], "bit {bit}");
        assert_eq!(skipped, CMD_FRAME_LEN, "bit {bit}");
    }
}

#[test]
fn version_1_frames_are_not_frames() {
    // an old 92-byte NAV frame: magic, version 1
    let mut old = vec![0u8; 92];
    old[..4].copy_from_slice(&[b'S', b'G', 1, b'N']);
    let c = crc32(&old[..88]);
    old[88..].copy_from_slice(&c.to_le_bytes());
    let (frames, skipped) = run(&old, 92);
    assert!(frames.is_empty());
    assert_eq!(skipped, 92);
    assert_eq!(frame_len(0), None);
    assert_eq!(frame_len(KIND_HELLO), Some(NAV_FRAME_LEN));
    assert_eq!(frame_len(KIND_WELCOME), Some(CMD_FRAME_LEN));
}
