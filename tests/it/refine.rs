//! The refinement beyond the paper, on surfaces whose answer is known by
//! hand: a cone (developable everywhere but its apex: one dart to the apex
//! makes it flatten exactly), a sphere cap (nowhere developable: cuts and
//! darts lower its distortion, each change is kept only if it helps), and
//! a plane (nothing to refine).
use std::f64::consts::PI;

use flatcut::export::SegmentPattern;
use flatcut::export::seams::{Held, measure, sides};
use flatcut::flatten::{FlattenParams, Memo, Pattern, flatten};
use flatcut::mesh::Mesh;
use flatcut::params::RefineParams;
use flatcut::pipeline::JobParams;
use flatcut::refine::{Badness, Judge, Plan, Refusal};
use flatcut::surgery::{dart, make_disk};
use flatcut::topology::Topology;

use crate::support::{grid, polar, target};

/// `refine::plan` judging segmentations as the pipeline does.
fn plan(
    m: &Mesh,
    topo: &Topology,
    feature: &[bool],
    params: &JobParams,
) -> flatcut::error::Result<Plan> {
    flatcut::refine::plan(m, topo, feature, params, &Held::new(params))
}

/// [`plan`] of the shared mesh at `path` at `max_segments`, with its
/// parameters.
fn plan_shared(path: &std::path::Path, max_segments: usize) -> (Plan, JobParams) {
    let mut params = JobParams::default();
    params.cut.max_segments = max_segments;
    (plan_shared_with(path, &params), params)
}

/// The plan of a shared mesh under `params`.
fn plan_shared_with(path: &std::path::Path, params: &JobParams) -> Plan {
    let loaded = crate::support::loaded(path);
    let f = crate::support::features_of(&loaded);
    plan(&loaded.mesh, &loaded.topo, &f.feature, params).unwrap()
}

/// A plan's patterns as published (the held ones it carries, else its
/// seams held now): the seams and darts over `seam_tolerance`, measured
/// here on those patterns, and the patterns' badness.
fn published(p: &Plan, params: &JobParams) -> (usize, Badness) {
    let held = p.held.clone().unwrap_or_else(|| {
        Held::new(params)
            .held(&p.segments, p.flats.clone(), &[])
            .unwrap()
            .held
    });
    let patterns = as_published(p, held);
    let over = measure(&patterns, &sides(&patterns), 1.0)
        .iter()
        .filter(|s| s.mismatch > params.refine.seam_tolerance)
        .count();
    (over, Badness::worst(patterns.iter().map(|s| &s.pattern)))
}

/// Whether a job as [`published`] (seams over the tolerance, badness) is
/// no worse than another: no more flaws or seams over the tolerance, and
/// no higher `edge_max` unless fewer (one that removes a flip or an
/// overlap, or a seam that cannot be sewn, may raise it).
fn no_worse((seams_now, now): (usize, Badness), (seams_was, was): (usize, Badness)) -> bool {
    (now.flaws, seams_now) < (was.flaws, seams_was)
        || ((now.flaws, seams_now) == (was.flaws, seams_was) && now.edge_max <= was.edge_max)
}

/// The plan's segments with `held` in place of their patterns where held.
fn as_published(p: &Plan, held: Vec<Option<Pattern>>) -> Vec<SegmentPattern> {
    p.segments
        .iter()
        .zip(p.flats.clone())
        .zip(held)
        .enumerate()
        .map(|(id, ((s, mut flat), h))| {
            if let Some(h) = h {
                flat.pattern = h;
            }
            SegmentPattern::of(id, s, flat)
        })
        .collect()
}

/// A cone of half-angle `alpha` with its apex as vertex 0, slant length 1.
/// Every quad between two rulings is planar (two rulings through the apex
/// span a plane), so the mesh is developable except at the apex.
fn cone(alpha: f64) -> Mesh {
    polar(12, 48, |s, a| {
        let (rad, h) = (s * alpha.sin(), s * alpha.cos());
        [rad * a.cos(), rad * a.sin(), -h]
    })
}

fn sphere_cap() -> Mesh {
    polar(16, 64, |s, a| {
        let t = s * PI / 3.0;
        [t.sin() * a.cos(), t.sin() * a.sin(), t.cos()]
    })
}

