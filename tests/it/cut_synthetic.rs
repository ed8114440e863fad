//! Cutting lines and segments on surfaces whose answer is known by hand.

use std::f64::consts::{PI, TAU};

use crate::support::cut_check::{area, check, sum_omega, vertices_on_cuts};
use flatcut::cut::{CutParams, CutProblem};
use flatcut::mesh::Mesh;
use flatcut::testing::{cut_once, segment};
use flatcut::topology::Topology;

use crate::support::quad_grid;

/// A grid of `n × m` cells over [0, n·h] × [0, m·h], lifted by `z(x, y)`,
/// two triangles per cell, counter-clockwise from +z.
fn sheet(n: usize, m: usize, h: f64, z: impl Fn(f64, f64) -> f64) -> Mesh {
    quad_grid(n, m, false, false, |i, j| {
        let (x, y) = (i as f64 * h, j as f64 * h);
        [x, y, z(x, y)]
    })
}

/// Vertices of `m` with `pred(position)`, as feature flags.
fn flags(m: &Mesh, pred: impl Fn([f64; 3]) -> bool) -> Vec<bool> {
    m.positions.iter().map(|&p| pred(p)).collect()
}

fn run(m: &Mesh, feature: &[bool], params: &CutParams) -> flatcut::testing::Segmentation {
    let t = Topology::build(m);
    let s = segment(m, &t, feature, params);
    check(m, &s, params.min_angle_deg);
    s
}

#[test]
fn v_groove_is_cut_exactly_along_its_groove() {
    // Two planes meeting along x = 10 at 30°; the groove's vertices are the
    // features. The cut must be the straight groove line.
    let m = sheet(20, 12, 1.0, |x, _| 0.5 * (x - 10.0).abs());
    let f = flags(&m, |p| p[0] == 10.0);
    let s = run(&m, &f, &CutParams::default());
    assert_eq!(s.segments.len(), 2, "{:?}", s.refused);
    assert_eq!(s.cuts.len(), 1);
    let cut = &s.cuts[0];
    assert!(!cut.closed);
    assert_eq!(cut.points.len(), 13);
    for p in &cut.points {
        assert!((p[0] - 10.0).abs() < 1e-12 && p[2].abs() < 1e-12, "{p:?}");
    }
    assert!((cut.length - 12.0).abs() < 1e-12);
    let half = area(&m) / 2.0;
    for seg in &s.segments {
        assert!((area(&seg.mesh) - half).abs() < 1e-9 * half);
        assert!(seg.seam_edges.len() == 12);
    }
}

/// Half a cylinder of radius 1 around the x axis, length `len`, `nx × nt`
/// cells, normals outward.
fn half_cylinder(len: f64, nx: usize, nt: usize) -> Mesh {
    quad_grid(nx, nt, false, false, |i, j| {
        let th = PI * j as f64 / nt as f64;
        [len * i as f64 / nx as f64, th.cos(), th.sin()]
    })
}

#[test]
fn cylinder_strip_is_cut_by_a_line_across_it() {
    // Features on the rings x = 2 and x = 2.5: the fitted line lies midway,
    // so the cut is the plane x = 2.25 and the two sides have areas
    // 2.25·P and 3.75·P, P the perimeter of the polygonal cross-section.
    let (nx, nt) = (12, 16);
    let m = half_cylinder(6.0, nx, nt);
    let f = flags(&m, |p| p[0] == 2.0 || p[0] == 2.5);
    let s = run(&m, &f, &CutParams::default());
    assert_eq!(s.segments.len(), 2, "{:?}", s.refused);
    assert_eq!(vertices_on_cuts(&s), 0);
    for p in &s.cuts[0].points {
        assert!((p[0] - 2.25).abs() < 1e-9, "{p:?}");
    }
    let perimeter = 2.0 * nt as f64 * (PI / (2.0 * nt as f64)).sin();
    let mut areas: Vec<f64> = s.segments.iter().map(|g| area(&g.mesh)).collect();
    areas.sort_by(f64::total_cmp);
    assert!((areas[0] - 2.25 * perimeter).abs() < 1e-9);
    assert!((areas[1] - 3.75 * perimeter).abs() < 1e-9);
    assert!((s.cuts[0].length - perimeter).abs() < 1e-9);
}

