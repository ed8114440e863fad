//! The improvement of a first layout: shrink the strip, let pieces
//! overlap, and separate them again, after Gardeyn & Wauters' sparrow ("An
//! effective approach to nesting irregular pieces on a strip: guided local
//! search in overlap space", 2024/25, and "An open-source heuristic to
//! reboot 2D nesting research", 2025). Written here on jagua-rs's public
//! collision queries; the placement search and its settings follow
//! sparrow's published ones (its paper's Algorithm 6, the defaults of its
//! repository), the code is not sparrow's.
//!
//! - Explore: from the best feasible layout, the strip is shortened by a
//!   share (halved after each failure, down to [`MIN_SHRINK`]; doubled
//!   after one that left no piece overlapping, up to [`MAX_SHRINK`]);
//!   pieces beyond the new end are pushed inside, overlapping others.
//! - Separate: while pieces overlap, each overlapping piece moves to the
//!   placement of least *weighted* overlap with the others among random
//!   samples within its own box and over the strip, the best few of them
//!   refined by a coordinate descent ([`Separator::move_item`]);
//!   after each sweep the weight of every pair still overlapping grows
//!   (more the deeper it is) and the others' decay (guided local search),
//!   so a pair that keeps overlapping is pushed apart at the expense of
//!   ones that do not. A sweep without progress counts against the
//!   attempt; after [`STRIKES`] × [`PATIENCE`] of them it is given up.
//!
//! Overlap is measured by circles inside each shape ([`super::poles`]),
//! with a floor per colliding pair so that any collision jagua-rs reports
//! costs something. Every claim of feasibility is jagua-rs's: a layout is
//! kept only where its collision queries report no pair.
use jagua_rs::collision_detection::hazards::BasicHazardEntity;
use jagua_rs::collision_detection::hazards::HazKey;
use jagua_rs::collision_detection::hazards::collector::BasicHazardCollector;
use jagua_rs::collision_detection::hazards::filter::HazardFilter;
use jagua_rs::entities::PItemKey;
use jagua_rs::geometry::DTransformation;
use jagua_rs::geometry::Transformation;
use jagua_rs::geometry::geo_traits::{CollidesWith, Transformable, TransformableFrom};
use jagua_rs::geometry::primitives::{Circle, Point, Rect};
use jagua_rs::probs::spp::entities::{SPPlacement, SPSolution};

use super::Stop;
use super::poles::{overlap, overlap_within, poles};
use super::simplify::convex_hull;
use super::state::Search;

/// The first shrink of the strip, as a share of its length. Small: a
/// small shrink separates in a few milliseconds, a failed attempt costs
/// far more. This shrink, the smallest, [`GIVE_UP`], [`PATIENCE`] and
/// the placement search of [`Separator::move_item`] together, on issue
/// 16's five jobs (mean utilisation; the earlier 0.04, 0.002, 4, 12 and
/// 40 + 30 samples with one short descent): 62.2 → 62.8 % at 500 ms (16
/// seeds), 62.9 → 65.5 % at 2 s (12 seeds; the earlier search stopped by
/// itself by 1.4 s), 62.9 → 66.5 % at 5 s (2 seeds; sparrow 68.3 %).
const START_SHRINK: f32 = 0.01;
/// The smallest shrink.
const MIN_SHRINK: f32 = 0.001;
/// The largest: a shrink that leaves no piece overlapping was too timid
/// and doubles, up to this. On a sheet far wider than its pieces
/// (patch-01's four on 1500 mm) steps of 1 % took the whole 500 ms and
/// ended at 22.3 % utilisation; doubling, 172–185 ms to come within
/// [`CLOSE`] of the length bound, at 27.8 % (issue 16's five jobs the
/// same within their noise: 62.9 against 62.7 % at 500 ms, 8 seeds).
const MAX_SHRINK: f32 = 0.08;
/// A layout this close to the length bound (as a share of it) is taken
/// as done: no layout is shorter than the bound, so at most this share of
/// the material is left to gain.
const CLOSE: f32 = 0.01;
/// Failed attempts at the smallest shrink, in a row, after which the
/// layout is taken as converged and the search stops before its deadline:
/// the time limit is a cap, not a cost every job pays (a 4-piece job spent
/// all of its 500 ms failing at 0.2 %).
const GIVE_UP: usize = 10;
/// Sweeps without progress before a strike; strikes before giving up.
const PATIENCE: usize = 25;
const STRIKES: usize = 3;
/// Samples per move: within the piece's own box, and over the strip.
const FOCUSED_SAMPLES: usize = 25;
const STRIP_SAMPLES: usize = 50;
/// The best samples, apart by at least [`APART`] of the piece's smaller
/// side, each refined by a [`COARSE`] descent; the best then by a
/// [`FINE`] one.
const STARTS: usize = 3;
const APART: f32 = 0.05;
const COARSE: Descent = Descent {
    step: (0.25, 0.02),
    turn_deg: (5.0, 1.0),
};
const FINE: Descent = Descent {
    step: (0.01, 0.001),
    turn_deg: (0.5, 0.05),
};
/// Evaluations one descent may take, at most (it ends by its steps long
/// before: each failure halves one).
const DESCENT_EVALS: usize = 200;
/// Weight growth of an overlapping pair per sweep: from `LOW` (shallowest)
/// to `HIGH` (deepest of the sweep); decay of the others.
const WEIGHT_LOW: f32 = 1.2;
const WEIGHT_HIGH: f32 = 2.0;
const WEIGHT_DECAY: f32 = 0.95;

