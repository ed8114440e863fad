//! Every scan gives a complete job with an honest verdict: closed, handle-rich
//! and messy scans (man, cheese, elephant, pig, the dragons), units, debris,
//! and a report that describes the files written beside it.
use std::path::Path;
use std::process::Output;

use flatcut::mesh::{Mesh, ReadOptions, read, write_off};

use crate::support::{large_mesh, report, segment_with};

fn segment(inputs: &[&Path], out: &Path, config: Option<&Path>) -> Output {
    segment_with(inputs, out, config)
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn u(v: &serde_json::Value) -> u64 {
    v.as_u64().unwrap_or_else(|| panic!("not a count: {v}"))
}

/// The job in `dir` is complete, with the verdict its pieces' figures give:
/// no piece flips or overlaps; `defective` exactly when a piece is unusable
/// (`edge_p99` over `[refine] unusable_edge_p99`, each named in the
/// warnings), and then exit 1 (below the default `accept`), else exit 0;
/// the summary agrees with the segments and seams (`target` exactly when
/// every piece meets the target and every seam its tolerance), and no
/// piece is debris-sized.
fn assert_complete(run: &Output, dir: &Path) {
    let r = report(dir);
    let s = &r["summary"];
    let verdict = s["verdict"].as_str().expect("verdict");
    let segments = r["segments"].as_array().expect("segments");
    let limit = f(&r["params"]["refine"]["unusable_edge_p99"]);
    let unusable: Vec<u64> = segments
        .iter()
        .filter(|seg| f(&seg["distortion"]["edge_p99"]) > limit)
        .map(|seg| u(&seg["id"]))
        .collect();
    assert_eq!(u(&s["unusable"]) as usize, unusable.len(), "{s}");
    let defective = !unusable.is_empty();
    assert_eq!(verdict == "defective", defective, "{}: {s}", dir.display());
    assert_eq!(
        run.status.code(),
        Some(i32::from(defective)),
        "{}: {}",
        dir.display(),
        String::from_utf8_lossy(&run.stderr)
    );
    if defective {
        let warnings = s["warnings"].as_array().expect("warnings");
        let named = warnings
            .iter()
            .filter_map(|w| w.as_str())
            .find(|w| w.contains("unusable"))
            .unwrap_or_else(|| {
                panic!(
                    "{}: no warning names the unusable pieces: {s}",
                    dir.display()
                )
            });
        for id in &unusable {
            assert!(named.contains(&format!("{id} (edge_p99")), "{named}");
        }
    }
    assert_eq!(u(&s["pieces"]) as usize, segments.len());
    let (mut worst, mut area) = (0.0f64, 0.0);
    for seg in segments {
        let d = &seg["distortion"];
        assert_eq!((u(&d["flipped"]), u(&d["overlaps"])), (0, 0), "{seg}");
        worst = worst.max(f(&d["edge_max"]));
        area += f(&seg["area_3d"]);
        for file in seg["files"].as_object().expect("files").values() {
            assert!(dir.join(file.as_str().expect("path")).is_file(), "{file}");
        }
    }
    assert_eq!(f(&s["worst_edge_max"]), worst);
    // `target` needs every seam and dart within the tolerance, too
    let tolerance = f(&r["params"]["refine"]["seam_tolerance"]);
    let seams_off = r["seams"]
        .as_array()
        .expect("seams")
        .iter()
        .filter(|seam| f(&seam["mismatch"]) > tolerance)
        .count();
    assert_eq!(u(&s["seams_over_tolerance"]) as usize, seams_off, "{s}");
    assert_eq!(
        verdict == "target",
        segments.iter().all(|s| s["meets_target"] == true) && seams_off == 0
    );
    // Segments and debris make up the whole area.
    let whole = f(&r["whole"]["area"]);
    let debris = f(&s["debris"]["area_mm2"]);
    assert!(
        ((area + debris) - whole).abs() <= 1e-9 * whole,
        "{}: segments {area} + debris {debris} != whole {whole}",
        dir.display()
    );
    // A piece under 0.5 % of the area is debris-sized; none is made by
    // cutting, so only an input component that small could give one.
    let components = r["components"].as_array().expect("components");
    for seg in segments {
        let share = f(&seg["area_3d"]) / area;
        assert!(
            share >= 0.005 || components.len() > 1,
            "{}: segment {} holds {share} of the area",
            dir.display(),
            seg["id"]
        );
    }
}

/// Closed, handle-rich and messy scans give complete jobs; those cut into
/// pieces have every seam, dart and disk seam within the default
/// `seam_tolerance` (0.5 %), recomputed from the OBJs (man's worst seam
/// was 0.80 % before each hold went on in rounds aimed past the lengths;
/// its worst disk seam 0.57 % before the ladder's last hold went on from
/// where it ended). cheese stays one piece, and pig's
/// pieces are its 17 components: neither has a seam between pieces.
/// elephant is cuttable (defective while its pieces beyond `max_segments`
/// were judged before the hold).
#[test]
fn closed_handle_rich_and_messy_scans_give_complete_jobs() {
    let inputs = [
        (shared_mesh!("man.off"), true),
        (shared_mesh!("cheese.off"), false),
        (shared_mesh!("elephant.off"), true),
        (shared_mesh!("fandisk.off"), true),
        (shared_mesh!("pig.stl"), false),
    ];
    let out = tempfile::tempdir().expect("temp dir");
    for (input, cut) in &inputs {
        let run = segment(&[input], out.path(), None);
        let stem = input.file_stem().expect("stem");
        let dir = out.path().join(stem);
        assert_complete(&run, &dir);
        if *cut {
            seams_match_the_objs(&dir, Some(0.005));
        }
        if stem == "elephant" {
            let summary = &report(&dir)["summary"];
            assert_eq!(summary["verdict"], "cuttable", "{summary}");
        }
    }
}

#[test]
fn the_smaller_dragons_give_complete_jobs_with_their_debris_left_out() {
    let Some(dragon) = large_mesh("dragon_vrip_res4.ply") else {
        return;
    };
    let out = tempfile::tempdir().expect("temp dir");
    let run = segment(&[&dragon], out.path(), None);
    let dir = out.path().join("dragon_vrip_res4");
    assert_complete(&run, &dir);
    let r = report(&dir);
    // The scan has hundreds of specks beside the dragon: all of them debris.
    let debris = &r["summary"]["debris"];
    assert!(u(&debris["components"]) > 100, "{debris}");
    assert_eq!(
        u(&debris["components"]) + 1,
        u(&r["whole"]["components"]),
        "everything but the dragon is debris"
    );
}

/// The 203k and 871k dragons: minutes in a debug-optimised test build, so
/// run on demand (`cargo test -- --ignored`); `cargo bench --bench segment`
/// times them.
#[test]
#[ignore]
fn the_large_dragons_give_complete_jobs() {
    for name in [
        "dragon_vrip_res3.ply",
        "dragon_vrip_res2.ply",
        "dragon_vrip.ply",
    ] {
        let Some(dragon) = large_mesh(name) else {
            continue;
        };
        let out = tempfile::tempdir().expect("temp dir");
        let run = segment(&[&dragon], out.path(), None);
        assert_complete(&run, &out.path().join(name.trim_end_matches(".ply")));
    }
}

/// The report describes the files beside it: every segment's counts, Σϖ
/// and area are those of its OBJ, and the stage timings add up to the
/// job's wall time. (mannequin-devil is defective, with an unusable
/// piece: `accept = "any"` lets the one-shot command exit 0 for it.)
#[test]
fn report_counts_are_those_of_the_written_files() {
    let inputs = [
        shared_mesh!("mannequin-devil.off"),
        shared_mesh!("elephant.off"),
    ];
    let out = tempfile::tempdir().expect("temp dir");
    let refs: Vec<&Path> = inputs.iter().map(|p| p.as_path()).collect();
    let any = out.path().join("any.toml");
    std::fs::write(&any, "[jobs]\naccept = \"any\"\n").expect("write");
    let run = segment(&refs, out.path(), Some(&any));
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let mut darted = 0;
    for name in ["mannequin-devil", "elephant"] {
        let dir = out.path().join(name);
        let r = report(&dir);
        for seg in r["segments"].as_array().expect("segments") {
            let obj = dir.join(seg["files"]["obj"].as_str().expect("obj"));
            let (v, _, tris) =
                crate::support::parse_obj(&std::fs::read_to_string(&obj).expect("obj readable"));
            let mesh = Mesh::new(v, tris.iter().map(|t| t.map(|i| i as u32)).collect());
            let mut edges: Vec<[u32; 2]> = mesh
                .triangles
                .iter()
                .flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]])
                .map(|[a, b]| [a.min(b), a.max(b)])
                .collect();
            edges.sort_unstable();
            edges.dedup();
            let counts = (
                mesh.vertex_count() as u64,
                edges.len() as u64,
                mesh.triangle_count() as u64,
            );
            assert_eq!(
                counts,
                (u(&seg["vertices"]), u(&seg["edges"]), u(&seg["triangles"])),
                "{name} segment {}",
                seg["id"]
            );
            let topo = flatcut::topology::Topology::build(&mesh);
            let geo = flatcut::geometry::Geometry::compute(&mesh, &topo);
            let sum_omega = flatcut::features::sum_omega(&mesh, &topo, &geo);
            assert!((sum_omega - f(&seg["sum_omega"])).abs() <= 1e-9 * sum_omega.max(1.0));
            let area: f64 = (0..mesh.triangle_count())
                .map(|t| mesh.triangle_area(t))
                .sum();
            assert!(
                (area - f(&seg["area_3d"])).abs() <= 1e-6 * area,
                "{area} vs {}",
                seg["area_3d"]
            );
            if u(&seg["darts"]) > 0 || !seg["disk_seams"].as_array().expect("seams").is_empty() {
                darted += 1;
                assert_ne!(u(&seg["vertices"]), u(&seg["piece"]["vertices"]), "{seg}");
            }
        }
        let t = r["timings_ms"].as_object().expect("timings");
        let stages: f64 = ["load", "features", "cut", "flatten", "write", "nest"]
            .iter()
            .map(|k| f(&t[*k]))
            .sum();
        let total = f(&t["total"]);
        assert!(
            (stages - total).abs() <= 0.05 * total,
            "{name}: stages {stages} ms against the job's {total} ms"
        );
    }
    assert!(
        darted > 0,
        "no segment with darts or seams: the counts check nothing new"
    );
}