/// A spherical cap of radius 2 over [0, 2]², shifted so its top is in the
/// middle: doubly curved, every interior vertex has an angle deficit.
fn cap(n: usize) -> Mesh {
    let h = 2.0 / n as f64;
    sheet(n, n, h, |x, y| {
        let (u, v) = (x - 1.0, y - 1.0);
        (4.0 - u * u - v * v).sqrt()
    })
}

#[test]
fn sum_omega_is_kept_when_no_cut_passes_through_a_vertex() {
    // Features on two neighbouring columns: the cut runs between them,
    // through triangles only. Every input vertex keeps its angle sum, every
    // new vertex is a boundary vertex: Σϖ is only redistributed (Table 1).
    let n = 16;
    let m = cap(n);
    let h = 2.0 / n as f64;
    let f = flags(&m, |p| {
        let i = (p[0] / h).round() as i64;
        i == 6 || i == 7
    });
    let s = run(&m, &f, &CutParams::default());
    assert_eq!(s.segments.len(), 2, "{:?}", s.refused);
    assert_eq!(vertices_on_cuts(&s), 0, "the cut touches no input vertex");
    let whole = sum_omega(&m);
    assert!(whole > 0.01, "the cap is not developable: {whole}");
    let parts: f64 = s.segments.iter().map(|g| sum_omega(&g.mesh)).sum();
    assert!(
        (parts - whole).abs() < 1e-12 * whole.max(1.0),
        "{parts} vs {whole}"
    );
}

#[test]
fn sum_omega_does_not_grow_when_the_cut_passes_through_vertices() {
    // Features on one column: the cut runs through its vertices.
    let n = 16;
    let m = cap(n);
    let h = 2.0 / n as f64;
    let f = flags(&m, |p| (p[0] / h).round() as i64 == 6);
    let s = run(&m, &f, &CutParams::default());
    assert_eq!(s.segments.len(), 2, "{:?}", s.refused);
    assert!(vertices_on_cuts(&s) > 0);
    let whole = sum_omega(&m);
    let parts: f64 = s.segments.iter().map(|g| sum_omega(&g.mesh)).sum();
    assert!(parts < whole, "{parts} vs {whole}");
}

#[test]
fn curved_cut_across_a_cap_keeps_every_invariant() {
    // A cubic-looking band of features: the fitted cut bends. Different
    // snapping and angle settings all leave valid segments.
    let m = cap(24);
    let f = flags(&m, |p| {
        let y = 0.8 + 0.15 * (p[0] - 1.0) + 0.2 * (p[0] - 1.0).powi(3);
        (p[1] - y).abs() < 0.06
    });
    for (snap, angle) in [(0.0, 0.0), (0.05, 3.0), (0.2, 10.0), (0.0, 20.0)] {
        let params = CutParams {
            snap,
            min_angle_deg: angle,
            ..CutParams::default()
        };
        let s = run(&m, &f, &params);
        assert_eq!(s.segments.len(), 2, "{snap} {angle}: {:?}", s.refused);
    }
}

