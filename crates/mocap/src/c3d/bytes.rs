//! Bounds-checked binary decoding for the three C3D processor types.

use crate::error::{MocapError, Result};
use std::path::Path;

/// Processor (byte order and float format) a C3D file was written for: parameter-section
/// byte 4 is 84 (Intel), 85 (DEC) or 86 (MIPS/SGI).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Processor {
    /// Little-endian integers, IEEE-754 little-endian floats.
    Intel,
    /// Little-endian integers, DEC VAX F_floating floats (converted exactly to IEEE).
    Dec,
    /// Big-endian integers, IEEE-754 big-endian floats (MIPS / SGI).
    Mips,
}

impl Processor {
    /// From the processor byte (84, 85, 86).
    pub fn from_byte(b: u8) -> Option<Processor> {
        match b {
            84 => Some(Processor::Intel),
            85 => Some(Processor::Dec),
            86 => Some(Processor::Mips),
            _ => None,
        }
    }

    /// The processor byte written in the file.
    pub fn byte(self) -> u8 {
        match self {
            Processor::Intel => 84,
            Processor::Dec => 85,
            Processor::Mips => 86,
        }
    }

    /// Human name ("Intel", "DEC", "MIPS/SGI").
    pub fn name(self) -> &'static str {
        match self {
            Processor::Intel => "Intel",
            Processor::Dec => "DEC",
            Processor::Mips => "MIPS/SGI",
        }
    }

    /// Decodes a 16-bit unsigned word.
    #[inline]
    pub fn u16(self, b: [u8; 2]) -> u16 {
        match self {
            Processor::Mips => u16::from_be_bytes(b),
            _ => u16::from_le_bytes(b),
        }
    }

    /// Decodes a 16-bit signed word.
    #[inline]
    pub fn i16(self, b: [u8; 2]) -> i16 {
        self.u16(b) as i16
    }

    /// Decodes a 32-bit float (DEC F_floating converted to IEEE; exact, in f64).
    #[inline]
    pub fn f32(self, b: [u8; 4]) -> f64 {
        match self {
            Processor::Intel => f32::from_le_bytes(b) as f64,
            Processor::Mips => f32::from_be_bytes(b) as f64,
            Processor::Dec => dec_f_to_f64(b),
        }
    }
}

/// Converts a DEC VAX F_floating number (as stored: two little-endian 16-bit words, the first
/// holding sign, 8-bit exponent with bias 128 and the 7 high fraction bits) to f64.
/// Value = (-1)^s * 0.1f (binary, hidden leading 1 after the point) * 2^(e-128);
/// exponent 0 means zero (the "reserved operand" with sign 1 is returned as NaN).
#[inline]
pub fn dec_f_to_f64(b: [u8; 4]) -> f64 {
    let word0 = u16::from_le_bytes([b[0], b[1]]) as u32;
    let word1 = u16::from_le_bytes([b[2], b[3]]) as u32;
    let bits = (word0 << 16) | word1;
    let sign = bits >> 31;
    let exp = ((bits >> 23) & 0xff) as i32;
    let frac = bits & 0x7f_ffff;
    if exp == 0 {
        return if sign == 1 { f64::NAN } else { 0.0 };
    }
    // (1 + frac/2^23) * 2^(exp - 129)
    let m = 1.0 + frac as f64 / 8_388_608.0;
    let v = m * 2f64.powi(exp - 129);
    if sign == 1 {
        -v
    } else {
        v
    }
}

/// A byte slice with the file name, for bounds-checked reads that fail with a byte offset.
pub(crate) struct Bytes<'a> {
    pub data: &'a [u8],
    pub path: &'a Path,
}

impl<'a> Bytes<'a> {
    pub fn err(&self, off: usize, msg: impl Into<String>) -> MocapError {
        MocapError::byte(self.path, off as u64, msg)
    }

    pub fn slice(&self, off: usize, len: usize, what: &str) -> Result<&'a [u8]> {
        off.checked_add(len)
            .and_then(|end| self.data.get(off..end))
            .ok_or_else(|| {
                self.err(
                    off,
                    format!(
                        "the file ends (at {} bytes) inside {what} ({len} bytes needed)",
                        self.data.len()
                    ),
                )
            })
    }

    pub fn u8(&self, off: usize, what: &str) -> Result<u8> {
        Ok(self.slice(off, 1, what)?[0])
    }

    pub fn arr2(&self, off: usize, what: &str) -> Result<[u8; 2]> {
        let s = self.slice(off, 2, what)?;
        Ok([s[0], s[1]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dec_floats() {
        // 1.0 in VAX F: exponent 129, fraction 0 -> word0 = 0x4080, word1 = 0
        assert_eq!(dec_f_to_f64([0x80, 0x40, 0, 0]), 1.0);
        assert_eq!(dec_f_to_f64([0x80, 0xC0, 0, 0]), -1.0);
        // 0.5: exponent 128
        assert_eq!(dec_f_to_f64([0x00, 0x40, 0, 0]), 0.5);
        assert_eq!(dec_f_to_f64([0, 0, 0, 0]), 0.0);
        // relation with IEEE: VAX bits reinterpreted as IEEE (words swapped) = 4 * value
        for x in [1.5f32, -3.25, 1234.5678, 1e-20, 3e30] {
            let ieee = (x * 4.0).to_bits();
            let word0 = (ieee >> 16) as u16;
            let word1 = ieee as u16;
            let w0 = word0.to_le_bytes();
            let w1 = word1.to_le_bytes();
            assert_eq!(dec_f_to_f64([w0[0], w0[1], w1[0], w1[1]]), x as f64);
        }
        // the largest VAX exponent (255) is a finite number, not infinity
        assert!(dec_f_to_f64([0xff, 0x7f, 0xff, 0xff]).is_finite());
    }
}
