//! Flattening synthetic surfaces whose answer is known by hand: a plane
//! (zero distortion), a cylinder strip and a cone strip (developable: zero
//! distortion up to discretisation), a sphere cap (not developable: clearly
//! nonzero distortion, area kept near 1).
use flatcut::flatten::{FlattenParams, flatten};
use flatcut::mesh::Mesh;
use flatcut::testing::flatten_all;

use crate::support::{grid, target};

fn params() -> FlattenParams {
    FlattenParams::default()
}

#[test]
fn flat_grid_flattens_with_no_distortion() {
    let m = grid(20, 10, |u, v| [3.0 * u, 1.5 * v, 0.0]);
    let p = flatten(&m, &params(), target()).unwrap();
    let d = p.distortion;
    assert!(d.edge_rms < 1e-9, "{d:?}");
    assert!(d.edge_max < 1e-9, "{d:?}");
    assert!((d.area_ratio - 1.0).abs() < 1e-9, "{d:?}");
    assert!((d.stretch_max - 1.0).abs() < 1e-9, "{d:?}");
    assert_eq!((d.flipped, d.overlaps), (0, 0));
    assert!((p.area_3d - 4.5).abs() < 1e-12 && (p.area_2d - 4.5).abs() < 1e-9);
}

#[test]
fn obtuse_triangles_negative_cotangents_still_flatten_exactly() {
    // A flat grid sheared so that every other triangle has a ~150° corner:
    // negative cotangent weights. The Laplacian stays positive definite
    // (per-triangle Gram matrices), so the solve succeeds and the plane is
    // reproduced exactly.
    let m = grid(16, 16, |u, v| [u + 3.5 * v, 0.25 * v, 0.0]);
    let worst = m
        .triangles
        .iter()
        .map(|t| {
            let p = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
            (0..3)
                .map(|k| {
                    let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
                    let e1 = [b[0] - a[0], b[1] - a[1]];
                    let e2 = [c[0] - a[0], c[1] - a[1]];
                    let cos = (e1[0] * e2[0] + e1[1] * e2[1])
                        / ((e1[0].hypot(e1[1])) * (e2[0].hypot(e2[1])));
                    cos.acos().to_degrees()
                })
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    assert!(
        worst > 150.0,
        "the test mesh must have very obtuse corners, max {worst}"
    );
    let d = flatten(&m, &params(), target()).unwrap().distortion;
    assert!(d.edge_max < 1e-8, "{d:?}");
    assert_eq!((d.flipped, d.overlaps), (0, 0));
}

#[test]
fn cylinder_strip_is_developable() {
    // 3/4 of a cylinder of radius 2, height 3: unrolls to a 3π × 3 rectangle
    let r = 2.0;
    let m = grid(90, 20, |u, v| {
        let a = 1.5 * std::f64::consts::PI * u;
        [r * a.cos(), r * a.sin(), 3.0 * v]
    });
    let p = flatten(&m, &params(), target()).unwrap();
    let d = p.distortion;
    assert!(d.edge_rms <= 0.002, "{d:?}");
    assert_eq!((d.flipped, d.overlaps), (0, 0), "{d:?}");
    // the chords of the discretised cylinder are exact edges: the pattern is
    // the polygonal strip itself, so the distortion is at rounding level
    assert!(d.edge_max < 1e-6, "{d:?}");
    assert!((d.area_ratio - 1.0).abs() < 1e-6, "{d:?}");
}

#[test]
fn cone_strip_is_developable() {
    // a frustum band of a cone, half-angle 30°, a half-turn around
    let m = grid(60, 12, |u, v| {
        let a = std::f64::consts::PI * u;
        let s = 1.0 + 2.0 * v; // slant distance from the apex
        let (rad, h) = (s * 0.5, s * 3f64.sqrt() / 2.0);
        [rad * a.cos(), rad * a.sin(), h]
    });
    let d = flatten(&m, &params(), target()).unwrap().distortion;
    // the quads are not planar, so the triangulation bends a little: small
    // but nonzero distortion
    assert!(d.edge_rms < 2e-3, "{d:?}");
    assert_eq!((d.flipped, d.overlaps), (0, 0), "{d:?}");
}

#[test]
fn sphere_cap_has_clear_distortion_and_keeps_its_area() {
    // cap of a unit sphere up to 60° from the pole, in polar grid coordinates
    let m = grid(64, 16, |u, v| {
        let phi = std::f64::consts::TAU * u * 0.999; // open a thin slit: a disk
        let theta = 0.05 + (std::f64::consts::FRAC_PI_3 - 0.05) * v;
        [
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        ]
    });
    let p = flatten(&m, &params(), target()).unwrap();
    let d = p.distortion;
    assert!(
        d.edge_rms > 0.01,
        "a sphere cap cannot flatten isometrically: {d:?}"
    );
    assert!((d.area_ratio - 1.0).abs() < 0.05, "{d:?}");
    assert!(d.stretch_max > 1.01, "{d:?}");
    assert_eq!(d.flipped, 0, "{d:?}");
}

#[test]
fn arap_improves_on_its_lscm_start_and_respects_the_iteration_cap() {
    let cap = |u: f64, v: f64| {
        let phi = 2.0 * u;
        let theta = 0.1 + 0.8 * v;
        [
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        ]
    };
    let m = grid(30, 15, cap);
    let zero = FlattenParams {
        arap_max_iterations: 0,
        ..params()
    };
    let lscm_only = flatten(&m, &zero, target()).unwrap();
    assert_eq!(lscm_only.arap_iterations, 0);
    let p = flatten(&m, &params(), target()).unwrap();
    assert!(p.arap_iterations > 0);
    assert!(
        p.distortion.edge_rms < lscm_only.distortion.edge_rms,
        "ARAP {:?} vs LSCM {:?}",
        p.distortion,
        lscm_only.distortion
    );
    let three = FlattenParams {
        arap_max_iterations: 3,
        arap_tolerance: 0.0,
        ..params()
    };
    assert_eq!(flatten(&m, &three, target()).unwrap().arap_iterations, 3);
}

#[test]
fn flatten_all_keeps_order_and_reports_each_failure() {
    let good = grid(4, 4, |u, v| [u, v, 0.0]);
    let empty = Mesh::default();
    let bad = Mesh::new(vec![[0.0; 3]; 2], vec![[0, 1, 7]]);
    let out = flatten_all(&[good.clone(), empty, bad, good], &params(), target());
    assert!(out[0].is_ok() && out[3].is_ok());
    assert!(
        out[1]
            .as_ref()
            .unwrap_err()
            .to_string()
            .contains("no triangles")
    );
    assert!(
        out[2]
            .as_ref()
            .unwrap_err()
            .to_string()
            .contains("vertex 7")
    );
}

#[test]
fn closed_surface_is_refused() {
    // a tetrahedron has no boundary
    let m = Mesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
    );
    let e = flatten(&m, &params(), target()).unwrap_err().to_string();
    assert!(e.contains("no boundary"), "{e}");
}

/// Reweighted ARAP on a sphere cap (no isometric flattening exists: the
/// error must go somewhere): it lowers the worst edge error and pays at
/// most 25 % in edge_rms, with no flip; with no rounds it is plain ARAP.
#[test]
fn reweighted_rounds_lower_the_worst_edge_of_a_sphere_cap_at_a_bounded_rms_cost() {
    let cap = crate::support::polar(16, 64, |s, a| {
        let t = s * std::f64::consts::PI / 4.0;
        [t.sin() * a.cos(), t.sin() * a.sin(), t.cos()]
    });
    let plain = flatten(
        &cap,
        &FlattenParams {
            reweight_rounds: 0,
            ..FlattenParams::default()
        },
        target(),
    )
    .unwrap();
    let reweighted = flatten(&cap, &FlattenParams::default(), target()).unwrap();
    let (p, r) = (plain.distortion, reweighted.distortion);
    assert!(r.edge_max < 0.9 * p.edge_max, "{r:?} against plain {p:?}");
    assert!(r.edge_rms <= 1.25 * p.edge_rms, "{r:?} against plain {p:?}");
    assert_eq!((r.flipped, r.overlaps), (0, 0));
    assert!(reweighted.arap_iterations <= FlattenParams::default().arap_max_iterations);
}

#[test]
fn an_exactly_developable_piece_stops_as_soon_as_it_is_exact() {
    // a half cylinder of flat quads: polyhedrally developable, its LSCM
    // start is exact to rounding, and the energy's relative change from
    // there is noise that never falls below arap_tolerance (ALSTOM's piece
    // 1 ran all 100 iterations from edge_max 1.4e-12 to 7.1e-14)
    let m = grid(40, 20, |u, v| {
        let a = std::f64::consts::PI * u;
        [a.cos(), a.sin(), 2.0 * v]
    });
    let p = flatten(&m, &params(), target()).unwrap();
    assert!(p.distortion.edge_max < 1e-9, "{:?}", p.distortion);
    assert!(p.arap_converged);
    assert!(p.arap_iterations <= 2, "{} iterations", p.arap_iterations);
}
