//! Hardware-in-the-loop wire protocol of one guidance step: fixed-size, little-endian,
//! CRC-protected frames bound to a session.
//!
//! The plant (simulator or hardware rig) first opens a **session**: it sends a **HELLO** frame
//! carrying a random, non-zero 64-bit nonce and the node answers with a **WELCOME** frame carrying
//! the same nonce. Every later frame of both sides carries that nonce in its header, and every
//! decoder except [`decode_hello`] takes the receiver's session nonce and rejects any other
//! ([`LinkError::Session`]). Then the plant sends a **NAV** frame carrying one [`NavInput`] per
//! guidance step; the node answers with a **CMD** frame carrying the [`Command`] that
//! [`Guidance::step`](crate::Guidance::step) returned. At the end of a run the plant sends a
//! **BYE** control frame and the node answers with a **STATS** control frame carrying its
//! [`NodeStats`]. Every frame has a fixed length given by its kind (plant → node: NAV, HELLO, BYE,
//! [`NAV_FRAME_LEN`] = 100 bytes; node → plant: CMD, WELCOME, STATS, [`CMD_FRAME_LEN`] = 128
//! bytes), and encoding or decoding a frame is a bounded, allocation-free, panic-free sequence of
//! byte copies.
//!
//! Files: this module holds the constants, [`LinkError`] and the NAV / CMD frames; `control.rs`
//! the HELLO / WELCOME / BYE / STATS frames and [`NodeStats`]; `crc.rs` the CRC-32 ([`crc32`]);
//! `codec.rs` the private byte writer / reader and the header + CRC check shared by all kinds;
//! `sync.rs` the stream scanner that resynchronizes ([`FrameScanner`]).
//!
//! # Encoding rules
//!
//! * All multi-byte integers are **little-endian**.
//! * Every `f64` is sent as its IEEE 754 bit pattern, `to_bits().to_le_bytes()`, and read back
//!   with `f64::from_bits`, so every value round-trips **bit for bit**: NaN payloads and signs,
//!   −0.0, ±∞ and subnormals included. The link does not judge values; validating them is the
//!   receiver's job (the kernel rejects non-finite navigation input; the plant range-checks
//!   commands, see `host_sim::hil`).
//! * A `bool` is one byte, `0` = false, `1` = true; any other value is rejected ([`LinkError::Field`]).
//! * A [`Phase`](crate::Phase) is one byte, its [`Phase::code`](crate::Phase::code) (1..=5); any other value is rejected
//!   ([`LinkError::Field`]).
//! * Reserved bytes are sent as `0` and a non-zero reserved byte is rejected ([`LinkError::Field`]).
//! * The session nonce is chosen by the plant (random, never 0) and sent in every frame's header.
//! * The sequence number is chosen by the sender (+1 per NAV frame, wrapping at 2³²); the link
//!   carries it and hands it back, it does not interpret it. Convention for HIL rigs: the node
//!   answers NAV frame *n* with CMD frame *n*, so the plant can match answers and detect losses;
//!   it compares sequence numbers with wrap-around arithmetic and accepts only a bounded forward
//!   step (so no value, `u32::MAX` included, can wedge it). HELLO, WELCOME, BYE and STATS carry
//!   sequence number 0.
//!
//! # Framing on a stream
//!
//! A frame starts with the **sync word** `"SG"` + version ([`SYNC`]) and its kind byte fixes its
//! length ([`frame_len`]). On a byte stream (pipe, TCP, UART) the receiver runs a
//! [`FrameScanner`]: it takes a frame only where the sync word, a known kind and a valid CRC over
//! the whole length coincide, and otherwise discards one byte and looks again. A stray byte, a
//! truncated or corrupted frame, or a run of garbage therefore costs only the frames it overlaps;
//! the next intact frame is found at its own sync word. On a datagram transport (UDP) one datagram
//! is one frame and is decoded as such.
//!
//! # Header (every frame, 16 bytes)
//!
//! | offset | size | field | unit / encoding |
//! |---:|---:|---|---|
//! | 0 | 2 | magic | ASCII `b"SG"` = `0x53 0x47` ([`MAGIC`]) |
//! | 2 | 1 | protocol version | `u8`, [`PROTOCOL_VERSION`] = 3 |
//! | 3 | 1 | kind | `u8`: [`KIND_NAV`] = `0x4E` (`'N'`), [`KIND_CMD`] = `0x43` (`'C'`), [`KIND_HELLO`] = `0x48` (`'H'`), [`KIND_WELCOME`] = `0x57` (`'W'`), [`KIND_BYE`] = `0x42` (`'B'`) or [`KIND_STATS`] = `0x53` (`'S'`) |
//! | 4 | 4 | sequence number | `u32` LE, count [-] |
//! | 8 | 8 | session nonce | `u64` LE, chosen by the plant in its HELLO, never 0 |
//!
//! Version 1 (no session field, 8-byte header, frames of 92 / 112 bytes) is no longer accepted:
//! its frames fail the sync word ([`LinkError::Version`] if decoded).
//!
//! # NAV frame (plant → guidance node), [`NAV_FRAME_LEN`] = 100 bytes
//!
//! | offset | size | field | unit / encoding |
//! |---:|---:|---|---|
//! | 0 | 16 | header | as above, kind = [`KIND_NAV`] |
//! | 16 | 8 | [`NavInput::tick`] | guidance ticks, `u64` LE |
//! | 24 | 8 | [`NavInput::speed_m_s`] | m/s, `f64` bits LE |
//! | 32 | 8 | [`NavInput::gamma_rad`] | rad, `f64` bits LE |
//! | 40 | 8 | [`NavInput::altitude_m`] | m, `f64` bits LE |
//! | 48 | 8 | [`NavInput::range_m`] | m, `f64` bits LE |
//! | 56 | 8 | [`NavInput::mass_kg`] | kg, `f64` bits LE |
//! | 64 | 8 | [`NavInput::mach`] | [-], `f64` bits LE |
//! | 72 | 8 | [`NavInput::q_pa`] | Pa, `f64` bits LE |
//! | 80 | 8 | [`NavInput::static_pressure_pa`] | Pa, `f64` bits LE |
//! | 88 | 8 | [`NavInput::density_scale_height_m`] | m, `f64` bits LE |
//! | 96 | 4 | CRC-32 of bytes 0..96 | `u32` LE |
//!
//! # CMD frame (guidance node → plant), [`CMD_FRAME_LEN`] = 128 bytes
//!
//! The payload is ordered by field size (eight-byte fields first) so that every `f64`/`u64` sits
//! at a multiple of 8 and every `u32`, the CRC included, at a multiple of 4: a receiver may
//! overlay a naturally aligned packed struct on the buffer.
//!
//! | offset | size | field | unit / encoding |
//! |---:|---:|---|---|
//! | 0 | 16 | header | as above, kind = [`KIND_CMD`] |
//! | 16 | 8 | [`Command::tick`] | guidance ticks, `u64` LE |
//! | 24 | 8 | [`Command::alpha_rad`] | rad, `f64` bits LE |
//! | 32 | 8 | [`Command::turboramjet_throttle`] | [0, 1], `f64` bits LE |
//! | 40 | 8 | [`Command::ramscramjet_throttle`] | [0, 1], `f64` bits LE |
//! | 48 | 8 | [`Telemetry::gamma_dot_cmd_rad_s`] | rad/s, `f64` bits LE |
//! | 56 | 8 | [`Telemetry::v_dot_cmd_m_s2`] | m/s², `f64` bits LE |
//! | 64 | 8 | [`Telemetry::q_dot_cmd_pa_s`] | Pa/s, `f64` bits LE |
//! | 72 | 8 | [`Telemetry::ab_thrust_est_n`] | N, `f64` bits LE |
//! | 80 | 8 | [`Telemetry::rocket_thrust_est_n`] | N, `f64` bits LE |
//! | 88 | 8 | [`Telemetry::apogee_altitude_m`] | m, `f64` bits LE |
//! | 96 | 8 | [`Telemetry::pitch_rad`] | rad, `f64` bits LE |
//! | 104 | 8 | [`Command::time_tag_periods`] | guidance periods [0, 1], `f64` bits LE |
//! | 112 | 4 | [`Command::faults`] | bit flags ([`Faults::bits`]), `u32` LE |
//! | 116 | 4 | [`Telemetry::solve_iterations`] | count, `u32` LE |
//! | 120 | 1 | [`Command::phase`] | [`Phase::code`](crate::Phase::code), `u8` 1..=5 |
//! | 121 | 1 | [`Command::rocket_on`] | `u8` 0 = off, 1 = on |
//! | 122 | 1 | [`Telemetry::solve_status`](field@Telemetry::solve_status) | [`SolveStatus::code`](crate::law::SolveStatus::code), `u8` (any value is carried) |
//! | 123 | 1 | reserved | `u8`, must be 0 |
//! | 124 | 4 | CRC-32 of bytes 0..124 | `u32` LE |
//!
//! # HELLO frame (plant → guidance node), [`HELLO_FRAME_LEN`] = 100 bytes
//!
//! Opens the session whose nonce is in the header (non-zero; [`decode_hello`] returns it). Same
//! length as a NAV frame, so it travels in the NAV stream.
//!
//! | offset | size | field | unit / encoding |
//! |---:|---:|---|---|
//! | 0 | 16 | header | as above, kind = [`KIND_HELLO`], session = the proposed nonce |
//! | 16 | 80 | reserved | must be 0 |
//! | 96 | 4 | CRC-32 of bytes 0..96 | `u32` LE |
//!
//! # WELCOME frame (guidance node → plant), [`WELCOME_FRAME_LEN`] = 128 bytes
//!
//! The node's answer to a HELLO it accepted: the session of the nonce in the header is open.
//!
//! | offset | size | field | unit / encoding |
//! |---:|---:|---|---|
//! | 0 | 16 | header | as above, kind = [`KIND_WELCOME`], session = the HELLO's nonce |
//! | 16 | 108 | reserved | must be 0 |
//! | 124 | 4 | CRC-32 of bytes 0..124 | `u32` LE |
//!
//! # BYE frame (plant → guidance node), [`BYE_FRAME_LEN`] = 100 bytes
//!
//! End of run: the node reports its statistics (a STATS frame) and exits. Same length as a NAV
//! frame, so it travels in the NAV stream; a BYE frame fed to [`decode_nav`] is
//! [`LinkError::Kind`], never a navigation input. A BYE of another session is
//! [`LinkError::Session`]: only the session's plant can end the run.
//!
//! | offset | size | field | unit / encoding |
//! |---:|---:|---|---|
//! | 0 | 16 | header | as above, kind = [`KIND_BYE`] |
//! | 16 | 80 | reserved | must be 0 |
//! | 96 | 4 | CRC-32 of bytes 0..96 | `u32` LE |
//!
//! # STATS frame (guidance node → plant), [`STATS_FRAME_LEN`] = 128 bytes
//!
//! The node's end-of-run report, [`NodeStats`]. Same length as a CMD frame, so it travels in the
//! CMD stream; a STATS frame fed to [`decode_cmd`] is [`LinkError::Kind`], never a command.
//!
//! | offset | size | field | unit / encoding |
//! |---:|---:|---|---|
//! | 0 | 16 | header | as above, kind = [`KIND_STATS`] |
//! | 16 | 8 | [`NodeStats::steps`] | count, `u64` LE |
//! | 24 | 8 | [`NodeStats::step_min_ns`] | ns, `u64` LE |
//! | 32 | 8 | [`NodeStats::step_median_ns`] | ns, `u64` LE |
//! | 40 | 8 | [`NodeStats::step_p99_ns`] | ns, `u64` LE |
//! | 48 | 8 | [`NodeStats::step_max_ns`] | ns, `u64` LE |
//! | 56 | 8 | [`NodeStats::overruns`] | count, `u64` LE |
//! | 64 | 8 | [`NodeStats::budget_ns`] | ns, `u64` LE |
//! | 72 | 8 | [`NodeStats::corrupt_frames`] | count, `u64` LE |
//! | 80 | 8 | [`NodeStats::stale_frames`] | count, `u64` LE |
//! | 88 | 8 | [`NodeStats::foreign_frames`] | count, `u64` LE |
//! | 96 | 8 | [`NodeStats::step_mean_ns`] | ns, `u64` LE |
//! | 104 | 8 | [`NodeStats::stack_high_water_bytes`] | bytes, `u64` LE (0: not measured) |
//! | 112 | 12 | reserved | must be 0 |
//! | 124 | 4 | CRC-32 of bytes 0..124 | `u32` LE |
//!
//! # CRC
//!
//! [`crc32`] is the CRC-32 of ISO 3309 / ITU-T V.42 / IEEE 802.3 (Ethernet FCS), the one zlib,
//! gzip and PNG use (catalogue name CRC-32/ISO-HDLC): generator polynomial
//! G(x) = x³² + x²⁶ + x²³ + x²² + x¹⁶ + x¹² + x¹¹ + x¹⁰ + x⁸ + x⁷ + x⁵ + x⁴ + x² + x + 1
//! (`0x04C11DB7`, `0xEDB88320` bit-reversed), input and output reflected (each byte is processed
//! least-significant bit first), initial value `0xFFFFFFFF`, final XOR `0xFFFFFFFF`. Check value:
//! `crc32(b"123456789") == 0xCBF43926`. It covers every byte of the frame before the CRC field and
//! is stored little-endian, so the CRC over a whole valid frame (CRC field included) is the
//! constant residue [`CRC32_RESIDUE`] = `0x2144DF1C`.
//!
//! **Why every single-bit error is detected.** For a fixed frame length the CRC is affine in the
//! message, so a received frame `f ⊕ e` passes the check exactly when the error polynomial E(x)
//! (the flipped bits, CRC field included, in transmission order) is a multiple of G(x); the initial
//! value and final XOR cancel out. A burst of length b ≤ 32 is E(x) = xⁱ·B(x) with B(0) = 1 and
//! deg B = b − 1 < 32: G(x) has a non-zero constant term, so it shares no factor with xⁱ, and it has
//! degree 32, so it cannot divide the non-zero B(x) of lower degree. Hence CRC-32 detects **every
//! burst error of up to 32 bits**, and a single flipped bit (a burst of length 1, E(x) = xⁱ) is
//! always detected, wherever it falls — header, payload or the CRC itself. Bytes are reflected
//! (LSB first), which matches the bit order of a UART, so a burst on the serial line is a burst of
//! the polynomial. Beyond bursts, for data words up to 2974 bits (the NAV and CMD data words are
//! 768 and 928 bits) this polynomial has Hamming distance 5 (Koopman, "32-Bit Cyclic Redundancy
//! Codes for Internet Applications", DSN 2002): every error of 1 to 4 flipped bits is detected; the
//! tests of this module verify this, and the 32-bit burst property, exhaustively for the NAV and
//! CMD frame lengths (the control frames share them; their tests repeat the 1-to-4-bit check).
//!
//! # Decoding order
//!
//! [`decode_nav`] / [`decode_cmd`] / [`decode_hello`] / [`decode_welcome`] / [`decode_bye`] /
//! [`decode_stats`] check, in this order: the length ([`LinkError::Length`]); the CRC
//! ([`LinkError::Crc`]), so that no field of a corrupted frame is ever interpreted; then magic
//! ([`LinkError::Magic`]), version ([`LinkError::Version`]), kind ([`LinkError::Kind`]), the
//! session nonce ([`LinkError::Session`]; not for HELLO, which proposes it) and the enumerated and
//! reserved fields ([`LinkError::Field`]). A
//! frame of one stream fed to a decoder of the other (NAV or BYE to [`decode_cmd`] or
//! [`decode_stats`], and the reverse) is reported as [`LinkError::Length`]; [`LinkError::Kind`] is
//! a frame of the right length and a valid CRC whose kind byte names another kind (a BYE frame fed
//! to [`decode_nav`], a CMD frame to [`decode_stats`], ...).
//!
//! The CRC is computed bitwise, without a table (no data-dependent memory access, constant time
//! per byte): 8 shift/XOR steps per byte, under 1 k steps for a CMD frame.

