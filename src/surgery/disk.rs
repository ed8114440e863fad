//! Disk check: a segment is flattened only once it is a topological disk
//! (one component, one boundary loop, genus 0). One that is not gets extra
//! seam cuts, reported like the cutting stage's cuts:
//! - several boundary loops, genus 0: shortest edge paths (Dijkstra) join
//!   each remaining loop to the loops (and seams) already joined;
//! - closed, genus 0: one shortest path between two far-apart vertices
//!   opens it;
//! - genus > 0: a tree-cotree cut graph (Eppstein 2003): a maximum spanning
//!   tree of the dual graph (weighted by primal edge length, so the cut
//!   prefers short edges), every primal edge it does not cross is a cut
//!   candidate, and candidates dangling off a vertex are pruned until only
//!   the loops around the handles and the paths joining the boundaries
//!   remain.
//!
//! The cut is made by un-twinning the seam edges and giving each resulting
//! fan its own vertex copy ([`split_non_manifold`]).
use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::SurgeryError;
use super::split_non_manifold;
use crate::geometry::dist3;
use crate::mesh::Mesh;
use crate::topology::{NONE, Topology, face_of};

/// An extra cut made to open a segment into a disk: a path of vertices of
/// the segment as given (closed when it returns to its start).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Seam {
    pub vertices: Vec<u32>,
    /// Length in input units.
    pub length: f64,
    pub closed: bool,
    /// A dart ([`dart`]), not a seam that makes the segment a disk.
    pub dart: bool,
}

/// The segment opened into a disk.
#[derive(Clone, Debug)]
pub struct Disk {
    pub mesh: Mesh,
    /// The seams cut (empty when the segment was a disk already).
    pub seams: Vec<Seam>,
    /// Per vertex of `mesh`, the vertex of the input segment it copies.
    pub origin: Vec<u32>,
}

/// Cut `mesh` (one connected, manifold, consistently oriented component)
/// into a disk.
pub fn make_disk(mesh: &Mesh) -> Result<Disk, SurgeryError> {
    if mesh.triangles.is_empty() {
        return Err(SurgeryError::Empty);
    }
    let topo = Topology::build(mesh);
    if !topo.non_manifold_edges.is_empty() || !topo.non_manifold_vertices.is_empty() {
        return Err(SurgeryError::NotADisk(format!(
            "{} non-manifold edges and {} non-manifold vertices",
            topo.non_manifold_edges.len(),
            topo.non_manifold_vertices.len()
        )));
    }
    if topo.components.len() != 1 {
        return Err(SurgeryError::NotADisk(format!(
            "{} connected components (flatten each on its own)",
            topo.components.len()
        )));
    }
    let c = &topo.components[0];
    let cut: Vec<u32> = match (c.genus, c.boundary_loops) {
        (0, 1) => {
            return Ok(Disk {
                mesh: mesh.clone(),
                seams: Vec::new(),
                origin: (0..mesh.vertex_count() as u32).collect(),
            });
        }
        (0, 0) => open_sphere(mesh, &topo),
        (0, _) => join_loops(mesh, &topo),
        _ => cut_graph(mesh, &topo),
    };
    open_along(mesh, &topo, &cut)
}

/// A dart: `disk` slit further along the shortest edge path from its
/// interior vertex `apex` to its boundary. The pattern-maker's answer to a
/// cone point (a nose tip, a horn): the disk stays one piece, and the
/// angle defect at `apex` opens into the slit instead of stretching the
/// pattern. The new seam and the origins refer to the segment, like the
/// disk's own.
pub fn dart(disk: &Disk, apex: u32) -> Result<Disk, SurgeryError> {
    let mesh = &disk.mesh;
    let topo = Topology::build(mesh);
    let n = mesh.vertex_count();
    if apex as usize >= n || topo.boundary_vertex[apex as usize] {
        return Err(SurgeryError::NotADisk(format!(
            "a dart needs an interior apex, vertex {apex} is not one"
        )));
    }
    let mut source = vec![false; n];
    source[apex as usize] = true;
    let path = shortest_path(mesh, &topo, &source, &topo.boundary_vertex)
        .ok_or_else(|| SurgeryError::NotADisk("no path from the apex to the boundary".into()))?;
    let slit = open_along(mesh, &topo, &path)?;
    let to_segment = |v: u32| disk.origin[v as usize];
    let mut seams = disk.seams.clone();
    seams.extend(slit.seams.into_iter().map(|s| Seam {
        vertices: s.vertices.into_iter().map(to_segment).collect(),
        dart: true,
        ..s
    }));
    Ok(Disk {
        origin: slit.origin.into_iter().map(to_segment).collect(),
        mesh: slit.mesh,
        seams,
    })
}

