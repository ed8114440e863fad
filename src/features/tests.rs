//! Every equation on a surface whose answer is known by hand.
use std::f64::consts::{FRAC_PI_4, PI, TAU};

use super::*;
use crate::geometry::tests::vgroove;
use crate::topology::tests::{grid, octahedron, torus};

struct All {
    mesh: Mesh,
    topo: Topology,
    f: Features,
}

fn features_with(mesh: Mesh, params: &FeatureParams) -> All {
    let topo = Topology::build(&mesh);
    let geo = Geometry::compute(&mesh, &topo);
    let f = compute(&mesh, &topo, &geo, params);
    All { mesh, topo, f }
}

fn features(mesh: Mesh) -> All {
    features_with(mesh, &FeatureParams::default())
}

fn flipped(mut m: Mesh) -> Mesh {
    for t in &mut m.triangles {
        t.swap(1, 2);
    }
    m
}

fn flagged(w: &[bool]) -> Vec<usize> {
    (0..w.len()).filter(|&v| w[v]).collect()
}

/// Half a cylinder of radius `r` around the y axis, `n × m` quads, normals
/// pointing away from the axis.
fn half_cylinder(n: usize, m: usize, r: f64) -> Mesh {
    let mut g = grid(n, m);
    for p in &mut g.positions {
        let a = PI * (1.0 - p[0] / n as f64);
        *p = [r * a.cos(), p[1], r * a.sin()];
    }
    g
}

/// Rings of `n` vertices around a top vertex (index 0) at z = 0, ring r at
/// `ring(r)` = (radius, z), triangulated outward-up.
fn rings(n: usize, count: usize, ring: impl Fn(usize) -> (f64, f64)) -> Mesh {
    let mut p = vec![[0.0, 0.0, 0.0]];
    for r in 1..=count {
        let (rad, z) = ring(r);
        for k in 0..n {
            let a = TAU * k as f64 / n as f64;
            p.push([rad * a.cos(), rad * a.sin(), z]);
        }
    }
    let id = |r: usize, k: usize| (1 + (r - 1) * n + k % n) as u32;
    let mut t = Vec::new();
    for k in 0..n {
        t.push([0, id(1, k), id(1, k + 1)]);
    }
    for r in 1..count {
        for k in 0..n {
            t.push([id(r, k), id(r + 1, k), id(r + 1, k + 1)]);
            t.push([id(r, k), id(r + 1, k + 1), id(r, k + 1)]);
        }
    }
    Mesh::new(p, t)
}

/// A cone of half-angle `alpha`, apex up at the origin, `count` rings at unit
/// steps along the generators.
fn cone(n: usize, count: usize, alpha: f64) -> Mesh {
    rings(n, count, |r| {
        (r as f64 * alpha.sin(), -(r as f64) * alpha.cos())
    })
}

/// A cap of the unit sphere around its north pole (moved to the origin):
/// `count` rings of latitude, `step` radians apart.
fn sphere_cap(n: usize, count: usize, step: f64) -> Mesh {
    rings(n, count, |r| {
        let phi = r as f64 * step;
        (phi.sin(), phi.cos() - 1.0)
    })
}

/// The saddle z = (x² − y²)/(2R) over a centred `2n × 2n` grid.
fn saddle(n: usize, radius: f64) -> Mesh {
    let mut g = grid(2 * n, 2 * n);
    for p in &mut g.positions {
        let (x, y) = (p[0] - n as f64, p[1] - n as f64);
        *p = [x, y, (x * x - y * y) / (2.0 * radius)];
    }
    g
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, x| a.max(x.abs()))
}

#[test]
fn plane_has_no_features_and_no_flag() {
    let a = features(grid(6, 5));
    let f = &a.f;
    assert!(max_abs(&f.p) < 1e-15, "{}", max_abs(&f.p));
    assert!(max_abs(&f.t) < 1e-15);
    assert!(max_abs(&f.h) < 1e-15);
    assert!(max_abs(&f.omega) < 1e-14, "{}", max_abs(&f.omega));
    assert!(f.sum_omega < 1e-13 && (f.flv - 10.0).abs() < 1e-12);
    // Every threshold at its "0+" floor, and no flag set.
    let mean_edge = a
        .topo
        .edges
        .iter()
        .map(|&[u, w]| {
            let (p, q) = (a.mesh.positions[u as usize], a.mesh.positions[w as usize]);
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
        })
        .sum::<f64>()
        / a.topo.edges.len() as f64;
    assert_eq!(f.eps[..2], [NOISE, NOISE]);
    assert!((f.eps[2] - NOISE * mean_edge).abs() < 1e-24 && f.eps[3] == NOISE);
    assert_eq!(f.counts, FeatureCounts::default());
}