mod codec;
mod config;
mod control;
mod crc;
mod sync;

#[cfg(test)]
mod control_tests;
#[cfg(test)]
mod sync_tests;
#[cfg(test)]
mod tests;

use codec::{open, seal, Writer};
pub use config::{decode_config, encode_config, CONFIG_BLOB_LEN, CONFIG_MAGIC};
pub use control::{
    decode_bye, decode_hello, decode_stats, decode_welcome, encode_bye, encode_hello, encode_stats,
    encode_welcome, NodeStats, BYE_FRAME_LEN, HELLO_FRAME_LEN, KIND_BYE, KIND_HELLO, KIND_STATS,
    KIND_WELCOME, STATS_FRAME_LEN, WELCOME_FRAME_LEN,
};
pub use crc::{crc32, CRC32_POLY_REFLECTED, CRC32_RESIDUE};
pub use sync::{frame_len, FrameScanner, Scan, MAX_FRAME_LEN, SCANNER_CAPACITY, SYNC};

use crate::{Command, Faults, NavInput, Telemetry};

/// Frame magic: the first two bytes of every frame, ASCII `"SG"`.
pub const MAGIC: [u8; 2] = *b"SG";

/// Protocol version carried in byte 2 of every frame; a decoder accepts only this version.
pub const PROTOCOL_VERSION: u8 = 3;