/// `mesh` with every coordinate times `k`.
fn scaled(mesh: &Mesh, k: f64) -> Mesh {
    Mesh::new(
        mesh.positions.iter().map(|p| p.map(|c| c * k)).collect(),
        mesh.triangles.clone(),
    )
}

/// Nothing in the pipeline depends on the scan's size: the elephant (closed,
/// cut by the paper and refined) scaled ×8, which is exact in binary, gives
/// the same pieces bit for bit: every distortion figure and seam mismatch
/// equal, every length ×8 (but for the last bit of a sum). An absolute
/// tolerance anywhere (a length, an area, a step) would show here as
/// another cut or another pattern. (×10 or ×1000 round every
/// coordinate, and the iterative stages then take other paths within their
/// tolerances: a head scan's worst edge_max 0.04670 against 0.04627 at ×10.)
#[test]
fn a_scan_scaled_by_a_power_of_two_gives_the_same_pieces_bit_for_bit() {
    let input = shared_mesh!("elephant.off");
    let (mesh, _) = read(&input, &ReadOptions::default()).expect("elephant reads");
    let dir = tempfile::tempdir().expect("temp dir");
    let scaled = scaled(&mesh, 8.0);
    let (one, eight) = (dir.path().join("one.off"), dir.path().join("eight.off"));
    write_off(&one, &mesh).expect("write");
    write_off(&eight, &scaled).expect("write");
    let out = dir.path().join("out");
    for file in [&one, &eight] {
        let run = segment(&[file], &out, None);
        assert_complete(&run, &out.join(file.file_stem().expect("stem")));
    }
    let (a, b) = (report(&out.join("one")), report(&out.join("eight")));
    for key in [
        "verdict",
        "pieces",
        "worst_edge_max",
        "edge_rms",
        "worst_edge_p99",
    ] {
        assert_eq!(a["summary"][key], b["summary"][key], "{key}");
    }
    // lengths and areas summed in mm may differ in their last bit
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
    let (sa, sb) = (
        a["segments"].as_array().expect("segments"),
        b["segments"].as_array().expect("segments"),
    );
    assert_eq!(sa.len(), sb.len());
    assert!(
        sa.len() > 1,
        "the elephant is cut: the test covers the cuts"
    );
    for (x, y) in sa.iter().zip(sb) {
        for key in ["vertices", "triangles", "darts", "piece", "distortion"] {
            assert_eq!(x[key], y[key], "segment {}: {key}", x["id"]);
        }
        let lengths = |s: &serde_json::Value| -> Vec<f64> {
            s["disk_seams"]
                .as_array()
                .expect("disk seams")
                .iter()
                .map(f)
                .collect()
        };
        let (la, lb) = (lengths(x), lengths(y));
        assert_eq!(la.len(), lb.len(), "segment {}", x["id"]);
        for (l, m) in la.iter().zip(&lb) {
            assert!(same(l * 8.0, *m), "segment {}: {l} ×8 against {m}", x["id"]);
        }
        assert!(
            same(f(&x["area_3d"]) * 64.0, f(&y["area_3d"])),
            "segment {}",
            x["id"]
        );
    }
    let (ca, cb) = (
        a["seams"].as_array().expect("seams"),
        b["seams"].as_array().expect("seams"),
    );
    assert_eq!(ca.len(), cb.len());
    for (x, y) in ca.iter().zip(cb) {
        assert_eq!(x["pieces"], y["pieces"]);
        assert!(same(f(&x["length_3d"]) * 8.0, f(&y["length_3d"])));
        assert_eq!(x["mismatch"], y["mismatch"]);
    }
}

