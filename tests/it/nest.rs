//! Nesting: every nest made here (the search in each rotation mode, with
//! and without mirroring, and the shelf baseline) is checked by
//! `nest::check` (no two outlines crossing or closer than the spacing
//! within 0.01 mm, inside the sheet's width, each piece once, allowed
//! rotations only), and the check itself is shown to catch each fault.
//! Nests keep their time limit whatever the pieces: specks far smaller
//! than the spacing, a 100k-vertex outline, more pieces than the time
//! allows (then the shelves' layout, saying why).
use std::f64::consts::TAU;
use std::time::Instant;

use flatcut::export::nest::read_job_pieces;
use flatcut::nest::check::{Violation, check, check_placements};
use flatcut::nest::{
    Fallback, Method, Nest, NestError, NestParams, Piece, Rotations, SearchStage, Stop, nest, shelf,
};

/// What a nest may take beyond its time limit: the step under way at the
/// deadline (one piece's preparation per thread, at most 200 vertices; or
/// one placement's collision query) and, where the search ran out, the
/// shelves' layout (`nest::search`'s module doc), plus the time the test
/// runner's other tests keep the nest's threads off the two cores.
/// Measured by `a_short_limit_falls_back_to_the_shelves` (spiky pieces,
/// the slowest to prepare): 3..31 ms past a 30 ms limit alone, 50.6 ms
/// past it beside the rest of the suite in a fresh-clone `.ci/run` on a
/// 2-core machine. A nest that did not keep its limit would prepare all
/// 300 spiky pieces and search them; the daemon benchmark measures the
/// limit without the suite's load.
const OVERHEAD_MS: f64 = 200.0;

/// Nests `pieces`, checks the nest and that it kept the limit plus
/// [`OVERHEAD_MS`] (wall time of the call, and the nest's own `ms`).
fn nest_in_time(pieces: &[Piece], p: &NestParams) -> Nest {
    let t = Instant::now();
    let n = nest(pieces, p).unwrap_or_else(|e| panic!("{e}"));
    let wall = t.elapsed().as_secs_f64() * 1e3;
    let limit = p.time_limit_ms as f64;
    eprintln!(
        "{} pieces: {wall:.1} ms for a {limit} ms limit ({:?}, {:?})",
        pieces.len(),
        n.method,
        n.fallback
    );
    assert!(
        wall <= limit + OVERHEAD_MS,
        "{wall:.1} ms for a {limit} ms limit"
    );
    assert!(n.ms <= wall);
    check(pieces, p, &n).unwrap_or_else(|v| panic!("{v}"));
    assert_bound_holds(&n);
    n
}

/// No nest is shorter than its length bound.
fn assert_bound_holds(n: &Nest) {
    assert!(
        n.length_mm >= n.length_bound_mm,
        "{:?}: {} mm is below the bound {} mm",
        n.method,
        n.length_mm,
        n.length_bound_mm
    );
}

/// A star with `arms` arms between radii `r` and `0.45 r` (concave), many
/// vertices per edge as a flattened outline has.
fn star(arms: usize, r: f64) -> Vec<[f64; 2]> {
    let n = 2 * arms;
    (0..n * 8)
        .map(|k| {
            let t = k as f64 / (n * 8) as f64;
            let (i, f) = ((t * n as f64).floor() as usize, (t * n as f64).fract());
            let rad = |i: usize| if i.is_multiple_of(2) { r } else { 0.45 * r };
            let a = |i: usize| i as f64 / n as f64 * TAU;
            let (p, q) = (
                [rad(i) * a(i).cos(), rad(i) * a(i).sin()],
                [rad(i + 1) * a(i + 1).cos(), rad(i + 1) * a(i + 1).sin()],
            );
            [p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1])]
        })
        .collect()
}

/// An L of legs `a` by `b`, `t` thick, clockwise (the search takes either winding).
fn ell(a: f64, b: f64, t: f64) -> Vec<[f64; 2]> {
    vec![[0.0, 0.0], [0.0, b], [t, b], [t, t], [a, t], [a, 0.0]]
}

fn disk(r: f64, n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|k| {
            let t = k as f64 / n as f64 * TAU;
            [r * t.cos() + 500.0, r * t.sin() - 200.0]
        })
        .collect()
}

/// A mixed set: stars, Ls, a long strip, disks, off the origin.
fn pieces() -> Vec<Piece> {
    let outlines = vec![
        star(5, 80.0),
        star(7, 45.0),
        ell(160.0, 90.0, 25.0),
        ell(120.0, 120.0, 30.0),
        vec![[0.0, 0.0], [260.0, 0.0], [260.0, 30.0], [0.0, 30.0]],
        disk(50.0, 200),
        disk(30.0, 90),
        star(4, 60.0),
        ell(70.0, 50.0, 15.0),
        vec![[10.0, 10.0], [90.0, 10.0], [50.0, 90.0]],
    ];
    outlines
        .into_iter()
        .enumerate()
        .map(|(k, outline)| Piece {
            id: 100 + k,
            label: format!("{k:02}"),
            outline,
        })
        .collect()
}