/// The overlap a colliding pair costs at least, per item: this share of
/// its largest circle's radius squared, more while their boxes overlap
/// ([`box_share`]), so that a collision the circles miss (thin parts)
/// still costs, and costs less as the pieces draw apart.
const FLOOR: f32 = 0.05;

/// The share of the smaller of two boxes that lies in both.
fn box_share(a: Rect, b: Rect) -> f32 {
    let w = (a.x_max.min(b.x_max) - a.x_min.max(b.x_min)).max(0.0);
    let h = (a.y_max.min(b.y_max) - a.y_min.max(b.y_min)).max(0.0);
    let small = a.area().min(b.area());
    if small > 0.0 {
        (w * h / small).min(1.0)
    } else {
        0.0
    }
}

/// The box of a shape placed by `t`, from its convex `hull`: the shape's
/// extreme points are the hull's, moved by the same arithmetic, so the box
/// is the one jagua-rs finds for the whole outline, at the cost of a few
/// points (on issue 16's five jobs, 19 hull points against 100 vertices
/// on average, 32 at most).
fn placed_box(hull: &[Point], t: &Transformation) -> Rect {
    let (mut lo, mut hi) = (Point(f32::MAX, f32::MAX), Point(f32::MIN, f32::MIN));
    for p in hull {
        let q = p.transform_clone(t);
        lo = Point(lo.0.min(q.0), lo.1.min(q.1));
        hi = Point(hi.0.max(q.0), hi.1.max(q.1));
    }
    Rect {
        x_min: lo.0,
        y_min: lo.1,
        x_max: hi.0,
        y_max: hi.1,
    }
}

/// A coordinate descent's steps: the translation's, as shares of the
/// piece's smaller side, and the turn's (free rotation only), each from
/// its first to its last (the descent ends when all are below their last).
struct Descent {
    step: (f32, f32),
    turn_deg: (f32, f32),
}

/// Ignores the hazard of one placed item (the one being moved).
struct NotItem(PItemKey);

impl HazardFilter<BasicHazardEntity> for NotItem {
    fn is_irrelevant(&self, _: HazKey, e: &BasicHazardEntity) -> bool {
        matches!(e, BasicHazardEntity::PlacedItem { pk, .. } if *pk == self.0)
    }
}

/// Only the placed items listed (by index, few, each with its circles'
/// overlap) are relevant.
struct Among<'a>(&'a [(usize, f32)]);

impl HazardFilter<BasicHazardEntity> for Among<'_> {
    fn is_irrelevant(&self, _: HazKey, e: &BasicHazardEntity) -> bool {
        !matches!(e, BasicHazardEntity::PlacedItem { id, .. } if self.0.iter().any(|u| u.0 == *id))
    }
}

/// How a separation ended.
enum Separation {
    /// No piece overlapped another to begin with.
    Free,
    /// The pieces overlapping at first were moved apart.
    Done,
    /// It gave up with pieces still overlapping.
    Failed,
}

