//! Cutting the shared real meshes: the face scans must come apart into
//! segments that are each more flattenable than the whole; closed meshes are
//! cut along loops or refused with a reason; never a broken segment.

use crate::support::cut_check::{check, sum_omega};
use flatcut::cut::CutParams;
use flatcut::features;
use flatcut::testing::{Segmentation, segment};
use flatcut::topology::Topology;

struct Run {
    loaded: flatcut::load::Loaded,
    seg: Segmentation,
    whole_sum_omega: f64,
}

fn run(path: std::path::PathBuf, params: &CutParams) -> Run {
    let loaded = crate::support::loaded(&path);
    let f = crate::support::features_of(&loaded);
    let seg = segment(&loaded.mesh, &loaded.topo, &f.feature, params);
    check(&loaded.mesh, &seg, params.min_angle_deg);
    Run {
        whole_sum_omega: f.sum_omega,
        loaded,
        seg,
    }
}

/// The paper's Table 1 for one model: V, E, F, Σϖ, FLV of the whole and of
/// every segment.
fn table(name: &str, r: &Run) -> String {
    let row = |label: String, m: &flatcut::mesh::Mesh, s: f64| {
        let t = Topology::build(m);
        format!(
            "| {name} {label} | {} | {} | {} | {:.4} | {:.4e} |\n",
            m.positions.len(),
            t.edges.len(),
            m.triangles.len(),
            s,
            features::flv(s)
        )
    };
    let mut out = row("whole".into(), &r.loaded.mesh, r.whole_sum_omega);
    for (i, s) in r.seg.segments.iter().enumerate() {
        out += &row(format!("segment {i}"), &s.mesh, sum_omega(&s.mesh));
    }
    out
}

fn face_scan(name: &str) {
    let path = shared_mesh!(name);
    let r = run(path, &CutParams::default());
    eprintln!("{}", table(name, &r));
    eprintln!(
        "cuts: {:?}",
        r.seg
            .cuts
            .iter()
            .map(|c| (c.cluster_size, c.points.len(), c.length))
            .collect::<Vec<_>>()
    );
    eprintln!("refused: {:#?}", r.seg.refused);
    assert!(r.seg.segments.len() >= 2, "{name}: {:?}", r.seg.refused);
    let whole_flv = features::flv(r.whole_sum_omega);
    let mut total = 0.0;
    for (i, s) in r.seg.segments.iter().enumerate() {
        let so = sum_omega(&s.mesh);
        total += so;
        assert!(
            features::flv(so) > whole_flv,
            "{name} segment {i}: FLV not above the whole's"
        );
    }
    assert!(total <= r.whole_sum_omega * (1.0 + 1e-12));
}

#[test]
fn head_is_cut_into_more_flattenable_segments() {
    face_scan("head.off");
}

#[test]
fn holes_is_cut_into_more_flattenable_segments() {
    face_scan("holes.off");
}

#[test]
fn mannequin_devil_is_cut_into_more_flattenable_segments() {
    face_scan("mannequin-devil.off");
}

fn closed(name: &str) {
    let path = shared_mesh!(name);
    let r = run(path, &CutParams::default());
    eprintln!("{}", table(name, &r));
    eprintln!("refused: {:#?}", r.seg.refused);
    if let Some(first) = r.seg.cuts.first() {
        assert!(
            first.closed,
            "{name}: the first cut of a closed mesh is a loop"
        );
    }
    assert!(r.seg.segments.len() > 1 || !r.seg.refused.is_empty());
}

#[test]
fn fandisk_is_cut_along_loops_or_refused() {
    closed("fandisk.off");
}

#[test]
fn elephant_is_cut_along_loops_or_refused() {
    closed("elephant.off");
}
