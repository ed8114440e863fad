//! Nesting: a job's pieces laid out on the sheet they are cut from (issue
//! 16). The sheet is a strip of fixed width (`sheet_width_mm`, across y)
//! and free length (along x, the roll's direction); a nest places every
//! piece once, rotated only as `rotations` allows and mirrored only with
//! `mirror`, with `spacing_mm` between pieces and to the sheet's edges, and
//! makes the used length short.
//!
//! The input is plain closed polygons in millimetres ([`Piece`]): nothing
//! here knows patterns or job folders, so the caller decides what a piece's
//! cut line is (today the pattern's outline; with seam allowance, the cut
//! line) and a batch of jobs is nested together by passing all their
//! pieces with distinct ids.
//!
//! [`nest`] searches with jagua-rs's collision detection ([`search`]);
//! [`shelf`] is the baseline of bounding boxes on shelves; [`check`]
//! verifies any nest independently of both, in f64.
pub mod check;
mod search;
pub mod shelf;
mod simplify;

use std::time::Instant;

use serde::{Deserialize, Serialize};

/// One piece to cut: a closed outline in mm (either winding, not repeating
/// its first point), and the label the nest drawings print on it.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    /// Unique among the pieces of one nest; placements refer to it.
    pub id: usize,
    pub label: String,
    pub outline: Vec<[f64; 2]>,
}

impl Piece {
    /// The enclosed area (mm²), by the shoelace formula.
    pub fn area(&self) -> f64 {
        polygon_area(&self.outline).abs()
    }
}

/// The rotations a piece may be placed in, relative to its outline as given
/// (a pattern's principal axis along x, as in `patterns/*.svg`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Rotations {
    /// Any angle: the best use of material where the sheet has no grain.
    #[serde(rename = "free")]
    Free,
    /// As given only.
    #[serde(rename = "0")]
    Fixed,
    /// As given or turned half a turn: keeps a grain line along x.
    #[serde(rename = "0,180")]
    Grain,
    /// Quarter turns.
    #[serde(rename = "0,90,180,270")]
    Quarter,
}

impl Rotations {
    /// The allowed angles in degrees; `None` for free rotation.
    pub fn angles(self) -> Option<&'static [f64]> {
        match self {
            Rotations::Free => None,
            Rotations::Fixed => Some(&[0.0]),
            Rotations::Grain => Some(&[0.0, 180.0]),
            Rotations::Quarter => Some(&[0.0, 90.0, 180.0, 270.0]),
        }
    }
}

/// `[nest]`: the sheet and how pieces may be laid on it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NestParams {
    /// The material's width; 0 turns nesting off.
    pub sheet_width_mm: f64,
    /// Gap between pieces, and between a piece and the sheet's edges (on
    /// top of any seam allowance: pieces are nested by their cut lines).
    pub spacing_mm: f64,
    pub rotations: Rotations,
    /// Time the search may take; the first complete layout is made even
    /// when it takes longer (measured: a few ms for 40 pieces).
    pub time_limit_ms: u64,
    /// Whether a piece may be laid face down (mirrored). Off: a pattern's
    /// face side matters (printed fabric, a gel sheet's skin side).
    pub mirror: bool,
}

impl Default for NestParams {
    /// 1500 mm: the most common width of fabric on the roll (and wider
    /// than most gel sheets and blanks a piece of a scan is cut from), so a
    /// new user sees how much material a job takes without configuring
    /// anything; free rotation, since flatcut's patterns carry no grain
    /// line of their own (set "0,180" for woven fabric).
    fn default() -> Self {
        Self {
            sheet_width_mm: 1500.0,
            spacing_mm: 3.0,
            rotations: Rotations::Free,
            time_limit_ms: 500,
            mirror: false,
        }
    }
}

impl NestParams {
    pub fn enabled(&self) -> bool {
        self.sheet_width_mm > 0.0
    }
}

/// Where one piece goes: its outline point `p` lands at
/// `R(rotation) · M(p) + translation`, `M` mirroring y when `mirrored`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    pub piece: usize,
    pub rotation_deg: f64,
    pub mirrored: bool,
    pub translation_mm: [f64; 2],
}

impl Placement {
    /// Where the outline point `p` lands.
    pub fn map(&self, [x, y]: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.rotation_deg.to_radians().sin_cos();
        let y = if self.mirrored { -y } else { y };
        let [tx, ty] = self.translation_mm;
        [c * x - s * y + tx, s * x + c * y + ty]
    }

    /// The piece's outline on the sheet.
    pub fn apply(&self, outline: &[[f64; 2]]) -> Vec<[f64; 2]> {
        outline.iter().map(|&p| self.map(p)).collect()
    }
}

/// How a nest was made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// jagua-rs collision detection: bottom-left insertion, then ruin and
    /// recreate on a shrinking strip until the time limit ([`search`]).
    Search,
    /// Bounding boxes on shelves ([`shelf`]), the baseline.
    Shelf,
}

/// A finished nest (report.json `nest`), lengths in mm.
#[derive(Clone, Debug, Serialize)]
pub struct Nest {
    pub method: Method,
    pub sheet_width_mm: f64,
    pub spacing_mm: f64,
    /// From the sheet's start to the end of the last piece plus the
    /// spacing (the same margin as at the start and the sides).
    pub length_mm: f64,
    pub pieces_area_mm2: f64,
    /// Pieces' area over the used sheet (width × length).
    pub utilisation: f64,
    /// One per piece, in the order of the pieces given.
    pub placements: Vec<Placement>,
    /// Wall time of the nesting.
    pub ms: f64,
}