/// A collision found: with another item, or with the strip's outside.
#[derive(Clone, Copy)]
enum Hit {
    Item(usize),
    Outside,
}

pub(super) struct Separator<'a> {
    s: &'a mut Search,
    /// Per item its circles in the shape's own frame, and where placed.
    poles: Vec<Vec<Circle>>,
    placed_poles: Vec<Vec<Circle>>,
    keys: Vec<PItemKey>,
    dts: Vec<DTransformation>,
    /// Pair weights, `n × n`, symmetric.
    weights: Vec<f32>,
    /// The overlap a colliding pair costs at least, per item (the smaller
    /// of the two counts).
    floor: Vec<f32>,
    scratch_poles: Vec<Circle>,
    /// Per item the convex hull of its shape: its box where placed, found
    /// without moving the whole outline ([`Separator::cost`]).
    hulls: Vec<Vec<Point>>,
    collector: BasicHazardCollector,
    /// The items [`Separator::cost`] leaves to jagua-rs, with their
    /// circles' overlap, whole (no deep pair stopped its count) (scratch).
    unsure: Vec<(usize, f32)>,
}

impl<'a> Separator<'a> {
    pub(super) fn new(s: &'a mut Search) -> Self {
        let n = s.items.len();
        let poles: Vec<Vec<Circle>> = s
            .items
            .iter()
            .map(|i| poles(i.shape_cd().vertices()))
            .collect();
        let floor = poles
            .iter()
            .map(|p| {
                let r = p[0].radius;
                FLOOR * r * r
            })
            .collect();
        let hulls = s
            .items
            .iter()
            .map(|i| {
                let pts: Vec<[f64; 2]> = i
                    .shape_cd()
                    .vertices()
                    .iter()
                    .map(|p| [f64::from(p.0), f64::from(p.1)])
                    .collect();
                // f32 -> f64 -> f32 is exact: the hull's points are the shape's
                convex_hull(&pts)
                    .iter()
                    .map(|q| Point(q[0] as f32, q[1] as f32))
                    .collect()
            })
            .collect();
        let mut sep = Self {
            hulls,
            s,
            placed_poles: poles.clone(),
            poles,
            keys: vec![PItemKey::default(); n],
            dts: vec![DTransformation::empty(); n],
            weights: vec![1.0; n * n],
            floor,
            scratch_poles: Vec::new(),
            collector: BasicHazardCollector::new(),
            unsure: Vec::new(),
        };
        sep.sync();
        sep
    }

    /// Reads the placements back from the layout (after a restore).
    fn sync(&mut self) {
        let placed: Vec<(PItemKey, usize, DTransformation)> = self
            .s
            .problem
            .layout()
            .placed_items()
            .iter()
            .map(|(k, pi)| (k, pi.item().idx(), pi.d_transf()))
            .collect();
        for (k, idx, dt) in placed {
            self.keys[idx] = k;
            self.set_placed(idx, dt);
        }
    }

    fn set_placed(&mut self, idx: usize, dt: DTransformation) {
        self.dts[idx] = dt;
        let t = dt.compose();
        let (base, out) = (&self.poles[idx], &mut self.placed_poles[idx]);
        for (o, b) in out.iter_mut().zip(base) {
            o.transform_from(b, &t);
        }
    }

    /// Shrinks the strip and separates until the deadline, until the best
    /// is within [`CLOSE`] of the length bound, or until
    /// [`GIVE_UP`] attempts in a row fail at the smallest shrink; leaves
    /// the best feasible layout in the problem.
    pub(super) fn explore(&mut self) -> anyhow::Result<Stop> {
        let mut best: SPSolution = self.s.problem.save();
        let mut best_length = self.s.used_length();
        let mut shrink = START_SHRINK;
        let mut failed_at_min = 0;
        let stop = loop {
            if best_length <= (1.0 + CLOSE) * self.s.bound {
                break Stop::NearBound;
            }
            // one piece has nothing to be separated from
            if failed_at_min == GIVE_UP || self.s.items.len() < 2 {
                break Stop::Converged;
            }
            if self.s.late() {
                break Stop::TimeLimit;
            }
            self.s.problem.restore(&best);
            self.sync();
            let target = best_length * (1.0 - shrink);
            self.s.problem.change_strip_width(target)?;
            self.push_inside(target);
            self.weights.iter_mut().for_each(|w| *w = 1.0);
            match self.separate() {
                Separation::Failed if shrink > MIN_SHRINK => {
                    shrink = (0.5 * shrink).max(MIN_SHRINK);
                }
                Separation::Failed => failed_at_min += 1,
                done => {
                    if matches!(done, Separation::Free) {
                        shrink = (2.0 * shrink).min(MAX_SHRINK);
                    }
                    self.s.problem.fit_strip()?;
                    best = self.s.problem.save();
                    best_length = self.s.used_length();
                    failed_at_min = 0;
                }
            }
        };
        self.s.problem.restore(&best);
        Ok(stop)
    }

