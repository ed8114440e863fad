//! Both sides of every seam (report.json `seams`, and the notches of the cut
//! files): a seam's sides are one 3D curve, flattened into two outlines (two
//! pieces, or the two lips of a dart or disk seam in one piece). Sewn,
//! butted or welded, they must have the same length as each other and as
//! the curve.
use std::collections::HashMap;
use std::sync::Mutex;

use rayon::prelude::*;
use rustc_hash::FxHashMap;
use sha2::{Digest, Sha256};

use super::SegmentPattern;
use crate::cut::Segment;
use crate::error::Result;
use crate::flatten::rim::Chain;
use crate::flatten::{FlattenError, Pattern, hold_seams, minimax};
use crate::geometry::dist3;
use crate::params::JobParams;
use crate::refine::{Flat, Judge, Judged};
use crate::report::{SeamKind, SeamReport};

/// One side of a seam: a piece and its outline edges `(u, v)` (disk
/// vertices) on the seam, in outline order.
#[derive(Clone, Debug)]
pub struct Side {
    pub piece: usize,
    pub edges: Vec<(u32, u32)>,
}

/// A seam with its two sides. The list [`sides`] returns is the order of
/// report.json `seams`, so a seam's index there is its id on the cut files.
#[derive(Clone, Debug)]
pub struct Seam {
    pub kind: SeamKind,
    /// The two pieces it joins, or the one piece of a dart or disk seam.
    pub pieces: Vec<usize>,
    pub sides: [Side; 2],
    /// The 3D length of a dart or disk seam as its maker measured it
    /// (`None` between pieces: measured on the sides).
    pub length_3d: Option<f64>,
}

/// Length in 2D and in 3D of outline edge `u → v` of `p`.
fn lengths(p: &SegmentPattern, u: u32, v: u32) -> (f64, f64) {
    let l2 = length_2d(&p.pattern.uv, u, v);
    let l3 = dist3(
        p.disk.mesh.positions[u as usize],
        p.disk.mesh.positions[v as usize],
    );
    (l2, l3)
}

