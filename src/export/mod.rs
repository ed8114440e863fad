//! The job folder's files (CONTRACT.md "One job's output"): each segment as
//! an OBJ with its pattern's UVs, the whole cut mesh coloured by segment, and
//! `report.json`. Everything is written inside the job's temporary folder;
//! the caller publishes the folder whole.
//!
//! Pattern exports (`patterns/segment_NN.svg`, `.dxf`, `preview.png`): each
//! writer takes the pattern data and a path. Patterns are in input units;
//! `mm_per_unit` (1 for millimetre input) converts them to the millimetres
//! every pattern export is written in.
mod allowance;
pub mod colour;
pub mod dxf;
mod grain;
pub mod labels;
pub mod nest;
pub mod notches;
pub mod piece;
pub mod preview;
pub mod seams;
mod segment;
pub mod svg;

use std::collections::BTreeMap;
use std::path::Path;

use rayon::prelude::*;

use crate::cut::Segment;
use crate::error::{Error, Result};
use crate::mesh::{Mesh, PlyColors, PlyEncoding, write_obj, write_ply};
use crate::params::PatternParams;
use crate::report::Report;
use piece::CutPiece;
use seams::Seam;
pub use segment::SegmentPattern;

/// The file of segment `id` in folder `dir` with extension `ext`, as a path
/// relative to the job folder.
pub fn segment_file(dir: &str, id: usize, ext: &str) -> String {
    format!("{dir}/segment_{id:02}.{ext}")
}

/// A colour per segment, well apart for neighbouring ids (golden-angle hues).
pub fn segment_color(id: usize) -> [u8; 3] {
    let h = (id as f64 * 137.507_764) % 360.0;
    let (s, v) = (0.65, 0.92);
    let c = v * s;
    let x = c * (1.0 - ((h / 60.0) % 2.0 - 1.0).abs());
    let (r, g, b) = match (h / 60.0) as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    [r, g, b].map(|t| ((t + m) * 255.0).round() as u8)
}

/// What the pattern exports need of a flattened segment.
fn view_of(p: &SegmentPattern) -> svg::PatternView<'_> {
    svg::PatternView {
        id: p.id,
        mesh: &p.disk.mesh,
        pattern: &p.pattern,
        seams: &p.seams,
    }
}

/// What [`write_segments`] wrote.
pub struct Written {
    /// Per segment, the files written, relative to the job folder.
    pub files: Vec<BTreeMap<&'static str, String>>,
    /// Per segment, the notches of its cut files.
    pub notches: Vec<usize>,
    /// Per segment, its cut-file geometry (what the nest lays out).
    pub pieces: Vec<CutPiece>,
}

/// What the cut files of a job are made of besides its patterns.
#[derive(Clone, Copy, Debug)]
pub struct CutFiles<'a> {
    /// Every seam's two sides ([`seams::sides`]).
    pub seams: &'a [Seam],
    pub params: &'a PatternParams,
    /// The job's name, heading each label.
    pub job: &'a str,
    /// The stretch colours of the SVGs and the preview.
    pub scale: colour::Scale,
}

/// The cut-file geometry of every piece (`patterns[i].id == i`), in mm
/// (`k` mm per input unit).
pub fn cut_pieces(patterns: &[SegmentPattern], files: &CutFiles, k: f64) -> Vec<CutPiece> {
    let notches = notches::place_all(patterns, files.seams, files.params.notch_spacing_mm, k);
    patterns
        .par_iter()
        .zip(notches)
        .map(|(p, n)| CutPiece::build(&view_of(p), files.seams, n, files.params, files.job, k))
        .collect()
}