    /// Moves the items that reach beyond a strip of `length` back inside.
    fn push_inside(&mut self, length: f32) {
        let end = length - self.s.half_gap - self.tiny();
        let out: Vec<(usize, f32)> = self
            .s
            .problem
            .layout()
            .placed_items()
            .values()
            .filter(|pi| pi.shape().bbox().x_max > end)
            .map(|pi| (pi.item().idx(), pi.shape().bbox().x_max - end))
            .collect();
        for (idx, dx) in out {
            let dt = self.dts[idx];
            let (x, y) = dt.translation();
            let moved =
                DTransformation::new(dt.rotation(), (x - dx, y)).with_reflection(dt.reflected);
            self.replace(idx, moved);
        }
    }

    /// A small distance kept from the strip's edges against f32 rounding.
    fn tiny(&self) -> f32 {
        1e-5 * (self.s.width + self.s.problem.strip_width())
    }

    fn replace(&mut self, idx: usize, dt: DTransformation) {
        self.s.problem.remove_item(self.keys[idx]);
        self.keys[idx] = self.s.problem.place_item(SPPlacement {
            item_idx: idx,
            d_transf: dt,
        });
        self.set_placed(idx, dt);
    }

    /// Guided local search until no pair collides or it gives up.
    fn separate(&mut self) -> Separation {
        let mut pairs = self.collisions();
        if pairs.is_empty() {
            return Separation::Free;
        }
        let mut best_total: f32 = pairs.iter().map(|p| p.2).sum();
        let mut best = self.s.problem.save();
        for _ in 0..STRIKES {
            let mut stale = 0;
            while stale < PATIENCE {
                if self.s.late() {
                    return Separation::Failed;
                }
                let mut moving: Vec<usize> = pairs.iter().flat_map(|p| [p.0, p.1]).collect();
                moving.sort_unstable();
                moving.dedup();
                moving.retain(|&i| i != usize::MAX);
                // a random order
                for k in (1..moving.len()).rev() {
                    moving.swap(k, self.s.rng.below(k + 1));
                }
                for i in moving {
                    if self.s.late() {
                        return Separation::Failed;
                    }
                    self.move_item(i);
                }
                pairs = self.collisions();
                if pairs.is_empty() {
                    return Separation::Done;
                }
                let total: f32 = pairs.iter().map(|p| p.2).sum();
                if total < 0.98 * best_total {
                    (best_total, best, stale) = (total, self.s.problem.save(), 0);
                } else {
                    stale += 1;
                }
                self.reweigh(&pairs);
            }
            self.s.problem.restore(&best);
            self.sync();
            pairs = self.collisions();
        }
        Separation::Failed
    }

    /// Grows the weights of the colliding pairs, decays the others'.
    fn reweigh(&mut self, pairs: &[(usize, usize, f32)]) {
        let n = self.s.items.len();
        let deepest = pairs.iter().map(|p| p.2).fold(0.0, f32::max);
        let mut grown = vec![false; n * n];
        for &(i, j, o) in pairs {
            if j == usize::MAX {
                continue;
            }
            let m = WEIGHT_LOW + (WEIGHT_HIGH - WEIGHT_LOW) * o / deepest.max(f32::MIN_POSITIVE);
            for k in [i * n + j, j * n + i] {
                self.weights[k] *= m;
                grown[k] = true;
            }
        }
        for (w, g) in self.weights.iter_mut().zip(grown) {
            if !g {
                *w = (*w * WEIGHT_DECAY).max(1.0);
            }
        }
    }

