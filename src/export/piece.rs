//! One piece as the cut files draw it, in mm in the pattern's frame (y up):
//! sew line, cut line, notches, dart legs, grain line and label. The DXF,
//! the SVG and the preview draw this one description, so they agree.
use super::allowance::cut_line;
use super::notches::{Notch, runs};
use super::seams::Seam;
use super::svg::PatternView;
use crate::params::PatternParams;
use crate::report::SeamKind;

/// How deep a notch goes into the piece when there is no allowance to cut
/// it into, mm.
pub const NOTCH_DEPTH: f64 = 3.0;

/// The piece's label: lines of text in a box centred on `at`.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub at: [f64; 2],
    /// Text height, mm.
    pub height: f64,
    pub lines: Vec<String>,
}

impl Label {
    /// The box the label's text fills, `[min x, min y, max x, max y]`
    /// (a character [`super::labels::CHAR_WIDTH`] of the height wide).
    pub fn bounds(&self) -> [f64; 4] {
        let chars = self
            .lines
            .iter()
            .map(|l| l.chars().count())
            .max()
            .unwrap_or(0);
        let (w, h) = (
            super::labels::CHAR_WIDTH * self.height * chars as f64,
            LINE * self.height * self.lines.len() as f64,
        );
        [
            self.at[0] - 0.5 * w,
            self.at[1] - 0.5 * h,
            self.at[0] + 0.5 * w,
            self.at[1] + 0.5 * h,
        ]
    }

    /// The baseline's left end of each line, top line first.
    pub fn baselines(&self) -> impl Iterator<Item = ([f64; 2], &str)> {
        let b = self.bounds();
        self.lines.iter().enumerate().map(move |(i, l)| {
            (
                [b[0], b[3] - (i as f64 + 0.8) * LINE * self.height],
                l.as_str(),
            )
        })
    }
}

/// Line spacing, in text heights.
const LINE: f64 = 1.4;

/// One piece's cut-file geometry (mm).
#[derive(Clone, Debug)]
pub struct CutPiece {
    pub id: usize,
    /// The flattened seam: the outline of the pattern.
    pub sew: Vec<[f64; 2]>,
    /// The line to cut: `sew` offset outward by `allowance` (`sew` itself
    /// at 0).
    pub cut: Vec<[f64; 2]>,
    pub allowance: f64,
    pub notches: Vec<Notch>,
    /// The seams to other pieces: (seam id, piece across).
    pub partners: Vec<(usize, usize)>,
    /// Each dart's two legs, as polylines from the mouth to the apex or
    /// back.
    pub darts: Vec<Vec<[f64; 2]>>,
    /// The grain line's two ends (a double-headed arrow).
    pub grain: [[f64; 2]; 2],
    pub label: Label,
}

impl CutPiece {
    /// The cut-file geometry of piece `p` (`k` mm per input unit) with its
    /// `notches` ([`super::notches::place_all`]); `seams` from
    /// [`super::seams::sides`] name its partners; `job` heads the label.
    pub fn build(
        p: &PatternView,
        seams: &[Seam],
        notches: Vec<Notch>,
        params: &PatternParams,
        job: &str,
        k: f64,
    ) -> Self {
        let uv = |v: u32| p.pattern.uv[v as usize].map(|c| c * k);
        let sew: Vec<[f64; 2]> = p.pattern.outline.iter().map(|&v| uv(v)).collect();
        let cut = cut_line(&sew, params.seam_allowance_mm);
        let mine = || seams.iter().filter(|s| s.pieces.contains(&p.id));
        let darts = mine()
            .filter(|s| s.kind == SeamKind::Dart)
            .flat_map(|s| s.sides.iter())
            .flat_map(|side| runs(&side.edges))
            .map(|run| {
                std::iter::once(run[0].0)
                    .chain(run.iter().map(|e| e.1))
                    .map(uv)
                    .collect()
            })
            .collect();
        let partners: Vec<(usize, usize)> = seams
            .iter()
            .enumerate()
            .filter(|(_, s)| s.kind == SeamKind::Seam)
            .filter_map(|(i, s)| {
                let mut others = s.pieces.iter().filter(|&&q| q != p.id);
                s.pieces
                    .contains(&p.id)
                    .then(|| others.next().map(|&q| (i, q)))?
            })
            .collect();
        let names: Vec<String> = partners.iter().map(|p| format!("{:02}", p.1)).collect();
        let dart_count = mine().filter(|s| s.kind == SeamKind::Dart).count();
        let mut lines = vec![
            format!("{job} piece {:02}", p.id),
            format!("area {:.0} mm2", p.pattern.area_2d * k * k),
            format!(
                "{} seam{}{}{}",
                names.len(),
                if names.len() == 1 { "" } else { "s" },
                if names.is_empty() { "" } else { ": " },
                names.join(" ")
            ),
        ];
        if dart_count > 0 {
            lines.push(format!(
                "{dart_count} dart{}",
                if dart_count == 1 { "" } else { "s" }
            ));
        }
        let b = super::svg::bbox(sew.iter().copied());
        let height = ((b[2] - b[0]).max(b[3] - b[1]) / 40.0).clamp(1.5, 10.0);
        let inner = inner_point(p, &sew, k);
        // the label at the most inner point, as large as fits inside (down
        // to a third of its size; smaller still would not be read)
        let mut label = Label {
            at: inner,
            height,
            lines,
        };
        for shrink in [1.0, 0.8, 0.65, 0.5, 0.4, 1.0 / 3.0] {
            label.height = height * shrink;
            let quad = super::labels::box_quad(label.bounds());
            if super::labels::inside_clear(&sew, &quad) {
                break;
            }
        }
        let g = super::grain::direction(p, params.grain);
        // the grain line beside the label (through it if beside is outside)
        let lb = label.bounds();
        let beside = [
            inner[0] + g[1] * (0.5 * (lb[3] - lb[1]) + label.height),
            inner[1] - g[0] * (0.5 * (lb[3] - lb[1]) + label.height),
        ];
        let through = if inside(&sew, beside) { beside } else { inner };
        let (back, ahead) = chord(&sew, through, g);
        let grain = [
            [
                through[0] - 0.8 * back * g[0],
                through[1] - 0.8 * back * g[1],
            ],
            [
                through[0] + 0.8 * ahead * g[0],
                through[1] + 0.8 * ahead * g[1],
            ],
        ];
        Self {
            id: p.id,
            sew,
            cut,
            allowance: params.seam_allowance_mm,
            notches,
            partners,
            darts,
            grain,
            label,
        }
    }