#[test]
fn tilted_plane_needs_the_noise_floor() {
    // The plane x + 2y + 3z = 0.3 through a rotated grid: exact zeros become
    // rounding noise, which "positive" keeps out and ε = 0 would not.
    let mut m = grid(9, 7);
    let (u, w) = (
        nalgebra::Vector3::new(2.0, -1.0, 0.0).normalize(),
        nalgebra::Vector3::new(3.0, 6.0, -5.0).normalize(),
    );
    for p in &mut m.positions {
        let q = u * (0.37 * p[0]) + w * (0.37 * p[1]) + nalgebra::Vector3::new(0.1, 0.1, 0.0);
        *p = [q.x, q.y, q.z];
    }
    let a = features(m.clone());
    assert!(max_abs(&a.f.p) < 1e-14 && max_abs(&a.f.t) < 1e-14 && max_abs(&a.f.h) < 1e-14);
    assert!(max_abs(&a.f.omega) < 1e-13);
    assert_eq!(a.f.counts, FeatureCounts::default());
    let zero = FeatureParams {
        eps1: Threshold::Value(0.0),
        eps2: Threshold::Value(0.0),
        eps3: Threshold::Value(0.0),
        eps4: Threshold::Value(0.0),
        rule: Flag::ALL.to_vec(),
    };
    let c = features_with(m, &zero).f.counts;
    assert!(c.w1 + c.w2 + c.w3 + c.w4 > 0, "{c:?}");
}

#[test]
fn cylinder_from_outside_is_developable_and_convex() {
    let a = features(half_cylinder(12, 6, 3.0));
    let f = &a.f;
    for v in 0..a.mesh.positions.len() {
        if !a.topo.boundary_vertex[v] {
            assert!(f.omega[v] < 1e-12, "ϖ[{v}] = {}", f.omega[v]);
        }
        assert!(f.p[v] < 1e-12 && f.h[v] < 1e-12);
    }
    assert!(f.t.iter().all(|&x| x < 1e-12));
    assert_eq!((f.counts.w1, f.counts.w2, f.counts.w3), (0, 0, 0));
    assert_eq!(f.counts.feature, 0);
    // It is not flat: the convexity is seen, with the other sign.
    assert!(f.h.iter().any(|&x| x < -0.01) && f.t.iter().any(|&x| x < -0.01));
}

#[test]
fn cylinder_from_inside_flags_the_valley_everywhere() {
    let a = features(flipped(half_cylinder(12, 6, 3.0)));
    let f = &a.f;
    // Seen from inside, every vertex lies in the valley: each has a concave
    // edge. T and H need a crease between two strips of faces at the vertex,
    // so the two straight sides (each inside one planar strip) have neither.
    assert_eq!(f.counts.w1, a.mesh.positions.len());
    let sides = |v: usize| a.mesh.positions[v][2].abs() < 1e-12;
    let inner: Vec<usize> = (0..a.mesh.positions.len()).filter(|&v| !sides(v)).collect();
    assert_eq!(inner.len(), 11 * 7);
    assert_eq!(flagged(&f.w[1]), inner);
    assert_eq!(flagged(&f.w[2]), inner);
    assert!(inner.iter().all(|&v| f.h[v] > 0.01));
    // Still developable: ϖ is 0, so the paper's rule selects nothing.
    assert_eq!(f.counts.w4, 0);
    assert_eq!(f.counts.feature, 0);
}