/// A scan in metres with `units = "m"` gives the patterns, in mm, of the
/// same scan scaled ×1000 in mm; without the key the size is flagged.
#[test]
fn units_convert_to_millimetres_and_implausible_sizes_are_flagged() {
    let input = shared_mesh!("head.off");
    let (mesh, _) = read(&input, &ReadOptions::default()).expect("head reads");
    let dir = tempfile::tempdir().expect("temp dir");
    // head.off is 17.4 units across. Scaled by 1/1024 (exact) it is a
    // 17 mm part written in metres; ×1000 (one rounding per coordinate)
    // the same part in mm. Read as mm, the metre file is 0.017 mm across.
    let metres = scaled(&mesh, 1.0 / 1024.0);
    let mm = scaled(&metres, 1000.0);
    let (m_file, mm_file) = (
        dir.path().join("head_m.off"),
        dir.path().join("head_mm.off"),
    );
    write_off(&m_file, &metres).expect("write");
    write_off(&mm_file, &mm).expect("write");
    // The minimax descent off in both: stopped at its iteration cap, it
    // takes another path from coordinates that differ in their last
    // digits (edge_max 0.05302 against 0.05297 when written), and this
    // test is of the conversion, which must be exact; the descent's own
    // unit test scales by a power of two.
    let minimax_off = "[flatten]\nminimax_iterations = 0\n";
    let config = dir.path().join("m.toml");
    std::fs::write(&config, format!("[mesh]\nunits = \"m\"\n{minimax_off}")).expect("write");
    let config_mm = dir.path().join("mm.toml");
    std::fs::write(&config_mm, minimax_off).expect("write");
    let out = dir.path().join("out");
    let run_m = segment(&[&m_file], &out, Some(&config));
    let run_mm = segment(&[&mm_file], &out, Some(&config_mm));
    assert!(run_m.status.success() && run_mm.status.success());
    let (rm, rmm) = (report(&out.join("head_m")), report(&out.join("head_mm")));
    assert_eq!(rm["summary"]["units"], "m");
    // declared in metres, the scan is plausible: no size warning (head's
    // seam warning is the same in either unit)
    let warnings = |r: &serde_json::Value| -> Vec<String> {
        r["summary"]["warnings"]
            .as_array()
            .expect("warnings")
            .iter()
            .map(|w| w.as_str().expect("text").to_owned())
            .collect()
    };
    assert!(
        warnings(&rm).iter().all(|w| w.contains("seam_tolerance")),
        "{}",
        rm["summary"]
    );
    assert_eq!(warnings(&rm).len(), warnings(&rmm).len());
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1e-12);
    let (sm, smm) = (
        rm["segments"].as_array().expect("segments"),
        rmm["segments"].as_array().expect("segments"),
    );
    assert_eq!(sm.len(), smm.len());
    for (a, b) in sm.iter().zip(smm) {
        assert!(
            close(f(&a["area_3d"]), f(&b["area_3d"])),
            "{} vs {}",
            a["area_3d"],
            b["area_3d"]
        );
        assert!(
            close(
                f(&a["distortion"]["edge_max"]),
                f(&b["distortion"]["edge_max"])
            ),
            "{} vs {}",
            a["distortion"]["edge_max"],
            b["distortion"]["edge_max"]
        );
        // the DXF drawings, in mm, are the same (but for the text and the
        // grain line beside it: the labels name the jobs, head_m and
        // head_mm, and are sized to fit)
        let dxf = |r: &Path, s: &serde_json::Value| {
            std::fs::read_to_string(r.join(s["files"]["dxf"].as_str().expect("dxf"))).expect("dxf")
        };
        let (da, db) = (dxf(&out.join("head_m"), a), dxf(&out.join("head_mm"), b));
        let nums = |t: &str| -> Vec<f64> {
            t.split("\n  0\n")
                .filter(|e| !e.starts_with("TEXT\n") && !e.contains("  8\nGRAIN\n"))
                .flat_map(|entity| entity.lines().filter_map(|l| l.trim().parse().ok()))
                .collect()
        };
        let (na, nb) = (nums(&da), nums(&db));
        assert_eq!(na.len(), nb.len());
        assert!(
            na.iter()
                .zip(&nb)
                .all(|(x, y)| (x - y).abs() <= 1e-6 * x.abs().max(1.0))
        );
    }
    // The metre file read as mm (no key): 2 mm across, flagged in the
    // report and the log, naming metres.
    let run = segment(&[&m_file], &dir.path().join("out2"), None);
    let r = report(&dir.path().join("out2/head_m"));
    let warnings = r["summary"]["warnings"].as_array().expect("warnings");
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().is_some_and(|w| w.contains("units = \"m\""))),
        "{warnings:?}"
    );
    let log = String::from_utf8_lossy(&run.stderr);
    assert!(
        log.contains("WARN") && log.contains("implausibly small"),
        "{log}"
    );
}

