//! End to end on the large scans of issue 14: `flatcut segment` (the real
//! binary, the default configuration or `FLATCUT_BENCH_CONFIG`) on
//! - a ~1M-triangle open scan: three_peaks.off from the shared meshes
//!   (3,671 triangles) subdivided 1 → 4 four times by edge midpoints
//!   (`testing::subdivide`: the same surface, 939,776 triangles), written
//!   as a binary STL as a scanner would;
//! - the 871k-triangle dragon (`dragon_vrip.ply` from `fetch-large.sh`).
//!
//! Each is skipped with a message when its file is missing. Prints the
//! CLI's own line (wall time, peak RSS, pieces, verdict, worst edge_max)
//! and the report's stage timings. A plain binary rather than criterion:
//! one run takes minutes, and criterion would repeat it ten times.
//! `cargo bench --bench scan`; `FLATCUT_BENCH_CONFIG=off.toml` for a
//! before/after on one build (e.g. `[flatten] coarse_from_triangles = 0`).
use std::path::Path;
use std::process::Command;

use flatcut::mesh::{ReadOptions, read, write_stl};
use flatcut::testing::subdivide;

fn segment(input: &Path, out: &Path) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_flatcut"));
    cmd.arg("segment").arg(input).arg("--out").arg(out);
    if let Some(config) = std::env::var_os("FLATCUT_BENCH_CONFIG") {
        cmd.arg("--config").arg(config);
    }
    let output = cmd.output().expect("flatcut runs");
    print!("{}", String::from_utf8_lossy(&output.stdout));
    let Some(report) = std::fs::read_dir(out)
        .ok()
        .and_then(|mut d| d.next())
        .and_then(|e| std::fs::read_to_string(e.ok()?.path().join("report.json")).ok())
    else {
        eprintln!("no report for {}", input.display());
        return;
    };
    let report: serde_json::Value = serde_json::from_str(&report).expect("report.json parses");
    println!("  timings_ms {}", report["timings_ms"]);
}

fn main() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    if let Some(peaks) = flatcut::testing::shared_meshes().map(|d| d.join("three_peaks.off")) {
        match read(&peaks, &ReadOptions::default()) {
            Ok((mesh, _)) => {
                let fine = (0..4).fold(mesh, |m, _| subdivide(&m));
                let stl = tmp.path().join("three_peaks_x256.stl");
                write_stl(&stl, &fine, true).expect("the STL is written");
                println!("three_peaks x256: {} triangles", fine.triangle_count());
                segment(&stl, &tmp.path().join("peaks"));
            }
            Err(e) => eprintln!("SKIPPED: {}: {e}", peaks.display()),
        }
    }
    if let Some(dragon) = flatcut::testing::large_mesh("dragon_vrip.ply") {
        segment(&dragon, &tmp.path().join("dragon"));
    }
}
