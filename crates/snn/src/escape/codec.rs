//! Angle codecs: how an angle becomes the vector an ensemble represents.

use super::angles::wrap_deg;
use crate::error::{SnnError, finite};

/// An angle codec.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Codec {
    /// The paper's 1-D value `angle / 180` (the ±180 wrap is a discontinuity).
    #[default]
    Linear1d,
    /// `(cos, sin)` of the angle, decoded with atan2: wrap-safe.
    CosSin,
}

impl Codec {
    /// Dimensions of the encoded value.
    pub fn dimensions(&self) -> usize {
        match self {
            Codec::Linear1d => 1,
            Codec::CosSin => 2,
        }
    }

    /// Encodes an angle in degrees.
    pub fn encode(&self, angle_deg: f64, out: &mut [f64]) -> Result<(), SnnError> {
        finite("angle_deg", angle_deg)?;
        self.encode_unchecked(angle_deg, out);
        Ok(())
    }

    pub(crate) fn encode_unchecked(&self, angle_deg: f64, out: &mut [f64]) {
        match self {
            Codec::Linear1d => out[0] = wrap_deg(angle_deg) / 180.0,
            Codec::CosSin => {
                let (s, c) = angle_deg.to_radians().sin_cos();
                out[0] = c;
                out[1] = s;
            }
        }
    }

    /// Decodes a represented value to degrees (1-D values are not wrapped,
    /// so an overshoot past ±180 stays visible).
    pub fn decode(&self, value: &[f64]) -> f64 {
        match self {
            Codec::Linear1d => value[0] * 180.0,
            Codec::CosSin => value[1].atan2(value[0]).to_degrees(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        for codec in [Codec::Linear1d, Codec::CosSin] {
            let mut v = [0.0; 2];
            for a in [-171.0, -90.0, 0.0, 33.0, 179.0] {
                codec.encode(a, &mut v).unwrap();
                assert!((codec.decode(&v) - a).abs() < 1e-9);
            }
        }
        assert!(Codec::CosSin.encode(f64::NAN, &mut [0.0; 2]).is_err());
    }
}
