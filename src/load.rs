//! The load stage: read a file into a mesh the geometry stages can trust.
//!
//! Reading welds and cleans (see [`crate::mesh`]); loading then orients each
//! component consistently (NOTES.md decision 1), measures the input's
//! topology as it is, and splits non-manifold vertices so that every later
//! stage sees a manifold mesh. [`Whole`] describes the input before the
//! split, with the counts of what was repaired.
use std::path::Path;
use std::time::Instant;

use crate::error::Result;
use crate::geometry::{Geometry, bounding_box};
use crate::mesh::{self, Mesh, ReadOptions, ReadReport};
use crate::topology::{self, Component, OrientReport, Topology};

/// A loaded, oriented, manifold mesh with its adjacency and geometry.
#[derive(Clone, Debug)]
pub struct Loaded {
    pub mesh: Mesh,
    pub topo: Topology,
    pub geo: Geometry,
    pub whole: Whole,
    pub components: Vec<Component>,
    /// Wall time of reading and of building topology and geometry.
    pub read_ms: f64,
    pub topology_ms: f64,
}

/// The input mesh as a whole: the `whole` object of `report.json` and of
/// `flatcut inspect --json`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Whole {
    pub vertices: usize,
    pub edges: usize,
    pub triangles: usize,
    /// Connected pieces of the boundary ([`Topology::boundary_curves`]).
    pub boundary_loops: usize,
    /// Boundary cycles once non-manifold vertices are split; equal to
    /// `boundary_loops` on a manifold mesh.
    pub boundary_cycles: usize,
    pub boundary_edges: usize,
    pub components: usize,
    /// Sum over components of V − E + F.
    pub euler: i64,
    /// Sum over components of their genus.
    pub genus: i64,
    /// Surface area of the input, debris included (input units²).
    pub area: f64,
    /// What was left out as debris; `area` less its area is the segments'.
    pub debris: Debris,
    pub bbox_min: [f64; 3],
    pub bbox_max: [f64; 3],
    pub non_manifold_edges: usize,
    pub non_manifold_vertices: usize,
    /// Vertex copies added to make non-manifold vertices manifold.
    pub split_vertices: usize,
    pub flipped_faces: usize,
    pub non_orientable_components: usize,
    #[serde(flatten)]
    pub read: ReadReport,
}

/// Components left out as scan debris ([`ReadOptions::min_component_share`]).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Debris {
    pub components: usize,
    pub triangles: usize,
    /// Their area, input units² (the report converts it to mm²).
    pub area: f64,
}

impl Whole {
    /// The same with lengths in mm (`k` mm per input unit): area, bounding
    /// box and debris area; counts unchanged.
    pub fn in_mm(&self, k: f64) -> Self {
        Self {
            area: self.area * k * k,
            debris: Debris {
                area: self.debris.area * k * k,
                ..self.debris.clone()
            },
            bbox_min: self.bbox_min.map(|c| c * k),
            bbox_max: self.bbox_max.map(|c| c * k),
            ..self.clone()
        }
    }
}

/// Reads `path` and prepares it; see the module documentation.
pub fn load(path: &Path, opts: &ReadOptions) -> Result<Loaded> {
    let (mesh, read) = mesh::read(path, opts)?;
    Ok(prepare(mesh, read, opts.min_component_share))
}

/// Orients, measures and repairs an already read mesh, then leaves out
/// the components under `min_component_share` of the area (debris).
pub fn prepare(mut mesh: Mesh, read: ReadReport, min_component_share: f64) -> Loaded {
    let start = Instant::now();
    let (
        OrientReport {
            flipped_faces,
            non_orientable_components,
        },
        order,
    ) = topology::orient(&mut mesh);
    let mut topo = Topology::build_ordered(&mesh, &order);
    drop(order); // 4 bytes a half-edge, freed before the rest allocates
    let input = describe(&mesh, &topo);
    let components = topo.components.clone();
    let mut split_vertices = 0;
    if !topo.non_manifold_vertices.is_empty() || !topo.non_manifold_edges.is_empty() {
        let (split, added) = crate::surgery::split_non_manifold(&mesh, &topo);
        split_vertices = added;
        mesh = split;
        topo = Topology::build(&mesh);
    }
    let debris = drop_debris(&mut mesh, &mut topo, min_component_share);
    let geo = Geometry::compute(&mesh, &topo);
    let (bbox_min, bbox_max) = bounding_box(&mesh).unwrap_or_default();
    let read_ms = read.read_ms;
    let whole = Whole {
        area: geo.area() + debris.area,
        debris,
        bbox_min,
        bbox_max,
        split_vertices,
        flipped_faces,
        non_orientable_components,
        read,
        ..input
    };
    Loaded {
        mesh,
        topo,
        geo,
        whole,
        components,
        read_ms,
        topology_ms: start.elapsed().as_secs_f64() * 1e3,
    }
}

/// Counts of a mesh as its topology sees it; geometry fields left zero.
fn describe(mesh: &Mesh, topo: &Topology) -> Whole {
    Whole {
        vertices: mesh.vertex_count(),
        edges: topo.edges.len(),
        triangles: mesh.triangle_count(),
        boundary_loops: topo.boundary_curves(&mesh.triangles),
        boundary_cycles: topo.boundary_loops.len(),
        boundary_edges: topo.boundary_edge_count(),
        components: topo.components.len(),
        euler: topo.euler(),
        genus: topo.genus(),
        area: 0.0,
        debris: Debris::default(),
        bbox_min: [0.0; 3],
        bbox_max: [0.0; 3],
        non_manifold_edges: topo.non_manifold_edges.len(),
        non_manifold_vertices: topo.non_manifold_vertices.len(),
        split_vertices: 0,
        flipped_faces: 0,
        non_orientable_components: 0,
        read: ReadReport::default(),
    }
}

/// Removes from `mesh` the components whose area is under `share` of the
/// whole (after the non-manifold split, so a fin or shard hanging off a
/// non-manifold edge is a component of its own), rebuilding `topo`.
/// A mesh whose every component is that small keeps its largest: the
/// input is then one small part, not debris of a larger one.
fn drop_debris(mesh: &mut Mesh, topo: &mut Topology, share: f64) -> Debris {
    let n = topo.components.len();
    if n < 2 || share <= 0.0 {
        return Debris::default();
    }
    let mut area = vec![0.0f64; n];
    for (f, &c) in topo.face_component.iter().enumerate() {
        area[c as usize] += mesh.triangle_area(f);
    }
    let total: f64 = area.iter().sum();
    let largest = (0..n)
        .max_by(|&a, &b| area[a].total_cmp(&area[b]))
        .unwrap_or(0);
    let debris: Vec<bool> = (0..n)
        .map(|c| c != largest && area[c] < share * total)
        .collect();
    if !debris.contains(&true) {
        return Debris::default();
    }
    let mut out = Debris::default();
    for c in (0..n).filter(|&c| debris[c]) {
        out.components += 1;
        out.triangles += topo.components[c].triangles;
        out.area += area[c];
    }
    mesh.retain_triangles(|f| !debris[topo.face_component[f] as usize]);
    *topo = Topology::build(mesh);
    out
}
