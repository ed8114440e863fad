//! `patterns/segment_NN.svg`: one piece at true scale, for people at the
//! table. The document's user unit is the millimetre (`width`/`height` in
//! mm, the same numbers in the `viewBox`), so printing at 100 % or
//! importing into a cutter keeps the size.
//!
//! Drawn: the stretch map under everything, the cut line (black), the sew
//! line (dashed blue, with an allowance), seams to other pieces in purple
//! with their names along them inside the piece ([`super::labels`]), dart
//! legs dashed magenta with the apex ringed, notches in red, the grain line
//! (green, double-headed) and the piece's label; below the piece, outside
//! it, the colour scale (tied to the target: [`Scale`]) and a scale bar.
//! A piece of up to [`FINE_MAX_TRIANGLES`] triangles is mapped triangle by
//! triangle, a larger one on a grid of at most [`COARSE_CELLS`] cells along
//! its long side, clipped to the sew line (the exact map is the OBJ's), so
//! no SVG grows past about 1 MB whatever the piece.
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

use super::colour::{BINS, Scale};
use super::piece::CutPiece;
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

/// Margin around the drawing, mm.
const MARGIN: f64 = 10.0;
/// The legend's text height and its block's width and height, mm.
const LEGEND_FONT: f64 = 3.5;
const LEGEND_W: f64 = 130.0;
const LEGEND_H: f64 = 4.0 * LEGEND_FONT + 12.0;
/// Text over the stretch map is drawn on a white outline of itself, so it
/// reads on any colour.
const HALO: &str =
    r#"stroke="white" stroke-width="0.35" stroke-linejoin="round" paint-order="stroke""#;
/// Pieces with more triangles get the coarse stretch map.
pub const FINE_MAX_TRIANGLES: usize = 20_000;
/// Cells of the coarse stretch map along the piece's long side.
pub const COARSE_CELLS: usize = 120;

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

/// Write the SVG of one piece.
pub fn write_svg(
    path: &Path,
    view: &PatternView,
    piece: &CutPiece,
    scale: Scale,
    mm_per_unit: f64,
) -> Result<()> {
    write_file(path, render(view, piece, scale, mm_per_unit).as_bytes())
}

