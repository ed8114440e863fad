//! `patterns/segment_NN.dxf`: one piece's cut file in millimetres, each role
//! on its own layer: the cut line and the sew line as closed polylines,
//! notches and the grain line as lines, dart legs as open polylines, the
//! label and the notches' numbers as text ([`Layer`]).
//!
//! Written as ASCII DXF R12 (AC1009): `POLYLINE`/`VERTEX`/`SEQEND`, `LINE`
//! and `TEXT` with a `LAYER` table (and the `CONTINUOUS` line type it
//! names), the oldest, most widely read form: R12-only readers (many
//! cutters' and garment systems' importers) read it, and so do newer ones
//! (the tests read it back with the `dxf` crate). A newer DXF would add
//! handles and object tables and nothing a cutting table uses.
//! `$INSUNITS = 4` marks millimetres for readers that look.
//!
//! `[pattern] dxf_flavour = "aama"` writes the ASTM D6673 / AAMA layout
//! garment CAD exchanges: the piece as a block (named after it) inserted
//! once, on AAMA's numbered layers, with `Piece Name:` text on the cut
//! line's layer. It covers boundary, sew line, notches, grain line,
//! internal lines (darts) and annotation; not AAMA's grading (sizes),
//! turn/curve point layers or the `.rul` rule file.
use std::fmt::Write as _;
use std::path::Path;

use super::piece::CutPiece;
use super::write_file;
use crate::error::Result;
use crate::params::DxfFlavour;

/// What an entity of a cut file is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layer {
    Cut,
    Sew,
    Notch,
    Grain,
    Text,
    Dart,
    /// The sheet's outline in `nest.dxf`.
    Sheet,
}

impl Layer {
    /// The layers of a piece's cut file.
    pub const PIECE: [Layer; 6] = [
        Layer::Cut,
        Layer::Sew,
        Layer::Notch,
        Layer::Grain,
        Layer::Text,
        Layer::Dart,
    ];

    /// The layers of `nest.dxf`.
    pub const SHEET: [Layer; 3] = [Layer::Sheet, Layer::Cut, Layer::Text];

    /// The layer's name in a file of `flavour`.
    pub fn name(self, flavour: DxfFlavour) -> &'static str {
        match (flavour, self) {
            (DxfFlavour::Plain, Layer::Cut) => "CUT",
            (DxfFlavour::Plain, Layer::Sew) => "SEW",
            (DxfFlavour::Plain, Layer::Notch) => "NOTCH",
            (DxfFlavour::Plain, Layer::Grain) => "GRAIN",
            (DxfFlavour::Plain, Layer::Text) => "TEXT",
            (DxfFlavour::Plain, Layer::Dart) => "DART",
            (DxfFlavour::Aama, Layer::Cut) => "1",
            (DxfFlavour::Aama, Layer::Sew) => "14",
            (DxfFlavour::Aama, Layer::Notch) => "4",
            (DxfFlavour::Aama, Layer::Grain) => "7",
            (DxfFlavour::Aama, Layer::Text) => "15",
            (DxfFlavour::Aama, Layer::Dart) => "8",
            (_, Layer::Sheet) => "SHEET",
        }
    }

    /// AutoCAD colour index, so a viewer tells the roles apart.
    fn colour(self) -> u8 {
        match self {
            Layer::Cut => 7,
            Layer::Sew => 5,
            Layer::Notch => 1,
            Layer::Grain => 3,
            Layer::Text => 8,
            Layer::Dart => 6,
            Layer::Sheet => 4,
        }
    }
}

/// A DXF text being written: group-code pairs.
struct Doc {
    s: String,
    flavour: DxfFlavour,
}

impl Doc {
    /// A document with the header (R12, mm) and the tables of `layers`.
    fn begin(capacity: usize, flavour: DxfFlavour, layers: &[Layer]) -> Self {
        let mut d = Doc {
            s: String::with_capacity(capacity),
            flavour,
        };
        d.pairs(&[
            (0, "SECTION"),
            (2, "HEADER"),
            (9, "$ACADVER"),
            (1, "AC1009"),
            (9, "$INSUNITS"),
            (70, "4"),
            (0, "ENDSEC"),
            (0, "SECTION"),
            (2, "TABLES"),
            (0, "TABLE"),
            (2, "LTYPE"),
            (70, "1"),
            (0, "LTYPE"),
            (2, "CONTINUOUS"),
            (70, "0"),
            (3, "Solid line"),
            (72, "65"),
            (73, "0"),
            (40, "0.0"),
            (0, "ENDTAB"),
            (0, "TABLE"),
            (2, "LAYER"),
        ]);
        d.pair(70, layers.len());
        for &layer in layers {
            d.pairs(&[(0, "LAYER"), (2, layer.name(flavour)), (70, "0")]);
            d.pair(62, layer.colour());
            d.pair(6, "CONTINUOUS");
        }
        d.pairs(&[(0, "ENDTAB"), (0, "ENDSEC")]);
        d
    }

    /// The document, closed.
    fn end(mut self) -> String {
        self.pairs(&[(0, "ENDSEC"), (0, "EOF")]);
        self.s
    }

    fn pair(&mut self, code: u32, value: impl std::fmt::Display) {
        let _ = write!(self.s, "{code:>3}\n{value}\n");
    }

    fn pairs(&mut self, pairs: &[(u32, &str)]) {
        for &(c, v) in pairs {
            self.pair(c, v);
        }
    }

    fn point(&mut self, base: u32, p: [f64; 2]) {
        self.pair(base, format_args!("{:.6}", p[0]));
        self.pair(base + 10, format_args!("{:.6}", p[1]));
        self.pair(base + 20, "0.0");
    }

