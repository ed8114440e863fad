//! The length unit of an input file. Meshes stay in their input units
//! through the whole pipeline (a segment OBJ is written in them, so it
//! overlays its input); patterns, DXF, SVG and every length of the report
//! are converted to millimetres, the unit of cutting tables.
use serde::{Deserialize, Serialize};

/// The unit an input mesh's coordinates are in (`[mesh] units`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    #[default]
    Mm,
    Cm,
    M,
    In,
}

/// Objects a scanner line flattens are between these sizes (largest
/// bounding-box side, mm): a nose is a few centimetres, a car shell a few
/// metres. Outside, the units are more likely wrong than the object.
pub const PLAUSIBLE_MM: (f64, f64) = (5.0, 5000.0);

impl Units {
    pub const ALL: [Units; 4] = [Units::Mm, Units::Cm, Units::M, Units::In];

    /// Millimetres in one unit.
    pub fn mm_per_unit(self) -> f64 {
        match self {
            Units::Mm => 1.0,
            Units::Cm => 10.0,
            Units::M => 1000.0,
            Units::In => 25.4,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Units::Mm => "mm",
            Units::Cm => "cm",
            Units::M => "m",
            Units::In => "in",
        }
    }

    /// A warning when an object whose largest side is `size` (in these
    /// units) is implausibly small or large for a scan, naming the unit
    /// that would make it plausible (the one bringing it nearest to
    /// 300 mm, a head); `None` when it is plausible as it is.
    pub fn implausible(self, size: f64) -> Option<String> {
        let mm = size * self.mm_per_unit();
        if (PLAUSIBLE_MM.0..=PLAUSIBLE_MM.1).contains(&mm) || !mm.is_finite() {
            return None;
        }
        let likely = Units::ALL.into_iter().min_by(|a, b| {
            let off = |u: Units| (size * u.mm_per_unit() / 300.0).ln().abs();
            off(*a).total_cmp(&off(*b))
        })?;
        let (lo, hi) = PLAUSIBLE_MM;
        let which = if mm < lo { "small" } else { "large" };
        let hint = if likely == self {
            String::new()
        } else {
            format!(
                "; is the file in {} (set [mesh] units = \"{}\")?",
                likely.name(),
                likely.name()
            )
        };
        Some(format!(
            "the part is {mm:.4} mm across (read as {}), implausibly {which} for a scan ({lo}..{hi} mm){hint}",
            self.name()
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn millimetres_per_unit() {
        assert_eq!(Units::M.mm_per_unit(), 1000.0);
        assert_eq!(Units::In.mm_per_unit(), 25.4);
        assert_eq!(Units::default(), Units::Mm);
    }

    #[test]
    fn a_head_in_metres_read_as_mm_is_flagged_with_the_likely_unit() {
        let w = Units::Mm.implausible(0.25).unwrap();
        assert!(w.contains("units = \"m\""), "{w}");
        assert!(Units::M.implausible(0.25).is_none());
        assert!(Units::Mm.implausible(250.0).is_none());
        let w = Units::M.implausible(250.0).unwrap();
        assert!(w.contains("large") && w.contains("units = \"mm\""), "{w}");
    }
}