/// Kind byte (offset 3) of a NAV frame (plant → guidance node), ASCII `'N'`.
pub const KIND_NAV: u8 = b'N';

/// Kind byte (offset 3) of a CMD frame (guidance node → plant), ASCII `'C'`.
pub const KIND_CMD: u8 = b'C';

/// Header length, bytes: magic (2) + version (1) + kind (1) + sequence number (4) + session
/// nonce (8).
pub const HEADER_LEN: usize = 16;

/// Length of the trailing CRC-32 field, bytes.
pub const CRC_LEN: usize = 4;

/// NAV payload length, bytes: tick (8) + nine `f64` (72).
pub const NAV_PAYLOAD_LEN: usize = 8 + 9 * 8;

/// CMD payload length, bytes: tick (8), three `f64` commands (24), seven `f64` telemetry (56),
/// the time tag (8), faults (4), solve iterations (4), and phase, rocket on, solve status,
/// reserved (1 each).
pub const CMD_PAYLOAD_LEN: usize = 8 + 3 * 8 + 7 * 8 + 8 + 4 + 4 + 4;

/// Total NAV frame length, bytes (100).
pub const NAV_FRAME_LEN: usize = HEADER_LEN + NAV_PAYLOAD_LEN + CRC_LEN;

/// Total CMD frame length, bytes (128).
pub const CMD_FRAME_LEN: usize = HEADER_LEN + CMD_PAYLOAD_LEN + CRC_LEN;

