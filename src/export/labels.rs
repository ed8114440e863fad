//! Where the SVG writes each seam's name: along the seam, inside the piece,
//! never over another label, the piece's label or the outline. Each run of
//! a seam gets one label, tried at the middle of the run and then nearer
//! its ends, just inside the run and then further in, at full and at
//! two-thirds size. A label lies along the chord of the stretch of run it
//! spans and clear of the run's bulge there, so a curved run or a small
//! lobe of the piece still takes one. A run too short or too crowded for
//! any of them goes without (its notches still carry the seam's number in
//! the DXF).
use super::piece::{CutPiece, NOTCH_DEPTH};
use super::svg::{PatternView, seam_runs};

/// Width of a character, in text heights (DejaVu Sans' digits and capitals
/// are 0.63 wide; the label boxes are sized by this).
pub const CHAR_WIDTH: f64 = 0.65;

/// One seam label: text of height `size` centred at `at` (mm, pattern
/// frame), along direction `angle` (radians, counter-clockwise from x).
#[derive(Clone, Debug, PartialEq)]
pub struct SeamLabel {
    pub text: String,
    pub at: [f64; 2],
    pub angle: f64,
    pub size: f64,
}

impl SeamLabel {
    /// The corners of the box the text fills.
    pub fn corners(&self) -> [[f64; 2]; 4] {
        let w = 0.5 * CHAR_WIDTH * self.size * self.text.chars().count() as f64;
        let h = 0.5 * self.size;
        let (c, s) = (self.angle.cos(), self.angle.sin());
        [(-w, -h), (w, -h), (w, h), (-w, h)]
            .map(|(x, y)| [self.at[0] + c * x - s * y, self.at[1] + s * x + c * y])
    }
}

/// Whether two convex quads overlap (separating axis test).
pub(crate) fn quads_overlap(a: &[[f64; 2]; 4], b: &[[f64; 2]; 4]) -> bool {
    for quad in [a, b] {
        for i in 0..4 {
            let (p, q) = (quad[i], quad[(i + 1) % 4]);
            let axis = [q[1] - p[1], p[0] - q[0]];
            if axis == [0.0, 0.0] {
                continue; // a degenerate edge separates nothing
            }
            let project = |r: &[[f64; 2]; 4]| {
                r.iter()
                    .map(|v| v[0] * axis[0] + v[1] * axis[1])
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                        (lo.min(x), hi.max(x))
                    })
            };
            let ((a0, a1), (b0, b1)) = (project(a), project(b));
            if a1 <= b0 || b1 <= a0 {
                return false;
            }
        }
    }
    true
}

/// Whether segment `p`–`q` touches the quad.
fn segment_meets_quad(p: [f64; 2], q: [f64; 2], quad: &[[f64; 2]; 4]) -> bool {
    quads_overlap(&[p, q, q, p], quad)
}

/// Whether the quad lies inside the closed loop, touching none of its
/// edges.
pub(crate) fn inside_clear(poly: &[[f64; 2]], quad: &[[f64; 2]; 4]) -> bool {
    let n = poly.len();
    super::piece::inside(poly, quad[0])
        && !(0..n).any(|i| segment_meets_quad(poly[i], poly[(i + 1) % n], quad))
}

pub(crate) fn box_quad(b: [f64; 4]) -> [[f64; 2]; 4] {
    [[b[0], b[1]], [b[2], b[1]], [b[2], b[3]], [b[0], b[3]]]
}

