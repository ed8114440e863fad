//! `flatten::hold_seams`: a pattern's seam sides held to their 3D length,
//! on a surface whose answer is known by hand.
use std::f64::consts::PI;

use flatcut::flatten::rim::Chain;
use flatcut::flatten::{FlattenParams, Pattern, Start, flatten, hold_seams};
use flatcut::mesh::Mesh;
use flatcut::testing::hold_seams_by_ladder;

use crate::support::{polar, side_off, target};
use flatcut::testing::outline_side;

/// A 30° sphere cap, 16 rings of 48: its rim, held as one side, has the 3D
/// length of 48 chords of the circle of radius sin 30°, `96 sin 60° sin(π/48)`.
/// Plain ARAP leaves the rim longer (the cap's positive curvature: a disk
/// of the same geodesic radius has a longer circumference); held, the rim
/// comes within 0.5 % of it, edge by edge within 1 %, without a flip.
#[test]
fn a_sphere_caps_rim_held_has_its_3d_length() {
    let theta = PI / 6.0;
    let mesh = polar(16, 48, |s, a| {
        let t = s * theta;
        [t.sin() * a.cos(), t.sin() * a.sin(), t.cos()]
    });
    let params = FlattenParams::default();
    let plain = flatten(&mesh, &params, target()).expect("flattens");
    assert_eq!(plain.start, Start::Lscm);
    let rim: Vec<[u32; 2]> = (0..plain.outline.len())
        .map(|i| {
            [
                plain.outline[i],
                plain.outline[(i + 1) % plain.outline.len()],
            ]
        })
        .collect();
    let length = 96.0 * theta.sin() * (PI / 48.0).sin();
    let l2 = |uv: &[[f64; 2]]| -> f64 {
        rim.iter()
            .map(|&[a, b]| {
                let (p, q) = (uv[a as usize], uv[b as usize]);
                (p[0] - q[0]).hypot(p[1] - q[1])
            })
            .sum()
    };
    let before = l2(&plain.uv) / length - 1.0;
    assert!(
        before > 0.01,
        "plain ARAP's rim is {before} off: nothing to hold"
    );
    let chains = [Chain {
        edges: rim.clone(),
        length,
    }];
    // the held pattern at `params`, and its rim's relative error
    let hold = |params: &FlattenParams| {
        let held = hold_seams(&mesh, &plain, &chains, params, target(), 0.005)
            .expect("relaxes")
            .expect("holding the rim brings it closer");
        assert_eq!(held.flaws(), 0);
        let after = l2(&held.uv) / length - 1.0;
        (held, after)
    };
    let (held, after) = hold(&params);
    assert!(
        after.abs() <= 0.005,
        "held rim {after} off its 3D length (plain: {before})"
    );
    let chord = 2.0 * theta.sin() * (PI / 48.0).sin();
    for &[a, b] in &rim {
        let (p, q) = (held.uv[a as usize], held.uv[b as usize]);
        let e = (p[0] - q[0]).hypot(p[1] - q[1]) / chord - 1.0;
        assert!(e.abs() <= 0.01, "rim edge {a}-{b} is {e} off");
    }
    // a hundredth of the weight: the hold is made stronger in turn (10×,
    // 100×) until the rim is within half the tolerance
    let (_, after) = hold(&FlattenParams {
        seam_weight: 1.0,
        ..params.clone()
    });
    assert!(
        after.abs() <= 0.0025,
        "weakly held rim {after} off its 3D length (plain: {before})"
    );
    // a weight of 0 holds nothing
    let off = FlattenParams {
        seam_weight: 0.0,
        ..params
    };
    assert!(
        hold_seams(&mesh, &plain, &chains, &off, target(), 0.005)
            .expect("runs")
            .is_none()
    );
}

/// A sphere cap of `degrees` (12 rings of 36) flattened by plain ARAP, with
/// the first `share` of its outline as one side to hold at its 3D length.
struct CapSide {
    mesh: Mesh,
    plain: Pattern,
    chains: [Chain; 1],
}

impl CapSide {
    /// The cap's pattern with its side held ([`hold_seams`]) by `params`
    /// against `target` and `tolerance`.
    fn hold(&self, params: &FlattenParams, target: f64, tolerance: f64) -> Option<Pattern> {
        hold_seams(
            &self.mesh,
            &self.plain,
            &self.chains,
            params,
            target,
            tolerance,
        )
        .unwrap()
    }

    fn new(degrees: f64, share: f64, params: &FlattenParams) -> Self {
        let theta: f64 = degrees * PI / 180.0;
        let mesh = polar(12, 36, |s, a| {
            let t = s * theta;
            [t.sin() * a.cos(), t.sin() * a.sin(), t.cos()]
        });
        let plain = flatten(&mesh, params, target()).expect("flattens");
        assert_eq!((plain.start, plain.flaws()), (Start::Lscm, 0));
        let side = outline_side(
            &mesh,
            &plain.outline,
            (plain.outline.len() as f64 * share) as usize,
        );
        Self {
            mesh,
            plain,
            chains: [side],
        }
    }