#[test]
fn a_dart_to_the_apex_flattens_a_cone_exactly() {
    let m = cone(PI / 6.0);
    let params = FlattenParams::default();
    let whole = flatten(&m, &params, target()).unwrap().distortion;
    assert!(
        whole.edge_max > target(),
        "the apex's angle defect 2π(1 − sin α) = π must distort: {whole:?}"
    );
    let disk = make_disk(&m).unwrap();
    let darted = dart(&disk, 0).unwrap();
    assert_eq!(darted.seams.len(), 1);
    assert!(darted.seams[0].dart);
    // the slit runs along a ruling, from the apex to the rim: length 1
    assert!(
        (darted.seams[0].length - 1.0).abs() < 1e-9,
        "{:?}",
        darted.seams[0]
    );
    let d = flatten(&darted.mesh, &params, target()).unwrap().distortion;
    assert!(
        d.edge_max < 1e-6,
        "a cone opened along a ruling is developable: {d:?}"
    );
    assert_eq!((d.flipped, d.overlaps), (0, 0));
    // every new vertex copies a vertex of the segment
    let n = m.vertex_count() as u32;
    assert!(darted.origin.iter().all(|&o| o < n));
    assert_eq!(darted.mesh.vertex_count(), m.vertex_count() + 12);
}

/// A saddle cone over the wave `z = h cos 2θ`, its apex vertex 0, as
/// [`cone`] developable everywhere but its apex, whose angle sum exceeds
/// 2π (the angles between consecutive rulings add up to more than a turn
/// where the rulings rise and fall): no dart can relieve it, its slit's
/// sides would have to overlap.
fn saddle_cone(h: f64) -> Mesh {
    polar(12, 48, |s, a| {
        [s * a.cos(), s * a.sin(), s * h * (2.0 * a).cos()]
    })
}

#[test]
fn an_apex_split_puts_a_saddles_apex_on_the_seam_and_both_halves_flatten_exactly() {
    let m = saddle_cone(0.6);
    let params = JobParams::default();
    let split = flatcut::testing::apex_split(&m, &params)
        .unwrap()
        .expect("the saddle's apex gives an apex split");
    let (whole, apex, parts) = (split.whole, split.apex, split.parts);
    assert!(
        whole.distortion.edge_max > target(),
        "the apex's angle excess must distort the whole: {:?}",
        whole.distortion
    );
    assert_eq!(apex, 0, "the apex is the vertex of largest |angle defect|");
    assert_eq!(parts.len(), 2);
    for (points, pattern) in &parts {
        assert!(
            points.contains(&0),
            "both halves hold the apex, on their seam"
        );
        let d = &pattern.distortion;
        assert!(
            d.edge_max < 1e-3 && d.edge_max < 0.05 * whole.distortion.edge_max,
            "a half of a saddle cone with its apex on the outline is developable: {d:?} against {:?} whole",
            whole.distortion
        );
        assert_eq!((d.flipped, d.overlaps), (0, 0));
    }
}

#[test]
fn a_dart_needs_an_interior_apex() {
    let m = cone(PI / 6.0);
    let disk = make_disk(&m).unwrap();
    let rim = m.vertex_count() as u32 - 1;
    assert!(dart(&disk, rim).is_err());
    assert!(dart(&disk, 99_999).is_err());
}

#[test]
fn the_plan_darts_a_cone_instead_of_cutting_it_apart() {
    let m = cone(PI / 6.0);
    let topo = Topology::build(&m);
    let params = JobParams::default();
    let p = plan(&m, &topo, &vec![false; m.vertex_count()], &params).unwrap();
    assert_eq!(p.segments.len(), 1, "{:?}", p.refused);
    let flat = &p.flats[0];
    assert!(flat.disk.seams.iter().any(|s| s.dart));
    assert!(
        params.refine.meets_target(&flat.pattern),
        "{:?}",
        flat.pattern.distortion
    );
}

#[test]
fn refinement_lowers_a_sphere_caps_distortion_and_keeps_its_area() {
    let m = sphere_cap();
    let topo = Topology::build(&m);
    let params = JobParams::default();
    let uncut = flatten(&m, &params.flatten, target()).unwrap();
    let before = Badness::of(&uncut);
    let p = plan(&m, &topo, &vec![false; m.vertex_count()], &params).unwrap();
    let after = Badness::worst(p.flats.iter().map(|f| &f.pattern));
    assert!(
        after.improves_on(before, &params.refine),
        "{after} against {before} uncut; {:?}",
        p.refused
    );
    assert!(p.segments.len() <= params.cut.max_segments);
    assert_eq!(p.segments.len(), p.flats.len());
    let area: f64 = p.flats.iter().map(|f| f.pattern.area_3d).sum();
    assert!((area - uncut.area_3d).abs() < 1e-9 * uncut.area_3d);
    // every segment still missing the target is named, with its edge_max
    for (i, f) in p.flats.iter().enumerate() {
        if !params.refine.meets_target(&f.pattern) {
            assert!(
                p.refused.iter().any(|r| matches!(r,
                    Refusal::MissesTarget { segment, edge_max, .. }
                        if *segment == i && *edge_max == f.pattern.distortion.edge_max)),
                "segment {i} not in {:?}",
                p.refused
            );
        }
    }
}

