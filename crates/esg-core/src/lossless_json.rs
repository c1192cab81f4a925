//! `f64` values that survive a JSON round trip bit for bit, for files that esg reads back
//! ([`crate::ocp::VerificationJournal`]).
//!
//! A finite value is written as a JSON number: serde_json prints the shortest decimal that parses
//! back to the same `f64` (Ryū), and parses it back exactly (its `float_roundtrip` feature, which
//! this crate enables). JSON has no NaN or infinity — serde_json would write them as `null`, which
//! does not parse as a number — so they are written as the strings `"NaN"`, `"inf"` and `"-inf"`.
//! The NaN's payload is not kept (esg never reads it).
//!
//! The modules are for `#[serde(with = "…")]` on fields of the shape they name.

use serde::de::{self, Deserializer, Visitor};
use serde::ser::Serializer;
use serde::{Deserialize, Serialize};

/// One `f64`, written as described in the module documentation.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lossless(pub(crate) f64);

impl Serialize for Lossless {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let x = self.0;
        if x.is_finite() {
            serializer.serialize_f64(x)
        } else if x.is_nan() {
            serializer.serialize_str("NaN")
        } else if x > 0.0 {
            serializer.serialize_str("inf")
        } else {
            serializer.serialize_str("-inf")
        }
    }
}

impl<'de> Deserialize<'de> for Lossless {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Number;
        impl Visitor<'_> for Number {
            type Value = Lossless;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(r#"a number, "NaN", "inf" or "-inf""#)
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Lossless, E> {
                Ok(Lossless(v))
            }
            // serde_json gives integral literals (e.g. `3`, which it never writes for an f64 but a
            // person editing the file might) as integers.
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Lossless, E> {
                Ok(Lossless(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Lossless, E> {
                Ok(Lossless(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Lossless, E> {
                match v {
                    "NaN" => Ok(Lossless(f64::NAN)),
                    "inf" => Ok(Lossless(f64::INFINITY)),
                    "-inf" => Ok(Lossless(f64::NEG_INFINITY)),
                    _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
                }
            }
        }
        deserializer.deserialize_any(Number)
    }
}

/// A field of type `f64`.
pub(crate) mod scalar {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(x: &f64, serializer: S) -> Result<S::Ok, S::Error> {
        Lossless(*x).serialize(serializer)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
        Ok(Lossless::deserialize(deserializer)?.0)
    }
}

/// A field of type `Option<f64>` (`None` as `null`).
pub(crate) mod optional {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(x: &Option<f64>, serializer: S) -> Result<S::Ok, S::Error> {
        x.map(Lossless).serialize(serializer)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Option<f64>, D::Error> {
        Ok(Option::<Lossless>::deserialize(deserializer)?.map(|l| l.0))
    }
}

/// A field of type `Vec<f64>`.
pub(crate) mod vector {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(x: &[f64], serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(x.iter().map(|&v| Lossless(v)))
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<f64>, D::Error> {
        Ok(Vec::<Lossless>::deserialize(deserializer)?.into_iter().map(|l| l.0).collect())
    }
}

/// A field of type `Vec<Vec<f64>>` (rows).
pub(crate) mod rows {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(x: &[Vec<f64>], serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(x.iter().map(|row| row.iter().map(|&v| Lossless(v)).collect::<Vec<_>>()))
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<Vec<f64>>, D::Error> {
        Ok(Vec::<Vec<Lossless>>::deserialize(deserializer)?.into_iter().map(|row| row.into_iter().map(|l| l.0).collect()).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::Lossless;
    use proptest::prelude::*;

    fn round_trip(x: f64) -> f64 {
        let text = serde_json::to_string(&Lossless(x)).unwrap();
        serde_json::from_str::<Lossless>(&text).unwrap().0
    }

    proptest! {
        /// Any bit pattern that is not a NaN comes back with the same bits (the reference: the
        /// input's own bits), subnormals and −0 included.
        #[test]
        fn every_non_nan_value_comes_back_bit_for_bit(bits in any::<u64>()) {
            let x = f64::from_bits(bits);
            prop_assume!(!x.is_nan());
            prop_assert_eq!(round_trip(x).to_bits(), bits);
        }
    }

    #[test]
    fn non_finite_values_are_strings_and_come_back() {
        assert_eq!(serde_json::to_string(&Lossless(f64::NAN)).unwrap(), r#""NaN""#);
        assert_eq!(serde_json::to_string(&Lossless(f64::NEG_INFINITY)).unwrap(), r#""-inf""#);
        assert!(round_trip(f64::NAN).is_nan());
        assert_eq!(round_trip(f64::INFINITY), f64::INFINITY);
        assert_eq!(round_trip(f64::NEG_INFINITY), f64::NEG_INFINITY);
        assert!(serde_json::from_str::<Lossless>(r#""nan""#).is_err(), "only the three spellings written are read");
        assert!(serde_json::from_str::<Lossless>("null").is_err());
        assert_eq!(serde_json::from_str::<Lossless>("3").unwrap().0, 3.0);
    }
}
