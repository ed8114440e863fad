//! The multilevel start (`flatten::coarse`, issue 14 item 3): the
//! harmonic map that carries a coarse copy's pattern over, and flattening
//! from it on surfaces whose answer is known (plane, cylinder) and on one
//! that has none (a sphere cap), against the LSCM start.
use flatcut::flatten::{FlattenParams, Start, coarse::harmonic, flatten, frames};
use flatcut::topology::Topology;

use crate::support::{grid, polar, target};

/// The parameters with the coarse start from `from` triangles on (0: off).
fn coarse_from(from: usize) -> FlattenParams {
    FlattenParams {
        coarse_from_triangles: from,
        ..FlattenParams::default()
    }
}

/// A linear map of a flat mesh is harmonic: pinned on the boundary and a
/// scattered tenth of the interior, the map of the plane onto itself (a
/// rotation by 30° and a shift) is reproduced at every other vertex, on
/// triangles of all shapes (the grid is sheared, so some corners are
/// obtuse and their cotangents negative).
#[test]
fn the_harmonic_map_reproduces_a_linear_map_of_a_plane() {
    let m = grid(40, 30, |u, v| [3.0 * u + 1.5 * v * v, 2.0 * v, 0.0]);
    let topo = Topology::build(&m);
    let frames = frames::of_mesh(&m);
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let map = |p: [f64; 3]| [c * p[0] - s * p[1] + 5.0, s * p[0] + c * p[1] - 2.0];
    let pins: Vec<usize> = (0..m.vertex_count())
        .filter(|&v| topo.boundary_vertex[v] || v % 10 == 3)
        .collect();
    let at: Vec<[f64; 2]> = pins.iter().map(|&v| map(m.positions[v])).collect();
    let uv = harmonic(
        &topo.vertex_neighbors,
        &m.triangles,
        &frames,
        frames::area_floor(&frames),
        &pins,
        &at,
        &Default::default(),
    )
    .unwrap();
    let worst = (0..m.vertex_count())
        .map(|v| {
            let (a, b) = (uv[v], map(m.positions[v]));
            (a[0] - b[0]).hypot(a[1] - b[1])
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "off by {worst}");
}

/// Developable surfaces flatten exactly from the coarse start too: a plane
/// and 3/4 of a cylinder (its chords are exact edges), started from their
/// coarse copies' patterns. (LSCM is exact on them, so ARAP starts where
/// it ends; from the coarse start it has a way to go, so it runs to a
/// tighter energy tolerance than the default, at which the cylinder stops
/// at edge_max 6e-6.)
#[test]
fn developable_disks_flatten_exactly_from_the_coarse_start() {
    let plane = grid(60, 40, |u, v| [6.0 * u, 4.0 * v, 0.0]);
    let cylinder = grid(90, 30, |u, v| {
        let a = 1.5 * std::f64::consts::PI * u;
        [2.0 * a.cos(), 2.0 * a.sin(), 3.0 * v]
    });
    for (name, m) in [("plane", plane), ("cylinder", cylinder)] {
        let params = FlattenParams {
            arap_tolerance: 1e-12,
            arap_max_iterations: 500,
            ..coarse_from(1000)
        };
        let p = flatten(&m, &params, target()).unwrap();
        assert_eq!(p.start, Start::Coarse, "{name}");
        let d = p.distortion;
        assert!(d.edge_max < 1e-6, "{name}: {d:?}");
        assert_eq!((d.flipped, d.overlaps), (0, 0), "{name}: {d:?}");
        assert!((d.area_ratio - 1.0).abs() < 1e-6, "{name}: {d:?}");
    }
}

/// A 45° sphere cap has no isometric pattern, so the start decides where
/// ARAP ends: from the coarse copy's pattern it ends as low as from LSCM
/// (edge_rms within 1 %, edge_max within 5 %), with no flip, in no more
/// iterations. Under `coarse_from_triangles` (or with it 0) the start is
/// LSCM.
#[test]
fn a_sphere_cap_flattens_from_the_coarse_start_as_well_as_from_lscm() {
    let cap = polar(40, 160, |s, a| {
        let t = s * std::f64::consts::FRAC_PI_4;
        [t.sin() * a.cos(), t.sin() * a.sin(), t.cos()]
    });
    let coarse = flatten(&cap, &coarse_from(1000), target()).unwrap();
    let lscm = flatten(&cap, &coarse_from(0), target()).unwrap();
    assert_eq!((coarse.start, lscm.start), (Start::Coarse, Start::Lscm));
    let (c, l) = (coarse.distortion, lscm.distortion);
    assert!(c.edge_rms <= 1.01 * l.edge_rms, "{c:?} against {l:?}");
    assert!(c.edge_max <= 1.05 * l.edge_max, "{c:?} against {l:?}");
    assert_eq!((c.flipped, c.overlaps), (0, 0), "{c:?}");
    assert!(
        coarse.arap_iterations <= lscm.arap_iterations,
        "{} against {} iterations",
        coarse.arap_iterations,
        lscm.arap_iterations
    );
    let small = flatten(&cap, &coarse_from(cap.triangle_count() + 1), target()).unwrap();
    assert_eq!(small.start, Start::Lscm);
    assert_eq!(small.distortion, l);
}

/// The simplifier works in f32: a piece whose coordinates are beyond f32's
/// range (the reader takes them up to ±1e75) or far from the origin is
/// moved and scaled into the unit cube for it, so it still gets its
/// coarse start, and flattens as the same piece at scale 1 does.
#[test]
fn a_piece_beyond_f32s_range_gets_its_coarse_start() {
    let cap = |scale: f64, shift: f64| {
        polar(40, 160, move |s, a| {
            let t = s * std::f64::consts::FRAC_PI_4;
            [t.sin() * a.cos(), t.sin() * a.sin(), t.cos()].map(|c| scale * c + shift)
        })
    };
    let unit = flatten(&cap(1.0, 0.0), &coarse_from(1000), target()).unwrap();
    for (scale, shift) in [(1e60, 0.0), (1.0, 1e9)] {
        let p = flatten(&cap(scale, shift), &coarse_from(1000), target()).unwrap();
        assert_eq!(p.start, Start::Coarse, "scale {scale}, shift {shift}");
        let (d, u) = (p.distortion, unit.distortion);
        assert!(
            (d.edge_max - u.edge_max).abs() <= 0.05 * u.edge_max,
            "scale {scale}, shift {shift}: {d:?} against {u:?}"
        );
        assert_eq!((d.flipped, d.overlaps), (0, 0), "{d:?}");
    }
}
