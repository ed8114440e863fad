//! `patterns/segment_NN.dxf` (one pattern's outline) and `nest.dxf` (the
//! sheet, every placed piece and its label): closed polylines in
//! millimetres, for cutting machines. Written as ASCII DXF R12 (AC1009)
//! with `POLYLINE`/`VERTEX`/`SEQEND` entities: the oldest, most widely read
//! form (LWPOLYLINE needs R2000's handles and object tables). `$INSUNITS = 4`
//! marks millimetres for readers that look.
use std::fmt::Write as _;
use std::path::Path;

use super::svg::{PatternView, outline_mm};
use super::write_file;
use crate::error::Result;

/// The layer of a pattern's outline (and of a nested piece).
pub const PATTERN_LAYER: &str = "PATTERN";

/// Write the DXF of one pattern's outline.
pub fn write_dxf(path: &Path, view: &PatternView, mm_per_unit: f64) -> Result<()> {
    write_file(path, render(view, mm_per_unit).as_bytes())
}

/// The DXF document of one pattern's outline.
pub fn render(view: &PatternView, mm_per_unit: f64) -> String {
    let (outline, _) = outline_mm(view, mm_per_unit);
    document(&[(PATTERN_LAYER, &outline)], &[])
}

/// A text on a layer: its layer, lower-left corner, height (mm) and text.
pub struct Label<'a> {
    pub layer: &'a str,
    pub at: [f64; 2],
    pub height: f64,
    pub text: &'a str,
}

/// A DXF document of closed polylines `(layer, points)` and labels.
pub fn document(polylines: &[(&str, &[[f64; 2]])], labels: &[Label]) -> String {
    let n: usize = polylines.iter().map(|p| p.1.len()).sum();
    let mut s = String::with_capacity(64 * n + 512);
    let mut pair = |code: u32, value: &str| {
        let _ = write!(s, "{code:>3}\n{value}\n");
    };
    for (c, v) in [
        (0, "SECTION"),
        (2, "HEADER"),
        (9, "$ACADVER"),
        (1, "AC1009"),
        (9, "$INSUNITS"),
        (70, "4"),
        (0, "ENDSEC"),
        (0, "SECTION"),
        (2, "ENTITIES"),
    ] {
        pair(c, v);
    }
    for (layer, points) in polylines {
        pair(0, "POLYLINE");
        pair(8, layer);
        pair(66, "1"); // vertices follow
        pair(70, "1"); // closed
        for (c, v) in [(10, "0.0"), (20, "0.0"), (30, "0.0")] {
            pair(c, v);
        }
        for p in *points {
            pair(0, "VERTEX");
            pair(8, layer);
            pair(10, &format!("{:.6}", p[0]));
            pair(20, &format!("{:.6}", p[1]));
            pair(30, "0.0");
        }
        pair(0, "SEQEND");
        pair(8, layer);
    }
    for l in labels {
        pair(0, "TEXT");
        pair(8, l.layer);
        pair(10, &format!("{:.6}", l.at[0]));
        pair(20, &format!("{:.6}", l.at[1]));
        pair(30, "0.0");
        pair(40, &format!("{:.3}", l.height));
        pair(1, l.text);
    }
    for (c, v) in [(0, "ENDSEC"), (0, "EOF")] {
        pair(c, v);
    }
    s
}
