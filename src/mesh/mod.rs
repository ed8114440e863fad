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

/// Limits and welding applied while reading. Every count read from a file is
/// checked against the file's size and these limits before it allocates.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReadOptions {
    /// Files larger than this are refused before they are read.
    pub max_bytes: u64,
    /// Meshes with more triangles than this are refused before allocating.
    pub max_triangles: u64,
    /// Vertices closer than this (input units) are welded into one; 0 welds
    /// only exactly coincident positions.
    pub weld_tolerance: f64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            max_bytes: 1 << 30,
            max_triangles: 10_000_000,
            weld_tolerance: 0.0,
        }
    }
}