const _: () = assert!(NAV_FRAME_LEN == 100 && CMD_FRAME_LEN == 128);

/// Why a frame was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkError {
    /// The buffer is not exactly one frame of the expected kind long (bytes).
    Length {
        /// Frame length of the kind being decoded, bytes.
        expected: usize,
        /// Length of the buffer received, bytes.
        found: usize,
    },
    /// The first two bytes are not [`MAGIC`].
    Magic,
    /// The version byte is not [`PROTOCOL_VERSION`].
    Version {
        /// Version byte received.
        found: u8,
    },
    /// The kind byte is not the kind being decoded ([`KIND_NAV`], [`KIND_CMD`], [`KIND_BYE`] or
    /// [`KIND_STATS`]).
    Kind {
        /// Kind byte received.
        found: u8,
    },
    /// The CRC field does not match the CRC of the received bytes before it: the frame is corrupt.
    Crc {
        /// CRC-32 computed over the received bytes before the CRC field.
        expected: u32,
        /// CRC-32 carried in the frame's CRC field.
        found: u32,
    },
    /// The session nonce (header offset 8) is not the one of the session this receiver belongs
    /// to: a frame of another session (or of a stranger), never interpreted.
    Session {
        /// Session nonce of this receiver.
        expected: u64,
        /// Session nonce carried by the frame.
        found: u64,
    },
    /// An enumerated field holds an invalid value (unknown phase code, bool byte other than 0/1,
    /// non-zero reserved byte) in a frame whose CRC is valid: a sender bug, not line noise.
    Field,
}

