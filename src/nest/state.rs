//! The state one search works on: jagua-rs's problem (the strip and the
//! placed items), each item's orientations and scratch shape, the
//! generator and the deadline. The first layout ([`super::search`]) and
//! the separation ([`super::separate`]) both change it; the search calls
//! the separation, which needs only this, so their imports point one way.
use std::sync::Arc;
use std::time::Instant;

use jagua_rs::entities::Item;
use jagua_rs::geometry::primitives::{Rect, SPolygon};
use jagua_rs::probs::spp::entities::SPProblem;

/// An orientation of an item and its shape's bounding box in it (centred
/// item, no translation).
pub(super) struct Orientation {
    pub(super) rotation: f32,
    pub(super) reflected: bool,
    pub(super) bbox: Rect,
}

/// A small deterministic generator (splitmix64): the search repeats itself
/// for the same input and the same time.
pub(super) struct Rng(u64);

impl Rng {
    pub(super) fn new(seed: u64) -> Self {
        Self(seed)
    }
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub(super) fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
    pub(super) fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

pub(super) struct Search {
    pub(super) problem: SPProblem,
    pub(super) items: Vec<Arc<Item>>,
    /// Shared by the searches run side by side.
    pub(super) orientations: Arc<Vec<Vec<Orientation>>>,
    /// Per item a scratch copy of its shape, transformed in place.
    pub(super) scratch: Vec<SPolygon>,
    pub(super) width: f32,
    pub(super) half_gap: f32,
    /// Whether any angle is allowed (else only `orientations`).
    pub(super) free: bool,
    pub(super) rng: Rng,
    /// No layout is shorter, as [`Search::used_length`] measures it: the
    /// nest's length bound plus [`super::search`]'s margin (the used length is the
    /// nest's length plus at least the margin).
    pub(super) bound: f32,
    /// Where insertions and the search give up.
    pub(super) deadline: Instant,
}

impl Search {
    /// Whether the deadline has passed.
    pub(super) fn late(&self) -> bool {
        Instant::now() >= self.deadline
    }

    /// Where the layout ends along the sheet, as the nest measures it
    /// (the end of the last inflated shape plus the deflated edge).
    pub(super) fn used_length(&self) -> f32 {
        self.problem
            .layout()
            .placed_items()
            .values()
            .map(|pi| pi.shape().bbox().x_max)
            .fold(0.0, f32::max)
            + self.half_gap
    }
}