    /// The colliding pairs `(i, j, overlap)`, `i < j`; `j == usize::MAX`
    /// for the strip's outside.
    fn collisions(&mut self) -> Vec<(usize, usize, f32)> {
        let mut out = Vec::new();
        for i in 0..self.s.items.len() {
            let hits = self.hits(i);
            for h in hits {
                match h {
                    Hit::Item(j) if j > i => out.push((i, j, self.pair_overlap(i, j))),
                    Hit::Item(_) => {}
                    Hit::Outside => out.push((i, usize::MAX, self.floor[i] * 1e3)),
                }
            }
        }
        out
    }

    fn pair_overlap(&self, i: usize, j: usize) -> f32 {
        let pis = self.s.problem.layout().placed_items();
        let (a, b) = (
            pis[self.keys[i]].shape().bbox(),
            pis[self.keys[j]].shape().bbox(),
        );
        overlap(&self.placed_poles[i], &self.placed_poles[j], a, b)
            + self.floor[i].min(self.floor[j]) * (0.1 + box_share(a, b))
    }

    /// What item `i`, where it is, collides with.
    fn hits(&mut self, i: usize) -> Vec<Hit> {
        let layout = self.s.problem.layout();
        let shape = layout.placed_items()[self.keys[i]].shape();
        self.collector.clear();
        layout
            .cde()
            .collect_poly_collisions(shape, &NotItem(self.keys[i]), &mut self.collector);
        self.collector
            .iter()
            .map(|(_, e)| match e {
                BasicHazardEntity::PlacedItem { id, .. } => Hit::Item(*id),
                _ => Hit::Outside,
            })
            .collect()
    }

    /// The weighted overlap of item `i` placed by `dt` with the others,
    /// `None` where its box leaves the strip; stops counting above `bound`.
    ///
    /// Most samples of a separation overlap another piece deeply. Those
    /// pairs are found by their circles ([`overlap_within`]), which also
    /// stop counting once over the bound; only the pieces whose boxes meet
    /// without deep circles are left to jagua-rs's test of the outlines.
    /// The cost is the same as testing every pair's outlines (a deep pair
    /// collides): on issue 16's five jobs an evaluation took 1.6–3.0 µs
    /// against 3.1–5.2 µs, and with the search's seed fixed the nests came
    /// out the same in 0.77 of the time.
    fn cost(&mut self, i: usize, dt: &DTransformation, bound: f32) -> Option<f32> {
        let t = dt.compose();
        let s = &mut *self.s;
        let b = placed_box(&self.hulls[i], &t);
        let (g, tiny) = (s.half_gap, 1e-5 * (s.width + s.problem.strip_width()));
        if b.x_min < g + tiny
            || b.y_min < g + tiny
            || b.x_max > s.problem.strip_width() - g - tiny
            || b.y_max > s.width - g - tiny
        {
            return None;
        }
        self.scratch_poles.clear();
        self.scratch_poles
            .extend(self.poles[i].iter().map(|c| c.transform_clone(&t)));
        let n = s.items.len();
        let layout = s.problem.layout();
        let pair =
            |j: usize, other: Rect| self.floor[i].min(self.floor[j]) * (0.1 + box_share(b, other));
        let mut sum = 0.0;
        self.unsure.clear();
        for (j, key) in self.keys.iter().enumerate() {
            let other = layout.placed_items()[*key].shape().bbox();
            if j == i || !b.collides_with(&other) {
                continue;
            }
            let (w, floor) = (self.weights[i * n + j], pair(j, other));
            let budget = (bound - sum) / w - floor;
            match overlap_within(&self.scratch_poles, &self.placed_poles[j], b, other, budget) {
                (o, true) => {
                    sum += w * (o + floor);
                    if sum > bound {
                        return Some(sum);
                    }
                }
                (o, false) => self.unsure.push((j, o)),
            }
        }
        if self.unsure.is_empty() {
            return Some(sum);
        }
        // the outline itself is only moved where jagua-rs has to test it
        s.scratch[i].transform_from(s.items[i].shape_cd(), &t);
        let (weights, unsure) = (&self.weights, &self.unsure);
        self.collector.clear();
        let _ = layout.cde().collect_poly_collisions_until(
            &s.scratch[i],
            &Among(&self.unsure),
            &mut self.collector,
            |e| {
                sum += match e {
                    BasicHazardEntity::PlacedItem { id: j, pk, .. } => {
                        let other = layout.placed_items()[pk].shape().bbox();
                        let o = unsure.iter().find(|u| u.0 == j).map_or(0.0, |u| u.1);
                        weights[i * n + j] * (o + pair(j, other))
                    }
                    _ => f32::INFINITY,
                };
                sum > bound
            },
        );
        Some(sum)
    }