/// A closed ellipsoid with semi-axes (1.5, 1.2, 0.7), rings of constant x.
fn ellipsoid(nu: usize, nv: usize) -> Mesh {
    let (a, b, c) = (1.5, 1.2, 0.7);
    let mut p = vec![[a, 0.0, 0.0], [-a, 0.0, 0.0]];
    for i in 1..nu {
        let u = PI * i as f64 / nu as f64;
        for j in 0..nv {
            let v = TAU * j as f64 / nv as f64;
            p.push([a * u.cos(), b * u.sin() * v.cos(), c * u.sin() * v.sin()]);
        }
    }
    let ring = |i: usize, j: usize| (2 + (i - 1) * nv + j % nv) as u32;
    let mut t = Vec::new();
    for j in 0..nv {
        t.push([0, ring(1, j), ring(1, j + 1)]);
        t.push([1, ring(nu - 1, j + 1), ring(nu - 1, j)]);
    }
    for i in 1..nu - 1 {
        for j in 0..nv {
            t.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
            t.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
        }
    }
    Mesh::new(p, t)
}

#[test]
fn closed_surface_is_cut_along_a_closed_loop() {
    let (nu, nv) = (20, 32);
    let m = ellipsoid(nu, nv);
    // Rings 8 and 9 (x > 0): the loop runs between them.
    let xs: Vec<f64> = [8, 9]
        .iter()
        .map(|&i| 1.5 * (PI * i as f64 / nu as f64).cos())
        .collect();
    let f = flags(&m, |p| xs.iter().any(|&x| (p[0] - x).abs() < 1e-12));
    let s = run(&m, &f, &CutParams::default());
    assert_eq!(s.segments.len(), 2, "{:?}", s.refused);
    assert!(s.cuts[0].closed);
    for seg in &s.segments {
        let t = Topology::build(&seg.mesh);
        assert_eq!(t.boundary_loops.len(), 1, "each side is a disk");
        assert_eq!(t.euler(), 1);
    }
}

/// A torus around the z axis (R = 3, r = 1), `n × m` cells.
fn torus(n: usize, m: usize) -> Mesh {
    quad_grid(n, m, true, true, |i, j| {
        let u = TAU * i as f64 / n as f64;
        let v = TAU * j as f64 / m as f64;
        let r = 3.0 + v.cos();
        [r * u.cos(), r * u.sin(), v.sin()]
    })
}

#[test]
fn torus_needs_two_loops_and_one_loop_is_refused() {
    // Features on two neighbouring meridians: S is a vertical plane near
    // the axis, meeting the torus in two meridian loops. One does not
    // separate a torus; both do.
    let (n, m) = (40, 16);
    let mesh = torus(n, m);
    let idx =
        |p: [f64; 3]| ((p[1].atan2(p[0]) / TAU * n as f64).round() as i64).rem_euclid(n as i64);
    let f = flags(&mesh, |p| idx(p) == 3 || idx(p) == 4);
    let s = run(&mesh, &f, &CutParams::default());
    assert_eq!(s.segments.len(), 2, "{:?}", s.refused);
    assert_eq!(s.cuts[0].strands.len(), 2);
    assert!(s.cuts[0].closed);
    for seg in &s.segments {
        let t = Topology::build(&seg.mesh);
        assert_eq!(t.boundary_loops.len(), 2, "each side is a tube");
    }
    let one = CutParams {
        max_strands: 1,
        ..CutParams::default()
    };
    let s = run(&mesh, &f, &one);
    assert_eq!(s.segments.len(), 1);
    assert!(s.cuts.is_empty());
    assert!(
        matches!(
            s.refused[0].problem,
            CutProblem::DoesNotSeparate { strands: 1 }
        ),
        "{:?}",
        s.refused
    );
}

/// A strip with features on its first ring, whose cut would leave 1/24 of
/// the area, and cut parameters asking for parts of 10 % at `max_segments`.
fn tiny_band(max_segments: usize) -> (Mesh, Vec<bool>, CutParams) {
    let m = half_cylinder(6.0, 24, 8);
    let f = flags(&m, |p| p[0] > 0.2 && p[0] < 0.3);
    let params = CutParams {
        min_area_share: 0.1,
        min_cluster_size: 3,
        max_segments,
        ..CutParams::default()
    };
    (m, f, params)
}

