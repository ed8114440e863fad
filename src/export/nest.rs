//! The nest's side of the job folder: the pieces a job hands to
//! [`crate::nest`] (the patterns' outlines in mm), `nest.svg` and
//! `nest.dxf` (the sheet, every placed piece and its label), and reading a
//! finished job folder's pieces back from its DXFs (`flatcut nest`, which
//! nests several jobs on one sheet).
use std::fmt::Write as _;
use std::path::Path;

use super::dxf::{Placed, render_sheet};
use super::piece::CutPiece;
use super::svg::path_data;
use super::write_file;
use crate::error::{Error, Result};
use crate::nest::{Nest, Piece};

/// A job's pieces: each piece's cut line in mm (the sew line when there is
/// no seam allowance), labelled by its id.
pub fn pieces_of(cut: &[CutPiece]) -> Vec<Piece> {
    cut.iter()
        .map(|p| Piece {
            id: p.id,
            label: format!("{:02}", p.id),
            outline: p.cut.clone(),
        })
        .collect()
}

/// Each piece's outline on the sheet, with the piece.
fn placed<'a>(pieces: &'a [Piece], nest: &Nest) -> Vec<(&'a Piece, Vec<[f64; 2]>)> {
    pieces
        .iter()
        .zip(&nest.placements)
        .map(|(p, pl)| (p, pl.apply(&p.outline)))
        .collect()
}

/// Where a piece's label goes: the middle of its box on the sheet.
fn label_at(outline: &[[f64; 2]]) -> [f64; 2] {
    let b = super::svg::bbox(outline.iter().copied());
    [0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3])]
}

/// Label height (mm): a fiftieth of the sheet's width, 3..20 mm.
fn label_height(nest: &Nest) -> f64 {
    (nest.sheet_width_mm / 50.0).clamp(3.0, 20.0)
}

/// The sheet's outline: the used length by the width, from the origin.
fn sheet_outline(nest: &Nest) -> [[f64; 2]; 4] {
    let (l, w) = (nest.length_mm, nest.sheet_width_mm);
    [[0.0, 0.0], [l, 0.0], [l, w], [0.0, w]]
}

/// Writes `nest.svg` and `nest.dxf` into `dir`.
pub fn write_nest(dir: &Path, pieces: &[Piece], nest: &Nest) -> Result<()> {
    write_file(&dir.join("nest.svg"), render_svg(pieces, nest).as_bytes())?;
    write_file(&dir.join("nest.dxf"), render_dxf(pieces, nest).as_bytes())
}

/// `nest.dxf`: the sheet on layer SHEET, each piece's cut line on CUT, its
/// label on TEXT.
pub fn render_dxf(pieces: &[Piece], nest: &Nest) -> String {
    let sheet = sheet_outline(nest);
    let placed = placed(pieces, nest);
    let h = label_height(nest);
    let entries: Vec<Placed> = placed
        .iter()
        .map(|(p, o)| {
            let c = label_at(o);
            Placed {
                outline: o,
                label_at: [c[0] - 0.3 * h * p.label.len() as f64, c[1] - 0.5 * h],
                label_height: h,
                label: &p.label,
            }
        })
        .collect();
    render_sheet(&sheet, &entries)
}

/// `nest.svg`: the sheet at true scale (user unit the millimetre, x along
/// the sheet, y up as in the DXF), each piece outlined with its label, and
/// the figures in the title.
pub fn render_svg(pieces: &[Piece], nest: &Nest) -> String {
    let (l, w) = (nest.length_mm, nest.sheet_width_mm);
    let h = label_height(nest);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{l:.3}mm" height="{w:.3}mm" viewBox="0 0 {l:.3} {w:.3}">"#
    );
    let _ = writeln!(
        s,
        "<title>nest: {} pieces on a {w} mm sheet, {l:.1} mm used, utilisation {:.1} %</title>",
        pieces.len(),
        100.0 * nest.utilisation
    );
    let _ = writeln!(
        s,
        r#"<rect x="0" y="0" width="{l:.3}" height="{w:.3}" fill="none" stroke="black" stroke-width="0.5"/>"#
    );
    // sheet (y up) → SVG (y down)
    let to = |p: [f64; 2]| [p[0], w - p[1]];
    for (p, o) in placed(pieces, nest) {
        let _ = writeln!(
            s,
            r##"<path fill="#dde8f5" stroke="black" stroke-width="0.3" d="{}"/>"##,
            path_data(o.iter().map(|q| to(*q)), o.len(), true)
        );
        let c = to(label_at(&o));
        let _ = writeln!(
            s,
            r#"<text x="{:.3}" y="{:.3}" font-size="{h:.2}" font-family="sans-serif" text-anchor="middle" dominant-baseline="middle">{}</text>"#,
            c[0], c[1], p.label
        );
    }
    s.push_str("</svg>\n");
    s
}

/// A finished job folder's pieces, read back from its
/// `patterns/segment_NN.dxf` (in mm): per file the closed polyline of the
/// largest area (the cut line, where a file holds more than one), with id
/// `first_id + k` and label `job/NN`.
pub fn read_job_pieces(job_dir: &Path, job: &str, first_id: usize) -> Result<Vec<Piece>> {
    let dir = job_dir.join("patterns");
    let bad = |file: &Path, e: &dyn std::fmt::Display| Error::Read {
        file: file.to_owned(),
        message: e.to_string(),
    };
    let mut files: Vec<(usize, std::path::PathBuf)> = std::fs::read_dir(&dir)
        .map_err(|e| bad(&dir, &e))?
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let nn = name.strip_prefix("segment_")?.strip_suffix(".dxf")?;
            Some((nn.parse().ok()?, e.path()))
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(bad(&dir, &"no patterns/segment_NN.dxf in the job folder"));
    }
    files
        .iter()
        .enumerate()
        .map(|(k, (nn, file))| {
            let drawing = dxf::Drawing::load_file(file).map_err(|e| bad(file, &e))?;
            let outline = drawing
                .entities()
                .filter_map(|e| match &e.specific {
                    dxf::entities::EntityType::Polyline(pl) if pl.is_closed() => Some(
                        pl.vertices()
                            .map(|v| [v.location.x, v.location.y])
                            .collect::<Vec<_>>(),
                    ),
                    _ => None,
                })
                .max_by(|a, b| {
                    crate::nest::polygon_area(a)
                        .abs()
                        .total_cmp(&crate::nest::polygon_area(b).abs())
                })
                .ok_or_else(|| bad(file, &"no closed polyline"))?;
            Ok(Piece {
                id: first_id + k,
                label: format!("{job}/{nn:02}"),
                outline,
            })
        })
        .collect()
}
