//! The cut line: the sew line offset outward by the seam allowance, by
//! i_overlay's outline offset (pure Rust; the offset is unioned by its
//! boolean engine, so the result never crosses itself even where the
//! outline nearly touches itself, as scans' outlines do). Corners turn on
//! round joins, so the cut line is the allowance away from the sew line
//! everywhere, corners included (to the joins' chord sag, under 1/800 of
//! the allowance); a miter would reach far out at a sharp corner.
//!
//! Darts: the allowance follows the dart legs like any part of the outline
//! (the wedge of an open dart is cut out, an allowance inside each leg), and
//! where the wedge is narrower than twice the allowance the offset closes it
//! over: the dart is then on the sew line only (drawn on the dart layer),
//! which is what a narrow dart's fabric can be cut as anyway.
use i_overlay::mesh::float::outline::offset::OutlineOffset;
use i_overlay::mesh::float::style::{LineJoin, OutlineStyle};

/// Longest arc step of a round join, relative to its radius (radians):
/// the chord sags 0.1²/8 = 1/800 of the allowance.
const ROUND_STEP: f64 = 0.1;

/// Twice the signed area of a loop (positive counter-clockwise).
pub(crate) fn twice_area(p: &[[f64; 2]]) -> f64 {
    (0..p.len())
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum()
}

/// The cut line around `sew` (a closed loop, mm) at `allowance` mm: the
/// outer boundary of the offset, counter-clockwise; `sew` itself for an
/// allowance of 0 (or an outline with no area).
pub fn cut_line(sew: &[[f64; 2]], allowance: f64) -> Vec<[f64; 2]> {
    if allowance.is_nan() || allowance <= 0.0 || sew.len() < 3 {
        return sew.to_vec();
    }
    let mut ring = sew.to_vec();
    if twice_area(&ring) < 0.0 {
        ring.reverse();
    }
    let style = OutlineStyle::new(allowance).line_join(LineJoin::Round(ROUND_STEP));
    ring.as_slice()
        .outline(&style)
        .into_iter()
        .filter_map(|shape| shape.into_iter().next())
        .max_by(|a, b| twice_area(a).total_cmp(&twice_area(b)))
        .unwrap_or(ring)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_square_grows_by_the_allowance_with_round_corners() {
        let sq = [[0.0, 0.0], [0.0, 10.0], [10.0, 10.0], [10.0, 0.0]]; // clockwise
        let cut = cut_line(&sq, 2.0);
        assert!(twice_area(&cut) > 0.0);
        let a = 0.5 * twice_area(&cut);
        // 14² minus the four corners' squares plus a circle: 196 - 16 + 4π
        let exact = 196.0 - 16.0 + std::f64::consts::PI * 4.0;
        assert!((a - exact).abs() < 0.05 * 4.0, "{a} vs {exact}");
        for p in &cut {
            let d = (p[0] - p[0].clamp(0.0, 10.0)).hypot(p[1] - p[1].clamp(0.0, 10.0));
            assert!((d - 2.0).abs() < 2e-3, "{p:?} at {d}");
        }
        assert_eq!(cut_line(&sq, 0.0), sq.to_vec());
    }
}
