//! The injective fallback on surfaces whose answer is known by hand:
//! Tutte's embedding of a rotationally symmetric disk (boundary on the
//! circle of the disk's area, centre at the origin, nothing flipped), SLIM
//! from it on a plane (the symmetric Dirichlet minimum is the isometry),
//! and a deep sphere cap, which ARAP from LSCM folds and the fallback
//! flattens with no flip and no overlap.
use std::f64::consts::PI;

use flatcut::flatten::frames::{area_floor, of_mesh};
use flatcut::flatten::overlap::crossing_pairs;
use flatcut::flatten::tutte::tutte;
use flatcut::flatten::{Analysis, FlattenParams, Start, flatten, flatten_folding, unfold};
use flatcut::mesh::Mesh;
use flatcut::topology::Topology;

use crate::support::{finger, from_tutte, polar, target};

fn flipped(m: &Mesh, uv: &[[f64; 2]]) -> usize {
    m.triangles
        .iter()
        .filter(|t| {
            let [a, b, c] = t.map(|v| uv[v as usize]);
            (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) <= 0.0
        })
        .count()
}

fn cap(max_angle: f64) -> Mesh {
    polar(16, 48, |s, a| {
        let t = s * max_angle;
        [t.sin() * a.cos(), t.sin() * a.sin(), t.cos()]
    })
}

#[test]
fn tutte_puts_the_boundary_on_the_circle_of_the_area_and_flips_nothing() {
    let m = cap(PI / 2.0);
    let topo = Topology::build(&m);
    let boundary = &topo.boundary_loops[0];
    let uv = tutte(
        &m.positions,
        boundary,
        &topo.vertex_neighbors,
        2.0,
        &Analysis::default(),
    )
    .unwrap();
    let radius = (2.0 / PI).sqrt();
    for &v in boundary {
        let p = uv[v as usize];
        assert!((p[0].hypot(p[1]) - radius).abs() < 1e-12, "{p:?}");
    }
    // by symmetry the centre vertex averages to the origin
    assert!(uv[0][0].hypot(uv[0][1]) < 1e-12, "{:?}", uv[0]);
    assert_eq!(flipped(&m, &uv), 0);
    assert_eq!(crossing_pairs(&uv, boundary), 0);
}

#[test]
fn slim_from_tutte_recovers_the_isometry_of_a_plane() {
    // a flat disk: the symmetric Dirichlet energy is lowest (4 per unit
    // area) exactly at an isometry
    let m = polar(8, 32, |s, a| [s * a.cos(), s * a.sin(), 0.0]);
    let (run, uv, area) = from_tutte(&m, |topo, fr, mut uv, mut slim| {
        let run = slim
            .run(&mut uv, &topo.boundary_loops[0], 200, 1e-12)
            .unwrap();
        (run, uv, fr.iter().map(|f| f.area).sum::<f64>())
    });
    assert!(
        (run.energy - 4.0 * area).abs() < 1e-6 * area,
        "{run:?} against {}",
        4.0 * area
    );
    let mut worst = 0.0f64;
    for t in &m.triangles {
        for k in 0..3 {
            let (i, j) = (t[k] as usize, t[(k + 1) % 3] as usize);
            let l3 = ((m.positions[i][0] - m.positions[j][0]).powi(2)
                + (m.positions[i][1] - m.positions[j][1]).powi(2))
            .sqrt();
            let l2 = (uv[i][0] - uv[j][0]).hypot(uv[i][1] - uv[j][1]);
            worst = worst.max((l2 - l3).abs() / l3);
        }
    }
    assert!(worst < 1e-4, "edge error {worst}");
    assert_eq!(flipped(&m, &uv), 0);
}

