//! Welding: one vertex for every point that occurs more than once.
//!
//! STL stores each triangle with its own three corners, and many OBJ/PLY
//! exporters split vertices along seams, so topology would see cracks
//! everywhere without this. Exact welding hashes the bit pattern of the
//! coordinates (with -0.0 made 0.0); welding with a tolerance hashes grid
//! cells of that size and searches the 27 cells around each point.
use std::hash::{Hash, Hasher};

use rustc_hash::FxHashMap;

use crate::error::InputProblem;

/// The bit pattern of a point, the key of exact welding. Hashed as whole
/// words (not as a byte slice) because the hash is the inner loop.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) struct Bits<T>([T; 3]);

impl Bits<u64> {
    /// -0.0 and 0.0 made equal: adding 0.0 turns -0.0 into 0.0 and leaves
    /// every other value alone.
    #[inline]
    pub(crate) fn of(p: [f64; 3]) -> Self {
        Bits(p.map(|c| (c + 0.0).to_bits()))
    }
}

impl Bits<u32> {
    /// For STL's `f32` corners: half the key size of [`Bits::<u64>::of`],
    /// same equality (`f32` to `f64` is exact).
    #[inline]
    pub(crate) fn of_f32(p: [f32; 3]) -> Self {
        Bits(p.map(|c| (c + 0.0).to_bits()))
    }
}

impl Hash for Bits<u64> {
    #[inline]
    fn hash<H: Hasher>(&self, h: &mut H) {
        self.0.iter().for_each(|&w| h.write_u64(w));
    }
}

impl Hash for Bits<u32> {
    #[inline]
    fn hash<H: Hasher>(&self, h: &mut H) {
        h.write_u64(u64::from(self.0[0]) | u64::from(self.0[1]) << 32);
        h.write_u32(self.0[2]);
    }
}

/// Deduplicates exactly equal points as they are inserted.
pub(crate) struct ExactWelder<K> {
    index: FxHashMap<K, u32>,
    pub(crate) positions: Vec<[f64; 3]>,
}

impl<K: Hash + Eq> ExactWelder<K> {
    pub(crate) fn with_capacity(n: usize) -> Self {
        ExactWelder {
            index: FxHashMap::with_capacity_and_hasher(n, Default::default()),
            positions: Vec::with_capacity(n),
        }
    }

    /// The index of the point `p` whose bits are `key`, adding it if new.
    #[inline]
    pub(crate) fn insert(&mut self, key: K, p: [f64; 3]) -> Result<u32, InputProblem> {
        let next = self.positions.len();
        match self.index.entry(key) {
            std::collections::hash_map::Entry::Occupied(e) => Ok(*e.get()),
            std::collections::hash_map::Entry::Vacant(e) => {
                let id = vertex_id(next)?;
                e.insert(id);
                self.positions.push(p);
                Ok(id)
            }
        }
    }
}

/// `n` as a vertex index, refusing meshes too large for `u32` indices.
#[inline]
pub(crate) fn vertex_id(n: usize) -> Result<u32, InputProblem> {
    u32::try_from(n).map_err(|_| InputProblem::OverLimit {
        what: "vertex count",
        actual: n as u64,
        limit: u64::from(u32::MAX),
    })
}

/// Welds exactly coincident points: returns the new positions and, for each
/// old vertex, its new index.
pub(crate) fn weld_exact(
    positions: &[[f64; 3]],
) -> Result<(Vec<[f64; 3]>, Vec<u32>), InputProblem> {
    let mut welder = ExactWelder::with_capacity(positions.len());
    let remap = positions
        .iter()
        .map(|&p| welder.insert(Bits::of(p), p))
        .collect::<Result<_, _>>()?;
    Ok((welder.positions, remap))
}

/// Welds every point to an earlier representative within `tol` (Euclidean),
/// the nearest one if several are; points with none become representatives.
/// Greedy in file order, so a chain of points each `tol` apart is not merged
/// into one. Returns the representatives and each old vertex's new index.
pub(crate) fn weld_within(
    positions: &[[f64; 3]],
    tol: f64,
) -> Result<(Vec<[f64; 3]>, Vec<u32>), InputProblem> {
    // Grid cells of side `tol`: a point within `tol` of p lies in p's cell or
    // one of its 26 neighbours. `as i64` saturates, so huge ratios are safe.
    let cell = |p: [f64; 3]| p.map(|c| (c / tol).floor() as i64);
    let mut first_in_cell: FxHashMap<[i64; 3], u32> = FxHashMap::default();
    let mut next_in_cell: Vec<u32> = Vec::new();
    let mut reps: Vec<[f64; 3]> = Vec::new();
    let mut remap = Vec::with_capacity(positions.len());
    let tol2 = tol * tol;
    for &p in positions {
        let c = cell(p);
        let mut best: Option<(f64, u32)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let n = [
                        c[0].saturating_add(dx),
                        c[1].saturating_add(dy),
                        c[2].saturating_add(dz),
                    ];
                    let mut r = first_in_cell.get(&n).copied().unwrap_or(u32::MAX);
                    while r != u32::MAX {
                        let q = reps[r as usize];
                        let d2 = (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>();
                        if d2 <= tol2 && best.is_none_or(|(bd, _)| d2 < bd) {
                            best = Some((d2, r));
                        }
                        r = next_in_cell[r as usize];
                    }
                }
            }
        }
        let id = match best {
            Some((_, r)) => r,
            None => {
                let id = vertex_id(reps.len())?;
                let head = first_in_cell.entry(c).or_insert(u32::MAX);
                next_in_cell.push(*head);
                *head = id;
                reps.push(p);
                id
            }
        };
        remap.push(id);
    }
    Ok((reps, remap))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_weld_merges_equal_bits_and_signed_zero() {
        let pts = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [-0.0, 0.0, -0.0],
            [1.0, 0.0, 0.0],
            [1.0 + f64::EPSILON, 0.0, 0.0],
        ];
        let (welded, remap) = weld_exact(&pts).unwrap();
        assert_eq!(welded.len(), 3);
        assert_eq!(remap, vec![0, 1, 0, 1, 2]);
    }

    #[test]
    fn tolerance_weld_merges_across_cell_borders_only_within_tol() {
        // 0.99 and 1.01 straddle the cell border at 1.0 (tol 0.1) but are
        // 0.02 apart; 1.5 is farther than tol from both.
        let pts = [[0.99, 0.0, 0.0], [1.01, 0.0, 0.0], [1.5, 0.0, 0.0]];
        let (welded, remap) = weld_within(&pts, 0.1).unwrap();
        assert_eq!(welded.len(), 2);
        assert_eq!(remap, vec![0, 0, 1]);
    }

    #[test]
    fn tolerance_weld_picks_the_nearest_representative() {
        let pts = [[0.0; 3], [0.3, 0.0, 0.0], [0.16, 0.0, 0.0]];
        let (_, remap) = weld_within(&pts, 0.2).unwrap();
        assert_eq!(remap, vec![0, 1, 1]);
    }
}
