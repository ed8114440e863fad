//! Circles inside a shape and the overlap measure of two shapes built on
//! them, for the separation ([`super::separate`]): how deep two placed
//! shapes overlap, smooth in their positions, so that moving a piece can
//! make an overlap smaller before it is gone.
//!
//! The circles are made here, not by jagua-rs (whose poles of
//! inaccessibility cost about 1 ms per pole and 10 vertices,
//! [`super::search`]): on a grid over the shape, each inside point's
//! clearance to the outline, then greedily the point of the largest
//! clearance that overlaps no circle taken yet, until [`MAX_POLES`] or the
//! clearance falls below [`MIN_SHARE`] of the first. Linear in the
//! vertices per grid point: well under a millisecond for a 100-gon.
use jagua_rs::geometry::primitives::{Circle, Point, Rect};

/// Grid points along the longer side of the shape's box.
const GRID: usize = 40;
/// Circles per shape, at most.
const MAX_POLES: usize = 40;
/// Circles nearer than this share of their radii's sum count a little.
const SMOOTH: f32 = 0.1;
/// Circles smaller than this share of the largest are not taken.
const MIN_SHARE: f32 = 0.03;
/// Circles that overlap by more than this share of their radii's sum
/// overlap for certain, f32 rounding of their centres aside.
const DEEP: f32 = 1e-3;
/// Circle pairs [`overlap_within`] computes side by side.
const LANES: usize = 8;
/// Where the padding of [`overlap_within`]'s columns lies: far from every
/// circle, its squared distance still finite in f32.
const FAR: f32 = 1e15;

/// Circles inside the polygon `pts` (either winding): the largest first.
/// Never empty: a polygon too thin for the grid gets one circle of its
/// box's centre with a radius of a hundredth of its diameter.
pub(super) fn poles(pts: &[Point]) -> Vec<Circle> {
    let (mut lo, mut hi) = (Point(f32::MAX, f32::MAX), Point(f32::MIN, f32::MIN));
    for p in pts {
        lo = Point(lo.0.min(p.0), lo.1.min(p.1));
        hi = Point(hi.0.max(p.0), hi.1.max(p.1));
    }
    let (w, h) = (hi.0 - lo.0, hi.1 - lo.1);
    let step = w.max(h) / GRID as f32;
    let fallback = || {
        vec![Circle {
            center: Point(0.5 * (lo.0 + hi.0), 0.5 * (lo.1 + hi.1)),
            radius: 0.01 * w.hypot(h),
        }]
    };
    if step.is_nan() || step <= 0.0 || pts.len() < 3 {
        return fallback();
    }
    // inside grid points and their clearance to the outline
    let mut cand: Vec<(Point, f32)> = Vec::new();
    let (nx, ny) = ((w / step) as usize + 1, (h / step) as usize + 1);
    for i in 0..nx {
        for j in 0..ny {
            let p = Point(
                lo.0 + (i as f32 + 0.5) * step,
                lo.1 + (j as f32 + 0.5) * step,
            );
            if inside(pts, p) {
                cand.push((p, clearance(pts, p)));
            }
        }
    }
    let mut out: Vec<Circle> = Vec::new();
    while out.len() < MAX_POLES {
        // each point's room: its clearance, less the circles taken
        let best = cand
            .iter()
            .map(|&(p, d)| {
                let room = out.iter().fold(d, |r, c| {
                    let (dx, dy) = (p.0 - c.center.0, p.1 - c.center.1);
                    r.min(((dx * dx + dy * dy).sqrt() - c.radius).max(0.0))
                });
                (p, room)
            })
            .max_by(|a, b| a.1.total_cmp(&b.1));
        match best {
            Some((p, r)) if r > 0.0 && out.first().is_none_or(|f| r >= MIN_SHARE * f.radius) => out
                .push(Circle {
                    center: p,
                    radius: r,
                }),
            _ => break,
        }
    }
    if out.is_empty() { fallback() } else { out }
}

