//! The indexed triangle mesh every stage works on, and its file formats.
//!
//! A [`Mesh`] is two flat arrays: vertex positions and triangles as vertex
//! indices. Readers return a welded, cleaned mesh (no degenerate, duplicate or
//! unreferenced elements); orientation is made consistent by
//! [`crate::topology`], which needs adjacency.

/// An indexed triangle mesh in input units (millimetres unless configured).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<[f64; 3]>,
    /// Triangles as indices into `positions`, counter-clockwise seen from the
    /// side the normal points to.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    pub fn new(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Self {
        Self {
            positions,
            triangles,
        }
    }

    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The three corner positions of triangle `f`.
    #[inline]
    pub fn corners(&self, f: usize) -> [[f64; 3]; 3] {
        let [a, b, c] = self.triangles[f];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }
}
