//! OMG CDR (XCDR1, "plain CDR"), the serialization of ROS 2 messages on the wire and in rosbag2
//! bags.
//!
//! A payload starts with the 4-byte encapsulation header: representation identifier
//! `00 01` (CDR little endian) or `00 00` (CDR big endian) and two option bytes `00 00`. Every
//! primitive is aligned to its own size (at most 8) **relative to the first byte after the
//! header**; padding bytes are zero. A string is a `uint32` length counting the terminating NUL,
//! the UTF-8 bytes and the NUL; a sequence is a `uint32` element count and the elements.
//! [`CdrWriter`] always writes little endian; [`CdrReader`] reads both byte orders.

use crate::error::InteropError;

/// The encapsulation header of a little-endian CDR payload.
pub const HEADER_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
/// Length of the encapsulation header [bytes].
const HEADER_LEN: usize = 4;

/// Serializes one message into a little-endian CDR payload.
#[derive(Clone, Debug)]
pub struct CdrWriter {
    buf: Vec<u8>,
}

impl Default for CdrWriter {
    fn default() -> Self {
        Self::new()
    }
}

impl CdrWriter {
    /// An empty payload (just the encapsulation header).
    pub fn new() -> Self {
        CdrWriter {
            buf: HEADER_LE.to_vec(),
        }
    }

    fn align(&mut self, n: usize) {
        while !(self.buf.len() - HEADER_LEN).is_multiple_of(n) {
            self.buf.push(0);
        }
    }

