//! One planned segment as the job folder shows it: its disk and pattern (the
//! exports' input) and its row of the report (the paper's table columns).
use std::collections::BTreeMap;

use crate::cut::Segment;
use crate::features;
use crate::flatten::Pattern;
use crate::params::RefineParams;
use crate::refine::Flat;
use crate::report::{PieceCounts, SegmentReport};
use crate::surgery::Disk;

/// One segment opened into a disk and flattened, with its own Σϖ and FLV.
pub struct SegmentPattern {
    pub id: usize,
    pub disk: Disk,
    pub pattern: Pattern,
    /// Counts and Σϖ of the disk, the mesh of the segment's OBJ.
    pub vertices: usize,
    pub edges: usize,
    pub triangles: usize,
    pub sum_omega: f64,
    /// The same of the segment as cut, before disk seams and darts.
    pub piece: PieceCounts,
    pub neighbours: Vec<u32>,
    /// The cut seams on the pattern's outline, as edges of `disk.mesh`
    /// with the id of the segment across.
    pub seams: Vec<(u32, u32, u32)>,
}

impl SegmentPattern {
    /// Opens segment `id` ([`Segment`]) with its flattening into what the
    /// exports and the report need.
    pub fn of(id: usize, s: &Segment, flat: Flat) -> Self {
        let piece = PieceCounts::of(&s.mesh);
        let Flat { disk, pattern } = flat;
        let counts = if disk.seams.is_empty() {
            piece.clone()
        } else {
            PieceCounts::of(&disk.mesh)
        };
        let across: std::collections::HashMap<(u32, u32), u32> =
            s.seam_edges.iter().map(|&(a, b, o)| ((a, b), o)).collect();
        let outline = &pattern.outline;
        let seams = (0..outline.len())
            .filter_map(|i| {
                let (u, v) = (outline[i], outline[(i + 1) % outline.len()]);
                let key = (disk.origin[u as usize], disk.origin[v as usize]);
                across.get(&key).map(|&o| (u, v, o))
            })
            .collect();
        let mut neighbours: Vec<u32> = s.seam_edges.iter().map(|e| e.2).collect();
        neighbours.sort_unstable();
        neighbours.dedup();
        Self {
            id,
            vertices: counts.vertices,
            edges: counts.edges,
            triangles: counts.triangles,
            sum_omega: counts.sum_omega,
            piece,
            neighbours,
            seams,
            disk,
            pattern,
        }
    }

    /// The segment's entry of the report, lengths in mm (`k` mm per unit).
    pub fn report(
        &self,
        files: BTreeMap<&'static str, String>,
        params: &RefineParams,
        k: f64,
    ) -> SegmentReport {
        SegmentReport {
            id: self.id,
            vertices: self.vertices,
            edges: self.edges,
            triangles: self.triangles,
            sum_omega: self.sum_omega,
            flv: features::flv(self.sum_omega),
            piece: self.piece.clone(),
            area_3d: self.pattern.area_3d * k * k,
            area_2d: self.pattern.area_2d * k * k,
            distortion: self.pattern.distortion,
            meets_target: params.meets_target(&self.pattern),
            edge_max_excess: (self.pattern.distortion.edge_max - params.edge_max_target).max(0.0),
            neighbours: self.neighbours.clone(),
            disk_seams: self.disk.seams.iter().map(|s| s.length * k).collect(),
            darts: self.disk.seams.iter().filter(|s| s.dart).count(),
            arap_iterations: self.pattern.arap_iterations,
            start: self.pattern.start,
            files,
        }
    }
}
