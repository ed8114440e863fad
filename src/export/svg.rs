//! `patterns/segment_NN.svg`: one pattern at true scale. The document's user
//! unit is the millimetre (`width`/`height` in mm, the same numbers in the
//! `viewBox`), so printing at 100 % or importing into a cutter keeps the
//! size. Triangles are filled by their stretch ([`super::colour`]), the
//! outline is black, seam edges are drawn over it in purple with the id of
//! the segment across each seam run, and a scale bar sits below.
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

use super::colour::{STRETCH_RED, stretch_rgb};
use super::{nice_length, write_file};
use crate::error::Result;
use crate::flatten::Pattern;
use crate::mesh::Mesh;

/// What a pattern export needs to know about one segment.
#[derive(Clone, Copy, Debug)]
pub struct PatternView<'a> {
    /// The segment's id (its `NN`).
    pub id: usize,
    pub mesh: &'a Mesh,
    pub pattern: &'a Pattern,
    /// Boundary edges `(a, b)` on a cut, with the id of the segment across.
    pub seams: &'a [(u32, u32, u32)],
}

/// Margin around the pattern, mm.
const MARGIN: f64 = 10.0;

/// The pattern's outline in mm with y up, and its bounding box.
pub(crate) fn outline_mm(view: &PatternView, mm_per_unit: f64) -> (Vec<[f64; 2]>, [f64; 4]) {
    let pts: Vec<[f64; 2]> = view
        .pattern
        .outline
        .iter()
        .map(|&v| view.pattern.uv[v as usize].map(|c| c * mm_per_unit))
        .collect();
    (
        pts,
        bbox(view.pattern.uv.iter().map(|p| p.map(|c| c * mm_per_unit))),
    )
}

/// `[min x, min y, max x, max y]` of the points (zeros when empty).
pub(crate) fn bbox(points: impl Iterator<Item = [f64; 2]>) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for p in points {
        b = [
            b[0].min(p[0]),
            b[1].min(p[1]),
            b[2].max(p[0]),
            b[3].max(p[1]),
        ];
    }
    if b[0].is_finite() { b } else { [0.0; 4] }
}

/// Runs of consecutive outline edges on a seam to the same neighbour:
/// `(first edge index, edge count, neighbour id)`.
pub(crate) fn seam_runs(outline: &[u32], seams: &[(u32, u32, u32)]) -> Vec<(usize, usize, u32)> {
    let across: HashMap<(u32, u32), u32> = seams.iter().map(|&(a, b, s)| ((a, b), s)).collect();
    let n = outline.len();
    let label = |k: usize| across.get(&(outline[k], outline[(k + 1) % n])).copied();
    // start after a change so a run across the loop's start stays whole
    let start = (0..n)
        .find(|&k| label(k) != label((k + n - 1) % n))
        .unwrap_or(0);
    let mut runs: Vec<(usize, usize, u32)> = Vec::new();
    for i in 0..n {
        let k = (start + i) % n;
        if let Some(s) = label(k) {
            match runs.last_mut() {
                Some(r) if r.2 == s && (r.0 + r.1) % n == k => r.1 += 1,
                _ => runs.push((k, 1, s)),
            }
        }
    }
    runs
}

/// Appends the path data `M x y L x y ...` of `points` to `s`.
pub(crate) fn push_polyline(s: &mut String, points: impl Iterator<Item = [f64; 2]>) {
    for (k, p) in points.enumerate() {
        let _ = write!(
            s,
            "{}{:.3} {:.3}",
            if k == 0 { 'M' } else { 'L' },
            p[0],
            p[1]
        );
    }
}

/// Write the SVG of one pattern.
pub fn write_svg(path: &Path, view: &PatternView, mm_per_unit: f64) -> Result<()> {
    write_file(path, render(view, mm_per_unit).as_bytes())
}

