//! The search, on jagua-rs's collision detection engine (the engine sparrow
//! is built on; sparrow itself is not on crates.io).
//!
//! Shapes: each piece is grown by half the spacing and simplified here
//! ([`super::simplify`]), so it keeps the full spacing from the others and
//! from the sheet's edges, which jagua-rs deflates by the same half; both
//! steps only ever make a piece bigger, never smaller. The spacing is
//! taken a little larger than asked ([`margin`]) to cover jagua-rs's f32
//! arithmetic, so the f64 check of the pieces' own outlines holds.
//!
//! Search: pieces are inserted largest first, each at the best of many
//! random placements (left first, then low) improved by a descent that
//! slides it left and down until it touches; then, until the time limit,
//! the strip is shortened and the pieces, pushed inside, are separated by
//! a guided local search in overlap space ([`super::separate`]). That
//! search runs once per core (up to [`MAX_STARTS`]), side by side from
//! different seeds on the same prepared shapes, and the shortest layout is
//! kept: the search is random and one seed's layout varies by a few points
//! of utilisation, so on a 2-core machine a second start is worth more
//! than the same start run alone (issue 16's five jobs at 500 ms, six
//! seed pairs: 64.4 % with one start, 65.4 % with two; three or four
//! starts on two cores, each with less time, 65.6 % and 64.8 % on one
//! pair).
//!
//! Time: everything here runs against the deadline, the shapes'
//! preparation included, and gives up ([`Fallback::TimeLimit`]) where no
//! complete layout is made by then. What can run past it is one step
//! already begun: one piece's preparation per thread (bounded: at most
//! [`MAX_VERTICES`] vertices go to jagua-rs) or one placement's collision
//! query.
use std::sync::Arc;
use std::time::{Duration, Instant};

use jagua_rs::collision_detection::CDEConfig;
use jagua_rs::collision_detection::hazards::filter::NoFilter;
use jagua_rs::entities::Item;
use jagua_rs::geometry::DTransformation;
use jagua_rs::geometry::fail_fast::SPSurrogateConfig;
use jagua_rs::geometry::geo_traits::{Transformable, TransformableFrom};
use jagua_rs::geometry::primitives::{Point, SPolygon};
use jagua_rs::geometry::shape_modification::ShapeModifyConfig;
use jagua_rs::io::export::int_to_ext_transformation;
use jagua_rs::io::ext_repr::{ExtItem, ExtOrientation, ExtRotation, ExtSPolygon, ExtShape};
use jagua_rs::io::import::Importer;
use jagua_rs::probs::spp::entities::{SPInstance, SPPlacement, SPProblem, Strip};

use super::separate::Separator;
use super::simplify;
use super::state::{Orientation, Rng, Search};
use super::{Fallback, NestParams, Piece, Placement, SearchStage, Stop, bounds, narrowest};

/// The share of `time_limit_ms` the search itself may take.
const SEARCH_SHARE: f64 = 0.95;

