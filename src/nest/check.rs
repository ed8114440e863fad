//! An independent check of a nest, in f64 on the pieces' own outlines (not
//! on the search's simplified, inflated f32 shapes): every piece placed
//! exactly once, in an allowed rotation, mirrored only if allowed, inside
//! the sheet's width, and no two outlines crossing, one inside the other or
//! closer than the spacing (within [`TOLERANCE_MM`]).
use std::collections::HashMap;

use super::{Nest, NestParams, Piece, Placement, Rotations, bounds};

/// How much closer than `spacing_mm` two outlines may come, and how far
/// outside the sheet a point may lie: rounding, not a gap anyone cuts.
pub const TOLERANCE_MM: f64 = 0.01;

/// What is wrong with a nest.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Violation {
    #[error("{placed} placements for {pieces} pieces")]
    Count { placed: usize, pieces: usize },
    #[error("placement {index} is of piece {placed}, not of piece {expected}")]
    WrongPiece {
        index: usize,
        placed: usize,
        expected: usize,
    },
    #[error("piece {piece} is rotated by {rotation_deg}°, which {rotations:?} does not allow")]
    Rotation {
        piece: usize,
        rotation_deg: f64,
        rotations: Rotations,
    },
    #[error("piece {piece} is mirrored, which the parameters do not allow")]
    Mirrored { piece: usize },
    #[error("piece {piece} spans y {lo:.3} .. {hi:.3} mm, outside the sheet's 0 .. {width} mm")]
    OutsideWidth {
        piece: usize,
        lo: f64,
        hi: f64,
        width: f64,
    },
    #[error("piece {piece} spans x {lo:.3} .. {hi:.3} mm, outside the used 0 .. {length:.3} mm")]
    OutsideLength {
        piece: usize,
        lo: f64,
        hi: f64,
        length: f64,
    },
    #[error(
        "pieces {a} and {b} are {distance:.4} mm apart (0: crossing or one inside the other); the spacing is {spacing} mm"
    )]
    TooClose {
        a: usize,
        b: usize,
        distance: f64,
        spacing: f64,
    },
}

/// Checks `nest` of `pieces` against `params` (see the module doc).
pub fn check(pieces: &[Piece], params: &NestParams, nest: &Nest) -> Result<(), Violation> {
    check_placements(pieces, params, nest.length_mm, &nest.placements)
}

/// Checks placements (one per piece, in order) and the used length, as a
/// report gives them.
pub fn check_placements(
    pieces: &[Piece],
    params: &NestParams,
    length_mm: f64,
    placements: &[Placement],
) -> Result<(), Violation> {
    if placements.len() != pieces.len() {
        return Err(Violation::Count {
            placed: placements.len(),
            pieces: pieces.len(),
        });
    }
    let mut placed = Vec::with_capacity(pieces.len());
    for (index, (piece, pl)) in pieces.iter().zip(placements).enumerate() {
        if pl.piece != piece.id {
            return Err(Violation::WrongPiece {
                index,
                placed: pl.piece,
                expected: piece.id,
            });
        }
        if !rotation_allowed(params.rotations, pl.rotation_deg) {
            return Err(Violation::Rotation {
                piece: piece.id,
                rotation_deg: pl.rotation_deg,
                rotations: params.rotations,
            });
        }
        if pl.mirrored && !params.mirror {
            return Err(Violation::Mirrored { piece: piece.id });
        }
        let outline = pl.apply(&piece.outline);
        let b = bounds(&outline);
        let t = TOLERANCE_MM;
        if b[1] < -t || b[3] > params.sheet_width_mm + t {
            return Err(Violation::OutsideWidth {
                piece: piece.id,
                lo: b[1],
                hi: b[3],
                width: params.sheet_width_mm,
            });
        }
        if b[0] < -t || b[2] > length_mm + t {
            return Err(Violation::OutsideLength {
                piece: piece.id,
                lo: b[0],
                hi: b[2],
                length: length_mm,
            });
        }
        placed.push((piece.id, outline, b));
    }
    let spacing = params.spacing_mm;
    for (i, (a, pa, ba)) in placed.iter().enumerate() {
        for (b, pb, bb) in &placed[i + 1..] {
            let apart = ba[2] + spacing < bb[0]
                || bb[2] + spacing < ba[0]
                || ba[3] + spacing < bb[1]
                || bb[3] + spacing < ba[1];
            if apart {
                continue;
            }
            let distance = outline_distance(pa, pb, spacing);
            if distance < spacing - TOLERANCE_MM {
                return Err(Violation::TooClose {
                    a: *a,
                    b: *b,
                    distance,
                    spacing,
                });
            }
        }
    }
    Ok(())
}