    /// Moves item `i` to the placement of least weighted overlap found:
    /// [`FOCUSED_SAMPLES`] within its own box and [`STRIP_SAMPLES`] over
    /// the strip, each in a random allowed orientation; the [`STARTS`] best
    /// (apart) refined by a [`COARSE`] descent, the best of all then by a
    /// [`FINE`] one. Where it is counts as a sample, so a move never makes
    /// its weighted overlap larger.
    fn move_item(&mut self, i: usize) {
        let cur = self.dts[i];
        let own = self.s.problem.layout().placed_items()[self.keys[i]]
            .shape()
            .bbox();
        let side = {
            let b = self.s.items[i].shape_cd().bbox();
            b.width().min(b.height())
        };
        // the best samples, cheapest first, apart from each other
        let mut best: Vec<(f32, DTransformation)> = Vec::with_capacity(STARTS);
        let keep = |best: &mut Vec<(f32, DTransformation)>, c: f32, dt: DTransformation| {
            let (x, y) = dt.translation();
            let near = best.iter().position(|(_, d)| {
                let (a, b) = d.translation();
                (a - x).hypot(b - y) < APART * side
            });
            match near {
                Some(k) if c < best[k].0 => best[k] = (c, dt),
                Some(_) => return,
                None if best.len() < STARTS => best.push((c, dt)),
                None if c < best[STARTS - 1].0 => best[STARTS - 1] = (c, dt),
                None => return,
            }
            best.sort_by(|a, b| a.0.total_cmp(&b.0));
        };
        // where the piece is now may reach beyond a shortened strip
        let here = self.cost(i, &cur, f32::INFINITY).unwrap_or(f32::INFINITY);
        keep(&mut best, here, cur);
        let (length, edge) = (
            self.s.problem.strip_width(),
            self.s.half_gap + 2.0 * self.tiny(),
        );
        for k in 0..FOCUSED_SAMPLES + STRIP_SAMPLES {
            if best[0].0 == 0.0 {
                break;
            }
            let o = &self.s.orientations[i][self.s.rng.below(self.s.orientations[i].len())];
            let (mut x0, mut x1) = (edge - o.bbox.x_min, length - edge - o.bbox.x_max);
            let (mut y0, mut y1) = (edge - o.bbox.y_min, self.s.width - edge - o.bbox.y_max);
            if k < FOCUSED_SAMPLES {
                (x0, x1) = (x0.max(own.x_min), x1.min(own.x_max));
                (y0, y1) = (y0.max(own.y_min), y1.min(own.y_max));
            }
            if x1 < x0 || y1 < y0 {
                continue;
            }
            let x = x0 + (x1 - x0) * self.s.rng.unit();
            let y = y0 + (y1 - y0) * self.s.rng.unit();
            let dt = DTransformation::new(o.rotation, (x, y)).with_reflection(o.reflected);
            let bound = if best.len() < STARTS {
                f32::INFINITY
            } else {
                best[STARTS - 1].0
            };
            if let Some(c) = self.cost(i, &dt, bound) {
                keep(&mut best, c, dt);
            }
        }
        for (c, dt) in best.clone() {
            if c == 0.0 || c == f32::INFINITY {
                break;
            }
            let (c, dt) = self.descend(i, c, dt, &COARSE, side);
            keep(&mut best, c, dt);
        }
        let (c, dt) = best[0];
        let (_, dt) = if c > 0.0 && c < f32::INFINITY {
            self.descend(i, c, dt, &FINE, side)
        } else {
            (c, dt)
        };
        if dt != cur {
            self.replace(i, dt);
        }
    }

