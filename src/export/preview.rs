//! `preview.png`: every pattern of a job side by side at one common scale,
//! triangles coloured by stretch, each with its id, and a scale bar. Rendered
//! with tiny-skia; the ids and the bar's label use a small built-in stroke
//! font (digits and "mm" are all it needs, so no font crate).
use std::path::Path;

use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

use super::colour::Scale;
use super::svg::{PatternView, bbox};
use super::{nice_length, write_file};
use crate::error::{Error, Result};

/// Image width in pixels; the height follows from the layout.
const WIDTH: u32 = 1600;
const PAD: f32 = 24.0;
/// Height of a digit, px.
const GLYPH: f32 = 18.0;

/// Write the preview of all patterns (an empty list gives a blank image).
pub fn write_preview(
    path: &Path,
    views: &[PatternView],
    scale: Scale,
    mm_per_unit: f64,
) -> Result<()> {
    let png = render(views, scale, mm_per_unit).map_err(|e| Error::Output {
        file: path.to_path_buf(),
        source: std::io::Error::other(e),
    })?;
    write_file(path, &png)
}

/// Shelf layout: pattern boxes (mm) placed left to right in rows of a width
/// about that of a square arrangement; returns each box's offset and the
/// total size.
fn layout(sizes: &[[f64; 2]], gap: f64) -> (Vec<[f64; 2]>, [f64; 2]) {
    let area: f64 = sizes.iter().map(|s| (s[0] + gap) * (s[1] + gap)).sum();
    let widest = sizes.iter().map(|s| s[0]).fold(0.0, f64::max);
    let row_width = (1.5 * area.sqrt()).max(widest);
    let mut order: Vec<usize> = (0..sizes.len()).collect();
    order.sort_by(|&a, &b| sizes[b][1].total_cmp(&sizes[a][1]));
    let mut at = vec![[0.0; 2]; sizes.len()];
    let (mut x, mut y, mut row_h, mut total_w) = (0.0, 0.0, 0.0f64, 0.0f64);
    for i in order {
        if x > 0.0 && x + sizes[i][0] > row_width {
            y += row_h + gap;
            x = 0.0;
            row_h = 0.0;
        }
        at[i] = [x, y];
        x += sizes[i][0] + gap;
        row_h = row_h.max(sizes[i][1]);
        total_w = total_w.max(x - gap);
    }
    (at, [total_w, y + row_h])
}

/// Fills triangle `c` (pixel coordinates) with `paint`.
pub fn fill_triangle(pix: &mut Pixmap, paint: &Paint, c: [[f32; 2]; 3]) {
    let mut pb = PathBuilder::new();
    pb.move_to(c[0][0], c[0][1]);
    pb.line_to(c[1][0], c[1][1]);
    pb.line_to(c[2][0], c[2][1]);
    pb.close();
    if let Some(path) = pb.finish() {
        pix.fill_path(&path, paint, FillRule::Winding, Transform::identity(), None);
    }
}