/// Cuts `mesh` open along the edges `cut` (un-twinned, each fan of a vertex
/// then given its own copy) and checks that a disk results.
fn open_along(mesh: &Mesh, topo: &Topology, cut: &[u32]) -> Result<Disk, SurgeryError> {
    let seams = chains(mesh, topo, cut);
    let mut cut_topo = topo.clone();
    for &e in cut {
        let h = topo.edge_half_edge[e as usize];
        let t = topo.twin[h as usize];
        cut_topo.twin[h as usize] = NONE;
        if t != NONE {
            cut_topo.twin[t as usize] = NONE;
        }
    }
    let (opened, _) = split_non_manifold(mesh, &cut_topo);
    let mut origin = vec![0u32; opened.vertex_count()];
    for (new, old) in opened.triangles.iter().zip(&mesh.triangles) {
        for k in 0..3 {
            origin[new[k] as usize] = old[k];
        }
    }
    let check = Topology::build(&opened);
    let ok = check.components.len() == 1
        && check.components[0].boundary_loops == 1
        && check.components[0].genus == 0;
    if !ok {
        return Err(SurgeryError::NotADisk(format!(
            "cutting {} seams left {} components, {} boundary loops",
            seams.len(),
            check.components.len(),
            check.boundary_loops.len()
        )));
    }
    Ok(Disk {
        mesh: opened,
        seams,
        origin,
    })
}