    fn entity(&mut self, kind: &str, layer: Layer) {
        self.pair(0, kind);
        self.pair(8, layer.name(self.flavour));
    }

    fn polyline(&mut self, layer: Layer, points: &[[f64; 2]], closed: bool) {
        self.entity("POLYLINE", layer);
        self.pair(66, 1); // vertices follow
        self.pair(70, u8::from(closed));
        self.point(10, [0.0, 0.0]);
        for &p in points {
            self.entity("VERTEX", layer);
            self.point(10, p);
        }
        self.entity("SEQEND", layer);
    }

    fn line(&mut self, layer: Layer, [a, b]: [[f64; 2]; 2]) {
        self.entity("LINE", layer);
        self.point(10, a);
        self.point(11, b);
    }

    fn text(&mut self, layer: Layer, at: [f64; 2], height: f64, text: &str) {
        self.entity("TEXT", layer);
        self.point(10, at);
        self.pair(40, format_args!("{height:.3}"));
        self.pair(1, ascii(text));
    }
}

/// R12 text is 8-bit in the reader's code page: anything else is written
/// as `_`.
fn ascii(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_graphic() || c == ' ' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Write the DXF of one piece.
pub fn write_dxf(path: &Path, piece: &CutPiece, flavour: DxfFlavour) -> Result<()> {
    write_file(path, render(piece, flavour).as_bytes())
}

/// The DXF document of one piece.
pub fn render(piece: &CutPiece, flavour: DxfFlavour) -> String {
    let mut d = Doc::begin(
        64 * (piece.sew.len() + piece.cut.len()) + 4096,
        flavour,
        &Layer::PIECE,
    );
    let name = format!("segment_{:02}", piece.id);
    if flavour == DxfFlavour::Aama {
        d.pairs(&[(0, "SECTION"), (2, "BLOCKS"), (0, "BLOCK"), (8, "1")]);
        d.pair(2, &name);
        d.pair(70, 0);
        d.point(10, [0.0, 0.0]);
        d.pair(3, &name);
        entities(&mut d, piece, &name);
        d.pairs(&[(0, "ENDBLK"), (8, "1"), (0, "ENDSEC")]);
        d.pairs(&[(0, "SECTION"), (2, "ENTITIES"), (0, "INSERT"), (8, "1")]);
        d.pair(2, &name);
        d.point(10, [0.0, 0.0]);
    } else {
        d.pairs(&[(0, "SECTION"), (2, "ENTITIES")]);
        entities(&mut d, piece, &name);
    }
    d.end()
}

/// A placed piece of a sheet: its cut line on the sheet, and its label
/// (lower-left corner, height in mm, text).
pub struct Placed<'a> {
    pub outline: &'a [[f64; 2]],
    pub label_at: [f64; 2],
    pub label_height: f64,
    pub label: &'a str,
}

/// `nest.dxf`: the sheet's outline on SHEET, every placed piece's cut line
/// on CUT and its label on TEXT (plain layers).
pub fn render_sheet(sheet: &[[f64; 2]], pieces: &[Placed]) -> String {
    let n: usize = pieces.iter().map(|p| p.outline.len()).sum();
    let mut d = Doc::begin(64 * n + 4096, DxfFlavour::Plain, &Layer::SHEET);
    d.pairs(&[(0, "SECTION"), (2, "ENTITIES")]);
    d.polyline(Layer::Sheet, sheet, true);
    for p in pieces {
        d.polyline(Layer::Cut, p.outline, true);
        d.text(Layer::Text, p.label_at, p.label_height, p.label);
    }
    d.end()
}

/// The piece's entities. Each notch is a `LINE` followed by its number
/// (`seam.index`) as `TEXT` on the notch layer.
fn entities(d: &mut Doc, piece: &CutPiece, name: &str) {
    d.polyline(Layer::Cut, &piece.cut, true);
    if piece.allowance > 0.0 {
        d.polyline(Layer::Sew, &piece.sew, true);
    }
    let small = 0.6 * piece.label.height;
    for n in &piece.notches {
        d.line(Layer::Notch, piece.notch_line(n));
        let back = super::piece::NOTCH_DEPTH + small;
        let at = [n.at[0] - back * n.normal[0], n.at[1] - back * n.normal[1]];
        d.text(Layer::Notch, at, small, &format!("{}.{}", n.seam, n.index));
    }
    for leg in &piece.darts {
        d.polyline(Layer::Dart, leg, false);
    }
    let [a, b] = piece.grain;
    d.line(Layer::Grain, [a, b]);
    for (tip, from) in [(a, b), (b, a)] {
        for head in arrow_head(tip, from, piece.label.height) {
            d.line(Layer::Grain, head);
        }
    }
    if d.flavour == DxfFlavour::Aama {
        let h = piece.label.height;
        let b = piece.label.bounds();
        d.text(
            Layer::Cut,
            [b[0], b[1] - 1.4 * h],
            h,
            &format!("Piece Name: {name}"),
        );
    }
    for (at, line) in piece.label.baselines() {
        d.text(Layer::Text, at, piece.label.height, line);
    }
}

/// The two strokes of an arrow head at `tip` of a line from `from`.
pub(crate) fn arrow_head(tip: [f64; 2], from: [f64; 2], size: f64) -> [[[f64; 2]; 2]; 2] {
    let (dx, dy) = (tip[0] - from[0], tip[1] - from[1]);
    let l = dx.hypot(dy).max(f64::MIN_POSITIVE);
    let (ux, uy) = (dx / l * size, dy / l * size);
    [
        [tip, [tip[0] - ux - 0.5 * uy, tip[1] - uy + 0.5 * ux]],
        [tip, [tip[0] - ux + 0.5 * uy, tip[1] - uy - 0.5 * ux]],
    ]
}