#[test]
fn vgroove_flags_its_valley_and_eq_values_match_by_hand() {
    // Slopes of 45° (φ = π/4) on either side of the crease x = 0.
    let (n, m) = (3, 4);
    let a = features(vgroove(n, m, n as f64));
    let (f, pos) = (&a.f, &a.mesh.positions);
    let x = |v: usize| pos[v][0];
    let crease: Vec<usize> = (0..pos.len()).filter(|&v| x(v) == 0.0).collect();
    let band: Vec<usize> = (0..pos.len()).filter(|&v| x(v).abs() <= 1.0).collect();
    // T and H flag exactly the crease. P is symmetric in its two vertices, so
    // it flags both ends of each concave edge: the crease and its one-ring.
    assert_eq!(flagged(&f.w[1]), crease);
    assert_eq!(flagged(&f.w[2]), crease);
    assert_eq!(flagged(&f.w[0]), band);
    let s = FRAC_PI_4.sin();
    for &v in &crease {
        if !a.topo.boundary_vertex[v] {
            // Eq. (3): the neighbour across the slope gives P = sin φ.
            assert!((f.p[v] - s).abs() < 1e-12, "P = {}", f.p[v]);
            // Eq. (8): two unit crease edges with β = 2φ: H = ¼·2·2φ = φ.
            assert!((f.h[v] - FRAC_PI_4).abs() < 1e-12, "H = {}", f.h[v]);
        } else {
            assert!((f.h[v] - FRAC_PI_4 / 2.0).abs() < 1e-12);
        }
    }
    // Eq. (5): across the crease the centroids are (2/3, 1/3, 0) apart, so
    // T = 2 sin φ / √5.
    for (e, &[u, w]) in a.topo.edges.iter().enumerate() {
        let on_crease = x(u as usize) == 0.0 && x(w as usize) == 0.0;
        let expect = if on_crease {
            2.0 * s / 5f64.sqrt()
        } else {
            0.0
        };
        assert!((f.t[e] - expect).abs() < 1e-12, "T[{e}] = {}", f.t[e]);
    }
    // A V-groove is developable: no vertex is non-flattenable, so the paper's
    // rule (with w4) selects none; the concavity flags alone select the crease.
    assert!(f.sum_omega < 1e-12);
    assert_eq!(f.counts.feature, 0);
    let rule = FeatureParams {
        rule: vec![Flag::Vertex, Flag::Triangle, Flag::Curvature],
        ..FeatureParams::default()
    };
    let b = features_with(vgroove(n, m, n as f64), &rule);
    assert_eq!(flagged(&b.f.feature), crease);
}

#[test]
fn ridge_flags_nothing() {
    let a = features(vgroove(3, 4, -3.0));
    let c = a.f.counts;
    assert_eq!((c.w1, c.w2, c.w3, c.feature), (0, 0, 0, 0));
    // The mirror image: negative where the groove is positive.
    let g = features(vgroove(3, 4, 3.0));
    for v in 0..a.mesh.positions.len() {
        assert!((a.f.h[v] + g.f.h[v]).abs() < 1e-12);
        assert!(a.f.p[v] <= 1e-15);
    }
}

#[test]
fn cone_apex_has_the_angle_defect_of_its_half_angle() {
    let alpha = 0.5f64;
    for n in [6, 40, 2000] {
        let a = features(cone(n, 3, alpha));
        let f = &a.f;
        // The apex angles are those of n isosceles triangles with the rim
        // chord 2 sin α sin(π/n): θ = 2n asin(sin α sin(π/n)).
        let theta = 2.0 * n as f64 * (alpha.sin() * (PI / n as f64).sin()).asin();
        assert!((f.theta[0] - theta).abs() < 1e-12);
        assert!((f.omega[0] - (TAU - theta)).abs() < 1e-12);
        // Away from the apex the cone is developable.
        for v in 1..a.mesh.positions.len() {
            assert!(f.omega[v] < 1e-12, "ϖ[{v}] = {}", f.omega[v]);
        }
        assert!((f.angle_defect_sum - (TAU - theta)).abs() < 1e-12);
        assert_eq!(f.counts.w4, 1);
    }
    // As n grows, the defect tends to 2π(1 − sin α).
    let f = features(cone(2000, 3, alpha)).f;
    assert!((f.omega[0] - TAU * (1.0 - alpha.sin())).abs() < 1e-5);
}

#[test]
fn sphere_cap_gaps_and_saddle_overlaps() {
    let cap = features(sphere_cap(24, 6, 0.15));
    let saddle = features(saddle(4, 5.0));
    for (a, sign) in [(&cap, 1.0), (&saddle, -1.0)] {
        let mut interior = 0;
        for v in 0..a.mesh.positions.len() {
            if a.topo.boundary_vertex[v] {
                assert_eq!(a.f.omega[v], 0.0);
                continue;
            }
            interior += 1;
            let defect = TAU - a.f.theta[v];
            assert!(a.f.omega[v] > 1e-4, "ϖ[{v}] = {}", a.f.omega[v]);
            assert!(sign * defect > 0.0, "2π − θ = {defect} at {v}");
            assert!((a.f.omega[v] - defect.abs()).abs() < 1e-15);
        }
        assert!(interior > 10);
        assert!(sign * a.f.angle_defect_sum > 0.0);
        assert!((a.f.sum_omega - sign * a.f.angle_defect_sum).abs() < 1e-12);
    }
    // The cap's total curvature approaches the spherical cap's area 2π(1 − cos φ)
    // (less the last ring, which is boundary).
    let expect = TAU * (1.0 - (5.5f64 * 0.15).cos());
    assert!((cap.f.angle_defect_sum - expect).abs() < 0.05 * expect);
    // Convex: no concave flag on the cap.
    assert_eq!(
        (cap.f.counts.w1, cap.f.counts.w2, cap.f.counts.w3),
        (0, 0, 0)
    );
}

