//! `flatten::minimax`: a pattern's worst edge driven down in the Lp norm
//! of its edge-length errors, on sphere caps (not developable: ARAP's
//! pattern leaves a clear worst edge).
use std::f64::consts::PI;

use flatcut::flatten::{FlattenParams, Pattern, flatten, hold_seams, minimax};
use flatcut::mesh::Mesh;

use crate::support::{polar, side_off, target};
use flatcut::testing::outline_side;

/// A sphere cap of `degrees` from the pole, 16 rings of 48.
fn cap(degrees: f64) -> Mesh {
    let theta = degrees * PI / 180.0;
    polar(16, 48, |s, a| {
        let t = s * theta;
        [t.sin() * a.cos(), t.sin() * a.sin(), t.cos()]
    })
}

/// The relative length error of every edge of `mesh` at `uv`, the worst.
fn worst_edge(mesh: &Mesh, uv: &[[f64; 2]]) -> f64 {
    mesh.triangles
        .iter()
        .flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]])
        .map(|[a, b]| {
            let (p, q) = (mesh.positions[a as usize], mesh.positions[b as usize]);
            let l3 = (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>().sqrt();
            let (u, v) = (uv[a as usize], uv[b as usize]);
            ((u[0] - v[0]).hypot(u[1] - v[1]) / l3 - 1.0).abs()
        })
        .fold(0.0, f64::max)
}

/// On a 60° cap ARAP (and its reweighted rounds) leaves a worst edge the
/// descent brings down by more than a fifth (0.124 → 0.089 when
/// written), recomputed here from the
/// pattern's own positions, with no flip, no overlap and no more
/// `edge_rms` than the reweighted rounds may cost.
#[test]
fn the_worst_edge_of_a_sphere_cap_comes_down_flip_free() {
    let mesh = cap(60.0);
    let params = FlattenParams::default();
    let plain = flatten(&mesh, &params, target()).expect("flattens");
    assert_eq!(plain.flaws(), 0);
    let down = minimax(&mesh, &plain, &[], &params, target(), 0.005)
        .expect("descends")
        .expect("the descent lowers the worst edge");
    let (d, was) = (&down.distortion, &plain.distortion);
    assert_eq!((d.flipped, d.overlaps), (0, 0));
    assert!((worst_edge(&mesh, &down.uv) - d.edge_max).abs() < 1e-12);
    assert!(
        d.edge_max < 0.8 * was.edge_max,
        "edge_max {} against ARAP's {}",
        d.edge_max,
        was.edge_max
    );
    assert!(d.edge_rms <= 1.25 * was.edge_rms, "{d:?} against {was:?}");
}

/// A third of a 45° cap's rim held as one side: held by `hold_seams`,
/// then descended, the side stays within half the tolerance of its 3D
/// length while the worst edge comes down.
#[test]
fn a_held_side_stays_at_its_length() {
    let mesh = cap(45.0);
    let params = FlattenParams::default();
    let plain = flatten(&mesh, &params, target()).expect("flattens");
    let sides = [outline_side(&mesh, &plain.outline, plain.outline.len() / 3)];
    let tolerance = 0.005;
    let held: Pattern = hold_seams(&mesh, &plain, &sides, &params, target(), tolerance)
        .expect("holds")
        .expect("the side was off");
    assert!(side_off(&sides[0], &held.uv).abs() <= 0.5 * tolerance);
    let down = minimax(&mesh, &held, &sides, &params, target(), tolerance)
        .expect("descends")
        .expect("the descent lowers the worst edge");
    assert_eq!(down.flaws(), 0);
    assert!(down.distortion.edge_max < held.distortion.edge_max);
    let after = side_off(&sides[0], &down.uv);
    assert!(
        after.abs() <= 0.5 * tolerance,
        "the side is {after} off its 3D length"
    );
}

/// Off with `minimax_iterations = 0`, and left out for a pattern within
/// the target; the same pattern, in units a thousand times smaller, comes
/// down to the same worst edge (the descent works in the mesh's mean edge
/// length).
#[test]
fn the_descent_is_off_within_the_target_and_the_same_in_any_unit() {
    let mesh = cap(60.0);
    let params = FlattenParams::default();
    let plain = flatten(&mesh, &params, target()).expect("flattens");
    let off = FlattenParams {
        minimax_iterations: 0,
        ..params.clone()
    };
    assert_eq!(
        minimax(&mesh, &plain, &[], &off, target(), 0.005).unwrap(),
        None
    );
    let within = plain.distortion.edge_max;
    assert_eq!(
        minimax(&mesh, &plain, &[], &params, within, 0.005).unwrap(),
        None
    );
    let down = minimax(&mesh, &plain, &[], &params, target(), 0.005)
        .unwrap()
        .expect("descends");
    let small = Mesh::new(
        mesh.positions
            .iter()
            .map(|p| p.map(|c| c / 1024.0))
            .collect(),
        mesh.triangles.clone(),
    );
    let small_plain = Pattern {
        uv: plain.uv.iter().map(|p| p.map(|c| c / 1024.0)).collect(),
        ..plain.clone()
    };
    let small_down = minimax(&small, &small_plain, &[], &params, target(), 0.005)
        .unwrap()
        .expect("descends");
    assert!(
        (small_down.distortion.edge_max - down.distortion.edge_max).abs()
            <= 1e-9 * down.distortion.edge_max,
        "{} against {}",
        small_down.distortion.edge_max,
        down.distortion.edge_max
    );
}
