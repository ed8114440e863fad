//! Adjacency of a triangle mesh as flat arrays (section 3 of the paper).
//!
//! Half-edges are implicit: half-edge `h = 3f + k` runs from corner `k` of
//! face `f` to corner `k + 1`. [`Topology`] stores for every half-edge its
//! twin (the opposite half-edge of the neighbouring face) and its undirected
//! edge, plus the one-rings N^i and F^i of every vertex, the ordered boundary
//! loops, connected components with Euler characteristic and genus, and the
//! non-manifold edges and vertices.
//!
//! Non-manifold handling (a documented choice): an edge shared by more than
//! two faces gets no twins, so it acts as a boundary edge of each of its faces
//! and is listed in [`Topology::non_manifold_edges`]. A vertex whose faces
//! form several fans is listed in [`Topology::non_manifold_vertices`];
//! [`crate::surgery::split_non_manifold`] gives it one copy per fan, which turns any mesh into
//! a manifold one that the rest of the pipeline can cut and flatten.
mod orient;
pub mod sets;

pub use orient::{OrientReport, orient};
pub use sets::{find, union};

use rayon::prelude::*;

use crate::mesh::Mesh;

/// Marks a missing element: the twin of a boundary half-edge, the second face
/// of a boundary edge.
pub const NONE: u32 = u32::MAX;

/// The next half-edge in the same face.
#[inline]
pub fn next(h: u32) -> u32 {
    if h % 3 == 2 { h - 2 } else { h + 1 }
}

/// The previous half-edge in the same face.
#[inline]
pub fn prev(h: u32) -> u32 {
    if h.is_multiple_of(3) { h + 2 } else { h - 1 }
}

/// The face a half-edge belongs to.
#[inline]
pub fn face_of(h: u32) -> u32 {
    h / 3
}

