//! `flatcut segment` as a user runs it: one complete job folder per input,
//! deterministic reports, and exit code 1 when an input fails while the
//! others are still written.

use std::path::Path;

use flatcut::mesh::{ReadOptions, read};

use crate::support::{report, segment_with};

fn segment(inputs: &[&Path], out: &Path) -> std::process::Output {
    segment_with(inputs, out, None)
}

#[test]
fn head_scan_gives_a_complete_job_folder() {
    let input = shared_mesh!("head.off");
    let out = tempfile::tempdir().expect("temp dir");
    let run = segment(&[&input], out.path());
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let job = out.path().join("head");
    let r = report(&job);
    assert_eq!(r["input"]["file"], "head.off");
    assert_eq!(r["whole"]["triangles"].as_u64(), Some(2918));
    let segments = r["segments"].as_array().expect("segments array");
    assert!(!segments.is_empty());
    let mut triangles = 0;
    let mut area = 0.0;
    for s in segments {
        for kind in ["svg", "dxf"] {
            let f = job.join(s["files"][kind].as_str().expect("pattern file named"));
            assert!(
                std::fs::metadata(&f).is_ok_and(|m| m.len() > 100),
                "{}",
                f.display()
            );
        }
        let obj = job.join(s["files"]["obj"].as_str().expect("obj file named"));
        let (mesh, _) = read(&obj, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            mesh.triangle_count() as u64,
            s["triangles"].as_u64().unwrap_or(0)
        );
        assert!(std::fs::read_to_string(&obj).is_ok_and(|t| t.contains("\nvt ")));
        triangles += mesh.triangle_count();
        area += s["area_3d"].as_f64().unwrap_or(0.0);
        let d = &s["distortion"];
        for key in [
            "edge_rms",
            "edge_max",
            "area_ratio",
            "stretch_max",
            "flipped",
            "overlaps",
        ] {
            assert!(d[key].is_number(), "distortion.{key} missing: {d}");
        }
    }
    let whole_area = r["whole"]["area"].as_f64().unwrap_or(0.0);
    assert!(
        (area - whole_area).abs() < 1e-9 * whole_area,
        "{area} vs {whole_area}"
    );
    assert!(triangles >= 2918);
    let (ply, _) =
        read(&job.join("segmented.ply"), &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        ply.triangle_count(),
        segments
            .iter()
            .map(|s| s["triangles"].as_u64().unwrap_or(0) as usize)
            .sum::<usize>()
    );
    // The nest: every piece on the default sheet, checked on the outlines
    // read back from the job's DXFs, and drawn in nest.svg / nest.dxf.
    let nest = &r["nest"];
    assert_eq!(nest["status"], "nested", "{nest}");
    let pieces = flatcut::export::nest::read_job_pieces(&job, "head", 0).unwrap();
    assert_eq!(pieces.len(), segments.len());
    let params = flatcut::nest::NestParams::default();
    let placements: Vec<flatcut::nest::Placement> =
        serde_json::from_value(nest["placements"].clone()).expect("placements");
    let length = nest["length_mm"].as_f64().unwrap();
    flatcut::nest::check::check_placements(&pieces, &params, length, &placements)
        .unwrap_or_else(|v| panic!("{v}"));
    let area: f64 = pieces.iter().map(|p| p.area()).sum();
    let util = nest["utilisation"].as_f64().unwrap();
    assert!((util - area / (length * 1500.0)).abs() < 1e-6, "{util}");
    assert!(nest["ms"].as_f64().is_some_and(|ms| ms > 0.0));
    let svg = std::fs::read_to_string(job.join("nest.svg")).unwrap();
    assert_eq!(svg.matches("<path ").count(), pieces.len());
    let dxf = dxf::Drawing::load_file(job.join("nest.dxf")).unwrap();
    assert_eq!(
        dxf.entities().count(),
        1 + 2 * pieces.len(),
        "sheet, pieces, labels"
    );
    // Nothing but the job folder is left in OUT (no temporary folders).
    let names: Vec<_> = std::fs::read_dir(out.path())
        .expect("list out")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("head")]);
}

#[test]
fn same_input_gives_the_same_report_apart_from_timings() {
    let input = shared_mesh!("patch-01.off");
    let out = tempfile::tempdir().expect("temp dir");
    let mut reports = Vec::new();
    for _ in 0..2 {
        let run = segment(&[&input], out.path());
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let mut r = report(&out.path().join("patch-01"));
        r["timings_ms"] = serde_json::Value::Null;
        r["whole"]["read_ms"] = serde_json::Value::Null;
        // the nest is bounded by time, not by iterations: like the
        // timings, it depends on the machine's speed
        r["nest"] = serde_json::Value::Null;
        reports.push(r);
    }
    assert_eq!(reports[0], reports[1]);
}

#[test]
fn one_bad_input_fails_the_run_but_not_the_others() {
    let good = shared_mesh!("patch-01.off");
    let dir = tempfile::tempdir().expect("temp dir");
    let bad = dir.path().join("broken.stl");
    std::fs::write(&bad, b"solid x\nfacet normal 0 0 1\n").expect("write bad input");
    let out = dir.path().join("out");
    let run = segment(&[&bad, &good], &out);
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{err}");
    assert!(err.contains("broken.stl"), "{err}");
    assert!(out.join("patch-01").join("report.json").is_file());
    assert!(!out.join("broken").exists());
    assert!(bad.exists(), "the bad input is kept");
}