#[test]
fn a_plane_is_not_refined() {
    let m = polar(6, 24, |s, a| [s * a.cos(), s * a.sin(), 0.0]);
    let topo = Topology::build(&m);
    let p = plan(
        &m,
        &topo,
        &vec![true; m.vertex_count()],
        &JobParams::default(),
    )
    .unwrap();
    assert_eq!(p.segments.len(), 1);
    assert!(p.cuts.is_empty());
    assert!(p.flats[0].disk.seams.is_empty());
    assert!(p.refused.iter().any(|r| matches!(r, Refusal::Uncut { .. })));
}

/// A surface of as many components as `max_segments` whose uncut patterns
/// meet the target: the segmentation climbing beside it is stopped as
/// needless, perhaps before it flattened its pieces, and the plan is the
/// uncut one. (Its budget was then checked on pieces with no pattern: a
/// panic in most runs of a flat grid at `--max-segments 1`, depending on
/// which side of the race came first, so the plan is made many times.)
#[test]
fn a_segmentation_stopped_as_needless_is_not_judged_on_pieces_it_did_not_flatten() {
    let m = grid(10, 10, |u, v| [100.0 * u, 100.0 * v, 0.0]);
    let topo = Topology::build(&m);
    let mut params = JobParams::default();
    params.cut.max_segments = 1;
    for _ in 0..40 {
        let p = plan(&m, &topo, &vec![true; m.vertex_count()], &params).unwrap();
        assert_eq!(p.segments.len(), 1);
        assert!(p.refused.iter().any(|r| matches!(r, Refusal::Uncut { .. })));
    }
}

#[test]
fn badness_orders_flaws_before_distortion() {
    let b = |flaws, edge_max, edge_rms| Badness {
        flaws,
        edge_max,
        edge_rms,
    };
    let p = RefineParams {
        min_gain: 0.1,
        edge_max_target: 0.02,
        ..RefineParams::default()
    };
    // fewer flaws win whatever the figures
    assert!(b(0, 0.5, 0.2).improves_on(b(1, 0.1, 0.01), &p));
    assert!(!b(1, 0.1, 0.01).improves_on(b(0, 0.5, 0.2), &p));
    // edge_max lower by the gain, edge_rms not higher
    assert!(b(0, 0.089, 0.01).improves_on(b(0, 0.1, 0.01), &p));
    assert!(!b(0, 0.091, 0.01).improves_on(b(0, 0.1, 0.01), &p));
    assert!(!b(0, 0.05, 0.011).improves_on(b(0, 0.1, 0.01), &p));
    // the pooled edge_rms lower by the gain, even with a worse edge_max,
    // while it is above the target...
    assert!(b(0, 2.0, 0.089).improves_on(b(0, 1.0, 0.1), &p));
    assert!(!b(0, 2.0, 0.091).improves_on(b(0, 1.0, 0.1), &p));
    // ...but not once it is within it
    assert!(!b(0, 0.2, 0.0089).improves_on(b(0, 0.1, 0.01), &p));
}

#[test]
fn a_pattern_split_halves_a_flat_disk_along_its_level() {
    // a flat unit disk, split along x = 0: two mirror halves of equal area,
    // the cut a diameter (length 2)
    let m = polar(8, 32, |s, a| [s * a.cos(), s * a.sin(), 0.0]);
    let topo = Topology::build(&m);
    let params = JobParams::default();
    let mut seg = flatcut::cut::Segmenter::new(&m, &topo, &params.cut);
    let x: Vec<f64> = m.positions.iter().map(|p| p[0]).collect();
    let proposal = seg
        .propose_split(0, &x, 0.0, params.cut.min_share(), 0)
        .unwrap();
    let parts = proposal.parts();
    assert_eq!(parts.len(), 2);
    let whole = flatcut::cut::area(&m);
    let halves: Vec<f64> = parts.iter().map(|p| flatcut::cut::area(&p.mesh)).collect();
    assert!((halves[0] - halves[1]).abs() < 1e-12 * whole, "{halves:?}");
    assert!((halves[0] + halves[1] - whole).abs() < 1e-12 * whole);
    for p in parts {
        assert!(
            p.mesh.positions.iter().all(|q| q[0] >= -1e-12)
                || p.mesh.positions.iter().all(|q| q[0] <= 1e-12)
        );
    }
    let line = seg.apply(proposal);
    assert!((line.length - 2.0).abs() < 1e-12, "{}", line.length);
    // a level outside the piece is refused with the reason
    assert!(matches!(
        seg.propose_split(
            0,
            &vec![5.0; seg.pieces()[0].mesh.vertex_count()],
            0.0,
            params.cut.min_share(),
            1
        ),
        Err(flatcut::cut::CutProblem::LevelMisses { .. })
    ));
}