/// The tests' sheet. The limit is long enough for the search to lay every
/// piece out with the suite's other tests on both cores: at 150 ms it
/// fell back to the shelves once there (fresh-clone `.ci/run` at 3726881),
/// and at 600 ms twice in three runs of the suite once the minimax descent
/// made the pipeline's tests beside it heavier. Alone, each search stops
/// on its own well before (all five modes in under 2 s).
fn params(rotations: Rotations, mirror: bool) -> NestParams {
    NestParams {
        sheet_width_mm: 400.0,
        spacing_mm: 3.0,
        rotations,
        time_limit_ms: 3000,
        mirror,
    }
}

#[test]
fn every_nest_checks_in_each_rotation_mode() {
    let pieces = pieces();
    for (rotations, mirror) in [
        (Rotations::Free, false),
        (Rotations::Free, true),
        (Rotations::Fixed, false),
        (Rotations::Grain, false),
        (Rotations::Quarter, true),
    ] {
        let p = params(rotations, mirror);
        let base = shelf::nest(&pieces, &p).unwrap();
        check(&pieces, &p, &base).unwrap_or_else(|v| panic!("shelf {rotations:?}: {v}"));
        let n = nest(&pieces, &p).unwrap();
        check(&pieces, &p, &n).unwrap_or_else(|v| panic!("search {rotations:?} {mirror}: {v}"));
        assert_bound_holds(&base);
        assert_bound_holds(&n);
        assert!(
            n.stop.is_some() && base.stop.is_none(),
            "{rotations:?} {mirror}: {:?}, {:?}",
            n.fallback,
            n.ms
        );
        assert_eq!(n.fallback, None, "{rotations:?} {mirror}");
        assert!(
            n.utilisation > base.utilisation,
            "{rotations:?}: search {:.3} does not beat the shelves {:.3}",
            n.utilisation,
            base.utilisation
        );
        let area: f64 = pieces.iter().map(Piece::area).sum();
        assert!((n.utilisation - area / (n.length_mm * 400.0)).abs() < 1e-12);
        if !mirror {
            assert!(n.placements.iter().all(|pl| !pl.mirrored));
        }
    }
}

#[test]
fn the_check_catches_each_fault() {
    let pieces = pieces();
    let p = params(Rotations::Grain, false);
    let good = nest(&pieces, &p).unwrap();
    check(&pieces, &p, &good).unwrap();

    // two pieces on top of each other
    let mut bad = good.clone();
    bad.placements[1].translation_mm = bad.placements[0].translation_mm;
    bad.placements[1].rotation_deg = bad.placements[0].rotation_deg;
    let mut same = pieces.clone();
    same[1].outline = same[0].outline.clone();
    assert!(matches!(
        check(&same, &p, &bad),
        Err(Violation::TooClose { .. })
    ));
    // a rotation that keeps no grain line
    let mut bad = good.clone();
    bad.placements[2].rotation_deg = 90.0;
    assert!(matches!(
        check(&pieces, &p, &bad),
        Err(Violation::Rotation { piece: 102, .. })
    ));
    // mirrored without leave
    let mut bad = good.clone();
    bad.placements[3].mirrored = true;
    assert!(matches!(
        check(&pieces, &p, &bad),
        Err(Violation::Mirrored { piece: 103 })
    ));
    // beyond the sheet's width
    let mut bad = good.clone();
    bad.placements[4].translation_mm[1] += 400.0;
    assert!(matches!(
        check(&pieces, &p, &bad),
        Err(Violation::OutsideWidth { piece: 104, .. })
    ));
    // a piece missing, and a piece placed twice
    let mut bad = good.clone();
    bad.placements.pop();
    assert!(matches!(
        check(&pieces, &p, &bad),
        Err(Violation::Count { .. })
    ));
    let mut bad = good.clone();
    bad.placements[5] = bad.placements[6];
    assert!(matches!(
        check(&pieces, &p, &bad),
        Err(Violation::WrongPiece { index: 5, .. })
    ));
    // closer than the spacing without touching: shift a piece towards its
    // nearest neighbour until they are 1 mm apart
    let moved = (0..pieces.len()).find_map(|i| {
        let mut bad = good.clone();
        for _ in 0..200 {
            bad.placements[i].translation_mm[0] -= 0.25;
            match check(&pieces, &p, &bad) {
                Err(Violation::TooClose { distance, .. }) if distance > 0.0 => return Some(()),
                Err(_) => return None,
                Ok(()) => {}
            }
        }
        None
    });
    assert!(
        moved.is_some(),
        "no piece could be moved closer than the spacing"
    );
}