impl core::fmt::Display for LinkError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            LinkError::Length { expected, found } => {
                write!(f, "link frame length {found} bytes, expected {expected}")
            }
            LinkError::Magic => write!(f, "link frame magic is not \"SG\""),
            LinkError::Version { found } => {
                write!(
                    f,
                    "link protocol version {found}, expected {PROTOCOL_VERSION}"
                )
            }
            LinkError::Kind { found } => {
                write!(f, "link frame kind 0x{found:02X} not the one expected")
            }
            LinkError::Crc { expected, found } => {
                write!(
                    f,
                    "link frame CRC-32 0x{found:08X}, computed 0x{expected:08X}"
                )
            }
            LinkError::Session { expected, found } => write!(
                f,
                "link frame of session 0x{found:016X}, expected 0x{expected:016X}"
            ),
            LinkError::Field => write!(f, "link frame field holds an invalid value"),
        }
    }
}

/// Encode `nav` with session nonce `session` and sequence number `seq` (count) as a NAV frame
/// (layout in the module docs). Every `f64` keeps its exact bits.
#[must_use]
pub fn encode_nav(session: u64, seq: u32, nav: &NavInput) -> [u8; NAV_FRAME_LEN] {
    let mut frame = [0u8; NAV_FRAME_LEN];
    let mut w = Writer::header(&mut frame, KIND_NAV, seq, session);
    w.u64(nav.tick);
    w.f64(nav.speed_m_s);
    w.f64(nav.gamma_rad);
    w.f64(nav.altitude_m);
    w.f64(nav.range_m);
    w.f64(nav.mass_kg);
    w.f64(nav.mach);
    w.f64(nav.q_pa);
    w.f64(nav.static_pressure_pa);
    w.f64(nav.density_scale_height_m);
    seal(&mut frame);
    frame
}