/// Escapes text for XML.
fn xml(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// SVG drawing coordinates: the pattern's mm (y up) moved into the page
/// (y down).
struct Page {
    b: [f64; 4],
}

impl Page {
    fn to(&self, p: [f64; 2]) -> [f64; 2] {
        [p[0] - self.b[0] + MARGIN, self.b[3] - p[1] + MARGIN]
    }

    /// A path's `d` through the points, closed or not.
    fn path(&self, pts: &[[f64; 2]], closed: bool) -> String {
        path_data(pts.iter().map(|&p| self.to(p)), pts.len(), closed)
    }
}

/// A path's `d` through `n` points already in page coordinates, closed or
/// not: the one writer of SVG path data (pieces and the nest).
pub(crate) fn path_data(pts: impl Iterator<Item = [f64; 2]>, n: usize, closed: bool) -> String {
    let mut d = String::with_capacity(16 * n + 2);
    for (k, q) in pts.enumerate() {
        let _ = write!(
            d,
            "{}{:.2} {:.2}",
            if k == 0 { 'M' } else { 'L' },
            q[0],
            q[1]
        );
    }
    if closed {
        d.push('Z');
    }
    d
}

/// The SVG document of one piece.
pub fn render(view: &PatternView, piece: &CutPiece, scale: Scale, mm_per_unit: f64) -> String {
    let b = bbox(piece.cut.iter().copied());
    let page = Page { b };
    let (w, h) = (b[2] - b[0], b[3] - b[1]);
    let width = w.max(LEGEND_W) + 2.0 * MARGIN;
    let height = h + 2.0 * MARGIN + LEGEND_H;
    let mut s = String::with_capacity(1 << 16);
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
    stretch_map(&mut s, view, piece, &page, scale, mm_per_unit);
    let line = |s: &mut String, class: &str, style: &str, d: String| {
        let _ = writeln!(s, r#"<path class="{class}" fill="none" {style} d="{d}"/>"#);
    };
    line(
        &mut s,
        "cut",
        r#"stroke="black" stroke-width="0.35""#,
        page.path(&piece.cut, true),
    );
    if piece.allowance > 0.0 {
        line(
            &mut s,
            "sew",
            r##"stroke="#1f4fb4" stroke-width="0.25" stroke-dasharray="2 1""##,
            page.path(&piece.sew, true),
        );
    }
    let n = piece.sew.len();
    for (first, count, _) in seam_runs(&view.pattern.outline, view.seams) {
        let pts: Vec<[f64; 2]> = (0..=count).map(|i| piece.sew[(first + i) % n]).collect();
        line(
            &mut s,
            "seam",
            r##"stroke="#8a2be2" stroke-width="0.6""##,
            page.path(&pts, false),
        );
    }
    for leg in &piece.darts {
        line(
            &mut s,
            "dart",
            r##"stroke="#d01890" stroke-width="0.5" stroke-dasharray="1.2 0.8""##,
            page.path(leg, false),
        );
    }
    // a dart's apex: where its legs meet, inside the piece
    for pair in piece.darts.chunks(2) {
        if let [a, b] = pair
            && let Some(apex) = [a[0], a[a.len() - 1]]
                .into_iter()
                .find(|p| *p == b[0] || *p == b[b.len() - 1])
        {
            let c = page.to(apex);
            let _ = writeln!(
                s,
                r##"<circle class="apex" cx="{:.2}" cy="{:.2}" r="1" fill="none" stroke="#d01890" stroke-width="0.4"/>"##,
                c[0], c[1]
            );
        }
    }
    let mut ticks = String::new();
    for notch in &piece.notches {
        let [a, c] = piece.notch_line(notch).map(|p| page.to(p));
        let _ = write!(ticks, "M{:.2} {:.2}L{:.2} {:.2}", a[0], a[1], c[0], c[1]);
    }
    if !ticks.is_empty() {
        line(
            &mut s,
            "notch",
            r##"stroke="#e0201c" stroke-width="0.4""##,
            ticks,
        );
    }
    let [g0, g1] = piece.grain;
    let mut grain = page.path(&[g0, g1], false);
    let size = piece.label.height;
    for (tip, from) in [(g0, g1), (g1, g0)] {
        for stroke in super::dxf::arrow_head(tip, from, size) {
            grain.push_str(&page.path(&stroke, false));
        }
    }
    line(
        &mut s,
        "grain",
        r##"stroke="#178a3a" stroke-width="0.4""##,
        grain,
    );
    for label in super::labels::place(view, piece) {
        let c = page.to(label.at);
        let _ = writeln!(
            s,
            r##"<text class="seam" x="{:.2}" y="{:.2}" font-size="{:.2}" font-family="DejaVu Sans, sans-serif" text-anchor="middle" dominant-baseline="central" transform="rotate({:.2} {:.2} {:.2})" fill="#8a2be2" {HALO}>{}</text>"##,
            c[0],
            c[1],
            label.size,
            -label.angle.to_degrees(),
            c[0],
            c[1],
            xml(&label.text)
        );
    }
    for (at, text) in piece.label.baselines() {
        let p = page.to(at);
        let _ = writeln!(
            s,
            r#"<text class="label" x="{:.2}" y="{:.2}" font-size="{size:.2}" font-family="DejaVu Sans, sans-serif" {HALO}>{}</text>"#,
            p[0],
            p[1],
            xml(text)
        );
    }
    legend(&mut s, view.id, scale, w, h + 2.0 * MARGIN);
    s.push_str("</svg>\n");
    s
}

/// The stretch map: per triangle for a piece of up to
/// [`FINE_MAX_TRIANGLES`], else per cell of a coarse grid (the area-weighted
/// mean stretch of the triangles whose centroids fall in it) clipped to the
/// sew line; one path per colour step.
fn stretch_map(
    s: &mut String,
    view: &PatternView,
    piece: &CutPiece,
    page: &Page,
    scale: Scale,
    k: f64,
) {
    let uv = |v: u32| view.pattern.uv[v as usize].map(|c| c * k);
    let stretch = |t: usize| {
        view.pattern
            .stretch
            .get(t)
            .copied()
            .unwrap_or(f64::INFINITY)
    };
    let mut bins = vec![String::new(); BINS];
    let tris = &view.mesh.triangles;
    if tris.len() <= FINE_MAX_TRIANGLES {
        s.push_str("<g class=\"stretch\" stroke=\"none\">\n");
        for (t, tri) in tris.iter().enumerate() {
            let [p, q, o] = tri.map(|v| page.to(uv(v)));
            let _ = write!(
                bins[scale.bin(stretch(t))],
                "M{:.2} {:.2}L{:.2} {:.2}L{:.2} {:.2}Z",
                p[0],
                p[1],
                q[0],
                q[1],
                o[0],
                o[1]
            );
        }
    } else {
        let b = bbox(piece.sew.iter().copied());
        let cell = ((b[2] - b[0]).max(b[3] - b[1]) / COARSE_CELLS as f64).max(f64::MIN_POSITIVE);
        let (nx, ny) = (
            ((b[2] - b[0]) / cell).ceil() as usize + 1,
            ((b[3] - b[1]) / cell).ceil() as usize + 1,
        );
        let mut sum = vec![(0.0f64, 0.0f64); nx * ny];
        for (t, tri) in tris.iter().enumerate() {
            let [p, q, o] = tri.map(uv);
            let area = 0.5 * ((q[0] - p[0]) * (o[1] - p[1]) - (q[1] - p[1]) * (o[0] - p[0])).abs();
            let c = [(p[0] + q[0] + o[0]) / 3.0, (p[1] + q[1] + o[1]) / 3.0];
            let (i, j) = (
                (((c[0] - b[0]) / cell) as usize).min(nx - 1),
                (((c[1] - b[1]) / cell) as usize).min(ny - 1),
            );
            let st = stretch(t);
            let cellsum = &mut sum[j * nx + i];
            cellsum.0 += area * if st.is_finite() { st } else { 1e3 };
            cellsum.1 += area;
        }
        let _ = writeln!(
            s,
            "<clipPath id=\"piece{}\"><path d=\"{}\"/></clipPath>",
            view.id,
            page.path(&piece.sew, true)
        );
        let _ = writeln!(
            s,
            "<g class=\"stretch\" stroke=\"none\" clip-path=\"url(#piece{})\">",
            view.id
        );
        // cells in rows, a row's neighbours of one colour as one rectangle
        for j in 0..ny {
            let mut i = 0;
            while i < nx {
                let (a, w) = sum[j * nx + i];
                if w <= 0.0 {
                    i += 1;
                    continue;
                }
                let bin = scale.bin(a / w);
                let start = i;
                while i + 1 < nx && {
                    let (a, w) = sum[j * nx + i + 1];
                    w > 0.0 && scale.bin(a / w) == bin
                } {
                    i += 1;
                }
                // one cell taller and wider than itself: no seams between
                let top = page.to([b[0] + start as f64 * cell, b[1] + (j + 1) as f64 * cell]);
                let _ = write!(
                    bins[bin],
                    "M{:.2} {:.2}h{:.2}v{:.2}h{:.2}Z",
                    top[0],
                    top[1],
                    (i + 1 - start) as f64 * cell + 0.05,
                    cell + 0.05,
                    -((i + 1 - start) as f64 * cell + 0.05)
                );
                i += 1;
            }
        }
    }
    for (bin, d) in bins.iter().enumerate() {
        if !d.is_empty() {
            let [r, g, bl] = Scale::bin_rgb(bin);
            let _ = writeln!(s, r#"<path fill="rgb({r},{g},{bl})" d="{d}"/>"#);
        }
    }
    s.push_str("</g>\n");
}

/// Colour scale, scale bar and title below the piece (at `top`, mm from
/// the page's top), clear of it.
fn legend(s: &mut String, id: usize, scale: Scale, w: f64, top: f64) {
    let f = LEGEND_FONT;
    let (x, bar_w) = (MARGIN, 60.0);
    let y = top + f;
    let _ = writeln!(
        s,
        r#"<text class="legend" x="{x:.2}" y="{y:.2}" font-size="{f}" font-family="DejaVu Sans, sans-serif">segment {id:02} · stretch (worst change of length) · cut line black, sew line dashed</text>"#
    );
    let steps = 24;
    for i in 0..steps {
        let [r, g, b] = Scale::at((i as f64 + 0.5) / steps as f64);
        let _ = writeln!(
            s,
            r#"<rect x="{:.2}" y="{:.2}" width="{:.3}" height="{:.2}" fill="rgb({r},{g},{b})"/>"#,
            x + bar_w * i as f64 / steps as f64,
            y + 0.6 * f,
            bar_w / steps as f64 + 0.02,
            f
        );
    }
    let pct = 100.0 * scale.target;
    for (at, text) in [
        (0.0, "0".to_owned()),
        (0.5, format!("target {pct:.1} %")),
        (1.0, format!("{:.1} % and over", 2.0 * pct)),
    ] {
        let anchor = if at == 0.0 { "start" } else { "middle" };
        let _ = writeln!(
            s,
            r#"<text class="legend" x="{:.2}" y="{:.2}" font-size="{:.2}" font-family="DejaVu Sans, sans-serif" text-anchor="{anchor}">{text}</text>"#,
            x + bar_w * at,
            y + 2.6 * f,
            0.8 * f
        );
    }
    let bar = nice_length(w / 4.0);
    let yb = y + 3.6 * f;
    let _ = writeln!(
        s,
        "<path stroke=\"black\" stroke-width=\"0.5\" d=\"M{x} {yb:.3}h{bar}M{x} {:.3}v3M{:.3} {:.3}v3\"/>",
        yb - 1.5,
        x + bar,
        yb - 1.5
    );
    let _ = writeln!(
        s,
        r#"<text class="legend" x="{:.3}" y="{:.3}" font-size="{f}" font-family="DejaVu Sans, sans-serif">{bar} mm</text>"#,
        x + bar + 2.0,
        yb + 0.35 * f
    );
}
