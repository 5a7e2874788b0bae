//! Hardware-in-the-loop wire protocol of one guidance step: fixed-size, little-endian,
//! CRC-protected frames.
//!
//! The plant (simulator or hardware rig) sends a **NAV** frame carrying one [`NavInput`] to the
//! guidance node; the node answers with a **CMD** frame carrying the [`Command`] that
//! [`Guidance::step`](crate::Guidance::step) returned. Both frames have a fixed length
//! ([`NAV_FRAME_LEN`], [`CMD_FRAME_LEN`]), so a receiver never has to parse a length field, and
//! encoding or decoding a frame is a bounded, allocation-free, panic-free sequence of byte copies.
//!
//! # Encoding rules
//!
//! * All multi-byte integers are **little-endian**.
//! * Every `f64` is sent as its IEEE 754 bit pattern, `to_bits().to_le_bytes()`, and read back
//!   with `f64::from_bits`, so every value round-trips **bit for bit**: NaN payloads and signs,
//!   −0.0, ±∞ and subnormals included. The link does not judge values; validating them is the
//!   kernel's job (see the crate docs: non-finite input is rejected by the step).
//! * A `bool` is one byte, `0` = false, `1` = true; any other value is rejected ([`LinkError::Field`]).
//! * A [`Phase`] is one byte, its [`Phase::code`] (1..=5); any other value is rejected
//!   ([`LinkError::Field`]).
//! * Reserved bytes are sent as `0` and a non-zero reserved byte is rejected ([`LinkError::Field`]).
//! * The sequence number is chosen by the sender (normally +1 per frame, wrapping at 2³²); the
//!   link carries it and hands it back, it does not interpret it. Convention for HIL rigs: the
//!   node answers NAV frame *n* with CMD frame *n*, so the plant can match answers and detect
//!   losses.
//!
//! # Header (both frames, 8 bytes)
//!
//! | offset | size | field | unit / encoding |
//! |---:|---:|---|---|
//! | 0 | 2 | magic | ASCII `b"SG"` = `0x53 0x47` ([`MAGIC`]) |
//! | 2 | 1 | protocol version | `u8`, [`PROTOCOL_VERSION`] = 1 |
//! | 3 | 1 | kind | `u8`: [`KIND_NAV`] = `0x4E` (`'N'`) or [`KIND_CMD`] = `0x43` (`'C'`) |
//! | 4 | 4 | sequence number | `u32` LE, count [-] |
//!
//! # NAV frame (plant → guidance node), [`NAV_FRAME_LEN`] = 92 bytes
//!
//! | offset | size | field | unit / encoding |
//! |---:|---:|---|---|
//! | 0 | 8 | header | as above, kind = [`KIND_NAV`] |
//! | 8 | 8 | [`NavInput::tick`] | guidance ticks, `u64` LE |
//! | 16 | 8 | [`NavInput::speed_m_s`] | m/s, `f64` bits LE |
//! | 24 | 8 | [`NavInput::gamma_rad`] | rad, `f64` bits LE |
//! | 32 | 8 | [`NavInput::altitude_m`] | m, `f64` bits LE |
//! | 40 | 8 | [`NavInput::range_m`] | m, `f64` bits LE |
//! | 48 | 8 | [`NavInput::mass_kg`] | kg, `f64` bits LE |
//! | 56 | 8 | [`NavInput::mach`] | [-], `f64` bits LE |
//! | 64 | 8 | [`NavInput::q_pa`] | Pa, `f64` bits LE |
//! | 72 | 8 | [`NavInput::static_pressure_pa`] | Pa, `f64` bits LE |
//! | 80 | 8 | [`NavInput::density_scale_height_m`] | m, `f64` bits LE |
//! | 88 | 4 | CRC-32 of bytes 0..88 | `u32` LE |
//!
//! # CMD frame (guidance node → plant), [`CMD_FRAME_LEN`] = 112 bytes
//!
//! The payload is ordered by field size (eight-byte fields first) so that every `f64`/`u64` sits
//! at a multiple of 8 and every `u32`, the CRC included, at a multiple of 4: a receiver may
//! overlay a naturally aligned packed struct on the buffer.
//!
//! | offset | size | field | unit / encoding |
//! |---:|---:|---|---|
//! | 0 | 8 | header | as above, kind = [`KIND_CMD`] |
//! | 8 | 8 | [`Command::tick`] | guidance ticks, `u64` LE |
//! | 16 | 8 | [`Command::alpha_rad`] | rad, `f64` bits LE |
//! | 24 | 8 | [`Command::turboramjet_throttle`] | [0, 1], `f64` bits LE |
//! | 32 | 8 | [`Command::ramscramjet_throttle`] | [0, 1], `f64` bits LE |
//! | 40 | 8 | [`Telemetry::gamma_dot_cmd_rad_s`] | rad/s, `f64` bits LE |
//! | 48 | 8 | [`Telemetry::v_dot_cmd_m_s2`] | m/s², `f64` bits LE |
//! | 56 | 8 | [`Telemetry::q_dot_cmd_pa_s`] | Pa/s, `f64` bits LE |
//! | 64 | 8 | [`Telemetry::ab_thrust_est_n`] | N, `f64` bits LE |
//! | 72 | 8 | [`Telemetry::rocket_thrust_est_n`] | N, `f64` bits LE |
//! | 80 | 8 | [`Telemetry::apogee_altitude_m`] | m, `f64` bits LE |
//! | 88 | 8 | [`Telemetry::pitch_rad`] | rad, `f64` bits LE |
//! | 96 | 4 | [`Command::faults`] | bit flags ([`Faults::bits`]), `u32` LE |
//! | 100 | 4 | [`Telemetry::solve_iterations`] | count, `u32` LE |
//! | 104 | 1 | [`Command::phase`] | [`Phase::code`], `u8` 1..=5 |
//! | 105 | 1 | [`Command::rocket_on`] | `u8` 0 = off, 1 = on |
//! | 106 | 1 | [`Telemetry::solve_status`] | status code, `u8` (any value) |
//! | 107 | 1 | reserved | `u8`, must be 0 |
//! | 108 | 4 | CRC-32 of bytes 0..108 | `u32` LE |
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
//! 704 and 864 bits) this polynomial has Hamming distance 5 (Koopman, "32-Bit Cyclic Redundancy
//! Codes for Internet Applications", DSN 2002): every error of 1 to 4 flipped bits is detected; the
//! tests of this module verify this, and the 32-bit burst property, exhaustively for both frame
//! lengths.
//!
//! # Decoding order
//!
//! [`decode_nav`] / [`decode_cmd`] check, in this order: the length ([`LinkError::Length`]); the
//! CRC ([`LinkError::Crc`]), so that no field of a corrupted frame is ever interpreted; then magic
//! ([`LinkError::Magic`]), version ([`LinkError::Version`]), kind ([`LinkError::Kind`]) and the
//! enumerated fields ([`LinkError::Field`]). Since the two kinds differ in length, a NAV frame fed
//! to [`decode_cmd`] (or the reverse) is reported as [`LinkError::Length`]; [`LinkError::Kind`] is
//! a frame of the right length and a valid CRC whose kind byte names another kind.
//!
//! The CRC is computed bitwise, without a table (no data-dependent memory access, constant time
//! per byte): 8 shift/XOR steps per byte, under 1 k steps for a CMD frame.

