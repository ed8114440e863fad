//! Pattern exports: SVG at true scale with seam labels, DXF read back with
//! an independent DXF reader, and the PNG preview.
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
    flatten(mesh, &FlattenParams::default()).unwrap()
}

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
    let svg = render(&view, &lone(&view, 1.0), 1.0);
    // 120 mm pattern + 2 × 10 mm margin
    assert!(svg.contains(r#"width="140.000mm""#), "{}", &svg[..200]);
    assert!(svg.contains(r#"viewBox="0 0 140.000 "#));
    assert_eq!(svg.matches("<path d=").count(), m.triangle_count());
    assert_eq!(
        svg.matches(">07</text>").count(),
        1,
        "one label per seam run"
    );
    assert!(svg.contains("20 mm"), "scale bar of a round length");
    // input in cm: the same pattern is 10× larger in mm
    let svg_cm = render(&view, &lone(&view, 10.0), 10.0);
    assert!(svg_cm.contains(r#"width="1220.000mm""#));
    let dir = tempfile::tempdir().unwrap();
    let piece = lone(&view, 1.0);
    write_svg(&dir.path().join("segment_03.svg"), &view, &piece, 1.0).unwrap();
    assert!(
        write_svg(
            &dir.path().join("missing/segment_03.svg"),
            &view,
            &piece,
            1.0
        )
        .is_err()
    );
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
    write_preview(&path, &views, 1.0).unwrap();
    if let Some(keep) = std::env::var_os("FLATCUT_KEEP_PREVIEW") {
        std::fs::copy(&path, keep).unwrap();
    }
    let img = tiny_skia::Pixmap::load_png(&path).unwrap();
    assert_eq!(img.width(), 1600);
    // the flat sheet is isometric: its pixels are the scale's blue
    let blue = img
        .pixels()
        .iter()
        .filter(|p| (p.red(), p.green(), p.blue()) == (40, 90, 220))
        .count();
    assert!(blue > 10_000, "{blue} blue pixels");
}