/// Fail-fast poles of each shape: a placement that covers one is
/// rejected before any edge is tested. Only the pole of inaccessibility,
/// which jagua-rs finds for every polygon anyway: each further pole is
/// another search of a quadtree over the shape (about 1 ms per 10
/// vertices, and slow on a nearly round shape's thin crescents: sparrow's
/// 64/16/8 took 73 ms for one 64-gon, 260 ms for a 100-vertex star), and
/// only the first layout's insertions test them; the separation measures
/// overlap by its own circles ([`super::poles`]). Against the earlier
/// 4/2/1 poles, on issue 16's five jobs the preparation took 26 ms
/// instead of 40 (mean), the same nests came out of the same 60,000
/// evaluations in 0.96 of the time, and the mean utilisation at 500 ms
/// was 62.75 → 63.23 % (16 seeds; 66.50 → 66.63 % at 2 s, 4 seeds).
const SURROGATE: SPSurrogateConfig = SPSurrogateConfig {
    n_pole_limits: [(1, 0.0), (1, 0.8), (1, 0.9)],
    ff_pole_area_ratio: 0.1,
};
/// The most vertices a shape handed to jagua-rs may have: its fail-fast
/// poles and its check of a new polygon for crossings grow with them, and
/// one piece's preparation is what may run past the deadline (measured up
/// to 31 ms for spiky pieces at 100: `tests/it/nest.rs`,
/// `a_short_limit_falls_back_to_the_shelves`). Fewer vertices mean a
/// coarser, grown shape: issue 16's five jobs at 500 ms, mean utilisation
/// over 8 seeds, 50: 56.1 %, 100: 59.3 %, 200: 60.0 % (and 60.4 % against
/// 59.4 % at 100 on 8 other seeds), 300: 59.4 % (the preparation took up
/// to 144 ms of the 475).
const MAX_VERTICES: usize = 200;
/// Random placements sampled per insertion: until [`ENOUGH`] fit, at most
/// [`SAMPLES`] (a tight strip has few places left).
const SAMPLES: usize = 800;
const ENOUGH: usize = 16;
/// Placements improved by the descent, best first.
const DESCENTS: usize = 2;
/// Searches run side by side from different seeds, the shortest layout
/// kept: one per core, at most this many.
const MAX_STARTS: usize = 2;
/// The first start's seed.
const SEED: u64 = 0x5EED;
/// The descent's smallest step, mm.
const MIN_STEP: f32 = 0.05;
/// Placements a descent may evaluate.
const DESCENT_EVALS: usize = 400;
/// Weight of the height (y) against the length (x) in a placement's score.
const Y_WEIGHT: f32 = 0.1;
/// Angles (degrees) tried for freely rotating pieces, besides each
/// piece's narrowest angle and its quarter turns.
const FREE_STEP_DEG: f64 = 15.0;
/// The extra spacing handed to jagua-rs: f32 rounding of coordinates and
/// angles (about 1e-7 of the size) and its removal of edges shorter than
/// 1e-5 of a piece's diameter, with room to spare.
fn margin(pieces: &[Piece]) -> f64 {
    0.02 + 4e-5 * largest(pieces)
}

/// The diagonal of the largest piece's box, mm.
fn largest(pieces: &[Piece]) -> f64 {
    pieces
        .iter()
        .map(|p| {
            let b = bounds(&p.outline);
            (b[2] - b[0]).hypot(b[3] - b[1])
        })
        .fold(0.0, f64::max)
}

/// The simplification tolerance (mm) of the shapes handed to jagua-rs:
/// 1/1000 of the largest piece's size, at least 0.05 mm (a piece grows by
/// twice the tolerance of its shape, [`simplify::grown_outlines`]).
fn simplify_tolerance(pieces: &[Piece]) -> f64 {
    (1e-3 * largest(pieces)).max(0.05)
}

/// The shape the search nests for a piece, from `shift`, in f32: the
/// first of [`simplify::grown_outlines`] that is a simple polygon of at
/// most [`MAX_VERTICES`] vertices in f32, else the polygon enclosing its
/// grown convex `hull` ([`simplify::enclosing`]). Either contains every
/// point within `grow` of the piece, and has at least 3 points.
fn shape_of(
    piece: &Piece,
    hull: &[[f64; 2]],
    shift: [f64; 2],
    grow: f64,
    tol: f64,
) -> Vec<(f32, f32)> {
    let f32s = |pts: &[[f64; 2]]| -> Vec<Point> {
        pts.iter()
            .map(|q| Point((q[0] - shift[0]) as f32, (q[1] - shift[1]) as f32))
            .collect()
    };
    // SPolygon::new drops vertices closer than 1e-5 of the diameter (the
    // margin covers that): its vertices are handed on, so jagua-rs's
    // import finds none to drop (and to log)
    let points = simplify::grown_outlines(&piece.outline, grow, tol, MAX_VERTICES)
        .find_map(|s| SPolygon::new(f32s(&s)).ok())
        .map_or_else(
            || f32s(&simplify::enclosing(hull, grow, tol)),
            |p| p.vertices().to_vec(),
        );
    points.into_iter().map(|Point(x, y)| (x, y)).collect()
}

/// The error of a failed jagua-rs call.
fn engine(e: anyhow::Error) -> Fallback {
    Fallback::Engine {
        message: format!("{e:#}"),
    }
}