/// A job whose pieces miss the target is `cuttable`, logged at WARN, and
/// with `accept = "target"` the one-shot command exits 1 (the folder is
/// still written, for a person to look at).
#[test]
fn a_job_missing_the_target_is_cuttable_and_refused_by_accept_target() {
    let input = shared_mesh!("head.off");
    let dir = tempfile::tempdir().expect("temp dir");
    let run = segment(&[&input], &dir.path().join("a"), None);
    assert!(run.status.success());
    let r = report(&dir.path().join("a/head"));
    assert_eq!(r["summary"]["verdict"], "cuttable");
    assert!(f(&r["summary"]["worst_edge_max"]) > f(&r["summary"]["edge_max_target"]));
    let log = String::from_utf8_lossy(&run.stderr);
    assert!(
        log.lines()
            .any(|l| l.contains("WARN") && l.contains("cuttable")),
        "{log}"
    );
    let config = dir.path().join("strict.toml");
    std::fs::write(&config, "[jobs]\naccept = \"target\"\n").expect("write");
    let run = segment(&[&input], &dir.path().join("b"), Some(&config));
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("below jobs.accept"), "{err}");
    assert!(dir.path().join("b/head/report.json").is_file());
}

/// The report's seam figures are those of the written OBJs: for two pieces,
/// the boundary edges of each whose ends lie (bit for bit) on a boundary
/// edge of the other are the seam; their 2D lengths from the `vt`s are the
/// sides. head.off's sides are also within the default `seam_tolerance`
/// (0.5 %) of each other and of the curve's 3D length (from the OBJs'
/// `v`s).
#[test]
fn seam_sides_recomputed_from_the_objs_match_the_report() {
    seams_from_the_objs("head.off", Some(0.005));
}

