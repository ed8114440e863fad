//! The baseline nest: each piece's bounding box, turned a quarter where
//! that is allowed and makes it shallower along the sheet, on shelves
//! across the sheet's width (deepest first, a new shelf when the width is
//! full). What a person laying rectangles by hand would do; the search
//! must beat it.
use std::time::Instant;

use super::{Method, Nest, NestError, NestParams, Piece, Placement, bounds, validate};

/// Nests `pieces` on shelves (no time limit: it is one pass).
pub fn nest(pieces: &[Piece], params: &NestParams) -> Result<Nest, NestError> {
    let start = Instant::now();
    validate(pieces, params)?;
    let gap = params.spacing_mm;
    let quarter = params.rotations.angles().is_none_or(|a| a.contains(&90.0));
    // per piece: the rotation and its box (depth along x, extent across y)
    let boxes: Vec<(f64, [f64; 4])> = pieces
        .iter()
        .map(|p| {
            let at = |deg| {
                let pl = Placement {
                    piece: p.id,
                    rotation_deg: deg,
                    mirrored: false,
                    translation_mm: [0.0; 2],
                };
                bounds(&pl.apply(&p.outline))
            };
            let flat = at(0.0);
            let turned = at(90.0);
            let fits = |b: [f64; 4]| b[3] - b[1] + 2.0 * gap <= params.sheet_width_mm;
            if quarter && fits(turned) && (turned[2] - turned[0] < flat[2] - flat[0] || !fits(flat))
            {
                (90.0, turned)
            } else {
                (0.0, flat)
            }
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
    let placements = placements.into_iter().flatten().collect();
    Ok(Nest::measure(
        Method::Shelf,
        pieces,
        params,
        placements,
        start,
    ))
}
