//! `patterns/segment_NN.dxf`: the pattern's outline as one closed polyline
//! in millimetres, for cutting machines. Written as ASCII DXF R12 (AC1009)
//! with a `POLYLINE`/`VERTEX`/`SEQEND` entity: the oldest, most widely read
//! form (LWPOLYLINE needs R2000's handles and object tables). `$INSUNITS = 4`
//! marks millimetres for readers that look.
use std::fmt::Write as _;
use std::path::Path;

use super::svg::{PatternView, outline_mm};
use super::write_file;
use crate::error::Result;

/// Write the DXF of one pattern's outline.
pub fn write_dxf(path: &Path, view: &PatternView, mm_per_unit: f64) -> Result<()> {
    write_file(path, render(view, mm_per_unit).as_bytes())
}

/// The DXF document of one pattern's outline.
pub fn render(view: &PatternView, mm_per_unit: f64) -> String {
    let (outline, _) = outline_mm(view, mm_per_unit);
    let mut s = String::with_capacity(64 * outline.len() + 512);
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
    ] {
        pair(c, v);
    }
    for (c, v) in [
        (0, "ENDSEC"),
        (0, "SECTION"),
        (2, "ENTITIES"),
        (0, "POLYLINE"),
        (8, "PATTERN"),
    ] {
        pair(c, v);
    }
    pair(66, "1"); // vertices follow
    pair(70, "1"); // closed
    for (c, v) in [(10, "0.0"), (20, "0.0"), (30, "0.0")] {
        pair(c, v);
    }
    for p in &outline {
        pair(0, "VERTEX");
        pair(8, "PATTERN");
        pair(10, &format!("{:.6}", p[0]));
        pair(20, &format!("{:.6}", p[1]));
        pair(30, "0.0");
    }
    for (c, v) in [(0, "SEQEND"), (8, "PATTERN"), (0, "ENDSEC"), (0, "EOF")] {
        pair(c, v);
    }
    s
}
