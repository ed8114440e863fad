//! The disk check: segments that are not disks get seams until they are, and
//! then flatten.
use std::f64::consts::TAU;

use flatcut::flatten::{FlattenParams, flatten};
use flatcut::mesh::Mesh;
use flatcut::surgery::make_disk;
use flatcut::topology::Topology;

use crate::support::{periodic_grid, quad_grid, target};

/// A closed UV sphere: latitude rings plus two pole vertices.
fn sphere(nu: usize, nv: usize) -> Mesh {
    let mut m = periodic_grid(nu, nv - 2, true, false, |u, v| {
        let theta = std::f64::consts::PI * (1.0 + v * (nv as f64 - 2.0)) / nv as f64;
        let phi = TAU * u;
        [
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        ]
    });
    let (south, north) = (m.positions.len() as u32, m.positions.len() as u32 + 1);
    m.positions.push([0.0, 0.0, 1.0]);
    m.positions.push([0.0, 0.0, -1.0]);
    let last = (nv - 2) * nu;
    for i in 0..nu {
        let (a, b) = (i as u32, ((i + 1) % nu) as u32);
        m.triangles.push([b, a, south]);
        let (c, d) = ((last + i) as u32, (last + (i + 1) % nu) as u32);
        m.triangles.push([c, d, north]);
    }
    m
}

fn is_disk(m: &Mesh) -> bool {
    let t = Topology::build(m);
    t.components.len() == 1 && t.boundary_loops.len() == 1 && t.components[0].genus == 0
}

#[test]
fn a_disk_needs_no_seam() {
    let m = periodic_grid(8, 8, false, false, |u, v| [u, v, 0.0]);
    let d = make_disk(&m).unwrap();
    assert!(d.seams.is_empty());
    assert_eq!(d.mesh, m);
}

#[test]
fn annulus_gets_one_radial_seam_and_flattens_exactly() {
    // flat ring r ∈ [1, 2]: two loops; the shortest join is one radial edge path
    let m = periodic_grid(48, 6, true, false, |u, v| {
        let (r, a) = (1.0 + v, TAU * u);
        [r * a.cos(), r * a.sin(), 0.0]
    });
    assert_eq!(Topology::build(&m).boundary_loops.len(), 2);
    let d = make_disk(&m).unwrap();
    assert_eq!(d.seams.len(), 1);
    assert!((d.seams[0].length - 1.0).abs() < 1e-9, "{:?}", d.seams[0]);
    assert!(!d.seams[0].closed);
    assert!(is_disk(&d.mesh));
    // the seam's 7 vertices are duplicated
    assert_eq!(d.mesh.vertex_count(), m.vertex_count() + 7);
    for (v, &o) in d.origin.iter().enumerate() {
        assert_eq!(d.mesh.positions[v], m.positions[o as usize]);
    }
    let p = flatten(&d.mesh, &FlattenParams::default(), target()).unwrap();
    assert!(p.distortion.edge_max < 1e-8, "{:?}", p.distortion);
    assert_eq!((p.distortion.flipped, p.distortion.overlaps), (0, 0));
}

#[test]
fn closed_sphere_is_opened_by_one_path() {
    let m = sphere(24, 12);
    assert!(Topology::build(&m).boundary_loops.is_empty());
    let d = make_disk(&m).unwrap();
    assert_eq!(d.seams.len(), 1);
    // pole to pole along a meridian: length close to π
    assert!(
        (d.seams[0].length - std::f64::consts::PI).abs() < 0.05,
        "{:?}",
        d.seams[0].length
    );
    assert!(is_disk(&d.mesh));
    let p = flatten(&d.mesh, &FlattenParams::default(), target()).unwrap();
    assert_eq!(p.distortion.flipped, 0, "{:?}", p.distortion);
}

#[test]
fn torus_gets_a_cut_graph_and_flattens() {
    // a flat torus embedded in 3D is curved; genus 1 needs two loops cut
    let (big, small) = (3.0, 1.0);
    let m = periodic_grid(36, 16, true, true, |u, v| {
        let (a, b) = (TAU * u, TAU * v);
        let r = big + small * b.cos();
        [r * a.cos(), r * a.sin(), small * b.sin()]
    });
    assert_eq!(Topology::build(&m).genus(), 1);
    let d = make_disk(&m).unwrap();
    assert!(!d.seams.is_empty());
    assert!(
        is_disk(&d.mesh),
        "{:?}",
        Topology::build(&d.mesh).components
    );
    let p = flatten(&d.mesh, &FlattenParams::default(), target()).unwrap();
    assert_eq!(p.distortion.flipped, 0, "{:?}", p.distortion);
}

#[test]
fn flatten_refuses_a_non_disk_and_two_components() {
    let ring = periodic_grid(12, 3, true, false, |u, v| {
        let (r, a) = (1.0 + v, TAU * u);
        [r * a.cos(), r * a.sin(), 0.0]
    });
    let e = flatten(&ring, &FlattenParams::default(), target())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("not a disk") && e.contains("2 boundary loops"),
        "{e}"
    );
    let mut two = periodic_grid(2, 2, false, false, |u, v| [u, v, 0.0]);
    let n = two.positions.len() as u32;
    two.positions
        .extend([[5.0, 0.0, 0.0], [6.0, 0.0, 0.0], [5.0, 1.0, 0.0]]);
    two.triangles.push([n, n + 1, n + 2]);
    assert!(
        make_disk(&two)
            .unwrap_err()
            .to_string()
            .contains("2 connected components")
    );
}

#[test]
fn a_perforated_plate_flattens_exactly_without_overlaps() {
    // a 60 mm plate of 1 mm cells with a square hole in every other cell of
    // every other row (841 holes): the disk seams wind between the holes,
    // and their sides, laid out apart, must touch, not overlap (at 1e-9 of
    // the mean edge this exact pattern counted 1000s of overlaps)
    let n = 60;
    let grid = quad_grid(n, n, false, false, |i, j| [i as f64, j as f64, 0.0]);
    let hole = |c: usize| {
        let (i, j) = (c % n, c / n);
        i % 2 == 1 && j % 2 == 1 && i < n - 1 && j < n - 1
    };
    let triangles: Vec<[u32; 3]> = (grid.triangles.chunks(2).enumerate())
        .filter(|(c, _)| !hole(*c))
        .flat_map(|(_, t)| t.iter().copied())
        .collect();
    let plate = Mesh::new(grid.positions, triangles);
    assert_eq!(Topology::build(&plate).boundary_loops.len(), 1 + 29 * 29);
    let d = make_disk(&plate).unwrap();
    assert!(is_disk(&d.mesh));
    // each hole is joined by the shortest path there is, one 1 mm edge to
    // the outline or to a hole already joined
    let length: f64 = d.seams.iter().map(|s| s.length).sum();
    assert_eq!(d.seams.len(), 29 * 29);
    assert!((length - 841.0).abs() < 1e-9, "{length}");
    let p = flatten(&d.mesh, &FlattenParams::default(), target()).unwrap();
    assert!(p.distortion.edge_max < 1e-6, "{:?}", p.distortion);
    assert_eq!((p.distortion.flipped, p.distortion.overlaps), (0, 0));
}