/// Compressed rows: row `i` is `items[offsets[i]..offsets[i + 1]]`.
#[derive(Clone, Debug, Default)]
pub struct Csr {
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl Csr {
    /// Builds rows from `(row, item)` pairs by counting sort; items keep the
    /// order in which `pairs` yields them.
    fn from_pairs(rows: usize, len: usize, pairs: impl Fn(&mut dyn FnMut(u32, u32))) -> Self {
        let mut offsets = vec![0u32; rows + 1];
        pairs(&mut |r, _| offsets[r as usize + 1] += 1);
        for i in 0..rows {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut items = vec![0u32; len];
        pairs(&mut |r, x| {
            let slot = &mut fill[r as usize];
            items[*slot as usize] = x;
            *slot += 1;
        });
        Self { offsets, items }
    }

    /// Row `i`.
    #[inline]
    pub fn row(&self, i: usize) -> &[u32] {
        &self.items[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.offsets.len() - 1
    }
}

/// One connected component (faces connected across manifold edges).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Component {
    pub vertices: usize,
    pub edges: usize,
    pub triangles: usize,
    pub boundary_loops: usize,
    /// χ = V − E + F.
    pub euler: i64,
    /// g = (2 − χ − b) / 2, for an orientable manifold component.
    pub genus: i64,
}

/// Adjacency of a mesh; see the module documentation.
#[derive(Clone, Debug)]
pub struct Topology {
    /// Per half-edge, the opposite half-edge, or [`NONE`] on a boundary or
    /// non-manifold edge.
    pub twin: Vec<u32>,
    /// Per half-edge, its undirected edge.
    pub half_edge_edge: Vec<u32>,
    /// Undirected edges as `(low, high)` vertex pairs, sorted.
    pub edges: Vec<[u32; 2]>,
    /// Per edge, one half-edge of it (the one of its first face).
    pub edge_half_edge: Vec<u32>,
    /// Per edge, its two faces; the second is [`NONE`] on a boundary edge.
    /// A non-manifold edge lists its first two faces.
    pub edge_faces: Vec<[u32; 2]>,
    /// F^i: the faces around each vertex.
    pub vertex_faces: Csr,
    /// N^i: the vertices sharing an edge with each vertex.
    pub vertex_neighbors: Csr,
    /// Boundary loops, each the vertices in the order of their boundary
    /// half-edges (the interior on the left, seen from the normal side).
    pub boundary_loops: Vec<Vec<u32>>,
    /// Per vertex, whether it lies on a boundary (or non-manifold) edge.
    pub boundary_vertex: Vec<bool>,
    /// Per face, its component.
    pub face_component: Vec<u32>,
    pub components: Vec<Component>,
    /// Edges shared by more than two faces.
    pub non_manifold_edges: Vec<u32>,
    /// Vertices whose faces form more than one fan.
    pub non_manifold_vertices: Vec<u32>,
}

/// The undirected edge of half-edge `h` as `low << 32 | high`.
#[inline]
pub(crate) fn edge_key(tris: &[[u32; 3]], h: u32) -> u64 {
    let (a, b) = (tail(tris, h), head(tris, h));
    (u64::from(a.min(b)) << 32) | u64::from(a.max(b))
}

/// All half-edges of a mesh ordered by [`edge_key`], so the half-edges of
/// one edge are adjacent: what [`orient`] and [`Topology::build`] both
/// need. [`orient`] makes it and hands it on for the mesh it leaves, so a
/// load sorts once (`load::prepare` of the 871k dragon sorted twice: 652
/// ms, against 588 ms now).
#[derive(Debug, PartialEq, Eq)]
pub struct HalfEdgeOrder(Vec<u32>);

impl HalfEdgeOrder {
    /// A counting sort on the low vertex, then each vertex's few
    /// half-edges sorted on the full key (`sort_unstable`, buckets in
    /// parallel): near-linear time, no keys stored. Ties (the half-edges
    /// of one edge) by half-edge, so the order is the mesh's alone.
    pub fn of(tris: &[[u32; 3]], nv: usize) -> Self {
        let low = |h: u32| (edge_key(tris, h) >> 32) as usize;
        let nh = 3 * tris.len() as u32;
        let mut start = vec![0u32; nv + 1];
        for h in 0..nh {
            start[low(h) + 1] += 1;
        }
        for v in 0..nv {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut sorted = vec![0u32; nh as usize];
        for h in 0..nh {
            let slot = &mut fill[low(h)];
            sorted[*slot as usize] = h;
            *slot += 1;
        }
        sorted
            .par_chunk_by_mut(|&a, &b| low(a) == low(b))
            .for_each(|bucket| bucket.sort_unstable_by_key(|&h| (edge_key(tris, h), h)));
        Self(sorted)
    }

    /// The runs of half-edges on one edge, in order.
    pub(crate) fn runs<'a>(&'a self, tris: &'a [[u32; 3]]) -> impl Iterator<Item = &'a [u32]> + 'a {
        self.0
            .chunk_by(move |&a, &b| edge_key(tris, a) == edge_key(tris, b))
    }

    /// The order after the faces `flipped` had their corners 1 and 2
    /// swapped ([`orient`]): each such face's half-edges renamed (0 and 2
    /// trade edges, 1 keeps its own), then each edge's run put back in
    /// half-edge order. The edge keys do not change, so neither does the
    /// order of the runs.
    pub(crate) fn flipped(mut self, tris: &[[u32; 3]], flipped: &[bool]) -> Self {
        for h in &mut self.0 {
            let f = face_of(*h);
            if flipped[f as usize] {
                *h = 3 * f + 2 - *h % 3;
            }
        }
        for run in self
            .0
            .chunk_by_mut(|&a, &b| edge_key(tris, a) == edge_key(tris, b))
        {
            run.sort_unstable();
        }
        self
    }
}

impl Topology {
    /// Builds the adjacency of `mesh`. Faces must be consistently oriented
    /// (see [`orient`]) for twins to pair up: two half-edges of one edge
    /// pointing the same way are not twins.
    pub fn build(mesh: &Mesh) -> Self {
        Self::build_ordered(
            mesh,
            &HalfEdgeOrder::of(&mesh.triangles, mesh.positions.len()),
        )
    }

    /// [`Self::build`] on the half-edge order of `mesh` as it is (from
    /// [`orient`], or [`HalfEdgeOrder::of`]).
    pub fn build_ordered(mesh: &Mesh, order: &HalfEdgeOrder) -> Self {
        let tris = &mesh.triangles;
        let nv = mesh.positions.len();
        let nh = 3 * tris.len();
        // The edges (a pass over the order) beside F^i (a pass over the
        // faces), then N^i beside the boundary, fans and components (each
        // a pass over the twins): independent passes, run side by side.
        let (edged, vertex_faces) = rayon::join(
            || Edged::of(tris, order),
            || {
                Csr::from_pairs(nv, nh, |emit| {
                    for (f, t) in tris.iter().enumerate() {
                        for &v in t {
                            emit(v, f as u32);
                        }
                    }
                })
            },
        );
        let (
            (vertex_neighbors, boundary_vertex),
            ((boundary_loops, face_component, components), non_manifold_vertices),
        ) = rayon::join(
            || {
                let neighbors = Csr::from_pairs(nv, 2 * edged.edges.len(), |emit| {
                    for &[a, b] in &edged.edges {
                        emit(a, b);
                        emit(b, a);
                    }
                });
                let mut boundary_vertex = vec![false; nv];
                for (h, &t) in edged.twin.iter().enumerate() {
                    if t == NONE {
                        boundary_vertex[tail(tris, h as u32) as usize] = true;
                        boundary_vertex[head(tris, h as u32) as usize] = true;
                    }
                }
                (neighbors, boundary_vertex)
            },
            || {
                rayon::join(
                    || {
                        let (loops, loop_starts) = boundary_loops(tris, &edged.twin);
                        let (face_component, components) =
                            components(tris, &edged.twin, &edged.half_edge_edge, &loop_starts, nv);
                        (loops, face_component, components)
                    },
                    || non_manifold_vertices(tris, &edged.twin, nv),
                )
            },
        );

        Self {
            twin: edged.twin,
            half_edge_edge: edged.half_edge_edge,
            edges: edged.edges,
            edge_half_edge: edged.edge_half_edge,
            edge_faces: edged.edge_faces,
            vertex_faces,
            vertex_neighbors,
            boundary_loops,
            boundary_vertex,
            face_component,
            components,
            non_manifold_edges: edged.non_manifold_edges,
            non_manifold_vertices,
        }
    }

    /// Number of boundary edges (edges with one face).
    pub fn boundary_edge_count(&self) -> usize {
        self.edge_faces.iter().filter(|f| f[1] == NONE).count()
    }

    /// Whether edge `e` has two faces joined across it.
    #[inline]
    pub fn is_interior_edge(&self, e: usize) -> bool {
        self.twin[self.edge_half_edge[e] as usize] != NONE
    }

    /// The face across half-edge `h`, if any.
    #[inline]
    pub fn opposite_face(&self, h: u32) -> Option<u32> {
        let t = self.twin[h as usize];
        (t != NONE).then(|| face_of(t))
    }

    /// Connected pieces of the boundary: boundary edges joined where they
    /// share a vertex. On a manifold mesh each piece is one loop; loops that
    /// touch at a non-manifold vertex count as one piece here, but as
    /// separate [`Topology::boundary_loops`].
    pub fn boundary_curves(&self, tris: &[[u32; 3]]) -> usize {
        let mut parent: Vec<u32> = (0..self.boundary_vertex.len() as u32).collect();
        let mut pieces = self.boundary_vertex.iter().filter(|&&b| b).count();
        for (h, &t) in self.twin.iter().enumerate() {
            if t == NONE {
                let a = find(&mut parent, tail(tris, h as u32));
                let b = find(&mut parent, head(tris, h as u32));
                if a != b {
                    union(&mut parent, a, b);
                    pieces -= 1;
                }
            }
        }
        pieces
    }

    /// Sum of per-component Euler characteristics, V − E + F of the whole.
    pub fn euler(&self) -> i64 {
        self.components.iter().map(|c| c.euler).sum()
    }

    /// Sum of per-component genera.
    pub fn genus(&self) -> i64 {
        self.components.iter().map(|c| c.genus).sum()
    }
}

/// Start vertex of half-edge `h`.
#[inline]
pub fn tail(tris: &[[u32; 3]], h: u32) -> u32 {
    tris[(h / 3) as usize][(h % 3) as usize]
}

/// End vertex of half-edge `h`.
#[inline]
pub fn head(tris: &[[u32; 3]], h: u32) -> u32 {
    tail(tris, next(h))
}

/// What one pass over the half-edge order gives: the edges, their faces
/// and half-edges, and the twins ([`Topology::build_ordered`]).
struct Edged {
    twin: Vec<u32>,
    half_edge_edge: Vec<u32>,
    edges: Vec<[u32; 2]>,
    edge_half_edge: Vec<u32>,
    edge_faces: Vec<[u32; 2]>,
    non_manifold_edges: Vec<u32>,
}

impl Edged {
    fn of(tris: &[[u32; 3]], order: &HalfEdgeOrder) -> Self {
        let nh = 3 * tris.len();
        let mut twin = vec![NONE; nh];
        let mut half_edge_edge = vec![0u32; nh];
        let mut edges = Vec::with_capacity(nh / 2 + 1);
        let mut edge_half_edge = Vec::with_capacity(nh / 2 + 1);
        let mut edge_faces = Vec::with_capacity(nh / 2 + 1);
        let mut non_manifold_edges = Vec::new();
        for run in order.runs(tris) {
            let e = edges.len() as u32;
            let key = edge_key(tris, run[0]);
            edges.push([(key >> 32) as u32, key as u32]);
            edge_half_edge.push(run[0]);
            for &h in run {
                half_edge_edge[h as usize] = e;
            }
            let f0 = face_of(run[0]);
            match run {
                [_] => edge_faces.push([f0, NONE]),
                [h0, h1] => {
                    edge_faces.push([f0, face_of(*h1)]);
                    if head(tris, *h0) == tail(tris, *h1) {
                        twin[*h0 as usize] = *h1;
                        twin[*h1 as usize] = *h0;
                    }
                }
                _ => {
                    edge_faces.push([f0, face_of(run[1])]);
                    non_manifold_edges.push(e);
                }
            }
        }
        Self {
            twin,
            half_edge_edge,
            edges,
            edge_half_edge,
            edge_faces,
            non_manifold_edges,
        }
    }
}

/// Boundary half-edges chained into loops: after a boundary half-edge into
/// vertex v, the next one is found by rotating around v within its fan, so a
/// non-manifold vertex's fans each close their own loop.
fn boundary_loops(tris: &[[u32; 3]], twin: &[u32]) -> (Vec<Vec<u32>>, Vec<u32>) {
    let mut used = vec![false; twin.len()];
    let mut loops = Vec::new();
    let mut starts = Vec::new();
    for start in 0..twin.len() {
        if twin[start] != NONE || used[start] {
            continue;
        }
        let mut lp = Vec::new();
        let mut h = start as u32;
        loop {
            used[h as usize] = true;
            lp.push(tail(tris, h));
            // Rotate around head(h) to the outgoing boundary half-edge.
            let mut o = next(h);
            let mut guard = 0usize;
            while twin[o as usize] != NONE && guard < twin.len() {
                o = next(twin[o as usize]);
                guard += 1;
            }
            h = o;
            if used[h as usize] {
                break;
            }
        }
        loops.push(lp);
        starts.push(start as u32);
    }
    (loops, starts)
}

/// Vertices whose incident corners form more than one fan (connected by
/// twins around the vertex).
fn non_manifold_vertices(tris: &[[u32; 3]], twin: &[u32], nv: usize) -> Vec<u32> {
    let fans = fan_ids(twin);
    let mut count = vec![0u32; nv];
    for (h, &fan) in fans.iter().enumerate() {
        if fan == h as u32 {
            count[tail(tris, h as u32) as usize] += 1;
        }
    }
    (0..nv as u32).filter(|&v| count[v as usize] > 1).collect()
}

/// For every half-edge `h` (standing for the corner at its tail), the smallest
/// half-edge of the fan around `tail(h)` it belongs to. Walks each fan once.
pub fn fan_ids(twin: &[u32]) -> Vec<u32> {
    let mut fan = vec![NONE; twin.len()];
    let mut members = Vec::new();
    for start in 0..twin.len() as u32 {
        if fan[start as usize] != NONE {
            continue;
        }
        // Collect the fan in both rotation directions.
        members.clear();
        members.push(start);
        let mut h = start;
        loop {
            // Clockwise: twin of the previous half-edge leaves the same vertex.
            let t = twin[prev(h) as usize];
            if t == NONE || t == start {
                break;
            }
            h = t;
            members.push(h);
        }
        if twin[prev(h) as usize] != start {
            let mut h = start;
            loop {
                let t = twin[h as usize];
                if t == NONE {
                    break;
                }
                h = next(t);
                if h == start {
                    break;
                }
                members.push(h);
            }
        }
        let id = members.iter().copied().min().unwrap_or(start);
        for &m in &members {
            fan[m as usize] = id;
        }
    }
    fan
}

/// Faces connected across twinned edges, and per component its counts.
fn components(
    tris: &[[u32; 3]],
    twin: &[u32],
    half_edge_edge: &[u32],
    loop_starts: &[u32],
    nv: usize,
) -> (Vec<u32>, Vec<Component>) {
    let nf = tris.len();
    let mut comp = vec![NONE; nf];
    let mut stack = Vec::new();
    let mut n = 0u32;
    for seed in 0..nf {
        if comp[seed] != NONE {
            continue;
        }
        comp[seed] = n;
        stack.push(seed as u32);
        while let Some(f) = stack.pop() {
            for k in 0..3 {
                let t = twin[(3 * f + k) as usize];
                if t != NONE {
                    let g = face_of(t);
                    if comp[g as usize] == NONE {
                        comp[g as usize] = n;
                        stack.push(g);
                    }
                }
            }
        }
        n += 1;
    }

    let mut out = vec![
        Component {
            vertices: 0,
            edges: 0,
            triangles: 0,
            boundary_loops: 0,
            euler: 0,
            genus: 0,
        };
        n as usize
    ];
    // A vertex or edge shared by two components (through a non-manifold
    // vertex or edge) counts in each.
    let mut vertex_seen = vec![NONE; nv];
    let mut edge_seen = vec![NONE; half_edge_edge.len()];
    for (f, t) in tris.iter().enumerate() {
        let c = comp[f];
        let oc = &mut out[c as usize];
        oc.triangles += 1;
        for k in 0..3 {
            let v = t[k] as usize;
            if vertex_seen[v] != c {
                vertex_seen[v] = c;
                oc.vertices += 1;
            }
            let e = half_edge_edge[3 * f + k] as usize;
            if edge_seen[e] != c {
                edge_seen[e] = c;
                oc.edges += 1;
            }
        }
    }
    for &h in loop_starts {
        out[comp[face_of(h) as usize] as usize].boundary_loops += 1;
    }
    for c in &mut out {
        c.euler = c.vertices as i64 - c.edges as i64 + c.triangles as i64;
        c.genus = (2 - c.euler - c.boundary_loops as i64) / 2;
    }
    (comp, out)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// An `n × m` grid of unit squares in the plane z = 0, two triangles each,
    /// counter-clockwise seen from +z.
    pub fn grid(n: usize, m: usize) -> Mesh {
        let mut p = Vec::new();
        for j in 0..=m {
            for i in 0..=n {
                p.push([i as f64, j as f64, 0.0]);
            }
        }
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        let mut t = Vec::new();
        for j in 0..m {
            for i in 0..n {
                t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        Mesh::new(p, t)
    }

    /// A regular octahedron, outward.
    pub fn octahedron() -> Mesh {
        let p = vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        let t = vec![
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ];
        Mesh::new(p, t)
    }

    /// A torus of `n × m` quads (genus 1, closed).
    pub fn torus(n: usize, m: usize) -> Mesh {
        let mut p = Vec::new();
        for j in 0..m {
            for i in 0..n {
                let u = i as f64 / n as f64 * std::f64::consts::TAU;
                let v = j as f64 / m as f64 * std::f64::consts::TAU;
                let r = 3.0 + v.cos();
                p.push([r * u.cos(), r * u.sin(), v.sin()]);
            }
        }
        let id = |i: usize, j: usize| ((j % m) * n + (i % n)) as u32;
        let mut t = Vec::new();
        for j in 0..m {
            for i in 0..n {
                t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        Mesh::new(p, t)
    }

    #[test]
    fn grid_counts_and_boundary() {
        let m = grid(3, 2);
        let t = Topology::build(&m);
        assert_eq!(t.edges.len(), 3 * 3 + 4 * 2 + 6); // horizontal + vertical + diagonals
        assert_eq!(t.boundary_loops.len(), 1);
        assert_eq!(t.boundary_loops[0].len(), 10);
        assert_eq!(t.boundary_edge_count(), 10);
        assert_eq!(t.boundary_curves(&m.triangles), 1);
        assert_eq!(t.components.len(), 1);
        assert_eq!(t.euler(), 1);
        assert_eq!(t.genus(), 0);
        assert!(t.non_manifold_edges.is_empty() && t.non_manifold_vertices.is_empty());
        // Interior vertex (1,1) has six neighbours and six faces.
        assert_eq!(t.vertex_neighbors.row(5).len(), 6);
        assert_eq!(t.vertex_faces.row(5).len(), 6);
        assert!(!t.boundary_vertex[5] && t.boundary_vertex[0]);
    }

    #[test]
    fn boundary_loop_runs_with_interior_on_the_left() {
        let t = Topology::build(&grid(2, 2));
        let lp = &t.boundary_loops[0];
        // Counter-clockwise around the square seen from +z: after (0,0) comes (1,0).
        let i = lp.iter().position(|&v| v == 0).unwrap();
        assert_eq!(lp[(i + 1) % lp.len()], 1);
    }

    #[test]
    fn closed_surfaces_have_the_right_genus() {
        let t = Topology::build(&octahedron());
        assert_eq!((t.euler(), t.genus(), t.boundary_loops.len()), (2, 0, 0));
        let t = Topology::build(&torus(8, 6));
        assert_eq!((t.euler(), t.genus(), t.boundary_loops.len()), (0, 1, 0));
        assert!(t.boundary_vertex.iter().all(|&b| !b));
    }

    #[test]
    fn annulus_has_two_loops_and_genus_zero() {
        // A ring of quads between radius 1 and 2.
        let n = 12;
        let mut p = Vec::new();
        for i in 0..n {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            p.push([a.cos(), a.sin(), 0.0]);
            p.push([2.0 * a.cos(), 2.0 * a.sin(), 0.0]);
        }
        let mut tris = Vec::new();
        for i in 0..n {
            let (a, b) = (2 * i as u32, 2 * ((i + 1) % n) as u32);
            tris.push([a, a + 1, b + 1]);
            tris.push([a, b + 1, b]);
        }
        let t = Topology::build(&Mesh::new(p, tris));
        assert_eq!(t.boundary_loops.len(), 2);
        assert_eq!(t.components[0].boundary_loops, 2);
        assert_eq!((t.euler(), t.genus()), (0, 0));
    }

    /// Two unit squares sharing corner 2: a bowtie, vertex 2 non-manifold.
    pub(crate) fn bowtie() -> Mesh {
        let p = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [2.0, 1.0, 0.0],
            [2.0, 2.0, 0.0],
            [1.0, 2.0, 0.0],
        ];
        Mesh::new(p, tris_of_bowtie())
    }

    #[test]
    fn two_squares_sharing_a_corner_make_a_non_manifold_vertex() {
        let t = Topology::build(&bowtie());
        assert_eq!(t.non_manifold_vertices, vec![2]);
        assert_eq!(t.components.len(), 2);
        assert_eq!(t.boundary_loops.len(), 2);
        assert!(t.boundary_loops.iter().all(|l| l.len() == 4));
        assert_eq!(t.boundary_curves(&tris_of_bowtie()), 1);
    }

    fn tris_of_bowtie() -> Vec<[u32; 3]> {
        vec![[0, 1, 2], [0, 2, 3], [2, 4, 5], [2, 5, 6]]
    }

    #[test]
    fn three_faces_on_one_edge_make_a_non_manifold_edge() {
        let p = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 1.0, 0.0],
            [0.5, -1.0, 0.0],
            [0.5, 0.0, 1.0],
        ];
        let tris = vec![[0, 1, 2], [1, 0, 3], [1, 0, 4]];
        let t = Topology::build(&Mesh::new(p, tris));
        assert_eq!(t.non_manifold_edges.len(), 1);
        assert_eq!(t.edges[t.non_manifold_edges[0] as usize], [0, 1]);
        assert!(t.twin.iter().all(|&x| x == NONE));
    }
}