/// The PNG bytes of the preview.
pub fn render(
    views: &[PatternView],
    colours: Scale,
    mm_per_unit: f64,
) -> std::result::Result<Vec<u8>, String> {
    let boxes: Vec<[f64; 4]> = views
        .iter()
        .map(|v| bbox(v.pattern.uv.iter().map(|p| p.map(|c| c * mm_per_unit))))
        .collect();
    let sizes: Vec<[f64; 2]> = boxes.iter().map(|b| [b[2] - b[0], b[3] - b[1]]).collect();
    let total = sizes.iter().map(|s| s[0].max(s[1])).fold(0.0, f64::max);
    let (at, [lw, lh]) = layout(&sizes, 0.08 * total);
    // px per mm, and every length times it, in f64: a part 1e40 mm across
    // is beyond f32 (its height was ∞, its image blank), and its scale
    // below f32's smallest (the height NaN, the image not made)
    // (a pattern 1e-50 mm across is drawn as large as any; only one of
    // no extent at all has no scale)
    let scale = if lw > 0.0 {
        (WIDTH as f64 - 2.0 * PAD as f64) / lw
    } else {
        1.0
    };
    let text_h = 2.5 * GLYPH;
    let height = (lh * scale + 2.0 * f64::from(PAD) + 2.0 * f64::from(text_h))
        .ceil()
        .clamp(64.0, 16000.0) as u32;
    let mut pix = Pixmap::new(WIDTH, height).ok_or("cannot allocate the preview image")?;
    pix.fill(Color::WHITE);
    // triangles without anti-aliasing: no background shows between them
    let mut paint = Paint {
        anti_alias: false,
        ..Paint::default()
    };
    for (k, v) in views.iter().enumerate() {
        // pattern mm (y up) → pixels (y down); one row of text above each
        let (ox, oy) = (
            f64::from(PAD) + at[k][0] * scale,
            f64::from(PAD + text_h) + at[k][1] * scale,
        );
        let b = boxes[k];
        let px = |p: [f64; 2]| {
            [
                (ox + (p[0] * mm_per_unit - b[0]) * scale) as f32,
                (oy + (b[3] - p[1] * mm_per_unit) * scale) as f32,
            ]
        };
        let (ox, oy) = (ox as f32, oy as f32);
        for (t, tri) in v.mesh.triangles.iter().enumerate() {
            let [r, g, bl] =
                colours.rgb(v.pattern.stretch.get(t).copied().unwrap_or(f64::INFINITY));
            paint.set_color_rgba8(r, g, bl, 255);
            let c = tri.map(|i| px(v.pattern.uv[i as usize]));
            // A triangle thinner than a pixel's worth of area covers nothing
            // (tiny-skia would refuse the path with a warning per triangle:
            // 1535 lines on the 871k dragon).
            let twice_area = (c[1][0] - c[0][0]) * (c[2][1] - c[0][1])
                - (c[1][1] - c[0][1]) * (c[2][0] - c[0][0]);
            if twice_area.abs() < 1e-6 {
                continue;
            }
            fill_triangle(&mut pix, &paint, c);
        }
        let mut pb = PathBuilder::new();
        for (i, &vtx) in v.pattern.outline.iter().enumerate() {
            let p = px(v.pattern.uv[vtx as usize]);
            if i == 0 {
                pb.move_to(p[0], p[1]);
            } else {
                pb.line_to(p[0], p[1]);
            }
        }
        pb.close();
        let mut ink = Paint::default();
        ink.set_color_rgba8(0, 0, 0, 255);
        let stroke = Stroke {
            width: 1.5,
            ..Stroke::default()
        };
        if let Some(path) = pb.finish() {
            pix.stroke_path(&path, &ink, &stroke, Transform::identity(), None);
        }
        draw_text(
            &mut pix,
            &format!("{:02}", v.id),
            ox,
            oy - 0.6 * GLYPH,
            &ink,
        );
    }
    // scale bar: a round length near a quarter of the width
    let bar_mm = nice_length(0.25 * lw);
    let (x0, y0) = (PAD, height as f32 - PAD);
    let bar = (bar_mm * scale) as f32;
    let mut ink = Paint::default();
    ink.set_color_rgba8(0, 0, 0, 255);
    let mut pb = PathBuilder::new();
    pb.move_to(x0, y0);
    pb.line_to(x0 + bar, y0);
    pb.move_to(x0, y0 - 6.0);
    pb.line_to(x0, y0 + 6.0);
    pb.move_to(x0 + bar, y0 - 6.0);
    pb.line_to(x0 + bar, y0 + 6.0);
    if let Some(path) = pb.finish() {
        let stroke = Stroke {
            width: 2.0,
            ..Stroke::default()
        };
        pix.stroke_path(&path, &ink, &stroke, Transform::identity(), None);
    }
    draw_text(
        &mut pix,
        &format!("{bar_mm}mm"),
        x0 + bar + 10.0,
        y0 + 0.5 * GLYPH,
        &ink,
    );
    encode(&pix).map_err(|e| e.to_string())
}