/// Decode a NAV frame of session `session`: the sequence number (count) and the navigation
/// input, bit-exact; or why the frame was rejected (checked in the order of the module docs).
///
/// # Errors
///
/// [`LinkError::Length`] unless `frame` is [`NAV_FRAME_LEN`] bytes long, then [`LinkError::Crc`],
/// [`LinkError::Magic`], [`LinkError::Version`], [`LinkError::Kind`] (not [`KIND_NAV`]),
/// [`LinkError::Session`] (not `session`).
pub fn decode_nav(frame: &[u8], session: u64) -> Result<(u32, NavInput), LinkError> {
    let (seq, mut r) = open(frame, NAV_FRAME_LEN, KIND_NAV, session)?;
    let nav = NavInput {
        tick: r.u64()?,
        speed_m_s: r.f64()?,
        gamma_rad: r.f64()?,
        altitude_m: r.f64()?,
        range_m: r.f64()?,
        mass_kg: r.f64()?,
        mach: r.f64()?,
        q_pa: r.f64()?,
        static_pressure_pa: r.f64()?,
        density_scale_height_m: r.f64()?,
    };
    r.finish()?;
    Ok((seq, nav))
}

/// Encode `cmd` (telemetry included) with session nonce `session` and sequence number `seq`
/// (count) as a CMD frame (layout in the module docs). Every `f64` keeps its exact bits.
#[must_use]
pub fn encode_cmd(session: u64, seq: u32, cmd: &Command) -> [u8; CMD_FRAME_LEN] {
    let mut frame = [0u8; CMD_FRAME_LEN];
    let t = &cmd.telemetry;
    let mut w = Writer::header(&mut frame, KIND_CMD, seq, session);
    w.u64(cmd.tick);
    w.f64(cmd.alpha_rad);
    w.f64(cmd.turboramjet_throttle);
    w.f64(cmd.ramscramjet_throttle);
    w.f64(t.gamma_dot_cmd_rad_s);
    w.f64(t.v_dot_cmd_m_s2);
    w.f64(t.q_dot_cmd_pa_s);
    w.f64(t.ab_thrust_est_n);
    w.f64(t.rocket_thrust_est_n);
    w.f64(t.apogee_altitude_m);
    w.f64(t.pitch_rad);
    w.f64(cmd.time_tag_periods);
    w.u32(cmd.faults.bits());
    w.u32(t.solve_iterations);
    w.u8(cmd.phase.code());
    w.bool(cmd.rocket_on);
    w.u8(t.solve_status);
    w.u8(0); // reserved
    seal(&mut frame);
    frame
}

