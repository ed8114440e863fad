//! The baseline nest: each piece's bounding box, in the allowed rotation
//! (0, a quarter turn, or for free rotation also the piece's narrowest
//! angle and its quarter turn) that fits the sheet's width and is
//! shallowest along it, on shelves across the sheet's width (deepest
//! first, a new shelf when the width is full). What a person laying
//! rectangles by hand would do; the search must beat it, and it is the
//! nest where the search has none in time ([`super::Fallback`]).
use std::time::Instant;

use super::{Method, Nest, NestError, NestParams, Piece, Placement, bounds, narrowest, validate};

/// Nests `pieces` on shelves (no time limit: it is one pass).
pub fn nest(pieces: &[Piece], params: &NestParams) -> Result<Nest, NestError> {
    let start = Instant::now();
    let hulls = validate(pieces, params)?;
    Ok(Nest::measure(
        Method::Shelf,
        pieces,
        &hulls,
        params,
        place(pieces, &hulls, params),
        start,
    ))
}

/// The shelves' placements of validated pieces, given their convex hulls
/// (whose boxes are the outlines' in any rotation); one per piece, in order.
pub(super) fn place(
    pieces: &[Piece],
    hulls: &[Vec<[f64; 2]>],
    params: &NestParams,
) -> Vec<Placement> {
    let gap = params.spacing_mm;
    let angles = params.rotations.angles();
    let quarter = angles.is_none_or(|a| a.contains(&90.0));
    // per piece: the rotation and its box (depth along x, extent across y)
    let boxes: Vec<(f64, [f64; 4])> = pieces
        .iter()
        .zip(hulls)
        .map(|(p, hull)| {
            let at = |deg: f64| {
                let pl = Placement {
                    piece: p.id,
                    rotation_deg: deg,
                    mirrored: false,
                    translation_mm: [0.0; 2],
                };
                (deg, bounds(&pl.apply(hull)))
            };
            let mut others = Vec::new();
            if quarter {
                others.push(at(90.0));
            }
            if angles.is_none() {
                let n = narrowest(hull, params.rotations).0;
                others.extend([at(n), at(n + 90.0)]);
            }
            let fits = |b: &[f64; 4]| b[3] - b[1] + 2.0 * gap <= params.sheet_width_mm;
            let depth = |b: &[f64; 4]| b[2] - b[0];
            // fitting first (validation found an allowed angle that fits:
            // one of these), then shallowest
            let rank = |x: &(f64, [f64; 4]), y: &(f64, [f64; 4])| {
                fits(&y.1)
                    .cmp(&fits(&x.1))
                    .then(depth(&x.1).total_cmp(&depth(&y.1)))
            };
            others.into_iter().fold(
                at(0.0),
                |best, c| if rank(&c, &best).is_lt() { c } else { best },
            )
        })
        .collect();
    let mut order: Vec<usize> = (0..pieces.len()).collect();
    order.sort_by(|&a, &b| {
        let depth = |i: usize| boxes[i].1[2] - boxes[i].1[0];
        depth(b).total_cmp(&depth(a))
    });
    let mut placements = vec![None; pieces.len()];
    // the shelf's start and depth along x, and the next free y in it
    let (mut x0, mut depth, mut y) = (gap, 0.0f64, gap);
    for i in order {
        let (deg, b) = boxes[i];
        let (w, h) = (b[2] - b[0], b[3] - b[1]);
        if y > gap && y + h + gap > params.sheet_width_mm {
            x0 += depth + gap;
            depth = 0.0;
            y = gap;
        }
        placements[i] = Some(Placement {
            piece: pieces[i].id,
            rotation_deg: deg,
            mirrored: false,
            translation_mm: [x0 - b[0], y - b[1]],
        });
        y += h + gap;
        depth = depth.max(w);
    }
    placements.into_iter().flatten().collect()
}