/// The image as a PNG, deflated at png's `Fast` level: tiny-skia's own
/// `encode_png` deflates at `Balanced`, which took a third of a small
/// job's time (patch-01 at 20°: a 1600 × 2538 preview, 23 % of the job's
/// samples in deflate). The pixmap is opaque (filled white first), so its
/// premultiplied RGBA is the straight RGBA a PNG holds.
fn encode(pix: &Pixmap) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, pix.width(), pix.height());
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(pix.data())?;
    writer.finish()?;
    Ok(out)
}

/// Strokes of a glyph in a box 0.6 wide, 1 tall (y up from the baseline).
fn glyph(c: char) -> &'static [&'static [(f32, f32)]] {
    // seven-segment digits
    const A: &[(f32, f32)] = &[(0.0, 1.0), (0.6, 1.0)];
    const B: &[(f32, f32)] = &[(0.6, 1.0), (0.6, 0.5)];
    const C: &[(f32, f32)] = &[(0.6, 0.5), (0.6, 0.0)];
    const D: &[(f32, f32)] = &[(0.0, 0.0), (0.6, 0.0)];
    const E: &[(f32, f32)] = &[(0.0, 0.5), (0.0, 0.0)];
    const F: &[(f32, f32)] = &[(0.0, 1.0), (0.0, 0.5)];
    const G: &[(f32, f32)] = &[(0.0, 0.5), (0.6, 0.5)];
    match c {
        '0' => &[A, B, C, D, E, F],
        '1' => &[B, C],
        '2' => &[A, B, G, E, D],
        '3' => &[A, B, G, C, D],
        '4' => &[F, G, B, C],
        '5' => &[A, F, G, C, D],
        '6' => &[A, F, G, C, D, E],
        '7' => &[A, B, C],
        '8' => &[A, B, C, D, E, F, G],
        '9' => &[A, B, C, D, F, G],
        '.' => &[&[(0.25, 0.0), (0.35, 0.0)]],
        'm' => &[
            &[(0.0, 0.0), (0.0, 0.6), (0.6, 0.6), (0.6, 0.0)],
            &[(0.3, 0.6), (0.3, 0.0)],
        ],
        _ => &[],
    }
}

/// Draw `text` with its baseline at `y`, starting at `x`.
fn draw_text(pix: &mut Pixmap, text: &str, x: f32, y: f32, paint: &Paint) {
    let mut pb = PathBuilder::new();
    for (i, c) in text.chars().enumerate() {
        let x0 = x + i as f32 * 0.9 * GLYPH;
        for stroke in glyph(c) {
            for (k, &(gx, gy)) in stroke.iter().enumerate() {
                let (px, py) = (x0 + gx * GLYPH, y - gy * GLYPH);
                if k == 0 {
                    pb.move_to(px, py);
                } else {
                    pb.line_to(px, py);
                }
            }
        }
    }
    if let Some(path) = pb.finish() {
        let stroke = Stroke {
            width: 2.5,
            ..Stroke::default()
        };
        pix.stroke_path(&path, paint, &stroke, Transform::identity(), None);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shelf_layout_does_not_overlap() {
        let sizes = [[10.0, 5.0], [3.0, 8.0], [7.0, 7.0], [2.0, 2.0]];
        let (at, total) = layout(&sizes, 1.0);
        for i in 0..4 {
            assert!(at[i][0] + sizes[i][0] <= total[0] + 1e-9);
            assert!(at[i][1] + sizes[i][1] <= total[1] + 1e-9);
            for j in i + 1..4 {
                let apart = at[i][0] + sizes[i][0] <= at[j][0]
                    || at[j][0] + sizes[j][0] <= at[i][0]
                    || at[i][1] + sizes[i][1] <= at[j][1]
                    || at[j][1] + sizes[j][1] <= at[i][1];
                assert!(apart, "{i} and {j} overlap");
            }
        }
    }
}
