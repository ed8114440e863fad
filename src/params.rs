//! Everything a job needs besides its input: each stage's parameter struct
//! (defined in its stage), gathered into [`JobParams`]. It sits below the
//! stages that take the whole set (`refine`, `report`, `pipeline`) and above
//! the stages that own their part, so the imports point one way.
//!
//! [`PatternParams`] is defined here rather than in `export`, whose cut
//! files it describes: `export` sits above `refine`, which takes the whole
//! set, so the struct must live below both.
use serde::{Deserialize, Serialize};

use crate::cut::CutParams;
use crate::features::FeatureParams;
use crate::flatten::{FlattenParams, Pattern};
use crate::mesh::ReadOptions;
use crate::nest::NestParams;
use crate::surface::{Side, Surface};

/// Everything a job needs besides its input.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct JobParams {
    pub read: ReadOptions,
    pub features: FeatureParams,
    pub cut: CutParams,
    pub flatten: FlattenParams,
    pub refine: RefineParams,
    pub pattern: PatternParams,
    pub nest: NestParams,
}

/// `[refine]`: the refinement's policy (module `refine`), what a piece must
/// reach and what may be spent on it. Defined here, below `refine`, because
/// `refine` takes the whole [`JobParams`]. The budget of pieces is `[cut]
/// max_segments`, which the paper's cuts stop at too.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RefineParams {
    /// A piece meets the target when its `edge_max` is at most this (and
    /// it has no flips and no overlaps); others are refined.
    pub edge_max_target: f64,
    /// A cut or dart is kept only when it makes the piece better by this
    /// share ([`crate::refine::Badness::improves_on`]: fewer flaws, or the
    /// worst `edge_max` that much lower with `edge_rms` no higher, or, while
    /// `edge_rms` is above the target, `edge_rms` that much lower); so is
    /// the cut segmentation as a whole against the input uncut.
    pub min_gain: f64,
    /// Most darts (slits from the boundary to a cone point) one piece gets.
    pub max_darts: usize,
    /// A piece whose `edge_p99` is above this is not a pattern anyone can
    /// form back (1 % of its edge length off by more than this share), like
    /// one that folds: it is split even beyond `max_segments`, rather than
    /// published as it is; so is one that is over it only once its seams
    /// are held.
    pub unusable_edge_p99: f64,
    /// Pieces beyond `max_segments` that splitting unusable pieces may add
    /// (each split of a large folded piece flattens its parts again: on the
    /// 203k-triangle dragon unbounded splitting once took 235 s instead of
    /// 17, 8 extra pieces 106 s and 4 extra 44 s, all three to the same
    /// worst edge_max).
    pub extra_segments: usize,
    /// How far a seam's sides may differ from each other and from the 3D
    /// curve, relative to its length (report.json `seams[].mismatch`): a
    /// job with a seam beyond it says so in its warnings.
    pub seam_tolerance: f64,
}

impl Default for RefineParams {
    fn default() -> Self {
        Self {
            edge_max_target: 0.02,
            min_gain: 0.1,
            max_darts: 4,
            unusable_edge_p99: 0.5,
            extra_segments: 4,
            seam_tolerance: 0.005,
        }
    }
}

impl RefineParams {
    /// Whether `pattern` is usable as is: `edge_max` within the target, no
    /// flipped triangle, no boundary overlap.
    pub fn meets_target(&self, pattern: &Pattern) -> bool {
        pattern.distortion.edge_max <= self.edge_max_target && pattern.flaws() == 0
    }

    /// Whether `pattern` may be refined beyond the piece budget: it folds,
    /// overlaps, or misses by more than `unusable_edge_p99` on 1 % of its
    /// edge length.
    pub fn unusable(&self, pattern: &Pattern) -> bool {
        let p99 = pattern.distortion.edge_p99;
        pattern.flaws() > 0 || p99.is_nan() || p99 > self.unusable_edge_p99
    }
}

/// Which direction a piece's grain line follows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Grain {
    /// The pattern's principal axis (its long direction, on x in the
    /// pattern's frame).
    #[default]
    Principal,
    /// The scan's x, y or z axis, carried onto each piece by its flattening
    /// (the area-weighted image of the axis' tangential part), so a
    /// garment's vertical stays vertical on every piece.
    X,
    Y,
    Z,
}

/// The layout of the DXF cut files.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DxfFlavour {
    /// Named layers (CUT, SEW, NOTCH, GRAIN, TEXT, DART), entities in model
    /// space.
    #[default]
    Plain,
    /// The ASTM D6673 / AAMA layout garment systems exchange: the piece as a
    /// block inserted once, numbered layers (1 cut line, 14 sew line, 4
    /// notches, 7 grain line, 8 internal lines: darts, 15 text) and the
    /// piece's name as `Piece Name:` text.
    Aama,
}

/// `[pattern]`: what the cut files carry besides the flattened outline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PatternParams {
    /// The cut line lies this far outside the sew line (the flattened
    /// seam), mm; 0 cuts on the seam line.
    pub seam_allowance_mm: f64,
    /// Notches along a seam at most this far apart (mm of the 3D seam),
    /// spread evenly between the notches at its two ends.
    pub notch_spacing_mm: f64,
    pub grain: Grain,
    pub dxf_flavour: DxfFlavour,
    /// Sheet thickness, mm (0: a thin sheet, the scan is flattened).
    pub thickness_mm: f64,
    /// The surface flattened: the scan, or the sheet's mid-surface.
    pub surface: Surface,
    /// The side of an open scan the sheet lies on.
    pub side: Side,
}

impl PatternParams {
    /// The offset along the normals to the mid-surface in input units
    /// (`k` mm per unit), or `None` when the scan itself is flattened.
    pub fn mid_offset(&self, k: f64) -> Option<f64> {
        (self.surface == Surface::Mid && self.thickness_mm > 0.0)
            .then(|| 0.5 * self.thickness_mm / k)
    }
}

impl Default for PatternParams {
    fn default() -> Self {
        Self {
            seam_allowance_mm: 0.0,
            notch_spacing_mm: 50.0,
            grain: Grain::Principal,
            dxf_flavour: DxfFlavour::Plain,
            thickness_mm: 0.0,
            surface: Surface::Scan,
            side: Side::Auto,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_thick_mid_surface_is_offset() {
        let p = PatternParams {
            thickness_mm: 8.0,
            ..Default::default()
        };
        assert_eq!(p.mid_offset(1.0), None);
        let mid = PatternParams {
            surface: Surface::Mid,
            ..p
        };
        assert_eq!(mid.mid_offset(10.0), Some(0.4));
    }
}