/// Σ_interior (2π − θ) + Σ_boundary (π − θ) = 2πχ.
pub(crate) fn gauss_bonnet_residual(topo: &Topology, f: &Features) -> (f64, f64) {
    let mut lhs = f.angle_defect_sum;
    for (v, &b) in topo.boundary_vertex.iter().enumerate() {
        if b {
            lhs += PI - f.theta[v];
        }
    }
    let rhs = TAU * topo.euler() as f64;
    (lhs - rhs, rhs.abs().max(TAU))
}

#[test]
fn gauss_bonnet_holds_on_synthetic_surfaces() {
    for m in [
        grid(5, 3),
        octahedron(),
        torus(12, 8),
        cone(9, 3, 0.7),
        sphere_cap(10, 4, 0.3),
        saddle(3, 2.0),
        vgroove(3, 3, 2.0),
        half_cylinder(7, 3, 1.0),
    ] {
        let a = features(m);
        let (res, scale) = gauss_bonnet_residual(&a.topo, &a.f);
        assert!(res.abs() < 1e-9 * scale, "residual {res}");
    }
}

#[test]
fn h_is_integrated_and_p_t_omega_are_scale_free() {
    let a = features(sphere_cap(12, 4, 0.3));
    let mut m = a.mesh.clone();
    for p in &mut m.positions {
        *p = p.map(|c| 2.0 * c);
    }
    let b = features(m);
    for v in 0..a.mesh.positions.len() {
        assert!((b.f.h[v] - 2.0 * a.f.h[v]).abs() < 1e-12);
        assert!((b.f.p[v] - a.f.p[v]).abs() < 1e-12);
        assert!((b.f.omega[v] - a.f.omega[v]).abs() < 1e-12);
    }
    // The "positive" floor of ε3 follows the mesh's scale.
    assert!((b.f.eps[2] - 2.0 * a.f.eps[2]).abs() < 1e-20);
}

#[test]
fn quantile_threshold_flags_the_top_fraction() {
    let params = FeatureParams {
        eps4: Threshold::Quantile(0.75),
        ..FeatureParams::default()
    };
    let a = features_with(saddle(10, 3.0), &params);
    let interior: Vec<f64> = (0..a.mesh.positions.len())
        .filter(|&v| !a.topo.boundary_vertex[v])
        .map(|v| a.f.omega[v])
        .collect();
    let above = interior.iter().filter(|&&x| x > a.f.eps[3]).count();
    assert_eq!(above, a.f.counts.w4);
    // Nearest rank: at most a quarter of the interior lies strictly above.
    assert!(
        above <= interior.len() / 4 && above > 0,
        "{above} of {}",
        interior.len()
    );
    let at = interior.iter().filter(|&&x| x >= a.f.eps[3]).count();
    assert!(at > interior.len() / 4);
}

#[test]
fn explicit_thresholds_are_used_as_given() {
    let params = FeatureParams {
        eps1: Threshold::Value(0.5),
        eps2: Threshold::Value(0.3),
        eps3: Threshold::Value(0.5),
        eps4: Threshold::Value(0.0),
        rule: Flag::ALL.to_vec(),
    };
    let a = features_with(vgroove(3, 4, 3.0), &params);
    assert_eq!(a.f.eps, [0.5, 0.3, 0.5, 0.0]);
    let x = |v: usize| a.mesh.positions[v][0];
    let interior = |v: usize| !a.topo.boundary_vertex[v];
    let crease: Vec<usize> = (0..a.mesh.positions.len())
        .filter(|&v| x(v) == 0.0)
        .collect();
    // T = 0.632 > 0.3 on the crease; H = π/4 inside, π/8 on the boundary.
    assert_eq!(flagged(&a.f.w[1]), crease);
    let inner: Vec<usize> = crease.iter().copied().filter(|&v| interior(v)).collect();
    assert_eq!(flagged(&a.f.w[2]), inner);
    // P = sin 45° ≈ 0.7071 on the edges from the crease to the slopes, at
    // both ends: flagged above 0.70, not above 0.71.
    for (eps1, expect) in [(0.70, true), (0.71, false)] {
        let b = features_with(
            vgroove(3, 4, 3.0),
            &FeatureParams {
                eps1: Threshold::Value(eps1),
                ..params.clone()
            },
        );
        for v in 0..a.mesh.positions.len() {
            if interior(v) && x(v).abs() <= 1.0 {
                assert_eq!(b.f.w[0][v], expect, "ε1 = {eps1}, vertex {v}");
            }
        }
    }
}

