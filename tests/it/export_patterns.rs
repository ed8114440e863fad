//! Pattern exports: SVG at true scale with seam labels, DXF read back with
//! an independent DXF reader, and the PNG preview.
use flatcut::export::colour::Scale;
use flatcut::export::dxf::write_dxf;
use flatcut::export::piece::CutPiece;
use flatcut::export::preview::write_preview;
use flatcut::export::svg::{PatternView, render, write_svg};
use flatcut::flatten::{FlattenParams, Pattern, flatten};
use flatcut::mesh::Mesh;
use flatcut::params::{DxfFlavour, PatternParams};

use crate::support::quad_grid;

/// A `w × h` rectangle (input units) as an `nu × nv` grid, bent by `z`.
fn sheet(w: f64, h: f64, nu: usize, nv: usize, z: impl Fn(f64, f64) -> f64) -> Mesh {
    quad_grid(nu, nv, false, false, |i, j| {
        let (x, y) = (w * i as f64 / nu as f64, h * j as f64 / nv as f64);
        [x, y, z(x, y)]
    })
}

fn flat(mesh: &Mesh) -> Pattern {
    flatten(mesh, &FlattenParams::default(), crate::support::target()).unwrap()
}

/// The default target's colour scale.
const SCALE: Scale = Scale { target: 0.02 };

/// A lone piece's cut-file geometry (no seams), `k` mm per unit.
fn lone(view: &PatternView, k: f64) -> CutPiece {
    CutPiece::build(view, &[], Vec::new(), &PatternParams::default(), "sheet", k)
}

/// Seam labels on the sheet's left side (x = 0): neighbour 7.
fn left_seams(mesh: &Mesh, p: &Pattern) -> Vec<(u32, u32, u32)> {
    let n = p.outline.len();
    (0..n)
        .map(|k| (p.outline[k], p.outline[(k + 1) % n]))
        .filter(|&(a, b)| {
            mesh.positions[a as usize][0] == 0.0 && mesh.positions[b as usize][0] == 0.0
        })
        .map(|(a, b)| (a, b, 7))
        .collect()
}