/// The length of edge `u`–`v` on the pattern `uv`.
fn length_2d(uv: &[[f64; 2]], u: u32, v: u32) -> f64 {
    let (a, b) = (uv[u as usize], uv[v as usize]);
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// The 2D length of `side` on the pattern `uv` of its piece.
fn side_length(uv: &[[f64; 2]], side: &Side) -> f64 {
    side.edges.iter().map(|&(u, v)| length_2d(uv, u, v)).sum()
}

/// Every seam between two pieces (pairs in order, both sides present), then
/// every dart and disk seam, piece by piece. A seam of a piece with itself
/// (a slit a cut left inside one piece) is listed as a disk seam only when
/// the disk maker made it; others are not listed.
pub fn sides(patterns: &[SegmentPattern]) -> Vec<Seam> {
    // (piece, piece across) → that side's edges
    let mut between: HashMap<(usize, usize), Vec<(u32, u32)>> = HashMap::new();
    for p in patterns {
        for &(u, v, o) in &p.seams {
            if o as usize != p.id {
                between.entry((p.id, o as usize)).or_default().push((u, v));
            }
        }
    }
    let mut pairs: Vec<(usize, usize)> = between.keys().copied().filter(|(a, b)| a < b).collect();
    pairs.sort_unstable();
    let mut out: Vec<Seam> = pairs
        .into_iter()
        .filter_map(|(a, b)| {
            let ba = between.get(&(b, a))?.clone();
            Some(Seam {
                kind: SeamKind::Seam,
                pieces: vec![a, b],
                sides: [
                    Side {
                        piece: a,
                        edges: between[&(a, b)].clone(),
                    },
                    Side {
                        piece: b,
                        edges: ba,
                    },
                ],
                length_3d: None,
            })
        })
        .collect();
    for p in patterns {
        // every seam's edges as segment vertices, each way: one lip of the
        // slit runs along them forwards, the other backwards; then one pass
        // over the outline sorts its edges into the seams' lips (a pass
        // per seam took 4e8 lookups on a plate with 9801 holes)
        let seams = &p.disk.seams;
        let mut lip: FxHashMap<(u32, u32), (usize, usize)> = FxHashMap::default();
        for (k, seam) in seams.iter().enumerate() {
            for w in seam.vertices.windows(2) {
                lip.insert((w[0], w[1]), (k, 0));
                lip.insert((w[1], w[0]), (k, 1));
            }
        }
        let mut lips = vec![[Vec::new(), Vec::new()]; seams.len()];
        let outline = &p.pattern.outline;
        for i in 0..outline.len() {
            let (u, v) = (outline[i], outline[(i + 1) % outline.len()]);
            let key = (p.disk.origin[u as usize], p.disk.origin[v as usize]);
            if let Some(&(k, s)) = lip.get(&key) {
                lips[k][s].push((u, v));
            }
        }
        for (seam, [l0, l1]) in seams.iter().zip(lips) {
            out.push(Seam {
                kind: if seam.dart {
                    SeamKind::Dart
                } else {
                    SeamKind::DiskSeam
                },
                pieces: vec![p.id],
                sides: [
                    Side {
                        piece: p.id,
                        edges: l0,
                    },
                    Side {
                        piece: p.id,
                        edges: l1,
                    },
                ],
                length_3d: Some(seam.length),
            });
        }
    }
    out
}

/// Every seam of [`sides`] with the 2D length of each side (mm: `k` mm per
/// input unit); a seam between pieces is as long in 3D as its sides'
/// mean 3D length.
pub fn measure(patterns: &[SegmentPattern], seams: &[Seam], k: f64) -> Vec<SeamReport> {
    seams
        .iter()
        .map(|s| {
            let [a, b] = [&s.sides[0], &s.sides[1]].map(|side| {
                side.edges.iter().fold((0.0, 0.0), |acc, &(u, v)| {
                    let (l2, l3) = lengths(&patterns[side.piece], u, v);
                    (acc.0 + l2, acc.1 + l3)
                })
            });
            let l3 = s.length_3d.unwrap_or(0.5 * (a.1 + b.1));
            SeamReport::new(s.kind, s.pieces.clone(), l3 * k, [a.0 * k, b.0 * k])
        })
        .collect()
}

/// Per piece, the sides of its seams as [`Chain`]s for
/// [`crate::flatten::hold_seams`]: each side held to its seam's 3D length
/// (a dart's or disk seam's as its maker measured it; between pieces the
/// mean of both sides' 3D lengths, which are one curve).
pub fn chains(patterns: &[SegmentPattern], seams: &[Seam]) -> Vec<Vec<Chain>> {
    let mut out = vec![Vec::new(); patterns.len()];
    for s in seams {
        let l3 = |side: &Side| -> f64 {
            side.edges
                .iter()
                .map(|&(u, v)| lengths(&patterns[side.piece], u, v).1)
                .sum()
        };
        let length = s
            .length_3d
            .unwrap_or_else(|| 0.5 * (l3(&s.sides[0]) + l3(&s.sides[1])));
        for side in &s.sides {
            out[side.piece].push(Chain {
                edges: side.edges.iter().map(|&(u, v)| [u, v]).collect(),
                length,
            });
        }
    }
    out
}

/// Every pattern relaxed again with the sides of its `seams` ([`sides`])
/// held to their 3D length ([`hold_seams`], in parallel), then, where it
/// misses the target, its worst edge driven down with the same sides held
/// ([`minimax`]): per piece its held pattern, or `None` where none was
/// needed or none was better. (A
/// hold moves no outline vertex of its place, so `seams` stay the
/// patterns' after it.) A piece `holds` has held before, with the same
/// pattern and chains, is not held again.
pub fn hold(
    patterns: &[SegmentPattern],
    seams: &[Seam],
    params: &JobParams,
    holds: &Holds,
) -> std::result::Result<Vec<Option<Pattern>>, FlattenError> {
    patterns
        .par_iter()
        .zip(chains(patterns, seams))
        .map(|(p, chains)| {
            let key = Holds::key(p, &chains);
            if let Some(held) = holds.get(&key) {
                return Ok(held);
            }
            let held = hold_seams(
                &p.disk.mesh,
                &p.pattern,
                &chains,
                &params.flatten,
                params.refine.edge_max_target,
                params.refine.seam_tolerance,
            )?;
            let from = held.as_ref().unwrap_or(&p.pattern);
            let held = minimax(
                &p.disk.mesh,
                from,
                &chains,
                &params.flatten,
                params.refine.edge_max_target,
                params.refine.seam_tolerance,
            )?
            .or(held);
            holds.put(key, &held);
            Ok(held)
        })
        .collect()
}

/// The holds of one job so far ([`hold`]), by what a hold reads: the
/// piece's disk, its pattern and the chains of its seams, under the job's
/// parameters. Segmentations weighed in one job share most pieces (a
/// rung's segmentation refined further keeps those of the one below; a
/// round of refinement towards the aims for the hold changes a few), and
/// each piece was held again every time. The key is a SHA-256 of those
/// inputs, so a piece found again is one the same hold would give the
/// same result for.
#[derive(Default)]
pub struct Holds(Mutex<HashMap<[u8; 32], Option<Pattern>>>);

impl Holds {
    fn key(p: &SegmentPattern, chains: &[Chain]) -> [u8; 32] {
        let mut h = Sha256::new();
        let mesh = &p.disk.mesh;
        for q in &mesh.positions {
            q.iter().for_each(|c| h.update(c.to_le_bytes()));
        }
        for t in &mesh.triangles {
            t.iter().for_each(|v| h.update(v.to_le_bytes()));
        }
        let pattern = &p.pattern;
        for q in &pattern.uv {
            q.iter().for_each(|c| h.update(c.to_le_bytes()));
        }
        h.update((pattern.arap_iterations as u64).to_le_bytes());
        h.update([u8::from(pattern.arap_converged), pattern.start as u8]);
        for c in chains {
            h.update((c.edges.len() as u64).to_le_bytes());
            c.edges
                .iter()
                .flatten()
                .for_each(|v| h.update(v.to_le_bytes()));
            h.update(c.length.to_le_bytes());
        }
        h.finalize().into()
    }

    /// How many different pieces were held so far.
    pub fn pieces(&self) -> usize {
        self.0.lock().map_or(0, |map| map.len())
    }

    fn get(&self, key: &[u8; 32]) -> Option<Option<Pattern>> {
        self.0.lock().ok()?.get(key).cloned()
    }

    fn put(&self, key: [u8; 32], held: &Option<Pattern>) {
        if let Ok(mut map) = self.0.lock() {
            map.insert(key, held.clone());
        }
    }
}

/// Judges segmentations by their patterns as they are published: with
/// the seams held ([`hold`]), each piece once per job ([`Holds`]).
pub struct Held<'p> {
    params: &'p JobParams,
    pub holds: Holds,
}

