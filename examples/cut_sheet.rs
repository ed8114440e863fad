//! The README's picture of what a job gives: the scan's segmented view
//! beside its pieces' cut files (cut line, sew line, notches, labels,
//! grain, stretch map) as `patterns/*.svg` draw them, rendered by resvg.
//!
//! usage: cargo run --release --example cut_sheet --features cut-sheet -- MESH CONFIG OUT.png
//!
//! The segmented view is an orthographic view along the scan's shortest
//! bounding-box axis, each segment in its colour (`segmented.ply`'s),
//! shaded by its facing; the pieces are laid out in rows at one scale.
use std::path::{Path, PathBuf};

use flatcut::config::Config;
use flatcut::export::preview::fill_triangle;
use flatcut::export::segment_color;
use flatcut::mesh::{ReadOptions, read};
use resvg::usvg;
use tiny_skia::{Paint, Pixmap, PixmapPaint, Transform};

/// The picture's width and greatest height, px.
const WIDTH: u32 = 1800;
const MAX_HEIGHT: u32 = 1200;
const PAD: f32 = 16.0;

fn main() -> anyhow::Result<()> {
    let args: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    let [mesh, config, out] = args.as_slice() else {
        anyhow::bail!("usage: cut_sheet MESH CONFIG OUT.png");
    };
    let config = Config::load(config)?;
    let dir = tempfile::tempdir()?;
    flatcut::pipeline::run(mesh, &config.job_params(), dir.path())?;
    let segments = numbered(&dir.path().join("segments"), "obj");
    let svgs = numbered(&dir.path().join("patterns"), "svg");
    // the scan on the left third, the pieces on the rest
    let left = WIDTH as f32 / 4.0;
    let view = segmented_view(&segments, left as u32)?;
    let mut opt = usvg::Options::default();
    opt.fontdb_mut().load_system_fonts();
    let trees = svgs
        .iter()
        .map(|f| Ok(usvg::Tree::from_data(&std::fs::read(f)?, &opt)?))
        .collect::<anyhow::Result<Vec<_>>>()?;
    // rows of pieces at one scale, the rows' width chosen for the largest
    // scale that fits the pieces into the width and MAX_HEIGHT
    let sizes: Vec<(f32, f32)> = trees
        .iter()
        .map(|t| (t.size().width(), t.size().height()))
        .collect();
    let room = WIDTH as f32 - left - 2.0 * PAD;
    let (px, placed, (_, rows_mm)) = (1..=sizes.len())
        .map(|per_row| {
            let rows = shelves(&sizes, per_row);
            let px = (room / rows.1.0).min((MAX_HEIGHT as f32 - 2.0 * PAD) / rows.1.1);
            (px, rows.0, rows.1)
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .ok_or_else(|| anyhow::anyhow!("no pieces"))?;
    let height = ((rows_mm * px).max(view.height() as f32) + 2.0 * PAD).ceil() as u32;
    let mut pix = Pixmap::new(WIDTH, height).ok_or_else(|| anyhow::anyhow!("image too large"))?;
    pix.fill(tiny_skia::Color::WHITE);
    pix.draw_pixmap(
        PAD as i32,
        PAD as i32,
        view.as_ref(),
        &PixmapPaint::default(),
        Transform::identity(),
        None,
    );
    for (t, (x, y)) in trees.iter().zip(placed) {
        let at = Transform::from_row(px, 0.0, 0.0, px, left + PAD + x * px, PAD + y * px);
        resvg::render(t, at, &mut pix.as_mut());
    }
    pix.save_png(out)?;
    println!("{}: {} pieces", out.display(), trees.len());
    Ok(())
}

/// Boxes (mm) placed `per_row` to a row: each box's place, and the
/// layout's width and height.
fn shelves(sizes: &[(f32, f32)], per_row: usize) -> (Vec<(f32, f32)>, (f32, f32)) {
    let (mut at, mut width, mut y) = (Vec::new(), 0.0f32, 0.0f32);
    for row in sizes.chunks(per_row) {
        let mut x = 0.0;
        for &(w, _) in row {
            at.push((x, y));
            x += w;
        }
        width = width.max(x);
        y += row.iter().map(|s| s.1).fold(0.0, f32::max);
    }
    (at, (width, y))
}

/// `dir/segment_NN.ext`, in order.
fn numbered(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    files.sort();
    files
}

/// The segments (OBJs, in input units) seen along the bounding box's
/// shortest axis, painted far to near, `width` px wide.
fn segmented_view(segments: &[PathBuf], width: u32) -> anyhow::Result<Pixmap> {
    let mut tris: Vec<([[f64; 3]; 3], usize)> = Vec::new();
    for (id, f) in segments.iter().enumerate() {
        let (m, _) = read(f, &ReadOptions::default())?;
        tris.extend(
            m.triangles
                .iter()
                .map(|t| (t.map(|v| m.positions[v as usize]), id)),
        );
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in tris.iter().flat_map(|t| t.0) {
        for c in 0..3 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    // look along the shortest axis (towards -axis), the other two across
    let axis = (0..3)
        .min_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
        .unwrap_or(2);
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    let span = (hi[u] - lo[u]).max(hi[v] - lo[v]).max(f64::MIN_POSITIVE);
    let s = (width as f64 - 2.0 * PAD as f64) / span;
    let height = ((hi[v] - lo[v]) * s) as u32 + 2 * PAD as u32;
    let mut pix =
        Pixmap::new(width, height.max(1)).ok_or_else(|| anyhow::anyhow!("view too large"))?;
    tris.sort_by(|a, b| {
        let depth = |t: &[[f64; 3]; 3]| t.iter().map(|p| p[axis]).sum::<f64>();
        depth(&a.0).total_cmp(&depth(&b.0))
    });
    let mut paint = Paint::default();
    for (t, id) in &tris {
        let e1 = [0, 1, 2].map(|c| t[1][c] - t[0][c]);
        let e2 = [0, 1, 2].map(|c| t[2][c] - t[0][c]);
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len == 0.0 {
            continue;
        }
        let shade = 0.35 + 0.65 * (n[axis] / len).abs();
        let [r, g, b] = segment_color(*id).map(|c| (c as f64 * shade) as u8);
        paint.set_color_rgba8(r, g, b, 255);
        let px = |p: [f64; 3]| {
            [
                PAD + ((p[u] - lo[u]) * s) as f32,
                PAD + ((hi[v] - p[v]) * s) as f32,
            ]
        };
        fill_triangle(&mut pix, &paint, [px(t[0]), px(t[1]), px(t[2])]);
    }
    Ok(pix)
}
