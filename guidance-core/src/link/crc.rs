//! CRC-32/ISO-HDLC (ISO 3309 / ITU-T V.42 / IEEE 802.3, the zlib / gzip / PNG `crc32`), computed
//! bitwise without a table: reflected polynomial `0xEDB88320`, init and final XOR `0xFFFFFFFF`.
//! Parameters, check value, residue and the error-detection argument are in the
//! [link module docs](super#crc).

/// The reflected CRC-32 generator polynomial (`0x04C11DB7` bit-reversed).
pub const CRC32_POLY_REFLECTED: u32 = 0xEDB8_8320;

/// [`crc32`] of any valid frame taken whole, CRC field included (the CRC-32/ISO-HDLC residue
/// after the final XOR). A receiver may check a frame with `crc32(frame) == CRC32_RESIDUE`.
pub const CRC32_RESIDUE: u32 = 0x2144_DF1C;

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