impl<'p> Held<'p> {
    pub fn new(params: &'p JobParams) -> Self {
        Self {
            params,
            holds: Holds::default(),
        }
    }
}

impl Judge for Held<'_> {
    /// The held patterns ([`hold`]), each piece's `prior` taken in place
    /// of its new hold where it has no more flaws and a lower `edge_max`,
    /// while every seam of the piece stays within `seam_tolerance` (of a
    /// seam over it, the side a prior moved most from its new hold takes
    /// that hold back, until none is over or none can). A piece whose
    /// neighbour is cut gets its chains split where the neighbour's parts
    /// meet, and its new hold differs from its old one by the hold's own
    /// noise: holes' worst
    /// piece at `--max-segments` 16, 32 and 64, its pattern the same,
    /// was held to 0.0649, 0.0652 and 0.0643, so the segmentation refined
    /// at 32 was refused for an `edge_max` it did not raise.
    fn held(
        &self,
        segments: &[Segment],
        flats: Vec<Flat>,
        prior: &[Option<Pattern>],
    ) -> Result<Judged> {
        let mut patterns: Vec<SegmentPattern> = segments
            .iter()
            .zip(flats)
            .enumerate()
            .map(|(id, (s, flat))| SegmentPattern::of(id, s, flat))
            .collect();
        let seams = sides(&patterns);
        let mut held = hold(&patterns, &seams, self.params, &self.holds)?;
        // per piece that took its prior, its new hold
        let mut new_hold: Vec<Option<Option<Pattern>>> = vec![None; held.len()];
        for (i, q) in prior.iter().enumerate().take(held.len()) {
            if let (Some(h), Some(q)) = (&held[i], q)
                && q.flaws() <= h.flaws()
                && q.distortion.edge_max < h.distortion.edge_max
            {
                new_hold[i] = Some(held[i].replace(q.clone()));
            }
        }
        // the seams measured on the held patterns, swapped in and back out
        let swap = |patterns: &mut [SegmentPattern], held: &mut [Option<Pattern>]| {
            for (p, h) in patterns.iter_mut().zip(held.iter_mut()) {
                if let Some(h) = h {
                    std::mem::swap(&mut p.pattern, h);
                }
            }
        };
        let tolerance = self.params.refine.seam_tolerance;
        loop {
            swap(&mut patterns, &mut held);
            let reports = measure(&patterns, &seams, 1.0);
            swap(&mut patterns, &mut held);
            let (mut seams_over, mut reverted) = (0, false);
            for (s, r) in seams.iter().zip(&reports) {
                if r.mismatch <= tolerance {
                    continue;
                }
                seams_over += 1;
                // of the sides on a prior, the one the prior moved most
                // from its new hold takes the new hold back
                let moved = |m: usize| -> Option<f64> {
                    let side = &s.sides[m];
                    let new = new_hold[side.piece].as_ref()?;
                    let was = new.as_ref().unwrap_or(&patterns[side.piece].pattern);
                    let now = held[side.piece].as_ref()?;
                    Some((side_length(&now.uv, side) - side_length(&was.uv, side)).abs())
                };
                let culprit = (0..2)
                    .filter_map(|m| Some((m, moved(m)?)))
                    .filter(|&(_, d)| d > 0.0)
                    .max_by(|a, b| a.1.total_cmp(&b.1))
                    .map(|(m, _)| m);
                if let Some(m) = culprit {
                    let p = s.sides[m].piece;
                    held[p] = new_hold[p].take().flatten();
                    reverted = true;
                }
            }
            if !reverted {
                return Ok(Judged { held, seams_over });
            }
        }
    }
}
