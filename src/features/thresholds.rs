//! The thresholds ε1..ε4 of eqs. (4), (6), (9) and (12).
//!
//! The paper tunes them by hand per model ("defined based on the model shape
//! to generate enough feature vertices"). flatcut lets each be an explicit
//! value, the sign test `"positive"`, or a quantile of the feature's own
//! distribution over the model (NOTES.md decision 8), so that no one has to
//! tune by hand and the same setting means the same thing on a 1 mm and on a
//! 1 m mesh.
use std::fmt;

use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// "0+": what `"positive"` means. P, T and ϖ are dimensionless (cosines,
/// radians) and H is a length times an angle, so it is scaled by the mean edge
/// length. 1e-9 is far above the rounding of a flat or developable mesh
/// (≈1e-15) and far below any bend a scanner can see.
pub const NOISE: f64 = 1e-9;

/// How one threshold εk is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Threshold {
    /// An explicit value, used as given.
    Value(f64),
    /// Just above 0 (above rounding noise): the sign test, "concave at all".
    Positive,
    /// The q-quantile (0 ≤ q ≤ 1) of the feature's own distribution over the
    /// model (P and H over vertices, T over interior edges, ϖ over interior
    /// vertices), but never below the `"positive"` floor.
    Quantile(f64),
}

impl Threshold {
    /// The value of this threshold for a feature whose values over the model
    /// `values` yields (only called for a quantile) and whose "0+" is `floor`.
    pub fn resolve(self, floor: f64, values: impl FnOnce() -> Vec<f64>) -> f64 {
        match self {
            Threshold::Value(x) => x,
            Threshold::Positive => floor,
            Threshold::Quantile(q) => quantile(values(), q).map_or(floor, |x| x.max(floor)),
        }
    }
}

/// The q-quantile of `v` by nearest rank (the value at index
/// round(q·(n − 1)) of the sorted values), in O(n); `None` when `v` is empty.
pub fn quantile(mut v: Vec<f64>, q: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let k = ((v.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
    let (_, x, _) = v.select_nth_unstable_by(k, f64::total_cmp);
    Some(*x)
}

impl Serialize for Threshold {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match *self {
            Threshold::Value(x) => s.serialize_f64(x),
            Threshold::Positive => s.serialize_str("positive"),
            Threshold::Quantile(q) => {
                let mut m = s.serialize_map(Some(1))?;
                m.serialize_entry("quantile", &q)?;
                m.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for Threshold {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(ThresholdVisitor)
    }
}

struct ThresholdVisitor;

impl ThresholdVisitor {
    fn value<E: de::Error>(x: f64) -> Result<Threshold, E> {
        if x.is_finite() {
            Ok(Threshold::Value(x))
        } else {
            Err(E::custom("a threshold must be a finite number"))
        }
    }
}

impl<'de> Visitor<'de> for ThresholdVisitor {
    type Value = Threshold;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(r#"a number, "positive", or { quantile = q } with 0 <= q <= 1"#)
    }

    fn visit_f64<E: de::Error>(self, x: f64) -> Result<Threshold, E> {
        Self::value(x)
    }

    fn visit_i64<E: de::Error>(self, x: i64) -> Result<Threshold, E> {
        Self::value(x as f64)
    }

    fn visit_u64<E: de::Error>(self, x: u64) -> Result<Threshold, E> {
        Self::value(x as f64)
    }

    fn visit_str<E: de::Error>(self, s: &str) -> Result<Threshold, E> {
        match s {
            "positive" => Ok(Threshold::Positive),
            _ => Err(E::invalid_value(de::Unexpected::Str(s), &self)),
        }
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Threshold, A::Error> {
        let mut q = None;
        while let Some(key) = map.next_key::<String>()? {
            if key != "quantile" || q.is_some() {
                return Err(de::Error::custom(format!(
                    "unexpected key {key:?}: expected {{ quantile = q }}"
                )));
            }
            q = Some(map.next_value::<f64>()?);
        }
        match q {
            Some(q) if (0.0..=1.0).contains(&q) => Ok(Threshold::Quantile(q)),
            Some(q) => Err(de::Error::custom(format!("quantile {q} is outside 0..=1"))),
            None => Err(de::Error::missing_field("quantile")),
        }
    }
}