/// Runs the search on the pieces and their convex hulls, knowing no layout
/// is shorter than `bound` (mm, as the nest measures it): the shortest
/// layout of the starts, its placements in the order of `pieces` and why
/// its search stopped, or why there are none by 95 % of the time limit
/// (the first start's reason).
pub(super) fn run(
    pieces: &[Piece],
    hulls: &[Vec<[f64; 2]>],
    params: &NestParams,
    bound: f64,
    start: Instant,
) -> Result<(Vec<Placement>, Stop), Fallback> {
    // The search ends at 95 % of the limit: restoring the best layout and
    // measuring it (or the shelves) take the rest (the daemon bench, two
    // jobs at once on a loaded 2-core machine, saw up to 23 ms past a
    // deadline at 100 %).
    let deadline = start + Duration::from_millis(params.time_limit_ms).mul_f64(SEARCH_SHARE);
    let tol = simplify_tolerance(pieces);
    // each piece grows by half the spacing (and margin), the sheet shrinks
    // by as much
    let grow = 0.5 * (params.spacing_mm + margin(pieces));
    // each outline from its own box's corner, so f32 keeps its precision
    let shifts: Vec<[f64; 2]> = hulls
        .iter()
        .map(|h| {
            let b = bounds(h);
            [b[0], b[1]]
        })
        .collect();
    // the shapes come grown and simplified: jagua-rs only takes them in
    let importer = Importer::new(
        CDEConfig {
            item_surrogate_config: SURROGATE,
        },
        None,
        None,
    );
    let rotation = match params.rotations.angles() {
        None => ExtRotation::Continuous {},
        Some(a) => ExtRotation::Discrete {
            angles: a.iter().map(|&d| d as f32).collect(),
        },
    };
    let starts = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, MAX_STARTS);
    // each piece prepared only while there is time, a share of them per
    // worker ([`side_by_side`])
    let prepare = |k: usize| -> anyhow::Result<Option<Arc<Item>>> {
        if Instant::now() >= deadline {
            return Ok(None);
        }
        let item = ExtItem {
            id: k as u64,
            orientation: ExtOrientation {
                rotation: rotation.clone(),
                reflection_axes: if params.mirror { vec![0.0] } else { vec![] },
            },
            shape: ExtShape::SimplePolygon(ExtSPolygon(shape_of(
                &pieces[k], &hulls[k], shifts[k], grow, tol,
            ))),
            min_quality: None,
        };
        importer.import_item(&item, k).map(Some)
    };
    let mut shares: Vec<Option<anyhow::Result<Option<Arc<Item>>>>> =
        (0..pieces.len()).map(|_| None).collect();
    for share in side_by_side(starts, |w| {
        (w..pieces.len())
            .step_by(starts)
            .map(|k| (k, prepare(k)))
            .collect::<Vec<_>>()
    }) {
        for (k, r) in share {
            shares[k] = Some(r);
        }
    }
    // (a worker the system gave no thread: its share here)
    let prepared: Vec<Option<Arc<Item>>> = shares
        .into_iter()
        .enumerate()
        .map(|(k, r)| r.unwrap_or_else(|| prepare(k)))
        .collect::<anyhow::Result<_>>()
        .map_err(engine)?;
    let done = prepared.iter().flatten().count();
    if done < pieces.len() {
        return Err(Fallback::TimeLimit {
            stage: SearchStage::Prepare,
            done,
            pieces: pieces.len(),
        });
    }
    let items: Vec<Arc<Item>> = prepared.into_iter().flatten().collect();
    let orientations = items
        .iter()
        .zip(hulls)
        .map(|(item, hull)| orientations_of(item, hull, params))
        .collect();
    // long enough for every piece in a row
    let room: f32 = items
        .iter()
        .map(|i| i.shape_cd().diameter() + grow as f32)
        .sum::<f32>()
        + 2.0 * grow as f32;
    // the sheet, deflated by `grow` as the items are inflated by it
    let strip = Strip::new(
        params.sheet_width_mm as f32,
        importer.cde_config,
        ShapeModifyConfig {
            offset: Some(grow as f32),
            simplify_tolerance: None,
            narrow_concavity_cutoff: None,
        },
        room,
    )
    .map_err(engine)?;
    let instance = SPInstance::new(items.iter().map(|i| (i.clone(), 1)).collect(), strip);
    let orientations: Arc<Vec<Vec<Orientation>>> = Arc::new(orientations);
    let search = |k: usize| -> Result<(Search, Stop), Fallback> {
        let mut search = Search {
            problem: SPProblem::new(instance.clone()).map_err(engine)?,
            scratch: items
                .iter()
                .map(|i| i.shape_cd().as_ref().clone())
                .collect(),
            items: items.clone(),
            orientations: Arc::clone(&orientations),
            width: params.sheet_width_mm as f32,
            half_gap: grow as f32,
            free: params.rotations.angles().is_none(),
            rng: Rng::new(SEED + k as u64),
            bound: (bound + margin(pieces)) as f32,
            deadline,
        };
        search.construct(room, pieces)?;
        let stop = Separator::new(&mut search).explore().map_err(engine)?;
        Ok((search, stop))
    };
    let searched: Vec<Result<(Search, Stop), Fallback>> = side_by_side(starts, search);
    // the shortest layout; else the first start's reason for none
    let mut best: Option<(Search, Stop)> = None;
    let mut first_error = None;
    for r in searched {
        match r {
            Ok((s, stop)) => {
                if best
                    .as_ref()
                    .is_none_or(|(b, _)| s.used_length() < b.used_length())
                {
                    best = Some((s, stop));
                }
            }
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    match best {
        Some((search, stop)) => Ok((search.placements(pieces, &shifts, params), stop)),
        None => Err(first_error.expect("at least one start")),
    }
}

/// `f(w)` for each worker `w` below `workers`: the first on this thread,
/// the others on threads of their own. Not on rayon's pool: where another
/// job's flattening holds its threads, work queued there begins (and the
/// nest returns) only once they are free, past the deadline (the suite's
/// `every_nest_checks_in_each_rotation_mode` took 21 s against a 3 s
/// limit with the shapes prepared on the pool). A worker whose thread the
/// system refuses, or that panics, is left out.
fn side_by_side<R: Send>(workers: usize, f: impl Fn(usize) -> R + Sync) -> Vec<R> {
    std::thread::scope(|scope| {
        let f = &f;
        let others: Vec<_> = (1..workers)
            .filter_map(|w| {
                std::thread::Builder::new()
                    .name("nest".into())
                    .spawn_scoped(scope, move || f(w))
                    .ok()
            })
            .collect();
        let mut all = vec![f(0)];
        all.extend(others.into_iter().filter_map(|h| h.join().ok()));
        all
    })
}

/// The orientations sampled for `item`: the allowed angles (for free
/// rotation every [`FREE_STEP_DEG`] and the narrowest angle of the piece's
/// `hull` with its quarter turns), each also mirrored when mirroring is
/// allowed.
fn orientations_of(item: &Item, hull: &[[f64; 2]], params: &NestParams) -> Vec<Orientation> {
    let degrees: Vec<f64> = match params.rotations.angles() {
        Some(a) => a.to_vec(),
        None => {
            let narrowest = narrowest(hull, params.rotations).0;
            let steps = (360.0 / FREE_STEP_DEG) as usize;
            (0..steps)
                .map(|k| k as f64 * FREE_STEP_DEG)
                .chain((0..4).map(|k| narrowest + 90.0 * k as f64))
                .collect()
        }
    };
    let mirrors: &[bool] = if params.mirror {
        &[false, true]
    } else {
        &[false]
    };
    mirrors
        .iter()
        .flat_map(|&reflected| {
            degrees.iter().map(move |&d| {
                let rotation = d.to_radians() as f32;
                let t = DTransformation::new(rotation, (0.0, 0.0)).with_reflection(reflected);
                let bbox = item.shape_cd().transform_clone(&t.compose()).bbox();
                Orientation {
                    rotation,
                    reflected,
                    bbox,
                }
            })
        })
        .collect()
}

impl Search {
    /// The score of placing item `idx` by `dt`, `None` where it collides:
    /// its far end along the sheet, then (weighted less) its low side.
    fn eval(&mut self, idx: usize, dt: &DTransformation) -> Option<f32> {
        let t = dt.compose();
        let cde = self.problem.layout().cde();
        let item = &self.items[idx];
        if cde.detect_surrogate_collision(item.shape_cd().surrogate(), &t, &NoFilter) {
            return None;
        }
        let shape = &mut self.scratch[idx];
        shape.transform_from(item.shape_cd(), &t);
        if cde.detect_poly_collision(shape, &NoFilter) {
            return None;
        }
        let b = shape.bbox();
        Some(b.x_max + Y_WEIGHT * b.y_min)
    }

    /// Inserts item `idx` within the first `length` of the strip (bounded
    /// by the strip itself); false when no sampled placement fits.
    fn insert(&mut self, idx: usize, length: f32) -> bool {
        let mut found: Vec<(f32, DTransformation)> = Vec::with_capacity(ENOUGH);
        for _ in 0..SAMPLES {
            if found.len() >= ENOUGH || self.late() {
                break;
            }
            let o = &self.orientations[idx][self.rng.below(self.orientations[idx].len())];
            let (x0, x1) = (-o.bbox.x_min, length - o.bbox.x_max);
            let (y0, y1) = (-o.bbox.y_min, self.width - o.bbox.y_max);
            if x1 < x0 || y1 < y0 {
                continue;
            }
            // biased towards the sheet's start
            let u = self.rng.unit();
            let x = x0 + (x1 - x0) * u * u;
            let y = y0 + (y1 - y0) * self.rng.unit();
            let dt = DTransformation::new(o.rotation, (x, y)).with_reflection(o.reflected);
            if let Some(s) = self.eval(idx, &dt) {
                found.push((s, dt));
            }
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        let Some((_, dt)) = found
            .into_iter()
            .take(DESCENTS)
            .map(|(s, dt)| self.descend(idx, s, dt))
            .min_by(|a, b| a.0.total_cmp(&b.0))
        else {
            return false;
        };
        self.problem.place_item(SPPlacement {
            item_idx: idx,
            d_transf: dt,
        });
        true
    }

    /// Slides a feasible placement left and down, halving the step when
    /// stuck, while the score falls.
    fn descend(
        &mut self,
        idx: usize,
        mut score: f32,
        mut dt: DTransformation,
    ) -> (f32, DTransformation) {
        let mut step = 0.25 * self.items[idx].shape_cd().diameter();
        let mut evals = 0;
        while step >= MIN_STEP && evals < DESCENT_EVALS && !self.late() {
            let (x, y) = dt.translation();
            let mut moved = false;
            for (dx, dy) in [(-1.0, 0.0), (0.0, -1.0), (-1.0, -1.0), (-1.0, 1.0)] {
                let cand = DTransformation::new(dt.rotation(), (x + dx * step, y + dy * step))
                    .with_reflection(dt.reflected);
                evals += 1;
                if let Some(s) = self.eval(idx, &cand)
                    && s < score
                {
                    (score, dt, moved) = (s, cand, true);
                    break;
                }
            }
            if !moved {
                step *= 0.5;
            }
        }
        (score, dt)
    }

    /// The first layout: largest pieces first, each within the used
    /// length plus its own diameter (always room: the strip fits every
    /// piece in a row), unless the deadline comes first.
    fn construct(&mut self, room: f32, pieces: &[Piece]) -> Result<(), Fallback> {
        let mut order: Vec<usize> = (0..self.items.len()).collect();
        order.sort_by(|&a, &b| self.items[b].area().total_cmp(&self.items[a].area()));
        for (placed, &idx) in order.iter().enumerate() {
            let mut reach = self.used_length() + self.items[idx].shape_cd().diameter();
            while !self.insert(idx, reach.min(room)) {
                if self.late() {
                    return Err(Fallback::TimeLimit {
                        stage: SearchStage::FirstLayout,
                        done: placed,
                        pieces: self.items.len(),
                    });
                }
                if reach >= room {
                    return Err(Fallback::Unplaced {
                        piece: pieces[idx].id,
                    });
                }
                reach *= 1.5;
            }
        }
        self.problem.fit_strip().map_err(engine)
    }

    /// The layout's placements of the pieces' own outlines, in f64, in the
    /// order of `pieces`; discrete angles snapped to the allowed ones
    /// (jagua-rs keeps them as f32 radians).
    fn placements(
        &self,
        pieces: &[Piece],
        shifts: &[[f64; 2]],
        params: &NestParams,
    ) -> Vec<Placement> {
        let mut out: Vec<Option<Placement>> = vec![None; pieces.len()];
        for pi in self.problem.layout().placed_items().values() {
            let idx = pi.item().idx();
            let ext =
                int_to_ext_transformation(&pi.d_transf(), &pi.item().shape_orig().pre_transform);
            let raw = f64::from(ext.rotation()).to_degrees().rem_euclid(360.0);
            let deg = params.rotations.angles().map_or(raw, |a| {
                let dist = |x: f64| {
                    let d = (raw - x).rem_euclid(360.0);
                    d.min(360.0 - d)
                };
                a.iter()
                    .copied()
                    .min_by(|&x, &y| dist(x).total_cmp(&dist(y)))
                    .unwrap_or(0.0)
            });
            let (tx, ty) = ext.translation();
            let mut pl = Placement {
                piece: pieces[idx].id,
                rotation_deg: deg,
                mirrored: ext.reflected,
                translation_mm: [0.0; 2],
            };
            // p ↦ R·M·(p − s) + t = R·M·p + (t − R·M·s)
            let rs = pl.map(shifts[idx]);
            pl.translation_mm = [f64::from(tx) - rs[0], f64::from(ty) - rs[1]];
            out[idx] = Some(pl);
        }
        out.into_iter().flatten().collect()
    }
}
