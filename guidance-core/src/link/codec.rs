//! Byte-level framing shared by every frame kind: a sequential little-endian [`Writer`] that
//! writes the header, [`seal`] that appends the CRC-32, and [`open`] that checks length, CRC,
//! magic, version and kind (the decoding order of the module docs) and returns a [`Reader`] over
//! the payload. Bounded, allocation-free and panic-free: a short buffer is an error, never an
//! out-of-bounds access.

use super::{crc32, LinkError, CRC_LEN, MAGIC, PROTOCOL_VERSION};
use crate::Phase;

/// Sequential writer over a frame buffer. Writes past the end are dropped (cannot happen: the
/// frame lengths are constants matched by the encoders, checked by the layout tests).
pub(super) struct Writer<'a> {
    rest: &'a mut [u8],
}

impl<'a> Writer<'a> {
    /// A writer at the start of `frame`, with the header of `kind`, `seq` and `session` written.
    pub(super) fn header(frame: &'a mut [u8], kind: u8, seq: u32, session: u64) -> Self {
        let mut w = Writer { rest: frame };
        w.bytes(MAGIC);
        w.u8(PROTOCOL_VERSION);
        w.u8(kind);
        w.u32(seq);
        w.u64(session);
        w
    }
    pub(super) fn bytes<const N: usize>(&mut self, value: [u8; N]) {
        let rest = core::mem::take(&mut self.rest);
        if let Some((head, tail)) = rest.split_first_chunk_mut::<N>() {
            *head = value;
            self.rest = tail;
        }
    }
    pub(super) fn u8(&mut self, v: u8) {
        self.bytes([v]);
    }
    pub(super) fn bool(&mut self, v: bool) {
        self.u8(u8::from(v));
    }
    pub(super) fn u32(&mut self, v: u32) {
        self.bytes(v.to_le_bytes());
    }
    pub(super) fn u64(&mut self, v: u64) {
        self.bytes(v.to_le_bytes());
    }
    pub(super) fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
}

/// Write the CRC of everything before the last [`CRC_LEN`] bytes into them.
pub(super) fn seal(frame: &mut [u8]) {
    if let Some((body, crc)) = frame.split_last_chunk_mut::<CRC_LEN>() {
        *crc = crc32(body).to_le_bytes();
    }
}

/// Sequential reader over the checked part of a frame.
pub(super) struct Reader<'a> {
    rest: &'a [u8],
}

impl Reader<'_> {
    /// Next `N` bytes. Running short cannot happen after the length check; it is reported as
    /// [`LinkError::Field`] rather than panicking.
    pub(super) fn bytes<const N: usize>(&mut self) -> Result<[u8; N], LinkError> {
        let (head, tail) = self.rest.split_first_chunk::<N>().ok_or(LinkError::Field)?;
        self.rest = tail;
        Ok(*head)
    }
    pub(super) fn u8(&mut self) -> Result<u8, LinkError> {
        Ok(u8::from_le_bytes(self.bytes()?))
    }
    pub(super) fn bool(&mut self) -> Result<bool, LinkError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(LinkError::Field),
        }
    }
    pub(super) fn phase(&mut self) -> Result<Phase, LinkError> {
        Phase::from_code(self.u8()?).ok_or(LinkError::Field)
    }
    pub(super) fn u32(&mut self) -> Result<u32, LinkError> {
        Ok(u32::from_le_bytes(self.bytes()?))
    }
    pub(super) fn u64(&mut self) -> Result<u64, LinkError> {
        Ok(u64::from_le_bytes(self.bytes()?))
    }
    pub(super) fn f64(&mut self) -> Result<f64, LinkError> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// Everything read: the layout was consumed exactly.
    pub(super) fn finish(self) -> Result<(), LinkError> {
        if self.rest.is_empty() {
            Ok(())
        } else {
            Err(LinkError::Field)
        }
    }
}

/// Check length, CRC, magic, version, kind and session (in this order); return the sequence
/// number and a reader positioned at the payload (the CRC field excluded).
pub(super) fn open(
    frame: &[u8],
    len: usize,
    kind: u8,
    session: u64,
) -> Result<(u32, Reader<'_>), LinkError> {
    let (seq, found, r) = open_any(frame, len, kind)?;
    if found != session {
        return Err(LinkError::Session {
            expected: session,
            found,
        });
    }
    Ok((seq, r))
}

/// [`open`] without the session check: the sequence number, the session nonce carried and the
/// payload reader.
pub(super) fn open_any(
    frame: &[u8],
    len: usize,
    kind: u8,
) -> Result<(u32, u64, Reader<'_>), LinkError> {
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
    let session = r.u64()?;
    Ok((seq, session, r))
}
