//! Checks every segmentation must pass, shared by the cut tests.
use std::collections::HashMap;

use flatcut::cut::{CutLine, min_angle};
use flatcut::geometry::Geometry;
use flatcut::mesh::Mesh;
use flatcut::testing::Segmentation;
use flatcut::topology::{NONE, Topology};
use nalgebra::Vector3;

pub fn area(m: &Mesh) -> f64 {
    flatcut::cut::area(m)
}

/// Σϖ (eq. 13) of a mesh.
pub fn sum_omega(m: &Mesh) -> f64 {
    let t = Topology::build(m);
    flatcut::features::sum_omega(m, &t, &Geometry::compute(m, &t))
}

fn p3(m: &Mesh, v: u32) -> Vector3<f64> {
    Vector3::from(m.positions[v as usize])
}

/// Asserts the invariants of a segmentation of `input`:
/// - areas add up (1e-9 relative);
/// - every segment is an oriented manifold (each edge has at most two
///   faces, running it in opposite directions) and connected;
/// - its seam edges are boundary edges, and the segment across has the same
///   edge reversed with the same positions; seam lengths agree both ways;
/// - the provenance maps are in range and a copied vertex sits where its
///   input vertex does;
/// - no angle below `min(min_angle, angle of the source triangle)`;
/// - every cut vertex lies on the surface S of one of the cuts: a new
///   vertex to rounding, a snapped input vertex within one edge's change of g.
pub fn check(input: &Mesh, seg: &Segmentation, min_angle_deg: f64) {
    let whole = area(input);
    let sum: f64 = seg.segments.iter().map(|s| area(&s.mesh)).sum();
    assert!(
        (sum - whole).abs() <= 1e-9 * whole,
        "areas: {sum} vs {whole}"
    );
    let scale = input
        .positions
        .iter()
        .flat_map(|p| p.iter().map(|c| c.abs()))
        .fold(0.0, f64::max)
        .max(1.0);
    let input_topo = Topology::build(input);
    let mut seam_length: HashMap<(usize, u32), f64> = HashMap::new();
    for (i, s) in seg.segments.iter().enumerate() {
        let m = &s.mesh;
        assert_eq!(s.source_vertex.len(), m.positions.len());
        assert_eq!(s.source_face.len(), m.triangles.len());
        let t = Topology::build(m);
        assert!(
            t.non_manifold_edges.is_empty(),
            "segment {i}: non-manifold edge"
        );
        assert!(
            t.non_manifold_vertices.is_empty(),
            "segment {i}: non-manifold vertex"
        );
        assert_eq!(t.components.len(), 1, "segment {i} is not connected");
        for e in 0..t.edges.len() {
            if t.edge_faces[e][1] != NONE {
                assert!(
                    t.is_interior_edge(e),
                    "segment {i}: faces disagree in orientation"
                );
            }
        }
        for (v, &src) in s.source_vertex.iter().enumerate() {
            if src != NONE {
                assert_eq!(m.positions[v], input.positions[src as usize]);
            }
        }
        // Slivers.
        for (f, tri) in m.triangles.iter().enumerate() {
            let src = s.source_face[f] as usize;
            let [a, b, c] = input.triangles[src].map(|v| p3(input, v));
            let limit = min_angle_deg.to_radians().min(min_angle(&a, &b, &c));
            let got = min_angle(&p3(m, tri[0]), &p3(m, tri[1]), &p3(m, tri[2]));
            assert!(
                got >= limit * (1.0 - 1e-9),
                "segment {i} face {f}: angle {:.4}° < {:.4}°",
                got.to_degrees(),
                limit.to_degrees()
            );
        }
        // Seams.
        let boundary: HashMap<(u32, u32), ()> = t
            .edges
            .iter()
            .enumerate()
            .filter(|(e, _)| t.edge_faces[*e][1] == NONE)
            .map(|(_, &[a, b])| ((a, b), ()))
            .collect();
        for &(a, b, other) in &s.seam_edges {
            assert!(
                boundary.contains_key(&(a.min(b), a.max(b))),
                "segment {i}: seam edge ({a}, {b}) is not on its boundary"
            );
            let o = &seg.segments[other as usize];
            let (pa, pb) = (m.positions[a as usize], m.positions[b as usize]);
            let back = o.seam_edges.iter().any(|&(c, d, x)| {
                x as usize == i
                    && o.mesh.positions[c as usize] == pb
                    && o.mesh.positions[d as usize] == pa
            });
            assert!(
                back,
                "segment {i}: seam ({a}, {b}) has no twin in segment {other}"
            );
            *seam_length.entry((i, other)).or_default() += (p3(m, a) - p3(m, b)).norm();
            for v in [a, b] {
                check_on_cut(
                    input,
                    &input_topo,
                    &seg.cuts,
                    m.positions[v as usize],
                    s.source_vertex[v as usize],
                    scale,
                );
            }
        }
    }
    for (&(i, j), &l) in &seam_length {
        let back = seam_length
            .get(&(j as usize, i as u32))
            .copied()
            .unwrap_or(0.0);
        assert!(
            (l - back).abs() <= 1e-9 * l.max(1.0),
            "seam {i}/{j}: {l} vs {back}"
        );
    }
}

/// A cut vertex lies on S of some cut: a new vertex to rounding, an input
/// vertex (snapped) no further from S than the change of g along one of its
/// edges.
fn check_on_cut(
    input: &Mesh,
    topo: &Topology,
    cuts: &[CutLine],
    p: [f64; 3],
    src: u32,
    scale: f64,
) {
    let ok = cuts.iter().any(|c| {
        let g = c.g(p).abs();
        if src == NONE {
            g <= 1e-9 * scale
        } else {
            let step = topo
                .vertex_neighbors
                .row(src as usize)
                .iter()
                .map(|&w| (c.g(input.positions[w as usize]) - c.g(p)).abs())
                .fold(0.0, f64::max);
            g <= step
        }
    });
    assert!(
        ok,
        "cut vertex {p:?} (source {src}) is on no cut's surface S"
    );
}

/// Number of input vertices the cuts pass through (snapped onto S).
pub fn vertices_on_cuts(seg: &Segmentation) -> usize {
    let mut v: Vec<u32> = seg
        .segments
        .iter()
        .flat_map(|s| {
            s.seam_edges
                .iter()
                .flat_map(|&(a, b, _)| [s.source_vertex[a as usize], s.source_vertex[b as usize]])
        })
        .filter(|&x| x != NONE)
        .collect();
    v.sort_unstable();
    v.dedup();
    v.len()
}
