//! Topology reconstruction after a cut (section 5.2, NOTES.md decision 13).
//!
//! Every triangle a strand passes through inside is split: at one crossing
//! into two triangles towards the opposite corner, at two crossings into the
//! triangle at their shared corner and a quadrilateral, split along its
//! shorter diagonal ([`super::trace::pieces`]). The strand then runs along
//! edges of the refined mesh. Those edges are opened: the corners around each
//! vertex are grouped into fans joined across the edges that are not cut, and
//! every fan gets its own copy of the vertex. So a vertex on the cut gets one
//! copy per side, and a vertex the cut does not touch keeps one. The segments
//! are the connected components of what is left.
use std::collections::HashSet;

use nalgebra::Vector3;

use super::Piece;
use super::trace::{CutPoint, Strand, pieces};
use crate::mesh::Mesh;
use crate::topology::{HalfEdgeOrder, NONE, Topology, edge_key, face_of, fan_ids};
use crate::topology::{find, union};

/// A piece cut along strands.
pub struct Opened {
    /// The connected components after the cut, in order of their first face.
    pub parts: Vec<Piece>,
    /// New points (crossings inside edges) the cut made.
    pub added: u32,
    /// Per strand, the point ids of its points: which parts a strand bounds
    /// (the parts holding them).
    pub strand_points: Vec<Vec<u32>>,
}

/// Cuts `piece` (with topology `topo`) along `strands`; new cut vertices get
/// point ids from `next_point` on.
pub fn cut_along(piece: &Piece, topo: &Topology, strands: &[&Strand], next_point: u32) -> Opened {
    let mesh = &piece.mesh;
    let nv = mesh.positions.len();
    // New vertices at the crossings inside edges.
    let mut positions = mesh.positions.clone();
    let mut edge_vertex = vec![NONE; topo.edges.len()];
    let mut vertex_of = |p: CutPoint, positions: &mut Vec<[f64; 3]>| -> u32 {
        match p {
            CutPoint::Vertex(v) => v,
            CutPoint::Edge { edge, .. } if edge_vertex[edge as usize] != NONE => {
                edge_vertex[edge as usize]
            }
            CutPoint::Edge { edge, .. } => {
                positions.push(super::trace::position(mesh, topo, p));
                let v = (positions.len() - 1) as u32;
                edge_vertex[edge as usize] = v;
                v
            }
        }
    };
    // An original vertex keeps its piece's point id (in every copy); a
    // crossing gets the next one.
    let point_id = |v: u32| {
        if (v as usize) < nv {
            piece.point[v as usize]
        } else {
            next_point + (v - nv as u32)
        }
    };
    let mut cut_edges: HashSet<u64> = HashSet::new();
    let mut strand_points = Vec::with_capacity(strands.len());
    for s in strands {
        let ids: Vec<u32> = s
            .points
            .iter()
            .map(|&p| vertex_of(p, &mut positions))
            .collect();
        strand_points.push(ids.iter().map(|&v| point_id(v)).collect());
        let pairs = ids.windows(2).map(|w| (w[0], w[1]));
        let closing = (s.closed && ids.len() > 2).then(|| (ids[ids.len() - 1], ids[0]));
        for (a, b) in pairs.chain(closing) {
            if a != b {
                cut_edges.insert(key(a, b));
            }
        }
    }
    let added = (positions.len() - nv) as u32;

    // Split the crossed triangles.
    let mut triangles = Vec::with_capacity(mesh.triangles.len() + 2 * added as usize);
    let mut source_face = Vec::with_capacity(triangles.capacity());
    for (f, tri) in mesh.triangles.iter().enumerate() {
        let mut ids = [tri[0], tri[1], tri[2], NONE, NONE, NONE];
        let mut cut = [false; 3];
        for k in 0..3 {
            let e = topo.half_edge_edge[3 * f + k] as usize;
            if edge_vertex[e] != NONE {
                cut[k] = true;
                ids[3 + k] = edge_vertex[e];
            }
        }
        let pos = ids.map(|v| {
            if v == NONE {
                Vector3::zeros()
            } else {
                Vector3::from(positions[v as usize])
            }
        });
        let (tris, n) = pieces(cut, &pos);
        for t in &tris[..n] {
            triangles.push([ids[t[0]], ids[t[1]], ids[t[2]]]);
            source_face.push(piece.source_face[f]);
        }
    }

    // The refined mesh's twins, except across the cut: its fans (corners
    // round a vertex joined across edges that stay closed) are what the
    // vertex copies follow, as when any mesh is opened (crate::surgery).
    let nh = 3 * triangles.len();
    let mut twin = vec![NONE; nh];
    let mut face: Vec<u32> = (0..triangles.len() as u32).collect();
    let tail = |h: u32| triangles[(h / 3) as usize][(h % 3) as usize];
    let order = HalfEdgeOrder::of(&triangles, positions.len());
    for run in order.runs(&triangles) {
        let &[h0, h1] = run else { continue };
        if tail(h0) == tail(h1) || cut_edges.contains(&edge_key(&triangles, h0)) {
            continue; // same direction (not twins) or opened by the cut
        }
        twin[h0 as usize] = h1;
        twin[h1 as usize] = h0;
        union(&mut face, face_of(h0), face_of(h1));
    }
    let fan = fan_ids(&twin);

    // One piece per face component; one vertex per fan.
    let mut piece_of_root = vec![NONE; triangles.len()];
    let mut out: Vec<Piece> = Vec::new();
    let mut fan_vertex = vec![NONE; nh];
    for f in 0..triangles.len() {
        let r = find(&mut face, f as u32) as usize;
        if piece_of_root[r] == NONE {
            piece_of_root[r] = out.len() as u32;
            out.push(Piece::default());
        }
        let p = &mut out[piece_of_root[r] as usize];
        let mut tri = [0u32; 3];
        for (k, slot) in tri.iter_mut().enumerate() {
            let c = fan[3 * f + k] as usize;
            if fan_vertex[c] == NONE {
                let v = triangles[f][k];
                fan_vertex[c] = p.mesh.positions.len() as u32;
                p.mesh.positions.push(positions[v as usize]);
                p.point.push(point_id(v));
            }
            *slot = fan_vertex[c];
        }
        p.mesh.triangles.push(tri);
        p.source_face.push(source_face[f]);
    }
    Opened {
        parts: out,
        added,
        strand_points,
    }
}