#[test]
fn slim_from_tutte_unrolls_a_long_finger() {
    // A finger: a tube of radius 1 and length 12 closed by a hemisphere,
    // open at its base. Tutte's embedding puts the base on the circle and
    // crowds the tube into the centre, squashed by about e^(-12) towards
    // the tip (the conformal map of a tube to a disk is exponential), and
    // every step from the 3D shapes crossed a zero area within a tiny
    // share of its length: the descent stalled there, two iterations in.
    // From progressive references it goes on and unrolls the tube.
    let m = finger(12.0);
    from_tutte(&m, |topo, fr, mut uv, mut slim| {
        let boundary = &topo.boundary_loops[0];
        let figures = |uv: &[[f64; 2]]| {
            let (positions, triangles) = (&m.positions, &m.triangles);
            flatcut::flatten::metrics::measure(positions, triangles, fr, &topo.edges, boundary, uv)
                .0
        };
        let start = figures(&uv);
        assert!(start.stretch_max > 1e8, "{start:?}");
        // the fallback's iterations and tolerance (`FlattenParams`' defaults)
        let params = FlattenParams::default();
        let run = slim
            .run(
                &mut uv,
                boundary,
                params.arap_max_iterations,
                params.fallback_tolerance,
            )
            .unwrap();
        let end = figures(&uv);
        // Stalled, the pattern kept Tutte's squash (stretch 5e7, edge_max
        // 7.43); a closed tube cannot be flattened without rings shrinking,
        // so its edge_max stays near 1 however far the descent goes.
        assert!(end.stretch_max < 1e3, "{end:?} after {run:?}");
        assert!(end.edge_max < 1.0, "{end:?} after {run:?}");
        assert!(
            end.edge_rms < 0.6 * start.edge_rms,
            "{end:?} from {start:?}"
        );
        assert_eq!(flipped(&m, &uv), 0);
        assert_eq!(crossing_pairs(&uv, boundary), 0);
    });
}

#[test]
fn a_deep_sphere_cap_that_arap_folds_comes_out_without_flips_or_overlaps() {
    // 95 % of a sphere's polar angle: no flattening is close to isometric,
    // and ARAP from the LSCM start folds it (hundreds of flips)
    let m = cap(0.95 * PI);
    let topo = Topology::build(&m);
    let boundary = &topo.boundary_loops[0];
    let params = FlattenParams::default();
    let fr = of_mesh(&m);
    let min_area = area_floor(&fr);
    let mut uv = flatcut::flatten::lscm::lscm(
        &m.positions,
        &m.triangles,
        &fr,
        min_area,
        boundary,
        &topo.vertex_neighbors,
    )
    .unwrap();
    let arap = flatcut::flatten::arap::Arap::new(
        &topo.vertex_neighbors,
        &m.triangles,
        &fr,
        min_area,
        flatcut::flatten::rim::Rim::none(),
        &Analysis::default(),
    )
    .unwrap();
    arap.run(&mut uv, params.arap_max_iterations, params.arap_tolerance);
    let folds = flipped(&m, &uv) + crossing_pairs(&uv, boundary);
    assert!(folds > 0, "the case no longer folds from LSCM + ARAP");

    let p = flatten(&m, &params, target()).unwrap();
    assert_eq!(p.start, Start::Tutte);
    assert_eq!((p.distortion.flipped, p.distortion.overlaps), (0, 0));
    assert!((p.area_3d - fr.iter().map(|f| f.area).sum::<f64>()).abs() < 1e-9);
    assert!(p.distortion.edge_rms.is_finite());
}

#[test]
fn a_pattern_that_does_not_fold_keeps_the_lscm_start() {
    let m = cap(PI / 3.0);
    let p = flatten(&m, &FlattenParams::default(), target()).unwrap();
    assert_eq!(p.start, Start::Lscm);
    assert_eq!((p.distortion.flipped, p.distortion.overlaps), (0, 0));
}

#[test]
fn the_deferred_fallback_gives_what_flatten_gives() {
    // the deep cap folds under ARAP: flatten_folding leaves it folded,
    // unfold then makes it injective as flatten does in one call
    let m = cap(0.95 * PI);
    let params = FlattenParams::default();
    let folded = flatten_folding(&m, &params, target()).unwrap();
    assert_eq!(folded.start, Start::Lscm);
    assert!(folded.flaws() > 0, "the case no longer folds");
    let whole = flatten(&m, &params, target()).unwrap();
    let deferred = unfold(&m, &params, folded).unwrap();
    assert_eq!(deferred.start, Start::Tutte);
    assert_eq!(deferred.uv, whole.uv);
}
