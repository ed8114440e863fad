//! The features on the shared real meshes: Gauss-Bonnet on every one of them
//! (an identity of the angle sums that no hand-picked figure can fake), and
//! Σϖ / FLV unchanged when the same mesh is written in every format.

use crate::support::{self, features_of, loaded};
use std::f64::consts::{PI, TAU};

use flatcut::features;
use flatcut::load::Loaded;
use flatcut::mesh::{PlyColors, PlyEncoding, write_obj, write_off, write_ply, write_stl};

#[test]
fn gauss_bonnet_holds_on_every_shared_mesh() {
    let dir = match support::shared_meshes() {
        Some(d) => d,
        None => return,
    };
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "off" || x == "stl"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 15,
        "{} meshes in {}",
        files.len(),
        dir.display()
    );
    for path in files {
        let l = loaded(&path);
        let f = features_of(&l);
        // Σ_interior (2π − θ) + Σ_boundary (π − θ) = 2πχ.
        let boundary: f64 = (0..l.mesh.positions.len())
            .filter(|&v| l.topo.boundary_vertex[v])
            .map(|v| PI - f.theta[v])
            .sum();
        let chi = l.topo.euler();
        let rhs = TAU * chi as f64;
        let residual = f.angle_defect_sum + boundary - rhs;
        // Relative to 2π|χ|, or to 2π where χ = 0.
        let scale = rhs.abs().max(TAU);
        assert!(
            residual.abs() <= 1e-9 * scale,
            "{}: χ = {chi}, residual {residual:e}",
            path.display()
        );
        // Σϖ bounds the total curvature of the interior, and FLV follows eq. 14.
        assert!(f.sum_omega >= f.angle_defect_sum.abs() - 1e-9);
        assert_eq!(f.flv, features::flv(f.sum_omega));
    }
}

/// First-order bound, per vertex, on how much θ (and so ϖ) can move when
/// every coordinate is rounded to f32 (STL). Each point moves by at most
/// δ = √3·2⁻²⁴·max|c| (taken as twice that); an edge of length a then turns
/// by at most 2δ/a, so the corner between edges a and b moves by at most
/// 2δ(1/a + 1/b). A vertex's bound is the sum over its corners.
fn f32_bounds(l: &Loaded) -> Vec<f64> {
    let scale = l
        .mesh
        .positions
        .iter()
        .flatten()
        .fold(0.0f64, |m, c| m.max(c.abs()));
    let delta = scale * f64::from(f32::EPSILON) * 3f64.sqrt();
    let mut bound = vec![0.0; l.mesh.vertex_count()];
    for (f, t) in l.mesh.triangles.iter().enumerate() {
        let p = l.mesh.corners(f);
        let d = |u: [f64; 3], w: [f64; 3]| {
            ((u[0] - w[0]).powi(2) + (u[1] - w[1]).powi(2) + (u[2] - w[2]).powi(2)).sqrt()
        };
        for k in 0..3 {
            let (a, b) = (d(p[k], p[(k + 1) % 3]), d(p[k], p[(k + 2) % 3]));
            bound[t[k] as usize] += 2.0 * delta * (1.0 / a + 1.0 / b);
        }
    }
    bound
}

/// The f32 rounding of a position, as a hashable key.
fn f32_key(p: [f64; 3]) -> [u32; 3] {
    p.map(|c| (c as f32).to_bits())
}

fn stable_across_formats(name: &str) {
    let source = shared_mesh!(name);
    let original = loaded(&source);
    let base = features_of(&original);
    let dir = tempfile::tempdir().unwrap();
    let at = |file: &str| dir.path().join(file);
    let m = &original.mesh;
    write_obj(&at("m.obj"), m, None).unwrap();
    write_off(&at("m.off"), m).unwrap();
    write_ply(&at("a.ply"), m, PlyEncoding::Ascii, PlyColors::None).unwrap();
    write_ply(
        &at("le.ply"),
        m,
        PlyEncoding::BinaryLittleEndian,
        PlyColors::None,
    )
    .unwrap();
    write_ply(
        &at("be.ply"),
        m,
        PlyEncoding::BinaryBigEndian,
        PlyColors::None,
    )
    .unwrap();
    write_stl(&at("b.stl"), m, true).unwrap();
    write_stl(&at("a.stl"), m, false).unwrap();
    let bounds = f32_bounds(&original);
    let bound: f64 = bounds.iter().sum();
    let by_key: std::collections::HashMap<[u32; 3], usize> = m
        .positions
        .iter()
        .enumerate()
        .map(|(v, &p)| (f32_key(p), v))
        .collect();
    assert_eq!(
        by_key.len(),
        m.vertex_count(),
        "{name}: vertices collide in f32"
    );
    for (file, exact) in [
        ("m.obj", true),
        ("m.off", true),
        ("a.ply", true),
        ("le.ply", true),
        ("be.ply", true),
        ("b.stl", false),
        ("a.stl", false),
    ] {
        let l = loaded(&at(file));
        assert_eq!(l.mesh.vertex_count(), m.vertex_count(), "{name} via {file}");
        assert_eq!(
            l.mesh.triangle_count(),
            m.triangle_count(),
            "{name} via {file}"
        );
        let f = features_of(&l);
        let d = (f.sum_omega - base.sum_omega).abs();
        if exact {
            // f64 formats give back the same mesh, so the same bits.
            assert_eq!(
                f.sum_omega.to_bits(),
                base.sum_omega.to_bits(),
                "{name} via {file}"
            );
            assert_eq!(f.counts, base.counts, "{name} via {file}");
        } else {
            // Every vertex's ϖ within its own rounding bound, and so Σϖ.
            for (v, &p) in l.mesh.positions.iter().enumerate() {
                let o = by_key[&f32_key(p)];
                let dv = (f.omega[v] - base.omega[o]).abs();
                assert!(
                    dv <= bounds[o],
                    "{name} via {file}: Δϖ = {dv:e} at {o} > {:e}",
                    bounds[o]
                );
            }
            assert!(d <= bound, "{name} via {file}: ΔΣϖ = {d:e} > {bound:e}");
        }
        // FLV moves by the factor 0.5^ΔΣϖ.
        let ratio = f.flv / base.flv;
        assert!((ratio.ln()).abs() <= d * 2f64.ln() * (1.0 + 1e-9) + 1e-15);
        eprintln!(
            "{name} via {file}: Σϖ {:.9} (Δ {d:.2e}, f32 bound {bound:.2e}), FLV {:.6e}",
            f.sum_omega, f.flv
        );
    }
}

#[test]
fn sum_omega_is_stable_across_formats_head() {
    stable_across_formats("head.off");
}

#[test]
fn sum_omega_is_stable_across_formats_patch() {
    stable_across_formats("patch-01.off");
}

#[test]
fn sum_omega_is_stable_across_formats_cylinder() {
    stable_across_formats("cylinder_locally_refined.off");
}

#[test]
fn sum_omega_is_stable_across_formats_three_peaks() {
    stable_across_formats("three_peaks.off");
}

#[test]
fn sum_omega_is_stable_across_formats_holes() {
    stable_across_formats("holes.off");
}
