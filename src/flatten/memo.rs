//! A job's flattenings remembered by the disk they flattened, so a part
//! met again is not flattened again (issue 14: no work computed and thrown
//! away). Refinement meets the same parts again and again: the rungs of
//! its ladder refine the same segmentation further and work it out anew,
//! an undone excursion tries the same cuts again, the runners-up share
//! most of their pieces. Counted from the debug log's "flattened segment"
//! lines (a part identified by its triangle count and `edge_rms` to 16
//! digits), fandisk at `--max-segments 64` flattened 1,936 parts of
//! 1.68M triangles in all, 946 of them (0.98M triangles) a second time or
//! more; head at 64, 839 of 1,271; three_peaks subdivided three times
//! (234,944 triangles) at `--max-segments 1`, 20 of 37.
//!
//! [`super::flatten`] is a function of the disk, the flattening
//! parameters and the target alone, and the same in every call: the
//! pattern remembered is the pattern it would give again. A memo holds
//! one job's parameters ([`Memo::new`]), so a pattern made under other
//! ones is never handed out; it stops remembering at [`MEMO_VERTICES`]
//! pattern vertices in all (the patterns' `uv`, 16 bytes a vertex).
use std::collections::HashMap;
use std::sync::Mutex;

use sha2::{Digest, Sha256};

use super::{FlattenError, FlattenParams, Pattern, flatten, flatten_folding};
use crate::mesh::Mesh;

/// The pattern vertices a memo holds at most, over all its patterns
/// (about 32 MB of `uv`): beyond, new patterns are made and not kept.
const MEMO_VERTICES: usize = 2_000_000;

/// Which flattening a pattern is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Kind {
    /// [`flatten`]: injective where it folded.
    Unfolded,
    /// [`flatten_folding`]: as ARAP left it.
    Folding,
}

/// One job's flattenings, by disk (shared by the threads of the job).
pub struct Memo {
    params: FlattenParams,
    target: f64,
    kept: Mutex<Kept>,
}

#[derive(Default)]
struct Kept {
    patterns: HashMap<([u8; 32], Kind), Pattern>,
    vertices: usize,
    /// Patterns handed out again, and made.
    recalled: usize,
    made: usize,
}

impl Memo {
    /// A memo of flattenings by `params` towards `target`.
    pub fn new(params: &FlattenParams, target: f64) -> Self {
        Self {
            params: params.clone(),
            target,
            kept: Mutex::new(Kept::default()),
        }
    }

    /// [`flatten`] of `mesh` by the memo's parameters.
    pub fn flatten(&self, mesh: &Mesh) -> Result<Pattern, FlattenError> {
        self.recall(mesh, Kind::Unfolded, || {
            flatten(mesh, &self.params, self.target)
        })
    }

    /// [`flatten_folding`] of `mesh` by the memo's parameters.
    pub fn flatten_folding(&self, mesh: &Mesh) -> Result<Pattern, FlattenError> {
        self.recall(mesh, Kind::Folding, || {
            flatten_folding(mesh, &self.params, self.target)
        })
    }

    /// The pattern `make` gave for `mesh` before, else `make`'s (kept
    /// while there is room; a failure is not kept). Two threads may make
    /// the same pattern at once: the same pattern, one kept.
    fn recall(
        &self,
        mesh: &Mesh,
        kind: Kind,
        make: impl FnOnce() -> Result<Pattern, FlattenError>,
    ) -> Result<Pattern, FlattenError> {
        let key = (key(mesh), kind);
        if let Ok(mut kept) = self.kept.lock()
            && let Some(p) = kept.patterns.get(&key).cloned()
        {
            kept.recalled += 1;
            return Ok(p);
        }
        let pattern = make()?;
        if let Ok(mut kept) = self.kept.lock() {
            kept.made += 1;
            if kept.vertices + pattern.uv.len() <= MEMO_VERTICES
                && !kept.patterns.contains_key(&key)
            {
                kept.vertices += pattern.uv.len();
                kept.patterns.insert(key, pattern.clone());
            }
        }
        Ok(pattern)
    }

    /// How many patterns the memo holds.
    pub fn len(&self) -> usize {
        self.kept.lock().map_or(0, |k| k.patterns.len())
    }

    /// Whether it holds none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The flattenings asked of it so far: made, and recalled.
    pub fn asked(&self) -> (usize, usize) {
        self.kept.lock().map_or((0, 0), |k| (k.made, k.recalled))
    }
}

/// The disk as flattening reads it: its positions and triangles.
fn key(mesh: &Mesh) -> [u8; 32] {
    let mut h = Sha256::new();
    h.update((mesh.positions.len() as u64).to_le_bytes());
    for p in &mesh.positions {
        p.iter().for_each(|c| h.update(c.to_le_bytes()));
    }
    for t in &mesh.triangles {
        t.iter().for_each(|v| h.update(v.to_le_bytes()));
    }
    h.finalize().into()
}