/// A float ordered for the heaps below.
#[derive(Clone, Copy, PartialEq)]
struct Key(f64);
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Key {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// The edge between vertices `a` and `b` (sorted edge list lookup).
fn edge_id(topo: &Topology, a: u32, b: u32) -> Option<u32> {
    let key = [a.min(b), a.max(b)];
    topo.edges.binary_search(&key).ok().map(|e| e as u32)
}

/// Dijkstra over the edge graph from every vertex with `source[v]`, until a
/// vertex with `target[v]` is settled; returns the path (edges) back to a
/// source, or `None` when no target is reachable.
fn shortest_path(
    mesh: &Mesh,
    topo: &Topology,
    source: &[bool],
    target: &[bool],
) -> Option<Vec<u32>> {
    let mut search = Search::new(mesh.vertex_count());
    for v in (0..source.len()).filter(|&v| source[v]) {
        search.add_source(v as u32);
    }
    search.nearest(mesh, topo, source, target)
}

/// A multi-source Dijkstra that can be resumed with more sources: a vertex
/// made a source later only lowers distances, and every vertex whose
/// distance drops is queued again, so each [`Search::nearest`] settles the
/// target nearest to all sources so far without starting over. Joining a
/// plate's 9801 holes one by one from scratch was 60 % of its job (each
/// search re-seeded with every vertex joined so far).
struct Search {
    dist: Vec<f64>,
    parent: Vec<u32>,
    heap: BinaryHeap<(std::cmp::Reverse<Key>, u32)>,
}

impl Search {
    fn new(n: usize) -> Self {
        Self {
            dist: vec![f64::INFINITY; n],
            parent: vec![NONE; n],
            heap: BinaryHeap::new(),
        }
    }

    fn add_source(&mut self, v: u32) {
        self.dist[v as usize] = 0.0;
        self.parent[v as usize] = NONE;
        self.heap.push((std::cmp::Reverse(Key(0.0)), v));
    }

    /// Runs until a vertex with `target[v]` is settled and returns its path
    /// (edges) back to a source; never through a `source` vertex (seams go
    /// through the interior, not along a loop's boundary), which must be
    /// the vertices given to [`Self::add_source`].
    fn nearest(
        &mut self,
        mesh: &Mesh,
        topo: &Topology,
        source: &[bool],
        target: &[bool],
    ) -> Option<Vec<u32>> {
        while let Some((std::cmp::Reverse(Key(d)), v)) = self.heap.pop() {
            if d > self.dist[v as usize] {
                continue;
            }
            if target[v as usize] {
                let mut path = Vec::new();
                let mut x = v;
                while self.parent[x as usize] != NONE {
                    let p = self.parent[x as usize];
                    path.push(edge_id(topo, p, x)?);
                    x = p;
                }
                return Some(path);
            }
            for &w in topo.vertex_neighbors.row(v as usize) {
                if source[w as usize] {
                    continue;
                }
                let nd = d + dist3(mesh.positions[v as usize], mesh.positions[w as usize]);
                if nd < self.dist[w as usize] {
                    self.dist[w as usize] = nd;
                    self.parent[w as usize] = v;
                    self.heap.push((std::cmp::Reverse(Key(nd)), w));
                }
            }
        }
        None
    }
}

/// Genus 0, several loops: join each loop in turn to the set already joined
/// (one [`Search`], resumed with each loop and path it joins).
fn join_loops(mesh: &Mesh, topo: &Topology) -> Vec<u32> {
    let n = mesh.vertex_count();
    let mut loop_of = vec![NONE; n];
    for (i, lp) in topo.boundary_loops.iter().enumerate() {
        for &v in lp {
            loop_of[v as usize] = i as u32;
        }
    }
    let mut search = Search::new(n);
    let mut joined = vec![false; n];
    let join = |v: u32, joined: &mut [bool], search: &mut Search| {
        if !joined[v as usize] {
            joined[v as usize] = true;
            search.add_source(v);
        }
    };
    for &v in &topo.boundary_loops[0] {
        join(v, &mut joined, &mut search);
    }
    let mut target: Vec<bool> = loop_of.iter().map(|&l| l != NONE && l != 0).collect();
    let mut cut = Vec::new();
    while let Some(path) = search.nearest(mesh, topo, &joined, &target) {
        // the path's far end lies on a new loop: join that loop and the path
        let mut reached = NONE;
        for &e in &path {
            for v in topo.edges[e as usize] {
                join(v, &mut joined, &mut search);
                if target[v as usize] {
                    reached = loop_of[v as usize];
                }
            }
        }
        cut.extend(path);
        if reached == NONE {
            break;
        }
        for &v in &topo.boundary_loops[reached as usize] {
            join(v, &mut joined, &mut search);
            target[v as usize] = false;
        }
    }
    cut
}

/// Closed genus 0: a shortest path between two far-apart vertices.
fn open_sphere(mesh: &Mesh, topo: &Topology) -> Vec<u32> {
    let far = |from: usize| {
        let p = mesh.positions[from];
        (0..mesh.vertex_count())
            .max_by(|&a, &b| dist3(mesh.positions[a], p).total_cmp(&dist3(mesh.positions[b], p)))
            .unwrap_or(from)
    };
    let a = far(mesh.triangles[0][0] as usize);
    let b = far(a);
    let mut source = vec![false; mesh.vertex_count()];
    let mut target = vec![false; mesh.vertex_count()];
    source[a] = true;
    target[b] = true;
    let mut path = shortest_path(mesh, topo, &source, &target).unwrap_or_default();
    // One edge does not open anything: neither end is split, and the two
    // sides of the edge pair up again. Two edges split the middle vertex.
    if let [e] = path[..] {
        let b = topo.edges[e as usize]
            .into_iter()
            .find(|&v| v as usize == b);
        let next = b.and_then(|b| {
            topo.vertex_neighbors
                .row(b as usize)
                .iter()
                .find(|&&w| w as usize != a)
                .and_then(|&w| edge_id(topo, b, w))
        });
        path.extend(next);
    }
    path
}

/// Genus > 0: tree-cotree cut graph, pruned.
fn cut_graph(mesh: &Mesh, topo: &Topology) -> Vec<u32> {
    let ne = topo.edges.len();
    let length: Vec<f64> = topo
        .edges
        .iter()
        .map(|&[a, b]| dist3(mesh.positions[a as usize], mesh.positions[b as usize]))
        .collect();
    // Maximum spanning tree of the dual (Prim): crossing long edges first.
    let nf = mesh.triangle_count();
    let mut in_tree = vec![false; nf];
    let mut crossed = vec![false; ne];
    let mut heap = BinaryHeap::new();
    let push_face = |f: u32, heap: &mut BinaryHeap<(Key, u32)>| {
        for k in 0..3 {
            let h = 3 * f + k;
            if topo.twin[h as usize] != NONE {
                heap.push((Key(length[topo.half_edge_edge[h as usize] as usize]), h));
            }
        }
    };
    in_tree[0] = true;
    push_face(0, &mut heap);
    while let Some((_, h)) = heap.pop() {
        let g = face_of(topo.twin[h as usize]);
        if in_tree[g as usize] {
            continue;
        }
        in_tree[g as usize] = true;
        crossed[topo.half_edge_edge[h as usize] as usize] = true;
        push_face(g, &mut heap);
    }
    // Candidates: every edge the dual tree does not cross (boundary edges
    // included: they are cut already). Prune interior candidates at a
    // vertex of degree 1.
    let nv = mesh.vertex_count();
    let mut degree = vec![0u32; nv];
    let mut alive: Vec<bool> = (0..ne).map(|e| !crossed[e]).collect();
    for (e, _) in alive.iter().enumerate().filter(|(_, a)| **a) {
        for v in topo.edges[e] {
            degree[v as usize] += 1;
        }
    }
    let mut stack: Vec<u32> = (0..nv as u32)
        .filter(|&v| degree[v as usize] == 1)
        .collect();
    while let Some(v) = stack.pop() {
        if degree[v as usize] != 1 {
            continue;
        }
        let Some(&w) = topo.vertex_neighbors.row(v as usize).iter().find(|&&w| {
            edge_id(topo, v, w)
                .is_some_and(|e| alive[e as usize] && topo.is_interior_edge(e as usize))
        }) else {
            continue;
        };
        let Some(e) = edge_id(topo, v, w) else {
            continue;
        };
        alive[e as usize] = false;
        degree[v as usize] -= 1;
        degree[w as usize] -= 1;
        if degree[w as usize] == 1 {
            stack.push(w);
        }
    }
    (0..ne as u32)
        .filter(|&e| alive[e as usize] && topo.is_interior_edge(e as usize))
        .collect()
}

/// The cut edges as chains of vertices between branch points (vertices of
/// seam degree ≠ 2, or on the boundary); leftover cycles are closed seams.
fn chains(mesh: &Mesh, topo: &Topology, cut: &[u32]) -> Vec<Seam> {
    let nv = mesh.vertex_count();
    let mut adj: Vec<Vec<(u32, u32)>> = vec![Vec::new(); nv];
    for &e in cut {
        let [a, b] = topo.edges[e as usize];
        adj[a as usize].push((b, e));
        adj[b as usize].push((a, e));
    }
    let is_end = |v: usize| adj[v].len() != 2 || topo.boundary_vertex[v];
    let mut used = vec![false; topo.edges.len()];
    let mut seams = Vec::new();
    let walk = |start: u32, used: &mut Vec<bool>, seams: &mut Vec<Seam>| {
        for i in 0..adj[start as usize].len() {
            let (mut next, mut e) = adj[start as usize][i];
            if used[e as usize] {
                continue;
            }
            let mut vertices = vec![start];
            let mut length = 0.0;
            loop {
                used[e as usize] = true;
                let prev = *vertices.last().unwrap_or(&start);
                length += dist3(mesh.positions[prev as usize], mesh.positions[next as usize]);
                vertices.push(next);
                if next == start || is_end(next as usize) {
                    break;
                }
                match adj[next as usize].iter().find(|(_, f)| !used[*f as usize]) {
                    Some(&(w, f)) => {
                        e = f;
                        next = w;
                    }
                    None => break,
                }
            }
            let closed = vertices.first() == vertices.last();
            seams.push(Seam {
                vertices,
                length,
                closed,
                dart: false,
            });
        }
    };
    for v in 0..nv as u32 {
        if !adj[v as usize].is_empty() && is_end(v as usize) {
            walk(v, &mut used, &mut seams);
        }
    }
    for &e in cut {
        if !used[e as usize] {
            walk(topo.edges[e as usize][0], &mut used, &mut seams);
        }
    }
    seams
}