    /// Refines placement `dt` of item `i` (cost `c`) by a coordinate
    /// descent: two candidates on either side along a random axis (x, y,
    /// a diagonal, or where rotation is free the turn, drawn twice as often
    /// as each of the others: 65.3 against 64.9 % at 2 s); the axis's step
    /// grows 1.1× where one is better and halves where not, and then the
    /// axis changes; until every step is below its last or the cost is 0.
    fn descend(
        &mut self,
        i: usize,
        mut c: f32,
        mut dt: DTransformation,
        d: &Descent,
        side: f32,
    ) -> (f32, DTransformation) {
        let axes = if self.s.free { 6 } else { 4 };
        let (min_step, min_turn) = (d.step.1 * side, d.turn_deg.1.to_radians());
        let (mut sx, mut sy, mut turn) =
            (d.step.0 * side, d.step.0 * side, d.turn_deg.0.to_radians());
        let mut axis = self.s.rng.below(axes);
        let mut evals = 0;
        while c > 0.0
            && evals < DESCENT_EVALS
            && (sx >= min_step || sy >= min_step || (self.s.free && turn >= min_turn))
        {
            let (x, y) = dt.translation();
            let r = dt.rotation();
            let candidates = match axis {
                0 => [(r, x + sx, y), (r, x - sx, y)],
                1 => [(r, x, y + sy), (r, x, y - sy)],
                2 => [(r, x + sx, y + sy), (r, x - sx, y - sy)],
                3 => [(r, x - sx, y + sy), (r, x + sx, y - sy)],
                _ => [(r + turn, x, y), (r - turn, x, y)],
            };
            let mut found = None;
            for (r, x, y) in candidates {
                evals += 1;
                let cand = DTransformation::new(r, (x, y)).with_reflection(dt.reflected);
                let bound = found.map_or(c, |(b, _)| b);
                if let Some(v) = self.cost(i, &cand, bound)
                    && v < bound
                {
                    found = Some((v, cand));
                }
            }
            let m: f32 = if found.is_some() { 1.1 } else { 0.5 };
            match axis {
                0 => sx *= m,
                1 => sy *= m,
                2 | 3 => {
                    sx *= m.sqrt();
                    sy *= m.sqrt();
                }
                _ => turn *= m,
            }
            match found {
                Some(better) => (c, dt) = better,
                None => axis = self.s.rng.below(axes),
            }
        }
        (c, dt)
    }
}

#[cfg(test)]
mod tests {
    use jagua_rs::geometry::primitives::SPolygon;

    use super::*;

    #[test]
    fn the_box_from_the_hull_is_the_box_of_the_whole_outline_moved() {
        // a notched, spiky outline: most of its points are not on its hull
        let pts: Vec<Point> = (0..60)
            .map(|k| {
                let a = std::f32::consts::TAU * k as f32 / 60.0;
                let r = if k % 4 == 0 {
                    40.0
                } else {
                    25.0 + 0.5 * (k % 7) as f32
                };
                Point(r * a.cos() + 3.0, 0.6 * r * a.sin() - 2.0)
            })
            .collect();
        let shape = SPolygon::new(pts).unwrap();
        let as_f64: Vec<[f64; 2]> = shape
            .vertices()
            .iter()
            .map(|p| [f64::from(p.0), f64::from(p.1)])
            .collect();
        let hull: Vec<Point> = convex_hull(&as_f64)
            .iter()
            .map(|q| Point(q[0] as f32, q[1] as f32))
            .collect();
        assert!(hull.len() < shape.vertices().len() / 2, "{}", hull.len());
        let mut moved = shape.clone();
        for k in 0..50 {
            for reflected in [false, true] {
                let dt = DTransformation::new(0.37 * k as f32, (11.3 * k as f32, -7.9 * k as f32))
                    .with_reflection(reflected);
                let t = dt.compose();
                moved.transform_from(&shape, &t);
                let (want, got) = (moved.bbox(), placed_box(&hull, &t));
                assert_eq!(
                    [got.x_min, got.y_min, got.x_max, got.y_max].map(f32::to_bits),
                    [want.x_min, want.y_min, want.x_max, want.y_max].map(f32::to_bits),
                    "rotation {} reflected {reflected}",
                    dt.rotation()
                );
            }
        }
    }
}
