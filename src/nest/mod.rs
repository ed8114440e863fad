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
//! [`nest`] searches with jagua-rs's collision detection ([`search`]),
//! within the time limit whatever the pieces: where the search has no
//! complete layout by then (or jagua-rs refuses a shape), the nest is the
//! shelf baseline's and says why ([`Fallback`]). [`shelf`] is that
//! baseline of bounding boxes on shelves; [`check`] verifies any nest
//! independently of both, in f64.
pub mod check;
mod poles;
mod search;
mod separate;
pub mod shelf;
mod simplify;
mod state;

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
    /// Time the nest may take, preparing the shapes included: the search
    /// stops by 95 % of it, and where it has no complete layout by then,
    /// the shelf baseline's layout is taken ([`Fallback::TimeLimit`]).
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
    /// jagua-rs collision detection: bottom-left insertion, then the strip
    /// shrunk and the pieces separated by guided local search in overlap
    /// space until the time limit ([`search`], [`separate`]).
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
    /// No layout of these pieces on this sheet is shorter
    /// ([`length_bound`]): `length_mm` over it says how much is left to
    /// gain at most.
    pub length_bound_mm: f64,
    /// Why the search stopped where `method` is the search's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop: Option<Stop>,
    /// One per piece, in the order of the pieces given.
    pub placements: Vec<Placement>,
    /// Wall time of the nesting.
    pub ms: f64,
    /// Why `method` is the shelf baseline where the search was asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fallback: Option<Fallback>,
}

impl Nest {
    /// The nest of `placements` (one per piece, in order), measured.
    fn measure(
        method: Method,
        pieces: &[Piece],
        hulls: &[Vec<[f64; 2]>],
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
            length_bound_mm: length_bound(pieces, hulls, params),
            stop: None,
            placements,
            ms: start.elapsed().as_secs_f64() * 1e3,
            fallback: None,
        }
    }
}

/// Why the search stopped improving its layout (report.json `nest.stop`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// The time limit came first.
    TimeLimit,
    /// The layout is within 1 % of the length bound: there is no more
    /// than that to gain.
    NearBound,
    /// Shortening the strip by the smallest step failed several times in a
    /// row: the search sees nothing more to gain.
    Converged,
}

/// Why a nest is the shelf baseline's rather than the search's
/// (report.json `nest.fallback`, tagged by `kind`).
#[derive(Clone, Debug, PartialEq, Serialize, thiserror::Error)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Fallback {
    /// The time limit came before the search had a complete layout.
    #[error(
        "the search had no complete layout within the time limit ({stage}: {done} of {pieces} pieces)"
    )]
    TimeLimit {
        stage: SearchStage,
        /// Pieces prepared (`prepare`) or placed (`first_layout`) by then.
        done: usize,
        pieces: usize,
    },
    /// The search found no place for a piece on a strip long enough for
    /// every piece in a row (its random samples all collided).
    #[error("the search found no place for piece {piece}")]
    Unplaced { piece: usize },
    /// jagua-rs refused a shape or a layout (its message).
    #[error("the collision detection refused the pieces: {message}")]
    Engine { message: String },
}

/// Where the search was when its time ran out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SearchStage {
    /// Turning the outlines into jagua-rs's items (offset, simplified).
    Prepare,
    /// Inserting the pieces one by one into the first layout.
    FirstLayout,
}

impl std::fmt::Display for SearchStage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SearchStage::Prepare => "preparing the shapes",
            SearchStage::FirstLayout => "the first layout",
        })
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
    #[error(
        "piece {piece} is {length_mm:.3e} mm long, beyond the {max_mm} mm the nest works to (in f32, as jagua-rs does); a stray vertex of the scan, or the wrong [mesh] units?"
    )]
    TooLong {
        piece: usize,
        length_mm: f64,
        max_mm: f64,
    },
    #[error(
        "piece {piece} is {length_mm:.1} mm long and {width_mm:.3e} mm wide, its spacing included: more than {max_aspect} times longer than wide, beyond the nest's precision (f32)"
    )]
    TooThin {
        piece: usize,
        length_mm: f64,
        width_mm: f64,
        max_aspect: f64,
    },
    #[error("piece {piece}: its outline has no points")]
    Empty { piece: usize },
    #[error("piece {piece}: its outline has a coordinate that is not a finite number")]
    NotFinite { piece: usize },
}