/// A split takes the whole level set: on the unit square, `|x − ½| − 0.24`
/// crosses zero along two lines (x = 0.26 and x = 0.74, inside the grid's
/// cells), and a small island where the value is raised round the centre
/// adds a loop of its own. The cut runs along both lines (three strips of
/// 0.26, 0.48, 0.26 of the area); the island, under `min_area_share`, is
/// left joined to its strip. Given a smaller `min_share` (as refinement
/// gives an unusable piece's split), the island is cut out of the middle
/// strip too.
#[test]
fn a_split_takes_the_whole_level_set_and_leaves_islands_joined() {
    let m = grid(40, 40, |u, v| [u, v, 0.0]);
    let topo = Topology::build(&m);
    let params = JobParams::default();
    let mut seg = flatcut::cut::Segmenter::new(&m, &topo, &params.cut);
    // values per vertex of the piece (numbered as the segmenter numbers it)
    let phi: Vec<f64> = seg.pieces()[0]
        .mesh
        .positions
        .iter()
        .map(|p| {
            let island = (p[0] - 0.5).hypot(p[1] - 0.5) < 0.04;
            if island {
                1.0
            } else {
                (p[0] - 0.5).abs() - 0.24
            }
        })
        .collect();
    let shares_of = |proposal: &flatcut::cut::Proposal| {
        let mut shares: Vec<f64> = proposal
            .parts()
            .iter()
            .map(|p| flatcut::cut::area(&p.mesh))
            .collect();
        shares.sort_by(f64::total_cmp);
        shares
    };
    let island = seg.propose_split(0, &phi, 0.0, 1e-3, 0).unwrap();
    let shares = shares_of(&island);
    assert_eq!(shares.len(), 4, "{shares:?}");
    // the island, cut out of the middle strip: under the default minimum
    assert!(
        shares[0] > 1e-3 && shares[0] < params.cut.min_share(),
        "{shares:?}"
    );
    assert!((shares[1] - 0.26).abs() < 1e-9 && (shares[2] - 0.26).abs() < 1e-9);
    assert!((shares[0] + shares[3] - 0.48).abs() < 1e-9, "{shares:?}");
    let proposal = seg
        .propose_split(0, &phi, 0.0, params.cut.min_share(), 0)
        .unwrap();
    let shares = shares_of(&proposal);
    assert_eq!(shares.len(), 3, "{shares:?}");
    for (got, want) in shares.iter().zip([0.26, 0.26, 0.48]) {
        assert!((got - want).abs() < 1e-9, "{shares:?}");
    }
    let line = seg.apply(proposal);
    assert_eq!(line.strands.len(), 2, "{:?}", line.strands);
    assert!((line.length - 2.0).abs() < 1e-9, "{}", line.length);
}

/// `[cut] method`: the feature-blind baseline makes exactly `max_segments`
/// pieces of a sphere cap (its 2-means halves always separate a cap), all
/// by blind splits; the paper's cuts alone are only feature cuts, and a
/// plane given to either is cut even though it flattens uncut.
#[test]
fn the_blind_and_paper_methods_make_only_their_own_cuts() {
    use flatcut::cut::{CutKind, Method};
    let m = sphere_cap();
    let topo = Topology::build(&m);
    let mut params = JobParams::default();
    params.cut.method = Method::Blind;
    params.cut.max_segments = 5;
    let p = plan(&m, &topo, &vec![false; m.vertex_count()], &params).unwrap();
    assert_eq!(p.segments.len(), 5, "{:?}", p.refused);
    assert_eq!(p.cuts.len(), 4);
    assert!(p.cuts.iter().all(|c| c.kind == CutKind::Blind));
    let area: f64 = p.flats.iter().map(|f| f.pattern.area_3d).sum();
    let whole = flatten(&m, &params.flatten, target()).unwrap().area_3d;
    assert!((area - whole).abs() < 1e-9 * whole);

    let plane = polar(6, 24, |s, a| [s * a.cos(), s * a.sin(), 0.0]);
    let topo = Topology::build(&plane);
    let p = plan(&plane, &topo, &vec![false; plane.vertex_count()], &params).unwrap();
    assert_eq!(
        p.segments.len(),
        5,
        "the baseline does not look at the patterns"
    );

    params.cut.method = Method::Paper;
    let m = sphere_cap();
    let topo = Topology::build(&m);
    let feature: Vec<bool> = m.positions.iter().map(|p| p[0].abs() < 0.05).collect();
    let p = plan(&m, &topo, &feature, &params).unwrap();
    assert!(!p.cuts.is_empty(), "{:?}", p.refused);
    assert!(
        p.cuts.iter().all(|c| c.kind == CutKind::Feature),
        "{:?}",
        p.cuts
    );
    assert!(!p.refused.iter().any(|r| matches!(r, Refusal::Uncut { .. })));
}

