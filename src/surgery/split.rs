//! Repair of non-manifold vertices by splitting them, one copy per fan.
use crate::mesh::Mesh;
use crate::topology::{NONE, Topology, fan_ids};

/// Gives every fan of a non-manifold vertex its own copy of the vertex (the
/// first fan keeps the original index), and returns the new mesh with the
/// number of vertices added. Edges shared by more than two faces have no
/// twins, so their faces already lie in different fans and come apart too.
pub fn split_non_manifold(mesh: &Mesh, topo: &Topology) -> (Mesh, usize) {
    let fan = fan_ids(&topo.twin);
    let mut positions = mesh.positions.clone();
    let mut triangles = mesh.triangles.clone();
    let mut fan_vertex = vec![NONE; fan.len()];
    let mut kept = vec![false; positions.len()];
    for (h, &id) in fan.iter().enumerate() {
        let (f, k) = (h / 3, h % 3);
        let v = mesh.triangles[f][k];
        if fan_vertex[id as usize] == NONE {
            fan_vertex[id as usize] = if kept[v as usize] {
                positions.push(mesh.positions[v as usize]);
                (positions.len() - 1) as u32
            } else {
                kept[v as usize] = true;
                v
            };
        }
        triangles[f][k] = fan_vertex[id as usize];
    }
    let added = positions.len() - mesh.positions.len();
    (Mesh::new(positions, triangles), added)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bowtie_vertex_is_split_into_two() {
        let m = crate::topology::tests::bowtie();
        let (s, added) = split_non_manifold(&m, &Topology::build(&m));
        assert_eq!(added, 1);
        let t = Topology::build(&s);
        assert!(t.non_manifold_vertices.is_empty());
        assert_eq!(t.components.len(), 2);
        assert_eq!(s.positions[7], s.positions[2]);
    }
}