/// Pieces that fit side by side across a wide sheet: the search is done
/// once its layout is within 1 % of the length bound, long before the time
/// limit, and says so.
#[test]
fn a_nest_near_its_length_bound_stops_before_the_limit() {
    let pieces: Vec<Piece> = (0..4)
        .map(|k| piece(k, ell(60.0 + 10.0 * k as f64, 25.0, 8.0)))
        .collect();
    let p = NestParams {
        sheet_width_mm: 1500.0,
        time_limit_ms: 20_000,
        ..params(Rotations::Free, false)
    };
    let t = Instant::now();
    let n = nest_in_time(&pieces, &p);
    let wall = t.elapsed().as_secs_f64();
    assert_eq!(n.stop, Some(Stop::NearBound), "{n:?}");
    assert!(
        n.length_mm <= 1.01 * n.length_bound_mm + 0.1,
        "{} mm for a bound of {} mm",
        n.length_mm,
        n.length_bound_mm
    );
    assert!(wall < 5.0, "{wall:.1} s of a 20 s limit");
}

#[test]
fn refusals_are_typed() {
    let mut p = params(Rotations::Fixed, false);
    p.sheet_width_mm = 100.0;
    let wide = vec![Piece {
        id: 1,
        label: "01".into(),
        outline: vec![[0.0, 0.0], [50.0, 0.0], [50.0, 120.0], [0.0, 120.0]],
    }];
    assert!(matches!(
        nest(&wide, &p),
        Err(NestError::TooWide { piece: 1, .. })
    ));
    // turned a quarter it fits
    p.rotations = Rotations::Quarter;
    let n = nest(&wide, &p).unwrap();
    check(&wide, &p, &n).unwrap();
    assert!(matches!(nest(&[], &p), Err(NestError::NoPieces)));
    let twice = vec![wide[0].clone(), wide[0].clone()];
    assert!(matches!(
        nest(&twice, &p),
        Err(NestError::DuplicateId { id: 1 })
    ));
}

fn piece(id: usize, outline: Vec<[f64; 2]>) -> Piece {
    Piece {
        id,
        label: format!("{id:02}"),
        outline,
    }
}

/// The 871k dragon read as mm: pieces of 0.03..0.2 mm against 3 mm of
/// spacing (it took 88 s and was refused). Squares, slivers, a 2-point
/// outline and a point are each nested as a polygon around them, 3 mm
/// from each other, by the search.
#[test]
fn pieces_far_smaller_than_the_spacing_nest_within_the_limit() {
    let square = |x: f64, side: f64| vec![[x, 0.0], [x + side, 0.0], [x + side, side], [x, side]];
    let mut pieces: Vec<Piece> = (0..6).map(|k| piece(k, square(k as f64, 0.1))).collect();
    pieces.push(piece(
        6,
        vec![[0.0, 0.0], [0.2, 0.0], [0.2, 1e-7], [0.0, 1e-7]],
    ));
    pieces.push(piece(
        7,
        vec![[0.0, 0.0], [0.03, 0.01], [0.2, 0.0], [0.03, -0.01]],
    ));
    pieces.push(piece(8, vec![[5.0, 5.0], [5.15, 5.05]]));
    pieces.push(piece(9, vec![[-3.0, 7.0]]));
    // a star as a 2000-vertex outline 0.2 mm across
    pieces.push(piece(10, star(40, 0.1)));
    let p = NestParams {
        sheet_width_mm: 20.0,
        spacing_mm: 3.0,
        rotations: Rotations::Free,
        time_limit_ms: 200,
        mirror: false,
    };
    let n = nest_in_time(&pieces, &p);
    assert_eq!((n.method, &n.fallback), (Method::Search, &None));
    // 11 specks 3 mm apart on a 20 mm sheet: more than one row, and not
    // much more than 3 mm a speck along it
    assert!(n.length_mm > 6.0 && n.length_mm < 30.0, "{}", n.length_mm);
    let json = serde_json::to_value(&n).unwrap();
    assert!(json.get("fallback").is_none(), "{json}");
}

/// One outline of 100k vertices (a circle) among ordinary pieces: nested
/// by the search within the limit (the shared sheet's: at 300 ms it fell
/// back to the shelves once beside the rest of the suite).
#[test]
fn a_100k_vertex_outline_nests_within_the_limit() {
    let mut pieces = pieces();
    pieces.push(piece(200, disk(120.0, 100_000)));
    let p = params(Rotations::Free, false);
    let n = nest_in_time(&pieces, &p);
    assert_eq!((n.method, &n.fallback), (Method::Search, &None));
    let base = shelf::nest(&pieces, &p).unwrap();
    assert!(n.utilisation > base.utilisation);
}

