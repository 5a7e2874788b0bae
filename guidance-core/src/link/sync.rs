//! Stream framing that resynchronizes: [`FrameScanner`] finds whole frames in a byte stream (a
//! pipe, a TCP connection, a UART) whatever was lost, inserted or corrupted before them.
//!
//! A frame starts with the 3-byte **sync word** `"SG"` + [`PROTOCOL_VERSION`] followed by a known
//! kind byte, which fixes the frame's length ([`frame_len`]). The scanner
//!
//! 1. discards every byte before the first position that can start a frame (reported as
//!    [`Scan::Skipped`]);
//! 2. at a candidate start, waits until the whole frame is buffered and checks the CRC over it
//!    (the residue, [`CRC32_RESIDUE`]): a match is a frame ([`Scan::Frame`]), a mismatch discards
//!    **one** byte only (a false candidate inside garbage can never swallow the real frame that
//!    follows) and scanning resumes.
//!
//! So a stray byte, a truncated frame or a run of garbage costs at most the frames it overlaps:
//! the first intact frame after it is found at its own sync word. A corrupted frame is skipped
//! whole (its bytes reported as skipped), and the next one is found where it starts. Fixed
//! buffer, no allocation, no panic: usable on the flight computer.

use super::{
    crc32, CMD_FRAME_LEN, CRC32_RESIDUE, KIND_BYE, KIND_CMD, KIND_HELLO, KIND_NAV, KIND_STATS,
    KIND_WELCOME, MAGIC, NAV_FRAME_LEN, PROTOCOL_VERSION,
};

/// Length of the longest frame, bytes (the CMD stream's, 128).
pub const MAX_FRAME_LEN: usize = CMD_FRAME_LEN;

/// Bytes a [`FrameScanner`] buffers (two longest frames).
pub const SCANNER_CAPACITY: usize = 2 * MAX_FRAME_LEN;

/// Sync word: the first three bytes of every frame (magic `"SG"`, protocol version).
pub const SYNC: [u8; 3] = [MAGIC[0], MAGIC[1], PROTOCOL_VERSION];

/// Length, bytes, of a frame of kind `kind`; `None` for a byte that names no kind.
#[must_use]
pub const fn frame_len(kind: u8) -> Option<usize> {
    match kind {
        KIND_NAV | KIND_BYE | KIND_HELLO => Some(NAV_FRAME_LEN),
        KIND_CMD | KIND_STATS | KIND_WELCOME => Some(CMD_FRAME_LEN),
        _ => None,
    }
}

/// One result of [`FrameScanner::scan`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scan {
    /// A whole frame with a valid CRC, this many bytes, copied to the caller's buffer (decode it
    /// with the decoder of its kind).
    Frame(usize),
    /// This many bytes were discarded (not the start of a valid frame).
    Skipped(usize),
    /// Nothing more can be decided before more bytes are pushed.
    NeedMore,
}

/// Finds CRC-valid frames in a byte stream (see the module docs).
#[derive(Debug, Clone)]
pub struct FrameScanner {
    buf: [u8; SCANNER_CAPACITY],
    len: usize,
}

impl Default for FrameScanner {
    fn default() -> Self {
        Self::new()
    }
}

impl FrameScanner {
    /// An empty scanner.
    #[must_use]
    pub const fn new() -> Self {
        Self {
            buf: [0; SCANNER_CAPACITY],
            len: 0,
        }
    }

    /// Bytes buffered and not yet resolved.
    #[must_use]
    pub fn buffered(&self) -> usize {
        self.len
    }

    /// Append as many of `bytes` as fit; returns how many were taken (call [`Self::scan`] until
    /// [`Scan::NeedMore`] to make room).
    pub fn push(&mut self, bytes: &[u8]) -> usize {
        let free = self.buf.get_mut(self.len..).unwrap_or_default();
        let n = free.len().min(bytes.len());
        if let (Some(dst), Some(src)) = (free.get_mut(..n), bytes.get(..n)) {
            dst.copy_from_slice(src);
            self.len += n;
            n
        } else {
            0
        }
    }

    /// Drop the first `n` buffered bytes.
    fn consume(&mut self, n: usize) {
        let n = n.min(self.len);
        self.buf.copy_within(n..self.len, 0);
        self.len -= n;
    }

    /// Whether a frame can start at `at` as far as the bytes buffered tell (sync word and kind).
    fn may_start(&self, at: usize) -> bool {
        let have = self.buf.get(at..self.len).unwrap_or_default();
        let sync_ok = have.iter().zip(SYNC.iter()).all(|(a, b)| a == b);
        let kind_ok = have.get(SYNC.len()).is_none_or(|&k| frame_len(k).is_some());
        sync_ok && kind_ok
    }

    /// Resolve the bytes buffered: the next frame (copied into `out`), a count of discarded
    /// bytes, or [`Scan::NeedMore`].
    pub fn scan(&mut self, out: &mut [u8; MAX_FRAME_LEN]) -> Scan {
        if self.len == 0 {
            return Scan::NeedMore;
        }
        let start = (0..self.len)
            .find(|&i| self.may_start(i))
            .unwrap_or(self.len);
        if start > 0 {
            self.consume(start);
            return Scan::Skipped(start);
        }
        let Some(n) = self.buf.get(SYNC.len()).and_then(|&k| frame_len(k)) else {
            return Scan::NeedMore; // a sync prefix, kind not yet here
        };
        if n > self.len {
            return Scan::NeedMore;
        }
        let (Some(frame), Some(dst)) = (self.buf.get(..n), out.get_mut(..n)) else {
            return Scan::NeedMore;
        };
        if crc32(frame) == CRC32_RESIDUE {
            dst.copy_from_slice(frame);
            self.consume(n);
            Scan::Frame(n)
        } else {
            self.consume(1);
            Scan::Skipped(1)
        }
    }
}
