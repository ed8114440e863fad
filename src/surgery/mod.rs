//! Mesh surgery: opening a mesh along edges, each fan of corners round a
//! vertex given its own copy of the vertex ([`crate::topology::fan_ids`]
//! decides the fans, for every opening the crate makes: the cut of
//! `cut::split`, the seams and darts here, the repair of non-manifold
//! vertices when a mesh is loaded).
//!
//! - [`split_non_manifold`]: one copy per fan of a non-manifold vertex;
//! - [`make_disk`]: a segment opened into a topological disk (seams joining
//!   boundary loops, opening a closed surface, cutting its handles);
//! - [`dart`]: a disk slit from its boundary to a cone point, still a disk.
//!
//! `flatten` takes the disk this makes and only turns it into a pattern.
pub mod disk;
mod split;

pub use disk::{Disk, Seam, dart, make_disk};
pub use split::split_non_manifold;

/// Why a segment could not be opened into a disk.
#[derive(Debug, thiserror::Error)]
pub enum SurgeryError {
    #[error("the segment has no triangles")]
    Empty,
    #[error("the segment is not a disk: {0}")]
    NotADisk(String),
}

/// The caller's conversion into the crate's error (the `?` in `refine`).
impl From<SurgeryError> for crate::error::Error {
    fn from(e: SurgeryError) -> Self {
        Self::Flatten(Box::new(e))
    }
}