    /// A notch as a line: across the allowance from the sew line to the cut
    /// line, or [`NOTCH_DEPTH`] into the piece without an allowance.
    pub fn notch_line(&self, n: &Notch) -> [[f64; 2]; 2] {
        let len = if self.allowance > 0.0 {
            self.allowance
        } else {
            -NOTCH_DEPTH
        };
        [
            n.at,
            [n.at[0] + len * n.normal[0], n.at[1] + len * n.normal[1]],
        ]
    }
}

/// Distance from `q` to segment `a`–`b`.
pub(crate) fn segment_distance(q: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (q[0] - a[0] - t * dx).hypot(q[1] - a[1] - t * dy)
}

/// Triangle centroids tried for the label's place, at most.
const LABEL_CANDIDATES: usize = 1500;

/// A point well inside the piece: of (a sample of) its triangles'
/// centroids, the one farthest from the outline.
fn inner_point(p: &PatternView, sew: &[[f64; 2]], k: f64) -> [f64; 2] {
    let tris = &p.mesh.triangles;
    let step = tris.len().div_ceil(LABEL_CANDIDATES).max(1);
    let n = sew.len();
    tris.iter()
        .step_by(step)
        .map(|t| {
            let c = t.iter().fold([0.0; 2], |s, &v| {
                let q = p.pattern.uv[v as usize];
                [s[0] + q[0] * k / 3.0, s[1] + q[1] * k / 3.0]
            });
            let d = (0..n)
                .map(|i| segment_distance(c, sew[i], sew[(i + 1) % n]))
                .fold(f64::INFINITY, f64::min);
            (c, d)
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map_or([0.0; 2], |(c, _)| c)
}

/// Whether `q` is inside the closed loop (even-odd rule).
pub(crate) fn inside(poly: &[[f64; 2]], q: [f64; 2]) -> bool {
    let n = poly.len();
    let mut c = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > q[1]) != (b[1] > q[1])
            && q[0] < a[0] + (q[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
        {
            c = !c;
        }
    }
    c
}

/// How far the line through `q` along unit `g` runs inside the loop before
/// it meets the outline, backwards and ahead.
fn chord(poly: &[[f64; 2]], q: [f64; 2], g: [f64; 2]) -> (f64, f64) {
    let (mut back, mut ahead) = (f64::INFINITY, f64::INFINITY);
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let e = [b[0] - a[0], b[1] - a[1]];
        let den = g[0] * e[1] - g[1] * e[0];
        if den.abs() < 1e-300 {
            continue;
        }
        let w = [a[0] - q[0], a[1] - q[1]];
        let t = (w[0] * e[1] - w[1] * e[0]) / den;
        let s = (w[0] * g[1] - w[1] * g[0]) / den;
        if (0.0..=1.0).contains(&s) {
            if t >= 0.0 {
                ahead = ahead.min(t);
            } else {
                back = back.min(-t);
            }
        }
    }
    let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
    (finite(back), finite(ahead))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chord_of_a_square_through_its_centre() {
        let sq = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
        assert!(inside(&sq, [5.0, 5.0]) && !inside(&sq, [11.0, 5.0]));
        let (b, a) = chord(&sq, [4.0, 5.0], [1.0, 0.0]);
        assert!((b - 4.0).abs() < 1e-12 && (a - 6.0).abs() < 1e-12);
    }
}