/// A pattern that folds cannot be cut from one sheet, so a folded piece is
/// split even beyond `max_segments`: a sphere with a small hole (a disk that
/// LSCM + ARAP cannot lay flat without folding), with the injective
/// fallback off and a budget of one piece, comes out in several pieces,
/// better than uncut.
#[test]
fn a_folded_piece_is_split_beyond_the_piece_budget() {
    let m = polar(24, 64, |s, a| {
        let t = s * 0.93 * PI;
        [t.sin() * a.cos(), t.sin() * a.sin(), t.cos()]
    });
    let topo = Topology::build(&m);
    let mut params = JobParams::default();
    params.cut.max_segments = 1;
    params.flatten.fallback_max_triangles = 0;
    let uncut = flatten(&m, &params.flatten, target()).unwrap();
    assert!(
        uncut.flaws() > 0,
        "the test needs a folded start: {:?}",
        uncut.distortion
    );
    let p = plan(&m, &topo, &vec![false; m.vertex_count()], &params).unwrap();
    assert!(p.segments.len() > 1, "{:?}", p.refused);
    let after = Badness::worst(p.flats.iter().map(|f| &f.pattern));
    assert!(
        after.improves_on(Badness::of(&uncut), &params.refine),
        "{after}"
    );
}

/// A piece whose `edge_p99` is above `[refine] unusable_edge_p99` is split
/// beyond `max_segments`, and the worst `edge_max` does not rise for it;
/// below that bound the budget holds (darts only). A sphere cap of 60°
/// flattens uncut with `edge_p99` well above 0.005 and far below 0.5.
#[test]
fn an_unusable_piece_is_split_beyond_the_budget_without_raising_the_worst_edge() {
    let m = sphere_cap();
    let topo = Topology::build(&m);
    let mut params = JobParams::default();
    params.cut.max_segments = 1;
    let uncut = flatten(&m, &params.flatten, target()).unwrap();
    let p99 = uncut.distortion.edge_p99;
    assert!(p99 > 0.005 && p99 < 0.5, "{:?}", uncut.distortion);
    let none = vec![false; m.vertex_count()];
    let kept = plan(&m, &topo, &none, &params).unwrap();
    assert_eq!(kept.segments.len(), 1, "{:?}", kept.refused);

    params.refine.unusable_edge_p99 = 0.005;
    let split = plan(&m, &topo, &none, &params).unwrap();
    assert!(split.segments.len() > 1, "{:?}", split.refused);
    let worst = Badness::worst(split.flats.iter().map(|f| &f.pattern));
    let one = Badness::worst(kept.flats.iter().map(|f| &f.pattern));
    assert!(worst.edge_max <= one.edge_max, "{worst} against {one}");
    assert!(
        worst.improves_on(one, &params.refine),
        "{worst} against {one}"
    );
}

/// A piece usable as flattened but not once its seams are held is split
/// beyond the budget, like one unusable as flattened: refinement judges
/// the pattern before the hold and would leave it (elephant's piece 9
/// flattened under `unusable_edge_p99` and was held at `edge_p99` 0.533,
/// and the job was defective). A 60° sphere cap in two pieces: with the
/// bound between a piece's `edge_p99` as flattened and as held, the plan
/// splits beyond the two, and no published piece is over the bound.
/// (With the minimax descent off: on this cap it takes the held
/// `edge_p99` below the flattened one, so the case would not arise; it
/// still does where the descent is not kept, as on a pattern that folds.)
#[test]
fn a_piece_unusable_only_once_held_is_split_beyond_the_budget() {
    let m = sphere_cap();
    let topo = Topology::build(&m);
    let none = vec![false; m.vertex_count()];
    let mut params = JobParams::default();
    params.cut.max_segments = 2;
    params.flatten.minimax_iterations = 0;
    let two = plan(&m, &topo, &none, &params).unwrap();
    assert_eq!(two.segments.len(), 2, "{:?}", two.refused);
    let held = two
        .held
        .clone()
        .expect("a cut plan carries its held patterns");
    let (flat, held) = two
        .flats
        .iter()
        .zip(&held)
        .filter_map(|(f, h)| {
            Some((
                f.pattern.distortion.edge_p99,
                h.as_ref()?.distortion.edge_p99,
            ))
        })
        .max_by(|a, b| (a.1 - a.0).total_cmp(&(b.1 - b.0)))
        .expect("a held piece");
    assert!(held > flat, "the hold lifts edge_p99: {flat} -> {held}");
    params.refine.unusable_edge_p99 = 0.5 * (flat + held);

    let split = plan(&m, &topo, &none, &params).unwrap();
    assert!(split.segments.len() > 2, "{:?}", split.refused);
    let published = split.held.clone().expect("held patterns");
    for s in as_published(&split, published) {
        assert!(
            !params.refine.unusable(&s.pattern),
            "segment {}: {:?} over {}",
            s.id,
            s.pattern.distortion,
            params.refine.unusable_edge_p99
        );
    }
}