#[test]
fn sum_omega_and_flv_match_the_paper() {
    // Table 1: whole nose model Σϖ = 12.3425, FLV = 0.0019; segment 3,
    // Σϖ = 0.9884, FLV = 5.0404.
    assert!((flv(12.3425) - 0.0019).abs() < 0.00005);
    assert!((flv(0.9884) - 5.0404).abs() < 0.00005);
    assert_eq!(flv(0.0), 10.0);
    assert_eq!(flv(1.0), 5.0);
    let mesh = sphere_cap(16, 5, 0.2);
    let topo = Topology::build(&mesh);
    let geo = Geometry::compute(&mesh, &topo);
    let f = compute(&mesh, &topo, &geo, &FeatureParams::default());
    assert_eq!(sum_omega(&mesh, &topo, &geo), f.sum_omega);
    assert_eq!(f.flv, flv(f.sum_omega));
}

#[test]
fn sums_do_not_depend_on_the_thread_count() {
    let mesh = saddle(60, 7.0); // 14 641 vertices: several chunks
    let topo = Topology::build(&mesh);
    let geo = Geometry::compute(&mesh, &topo);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let seq = one.install(|| compute(&mesh, &topo, &geo, &FeatureParams::default()));
    let par = compute(&mesh, &topo, &geo, &FeatureParams::default());
    assert_eq!(seq.sum_omega.to_bits(), par.sum_omega.to_bits());
    assert_eq!(
        seq.angle_defect_sum.to_bits(),
        par.angle_defect_sum.to_bits()
    );
    assert_eq!(seq.counts, par.counts);
}

#[test]
fn params_parse_every_threshold_form() {
    let p: FeatureParams = toml::from_str(
        r#"
        eps1 = 0
        eps2 = 0.25
        eps3 = "positive"
        eps4 = { quantile = 0.8 }
        rule = ["vertex", "curvature"]
        "#,
    )
    .unwrap();
    assert_eq!(p.eps1, Threshold::Value(0.0));
    assert_eq!(p.eps2, Threshold::Value(0.25));
    assert_eq!(p.eps3, Threshold::Positive);
    assert_eq!(p.eps4, Threshold::Quantile(0.8));
    assert_eq!(p.rule, vec![Flag::Vertex, Flag::Curvature]);
    // Round trip through the effective-configuration printout.
    let back: FeatureParams = toml::from_str(&toml::to_string(&p).unwrap()).unwrap();
    assert_eq!(back, p);
    // Defaults fill in.
    let d: FeatureParams = toml::from_str("").unwrap();
    assert_eq!(d, FeatureParams::default());
    assert_eq!(
        serde_json::to_value(&d.rule).unwrap(),
        serde_json::json!(["vertex", "triangle", "flatness"])
    );
    for f in Flag::ALL {
        assert_eq!(serde_json::to_value(f).unwrap(), f.name());
    }
}

#[test]
fn params_refuse_bad_values_with_a_message() {
    for (text, says) in [
        ("eps4 = { quantile = 1.5 }", "outside 0..=1"),
        ("eps4 = { q = 0.5 }", "unexpected key"),
        ("eps1 = \"zero\"", "positive"),
        ("rule = []", "at least one"),
        ("rule = [\"vertex\", \"vertex\"]", "twice"),
        ("rule = [\"concave\"]", "unknown variant"),
        ("eps5 = 1", "unknown field"),
    ] {
        let err = toml::from_str::<FeatureParams>(text)
            .unwrap_err()
            .to_string();
        assert!(err.contains(says), "{text}: {err}");
    }
}

#[test]
fn quantile_is_nearest_rank() {
    let v: Vec<f64> = (0..11).map(f64::from).collect();
    assert_eq!(quantile(v.clone(), 0.0), Some(0.0));
    assert_eq!(quantile(v.clone(), 0.5), Some(5.0));
    assert_eq!(quantile(v.clone(), 0.92), Some(9.0));
    assert_eq!(quantile(v, 1.0), Some(10.0));
    assert_eq!(quantile(Vec::new(), 0.5), None);
}
