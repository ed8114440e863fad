//! Notches (match marks) on both sides of every seam, dart and disk seam.
//!
//! The rule: a seam's notches sit at the same points of the 3D seam curve
//! on both of its sides — at both ends of each run of the seam and evenly
//! between them, at most `notch_spacing_mm` of the 3D curve apart — and are
//! mapped onto each side's pattern by the outline edge they lie on. So both
//! sides carry the same count in the same order (numbered from the seam's
//! start, the first side's direction), and a notch marks the same place of
//! the scan on both: sewn or butted notch to notch, each stretch between
//! two notches takes up the (small) length difference of the two
//! flattenings there, instead of it piling up at the seam's end. Equal 2D
//! arc lengths on both sides would drift apart by the seams' `mismatch`
//! (up to 10 % on the head scan's short seams).
//!
//! A dart's two lips are its sides, so its legs get notches and its apex
//! (the lips' common end) a notch of each lip.
use std::collections::HashMap;

use super::SegmentPattern;
use super::seams::Seam;
use crate::geometry::dist3;

/// One match mark on a piece's sew line, in mm (the pattern's frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Notch {
    /// The seam's index in report.json `seams`.
    pub seam: usize,
    /// Its place in the seam's order of notches (0 at the seam's start),
    /// the same on both sides.
    pub index: usize,
    /// The point on the sew line.
    pub at: [f64; 2],
    /// The sew line's outward unit normal there.
    pub normal: [f64; 2],
}

/// Exact 3D position of a vertex as a key: the two sides of a seam copy
/// the same positions.
fn key(p: [f64; 3]) -> [u64; 3] {
    p.map(f64::to_bits)
}

/// Splits outline edges (in outline order) into runs of consecutive edges;
/// a run across the loop's start is kept whole.
pub(crate) fn runs(edges: &[(u32, u32)]) -> Vec<Vec<(u32, u32)>> {
    let mut out: Vec<Vec<(u32, u32)>> = Vec::new();
    for &e in edges {
        match out.last_mut() {
            Some(r) if r.last().is_some_and(|l| l.1 == e.0) => r.push(e),
            _ => out.push(vec![e]),
        }
    }
    if out.len() > 1 && out[out.len() - 1].last().map(|l| l.1) == Some(out[0][0].0) {
        let mut last = out.pop().unwrap_or_default();
        last.append(&mut out[0]);
        out[0] = last;
    }
    out
}

/// `+1` for a counter-clockwise outline, `-1` for a clockwise one.
fn orientation(p: &SegmentPattern) -> f64 {
    let o = &p.pattern.outline;
    let twice: f64 = (0..o.len())
        .map(|i| {
            let (a, b) = (
                p.pattern.uv[o[i] as usize],
                p.pattern.uv[o[(i + 1) % o.len()] as usize],
            );
            a[0] * b[1] - a[1] * b[0]
        })
        .sum();
    if twice < 0.0 { -1.0 } else { 1.0 }
}

/// The point at `t` along outline edge `u → v` of `p` (mm) and the
/// outward normal there.
fn place(
    p: &SegmentPattern,
    (u, v): (u32, u32),
    t: f64,
    k: f64,
    sign: f64,
) -> ([f64; 2], [f64; 2]) {
    let (a, b) = (p.pattern.uv[u as usize], p.pattern.uv[v as usize]);
    let at = [
        (a[0] + t * (b[0] - a[0])) * k,
        (a[1] + t * (b[1] - a[1])) * k,
    ];
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l = dx.hypot(dy).max(f64::MIN_POSITIVE);
    // the piece lies left of a counter-clockwise outline
    (at, [sign * dy / l, -sign * dx / l])
}

/// The notches of every piece (`patterns[i].id == i`), from `seams`
/// ([`super::seams::sides`]); spacing in mm, `k` mm per input unit.
pub fn place_all(
    patterns: &[SegmentPattern],
    seams: &[Seam],
    spacing: f64,
    k: f64,
) -> Vec<Vec<Notch>> {
    let mut out = vec![Vec::new(); patterns.len()];
    let signs: Vec<f64> = patterns.iter().map(orientation).collect();
    for (id, seam) in seams.iter().enumerate() {
        let [a, b] = &seam.sides;
        let (pa, pb) = (&patterns[a.piece], &patterns[b.piece]);
        let pos = |p: &SegmentPattern, v: u32| p.disk.mesh.positions[v as usize];
        // side B's edge v ← u for side A's edge u → v, by 3D position
        let across: HashMap<([u64; 3], [u64; 3]), (u32, u32)> = b
            .edges
            .iter()
            .map(|&(u, v)| ((key(pos(pb, v)), key(pos(pb, u))), (u, v)))
            .collect();
        let mut index = 0;
        for run in runs(&a.edges) {
            let lens: Vec<f64> = run
                .iter()
                .map(|&(u, v)| dist3(pos(pa, u), pos(pa, v)))
                .collect();
            let total: f64 = lens.iter().sum();
            if total.is_nan() || total <= 0.0 {
                continue;
            }
            let n = ((total * k / spacing).ceil() as usize).max(1);
            let (mut edge, mut before) = (0, 0.0);
            for i in 0..=n {
                let s = total * i as f64 / n as f64;
                while edge + 1 < run.len() && before + lens[edge] < s {
                    before += lens[edge];
                    edge += 1;
                }
                let t = if lens[edge] > 0.0 {
                    ((s - before) / lens[edge]).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let e = run[edge];
                let Some(&f) = across.get(&(key(pos(pa, e.0)), key(pos(pa, e.1)))) else {
                    continue;
                };
                // f runs v → u of e: the same point is 1 - t along it
                let (at_a, n_a) = place(pa, e, t, k, signs[a.piece]);
                let (at_b, n_b) = place(pb, f, 1.0 - t, k, signs[b.piece]);
                out[a.piece].push(Notch {
                    seam: id,
                    index,
                    at: at_a,
                    normal: n_a,
                });
                out[b.piece].push(Notch {
                    seam: id,
                    index,
                    at: at_b,
                    normal: n_b,
                });
                index += 1;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_split_at_gaps_and_join_across_the_start() {
        let edges = [(0, 1), (1, 2), (5, 6), (8, 9), (9, 0)];
        assert_eq!(
            runs(&edges),
            vec![vec![(8, 9), (9, 0), (0, 1), (1, 2)], vec![(5, 6)]]
        );
        assert_eq!(runs(&[(3, 4)]), vec![vec![(3, 4)]]);
    }
}
