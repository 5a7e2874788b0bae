//! Control frames: the session handshake and the end-of-run handshake of a HIL run.
//!
//! * **HELLO** (plant → node, in the NAV stream, NAV length) proposes a session nonce; the node
//!   answers with **WELCOME** (in the CMD stream, CMD length) carrying the same nonce. Every later
//!   frame of either side carries that nonce and a receiver rejects any other
//!   ([`LinkError::Session`]).
//! * **BYE** (plant → node) ends the run and the node answers with **STATS** carrying its
//!   [`NodeStats`].
//!
//! Header, CRC and decoding order are those of the NAV / CMD frames; the layouts are in the
//! [link module docs](super).

use super::codec::{open, open_any, seal, Writer};
use super::{LinkError, CMD_FRAME_LEN, CRC_LEN, HEADER_LEN, NAV_FRAME_LEN};

/// Kind byte (offset 3) of a **BYE** control frame (plant → guidance node: the run is over,
/// report your statistics and exit), ASCII `'B'`. Layout in the [module docs](super) (BYE frame):
/// [`BYE_FRAME_LEN`] = [`NAV_FRAME_LEN`] = 100 bytes, header, 80 reserved zero bytes, CRC-32.
pub const KIND_BYE: u8 = b'B';

/// Kind byte (offset 3) of a **STATS** control frame (guidance node → plant: the node's
/// end-of-run report, [`NodeStats`]), ASCII `'S'`. Layout in the [module docs](super) (STATS
/// frame): [`STATS_FRAME_LEN`] = [`CMD_FRAME_LEN`] = 128 bytes, header, twelve `u64` LE fields,
/// 12 reserved zero bytes, CRC-32.
pub const KIND_STATS: u8 = b'S';

/// Kind byte (offset 3) of a **HELLO** control frame (plant → guidance node: open a session with
/// the nonce in the header), ASCII `'H'`. [`HELLO_FRAME_LEN`] = [`NAV_FRAME_LEN`] = 100 bytes,
/// header, 80 reserved zero bytes, CRC-32.
pub const KIND_HELLO: u8 = b'H';

/// Kind byte (offset 3) of a **WELCOME** control frame (guidance node → plant: the session of the
/// nonce in the header is open), ASCII `'W'`. [`WELCOME_FRAME_LEN`] = [`CMD_FRAME_LEN`] =
/// 128 bytes, header, 108 reserved zero bytes, CRC-32.
pub const KIND_WELCOME: u8 = b'W';

/// Length of a HELLO frame, bytes (100, the NAV frame length).
pub const HELLO_FRAME_LEN: usize = NAV_FRAME_LEN;

/// Length of a WELCOME frame, bytes (128, the CMD frame length).
pub const WELCOME_FRAME_LEN: usize = CMD_FRAME_LEN;

/// Reserved (zero) bytes of a WELCOME frame after the header (108).
const WELCOME_RESERVED_LEN: usize = WELCOME_FRAME_LEN - HEADER_LEN - CRC_LEN;

/// Length of a BYE frame, bytes (100, the NAV frame length).
pub const BYE_FRAME_LEN: usize = NAV_FRAME_LEN;

/// Length of a STATS frame, bytes (128, the CMD frame length).
pub const STATS_FRAME_LEN: usize = CMD_FRAME_LEN;

/// Reserved (zero) bytes of a BYE frame after the header (80).
const BYE_RESERVED_LEN: usize = BYE_FRAME_LEN - HEADER_LEN - CRC_LEN;

/// Number of `u64` fields of a STATS frame.
const STATS_FIELDS: usize = 12;

/// Reserved (zero) bytes of a STATS frame after its fields (12).
const STATS_RESERVED_LEN: usize = STATS_FRAME_LEN - HEADER_LEN - 8 * STATS_FIELDS - CRC_LEN;

const _: () =
    assert!(BYE_RESERVED_LEN == 80 && STATS_RESERVED_LEN == 12 && WELCOME_RESERVED_LEN == 108);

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
    /// Frames or datagrams the node ignored because they came from outside its session (another
    /// address or connection, another session nonce, or before the handshake), count.
    pub foreign_frames: u64,
    /// Mean kernel step (integer division), ns; on the processor-in-the-loop firmware under
    /// `qemu -icount shift=0` (1 ns of virtual time per instruction), instructions.
    pub step_mean_ns: u64,
    /// Stack high-water mark of the node's step path (painted stack), bytes; 0 when the node
    /// does not measure it (a host process).
    pub stack_high_water_bytes: u64,
}

/// Encode a HELLO frame proposing session nonce `nonce` (non-zero), sequence number `seq`
/// (count); layout in the [module docs](super).
#[must_use]
pub fn encode_hello(nonce: u64, seq: u32) -> [u8; HELLO_FRAME_LEN] {
    let mut frame = [0u8; HELLO_FRAME_LEN];
    let mut w = Writer::header(&mut frame, KIND_HELLO, seq, nonce);
    w.bytes([0u8; BYE_RESERVED_LEN]);
    seal(&mut frame);
    frame
}

/// Decode a HELLO frame: its sequence number (count) and the session nonce it proposes.
///
/// # Errors
///
/// [`LinkError::Length`], [`LinkError::Crc`], [`LinkError::Magic`], [`LinkError::Version`],
/// [`LinkError::Kind`] (not [`KIND_HELLO`]), and [`LinkError::Field`] for a non-zero reserved
/// byte or a zero nonce (0 means "no session").
pub fn decode_hello(frame: &[u8]) -> Result<(u32, u64), LinkError> {
    let (seq, nonce, mut r) = open_any(frame, HELLO_FRAME_LEN, KIND_HELLO)?;
    if r.bytes::<BYE_RESERVED_LEN>()? != [0u8; BYE_RESERVED_LEN] || nonce == 0 {
        return Err(LinkError::Field);
    }
    r.finish()?;
    Ok((seq, nonce))
}