#[test]
fn svg_is_true_scale_in_mm_with_labelled_seams() {
    let m = sheet(120.0, 40.0, 12, 4, |_, _| 0.0);
    let p = flat(&m);
    let seams = left_seams(&m, &p);
    assert_eq!(seams.len(), 4);
    let view = PatternView {
        id: 3,
        mesh: &m,
        pattern: &p,
        seams: &seams,
    };
    let mut piece = lone(&view, 1.0);
    piece.partners = vec![(4, 7)]; // seam 4 joins it to piece 7
    let svg = render(&view, &piece, SCALE, 1.0);
    // 120 mm pattern + 2 × 10 mm margin, the legend's 130 mm wider
    assert!(svg.contains(r#"width="150.000mm""#), "{}", &svg[..200]);
    assert!(svg.contains(r#"viewBox="0 0 150.000 "#));
    // a flat sheet is isometric: one path of the scale's first step, a
    // triangle each
    assert_eq!(svg.matches("<path fill=\"rgb(").count(), 1);
    let map = svg.split("<path fill=\"rgb(").nth(1).unwrap();
    assert_eq!(
        map.split("\"/>").next().unwrap().matches('Z').count(),
        m.triangle_count()
    );
    assert_eq!(
        svg.matches(">S4 to 07</text>").count(),
        1,
        "one label per seam run"
    );
    assert!(svg.contains("20 mm"), "scale bar of a round length");
    // input in cm: the same pattern is 10× larger in mm
    let svg_cm = render(&view, &lone(&view, 10.0), SCALE, 10.0);
    assert!(svg_cm.contains(r#"width="1220.000mm""#));
    let dir = tempfile::tempdir().unwrap();
    let piece = lone(&view, 1.0);
    write_svg(
        &dir.path().join("segment_03.svg"),
        &view,
        &piece,
        SCALE,
        1.0,
    )
    .unwrap();
    let missing = dir.path().join("missing/segment_03.svg");
    assert!(write_svg(&missing, &view, &piece, SCALE, 1.0).is_err());
}

#[test]
fn dxf_reads_back_as_a_closed_polyline_of_the_outline() {
    // a bent sheet: the outline of the pattern is not the 3D rectangle's,
    // so compare with the pattern's own outline length
    let m = sheet(60.0, 30.0, 12, 6, |x, _| 0.002 * (x - 30.0) * (x - 30.0));
    let p = flat(&m);
    let view = PatternView {
        id: 0,
        mesh: &m,
        pattern: &p,
        seams: &[],
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("segment_00.dxf");
    write_dxf(&path, &lone(&view, 1.0), DxfFlavour::Plain).unwrap();
    let drawing = dxf::Drawing::load_file(&path).unwrap();
    let polylines: Vec<_> = drawing
        .entities()
        .filter_map(|e| match &e.specific {
            dxf::entities::EntityType::Polyline(pl) => Some(pl),
            _ => None,
        })
        .collect();
    assert_eq!(polylines.len(), 1);
    let pl = polylines[0];
    assert!(pl.is_closed());
    let pts: Vec<(f64, f64)> = pl
        .vertices()
        .map(|v| (v.location.x, v.location.y))
        .collect();
    assert_eq!(pts.len(), p.outline.len());
    let dxf_len: f64 = (0..pts.len())
        .map(|k| {
            let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
            (b.0 - a.0).hypot(b.1 - a.1)
        })
        .sum();
    let uv_len: f64 = (0..p.outline.len())
        .map(|k| {
            let (a, b) = (
                p.uv[p.outline[k] as usize],
                p.uv[p.outline[(k + 1) % p.outline.len()] as usize],
            );
            (b[0] - a[0]).hypot(b[1] - a[1])
        })
        .sum();
    assert!((dxf_len - uv_len).abs() < 1e-4, "{dxf_len} vs {uv_len}");
    // and the pattern keeps the 3D boundary length closely (a mild bend)
    let l3: f64 = (0..p.outline.len())
        .map(|k| {
            let (a, b) = (
                m.positions[p.outline[k] as usize],
                m.positions[p.outline[(k + 1) % p.outline.len()] as usize],
            );
            ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
        })
        .sum();
    assert!((dxf_len / l3 - 1.0).abs() < 0.01, "{dxf_len} vs 3D {l3}");
}

#[test]
fn preview_png_shows_every_pattern() {
    let a = sheet(100.0, 50.0, 20, 10, |_, _| 0.0);
    let b = sheet(40.0, 40.0, 10, 10, |x, y| 0.01 * (x * x + y * y)); // curved: red-ish
    let (pa, pb) = (flat(&a), flat(&b));
    let views = [
        PatternView {
            id: 0,
            mesh: &a,
            pattern: &pa,
            seams: &[],
        },
        PatternView {
            id: 1,
            mesh: &b,
            pattern: &pb,
            seams: &[],
        },
    ];
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("preview.png");
    write_preview(&path, &views, SCALE, 1.0).unwrap();
    if let Some(keep) = std::env::var_os("FLATCUT_KEEP_PREVIEW") {
        std::fs::copy(&path, keep).unwrap();
    }
    let img = tiny_skia::Pixmap::load_png(&path).unwrap();
    assert_eq!(img.width(), 1600);
    // the flat sheet is isometric: its pixels are the scale's blue
    let blue = |img: &tiny_skia::Pixmap| {
        img.pixels()
            .iter()
            .filter(|p| (p.red(), p.green(), p.blue()) == (40, 90, 220))
            .count()
    };
    assert!(blue(&img) > 10_000, "{} blue pixels", blue(&img));
    // The same patterns 1e45 times as large (units of 1e45 mm, beyond
    // f32): the same image but for the scale bar's label. Laid out in
    // f32, its height was NaN and no image was made; with its scale
    // clamped at 1e-9 mm, a pattern 1e-45 mm across was a dot.
    // And as small, in units of 1e-45 mm.
    for k in [1e45, 1e-45] {
        let other = dir.path().join("other.png");
        write_preview(&other, &views, SCALE, k).unwrap();
        let big = tiny_skia::Pixmap::load_png(&other).unwrap();
        assert_eq!(
            (big.width(), big.height()),
            (img.width(), img.height()),
            "×{k}"
        );
        let (b, i) = (blue(&big) as f64, blue(&img) as f64);
        assert!(
            (b - i).abs() <= 0.01 * i,
            "×{k}: {b} blue pixels against {i}"
        );
    }
}

#[test]
fn a_300k_triangle_piece_draws_under_2_mb_and_renders() {
    // 388 × 388 quads: 301 088 triangles on a 300 × 200 mm sheet, laid
    // flat as it is (flattening it would take the test's time, not the
    // export's): uv = (x, y), the outline its rim counter-clockwise
    let n = 388;
    let m = sheet(300.0, 200.0, n, n, |_, _| 0.0);
    let start = std::time::Instant::now();
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let outline = (0..n)
        .map(|i| id(i, 0))
        .chain((0..n).map(|j| id(n, j)))
        .chain((1..=n).rev().map(|i| id(i, n)))
        .chain((1..=n).rev().map(|j| id(0, j)))
        .collect();
    let p = Pattern {
        uv: m.positions.iter().map(|q| [q[0], q[1]]).collect(),
        outline,
        // the worst case for the map: a different stretch in every triangle
        stretch: (0..m.triangle_count())
            .map(|t| 1.0 + 0.05 * ((t as f64 * 0.618_034).fract()))
            .collect(),
        area_2d: 300.0 * 200.0,
        area_3d: 300.0 * 200.0,
        ..flat(&sheet(3.0, 2.0, 3, 2, |_, _| 0.0))
    };
    let view = PatternView {
        id: 0,
        mesh: &m,
        pattern: &p,
        seams: &[],
    };
    let params = PatternParams {
        seam_allowance_mm: 10.0,
        ..PatternParams::default()
    };
    let piece = CutPiece::build(&view, &[], Vec::new(), &params, "terrain", 1.0);
    let svg = render(&view, &piece, SCALE, 1.0);
    assert!(svg.len() < 2 << 20, "{} bytes", svg.len());
    // it renders: parsed and drawn by resvg, the map's colours inside
    let tree = resvg::usvg::Tree::from_str(&svg, &resvg::usvg::Options::default()).unwrap();
    let size = tree.size();
    let zoom = 800.0 / size.width();
    let mut pix = tiny_skia::Pixmap::new(800, (size.height() * zoom).ceil() as u32).unwrap();
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(zoom, zoom),
        &mut pix.as_mut(),
    );
    // the middle of the sheet, in page mm: margin 10 + allowance 10 + 150
    let (x, y) = ((170.0 * zoom) as u32, (120.0 * zoom) as u32);
    let c = pix.pixel(x, y).unwrap();
    assert!(
        c.alpha() == 255 && (c.red(), c.green(), c.blue()) != (255, 255, 255),
        "{c:?}"
    );
    let elapsed = start.elapsed().as_secs_f64();
    eprintln!(
        "300k-triangle piece: SVG {} kB, drawn and rendered in {elapsed:.1} s",
        svg.len() / 1024
    );
}