/// Nests `pieces` on the sheet of `params` (which must be enabled), by the
/// search within `params.time_limit_ms`, else by shelves ([`Fallback`]).
pub fn nest(pieces: &[Piece], params: &NestParams) -> Result<Nest, NestError> {
    let start = Instant::now();
    let hulls = validate(pieces, params)?;
    let bound = length_bound(pieces, &hulls, params);
    Ok(match search::run(pieces, &hulls, params, bound, start) {
        Ok((placements, stop)) => Nest {
            stop: Some(stop),
            ..Nest::measure(Method::Search, pieces, &hulls, params, placements, start)
        },
        Err(why) => Nest {
            fallback: Some(why),
            ..Nest::measure(
                Method::Shelf,
                pieces,
                &hulls,
                params,
                shelf::place(pieces, &hulls, params),
                start,
            )
        },
    })
}

/// The longest piece (its box's diagonal and the spacing, mm) the nest
/// takes: jagua-rs works in f32, about 7 digits, and the check holds the
/// spacing to 0.01 mm; past a kilometre its pole search did not return
/// (a pattern 1e30 mm long, from a scan's stray vertex, took 6 GB) or
/// panicked on a coordinate beyond f32 (1e39). A roll of material is at
/// most a few tens of metres.
pub const MAX_LENGTH_MM: f64 = 1e5;

/// The most a piece may be longer than wide, both with the spacing
/// (which the search's shape is grown by): jagua-rs's pole search splits
/// its tree in f32 towards the width of the shape, and on a 1 m sliver a
/// nanometre wide, laid with no spacing, it did not return. A pattern of
/// a few metres by a millimetre is within it by far.
const MAX_ASPECT: f64 = 1e5;

/// Refuses what no nest can place: no pieces, an id twice, an outline
/// without points or with a coordinate not finite, a piece too long or
/// too thin for the engine's precision ([`MAX_LENGTH_MM`],
/// [`MAX_ASPECT`]), a piece wider than the sheet in every allowed
/// rotation. Returns each piece's convex hull:
/// widths and boxes in any rotation are the hull's, measured in time
/// linear in its vertices, not the outline's.
fn validate(pieces: &[Piece], params: &NestParams) -> Result<Vec<Vec<[f64; 2]>>, NestError> {
    if pieces.is_empty() {
        return Err(NestError::NoPieces);
    }
    let mut ids: Vec<usize> = pieces.iter().map(|p| p.id).collect();
    ids.sort_unstable();
    if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
        return Err(NestError::DuplicateId { id: w[0] });
    }
    pieces
        .iter()
        .map(|p| {
            if p.outline.is_empty() {
                return Err(NestError::Empty { piece: p.id });
            }
            if p.outline.iter().flatten().any(|c| !c.is_finite()) {
                return Err(NestError::NotFinite { piece: p.id });
            }
            let hull = simplify::convex_hull(&p.outline);
            let b = bounds(&hull);
            let length = (b[2] - b[0]).hypot(b[3] - b[1]) + params.spacing_mm;
            if length > MAX_LENGTH_MM {
                return Err(NestError::TooLong {
                    piece: p.id,
                    length_mm: length,
                    max_mm: MAX_LENGTH_MM,
                });
            }
            let free = narrowest(&hull, Rotations::Free).1;
            let width = free + params.spacing_mm;
            if length > MAX_ASPECT * width {
                return Err(NestError::TooThin {
                    piece: p.id,
                    length_mm: length,
                    width_mm: width,
                    max_aspect: MAX_ASPECT,
                });
            }
            let allowed = match params.rotations {
                Rotations::Free => free,
                fixed => narrowest(&hull, fixed).1,
            };
            let needs = allowed + 2.0 * params.spacing_mm;
            if needs > params.sheet_width_mm {
                return Err(NestError::TooWide {
                    piece: p.id,
                    needs_mm: needs,
                    sheet_width_mm: params.sheet_width_mm,
                    spacing_mm: params.spacing_mm,
                });
            }
            Ok(hull)
        })
        .collect()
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