/// The sides of every seam of holes.off, recomputed from the OBJs, are
/// within the default `seam_tolerance` (0.5 %) of each other and of the
/// curve's 3D length: `hold_seams` at the default weight, made stronger
/// where a piece still misses (fandisk's piece 5 was 3.2 % off held at the
/// default weight alone; fandisk is checked with the closed scans).
#[test]
fn holes_seams_match_their_3d_length_within_the_tolerance() {
    seams_from_the_objs("holes.off", Some(0.005));
}

/// Segments the shared mesh `name` and checks its seams
/// ([`seams_match_the_objs`]).
fn seams_from_the_objs(name: &str, tolerance: Option<f64>) {
    let input = shared_mesh!(name);
    let out = tempfile::tempdir().expect("temp dir");
    let run = segment(&[&input], out.path(), None);
    assert!(run.status.success());
    seams_match_the_objs(&out.path().join(name.trim_end_matches(".off")), tolerance);
}

/// Checks the seam figures of the job in `dir` against its OBJs; with
/// `tolerance`, also that every seam's sides and 3D length agree within it,
/// and every dart's and disk seam's as reported (both sides in one piece,
/// which the OBJ bears out: they are among its outline edges that lie
/// twice on one 3D segment).
fn seams_match_the_objs(dir: &Path, tolerance: Option<f64>) {
    let name = dir.display();
    let r = report(dir);
    type Edge = ([u64; 3], [u64; 3]);
    let key = |p: [f64; 3]| p.map(f64::to_bits);
    // per piece: boundary edges (3D ends, as bits) with their 2D and 3D
    // lengths
    let outlines: Vec<Vec<(Edge, (f64, f64))>> = r["segments"]
        .as_array()
        .expect("segments")
        .iter()
        .map(|s| {
            let obj = dir.join(s["files"]["obj"].as_str().expect("obj"));
            let (v, vt, tris) =
                crate::support::parse_obj(&std::fs::read_to_string(obj).expect("obj"));
            let mut count: std::collections::HashMap<[usize; 2], usize> = Default::default();
            for t in &tris {
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    *count.entry([a.min(b), a.max(b)]).or_default() += 1;
                }
            }
            count
                .into_iter()
                .filter(|&(_, n)| n == 1)
                .map(|([a, b], _)| {
                    let (ka, kb) = (key(v[a]), key(v[b]));
                    let l2 = ((vt[a][0] - vt[b][0]).powi(2) + (vt[a][1] - vt[b][1]).powi(2)).sqrt();
                    let l3 = (0..3)
                        .map(|d| (v[a][d] - v[b][d]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    ((ka.min(kb), ka.max(kb)), (l2, l3))
                })
                .collect()
        })
        .collect();
    let k = f(&r["summary"]["mm_per_unit"]);
    // per piece: the 2D length (mm) of the outline edges that lie twice on
    // one 3D segment (the sides of its darts and disk seams)
    let doubled: Vec<f64> = outlines
        .iter()
        .map(|edges| {
            let mut n: std::collections::HashMap<Edge, usize> = Default::default();
            for (e, _) in edges {
                *n.entry(*e).or_default() += 1;
            }
            edges
                .iter()
                .filter(|(e, _)| n[e] == 2)
                .map(|(_, (l2, _))| k * l2)
                .sum()
        })
        .collect();
    let inner: Vec<&serde_json::Value> = r["seams"]
        .as_array()
        .expect("seams")
        .iter()
        .filter(|s| s["kind"] != "seam")
        .collect();
    for (p, &length) in doubled.iter().enumerate() {
        let reported: f64 = inner
            .iter()
            .filter(|s| u(&s["pieces"][0]) as usize == p)
            .map(|s| f(&s["sides_2d"][0]) + f(&s["sides_2d"][1]))
            .sum();
        // (at most: an input's unwelded crack lies twice on its segments
        // too, elephant's piece 6 over 0.18 mm)
        assert!(
            reported <= length + 1e-9 * length.max(1.0),
            "{name} piece {p}: its darts' and disk seams' sides are {reported} mm reported, \
             its outline edges that lie twice on one 3D segment {length} mm in the OBJ"
        );
    }
    if let Some(tolerance) = tolerance {
        for s in &inner {
            // (recomputed from the sides, not the report's mismatch)
            let (a, b, l3) = (
                f(&s["sides_2d"][0]),
                f(&s["sides_2d"][1]),
                f(&s["length_3d"]),
            );
            let off = [a - b, a - l3, b - l3].map(|d| d.abs() / l3);
            assert!(
                off.iter().all(|&o| o <= tolerance),
                "{name}: {} of piece {}: sides {a} and {b} mm, 3D {l3} mm",
                s["kind"],
                s["pieces"][0]
            );
        }
    }
    let pieces: Vec<std::collections::HashMap<Edge, (f64, f64)>> = outlines
        .into_iter()
        .map(|edges| edges.into_iter().collect())
        .collect();
    let seams: Vec<&serde_json::Value> = r["seams"]
        .as_array()
        .expect("seams")
        .iter()
        .filter(|s| s["kind"] == "seam")
        .collect();
    assert!(!seams.is_empty(), "{name} is cut: it has seams");
    for s in seams {
        let [a, b] = [0, 1].map(|i| u(&s["pieces"][i]) as usize);
        // (2D, 3D) length of piece x's side towards y, in mm
        let side = |x: usize, y: usize| -> (f64, f64) {
            pieces[x]
                .iter()
                .filter(|(e, _)| pieces[y].contains_key(e))
                .fold((0.0, 0.0), |acc, (_, l)| (acc.0 + k * l.0, acc.1 + k * l.1))
        };
        for (i, (x, y)) in [(a, b), (b, a)].into_iter().enumerate() {
            let (mine, reported) = (side(x, y).0, f(&s["sides_2d"][i]));
            assert!(
                (mine - reported).abs() <= 1e-9 * reported.max(1.0),
                "seam {a}-{b} side {i}: {mine} from the OBJs, {reported} reported"
            );
        }
        if let Some(tolerance) = tolerance {
            let ((la, l3), (lb, _)) = (side(a, b), side(b, a));
            let off = [la - lb, la - l3, lb - l3].map(|d| d.abs() / l3);
            assert!(
                off.iter().all(|&o| o <= tolerance),
                "{name} seam {a}-{b}: sides {la} and {lb} mm, 3D {l3} mm"
            );
        }
        let worst = f(&r["summary"]["worst_seam_mismatch"]);
        assert!(f(&s["mismatch"]) <= worst);
    }
}

/// A one-sided band (a Möbius strip of 60 × 4 quads, 200 mm across) is
/// cut open where its triangles disagree, flattened, and the report says
/// that cut was made.
#[test]
fn a_one_sided_band_is_cut_open_and_the_report_says_so() {
    let (around, across) = (60usize, 4usize);
    let mut positions = Vec::new();
    for i in 0..around {
        let a = std::f64::consts::TAU * i as f64 / around as f64;
        for j in 0..=across {
            let s = 20.0 * (j as f64 / across as f64 - 0.5);
            let r = 100.0 + s * (a / 2.0).cos();
            positions.push([r * a.cos(), r * a.sin(), s * (a / 2.0).sin()]);
        }
    }
    let id = |i: usize, j: usize| (i * (across + 1) + j) as u32;
    let mut triangles = Vec::new();
    for i in 0..around {
        for j in 0..across {
            // the last column meets the first turned over: j ↔ across − j
            let (c, d) = if i + 1 < around {
                (id(i + 1, j), id(i + 1, j + 1))
            } else {
                (id(0, across - j), id(0, across - j - 1))
            };
            triangles.push([id(i, j), c, d]);
            triangles.push([id(i, j), d, id(i, j + 1)]);
        }
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let input = dir.path().join("band.off");
    write_off(&input, &Mesh::new(positions, triangles)).expect("write");
    let out = dir.path().join("out");
    let run = segment(&[&input], &out, None);
    let job = out.join("band");
    assert_complete(&run, &job);
    let r = report(&job);
    assert_eq!(u(&r["whole"]["non_orientable_components"]), 1);
    let warnings = r["summary"]["warnings"].to_string();
    assert!(warnings.contains("cannot be oriented"), "{warnings}");
    // and `inspect` says so too
    let inspected = std::process::Command::new(env!("CARGO_BIN_EXE_flatcut"))
        .arg("inspect")
        .arg(&input)
        .output()
        .expect("the flatcut binary runs");
    let text = String::from_utf8_lossy(&inspected.stdout);
    assert!(
        text.contains("non-orientable components 1: one-sided"),
        "{text}"
    );
}