/// The same key as [`edge_key`], from the two vertices.
#[inline]
fn key(a: u32, b: u32) -> u64 {
    (u64::from(a.min(b)) << 32) | u64::from(a.max(b))
}

/// The connected components of `mesh` as pieces, with point ids and source
/// faces taken from `point` and `source_face`.
pub fn components(mesh: &Mesh, topo: &Topology, point: &[u32], source_face: &[u32]) -> Vec<Piece> {
    let nc = topo.components.len();
    let mut faces: Vec<Vec<u32>> = vec![Vec::new(); nc];
    for f in 0..mesh.triangles.len() {
        faces[topo.face_component[f] as usize].push(f as u32);
    }
    // `local[v]` is valid for the component `stamp[v]`; a vertex shared by
    // two components (non-manifold) gets a copy in each.
    let mut local = vec![NONE; mesh.positions.len()];
    let mut stamp = vec![NONE; mesh.positions.len()];
    let mut out = Vec::with_capacity(nc);
    for (c, list) in faces.iter().enumerate().filter(|(_, l)| !l.is_empty()) {
        let mut p = Piece::default();
        for &f in list {
            let mut t = [0u32; 3];
            for (slot, &v) in t.iter_mut().zip(&mesh.triangles[f as usize]) {
                if stamp[v as usize] != c as u32 {
                    stamp[v as usize] = c as u32;
                    local[v as usize] = p.mesh.positions.len() as u32;
                    p.mesh.positions.push(mesh.positions[v as usize]);
                    p.point.push(point[v as usize]);
                }
                *slot = local[v as usize];
            }
            p.mesh.triangles.push(t);
            p.source_face.push(source_face[f as usize]);
        }
        out.push(p);
    }
    out
}
