//! The surface a job flattens: the scan itself, or the mid-surface of a
//! sheet of thickness t laid on it (`[pattern] thickness_mm`, `surface`,
//! `side`: [`crate::params::PatternParams`]).
//!
//! Why: a sheet bent onto a surface keeps the length of its neutral (mid)
//! layer; its inner face is compressed and its outer face stretched. Sheet
//! metal is unfolded along that layer (the K-factor of 0.5 in the thin-sheet
//! limit), and a bolus of 5–10 mm laid on skin is cut to the size of its mid
//! layer, not of the skin. So with `surface = "mid"` every vertex of the scan
//! moves by t/2 along its area-weighted vertex normal, away from the body,
//! before features, cuts and flattening: on a cylinder of radius r the
//! pattern's width becomes 2π(r + t/2).
//!
//! "Away from the body" per component ([`Side`]): a closed component is
//! oriented outward by the load stage (NOTES.md decision 1), so its normals
//! already point away. An open scan (a face, a limb, a panel) has no inside;
//! under `side = "auto"` its normals are taken to point away from the body
//! when, on the area-weighted average, they point away from the component's
//! centroid (Σ A_f n_f · (c_f − c) > 0), which holds for the convex-ish
//! scans a sheet is laid on; otherwise it is offset against its normals.
//! `side = "normals"` or `"against_normals"` overrides that for open scans.
//!
//! Where the scan curves more tightly than t/2 on the side the sheet lies
//! (a crease, an eye socket for a thick bolus), the offset folds: such
//! triangles are counted in the report and warned about.
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::geometry::Geometry;
use crate::mesh::Mesh;
use crate::topology::Topology;

/// Which surface is flattened.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Surface {
    /// The scanned surface itself.
    #[default]
    Scan,
    /// The mid-surface of a sheet of `thickness_mm` laid on the scan.
    Mid,
}

/// The side of an open scan a sheet lies on (closed ones: outside).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The side away from the component's centroid.
    #[default]
    Auto,
    /// The side its normals (face winding) point to.
    Normals,
    /// The side opposite its normals.
    AgainstNormals,
}

/// report.json `surface`: what was flattened, and how its area differs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SurfaceReport {
    pub flattened: Surface,
    pub thickness_mm: f64,
    /// The distance each vertex moved along its normal, mm.
    pub offset_mm: f64,
    /// Area of the scan and of the flattened surface, mm² (debris excluded).
    pub scan_area_mm2: f64,
    pub flattened_area_mm2: f64,
    /// flattened / scan − 1.
    pub area_change: f64,
    /// Open components offset against their normals.
    pub against_normals_components: usize,
    /// Triangles whose normal turned over in the offset: the sheet is
    /// thicker than the scan's radius of curvature there.
    pub folded_triangles: usize,
}

impl SurfaceReport {
    /// The report of a job that flattens the scan itself.
    pub fn scan(area_mm2: f64) -> Self {
        Self {
            flattened: Surface::Scan,
            thickness_mm: 0.0,
            offset_mm: 0.0,
            scan_area_mm2: area_mm2,
            flattened_area_mm2: area_mm2,
            area_change: 0.0,
            against_normals_components: 0,
            folded_triangles: 0,
        }
    }
}

/// Moves every vertex of `mesh` by `offset` (input units) along its vertex
/// normal, to the side [`Side`] says per component, and returns the moved
/// mesh's geometry with the report (`k` mm per input unit, `thickness_mm`
/// only for the report). The topology is unchanged by an offset.
pub fn offset_to_mid(
    mesh: &mut Mesh,
    topo: &Topology,
    geo: &Geometry,
    offset: f64,
    side: Side,
    k: f64,
    thickness_mm: f64,
) -> (Geometry, SurfaceReport) {
    let sign = component_signs(mesh, topo, geo, side);
    let mut vertex_component = vec![0u32; mesh.positions.len()];
    for (t, &c) in mesh.triangles.iter().zip(&topo.face_component) {
        t.iter().for_each(|&v| vertex_component[v as usize] = c);
    }
    for (v, p) in mesh.positions.iter_mut().enumerate() {
        let d = geo.vertex_normal[v] * (offset * sign[vertex_component[v] as usize]);
        *p = (Vector3::from(*p) + d).into();
    }
    let moved = Geometry::compute(mesh, topo);
    let folded_triangles = geo
        .face_normal
        .iter()
        .zip(&moved.face_normal)
        .filter(|(a, b)| a.dot(b) <= 0.0)
        .count();
    let (scan, mid) = (geo.area() * k * k, moved.area() * k * k);
    let report = SurfaceReport {
        flattened: Surface::Mid,
        thickness_mm,
        offset_mm: offset * k,
        scan_area_mm2: scan,
        flattened_area_mm2: mid,
        area_change: if scan > 0.0 { mid / scan - 1.0 } else { 0.0 },
        against_normals_components: sign.iter().filter(|&&s| s < 0.0).count(),
        folded_triangles,
    };
    (moved, report)
}