/// Decode a CMD frame of session `session`: the sequence number (count) and the command with its
/// telemetry, bit-exact; or why the frame was rejected (checked in the order of the module docs).
/// The values are not judged here (a finite α within limits, throttles in [0, 1] are the
/// receiver's check, see `host_sim::hil`).
///
/// # Errors
///
/// [`LinkError::Length`] unless `frame` is [`CMD_FRAME_LEN`] bytes long, then [`LinkError::Crc`],
/// [`LinkError::Magic`], [`LinkError::Version`], [`LinkError::Kind`] (not [`KIND_CMD`]),
/// [`LinkError::Session`] (not `session`), and
/// [`LinkError::Field`] for an unknown phase code, a rocket-on byte other than 0/1 or a non-zero
/// reserved byte.
pub fn decode_cmd(frame: &[u8], session: u64) -> Result<(u32, Command), LinkError> {
    let (seq, mut r) = open(frame, CMD_FRAME_LEN, KIND_CMD, session)?;
    let tick = r.u64()?;
    let alpha_rad = r.f64()?;
    let turboramjet_throttle = r.f64()?;
    let ramscramjet_throttle = r.f64()?;
    let gamma_dot_cmd_rad_s = r.f64()?;
    let v_dot_cmd_m_s2 = r.f64()?;
    let q_dot_cmd_pa_s = r.f64()?;
    let ab_thrust_est_n = r.f64()?;
    let rocket_thrust_est_n = r.f64()?;
    let apogee_altitude_m = r.f64()?;
    let pitch_rad = r.f64()?;
    let time_tag_periods = r.f64()?;
    let faults = Faults::from_bits(r.u32()?);
    let solve_iterations = r.u32()?;
    let phase = r.phase()?;
    let rocket_on = r.bool()?;
    let solve_status = r.u8()?;
    if r.u8()? != 0 {
        return Err(LinkError::Field);
    }
    r.finish()?;
    Ok((
        seq,
        Command {
            tick,
            phase,
            alpha_rad,
            turboramjet_throttle,
            ramscramjet_throttle,
            rocket_on,
            time_tag_periods,
            faults,
            telemetry: Telemetry {
                gamma_dot_cmd_rad_s,
                v_dot_cmd_m_s2,
                q_dot_cmd_pa_s,
                ab_thrust_est_n,
                rocket_thrust_est_n,
                apogee_altitude_m,
                pitch_rad,
                solve_iterations,
                solve_status,
            },
        },
    ))
}