use crate::{Command, Faults, NavInput, Phase, Telemetry};

/// Frame magic: the first two bytes of every frame, ASCII `"SG"`.
pub const MAGIC: [u8; 2] = *b"SG";

/// Protocol version carried in byte 2 of every frame; a decoder accepts only this version.
pub const PROTOCOL_VERSION: u8 = 1;

/// Kind byte (offset 3) of a NAV frame (plant → guidance node), ASCII `'N'`.
pub const KIND_NAV: u8 = b'N';

/// Kind byte (offset 3) of a CMD frame (guidance node → plant), ASCII `'C'`.
pub const KIND_CMD: u8 = b'C';

/// Header length, bytes: magic (2) + version (1) + kind (1) + sequence number (4).
pub const HEADER_LEN: usize = 8;

/// Length of the trailing CRC-32 field, bytes.
pub const CRC_LEN: usize = 4;

/// NAV payload length, bytes: tick (8) + nine `f64` (72).
pub const NAV_PAYLOAD_LEN: usize = 8 + 9 * 8;

/// CMD payload length, bytes: tick (8) + three `f64` commands (24) + seven `f64` telemetry (56)
/// + faults (4) + solve iterations (4) + phase, rocket on, solve status, reserved (1 each).
pub const CMD_PAYLOAD_LEN: usize = 8 + 3 * 8 + 7 * 8 + 4 + 4 + 4;

/// Total NAV frame length, bytes (92).
pub const NAV_FRAME_LEN: usize = HEADER_LEN + NAV_PAYLOAD_LEN + CRC_LEN;

/// Total CMD frame length, bytes (112).
pub const CMD_FRAME_LEN: usize = HEADER_LEN + CMD_PAYLOAD_LEN + CRC_LEN;

/// The reflected CRC-32 generator polynomial (`0x04C11DB7` bit-reversed).
pub const CRC32_POLY_REFLECTED: u32 = 0xEDB8_8320;

/// [`crc32`] of any valid frame taken whole, CRC field included (the CRC-32/ISO-HDLC residue
/// after the final XOR). A receiver may check a frame with `crc32(frame) == CRC32_RESIDUE`.
pub const CRC32_RESIDUE: u32 = 0x2144_DF1C;

const _: () = assert!(NAV_FRAME_LEN == 92 && CMD_FRAME_LEN == 112);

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
    /// The kind byte is not the kind being decoded ([`KIND_NAV`] or [`KIND_CMD`]).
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
            LinkError::Field => write!(f, "link frame field holds an invalid value"),
        }
    }
}

/// CRC-32 (ISO 3309 / ITU-T V.42 / IEEE 802.3; zlib/PNG `crc32`) of `bytes`: reflected polynomial
/// [`CRC32_POLY_REFLECTED`], init `0xFFFFFFFF`, final XOR `0xFFFFFFFF`. Bitwise, no table, total.
#[must_use]
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &byte in bytes {
        crc ^= u32::from(byte);
        for _ in 0..8 {
            // all-ones when the bit shifted out is 1, zero otherwise (branch-free)
            let mask = (crc & 1).wrapping_neg();
            crc = (crc >> 1) ^ (CRC32_POLY_REFLECTED & mask);
        }
    }
    !crc
}

/// Sequential writer over a frame buffer. Writes past the end are dropped (cannot happen: the
/// frame lengths are constants matched by the encoders, checked by the layout tests).
struct Writer<'a> {
    rest: &'a mut [u8],
}