/// Pieces split beyond `max_segments` are kept only where the job as
/// published (seams held) is better for them: on mannequin-devil at the
/// default they were made before the hold, judged on unheld patterns, and
/// the job ended at 10 pieces with a worst `edge_max` of 2.83 where it
/// had 2.30 in the 8 pieces of `extra_segments = 0` ([`no_worse`]).
#[test]
fn pieces_beyond_the_budget_never_make_the_published_job_worse() {
    let loaded = crate::support::loaded(&shared_mesh!("mannequin-devil.off"));
    let f = crate::support::features_of(&loaded);
    let plan_of = |extra_segments| {
        let mut params = JobParams::default();
        params.refine.extra_segments = extra_segments;
        let p = plan(&loaded.mesh, &loaded.topo, &f.feature, &params).unwrap();
        published(&p, &params)
    };
    let default = JobParams::default().refine.extra_segments;
    assert!(default > 0);
    let ((seams_now, now), (seams_was, was)) = (plan_of(default), plan_of(0));
    assert!(
        no_worse((seams_now, now), (seams_was, was)),
        "extra_segments {default}: {now}, {seams_now} seams over, against {was}, {seams_was} without"
    );
}

/// On mannequin-devil at `max_segments` 16, against 8:
/// - refinement never ends above the worst `edge_max` of the
///   segmentation it refines: a change may raise the job's worst on the
///   way (an excursion), and is undone with all that followed if
///   refinement ends above where it was (a worst-region cut took the
///   worst piece from 3.59 to 6.78, and the plan used to end at 6.78,
///   above the paper's cuts' 5.10). The plan at 16 is the one at 8 (as it
///   is, or refined further: the paper's clusters left uncut at 8 refused
///   as such) or the job worked out anew at 16, and no worse than the
///   paper's cuts it started from;
/// - doubling `max_segments` does not raise the worst `edge_max` of the
///   patterns published (their seams held): the plan at 8, the same
///   refined further and the job worked out anew at 16 are weighed so,
///   and the lowest kept. Worked out at 16 alone, the job took another
///   path and ended at 3.32 against 2.83 at 8. No more flaws or seams
///   over the tolerance than at 8, and no higher `edge_max` unless fewer.
///   The plan's held patterns are the ones the hold gives (the pipeline
///   publishes them without holding again).
#[test]
fn sixteen_pieces_are_no_worse_than_eight_nor_than_the_paper_cuts_refined() {
    use flatcut::cut::{BASE_SEGMENTS, CutProblem, Method};
    let loaded = crate::support::loaded(&shared_mesh!("mannequin-devil.off"));
    let f = crate::support::features_of(&loaded);
    let params_of = |method, max_segments| {
        let mut params = JobParams::default();
        params.cut.method = method;
        params.cut.max_segments = max_segments;
        params
    };
    let plan_of =
        |params: &JobParams| plan(&loaded.mesh, &loaded.topo, &f.feature, params).unwrap();
    let unheld = |p: &Plan| Badness::worst(p.flats.iter().map(|f| &f.pattern));
    let (at_8, at_16) = (
        params_of(Method::Refined, 8),
        params_of(Method::Refined, 16),
    );
    let (eight, sixteen) = (plan_of(&at_8), plan_of(&at_16));

    let from_8 = sixteen.refused.iter().any(|r| {
        matches!(r, Refusal::Cluster(c) if c.problem == CutProblem::PaperBudget { pieces: BASE_SEGMENTS, max_segments: 16 })
    });
    let paper = unheld(&plan_of(&params_of(
        Method::Paper,
        if from_8 { BASE_SEGMENTS } else { 16 },
    )));
    let refined = unheld(&sixteen);
    assert!(
        refined.flaws <= paper.flaws && refined.edge_max <= paper.edge_max,
        "refined {refined} against the paper's cuts {paper} (from 8: {from_8})"
    );

    let ((seams_was, was), (seams_now, now)) =
        (published(&eight, &at_8), published(&sixteen, &at_16));
    assert!(
        no_worse((seams_now, now), (seams_was, was)),
        "max_segments 16: {now}, {seams_now} seams over, against {was}, {seams_was} at 8"
    );
}