    /// A `uint32`.
    pub fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// An `int32`.
    pub fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float64`.
    pub fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `string` (length with the NUL, bytes, NUL).
    ///
    /// # Panics
    /// Never for strings shorter than 4 GiB (the length is a `uint32`).
    pub fn string(&mut self, s: &str) {
        self.seq_len(s.len() + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }

    /// The element count of a sequence.
    pub fn seq_len(&mut self, n: usize) {
        self.u32(u32::try_from(n).unwrap_or(u32::MAX));
    }

    /// A `float64[]`.
    pub fn f64_seq(&mut self, v: &[f64]) {
        self.seq_len(v.len());
        if !v.is_empty() {
            self.align(8);
        }
        for x in v {
            self.buf.extend_from_slice(&x.to_le_bytes());
        }
    }

    /// A `string[]`.
    pub fn string_seq<S: AsRef<str>>(&mut self, v: &[S]) {
        self.seq_len(v.len());
        for s in v {
            self.string(s.as_ref());
        }
    }

    /// The payload, header included.
    pub fn finish(self) -> Vec<u8> {
        self.buf
    }
}

/// Deserializes one CDR payload; every read is bounds-checked and fails with the offset.
#[derive(Clone, Debug)]
pub struct CdrReader<'a> {
    body: &'a [u8],
    pos: usize,
    little: bool,
    context: &'a str,
}

impl<'a> CdrReader<'a> {
    /// A reader of `payload` (header included); `context` names it in errors.
    pub fn new(payload: &'a [u8], context: &'a str) -> Result<Self, InteropError> {
        let err = |message: String| InteropError::Cdr {
            context: context.to_string(),
            offset: 0,
            message,
        };
        if payload.len() < HEADER_LEN {
            return Err(err(format!(
                "{} bytes, shorter than the 4-byte encapsulation header",
                payload.len()
            )));
        }
        let little = match (payload[0], payload[1]) {
            (0, 1) => true,
            (0, 0) => false,
            (a, b) => {
                return Err(err(format!(
                    "encapsulation {a:02x} {b:02x} is not plain CDR (00 00 big endian or 00 01 little endian)"
                )));
            }
        };
        Ok(CdrReader {
            body: &payload[HEADER_LEN..],
            pos: 0,
            little,
            context,
        })
    }

    fn error(&self, message: impl Into<String>) -> InteropError {
        InteropError::Cdr {
            context: self.context.to_string(),
            offset: self.pos,
            message: message.into(),
        }
    }

    fn align(&mut self, n: usize) {
        let rem = self.pos % n;
        if rem != 0 {
            self.pos += n - rem;
        }
    }

    fn take<const N: usize>(&mut self, what: &str) -> Result<[u8; N], InteropError> {
        self.align(N);
        let end = self.pos + N;
        let bytes = self.body.get(self.pos..end).ok_or_else(|| {
            self.error(format!(
                "truncated {what} (payload has {} bytes)",
                self.body.len()
            ))
        })?;
        let mut out = [0u8; N];
        out.copy_from_slice(bytes);
        self.pos = end;
        Ok(out)
    }

    /// A `uint32`.
    pub fn u32(&mut self) -> Result<u32, InteropError> {
        let b = self.take::<4>("uint32")?;
        Ok(if self.little {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    }

    /// An `int32`.
    pub fn i32(&mut self) -> Result<i32, InteropError> {
        let b = self.take::<4>("int32")?;
        Ok(if self.little {
            i32::from_le_bytes(b)
        } else {
            i32::from_be_bytes(b)
        })
    }

    /// A `float64`.
    pub fn f64(&mut self) -> Result<f64, InteropError> {
        let b = self.take::<8>("float64")?;
        Ok(if self.little {
            f64::from_le_bytes(b)
        } else {
            f64::from_be_bytes(b)
        })
    }

    /// The element count of a sequence whose elements take at least `min_size` bytes each
    /// (a count the rest of the payload cannot hold is an error, not an allocation).
    pub fn seq_len(&mut self, min_size: usize) -> Result<usize, InteropError> {
        let n = self.u32()? as usize;
        let left = self.body.len().saturating_sub(self.pos);
        if n.saturating_mul(min_size) > left {
            return Err(self.error(format!(
                "sequence of {n} elements does not fit the {left} bytes left"
            )));
        }
        Ok(n)
    }

    /// A `string`.
    pub fn string(&mut self) -> Result<String, InteropError> {
        let n = self.seq_len(1)?;
        if n == 0 {
            return Err(self.error("string length 0 (a CDR string counts its NUL)"));
        }
        let bytes = &self.body[self.pos..self.pos + n];
        if bytes[n - 1] != 0 {
            return Err(self.error("string without its terminating NUL"));
        }
        let s = std::str::from_utf8(&bytes[..n - 1])
            .map_err(|e| self.error(format!("string is not UTF-8: {e}")))?
            .to_string();
        self.pos += n;
        Ok(s)
    }

    /// A `float64[]`.
    pub fn f64_seq(&mut self) -> Result<Vec<f64>, InteropError> {
        let n = self.seq_len(8)?;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(self.f64()?);
        }
        Ok(v)
    }

    /// A `string[]`.
    pub fn string_seq(&mut self) -> Result<Vec<String>, InteropError> {
        let n = self.seq_len(5)?;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(self.string()?);
        }
        Ok(v)
    }

    /// Bytes read so far (after the header).
    pub fn position(&self) -> usize {
        self.pos
    }

    /// Bytes of the payload after the header.
    pub fn len(&self) -> usize {
        self.body.len()
    }

    /// `true` for a payload without a body.
    pub fn is_empty(&self) -> bool {
        self.body.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alignment_is_relative_to_the_payload_start() {
        // int32 at 0, string "ab" (len 3) at 4..11, then a float64 aligned to 16.
        let mut w = CdrWriter::new();
        w.i32(-2);
        w.string("ab");
        w.f64(1.5);
        let b = w.finish();
        let mut expect = HEADER_LE.to_vec();
        expect.extend_from_slice(&(-2i32).to_le_bytes());
        expect.extend_from_slice(&3u32.to_le_bytes());
        expect.extend_from_slice(b"ab\0");
        expect.extend_from_slice(&[0; 5]);
        expect.extend_from_slice(&1.5f64.to_le_bytes());
        assert_eq!(b, expect);
        let mut r = CdrReader::new(&b, "test").unwrap();
        assert_eq!(r.i32().unwrap(), -2);
        assert_eq!(r.string().unwrap(), "ab");
        assert_eq!(r.f64().unwrap(), 1.5);
        assert_eq!(r.position(), r.len());
    }

    #[test]
    fn empty_f64_sequence_has_no_padding() {
        let mut w = CdrWriter::new();
        w.f64_seq(&[]);
        w.u32(7);
        assert_eq!(w.finish().len(), 4 + 8);
    }

    #[test]
    fn big_endian_payloads_read() {
        let mut b = vec![0, 0, 0, 0];
        b.extend_from_slice(&5u32.to_be_bytes());
        b.extend_from_slice(&[0; 4]);
        b.extend_from_slice(&(-0.25f64).to_be_bytes());
        let mut r = CdrReader::new(&b, "be").unwrap();
        assert_eq!(r.u32().unwrap(), 5);
        assert_eq!(r.f64().unwrap(), -0.25);
    }

    #[test]
    fn malformed_payloads_are_typed_errors() {
        assert!(CdrReader::new(&[0, 1], "x").is_err());
        assert!(CdrReader::new(&[0, 0x10, 0, 0], "x").is_err());
        // A sequence count larger than the payload.
        let mut w = CdrWriter::new();
        w.u32(1_000_000);
        let b = w.finish();
        let e = CdrReader::new(&b, "msg 3").unwrap().f64_seq().unwrap_err();
        assert!(e.to_string().contains("msg 3"), "{e}");
        // A string missing its NUL.
        let mut b = HEADER_LE.to_vec();
        b.extend_from_slice(&2u32.to_le_bytes());
        b.extend_from_slice(b"ab");
        let e = CdrReader::new(&b, "s").unwrap().string().unwrap_err();
        assert!(e.to_string().contains("NUL"), "{e}");
        // Truncated float.
        let b = [0, 1, 0, 0, 1, 2, 3];
        assert!(CdrReader::new(&b, "t").unwrap().f64().is_err());
    }
}