/// The allowed angle (degrees) at which the piece of convex hull `hull`
/// is narrowest across the sheet, and that extent. For free rotation it is
/// exact: a convex polygon is narrowest with one of its edges along the
/// sheet (rotating calipers, linear in the hull's vertices).
fn narrowest(hull: &[[f64; 2]], rotations: Rotations) -> (f64, f64) {
    let at = |deg: f64| (deg, extent_y(hull, deg));
    let by_width = |a: &(f64, f64), b: &(f64, f64)| a.1.total_cmp(&b.1);
    if let Some(angles) = rotations.angles() {
        return angles
            .iter()
            .map(|&a| at(a))
            .min_by(by_width)
            .unwrap_or((0.0, 0.0));
    }
    let n = hull.len();
    // the angle that turns the edge i → i+1 along x
    let along = |i: usize| {
        let (p, q) = (hull[i], hull[(i + 1) % n]);
        (-(q[1] - p[1]).atan2(q[0] - p[0]).to_degrees()).rem_euclid(360.0)
    };
    if n < 3 {
        return at(if n == 2 { along(0) } else { 0.0 });
    }
    // the edge's distance to its farthest vertex, which moves forward
    // with the edge on a convex polygon
    let height = |i: usize, k: usize| {
        let (p, q, r) = (hull[i], hull[(i + 1) % n], hull[k % n]);
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        ((r[0] - p[0]) * dy - (r[1] - p[1]) * dx).abs() / dx.hypot(dy)
    };
    let mut k = 1;
    (0..n)
        .map(|i| {
            while height(i, k + 1) >= height(i, k) && k < i + n {
                k += 1;
            }
            (along(i), height(i, k))
        })
        .min_by(by_width)
        .unwrap_or((0.0, 0.0))
}

/// A length (as [`Nest::length_mm`] measures it) no layout of `pieces` on
/// the sheet of `params` can go below: every piece lies in
/// `[s, length − s]` along and `[s, W − s]` across (s the spacing), so
/// length ≥ the longest piece's least extent along ([`shortest`]) + 2 s,
/// and length ≥ Σ area / (W − 2 s) + 2 s. `hulls` are the pieces'
/// convex hulls.
fn length_bound(pieces: &[Piece], hulls: &[Vec<[f64; 2]>], params: &NestParams) -> f64 {
    let s = params.spacing_mm;
    let longest = hulls
        .iter()
        .map(|h| shortest(h, params.rotations))
        .fold(0.0, f64::max);
    let area: f64 = pieces.iter().map(Piece::area).sum();
    let across = params.sheet_width_mm - 2.0 * s;
    let by_area = if across > 0.0 { area / across } else { 0.0 };
    longest.max(by_area) + 2.0 * s
}

/// The least extent along the sheet (x) of the piece of convex hull
/// `hull` over the allowed rotations: its x-extent at angle `a` is its
/// extent across at `a` + 90°, so for free rotation it is the narrowest
/// width.
fn shortest(hull: &[[f64; 2]], rotations: Rotations) -> f64 {
    match rotations.angles() {
        None => narrowest(hull, rotations).1,
        Some(angles) => angles
            .iter()
            .map(|&a| extent_y(hull, a + 90.0))
            .fold(f64::INFINITY, f64::min),
    }
}