/// Whether `p` is inside the polygon (even-odd rule).
fn inside(pts: &[Point], p: Point) -> bool {
    let mut inside = false;
    let n = pts.len();
    for k in 0..n {
        let (a, b) = (pts[k], pts[(k + 1) % n]);
        if (a.1 > p.1) != (b.1 > p.1) && p.0 < a.0 + (p.1 - a.1) / (b.1 - a.1) * (b.0 - a.0) {
            inside = !inside;
        }
    }
    inside
}

/// The distance from `p` to the polygon's outline.
fn clearance(pts: &[Point], p: Point) -> f32 {
    let n = pts.len();
    (0..n)
        .map(|k| {
            let (a, b) = (pts[k], pts[(k + 1) % n]);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len2 = dx * dx + dy * dy;
            let t = if len2 > 0.0 {
                (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (ex, ey) = (p.0 - a.0 - t * dx, p.1 - a.1 - t * dy);
            ex * ex + ey * ey
        })
        .fold(f32::INFINITY, f32::min)
        .sqrt()
}

/// How deep two shapes overlap, by their circles `a` and `b` (inside the
/// boxes `a_box` and `b_box`): for every pair of circles that overlap, the
/// depth of the overlap times the smaller radius (an area), summed, with
/// pairs short of touching by less than [`SMOOTH`] of their reach counting
/// a little; 0 where no circles come near. Only the circles that reach
/// into the other's box are compared.
pub(super) fn overlap(a: &[Circle], b: &[Circle], a_box: Rect, b_box: Rect) -> f32 {
    overlap_within(a, b, a_box, b_box, f32::INFINITY).0
}

/// [`overlap`], and whether two of the circles overlap deeply (by more
/// than [`DEEP`] of their reach): the circles lie inside their shapes, so
/// then the shapes overlap for certain, and no test of their outlines is
/// needed. Once they do and the sum passes `budget`, it stops counting
/// (the sum returned is then above `budget`, not the whole overlap).
///
/// Most pairs of circles are far apart: which of them come near is found
/// [`LANES`] at a time in straight-line code, and only those are
/// computed, in the same order as one by one, so the sum is the same to
/// the bit. With the box of [`super::separate`]'s placed shape found from
/// its hull, issue 16's five jobs took 0.93 of the time for the same
/// 60,000 evaluations each (best of 10 runs; 0.88 by the median), the
/// nests the same.
pub(super) fn overlap_within(
    a: &[Circle],
    b: &[Circle],
    a_box: Rect,
    b_box: Rect,
    budget: f32,
) -> (f32, bool) {
    // only the circles that reach into the other's box can overlap
    let reaches = |c: &&Circle, r: &Rect| {
        let m = c.radius * (1.0 + SMOOTH);
        c.center.0 + m > r.x_min
            && c.center.0 - m < r.x_max
            && c.center.1 + m > r.y_min
            && c.center.1 - m < r.y_max
    };
    // b's circles near a, as columns padded to whole lanes with circles
    // of no radius far away (they never count), so that each of a's
    // circles meets them LANES at a time in straight-line code
    let mut bx = [FAR; MAX_POLES + LANES];
    let mut by = [FAR; MAX_POLES + LANES];
    let mut br = [0.0f32; MAX_POLES + LANES];
    let mut nb = 0;
    for c in b.iter().filter(|c| reaches(c, &a_box)).take(MAX_POLES) {
        (bx[nb], by[nb], br[nb]) = (c.center.0, c.center.1, c.radius);
        nb += 1;
    }
    let chunks = nb.div_ceil(LANES);
    let mut sum = 0.0;
    let mut deep = false;
    for ca in a.iter().filter(|c| reaches(c, &b_box)) {
        let (ax, ay, ar) = (ca.center.0, ca.center.1, ca.radius);
        for k in 0..chunks {
            let o = k * LANES;
            // which of these lanes come near: straight-line code
            let mut near = [false; LANES];
            for l in 0..LANES {
                let reach = ar + br[o + l];
                let (dx, dy) = (ax - bx[o + l], ay - by[o + l]);
                let lim = reach + SMOOTH * reach;
                near[l] = dx * dx + dy * dy < lim * lim;
            }
            if !near.iter().any(|&n| n) {
                continue;
            }
            for l in (0..LANES).filter(|&l| near[l]) {
                let reach = ar + br[o + l];
                let (dx, dy) = (ax - bx[o + l], ay - by[o + l]);
                let depth = reach - (dx * dx + dy * dy).sqrt();
                deep |= depth > DEEP * reach;
                // smoothed: circles within `eps` of touching count a little
                let eps = SMOOTH * reach;
                let d = if depth >= eps {
                    depth
                } else {
                    eps * eps / (2.0 * eps - depth)
                };
                sum += d * ar.min(br[o + l]);
            }
        }
        if deep && sum > budget {
            break;
        }
    }
    (sum, deep)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An L: 100 × 80 mm, its arms 20 mm wide.
    fn ell() -> Vec<Point> {
        [
            (0.0, 0.0),
            (100.0, 0.0),
            (100.0, 20.0),
            (20.0, 20.0),
            (20.0, 80.0),
            (0.0, 80.0),
        ]
        .iter()
        .map(|&(x, y)| Point(x, y))
        .collect()
    }

    /// The circles `ps` moved by `(dx, dy)`.
    fn shifted(ps: &[Circle], dx: f32, dy: f32) -> Vec<Circle> {
        ps.iter()
            .map(|c| Circle {
                center: Point(c.center.0 + dx, c.center.1 + dy),
                radius: c.radius,
            })
            .collect()
    }

    #[test]
    fn poles_lie_inside_and_overlap_grows_with_depth() {
        let ell = ell();
        let ps = poles(&ell);
        assert!(ps.len() > 3, "{}", ps.len());
        for c in &ps {
            assert!(inside(&ell, c.center));
            assert!(clearance(&ell, c.center) >= c.radius - 1e-3);
        }
        let boxed = |dx: f32| Rect::try_new(dx, 0.0, dx + 100.0, 80.0).unwrap();
        let at = |dx: f32| overlap(&ps, &shifted(&ps, dx, 0.0), boxed(0.0), boxed(dx));
        let (o1, o2, o3) = (at(60.0), at(30.0), at(5.0));
        assert!(o1 < o2 && o2 < o3, "{o1} {o2} {o3}");
        assert_eq!(at(500.0), 0.0);
        // degenerate shapes get one circle
        assert_eq!(poles(&[Point(0.0, 0.0), Point(1.0, 0.0)]).len(), 1);
    }

    /// Whether two polygons' interiors meet: an edge of one crosses an
    /// edge of the other, or a vertex of one lies inside the other.
    fn polygons_overlap(a: &[Point], b: &[Point]) -> bool {
        let cross =
            |o: Point, p: Point, q: Point| (p.0 - o.0) * (q.1 - o.1) - (p.1 - o.1) * (q.0 - o.0);
        let edges = |pts: &[Point]| {
            let n = pts.len();
            (0..n)
                .map(move |k| (pts[k], pts[(k + 1) % n]))
                .collect::<Vec<_>>()
        };
        let crossing = edges(a).iter().any(|&(p, q)| {
            edges(b).iter().any(|&(r, s)| {
                cross(p, q, r) * cross(p, q, s) < 0.0 && cross(r, s, p) * cross(r, s, q) < 0.0
            })
        });
        crossing || a.iter().any(|&p| inside(b, p)) || b.iter().any(|&p| inside(a, p))
    }

    #[test]
    fn the_lanes_sum_what_one_pair_at_a_time_sums_to_the_bit() {
        // one pair at a time, as before the lanes
        let reference = |a: &[Circle], b: &[Circle], a_box: Rect, b_box: Rect| {
            let reaches = |c: &Circle, r: &Rect| {
                let m = c.radius * (1.0 + SMOOTH);
                c.center.0 + m > r.x_min
                    && c.center.0 - m < r.x_max
                    && c.center.1 + m > r.y_min
                    && c.center.1 - m < r.y_max
            };
            let (mut sum, mut deep) = (0.0f32, false);
            for ca in a.iter().filter(|c| reaches(c, &b_box)) {
                for cb in b.iter().filter(|c| reaches(c, &a_box)) {
                    let reach = ca.radius + cb.radius;
                    let (dx, dy) = (ca.center.0 - cb.center.0, ca.center.1 - cb.center.1);
                    let d2 = dx * dx + dy * dy;
                    let eps = SMOOTH * reach;
                    if d2 < (reach + eps) * (reach + eps) {
                        let depth = reach - d2.sqrt();
                        deep |= depth > DEEP * reach;
                        let d = if depth >= eps {
                            depth
                        } else {
                            eps * eps / (2.0 * eps - depth)
                        };
                        sum += d * ca.radius.min(cb.radius);
                    }
                }
            }
            (sum, deep)
        };
        let mut seed = 7u32;
        let mut unit = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1u32 << 24) as f32
        };
        let big = Rect::try_new(-1e3, -1e3, 1e3, 1e3).unwrap();
        let mut near_seen = 0;
        // 1 to MAX_POLES circles a side: whole lanes, part lanes, one
        for n in 1..=MAX_POLES {
            let mut circles = |dx: f32| -> Vec<Circle> {
                (0..n)
                    .map(|_| Circle {
                        center: Point(dx + 100.0 * unit(), 100.0 * unit()),
                        radius: 1.0 + 9.0 * unit(),
                    })
                    .collect()
            };
            let (a, b) = (circles(0.0), circles(60.0));
            let (a_box, b_box) = (
                Rect::try_new(0.0, 0.0, 100.0, 100.0).unwrap(),
                Rect::try_new(60.0, 0.0, 160.0, 100.0).unwrap(),
            );
            for (ab, bb) in [(a_box, b_box), (big, big)] {
                let (sum, deep) = overlap_within(&a, &b, ab, bb, f32::INFINITY);
                let (want, want_deep) = reference(&a, &b, ab, bb);
                assert_eq!(
                    sum.to_bits(),
                    want.to_bits(),
                    "{n} circles: {sum} against {want}"
                );
                assert_eq!(deep, want_deep, "{n} circles");
                near_seen += usize::from(want > 0.0);
            }
        }
        assert!(near_seen > MAX_POLES, "{near_seen} of the sets came near");
    }

    #[test]
    fn deep_circles_mean_the_shapes_overlap_and_the_budget_only_stops_above_it() {
        let ell = ell();
        let ps = poles(&ell);
        let a_box = Rect::try_new(0.0, 0.0, 100.0, 80.0).unwrap();
        let (mut deep_seen, mut apart_seen) = (0, 0);
        for i in -20..=20 {
            for j in -16..=16 {
                let (dx, dy) = (6.0 * i as f32, 6.0 * j as f32);
                let moved: Vec<Point> = ell.iter().map(|p| Point(p.0 + dx, p.1 + dy)).collect();
                let circles = shifted(&ps, dx, dy);
                let b_box = Rect::try_new(dx, dy, dx + 100.0, dy + 80.0).unwrap();
                let (o, deep) = overlap_within(&ps, &circles, a_box, b_box, f32::INFINITY);
                assert_eq!(o, overlap(&ps, &circles, a_box, b_box));
                if deep {
                    deep_seen += 1;
                    assert!(
                        polygons_overlap(&ell, &moved),
                        "deep circles at ({dx}, {dy}) but the shapes do not overlap"
                    );
                    // stopped by a budget: above it, never above the whole
                    let (part, still) = overlap_within(&ps, &circles, a_box, b_box, 0.5 * o);
                    assert!(
                        still && part > 0.5 * o && part <= o * (1.0 + 1e-6),
                        "{part} of {o}"
                    );
                } else if !polygons_overlap(&ell, &moved) {
                    apart_seen += 1;
                }
            }
        }
        assert!(
            deep_seen > 100 && apart_seen > 100,
            "{deep_seen} deep, {apart_seen} apart"
        );
        // side by side, touching along x = 100: not deep
        let touching = shifted(&ps, 100.0, 0.0);
        let t_box = Rect::try_new(100.0, 0.0, 200.0, 80.0).unwrap();
        assert!(!overlap_within(&ps, &touching, a_box, t_box, f32::INFINITY).1);
    }
}
