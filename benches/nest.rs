//! Nesting measurement (issue 16's table): for each finished job folder in
//! `FLATCUT_NEST_JOBS` (paths separated by `:`), its pieces read back from
//! `patterns/*.dxf`, nested on a sheet of width `1.5 √(pieces' area)`
//! rounded up to 50 mm (and at least the widest piece's narrowest width
//! plus the spacing), 3 mm spacing, free rotation: the baseline (bounding
//! boxes on shelves) and flatcut's search at `FLATCUT_NEST_MS` (default
//! 500 ms), each checked by `nest::check`; utilisation and time per job.
//! With `FLATCUT_NEST_EXPORT=DIR`, each job's pieces and sheet are also
//! written as `DIR/<job>.json` for `benches/nest_sparrow.py` (sparrow, via
//! its Python binding spyrrow, on the same pieces).
//!
//! `FLATCUT_NEST_JOBS=a:b cargo bench --bench nest`
use std::path::PathBuf;

use flatcut::export::nest::read_job_pieces;
use flatcut::nest::{NestParams, Rotations, check::check, nest, shelf};

fn main() {
    let Some(jobs) = std::env::var_os("FLATCUT_NEST_JOBS") else {
        eprintln!("SKIPPED: set FLATCUT_NEST_JOBS to job folders (':'-separated)");
        return;
    };
    let ms: u64 = std::env::var("FLATCUT_NEST_MS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(500);
    let export = std::env::var_os("FLATCUT_NEST_EXPORT").map(PathBuf::from);
    println!("job\tpieces\tsheet_mm\tshelf_util\tshelf_ms\tflatcut_util\tflatcut_ms\tlength_mm");
    for dir in std::env::split_paths(&jobs) {
        let job = dir
            .file_name()
            .map_or_else(|| "job".into(), |n| n.to_string_lossy().into_owned());
        let pieces = read_job_pieces(&dir, &job, 0).expect("job pieces");
        let spacing = 3.0;
        let area: f64 = pieces.iter().map(|p| p.area()).sum();
        let widest = pieces
            .iter()
            .map(|p| {
                (0..180)
                    .map(|d| {
                        let (s, c) = (d as f64).to_radians().sin_cos();
                        let ys = p.outline.iter().map(|q| s * q[0] + c * q[1]);
                        let (lo, hi) =
                            ys.fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(y), b.max(y)));
                        hi - lo
                    })
                    .fold(f64::MAX, f64::min)
            })
            .fold(0.0, f64::max);
        let width = ((1.5 * area.sqrt()).max(widest + 2.0 * spacing + 1.0) / 50.0).ceil() * 50.0;
        let params = NestParams {
            sheet_width_mm: width,
            spacing_mm: spacing,
            rotations: Rotations::Free,
            time_limit_ms: ms,
            mirror: false,
        };
        let base = shelf::nest(&pieces, &params).expect("shelf nest");
        check(&pieces, &params, &base).expect("shelf nest checks");
        let ours = nest(&pieces, &params).expect("flatcut nest");
        check(&pieces, &params, &ours).expect("flatcut nest checks");
        println!(
            "{job}\t{}\t{width}\t{:.3}\t{:.1}\t{:.3}\t{:.1}\t{:.1}",
            pieces.len(),
            base.utilisation,
            base.ms,
            ours.utilisation,
            ours.ms,
            ours.length_mm
        );
        if let Some(out) = &export {
            std::fs::create_dir_all(out).unwrap();
            let value = serde_json::json!({
                "job": job,
                "sheet_width_mm": width,
                "spacing_mm": spacing,
                "pieces": pieces.iter().map(|p| &p.outline).collect::<Vec<_>>(),
            });
            std::fs::write(out.join(format!("{job}.json")), value.to_string()).unwrap();
        }
    }
}