/// More pieces than a short limit lets the search prepare: the shelves'
/// layout, in time, and the nest says why (report.json `nest.fallback`).
#[test]
fn a_short_limit_falls_back_to_the_shelves() {
    let pieces: Vec<Piece> = (0..300)
        .map(|k| piece(k, star(40 + k % 10, 20.0 + (k % 11) as f64)))
        .collect();
    let p = NestParams {
        sheet_width_mm: 1000.0,
        time_limit_ms: 30,
        ..params(Rotations::Free, false)
    };
    let n = nest_in_time(&pieces, &p);
    assert_eq!(n.method, Method::Shelf);
    let Some(Fallback::TimeLimit {
        stage: SearchStage::Prepare,
        done,
        pieces: 300,
    }) = n.fallback
    else {
        panic!("{:?}", n.fallback);
    };
    assert!(done < 300);
    let base = shelf::nest(&pieces, &p).unwrap();
    assert_eq!(n.placements, base.placements);
    let json = serde_json::to_value(&n).unwrap();
    assert_eq!(json["method"], "shelf");
    assert_eq!(json["fallback"]["kind"], "time_limit");
    assert_eq!(json["fallback"]["stage"], "prepare");
}

/// `flatcut nest A B --width W`: both jobs' pieces on one sheet, each once,
/// labelled by job, and the nest checks on the pieces read back.
#[test]
fn two_jobs_nest_on_one_sheet() {
    let (a, b) = (shared_mesh!("head.off"), shared_mesh!("patch-01.off"));
    let dir = tempfile::tempdir().unwrap();
    let run = crate::support::segment_with(&[&a, &b], dir.path(), None);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let out = dir.path().join("marker");
    let (head, patch) = (dir.path().join("head"), dir.path().join("patch-01"));
    let args: [&std::ffi::OsStr; 6] = [
        "nest".as_ref(),
        "--width".as_ref(),
        "300".as_ref(),
        "--out".as_ref(),
        out.as_ref(),
        head.as_ref(),
    ];
    crate::support::flatcut_ok(args.into_iter().chain([patch.as_os_str()]));
    let mut pieces = read_job_pieces(&dir.path().join("head"), "head", 0).unwrap();
    let more = read_job_pieces(&dir.path().join("patch-01"), "patch-01", pieces.len()).unwrap();
    pieces.extend(more);
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("nest.json")).unwrap()).unwrap();
    let labels: Vec<&str> = json["pieces"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["label"].as_str().unwrap())
        .collect();
    assert_eq!(
        labels,
        pieces.iter().map(|p| p.label.as_str()).collect::<Vec<_>>()
    );
    assert!(labels.iter().any(|l| l.starts_with("head/")));
    assert!(labels.iter().any(|l| l.starts_with("patch-01/")));
    let nest = &json["nest"];
    assert_eq!(nest["status"], "nested");
    let placements: Vec<flatcut::nest::Placement> =
        serde_json::from_value(nest["placements"].clone()).unwrap();
    let params = NestParams {
        sheet_width_mm: 300.0,
        ..NestParams::default()
    };
    check_placements(
        &pieces,
        &params,
        nest["length_mm"].as_f64().unwrap(),
        &placements,
    )
    .unwrap_or_else(|v| panic!("{v}"));
    for f in ["nest.svg", "nest.dxf"] {
        assert!(out.join(f).is_file(), "{f}");
    }
}

/// Pieces no sheet takes: a pattern 1e30 mm long (a scan's stray vertex
/// far out, read as it is), one beyond f32 (1e39), and a 1 m sliver a
/// nanometre wide laid with no spacing: jagua-rs's pole search, in f32,
/// did not return on the first and the last (the first took 6 GB) and
/// panicked on the second. They are refused, typed, at once; a sliver
/// 1 m by 0.1 mm is nested.
#[test]
fn pieces_beyond_the_engines_precision_are_refused_at_once() {
    let mut p = params(Rotations::Free, false);
    let t = Instant::now();
    for far in [1e30, 1e39] {
        let pieces = [piece(1, vec![[0.0, 0.0], [far, 0.0], [0.5 * far, 1.0]])];
        assert!(
            matches!(nest(&pieces, &p), Err(NestError::TooLong { piece: 1, .. })),
            "{far}"
        );
    }
    p.spacing_mm = 0.0;
    let strip = |w: f64| {
        [piece(
            2,
            vec![[0.0, 0.0], [1000.0, 0.0], [1000.0, w], [0.0, w]],
        )]
    };
    let err = nest(&strip(1e-6), &p).unwrap_err();
    assert!(matches!(err, NestError::TooThin { piece: 2, .. }), "{err}");
    assert!(
        err.to_string().contains("piece 2 is 1000.0 mm long"),
        "{err}"
    );
    assert!(t.elapsed().as_secs_f64() < 1.0, "{:?}", t.elapsed());
    nest_in_time(&strip(0.1), &p);
}