/// A plan that keeps a lower rung's segmentation says so and why: on
/// elephant at 32 every 32-piece segmentation was worse once held
/// (0.709 against 0.517), and the 16 pieces below were kept. Its
/// refusals name the job's budget, not the rung's (it read
/// `max_segments = 16 reached` at 32), and each kept segmentation is no
/// worse than the two it was weighed against.
#[test]
fn a_plan_kept_from_a_lower_rung_names_the_jobs_budget() {
    let (p, _) = plan_shared(&shared_mesh!("elephant.off"), 32);
    for r in &p.refused {
        match r {
            Refusal::RefinementBudget { max_segments } => assert_eq!(*max_segments, 32, "{r}"),
            Refusal::LargerBudgetWorse {
                kept,
                refined_further,
                anew,
                other_rule,
                pieces,
                ..
            } => {
                assert!(
                    kept <= refined_further && kept <= anew && kept <= other_rule,
                    "{r}"
                );
                assert!(*pieces <= p.segments.len(), "{r}");
            }
            _ => {}
        }
    }
}

/// A rung also refines the one below further by the eager split rule
/// (`SplitRule::Eager`: a smaller gain, or half the piece's area brought
/// within the target, makes a split worth its seam): holes' worst piece at
/// 16 is stuck, every split of it refused for gaining too little, and only
/// that rule goes past it, so at 32 the job is strictly better as
/// published, not merely no worse.
#[test]
fn a_rung_goes_past_a_piece_stuck_below_by_the_area_its_splits_bring_within() {
    let (at16, params) = plan_shared(&shared_mesh!("holes.off"), 16);
    let (at32, _) = plan_shared(&shared_mesh!("holes.off"), 32);
    let ((seams16, was), (seams32, now)) = (published(&at16, &params), published(&at32, &params));
    assert_eq!((seams16, seams32), (0, 0));
    assert!(
        (now.flaws, now.edge_max) < (was.flaws, was.edge_max),
        "at 32 {now:?}, at 16 {was:?}"
    );
    assert!(at32.segments.len() <= 32);
}

#[test]
fn a_part_holding_its_pieces_dart_apex_is_darted_again() {
    use flatcut::cut::{CutParams, Segmenter};
    use flatcut::refine::Flat;
    // the cone's tip (slant 0..0.6, apex at vertex 0) cut from its skirt:
    // the tip is a cone too, developable once a dart reaches its apex
    let m = cone(PI / 6.0);
    let topo = Topology::build(&m);
    let cp = CutParams::default();
    let mut segmenter = Segmenter::new(&m, &topo, &cp);
    let slant: Vec<f64> = m
        .positions
        .iter()
        .map(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt())
        .collect();
    let proposal = segmenter.propose_split(0, &slant, 0.6, 0.0, 0).unwrap();
    let params = JobParams::default();
    let memo = Memo::new(&params.flatten, params.refine.edge_max_target);
    let apex = m.positions.len(); // no point of the input: no dart
    let mut darted = 0;
    for part in proposal.parts() {
        let plain = Flat::of(&part.mesh, &memo).unwrap();
        let again = Flat::of_part(part, &[0], &params, &memo).unwrap();
        let none = Flat::of_part(part, &[apex as u32], &params, &memo).unwrap();
        assert_eq!(
            none.pattern, plain.pattern,
            "no apex in the part: as flattened"
        );
        if part.point.contains(&0) {
            darted += 1;
            assert!(
                plain.pattern.distortion.edge_max > target(),
                "{:?}",
                plain.pattern.distortion
            );
            assert_eq!(again.disk.seams.iter().filter(|s| s.dart).count(), 1);
            let d = &again.pattern.distortion;
            assert!(
                d.edge_max < 1e-6,
                "the tip opened along a ruling is developable: {d:?}"
            );
            assert_eq!((d.flipped, d.overlaps), (0, 0));
        } else {
            // the skirt holds no apex (a frustum, developable as it is)
            assert_eq!(again.pattern, plain.pattern);
        }
    }
    assert_eq!(darted, 1, "one part holds the apex");
}

/// (With the minimax descent off: on head at 32 it brings every piece the
/// hold takes over the target back under it, so none needs an aim; the
/// aim is for those it cannot.)
#[test]
fn pieces_the_hold_takes_over_the_target_are_refined_towards_an_aim() {
    let mut params = JobParams::default();
    params.cut.max_segments = 32;
    params.flatten.minimax_iterations = 0;
    let p = plan_shared_with(&shared_mesh!("head.off"), &params);
    let target = params.refine.edge_max_target;
    let mut aimed = 0;
    for r in &p.refused {
        if let Refusal::MissesTarget {
            aim: Some(aim),
            tried,
            segment,
            ..
        } = r
        {
            aimed += 1;
            assert!(*aim < target, "{r}");
            // refinement tried to bring it within its aim, and could not
            assert!(!tried.is_empty(), "{r}");
            let flat = &p.flats[*segment].pattern.distortion;
            assert!(flat.edge_max > *aim, "{r}: {flat:?}");
            assert!(r.to_string().contains("aimed it at edge_max"), "{r}");
        }
    }
    assert!(
        aimed > 0,
        "head at 32 pieces has pieces the hold takes over: {:?}",
        p.refused
    );
    // the plan is published with the patterns it was judged by
    let (seams_over, _) = published(&p, &params);
    assert_eq!(seams_over, 0);
}

