//! Compact binary arrays for the page: little-endian `i16` (quantized with a scale) or `f32`,
//! base64 text inside the scene's JSON. A pose costs 14 bytes instead of about 60 characters of
//! decimal text, which keeps a page of several runs at 50 Hz to a few megabytes.

use base64::Engine;
use serde::Serialize;

/// A numeric array as the page decodes it: `value = stored * scale`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Packed {
    /// `i16` or `f32`.
    pub dtype: &'static str,
    /// Multiply the stored numbers by this.
    pub scale: f64,
    /// Number of values.
    pub len: usize,
    /// The little-endian bytes, base64.
    pub data: String,
}

/// `values / scale` rounded to `i16` (saturating at the ends of its range).
pub fn pack_i16(values: impl IntoIterator<Item = f64>, scale: f64) -> Packed {
    let mut bytes = Vec::new();
    let mut len = 0;
    for v in values {
        let q = (v / scale).round().clamp(-32767.0, 32767.0) as i16;
        bytes.extend_from_slice(&q.to_le_bytes());
        len += 1;
    }
    Packed {
        dtype: "i16",
        scale,
        len,
        data: base64::engine::general_purpose::STANDARD.encode(bytes),
    }
}

/// `values / scale` as `f32`.
pub fn pack_f32(values: impl IntoIterator<Item = f64>, scale: f64) -> Packed {
    let mut bytes = Vec::new();
    let mut len = 0;
    for v in values {
        bytes.extend_from_slice(&((v / scale) as f32).to_le_bytes());
        len += 1;
    }
    Packed {
        dtype: "f32",
        scale,
        len,
        data: base64::engine::general_purpose::STANDARD.encode(bytes),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_within_the_quantum() {
        let v = [0.0, 0.123456, -1.5, 3.2766];
        let p = pack_i16(v, 1e-4);
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(&p.data)
            .unwrap();
        assert_eq!(p.len, 4);
        for (k, x) in v.iter().enumerate() {
            let q = i16::from_le_bytes([bytes[2 * k], bytes[2 * k + 1]]);
            assert!((f64::from(q) * p.scale - x).abs() <= 0.5e-4 + 1e-12);
        }
        let p = pack_f32([1.25, -2.0], 1.0);
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(&p.data)
            .unwrap();
        assert_eq!(f32::from_le_bytes(bytes[4..8].try_into().unwrap()), -2.0);
    }
}