/// Writes, for every segment, `segments/segment_NN.obj` (the segment opened
/// into a disk, one `vt` per vertex) and `patterns/segment_NN.svg` and
/// `.dxf` (the cut files, in mm: `mm_per_unit` is 1 for millimetre input),
/// then `preview.png` and `segmented.ply`.
pub fn write_segments(
    job_dir: &Path,
    segments: &[Segment],
    patterns: &[SegmentPattern],
    cut_files: &CutFiles,
    mm_per_unit: f64,
) -> Result<Written> {
    let scale = cut_files.scale;
    create_dir(&job_dir.join("segments"))?;
    create_dir(&job_dir.join("patterns"))?;
    let pieces = cut_pieces(patterns, cut_files, mm_per_unit);
    let files = patterns
        .par_iter()
        .zip(&pieces)
        .map(|(p, piece)| {
            let obj = segment_file("segments", p.id, "obj");
            write_obj(&job_dir.join(&obj), &p.disk.mesh, Some(&p.pattern.uv))?;
            let view = view_of(p);
            let svg = segment_file("patterns", p.id, "svg");
            svg::write_svg(&job_dir.join(&svg), &view, piece, scale, mm_per_unit)?;
            let dxf = segment_file("patterns", p.id, "dxf");
            dxf::write_dxf(&job_dir.join(&dxf), piece, cut_files.params.dxf_flavour)?;
            Ok(BTreeMap::from([("obj", obj), ("svg", svg), ("dxf", dxf)]))
        })
        .collect::<Result<Vec<_>>>()?;
    let views: Vec<_> = patterns.iter().map(view_of).collect();
    preview::write_preview(&job_dir.join("preview.png"), &views, scale, mm_per_unit)?;
    let (whole, colors) = coloured_union(segments);
    write_ply(
        &job_dir.join("segmented.ply"),
        &whole,
        PlyEncoding::BinaryLittleEndian,
        PlyColors::Face(&colors),
    )?;
    Ok(Written {
        files,
        notches: pieces.iter().map(|p| p.notches.len()).collect(),
        pieces,
    })
}

/// All segments in one mesh (seam vertices stay duplicated, so each
/// segment's faces keep their own vertices) with a face colour per segment.
fn coloured_union(segments: &[Segment]) -> (Mesh, Vec<[u8; 3]>) {
    let mut whole = Mesh::default();
    let mut colors = Vec::new();
    for (id, s) in segments.iter().enumerate() {
        let base = whole.positions.len() as u32;
        whole.positions.extend_from_slice(&s.mesh.positions);
        whole
            .triangles
            .extend(s.mesh.triangles.iter().map(|t| t.map(|v| v + base)));
        colors.extend(std::iter::repeat_n(
            segment_color(id),
            s.mesh.triangles.len(),
        ));
    }
    (whole, colors)
}

/// Writes `report.json`.
pub fn write_report(job_dir: &Path, report: &Report) -> Result<()> {
    let file = job_dir.join("report.json");
    let text = serde_json::to_vec_pretty(report).map_err(|e| Error::Output {
        file: file.clone(),
        source: e.into(),
    })?;
    std::fs::write(&file, text).map_err(|source| Error::Output { file, source })
}

fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Output {
        file: dir.to_owned(),
        source,
    })
}

/// Write `bytes` to `path`, naming the file on failure.
fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|source| Error::Output {
        file: path.to_path_buf(),
        source,
    })
}

/// A round length near `target` (1, 2 or 5 × 10^k): the scale bar's length.
pub fn nice_length(target: f64) -> f64 {
    if !(target > 0.0 && target.is_finite()) {
        return 1.0;
    }
    let p = 10f64.powf(target.log10().floor());
    let m = target / p;
    let step = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    step * p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbouring_segment_colours_differ() {
        for id in 0..16 {
            let (a, b) = (segment_color(id), segment_color(id + 1));
            let d: i32 = a
                .iter()
                .zip(&b)
                .map(|(x, y)| (*x as i32 - *y as i32).abs())
                .sum();
            assert!(d > 60, "{id}: {a:?} vs {b:?}");
        }
    }

    #[test]
    fn segment_files_are_numbered_with_two_digits() {
        assert_eq!(
            segment_file("patterns", 3, "svg"),
            "patterns/segment_03.svg"
        );
    }

    #[test]
    fn nice_lengths() {
        assert_eq!(nice_length(37.0), 20.0);
        assert_eq!(nice_length(0.7), 0.5);
        assert_eq!(nice_length(100.0), 100.0);
        assert_eq!(nice_length(-1.0), 1.0);
    }
}