    /// The largest relative length error at `uv` of the rim edges the side
    /// does not hold (the cap's free rim).
    fn free_rim_error(&self, uv: &[[f64; 2]]) -> f64 {
        let outline = &self.plain.outline;
        let n = outline.len();
        (self.chains[0].edges.len()..n)
            .map(|i| {
                let (a, b) = (outline[i] as usize, outline[(i + 1) % n] as usize);
                let (p, q) = (self.mesh.positions[a], self.mesh.positions[b]);
                let l3 = (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>().sqrt();
                ((uv[a][0] - uv[b][0]).hypot(uv[a][1] - uv[b][1]) / l3 - 1.0).abs()
            })
            .fold(0.0, f64::max)
    }

    /// The side's 2D length at `uv` over its 3D length, minus one.
    fn off(&self, uv: &[[f64; 2]]) -> f64 {
        side_off(&self.chains[0], uv)
    }
}

/// Sphere caps with part of the rim held as one side, where ARAP's hold
/// raises `edge_max` (the rim must shrink by 7–30 %): `hold_seams` then
/// tries SLIM's holds too. Its result is within the tolerance, flip-free,
/// never above the ladder of ARAP holds alone, and on the 45° cap with a
/// quarter of its rim held, below it (0.156 against 0.164 when written).
#[test]
fn a_costly_hold_tries_slims_and_never_ends_above_the_ladder() {
    let params = FlattenParams::default();
    for (degrees, share, lower) in [(45.0, 0.25, true), (60.0, 0.5, false), (75.0, 1.0, false)] {
        let cap = CapSide::new(degrees, share, &params);
        let (mesh, plain, chains) = (&cap.mesh, &cap.plain, &cap.chains);
        let tolerance = 0.005;
        let held = |hold: &dyn Fn() -> Option<Pattern>| {
            let p = hold().expect("holding the side brings it closer");
            assert_eq!(p.flaws(), 0, "{degrees}° cap");
            assert!(
                cap.off(&p.uv).abs() <= 0.5 * tolerance,
                "{degrees}° cap: {} off",
                cap.off(&p.uv)
            );
            p.distortion.edge_max
        };
        let ladder = held(&|| {
            hold_seams_by_ladder(mesh, plain, chains, &params, target(), tolerance).unwrap()
        });
        let kept = held(&|| cap.hold(&params, target(), tolerance));
        assert!(
            ladder > plain.distortion.edge_max,
            "{degrees}° cap: the ladder's hold costs nothing ({ladder} against {})",
            plain.distortion.edge_max
        );
        assert!(
            kept <= ladder,
            "{degrees}° cap: {kept} above the ladder's {ladder}"
        );
        if lower {
            assert!(
                kept < ladder,
                "{degrees}° cap: SLIM's holds did not beat the ladder's {ladder}"
            );
        }
    }
}

/// A pattern within the target whose side is off its 3D length is held
/// all the same, even where that takes it over the target: seams that
/// cannot be sewn are no piece within the target. The 45° cap with a
/// quarter of its rim as one side, its target just above its plain
/// `edge_max`: held, the side is within the tolerance and the pattern over
/// that target (within 5× its plain `edge_max`, the hold's bound).
#[test]
fn a_pattern_within_the_target_is_held_even_over_it() {
    let params = FlattenParams::default();
    let cap = CapSide::new(45.0, 0.25, &params);
    let within = 1.01 * cap.plain.distortion.edge_max;
    let tolerance = 0.005;
    assert!(cap.off(&cap.plain.uv).abs() > tolerance, "nothing to hold");
    let held = cap
        .hold(&params, within, tolerance)
        .expect("a pattern within the target is held too");
    assert_eq!(held.flaws(), 0);
    assert!(
        cap.off(&held.uv).abs() <= tolerance,
        "held side {} off",
        cap.off(&held.uv)
    );
    let edge_max = held.distortion.edge_max;
    assert!(
        edge_max > within && edge_max <= 5.0 * cap.plain.distortion.edge_max,
        "held edge_max {edge_max} against the target {within}"
    );
}

/// A held pattern that misses the target by less than 2× goes on in
/// reweighted rounds, which spread the strain the hold piles next to the
/// outline: on the 20° cap with half its rim as one side, with a target
/// 0.8× of what the hold leaves without the rounds, they lower `edge_max`
/// (0.0281 → 0.0185 when written) with the side still within half the
/// tolerance and no flip; with a target under half of it, no round is run
/// and the hold is the same.
#[test]
fn a_hold_near_the_target_is_reweighted_and_its_sides_stay_held() {
    let params = FlattenParams::default();
    let cap = CapSide::new(20.0, 0.5, &params);
    let tolerance = 0.005;
    let unweighted = FlattenParams {
        reweight_rounds: 0,
        ..params.clone()
    };
    let held = |params: &FlattenParams, target: f64| {
        let p = cap
            .hold(params, target, tolerance)
            .expect("holding the side brings it closer");
        assert_eq!(p.flaws(), 0);
        assert!(
            cap.off(&p.uv).abs() <= 0.5 * tolerance,
            "held side {} off",
            cap.off(&p.uv)
        );
        p
    };
    let plain_hold = held(&unweighted, target()).distortion.edge_max;
    let near = 0.8 * plain_hold;
    let (without, with) = (held(&unweighted, near), held(&params, near));
    assert!(
        with.distortion.edge_max < without.distortion.edge_max,
        "reweighted {:?} against {:?}",
        with.distortion,
        without.distortion
    );
    let far = 0.4 * plain_hold;
    let (without, with) = (held(&unweighted, far), held(&params, far));
    assert_eq!(with.uv, without.uv, "out of reach: no round");
}

/// Sphere caps with part of the rim held as one side, the rest of the rim
/// free (the scan's own edge). Held with the side alone (the ladder), the
/// free rim takes up the change the side is pulled to: the pattern's worst
/// edge is a free rim edge, at 2.3–2.6 times the plain `edge_max` when
/// written. `hold_seams` also tries the hold with every free rim edge held
/// at its 3D length and keeps it where it is within the tolerance at a
/// lower `edge_max`: on each cap the side is then within the tolerance,
/// flip-free, the free rim's worst edge under half the ladder's, and
/// `edge_max` at most 0.6 times the ladder's (0.50–0.57 when written).
#[test]
fn a_hold_that_stretches_the_free_rim_is_beaten_by_holding_it_too() {
    let params = FlattenParams::default();
    let tolerance = 0.005;
    for (degrees, share) in [(30.0, 0.25), (45.0, 0.25), (60.0, 0.5), (75.0, 0.5)] {
        let cap = CapSide::new(degrees, share, &params);
        let ladder = hold_seams_by_ladder(
            &cap.mesh,
            &cap.plain,
            &cap.chains,
            &params,
            target(),
            tolerance,
        )
        .unwrap()
        .expect("the side alone is held");
        let kept = cap
            .hold(&params, target(), tolerance)
            .expect("the side is held");
        let free = cap.free_rim_error(&ladder.uv);
        assert!(
            free >= 0.99 * ladder.distortion.edge_max,
            "{degrees}° cap: the ladder's worst edge ({}) is not on the free rim ({free})",
            ladder.distortion.edge_max
        );
        assert_eq!(kept.flaws(), 0, "{degrees}° cap");
        assert!(
            cap.off(&kept.uv).abs() <= 0.5 * tolerance,
            "{degrees}° cap: side {} off",
            cap.off(&kept.uv)
        );
        assert!(
            cap.free_rim_error(&kept.uv) < 0.5 * free,
            "{degrees}° cap: free rim {} against the ladder's {free}",
            cap.free_rim_error(&kept.uv)
        );
        assert!(
            kept.distortion.edge_max <= 0.6 * ladder.distortion.edge_max,
            "{degrees}° cap: {} against the ladder's {}",
            kept.distortion.edge_max,
            ladder.distortion.edge_max
        );
    }
}

/// A piece with no seam (a whole component, a job left uncut): the hold
/// holds its whole outline at its 3D lengths where that lowers `edge_max`.
/// A 60° sphere cap: ARAP's worst edges are on the rim, stretched (a disk
/// of the cap's geodesic radius has a longer circumference); held, the
/// strain goes inwards and the worst edge comes down by more than a tenth,
/// without a flip and at most 1.25× the `edge_rms`; a pattern within the
/// target is left as it is.
#[test]
fn a_piece_without_seams_has_its_outline_held_where_that_lowers_edge_max() {
    let theta = PI / 3.0;
    let mesh = polar(16, 48, |s, a| {
        let t = s * theta;
        [t.sin() * a.cos(), t.sin() * a.sin(), t.cos()]
    });
    let params = FlattenParams::default();
    let plain = flatten(&mesh, &params, target()).expect("flattens");
    let held = hold_seams(&mesh, &plain, &[], &params, target(), 0.005)
        .expect("relaxes")
        .expect("holding the outline lowers edge_max");
    let (d, e) = (&plain.distortion, &held.distortion);
    assert_eq!(held.flaws(), 0);
    // (measured: edge_max 0.124 -> 0.105, edge_rms 0.071 -> 0.077)
    assert!(
        e.edge_max < 0.9 * d.edge_max && e.edge_rms <= 1.25 * d.edge_rms,
        "edge_max {} -> {}, edge_rms {} -> {}",
        d.edge_max,
        e.edge_max,
        d.edge_rms,
        e.edge_rms
    );
    let loose = hold_seams(&mesh, &plain, &[], &params, 1.0, 0.005).expect("runs");
    assert!(loose.is_none(), "within the target: left as it is");
}