#[test]
fn cut_leaving_a_tiny_segment_is_refused() {
    let (m, f, params) = tiny_band(8);
    let s = run(&m, &f, &params);
    assert_eq!(s.segments.len(), 1);
    assert!(
        matches!(s.refused[0].problem, CutProblem::SmallPart { share, min_share } if share < min_share),
        "{:?}",
        s.refused
    );
}

#[test]
fn a_budget_beyond_eight_segments_scales_the_smallest_part_allowed() {
    // The same 1/24 of the area: refused under 10 % at 8 segments, cut at
    // 32, where the minimum is 10 % × 8 / 32 = 2.5 %.
    let (m, f, params) = tiny_band(32);
    assert!((params.min_share() - 0.025).abs() < 1e-15);
    let s = run(&m, &f, &params);
    assert_eq!(s.segments.len(), 2, "{:?}", s.refused);
    let small = s
        .segments
        .iter()
        .map(|g| area(&g.mesh))
        .fold(f64::INFINITY, f64::min);
    let whole = area(&m);
    assert!(
        (small / whole - 1.0 / 24.0).abs() < 0.01,
        "{}",
        small / whole
    );
}

#[test]
fn several_clusters_make_several_cuts_up_to_max_segments() {
    // Three bands across the strip: three cuts, four segments; with
    // max_segments = 3 the smallest band is not cut.
    let m = half_cylinder(8.0, 32, 12);
    let f = flags(&m, |p| {
        [(1.75, 2.0), (3.75, 4.0), (6.0, 6.25)]
            .iter()
            .any(|&(a, b)| p[0] == a || (p[0] == b && a != 6.0))
    });
    let s = run(&m, &f, &CutParams::default());
    assert_eq!(s.segments.len(), 4, "{:?}", s.refused);
    assert_eq!(s.cuts.len(), 3);
    // Each segment's seams point at the right neighbours: the inner ones
    // have two, the end ones one.
    let mut seams: Vec<usize> = s
        .segments
        .iter()
        .map(|g| {
            let mut o: Vec<u32> = g.seam_edges.iter().map(|e| e.2).collect();
            o.sort_unstable();
            o.dedup();
            o.len()
        })
        .collect();
    seams.sort_unstable();
    assert_eq!(seams, vec![1, 1, 2, 2]);
    let capped = CutParams {
        max_segments: 3,
        ..CutParams::default()
    };
    let s = run(&m, &f, &capped);
    assert_eq!(s.segments.len(), 3);
    assert!(
        s.refused
            .iter()
            .any(|r| r.problem == CutProblem::MaxSegments { max_segments: 3 })
    );
}

#[test]
fn segmentation_is_deterministic() {
    let m = cap(24);
    let f = flags(&m, |p| {
        (p[1] - 0.8 - 0.3 * (p[0] - 1.0).powi(2)).abs() < 0.06
    });
    let t = Topology::build(&m);
    let a = segment(&m, &t, &f, &CutParams::default());
    let b = segment(&m, &t, &f, &CutParams::default());
    assert_eq!(a.segments.len(), 2);
    assert_eq!(a.segments, b.segments);
    assert_eq!(a.cuts, b.cuts);
}

#[test]
fn cut_once_cuts_through_given_seed_vertices() {
    let m = half_cylinder(6.0, 12, 16);
    let t = Topology::build(&m);
    let seeds: Vec<u32> = (0..m.positions.len() as u32)
        .filter(|&v| m.positions[v as usize][0] == 3.0)
        .collect();
    let (segs, line) = cut_once(&m, &t, &seeds, &CutParams::default()).unwrap();
    assert_eq!(segs.len(), 2);
    assert_eq!(line.cluster_size, 17);
    // No seeds in the mesh: refused with a reason, no panic.
    assert!(cut_once(&m, &t, &[9999], &CutParams::default()).is_err());
    assert!(cut_once(&m, &t, &[], &CutParams::default()).is_err());
}
