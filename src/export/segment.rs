//! One planned segment as the job folder shows it: its disk and pattern (the
//! exports' input) and its row of the report (the paper's table columns).
use std::collections::BTreeMap;

use crate::cut::Segment;
use crate::features;
use crate::flatten::{Disk, FlattenParams, Pattern};
use crate::geometry::Geometry;
use crate::refine::Flat;
use crate::report::SegmentReport;
use crate::topology::Topology;

/// One segment opened into a disk and flattened, with its own Σϖ and FLV.
pub struct SegmentPattern {
    pub id: usize,
    pub disk: Disk,
    pub pattern: Pattern,
    pub vertices: usize,
    pub edges: usize,
    pub triangles: usize,
    pub sum_omega: f64,
    pub neighbours: Vec<u32>,
    /// The cut seams on the pattern's outline, as edges of `disk.mesh`
    /// with the id of the segment across.
    pub seams: Vec<(u32, u32, u32)>,
}

impl SegmentPattern {
    /// Opens segment `id` ([`Segment`]) with its flattening into what the
    /// exports and the report need.
    pub fn of(id: usize, s: &Segment, flat: Flat) -> Self {
        let topo = Topology::build(&s.mesh);
        let geo = Geometry::compute(&s.mesh, &topo);
        let Flat { disk, pattern } = flat;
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
            vertices: s.mesh.vertex_count(),
            edges: topo.edges.len(),
            triangles: s.mesh.triangle_count(),
            sum_omega: features::sum_omega(&s.mesh, &topo, &geo),
            neighbours,
            seams,
            disk,
            pattern,
        }
    }

    /// The segment's row of `report.json`, with the `files` written for it.
    pub fn report(
        &self,
        files: BTreeMap<&'static str, String>,
        params: &FlattenParams,
    ) -> SegmentReport {
        SegmentReport {
            id: self.id,
            vertices: self.vertices,
            edges: self.edges,
            triangles: self.triangles,
            sum_omega: self.sum_omega,
            flv: features::flv(self.sum_omega),
            area_3d: self.pattern.area_3d,
            area_2d: self.pattern.area_2d,
            distortion: self.pattern.distortion,
            meets_target: self.pattern.meets_target(params),
            edge_max_excess: (self.pattern.distortion.edge_max - params.edge_max_target).max(0.0),
            neighbours: self.neighbours.clone(),
            disk_seams: self.disk.seams.iter().map(|s| s.length).collect(),
            darts: self.disk.seams.iter().filter(|s| s.dart).count(),
            arap_iterations: self.pattern.arap_iterations,
            start: self.pattern.start,
            files,
        }
    }
}