/// The signed area (shoelace): positive counter-clockwise.
pub fn polygon_area(pts: &[[f64; 2]]) -> f64 {
    let n = pts.len();
    let Some(&o) = pts.first() else {
        return 0.0;
    };
    // about the first point: far from the origin the products of
    // coordinates cancel, and their rounding was the area (a segment at
    // x = 1e30 came out at 5e11 times the sheet it lay on)
    0.5 * (0..n)
        .map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            (a[0] - o[0]) * (b[1] - o[1]) - (b[0] - o[0]) * (a[1] - o[1])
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_polygons_area_far_from_the_origin() {
        let square = |o: f64| vec![[o, o], [o + 1.0, o], [o + 1.0, o + 1.0], [o, o + 1.0]];
        assert_eq!(polygon_area(&square(0.0)), 1.0);
        // products of coordinates near 1e12 round by 1e8: taken about the
        // first point, the area is exact
        assert_eq!(polygon_area(&square(1e12)), 1.0);
        assert_eq!(
            polygon_area(&square(1e12).into_iter().rev().collect::<Vec<_>>()),
            -1.0
        );
        assert_eq!(polygon_area(&[]), 0.0);
    }

    #[test]
    fn free_rotation_finds_the_exact_narrowest_angle() {
        let (s, c) = 33f64.to_radians().sin_cos();
        let rotated: Vec<[f64; 2]> = [[0.0, 0.0], [40.0, 0.0], [40.0, 7.0], [0.0, 7.0]]
            .iter()
            .map(|&[x, y]| [c * x - s * y + 5.0, s * x + c * y - 2.0])
            .collect();
        let ell = vec![
            [0.0, 0.0],
            [0.0, 90.0],
            [25.0, 90.0],
            [25.0, 25.0],
            [160.0, 25.0],
            [160.0, 0.0],
        ];
        for (outline, width) in [
            (rotated, Some(7.0)),
            (ell, None),
            (vec![[1.0, 1.0], [4.0, 5.0]], Some(0.0)),
            (vec![[1.0, 1.0]], Some(0.0)),
        ] {
            let hull = simplify::convex_hull(&outline);
            let (deg, w) = narrowest(&hull, Rotations::Free);
            assert!((extent_y(&hull, deg) - w).abs() < 1e-9, "{deg} {w}");
            let sampled = (0..3600)
                .map(|k| extent_y(&hull, k as f64 * 0.1))
                .fold(f64::INFINITY, f64::min);
            assert!(w <= sampled + 1e-9 && w > sampled - 0.1, "{w} vs {sampled}");
            if let Some(exact) = width {
                assert!((w - exact).abs() < 1e-9, "{w} vs {exact}");
            }
        }
        // discrete rotations: the best allowed angle
        let hull = simplify::convex_hull(&[[0.0, 0.0], [50.0, 0.0], [50.0, 120.0], [0.0, 120.0]]);
        assert_eq!(narrowest(&hull, Rotations::Fixed), (0.0, 120.0));
        let (deg, w) = narrowest(&hull, Rotations::Quarter);
        assert!((deg - 90.0).abs() < 1e-12 && (w - 50.0).abs() < 1e-9);
    }

    fn rect(id: usize, w: f64, h: f64) -> Piece {
        Piece {
            id,
            label: format!("{id}"),
            outline: vec![[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]],
        }
    }

    #[test]
    fn the_length_bound_is_the_longest_piece_or_the_area_by_hand() {
        let params = |rotations, width| NestParams {
            sheet_width_mm: width,
            spacing_mm: 3.0,
            rotations,
            time_limit_ms: 100,
            mirror: false,
        };
        let hulls = |ps: &[Piece]| -> Vec<_> {
            ps.iter()
                .map(|p| simplify::convex_hull(&p.outline))
                .collect()
        };
        // one rectangle 120 along x, 50 across: 120 long as drawn, 50
        // when it may turn (a quarter or freely); plus the spacing twice
        let one = [rect(0, 120.0, 50.0)];
        let b = length_bound(&one, &hulls(&one), &params(Rotations::Free, 1000.0));
        assert!((b - 56.0).abs() < 1e-9, "{b}");
        let b = length_bound(&one, &hulls(&one), &params(Rotations::Fixed, 1000.0));
        assert!((b - 126.0).abs() < 1e-9, "{b}");
        let b = length_bound(&one, &hulls(&one), &params(Rotations::Quarter, 1000.0));
        assert!((b - 56.0).abs() < 1e-9, "{b}");
        // ten 10 × 10 squares across 36 mm (30 inside the spacing): the
        // area, 1000 / 30, decides
        let ten: Vec<Piece> = (0..10).map(|k| rect(k, 10.0, 10.0)).collect();
        let b = length_bound(&ten, &hulls(&ten), &params(Rotations::Free, 36.0));
        assert!((b - (1000.0 / 30.0 + 6.0)).abs() < 1e-9, "{b}");
    }
}