/// Encode a WELCOME frame accepting session nonce `nonce`, sequence number `seq` (count); layout
/// in the [module docs](super).
#[must_use]
pub fn encode_welcome(nonce: u64, seq: u32) -> [u8; WELCOME_FRAME_LEN] {
    let mut frame = [0u8; WELCOME_FRAME_LEN];
    let mut w = Writer::header(&mut frame, KIND_WELCOME, seq, nonce);
    w.bytes([0u8; WELCOME_RESERVED_LEN]);
    seal(&mut frame);
    frame
}

/// Decode a WELCOME frame of session `nonce`: its sequence number (count).
///
/// # Errors
///
/// [`LinkError::Length`], [`LinkError::Crc`], [`LinkError::Magic`], [`LinkError::Version`],
/// [`LinkError::Kind`] (not [`KIND_WELCOME`]), [`LinkError::Session`] (not `nonce`), and
/// [`LinkError::Field`] for a non-zero reserved byte.
pub fn decode_welcome(frame: &[u8], nonce: u64) -> Result<u32, LinkError> {
    let (seq, mut r) = open(frame, WELCOME_FRAME_LEN, KIND_WELCOME, nonce)?;
    if r.bytes::<WELCOME_RESERVED_LEN>()? != [0u8; WELCOME_RESERVED_LEN] {
        return Err(LinkError::Field);
    }
    r.finish()?;
    Ok(seq)
}

/// Encode a BYE frame of session `session` with sequence number `seq` (count); layout in the
/// [module docs](super).
#[must_use]
pub fn encode_bye(session: u64, seq: u32) -> [u8; BYE_FRAME_LEN] {
    let mut frame = [0u8; BYE_FRAME_LEN];
    let mut w = Writer::header(&mut frame, KIND_BYE, seq, session);
    w.bytes([0u8; BYE_RESERVED_LEN]);
    seal(&mut frame);
    frame
}

/// Decode a BYE frame of session `session`: its sequence number (count), or why the frame was
/// rejected (checked in the order of the module docs; [`LinkError::Session`] after the kind).
///
/// # Errors
///
/// [`LinkError::Length`] unless `frame` is [`BYE_FRAME_LEN`] bytes long, then [`LinkError::Crc`],
/// [`LinkError::Magic`], [`LinkError::Version`], [`LinkError::Kind`] (not [`KIND_BYE`]; a NAV
/// frame gives `Kind { found: KIND_NAV }`), and [`LinkError::Field`] for a non-zero reserved byte.
pub fn decode_bye(frame: &[u8], session: u64) -> Result<u32, LinkError> {
    let (seq, mut r) = open(frame, BYE_FRAME_LEN, KIND_BYE, session)?;
    if r.bytes::<BYE_RESERVED_LEN>()? != [0u8; BYE_RESERVED_LEN] {
        return Err(LinkError::Field);
    }
    r.finish()?;
    Ok(seq)
}

/// Encode `stats` of session `session` with sequence number `seq` (count) as a STATS frame;
/// layout in the [module docs](super).
#[must_use]
pub fn encode_stats(session: u64, seq: u32, stats: &NodeStats) -> [u8; STATS_FRAME_LEN] {
    let mut frame = [0u8; STATS_FRAME_LEN];
    let mut w = Writer::header(&mut frame, KIND_STATS, seq, session);
    w.u64(stats.steps);
    w.u64(stats.step_min_ns);
    w.u64(stats.step_median_ns);
    w.u64(stats.step_p99_ns);
    w.u64(stats.step_max_ns);
    w.u64(stats.overruns);
    w.u64(stats.budget_ns);
    w.u64(stats.corrupt_frames);
    w.u64(stats.stale_frames);
    w.u64(stats.foreign_frames);
    w.u64(stats.step_mean_ns);
    w.u64(stats.stack_high_water_bytes);
    w.bytes([0u8; STATS_RESERVED_LEN]);
    seal(&mut frame);
    frame
}

/// Decode a STATS frame of session `session`: the sequence number (count) and the node's report, or why the frame was
/// rejected (checked in the order of the module docs).
///
/// # Errors
///
/// [`LinkError::Length`] unless `frame` is [`STATS_FRAME_LEN`] bytes long, then
/// [`LinkError::Crc`], [`LinkError::Magic`], [`LinkError::Version`], [`LinkError::Kind`] (not
/// [`KIND_STATS`]; a CMD frame gives `Kind { found: KIND_CMD }`), and [`LinkError::Field`] for a
/// non-zero reserved byte.
pub fn decode_stats(frame: &[u8], session: u64) -> Result<(u32, NodeStats), LinkError> {
    let (seq, mut r) = open(frame, STATS_FRAME_LEN, KIND_STATS, session)?;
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
        foreign_frames: r.u64()?,
        step_mean_ns: r.u64()?,
        stack_high_water_bytes: r.u64()?,
    };
    if r.bytes::<STATS_RESERVED_LEN>()? != [0u8; STATS_RESERVED_LEN] {
        return Err(LinkError::Field);
    }
    r.finish()?;
    Ok((seq, stats))
}