/// Issue 12's must-show at `--max-segments 64`: head has at least 90 % of
/// its area in pieces that meet the target as published. Its pieces the
/// hold takes over the target (one of 5.4 % of the area at 0.0193 before
/// the hold, 0.0388 held) are split where their parts are no worse before
/// the hold; judged only by what the parts gain before it, they were
/// never split and head stayed at 86 %.
#[test]
fn head_at_64_has_nine_tenths_of_its_area_in_target_as_published() {
    let (p, params) = plan_shared(&shared_mesh!("head.off"), 64);
    let held = p
        .held
        .clone()
        .expect("a refined plan carries its held patterns");
    let patterns = as_published(&p, held);
    let area = |meets: bool| -> f64 {
        patterns
            .iter()
            .filter(|s| !meets || params.refine.meets_target(&s.pattern))
            .map(|s| s.pattern.area_3d)
            .sum()
    };
    let share = area(true) / area(false);
    assert!(
        share >= 0.9,
        "{:.1} % of head's area in target",
        100.0 * share
    );
    assert!(p.segments.len() <= 64);
    assert_eq!(published(&p, &params).0, 0, "no seam over the tolerance");
}

#[test]
fn a_piece_met_again_is_not_held_again() {
    let (p, params) = plan_shared(
        &shared_mesh!("head.off"),
        JobParams::default().cut.max_segments,
    );
    let judge = Held::new(&params);
    let first = judge.held(&p.segments, p.flats.clone(), &[]).unwrap();
    let holds = judge.holds.pieces();
    assert!(
        holds > 0 && holds <= p.segments.len(),
        "{holds} holds for {} pieces",
        p.segments.len()
    );
    let again = judge.held(&p.segments, p.flats.clone(), &[]).unwrap();
    assert_eq!(
        judge.holds.pieces(),
        holds,
        "the same pieces are not held again"
    );
    assert_eq!(again.held, first.held);
    assert_eq!(again.seams_over, first.seams_over);
}

#[test]
fn a_hold_from_before_is_kept_where_it_is_better_and_its_seams_still_hold() {
    let (p, params) = plan_shared(&shared_mesh!("holes.off"), 16);
    let judge = Held::new(&params);
    let fresh = judge.held(&p.segments, p.flats.clone(), &[]).unwrap();
    assert_eq!(fresh.seams_over, 0, "holes at 16 has its seams held");
    let tolerance = params.refine.seam_tolerance;
    let held: Vec<usize> = (0..p.segments.len())
        .filter(|&i| fresh.held[i].is_some())
        .collect();
    assert!(held.len() >= 4, "holes at 16 holds {} pieces", held.len());
    // as priors: half the held pieces their own hold claiming half its
    // edge_max (its seams the new hold's), the others their unheld pattern
    // (a lower edge_max, but sides off their 3D lengths)
    let (claims, unheld) = held.split_at(held.len() / 2);
    let mut prior: Vec<Option<Pattern>> = vec![None; p.segments.len()];
    for &i in claims {
        let mut q = fresh.held[i].clone().unwrap();
        q.distortion.edge_max *= 0.5;
        prior[i] = Some(q);
    }
    for &i in unheld {
        prior[i] = Some(p.flats[i].pattern.clone());
    }
    let again = judge.held(&p.segments, p.flats.clone(), &prior).unwrap();
    for &i in claims {
        assert_eq!(
            again.held[i], prior[i],
            "piece {i}: the better prior is kept"
        );
    }
    let patterns = as_published(&p, again.held.clone());
    let seams = measure(&patterns, &sides(&patterns), 1.0);
    let mut reverted = 0;
    for &i in unheld {
        let took = again.held[i] == prior[i];
        if !took {
            assert_eq!(
                again.held[i], fresh.held[i],
                "piece {i} takes its new hold back"
            );
            let (q, h) = (&p.flats[i].pattern, fresh.held[i].as_ref().unwrap());
            // (one no better than its hold is not taken at all)
            if q.flaws() <= h.flaws() && q.distortion.edge_max < h.distortion.edge_max {
                reverted += 1;
            }
        }
        for s in seams.iter().filter(|s| s.pieces.contains(&i)) {
            assert!(
                !took || s.mismatch <= tolerance,
                "piece {i} kept a prior whose seam is off by {:.3} %",
                100.0 * s.mismatch
            );
        }
    }
    assert!(
        reverted > 0,
        "an unheld pattern, better but off its seams, takes its hold back"
    );
    let over = seams.iter().filter(|s| s.mismatch > tolerance).count();
    assert_eq!(again.seams_over, over);
    assert_eq!(again.seams_over, 0);
}
