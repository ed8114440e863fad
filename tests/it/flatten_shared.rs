//! Flattening the shared real meshes, and the honesty check: the figures a
//! pattern reports are recomputed from the OBJ flatcut writes (v + vt), read
//! back by an independent parser in this file.

use flatcut::flatten::{FlattenParams, flatten};
use flatcut::mesh::{Mesh, ReadOptions, read, write_obj};
use flatcut::topology::orient;

use crate::support::target;

fn load(path: &std::path::Path) -> Mesh {
    let (mut m, _) = read(path, &ReadOptions::default()).unwrap();
    orient(&mut m);
    m
}

#[test]
fn developable_cylinder_flattens_as_one_piece() {
    let path = shared_mesh!("cylinder_locally_refined.off");
    let m = load(&path);
    let p = flatten(&m, &FlattenParams::default(), target()).unwrap();
    let d = p.distortion;
    assert!(d.edge_rms <= 0.002, "{d:?}");
    assert_eq!((d.flipped, d.overlaps), (0, 0), "{d:?}");
    assert!((d.area_ratio - 1.0).abs() < 1e-3, "{d:?}");
}

/// The contract's figures, written out independently of `flatten::metrics`:
/// per-edge relative length error, areas by the shoelace formula, and the
/// singular values of each triangle's map from the eigenvalues of JᵀJ with
/// J = Q·P⁻¹ built from 3D edge vectors projected on an orthonormal basis.
fn figures(v: &[[f64; 3]], uv: &[[f64; 2]], f: &[[usize; 3]]) -> [f64; 5] {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mut edges = std::collections::BTreeSet::new();
    for t in f {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let (mut sq, mut mx) = (0.0, 0.0f64);
    for &(a, b) in &edges {
        let l3 = dot(sub(v[a], v[b]), sub(v[a], v[b])).sqrt();
        let l2 = ((uv[a][0] - uv[b][0]).powi(2) + (uv[a][1] - uv[b][1]).powi(2)).sqrt();
        let r = (l2 - l3) / l3;
        sq += r * r;
        mx = mx.max(r.abs());
    }
    let (mut a2, mut a3, mut smax, mut flips) = (0.0, 0.0, 0.0f64, 0.0);
    for t in f {
        let (e1, e2) = (sub(v[t[1]], v[t[0]]), sub(v[t[2]], v[t[0]]));
        let x = e1.map(|c| c / dot(e1, e1).sqrt());
        let y0 = sub(e2, x.map(|c| c * dot(e2, x)));
        let y = y0.map(|c| c / dot(y0, y0).sqrt());
        let p = [[dot(e1, x), dot(e2, x)], [dot(e1, y), dot(e2, y)]];
        let q = [
            [uv[t[1]][0] - uv[t[0]][0], uv[t[2]][0] - uv[t[0]][0]],
            [uv[t[1]][1] - uv[t[0]][1], uv[t[2]][1] - uv[t[0]][1]],
        ];
        let dp = p[0][0] * p[1][1] - p[0][1] * p[1][0];
        let dq = q[0][0] * q[1][1] - q[0][1] * q[1][0];
        a3 += 0.5 * dp.abs();
        a2 += 0.5 * dq.abs();
        if dq * dp < 0.0 {
            flips += 1.0;
        }
        let pi = [[p[1][1] / dp, -p[0][1] / dp], [-p[1][0] / dp, p[0][0] / dp]];
        let j = [
            [
                q[0][0] * pi[0][0] + q[0][1] * pi[1][0],
                q[0][0] * pi[0][1] + q[0][1] * pi[1][1],
            ],
            [
                q[1][0] * pi[0][0] + q[1][1] * pi[1][0],
                q[1][0] * pi[0][1] + q[1][1] * pi[1][1],
            ],
        ];
        // eigenvalues of JᵀJ
        let m00 = j[0][0] * j[0][0] + j[1][0] * j[1][0];
        let m11 = j[0][1] * j[0][1] + j[1][1] * j[1][1];
        let m01 = j[0][0] * j[0][1] + j[1][0] * j[1][1];
        let (tr, det) = (m00 + m11, m00 * m11 - m01 * m01);
        let disc = (tr * tr / 4.0 - det).max(0.0).sqrt();
        let (s1, s2) = ((tr / 2.0 + disc).sqrt(), (tr / 2.0 - disc).max(0.0).sqrt());
        smax = smax.max(s1.max(1.0 / s2));
    }
    [(sq / edges.len() as f64).sqrt(), mx, a2 / a3, smax, flips]
}

#[test]
fn reported_figures_match_the_written_obj() {
    let path = shared_mesh!("patch-01.off");
    let m = load(&path);
    let p = flatten(&m, &FlattenParams::default(), target()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("segment_00.obj");
    write_obj(&obj, &m, Some(&p.uv)).unwrap();
    let (v, vt, f) = crate::support::parse_obj(&std::fs::read_to_string(&obj).unwrap());
    assert_eq!(
        (v.len(), vt.len(), f.len()),
        (m.vertex_count(), m.vertex_count(), m.triangle_count())
    );
    let [rms, mx, ar, smax, flips] = figures(&v, &vt, &f);
    let d = p.distortion;
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * b.abs().max(1.0);
    assert!(
        close(rms, d.edge_rms, 1e-9),
        "edge_rms {rms} vs {}",
        d.edge_rms
    );
    assert!(
        close(mx, d.edge_max, 1e-9),
        "edge_max {mx} vs {}",
        d.edge_max
    );
    assert!(
        close(ar, d.area_ratio, 1e-9),
        "area_ratio {ar} vs {}",
        d.area_ratio
    );
    // the eigenvalue route to σ2 loses digits for a near-isometry: 1e-6
    assert!(
        close(smax, d.stretch_max, 1e-6),
        "stretch_max {smax} vs {}",
        d.stretch_max
    );
    assert_eq!(flips as usize, d.flipped);
    // a non-trivial case: the patch is doubly curved
    assert!(d.edge_rms > 0.01);
}