impl Nest {
    /// The nest of `placements` (one per piece, in order), measured.
    fn measure(
        method: Method,
        pieces: &[Piece],
        params: &NestParams,
        placements: Vec<Placement>,
        start: Instant,
    ) -> Self {
        let end = pieces
            .iter()
            .zip(&placements)
            .flat_map(|(p, pl)| pl.apply(&p.outline))
            .map(|q| q[0])
            .fold(0.0, f64::max);
        let length = end + params.spacing_mm;
        let area: f64 = pieces.iter().map(Piece::area).sum();
        Self {
            method,
            sheet_width_mm: params.sheet_width_mm,
            spacing_mm: params.spacing_mm,
            length_mm: length,
            pieces_area_mm2: area,
            utilisation: area / (length * params.sheet_width_mm),
            placements,
            ms: start.elapsed().as_secs_f64() * 1e3,
        }
    }
}

/// What became of a job's nest (report.json `nest`, tagged by `status`).
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Outcome {
    /// `sheet_width_mm = 0`.
    Off,
    Nested(Nest),
    /// The pieces could not be nested (the job's other files are made).
    Refused {
        reason: NestError,
        message: String,
    },
}

impl Outcome {
    /// The outcome of nesting `pieces` with `params` (`Off` when disabled).
    pub fn of(pieces: &[Piece], params: &NestParams) -> Self {
        if !params.enabled() {
            return Outcome::Off;
        }
        match nest(pieces, params) {
            Ok(n) => Outcome::Nested(n),
            Err(reason) => Outcome::Refused {
                message: reason.to_string(),
                reason,
            },
        }
    }
}

/// Why pieces were not nested.
#[derive(Clone, Debug, PartialEq, Serialize, thiserror::Error)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum NestError {
    #[error("nothing to nest")]
    NoPieces,
    #[error("piece ids must be unique: {id} is given twice")]
    DuplicateId { id: usize },
    #[error(
        "piece {piece} needs {needs_mm:.1} mm of sheet width in its narrowest allowed rotation (with {spacing_mm} mm spacing to each edge); the sheet is {sheet_width_mm} mm wide"
    )]
    TooWide {
        piece: usize,
        needs_mm: f64,
        sheet_width_mm: f64,
        spacing_mm: f64,
    },
    #[error("piece {piece}: its outline is not a polygon with area ({points} points)")]
    Degenerate { piece: usize, points: usize },
    /// jagua-rs refused the input (its message).
    #[error("the collision detection refused the pieces: {message}")]
    Engine { message: String },
}

/// Nests `pieces` on the sheet of `params` (which must be enabled), by the
/// search within `params.time_limit_ms`.
pub fn nest(pieces: &[Piece], params: &NestParams) -> Result<Nest, NestError> {
    let start = Instant::now();
    validate(pieces, params)?;
    let placements = search::run(pieces, params, start)?;
    Ok(Nest::measure(
        Method::Search,
        pieces,
        params,
        placements,
        start,
    ))
}

/// Refuses what no nest can place: no pieces, an id twice, an outline
/// without area, a piece wider than the sheet in every allowed rotation.
fn validate(pieces: &[Piece], params: &NestParams) -> Result<(), NestError> {
    if pieces.is_empty() {
        return Err(NestError::NoPieces);
    }
    let mut ids: Vec<usize> = pieces.iter().map(|p| p.id).collect();
    ids.sort_unstable();
    if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
        return Err(NestError::DuplicateId { id: w[0] });
    }
    for p in pieces {
        if p.outline.len() < 3
            || p.area().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
            || p.outline.iter().flatten().any(|c| !c.is_finite())
        {
            return Err(NestError::Degenerate {
                piece: p.id,
                points: p.outline.len(),
            });
        }
        let needs = narrowest(p, params) + 2.0 * params.spacing_mm;
        if needs > params.sheet_width_mm {
            return Err(NestError::TooWide {
                piece: p.id,
                needs_mm: needs,
                sheet_width_mm: params.sheet_width_mm,
                spacing_mm: params.spacing_mm,
            });
        }
    }
    Ok(())
}

/// Angles tried for a freely rotating piece when its narrowest or
/// tightest angle is looked for: every half degree.
const FREE_STEPS: usize = 720;

/// The allowed angles (degrees) at which a piece is checked for width.
fn candidate_angles(params: &NestParams) -> Vec<f64> {
    match params.rotations.angles() {
        Some(a) => a.to_vec(),
        None => (0..FREE_STEPS)
            .map(|k| k as f64 * 360.0 / FREE_STEPS as f64)
            .collect(),
    }
}

/// The piece's extent across the sheet (y) rotated by `deg` (mirroring
/// does not change it).
fn extent_y(outline: &[[f64; 2]], deg: f64) -> f64 {
    let (s, c) = deg.to_radians().sin_cos();
    let (lo, hi) = outline
        .iter()
        .map(|&[x, y]| s * x + c * y)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    hi - lo
}

/// The piece's smallest extent across the sheet over the allowed angles.
fn narrowest(piece: &Piece, params: &NestParams) -> f64 {
    candidate_angles(params)
        .into_iter()
        .map(|a| extent_y(&piece.outline, a))
        .fold(f64::INFINITY, f64::min)
}

/// The signed area (shoelace): positive counter-clockwise.
pub fn polygon_area(pts: &[[f64; 2]]) -> f64 {
    let n = pts.len();
    0.5 * (0..n)
        .map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
}

/// `[min x, min y, max x, max y]` of points.
pub(crate) fn bounds(pts: &[[f64; 2]]) -> [f64; 4] {
    pts.iter().fold(
        [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ],
        |b, p| {
            [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ]
        },
    )
}