/// A file whose name holds a newline and a tab is named on one line:
/// its refusal on stderr and its record on stdout (two tab-separated
/// fields for a failed job), the control characters escaped.
#[test]
fn a_name_with_control_characters_stays_on_one_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let bad = dir.path().join("bad\nna\tme.off");
    std::fs::write(&bad, b"garbage").expect("write");
    let run = segment(&[&bad], &dir.path().join("out"));
    assert_eq!(run.status.code(), Some(1));
    let (out, err) = (
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr),
    );
    assert_eq!(out.lines().count(), 1, "{out}");
    assert_eq!(out.trim_end().split('\t').count(), 2, "{out}");
    assert!(out.contains("bad\\nna\\tme.off"), "{out}");
    let refusal: Vec<&str> = err.lines().filter(|l| l.contains("bad\\nna")).collect();
    assert_eq!(refusal.len(), 1, "{err}");
    assert!(refusal[0].starts_with("flatcut: "), "{err}");
    assert!(!err.lines().any(|l| l.starts_with("na")), "{err}");
}

/// A file over the size limit is refused before any of it is read: a
/// sparse 64 GiB file (no disk used) was hashed whole first, 73 s for
/// 32 GiB, before the reader said it was too large.
#[test]
fn a_file_over_the_size_limit_is_refused_before_it_is_read() {
    let dir = tempfile::tempdir().expect("temp dir");
    let huge = dir.path().join("huge.stl");
    std::fs::File::create(&huge)
        .and_then(|f| f.set_len(64 << 30))
        .expect("a sparse file");
    let out = dir.path().join("out");
    let start = std::time::Instant::now();
    let run = segment(&[&huge], &out);
    let secs = start.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{err}");
    assert!(
        err.contains("huge.stl") && err.contains("over the configured limit"),
        "{err}"
    );
    assert!(secs < 10.0, "refused after {secs:.1} s");
}

#[test]
fn developable_cylinder_comes_out_as_one_piece() {
    let input = shared_mesh!("cylinder_locally_refined.off");
    let out = tempfile::tempdir().expect("temp dir");
    let run = segment(&[&input], out.path());
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let r = report(&out.path().join("cylinder_locally_refined"));
    let segments = r["segments"].as_array().expect("segments array");
    assert_eq!(segments.len(), 1, "{}", r["refused_cuts"]);
    let d = &segments[0]["distortion"];
    assert!(d["edge_rms"].as_f64().is_some_and(|e| e <= 0.002), "{d}");
    assert_eq!(
        (d["flipped"].as_u64(), d["overlaps"].as_u64()),
        (Some(0), Some(0)),
        "{d}"
    );
}

/// Every segment of the face scans can be cut (no flipped triangle, no
/// boundary overlap), and either meets the target or is named in the report
/// with its `edge_max`; the flags agree with the figures. (mannequin-devil
/// keeps an unusable piece, so its job is defective: `accept = "any"` lets
/// the command exit 0.)
#[test]
fn face_scans_give_patterns_without_flaws_and_name_the_misses() {
    let inputs = [
        shared_mesh!("head.off"),
        shared_mesh!("holes.off"),
        shared_mesh!("mannequin-devil.off"),
    ];
    let out = tempfile::tempdir().expect("temp dir");
    let refs: Vec<&Path> = inputs.iter().map(|p| p.as_path()).collect();
    let any = out.path().join("any.toml");
    std::fs::write(&any, "[jobs]\naccept = \"any\"\n").expect("write");
    let run = segment_with(&refs, out.path(), Some(&any));
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for name in ["head", "holes", "mannequin-devil"] {
        let r = report(&out.path().join(name));
        let target = r["params"]["refine"]["edge_max_target"]
            .as_f64()
            .expect("target");
        let refused = r["refused_cuts"].as_array().expect("refused_cuts");
        let segments = r["segments"].as_array().expect("segments array");
        assert!(segments.len() >= 2, "{name}: {refused:?}");
        for s in segments {
            let d = &s["distortion"];
            let edge_max = d["edge_max"].as_f64().expect("edge_max");
            let flaws = (d["flipped"].as_u64(), d["overlaps"].as_u64());
            assert_eq!(flaws, (Some(0), Some(0)), "{name}: segment {}", s["id"]);
            let meets = edge_max <= target;
            assert_eq!(s["meets_target"].as_bool(), Some(meets), "{name}: {s}");
            let excess = s["edge_max_excess"].as_f64().expect("edge_max_excess");
            assert!((excess - (edge_max - target).max(0.0)).abs() < 1e-12);
            if !meets {
                assert!(
                    refused.iter().any(|r| r["kind"] == "misses_target"
                        && r["segment"] == s["id"]
                        && r["edge_max"].as_f64() == Some(edge_max)
                        && r["message"]
                            .as_str()
                            .is_some_and(|m| m.contains("misses the target"))),
                    "{name}: segment {} not in {refused:?}",
                    s["id"]
                );
            }
        }
    }
}
