//! How well the two sides of every seam match (report.json `seams`): a
//! seam's sides are one 3D curve, flattened into two outlines (two pieces,
//! or the two lips of a dart or disk seam in one piece). Sewn, butted or
//! welded, they must have the same length as each other and as the curve.
use std::collections::HashMap;

use super::SegmentPattern;
use crate::flatten::frames::dist3;
use crate::report::{SeamKind, SeamReport};

/// Length in 2D and in 3D of outline edge `u → v` of `p`.
fn lengths(p: &SegmentPattern, u: u32, v: u32) -> (f64, f64) {
    let (a, b) = (p.pattern.uv[u as usize], p.pattern.uv[v as usize]);
    let l2 = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    let l3 = dist3(
        p.disk.mesh.positions[u as usize],
        p.disk.mesh.positions[v as usize],
    );
    (l2, l3)
}

/// Every seam between two pieces, then every dart and disk seam, with the
/// 2D length of each side (mm: `k` mm per input unit). A seam of a piece
/// with itself (a slit a cut left inside one piece) is measured as a disk
/// seam only when the disk maker made it; others are not listed.
pub fn measure(patterns: &[SegmentPattern], k: f64) -> Vec<SeamReport> {
    // (piece, piece across) → (2D, 3D) length of that side
    let mut sides: HashMap<(usize, usize), (f64, f64)> = HashMap::new();
    for p in patterns {
        for &(u, v, o) in &p.seams {
            let o = o as usize;
            if o != p.id {
                let (l2, l3) = lengths(p, u, v);
                let side = sides.entry((p.id, o)).or_default();
                side.0 += l2;
                side.1 += l3;
            }
        }
    }
    let mut pairs: Vec<(usize, usize)> = sides.keys().copied().filter(|(a, b)| a < b).collect();
    pairs.sort_unstable();
    let mut out: Vec<SeamReport> = pairs
        .into_iter()
        .filter_map(|(a, b)| {
            let (ab, ba) = (sides[&(a, b)], *sides.get(&(b, a))?);
            Some(SeamReport::new(
                SeamKind::Seam,
                vec![a, b],
                0.5 * (ab.1 + ba.1) * k,
                [ab.0 * k, ba.0 * k],
            ))
        })
        .collect();
    for p in patterns {
        for seam in &p.disk.seams {
            // the seam's edges as segment vertices, each way: one lip of
            // the slit runs along them forwards, the other backwards
            let mut lip: HashMap<(u32, u32), usize> = HashMap::new();
            for w in seam.vertices.windows(2) {
                lip.insert((w[0], w[1]), 0);
                lip.insert((w[1], w[0]), 1);
            }
            let outline = &p.pattern.outline;
            let mut side = [0.0f64; 2];
            for i in 0..outline.len() {
                let (u, v) = (outline[i], outline[(i + 1) % outline.len()]);
                let key = (p.disk.origin[u as usize], p.disk.origin[v as usize]);
                if let Some(&s) = lip.get(&key) {
                    side[s] += lengths(p, u, v).0;
                }
            }
            let kind = if seam.dart {
                SeamKind::Dart
            } else {
                SeamKind::DiskSeam
            };
            out.push(SeamReport::new(
                kind,
                vec![p.id],
                seam.length * k,
                side.map(|s| s * k),
            ));
        }
    }
    out
}