/// Whether `deg` is one of the allowed angles (within 1e-6°, modulo 360).
fn rotation_allowed(rotations: Rotations, deg: f64) -> bool {
    rotations.angles().is_none_or(|angles| {
        angles.iter().any(|a| {
            let d = (deg - a).rem_euclid(360.0);
            d.min(360.0 - d) < 1e-6
        })
    })
}

/// The distance between two closed outlines, 0 when they cross or one
/// lies inside the other; distances of `reach` or more are reported as
/// `reach` (only closer segment pairs are compared: a grid of `b`'s edges
/// with cells of at least `reach`).
pub fn outline_distance(a: &[[f64; 2]], b: &[[f64; 2]], reach: f64) -> f64 {
    if inside(a[0], b) || inside(b[0], a) {
        return 0.0;
    }
    let edges = |p: &[[f64; 2]]| -> Vec<([f64; 2], [f64; 2])> {
        (0..p.len()).map(|i| (p[i], p[(i + 1) % p.len()])).collect()
    };
    let (ea, eb) = (edges(a), edges(b));
    let bb = bounds(b);
    let mean = eb
        .iter()
        .map(|(p, q)| (q[0] - p[0]).hypot(q[1] - p[1]))
        .sum::<f64>()
        / eb.len() as f64;
    let cell = mean.max(reach).max(1e-9);
    let key = |x: f64, y: f64| {
        (
            ((x - bb[0]) / cell).floor() as i64,
            ((y - bb[1]) / cell).floor() as i64,
        )
    };
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (k, (p, q)) in eb.iter().enumerate() {
        let (lo, hi) = (
            key(p[0].min(q[0]), p[1].min(q[1])),
            key(p[0].max(q[0]), p[1].max(q[1])),
        );
        for gx in lo.0..=hi.0 {
            for gy in lo.1..=hi.1 {
                grid.entry((gx, gy)).or_default().push(k);
            }
        }
    }
    let mut best = reach;
    let mut seen = Vec::new();
    for (p, q) in &ea {
        let (lo, hi) = (
            key(p[0].min(q[0]) - reach, p[1].min(q[1]) - reach),
            key(p[0].max(q[0]) + reach, p[1].max(q[1]) + reach),
        );
        seen.clear();
        for gx in lo.0..=hi.0 {
            for gy in lo.1..=hi.1 {
                if let Some(ks) = grid.get(&(gx, gy)) {
                    seen.extend_from_slice(ks);
                }
            }
        }
        seen.sort_unstable();
        seen.dedup();
        for &k in &seen {
            let (r, s) = eb[k];
            best = best.min(segment_distance(*p, *q, r, s));
            if best == 0.0 {
                return 0.0;
            }
        }
    }
    best
}

/// Whether point `p` lies inside the closed polygon `poly` (even-odd).
fn inside(p: [f64; 2], poly: &[[f64; 2]]) -> bool {
    let mut odd = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                odd = !odd;
            }
        }
    }
    odd
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// Distance between segments pq and rs (0 when they cross).
fn segment_distance(p: [f64; 2], q: [f64; 2], r: [f64; 2], s: [f64; 2]) -> f64 {
    let (d1, d2) = (cross(p, q, r), cross(p, q, s));
    let (d3, d4) = (cross(r, s, p), cross(r, s, q));
    if ((d1 > 0.0) != (d2 > 0.0)) && ((d3 > 0.0) != (d4 > 0.0)) {
        return 0.0;
    }
    point_segment(p, r, s)
        .min(point_segment(q, r, s))
        .min(point_segment(r, p, q))
        .min(point_segment(s, p, q))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: f64, y: f64, side: f64) -> Vec<[f64; 2]> {
        vec![[x, y], [x + side, y], [x + side, y + side], [x, y + side]]
    }

    #[test]
    fn distances_of_apart_crossing_and_nested_outlines() {
        let a = square(0.0, 0.0, 10.0);
        assert!((outline_distance(&a, &square(12.0, 0.0, 10.0), 5.0) - 2.0).abs() < 1e-12);
        assert_eq!(outline_distance(&a, &square(9.0, 9.0, 10.0), 5.0), 0.0);
        assert_eq!(outline_distance(&a, &square(2.0, 2.0, 1.0), 5.0), 0.0);
        assert_eq!(outline_distance(&a, &square(50.0, 0.0, 1.0), 5.0), 5.0);
    }

    #[test]
    fn rotations_are_compared_modulo_a_turn() {
        assert!(rotation_allowed(Rotations::Grain, -180.0));
        assert!(rotation_allowed(Rotations::Quarter, 450.0));
        assert!(!rotation_allowed(Rotations::Grain, 90.0));
        assert!(rotation_allowed(Rotations::Free, 13.7));
    }
}