impl<'a> Writer<'a> {
    /// A writer at the start of `frame`, with the header of `kind` and `seq` written.
    fn header(frame: &'a mut [u8], kind: u8, seq: u32) -> Self {
        let mut w = Writer { rest: frame };
        w.bytes(MAGIC);
        w.u8(PROTOCOL_VERSION);
        w.u8(kind);
        w.u32(seq);
        w
    }
    fn bytes<const N: usize>(&mut self, value: [u8; N]) {
        let rest = core::mem::take(&mut self.rest);
        if let Some((head, tail)) = rest.split_first_chunk_mut::<N>() {
            *head = value;
            self.rest = tail;
        }
    }
    fn u8(&mut self, v: u8) {
        self.bytes([v]);
    }
    fn bool(&mut self, v: bool) {
        self.u8(u8::from(v));
    }
    fn u32(&mut self, v: u32) {
        self.bytes(v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.bytes(v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
}

/// Write the CRC of everything before the last [`CRC_LEN`] bytes into them.
fn seal(frame: &mut [u8]) {
    if let Some((body, crc)) = frame.split_last_chunk_mut::<CRC_LEN>() {
        *crc = crc32(body).to_le_bytes();
    }
}

/// Sequential reader over the checked part of a frame.
struct Reader<'a> {
    rest: &'a [u8],
}

impl Reader<'_> {
    /// Next `N` bytes. Running short cannot happen after the length check; it is reported as
    /// [`LinkError::Field`] rather than panicking.
    fn bytes<const N: usize>(&mut self) -> Result<[u8; N], LinkError> {
        let (head, tail) = self.rest.split_first_chunk::<N>().ok_or(LinkError::Field)?;
        self.rest = tail;
        Ok(*head)
    }
    fn u8(&mut self) -> Result<u8, LinkError> {
        Ok(u8::from_le_bytes(self.bytes()?))
    }
    fn bool(&mut self) -> Result<bool, LinkError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(LinkError::Field),
        }
    }
    fn phase(&mut self) -> Result<Phase, LinkError> {
        Phase::from_code(self.u8()?).ok_or(LinkError::Field)
    }
    fn u32(&mut self) -> Result<u32, LinkError> {
        Ok(u32::from_le_bytes(self.bytes()?))
    }
    fn u64(&mut self) -> Result<u64, LinkError> {
        Ok(u64::from_le_bytes(self.bytes()?))
    }
    fn f64(&mut self) -> Result<f64, LinkError> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// Everything read: the layout was consumed exactly.
    fn finish(self) -> Result<(), LinkError> {
        if self.rest.is_empty() {
            Ok(())
        } else {
            Err(LinkError::Field)
        }
    }
}

/// Check length, CRC, magic, version and kind (in this order); return the sequence number and a
/// reader positioned at the payload (the CRC field excluded).
fn open(frame: &[u8], len: usize, kind: u8) -> Result<(u32, Reader<'_>), LinkError> {
    if frame.len() != len {
        return Err(LinkError::Length {
            expected: len,
            found: frame.len(),
        });
    }
    let (body, crc) = frame
        .split_last_chunk::<CRC_LEN>()
        .ok_or(LinkError::Length {
            expected: len,
            found: frame.len(),
        })?;
    let computed = crc32(body);
    let carried = u32::from_le_bytes(*crc);
    if computed != carried {
        return Err(LinkError::Crc {
            expected: computed,
            found: carried,
        });
    }
    let mut r = Reader { rest: body };
    if r.bytes::<2>()? != MAGIC {
        return Err(LinkError::Magic);
    }
    let version = r.u8()?;
    if version != PROTOCOL_VERSION {
        return Err(LinkError::Version { found: version });
    }
    let found = r.u8()?;
    if found != kind {
        return Err(LinkError::Kind { found });
    }
    let seq = r.u32()?;
    Ok((seq, r))
}

