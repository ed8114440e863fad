//! `flatcut evaluate`: the page's figures are those `flatcut segment`
//! writes in report.json for the same mesh, the baseline row has
//! flatcut's piece count, and the curve is drawn.
use std::path::Path;

use crate::support::{flatcut_ok, report, segment_with};

/// The cells of the Results row of `mesh` and `method`.
fn row<'p>(page: &'p str, mesh: &str, method: &str) -> Vec<&'p str> {
    let head = format!("| {mesh} |");
    page.lines()
        .skip_while(|l| !l.starts_with("## Results"))
        .find(|l| l.starts_with(&head) && l.split('|').nth(3).is_some_and(|m| m.trim() == method))
        .unwrap_or_else(|| panic!("no row {mesh} / {method} in:\n{page}"))
        .split('|')
        .map(str::trim)
        .collect()
}

/// `cell` is `want` to the page's 4 significant digits.
fn close(cell: &str, want: f64, what: &str) {
    let got: f64 = cell.parse().unwrap_or_else(|_| panic!("{what}: {cell:?}"));
    assert!(
        (got - want).abs() <= 5e-4 * want.abs() + 1e-12,
        "{what}: page {got}, report {want}"
    );
}

#[test]
fn the_page_matches_what_segment_writes() {
    let head = shared_mesh!("head.off");
    let peaks = shared_mesh!("three_peaks.off");
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("docs/EVALUATION.md");
    let work = dir.path().join("work");
    let args: [&std::ffi::OsStr; 9] = [
        "evaluate".as_ref(),
        head.as_ref(),
        peaks.as_ref(),
        "--out".as_ref(),
        page.as_ref(),
        "--work".as_ref(),
        work.as_ref(),
        "--curve".as_ref(),
        "4".as_ref(),
    ];
    flatcut_ok(args);
    let text = std::fs::read_to_string(&page).unwrap();
    for (mesh, path) in [("head.off", &head), ("three_peaks.off", &peaks)] {
        let out = dir.path().join(format!("seg-{mesh}"));
        let seg = segment_with(&[path.as_path()], &out, None);
        assert!(seg.status.success());
        let r = report(&out.join(Path::new(mesh).file_stem().unwrap()));
        let s = &r["summary"];
        let cells = row(&text, mesh, "flatcut");
        // | mesh | F | method | pieces | verdict | edge_max | p99 | rms | flips | overlaps | mismatch | cut | seams | time | peak |
        assert_eq!(cells[2], r["whole"]["triangles"].to_string());
        assert_eq!(cells[4], s["pieces"].to_string());
        assert_eq!(cells[5], s["verdict"].as_str().unwrap());
        close(
            cells[6],
            s["worst_edge_max"].as_f64().unwrap(),
            "worst edge_max",
        );
        close(
            cells[7],
            s["worst_edge_p99"].as_f64().unwrap(),
            "worst edge_p99",
        );
        close(cells[8], s["edge_rms"].as_f64().unwrap(), "edge_rms");
        assert_eq!(cells[9], s["flipped"].to_string());
        let seams: f64 = r["seams"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x["length_3d"].as_f64().unwrap())
            .sum();
        close(cells[13], seams, "seam length");
        let blind = format!("feature-blind, at most {} pieces", s["pieces"]);
        assert_eq!(
            row(&text, mesh, &blind)[4],
            s["pieces"].to_string(),
            "same piece count"
        );
        row(&text, mesh, "paper's cuts alone");
    }
    assert!(text.contains("The peers were not run"));
    let svg = std::fs::read_to_string(dir.path().join("docs/evaluation_curve.svg")).unwrap();
    assert_eq!(
        svg.matches("font-weight=\"bold\"").count(),
        2,
        "a panel per mesh"
    );
}