/// Per component, +1 to offset along the normals, −1 against them.
fn component_signs(mesh: &Mesh, topo: &Topology, geo: &Geometry, side: Side) -> Vec<f64> {
    let n = topo.components.len();
    let closed: Vec<bool> = topo
        .components
        .iter()
        .map(|c| c.boundary_loops == 0)
        .collect();
    let fixed = |c: usize| match side {
        _ if closed[c] => Some(1.0),
        Side::Normals => Some(1.0),
        Side::AgainstNormals => Some(-1.0),
        Side::Auto => None,
    };
    // area-weighted centroid per component, then Σ A n·(c_f − c)
    let mut area = vec![0.0; n];
    let mut centroid = vec![Vector3::zeros(); n];
    for (f, &c) in topo.face_component.iter().enumerate() {
        area[c as usize] += geo.face_area[f];
        centroid[c as usize] += geo.face_centroid[f] * geo.face_area[f];
    }
    let mut outward = vec![0.0; n];
    for (f, &c) in topo.face_component.iter().enumerate() {
        let c = c as usize;
        let centre = centroid[c] / area[c].max(f64::MIN_POSITIVE);
        outward[c] += geo.face_area[f] * geo.face_normal[f].dot(&(geo.face_centroid[f] - centre));
    }
    debug_assert_eq!(mesh.triangles.len(), topo.face_component.len());
    (0..n)
        .map(|c| fixed(c).unwrap_or(if outward[c] < 0.0 { -1.0 } else { 1.0 }))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::tests::vgroove;

    fn prepared(mesh: Mesh) -> (Mesh, Topology, Geometry) {
        let topo = Topology::build(&mesh);
        let geo = Geometry::compute(&mesh, &topo);
        (mesh, topo, geo)
    }

    /// A plane moves rigidly by the offset: area unchanged, nothing folds.
    #[test]
    fn a_plane_moves_by_the_offset_and_keeps_its_area() {
        let (mut mesh, topo, geo) = prepared(vgroove(6, 6, 0.0));
        let before = mesh.positions.clone();
        let (moved, r) = offset_to_mid(&mut mesh, &topo, &geo, 0.25, Side::Normals, 1.0, 0.5);
        for (a, b) in before.iter().zip(&mesh.positions) {
            let d = Vector3::from(*b) - Vector3::from(*a);
            assert!((d - geo.vertex_normal[0] * 0.25).norm() < 1e-12, "{d:?}");
        }
        assert!((moved.area() - geo.area()).abs() < 1e-9 * geo.area());
        assert_eq!(r.folded_triangles, 0);
        assert_eq!(r.offset_mm, 0.25);
    }

    /// A V-groove offset into its valley by more than it can take folds
    /// there; the report counts the folded triangles.
    #[test]
    fn an_offset_into_a_tight_groove_reports_folds() {
        // flanks at 63° to the plane (edges √5 long across), normals up:
        // the valley is on the normals' side, and its vertex, moving
        // straight up by 4, passes the next one along the flank
        // (4 · 2/√5 > √5)
        let (mut mesh, topo, geo) = prepared(vgroove(2, 4, 4.0));
        let (_, r) = offset_to_mid(&mut mesh, &topo, &geo, 4.0, Side::Normals, 1.0, 8.0);
        assert!(r.folded_triangles > 0, "{r:?}");
    }
}