/// Encode `nav` with sequence number `seq` (count) as a NAV frame (layout in the module docs).
/// Every `f64` keeps its exact bits.
#[must_use]
pub fn encode_nav(seq: u32, nav: &NavInput) -> [u8; NAV_FRAME_LEN] {
    let mut frame = [0u8; NAV_FRAME_LEN];
    let mut w = Writer::header(&mut frame, KIND_NAV, seq);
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

/// Decode a NAV frame: the sequence number (count) and the navigation input, bit-exact; or why
/// the frame was rejected (checked in the order of the module docs).
///
/// # Errors
///
/// [`LinkError::Length`] unless `frame` is [`NAV_FRAME_LEN`] bytes long, then [`LinkError::Crc`],
/// [`LinkError::Magic`], [`LinkError::Version`], [`LinkError::Kind`] (not [`KIND_NAV`]).
pub fn decode_nav(frame: &[u8]) -> Result<(u32, NavInput), LinkError> {
    let (seq, mut r) = open(frame, NAV_FRAME_LEN, KIND_NAV)?;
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

/// Encode `cmd` (telemetry included) with sequence number `seq` (count) as a CMD frame (layout in
/// the module docs). Every `f64` keeps its exact bits.
#[must_use]
pub fn encode_cmd(seq: u32, cmd: &Command) -> [u8; CMD_FRAME_LEN] {
    let mut frame = [0u8; CMD_FRAME_LEN];
    let t = &cmd.telemetry;
    let mut w = Writer::header(&mut frame, KIND_CMD, seq);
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
    w.u32(cmd.faults.bits());
    w.u32(t.solve_iterations);
    w.u8(cmd.phase.code());
    w.bool(cmd.rocket_on);
    w.u8(t.solve_status);
    w.u8(0); // reserved
    seal(&mut frame);
    frame
}

/// Decode a CMD frame: the sequence number (count) and the command with its telemetry,
/// bit-exact; or why the frame was rejected (checked in the order of the module docs).
///
/// # Errors
///
/// [`LinkError::Length`] unless `frame` is [`CMD_FRAME_LEN`] bytes long, then [`LinkError::Crc`],
/// [`LinkError::Magic`], [`LinkError::Version`], [`LinkError::Kind`] (not [`KIND_CMD`]), and
/// [`LinkError::Field`] for an unknown phase code, a rocket-on byte other than 0/1 or a non-zero
/// reserved byte.
pub fn decode_cmd(frame: &[u8]) -> Result<(u32, Command), LinkError> {
    let (seq, mut r) = open(frame, CMD_FRAME_LEN, KIND_CMD)?;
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

// ---------------------------------------------------------------- control frames

/// Kind byte (offset 3) of a **BYE** control frame (plant → guidance node: the run is over,
/// report your statistics and exit), ASCII `'B'`.
///
/// A BYE frame is [`BYE_FRAME_LEN`] = [`NAV_FRAME_LEN`] = 92 bytes long, so it travels in the
/// same fixed-length stream as the NAV frames: the 8-byte header (kind = [`KIND_BYE`], sequence
/// number chosen by the sender, the HIL harness sends 0), 80 reserved bytes that must be 0, and
/// the CRC-32 of bytes 0..88 at offset 88, `u32` LE.
pub const KIND_BYE: u8 = b'B';

/// Kind byte (offset 3) of a **STATS** control frame (guidance node → plant: the node's
/// end-of-run report, [`NodeStats`]), ASCII `'S'`.
///
/// A STATS frame is [`STATS_FRAME_LEN`] = [`CMD_FRAME_LEN`] = 112 bytes long, so it travels in the
/// same fixed-length stream as the CMD frames:
///
/// | offset | size | field | unit / encoding |
/// |---:|---:|---|---|
/// | 0 | 8 | header | kind = [`KIND_STATS`], sequence number (the HIL node sends 0) |
/// | 8 | 8 | [`NodeStats::steps`] | count, `u64` LE |
/// | 16 | 8 | [`NodeStats::step_min_ns`] | ns, `u64` LE |
/// | 24 | 8 | [`NodeStats::step_median_ns`] | ns, `u64` LE |
/// | 32 | 8 | [`NodeStats::step_p99_ns`] | ns, `u64` LE |
/// | 40 | 8 | [`NodeStats::step_max_ns`] | ns, `u64` LE |
/// | 48 | 8 | [`NodeStats::overruns`] | count, `u64` LE |
/// | 56 | 8 | [`NodeStats::budget_ns`] | ns, `u64` LE |
/// | 64 | 8 | [`NodeStats::corrupt_frames`] | count, `u64` LE |
/// | 72 | 8 | [`NodeStats::stale_frames`] | count, `u64` LE |
/// | 80 | 28 | reserved | must be 0 |
/// | 108 | 4 | CRC-32 of bytes 0..108 | `u32` LE |
pub const KIND_STATS: u8 = b'S';

/// Length of a BYE frame, bytes (92, the NAV frame length).
pub const BYE_FRAME_LEN: usize = NAV_FRAME_LEN;

/// Length of a STATS frame, bytes (112, the CMD frame length).
pub const STATS_FRAME_LEN: usize = CMD_FRAME_LEN;

/// Reserved (zero) bytes of a BYE frame after the header (80).
const BYE_RESERVED_LEN: usize = BYE_FRAME_LEN - HEADER_LEN - CRC_LEN;

/// Number of `u64` fields of a STATS frame.
const STATS_FIELDS: usize = 9;

/// Reserved (zero) bytes of a STATS frame after its fields (28).
const STATS_RESERVED_LEN: usize = STATS_FRAME_LEN - HEADER_LEN - 8 * STATS_FIELDS - CRC_LEN;

const _: () = assert!(BYE_RESERVED_LEN == 80 && STATS_RESERVED_LEN == 28);

/// The guidance node's end-of-run report, the payload of a STATS frame: the timing of its kernel
/// steps against a budget and the frames it rejected.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NodeStats {
    /// Kernel steps timed, count.
    pub steps: u64,
    /// Shortest kernel step, ns.
    pub step_min_ns: u64,
    /// Median kernel step (nearest rank), ns.
    pub step_median_ns: u64,
    /// 99th-percentile kernel step (nearest rank), ns.
    pub step_p99_ns: u64,
    /// Longest kernel step, ns.
    pub step_max_ns: u64,
    /// Kernel steps longer than the budget, count.
    pub overruns: u64,
    /// Kernel step budget, ns.
    pub budget_ns: u64,
    /// Frames the node rejected as corrupt (length, CRC, header, fields), count.
    pub corrupt_frames: u64,
    /// NAV frames the node saw with a sequence number not newer than the last one it stepped
    /// (duplicated, reordered, retransmitted), count.
    pub stale_frames: u64,
}

/// Encode a BYE frame with sequence number `seq` (count); layout at [`KIND_BYE`].
#[must_use]
pub fn encode_bye(seq: u32) -> [u8; BYE_FRAME_LEN] {
    let mut frame = [0u8; BYE_FRAME_LEN];
    let mut w = Writer::header(&mut frame, KIND_BYE, seq);
    w.bytes([0u8; BYE_RESERVED_LEN]);
    seal(&mut frame);
    frame
}

/// Decode a BYE frame: its sequence number (count), or why the frame was rejected (checked in the
/// order of the module docs).
///
/// # Errors
///
/// [`LinkError::Length`] unless `frame` is [`BYE_FRAME_LEN`] bytes long, then [`LinkError::Crc`],
/// [`LinkError::Magic`], [`LinkError::Version`], [`LinkError::Kind`] (not [`KIND_BYE`]; a NAV
/// frame gives `Kind { found: KIND_NAV }`), and [`LinkError::Field`] for a non-zero reserved byte.
pub fn decode_bye(frame: &[u8]) -> Result<u32, LinkError> {
    let (seq, mut r) = open(frame, BYE_FRAME_LEN, KIND_BYE)?;
    if r.bytes::<BYE_RESERVED_LEN>()? != [0u8; BYE_RESERVED_LEN] {
        return Err(LinkError::Field);
    }
    r.finish()?;
    Ok(seq)
}

/// Encode `stats` with sequence number `seq` (count) as a STATS frame; layout at [`KIND_STATS`].
#[must_use]
pub fn encode_stats(seq: u32, stats: &NodeStats) -> [u8; STATS_FRAME_LEN] {
    let mut frame = [0u8; STATS_FRAME_LEN];
    let mut w = Writer::header(&mut frame, KIND_STATS, seq);
    w.u64(stats.steps);
    w.u64(stats.step_min_ns);
    w.u64(stats.step_median_ns);
    w.u64(stats.step_p99_ns);
    w.u64(stats.step_max_ns);
    w.u64(stats.overruns);
    w.u64(stats.budget_ns);
    w.u64(stats.corrupt_frames);
    w.u64(stats.stale_frames);
    w.bytes([0u8; STATS_RESERVED_LEN]);
    seal(&mut frame);
    frame
}

/// Decode a STATS frame: the sequence number (count) and the node's report, or why the frame was
/// rejected (checked in the order of the module docs).
///
/// # Errors
///
/// [`LinkError::Length`] unless `frame` is [`STATS_FRAME_LEN`] bytes long, then
/// [`LinkError::Crc`], [`LinkError::Magic`], [`LinkError::Version`], [`LinkError::Kind`] (not
/// [`KIND_STATS`]; a CMD frame gives `Kind { found: KIND_CMD }`), and [`LinkError::Field`] for a
/// non-zero reserved byte.
pub fn decode_stats(frame: &[u8]) -> Result<(u32, NodeStats), LinkError> {
    let (seq, mut r) = open(frame, STATS_FRAME_LEN, KIND_STATS)?;
    let stats = NodeStats {
        steps: r.u64()?,
        step_min_ns: r.u64()?,
        step_median_ns: r.u64()?,
        step_p99_ns: r.u64()?,
        step_max_ns: r.u64()?,
        overruns: r.u64()?,
        budget_ns: r.u64()?,
        corrupt_frames: r.u64()?,
        stale_frames: r.u64()?,
    };
    if r.bytes::<STATS_RESERVED_LEN>()? != [0u8; STATS_RESERVED_LEN] {
        return Err(LinkError::Field);
    }
    r.finish()?;
    Ok((seq, stats))
}

#[cfg(test)]
mod control_tests {
    use super::*;
    use std::collections::HashSet;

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
        f[2] = 1;
        f[3] = kind;
        for (i, v) in body.iter().enumerate() {
            f[8 + 8 * i..16 + 8 * i].copy_from_slice(&v.to_le_bytes());
        }
        let crc = crc32(&f[..len - 4]);
        f[len - 4..].copy_from_slice(&crc.to_le_bytes());
        f
    }

    #[test]
    fn bye_round_trip_and_wire_layout() {
        for seq in [0u32, 1, 0xDEAD_BEEF, u32::MAX] {
            let f = encode_bye(seq);
            assert_eq!(f.len(), BYE_FRAME_LEN);
            assert_eq!(crc32(&f), CRC32_RESIDUE);
            assert_eq!(decode_bye(&f), Ok(seq));
        }
        assert_eq!(encode_bye(0).to_vec(), legacy(KIND_BYE, NAV_FRAME_LEN, &[]));
    }

    #[test]
    fn stats_round_trip_and_wire_layout() {
        let s = stats();
        for seq in [0u32, 7, u32::MAX] {
            let f = encode_stats(seq, &s);
            assert_eq!(f.len(), STATS_FRAME_LEN);
            assert_eq!(crc32(&f), CRC32_RESIDUE);
            assert_eq!(decode_stats(&f), Ok((seq, s)));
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
        ];
        assert_eq!(
            encode_stats(0, &s).to_vec(),
            legacy(KIND_STATS, CMD_FRAME_LEN, &body)
        );
        let z = NodeStats::default();
        assert_eq!(decode_stats(&encode_stats(0, &z)), Ok((0, z)));
    }

    #[test]
    fn control_frames_never_pass_as_data_frames_or_each_other() {
        let bye = encode_bye(0);
        let st = encode_stats(0, &stats());
        assert_eq!(
            decode_nav(&bye).map(|_| ()),
            Err(LinkError::Kind { found: KIND_BYE })
        );
        assert_eq!(
            decode_cmd(&st).map(|_| ()),
            Err(LinkError::Kind { found: KIND_STATS })
        );
        let nav = encode_nav(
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
        assert_eq!(decode_bye(&nav), Err(LinkError::Kind { found: KIND_NAV }));
        assert!(matches!(decode_stats(&bye), Err(LinkError::Length { .. })));
        assert!(matches!(decode_bye(&st), Err(LinkError::Length { .. })));
    }

    #[test]
    fn every_single_bit_flip_of_a_control_frame_is_detected() {
        let bye = encode_bye(0);
        for bit in 0..BYE_FRAME_LEN * 8 {
            let e = decode_bye(&flip(&bye, bit));
            assert!(
                matches!(e, Err(LinkError::Crc { .. })),
                "bye bit {bit}: {e:?}"
            );
        }
        let st = encode_stats(0, &stats());
        for bit in 0..STATS_FRAME_LEN * 8 {
            let e = decode_stats(&flip(&st, bit));
            assert!(
                matches!(e, Err(LinkError::Crc { .. })),
                "stats bit {bit}: {e:?}"
            );
        }
    }

    /// Every error of 1 to 4 flipped bits anywhere in `frame` (CRC field included) is detected:
    /// by linearity a pattern passes the check iff the XOR of its bits' syndromes is 0, so the
    /// syndromes must be non-zero, pairwise distinct, no pair may XOR to a third and no two pairs
    /// may XOR alike.
    fn assert_errors_up_to_4_bits_detected(frame: &[u8]) {
        let base = crc32(frame);
        let s: Vec<u32> = (0..frame.len() * 8)
            .map(|bit| crc32(&flip(frame, bit)) ^ base)
            .collect();
        assert!(s.iter().all(|&x| x != 0));
        let singles: HashSet<u32> = s.iter().copied().collect();
        assert_eq!(singles.len(), s.len(), "undetected 2-bit error");
        let mut pairs = Vec::with_capacity(s.len() * (s.len() - 1) / 2);
        for i in 0..s.len() {
            for j in i + 1..s.len() {
                let x = s[i] ^ s[j];
                assert!(!singles.contains(&x), "undetected 3-bit error");
                pairs.push(x);
            }
        }
        pairs.sort_unstable();
        assert!(
            pairs.windows(2).all(|w| w[0] != w[1]),
            "undetected 4-bit error"
        );
    }

    #[test]
    fn all_errors_up_to_4_bits_are_detected_in_control_frames() {
        assert_errors_up_to_4_bits_detected(&encode_bye(0));
        assert_errors_up_to_4_bits_detected(&encode_stats(0, &stats()));
    }

    #[test]
    fn control_frame_header_and_reserved_errors() {
        let f = resealed(encode_bye(0).to_vec(), |f| f[0] = b'X');
        assert_eq!(decode_bye(&f), Err(LinkError::Magic));
        let f = resealed(encode_bye(0).to_vec(), |f| f[2] = 2);
        assert_eq!(decode_bye(&f), Err(LinkError::Version { found: 2 }));
        for i in [8, 50, BYE_FRAME_LEN - 5] {
            let f = resealed(encode_bye(0).to_vec(), |f| f[i] = 1);
            assert_eq!(decode_bye(&f), Err(LinkError::Field), "byte {i}");
        }
        for i in [80, 95, STATS_FRAME_LEN - 5] {
            let f = resealed(encode_stats(0, &stats()).to_vec(), |f| f[i] = 0x80);
            assert_eq!(decode_stats(&f), Err(LinkError::Field), "byte {i}");
        }
        assert_eq!(
            decode_stats(&[0u8; 3]),
            Err(LinkError::Length {
                expected: STATS_FRAME_LEN,
                found: 3
            })
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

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
        assert_eq!(crc32(&encode_nav(7, &ordinary_nav())), CRC32_RESIDUE);
        assert_eq!(crc32(&encode_cmd(7, &ordinary_cmd())), CRC32_RESIDUE);
        let mut data = b"123456789".to_vec();
        data.extend_from_slice(&crc32(b"123456789").to_le_bytes());
        assert_eq!(crc32(&data), CRC32_RESIDUE);
    }

    // ---------------------------------------------------------------- layout

    #[test]
    fn frame_lengths() {
        assert_eq!(NAV_FRAME_LEN, 92);
        assert_eq!(CMD_FRAME_LEN, 112);
        assert_eq!(encode_nav(0, &ordinary_nav()).len(), NAV_FRAME_LEN);
        assert_eq!(encode_cmd(0, &ordinary_cmd()).len(), CMD_FRAME_LEN);
    }

    fn at<const N: usize>(f: &[u8], off: usize) -> [u8; N] {
        f[off..off + N].try_into().unwrap()
    }

    /// The byte layout tables of the module docs, offset by offset.
    #[test]
    fn nav_layout_matches_docs() {
        let n = ordinary_nav();
        let f = encode_nav(0xA1B2_C3D4, &n);
        assert_eq!(&f[0..2], b"SG");
        assert_eq!(f[2], 1);
        assert_eq!(f[3], b'N');
        assert_eq!(at::<4>(&f, 4), 0xA1B2_C3D4u32.to_le_bytes());
        assert_eq!(at::<8>(&f, 8), n.tick.to_le_bytes());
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
                at::<8>(&f, 16 + 8 * i),
                v.to_bits().to_le_bytes(),
                "field {i}"
            );
        }
        assert_eq!(at::<4>(&f, 88), crc32(&f[..88]).to_le_bytes());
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
        let f = encode_cmd(9, &c);
        assert_eq!(&f[0..2], b"SG");
        assert_eq!(f[2], 1);
        assert_eq!(f[3], b'C');
        assert_eq!(at::<4>(&f, 4), 9u32.to_le_bytes());
        assert_eq!(at::<8>(&f, 8), c.tick.to_le_bytes());
        let t = &c.telemetry;
        let fields = [
            (16, c.alpha_rad),
            (24, c.turboramjet_throttle),
            (32, c.ramscramjet_throttle),
            (40, t.gamma_dot_cmd_rad_s),
            (48, t.v_dot_cmd_m_s2),
            (56, t.q_dot_cmd_pa_s),
            (64, t.ab_thrust_est_n),
            (72, t.rocket_thrust_est_n),
            (80, t.apogee_altitude_m),
            (88, t.pitch_rad),
        ];
        for (off, v) in fields {
            assert_eq!(at::<8>(&f, off), v.to_bits().to_le_bytes(), "offset {off}");
        }
        assert_eq!(at::<4>(&f, 96), 0xDEAD_BEEFu32.to_le_bytes());
        assert_eq!(at::<4>(&f, 100), 0x1122_3344u32.to_le_bytes());
        assert_eq!(f[104], 3);
        assert_eq!(f[105], 1);
        assert_eq!(f[106], 0x5A);
        assert_eq!(f[107], 0);
        assert_eq!(at::<4>(&f, 108), crc32(&f[..108]).to_le_bytes());
    }

    // ---------------------------------------------------------------- round trips

    #[test]
    fn nav_round_trip_ordinary() {
        let n = ordinary_nav();
        for seq in [0, 1, 0x8000_0000, u32::MAX] {
            let (s, d) = decode_nav(&encode_nav(seq, &n)).unwrap();
            assert_eq!(s, seq);
            assert_eq!(d, n);
            assert_eq!(nav_bits(&d), nav_bits(&n));
        }
    }

    #[test]
    fn cmd_round_trip_ordinary() {
        let c = ordinary_cmd();
        for seq in [0, 1, 0x8000_0000, u32::MAX] {
            let (s, d) = decode_cmd(&encode_cmd(seq, &c)).unwrap();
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
                let (s, d) = decode_nav(&encode_nav(r as u32, &n)).unwrap();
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
                let (s, d) = decode_cmd(&encode_cmd(u32::MAX - r as u32, &c)).unwrap();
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
        let (_, d) = decode_nav(&encode_nav(1, &n)).unwrap();
        assert!(d.gamma_rad == 0.0 && d.gamma_rad.is_sign_negative());
        assert_eq!(d.speed_m_s, f64::INFINITY);
        assert_eq!(d.altitude_m, f64::NEG_INFINITY);
        let mut c = ordinary_cmd();
        c.alpha_rad = -0.0;
        c.telemetry.apogee_altitude_m = f64::INFINITY;
        c.telemetry.pitch_rad = f64::NEG_INFINITY;
        let (_, d) = decode_cmd(&encode_cmd(1, &c)).unwrap();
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
            let (rs, rn) = decode_nav(&encode_nav(seq, &n)).unwrap();
            assert_eq!(rs, seq);
            let direct = g.clone().step(&n);
            let cmd = g.step(&rn);
            assert_eq!(cmd_bits(&cmd), cmd_bits(&direct));
            let (cs, rc) = decode_cmd(&encode_cmd(rs, &cmd)).unwrap();
            assert_eq!(cs, seq);
            assert_eq!(cmd_bits(&rc), cmd_bits(&cmd));
        }
    }

    proptest! {
        #[test]
        fn nav_round_trip_any_bits(seq in any::<u32>(), b in any::<[u64; 10]>()) {
            let (s, d) = decode_nav(&encode_nav(seq, &nav_from_bits(b))).unwrap();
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
            let (s, d) = decode_cmd(&encode_cmd(seq, &c)).unwrap();
            prop_assert_eq!(s, seq);
            prop_assert_eq!(cmd_bits(&d), cmd_bits(&c));
        }

        #[test]
        fn decoders_are_total_on_arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
            let _ = decode_nav(&bytes);
            let _ = decode_cmd(&bytes);
        }
    }

    // ---------------------------------------------------------------- error detection

    #[test]
    fn every_single_bit_flip_of_a_nav_frame_is_detected() {
        let f = encode_nav(0x0BAD_F00D, &ordinary_nav());
        for bit in 0..NAV_FRAME_LEN * 8 {
            let e = decode_nav(&flip(&f, bit));
            assert!(matches!(e, Err(LinkError::Crc { .. })), "bit {bit}: {e:?}");
        }
        // and with special values in the payload
        let f = encode_nav(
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
                matches!(decode_nav(&flip(&f, bit)), Err(LinkError::Crc { .. })),
                "bit {bit}"
            );
        }
    }

    #[test]
    fn every_single_bit_flip_of_a_cmd_frame_is_detected() {
        let f = encode_cmd(0x0BAD_F00D, &ordinary_cmd());
        for bit in 0..CMD_FRAME_LEN * 8 {
            let e = decode_cmd(&flip(&f, bit));
            assert!(matches!(e, Err(LinkError::Crc { .. })), "bit {bit}: {e:?}");
        }
        let mut c = ordinary_cmd();
        c.rocket_on = true;
        c.phase = Phase::Coast;
        c.alpha_rad = f64::NAN;
        let f = encode_cmd(0, &c);
        for bit in 0..CMD_FRAME_LEN * 8 {
            assert!(
                matches!(decode_cmd(&flip(&f, bit)), Err(LinkError::Crc { .. })),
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
        use std::collections::HashSet;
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
        // 1 bit: all syndromes non-zero; 2 bits: all distinct
        assert!(s.iter().all(|&x| x != 0));
        let singles: HashSet<u32> = s.iter().copied().collect();
        assert_eq!(singles.len(), s.len());
        // 3 bits: no s_i ^ s_j equals some s_k; 4 bits: all s_i ^ s_j distinct
        let mut pairs = Vec::with_capacity(s.len() * (s.len() - 1) / 2);
        for i in 0..s.len() {
            for j in i + 1..s.len() {
                let x = s[i] ^ s[j];
                assert!(
                    !singles.contains(&x),
                    "undetected 3-bit error in a {len}-byte frame"
                );
                pairs.push(x);
            }
        }
        pairs.sort_unstable();
        assert!(
            pairs.windows(2).all(|w| w[0] != w[1]),
            "undetected 4-bit error in a {len}-byte frame"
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
        let f = encode_cmd(3, &ordinary_cmd());
        for i in 0..CMD_FRAME_LEN {
            for v in [0x00u8, 0xFF, 0x55] {
                let mut g = f.to_vec();
                if g[i] == v {
                    continue;
                }
                g[i] = v;
                assert!(matches!(decode_cmd(&g), Err(LinkError::Crc { .. })));
            }
        }
        assert!(matches!(
            decode_nav(&[0u8; NAV_FRAME_LEN]),
            Err(LinkError::Crc { .. })
        ));
        assert!(matches!(
            decode_cmd(&[0xFFu8; CMD_FRAME_LEN]),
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
        let n = encode_nav(1, &ordinary_nav());
        let c = encode_cmd(1, &ordinary_cmd());
        assert_eq!(
            decode_nav(&[]),
            Err(LinkError::Length {
                expected: 92,
                found: 0
            })
        );
        assert_eq!(
            decode_nav(&n[..91]),
            Err(LinkError::Length {
                expected: 92,
                found: 91
            })
        );
        let mut long = n.to_vec();
        long.push(0);
        assert_eq!(
            decode_nav(&long),
            Err(LinkError::Length {
                expected: 92,
                found: 93
            })
        );
        assert_eq!(
            decode_cmd(&c[..111]),
            Err(LinkError::Length {
                expected: 112,
                found: 111
            })
        );
        // the kinds differ in length: a NAV frame fed to decode_cmd is a length error, and back
        assert_eq!(
            decode_cmd(&n),
            Err(LinkError::Length {
                expected: 112,
                found: 92
            })
        );
        assert_eq!(
            decode_nav(&c),
            Err(LinkError::Length {
                expected: 92,
                found: 112
            })
        );
    }

    #[test]
    fn crc_error_reports_computed_and_carried_values() {
        let f = encode_nav(1, &ordinary_nav());
        let mut g = f.to_vec();
        g[20] ^= 0x10;
        let computed = crc32(&g[..88]);
        let carried = u32::from_le_bytes(g[88..92].try_into().unwrap());
        assert_ne!(computed, carried);
        assert_eq!(
            decode_nav(&g),
            Err(LinkError::Crc {
                expected: computed,
                found: carried
            })
        );
    }

    #[test]
    fn wrong_magic_is_reported() {
        let f = resealed(encode_nav(1, &ordinary_nav()).to_vec(), |f| f[0] = b'X');
        assert_eq!(decode_nav(&f), Err(LinkError::Magic));
        let f = resealed(encode_cmd(1, &ordinary_cmd()).to_vec(), |f| f[1] = b'g');
        assert_eq!(decode_cmd(&f), Err(LinkError::Magic));
    }

    #[test]
    fn wrong_version_is_reported() {
        for v in [0u8, 2, 0xFF] {
            let f = resealed(encode_nav(1, &ordinary_nav()).to_vec(), |f| f[2] = v);
            assert_eq!(decode_nav(&f), Err(LinkError::Version { found: v }));
            let f = resealed(encode_cmd(1, &ordinary_cmd()).to_vec(), |f| f[2] = v);
            assert_eq!(decode_cmd(&f), Err(LinkError::Version { found: v }));
        }
    }

    #[test]
    fn wrong_kind_is_reported() {
        // a CMD-length frame labelled NAV, and a NAV-length frame labelled CMD
        let f = resealed(encode_cmd(1, &ordinary_cmd()).to_vec(), |f| f[3] = KIND_NAV);
        assert_eq!(decode_cmd(&f), Err(LinkError::Kind { found: KIND_NAV }));
        let f = resealed(encode_nav(1, &ordinary_nav()).to_vec(), |f| f[3] = KIND_CMD);
        assert_eq!(decode_nav(&f), Err(LinkError::Kind { found: KIND_CMD }));
        // NAV payload padded to CMD length, correctly sealed: still a NAV frame, so Kind
        let mut n = encode_nav(1, &ordinary_nav()).to_vec();
        n.resize(CMD_FRAME_LEN, 0);
        let f = resealed(n, |_| {});
        assert_eq!(decode_cmd(&f), Err(LinkError::Kind { found: KIND_NAV }));
        let f = resealed(encode_nav(1, &ordinary_nav()).to_vec(), |f| f[3] = 0);
        assert_eq!(decode_nav(&f), Err(LinkError::Kind { found: 0 }));
    }

    #[test]
    fn bad_phase_code_with_valid_crc_is_a_field_error() {
        for code in [0u8, 6, 0x80, 0xFF] {
            let f = resealed(encode_cmd(1, &ordinary_cmd()).to_vec(), |f| f[104] = code);
            assert_eq!(crc32(&f), CRC32_RESIDUE);
            assert_eq!(decode_cmd(&f), Err(LinkError::Field));
        }
        for code in 1u8..=5 {
            let f = resealed(encode_cmd(1, &ordinary_cmd()).to_vec(), |f| f[104] = code);
            assert_eq!(
                decode_cmd(&f).unwrap().1.phase,
                Phase::from_code(code).unwrap()
            );
        }
    }

    #[test]
    fn bad_bool_and_reserved_bytes_are_field_errors() {
        for b in [2u8, 0x80, 0xFF] {
            let f = resealed(encode_cmd(1, &ordinary_cmd()).to_vec(), |f| f[105] = b);
            assert_eq!(decode_cmd(&f), Err(LinkError::Field));
            let f = resealed(encode_cmd(1, &ordinary_cmd()).to_vec(), |f| f[107] = b);
            assert_eq!(decode_cmd(&f), Err(LinkError::Field));
        }
    }

    #[test]
    fn checks_run_in_the_documented_order() {
        // bad magic, version, kind and phase with a bad CRC: the CRC is reported
        let mut f = encode_cmd(1, &ordinary_cmd()).to_vec();
        f[0] = 0;
        f[2] = 9;
        f[3] = 0;
        f[104] = 0;
        assert!(matches!(decode_cmd(&f), Err(LinkError::Crc { .. })));
        // resealed: magic before version before kind before fields
        let f = resealed(f, |_| {});
        assert_eq!(decode_cmd(&f), Err(LinkError::Magic));
        let f = resealed(f, |f| f[0..2].copy_from_slice(b"SG"));
        assert_eq!(decode_cmd(&f), Err(LinkError::Version { found: 9 }));
        let f = resealed(f, |f| f[2] = PROTOCOL_VERSION);
        assert_eq!(decode_cmd(&f), Err(LinkError::Kind { found: 0 }));
        let f = resealed(f, |f| f[3] = KIND_CMD);
        assert_eq!(decode_cmd(&f), Err(LinkError::Field));
        // wrong length wins over everything
        assert!(matches!(
            decode_cmd(&f[..100]),
            Err(LinkError::Length { .. })
        ));
    }

    #[test]
    fn errors_display() {
        let all = [
            LinkError::Length {
                expected: 92,
                found: 3,
            },
            LinkError::Magic,
            LinkError::Version { found: 7 },
            LinkError::Kind { found: 0x43 },
            LinkError::Crc {
                expected: 0xCBF4_3926,
                found: 1,
            },
            LinkError::Field,
        ];
        let texts: Vec<String> = all.iter().map(|e| e.to_string()).collect();
        assert!(texts.iter().all(|t| !t.is_empty()));
        assert!(texts[0].contains("92") && texts[0].contains('3'));
        assert!(texts[2].contains('7'));
        assert!(texts[3].contains("0x43"));
        assert!(texts[4].contains("0xCBF43926") && texts[4].contains("0x00000001"));
        let unique: std::collections::HashSet<&String> = texts.iter().collect();
        assert_eq!(unique.len(), all.len());
    }
}