/// The SVG document of one pattern.
pub fn render(view: &PatternView, mm_per_unit: f64) -> String {
    let (outline, b) = outline_mm(view, mm_per_unit);
    let (w, h) = (b[2] - b[0], b[3] - b[1]);
    let bar = nice_length(w / 4.0);
    let font = (w.max(h) / 40.0).clamp(2.0, 12.0);
    let (width, height) = (w + 2.0 * MARGIN, h + 3.0 * MARGIN + 2.0 * font);
    // pattern (x, y up) → SVG (x, y down)
    let to = |p: [f64; 2]| [p[0] - b[0] + MARGIN, b[3] - p[1] + MARGIN];
    let uv = |v: u32| to(view.pattern.uv[v as usize].map(|c| c * mm_per_unit));
    let mut s = String::with_capacity(64 * view.mesh.triangles.len() + 1024);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.3}mm" height="{height:.3}mm" viewBox="0 0 {width:.3} {height:.3}">"#
    );
    let d = view.pattern.distortion;
    let _ = writeln!(
        s,
        "<title>segment {:02}: edge_rms {:.4}, edge_max {:.4}, area_ratio {:.4}, stretch_max {:.3}, flipped {}, overlaps {}</title>",
        view.id, d.edge_rms, d.edge_max, d.area_ratio, d.stretch_max, d.flipped, d.overlaps
    );
    s.push_str("<g stroke=\"none\">\n");
    for (t, tri) in view.mesh.triangles.iter().enumerate() {
        let [r, g, bl] = stretch_rgb(
            view.pattern
                .stretch
                .get(t)
                .copied()
                .unwrap_or(f64::INFINITY),
        );
        let [p, q, o] = tri.map(uv);
        let _ = writeln!(
            s,
            r#"<path d="M{:.3} {:.3}L{:.3} {:.3}L{:.3} {:.3}Z" fill="rgb({r},{g},{bl})"/>"#,
            p[0], p[1], q[0], q[1], o[0], o[1]
        );
    }
    s.push_str("</g>\n<path fill=\"none\" stroke=\"black\" stroke-width=\"0.3\" d=\"");
    push_polyline(&mut s, outline.iter().map(|p| to(*p)));
    s.push_str("Z\"/>\n");
    let n = view.pattern.outline.len();
    for (first, count, other) in seam_runs(&view.pattern.outline, view.seams) {
        s.push_str("<path fill=\"none\" stroke=\"#8a2be2\" stroke-width=\"0.6\" d=\"");
        for i in 0..=count {
            let p = uv(view.pattern.outline[(first + i) % n]);
            let _ = write!(
                s,
                "{}{:.3} {:.3}",
                if i == 0 { 'M' } else { 'L' },
                p[0],
                p[1]
            );
        }
        s.push_str("\"/>\n");
        let mid = first + count / 2;
        let (a, c) = (
            uv(view.pattern.outline[mid % n]),
            uv(view.pattern.outline[(mid + 1) % n]),
        );
        let _ = writeln!(
            s,
            r##"<text x="{:.3}" y="{:.3}" font-size="{font:.2}" font-family="sans-serif" text-anchor="middle" fill="#8a2be2">{other:02}</text>"##,
            0.5 * (a[0] + c[0]),
            0.5 * (a[1] + c[1])
        );
    }
    // scale bar and legend
    let y = height - MARGIN;
    let _ = writeln!(
        s,
        "<path stroke=\"black\" stroke-width=\"0.5\" d=\"M{MARGIN} {y:.3}h{bar}M{MARGIN} {:.3}v{:.3}M{:.3} {:.3}v{:.3}\"/>",
        y - 1.5,
        3.0,
        MARGIN + bar,
        y - 1.5,
        3.0
    );
    let _ = writeln!(
        s,
        r#"<text x="{:.3}" y="{:.3}" font-size="{font:.2}" font-family="sans-serif">{bar} mm</text>"#,
        MARGIN + bar + 2.0,
        y + 0.35 * font
    );
    let _ = writeln!(
        s,
        r#"<text x="{:.3}" y="{:.3}" font-size="{font:.2}" font-family="sans-serif">segment {:02} · fill: stretch 1 (blue) … {STRETCH_RED} (red)</text>"#,
        MARGIN,
        y - 1.5 * font,
        view.id
    );
    s.push_str("</svg>\n");
    s
}