/// The point at arc length `s` along the polyline `pts` (edge lengths
/// `lens`).
fn at_arc(pts: &[[f64; 2]], lens: &[f64], s: f64) -> [f64; 2] {
    let (mut e, mut s) = (0, s);
    while e + 1 < lens.len() && s > lens[e] {
        s -= lens[e];
        e += 1;
    }
    let (p, q) = (pts[e], pts[e + 1]);
    let t = (s / lens[e].max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
    [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]
}

/// Distances further in from the run tried in turn, in text heights.
const STEPS: [f64; 3] = [0.0, 1.0, 2.5];

/// Positions along a run tried in turn, as fractions of its length.
const TRIES: [f64; 5] = [0.5, 0.3, 0.7, 0.15, 0.85];

/// The seam labels of a piece, placed so that none overlaps another, the
/// piece's label or its sew line.
pub fn place(view: &PatternView, piece: &CutPiece) -> Vec<SeamLabel> {
    let sew = &piece.sew;
    let n = sew.len();
    let ccw = super::allowance::twice_area(sew) >= 0.0;
    let b = super::svg::bbox(sew.iter().copied());
    let size = ((b[2] - b[0]).max(b[3] - b[1]) / 50.0).clamp(1.5, 6.0);
    let mut taken: Vec<[[f64; 2]; 4]> = vec![box_quad(piece.label.bounds())];
    let mut out = Vec::new();
    for (first, count, other) in seam_runs(&view.pattern.outline, view.seams) {
        let Some(&(seam, _)) = piece.partners.iter().find(|p| p.1 == other as usize) else {
            continue;
        };
        let text = format!("S{seam} to {other:02}");
        let pts: Vec<[f64; 2]> = (0..=count).map(|i| sew[(first + i) % n]).collect();
        let lens: Vec<f64> = pts
            .windows(2)
            .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
            .collect();
        let total: f64 = lens.iter().sum();
        let candidates = [size, size * 2.0 / 3.0].into_iter().flat_map(|sz| {
            STEPS
                .iter()
                .flat_map(move |&k| TRIES.iter().map(move |&f| (sz, k, f)))
        });
        for (sz, k, f) in candidates {
            let half = 0.5 * CHAR_WIDTH * sz * text.chars().count() as f64;
            let (a, b) = (
                at_arc(&pts, &lens, (f * total - half).max(0.0)),
                at_arc(&pts, &lens, (f * total + half).min(total)),
            );
            let on = at_arc(&pts, &lens, f * total);
            // along the chord of the stretch the label spans, so that a
            // curved run does not swing its ends across the sew line
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let l = dx.hypot(dy);
            if l <= 0.0 {
                continue;
            }
            let d = [dx / l, dy / l];
            let inward = if ccw { [-d[1], d[0]] } else { [d[1], -d[0]] };
            // and clear of the run's bulge into the piece there
            let bulge = pts
                .iter()
                .filter(|p| {
                    let t = (p[0] - on[0]) * d[0] + (p[1] - on[1]) * d[1];
                    t.abs() <= half
                })
                .map(|p| (p[0] - on[0]) * inward[0] + (p[1] - on[1]) * inward[1])
                .fold(0.0, f64::max);
            let depth = if piece.allowance > 0.0 {
                0.0
            } else {
                NOTCH_DEPTH
            };
            let off = depth.max(bulge) + (0.8 + k) * sz;
            let mut angle = d[1].atan2(d[0]);
            if angle > std::f64::consts::FRAC_PI_2 {
                angle -= std::f64::consts::PI;
            } else if angle <= -std::f64::consts::FRAC_PI_2 {
                angle += std::f64::consts::PI;
            }
            let label = SeamLabel {
                text: text.clone(),
                at: [on[0] + off * inward[0], on[1] + off * inward[1]],
                angle,
                size: sz,
            };
            let quad = label.corners();
            let clear = !taken.iter().any(|t| quads_overlap(t, &quad)) && inside_clear(sew, &quad);
            if clear {
                taken.push(quad);
                out.push(label);
                break;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotated_boxes_overlap_only_when_they_do() {
        let a = SeamLabel {
            text: "S1 to 02".into(),
            at: [0.0, 0.0],
            angle: 0.0,
            size: 2.0,
        };
        let mut b = a.clone();
        b.at = [0.0, 1.9];
        assert!(quads_overlap(&a.corners(), &b.corners()));
        b.at = [0.0, 2.1];
        assert!(!quads_overlap(&a.corners(), &b.corners()));
        // turned upright beside it: clear of the 10.4 mm wide box
        b.angle = std::f64::consts::FRAC_PI_2;
        b.at = [6.3, 0.0];
        assert!(!quads_overlap(&a.corners(), &b.corners()));
        b.at = [5.0, 0.0];
        assert!(quads_overlap(&a.corners(), &b.corners()));
        // a segment as a degenerate quad
        let (p, q) = ([-20.0, 0.0], [20.0, 0.0]);
        assert!(quads_overlap(&[p, q, q, p], &a.corners()));
    }
}
