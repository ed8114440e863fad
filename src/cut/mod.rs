//! Cutting lines and segments: section 5 of the paper, eqs. (15)-(23),
//! Algorithm 1 and section 5.2, read as NOTES.md decisions 9-14.
//!
//! The feature vertices are grouped into clusters ([`cluster`]); each cluster
//! gives one cutting line, largest first (decision 14). For a cluster, the
//! segment that holds it is projected on its total-least-squares plane
//! ([`frame`], eqs. 15-19), a robust polynomial y' = f(x') is fitted to the
//! cluster ([`curve`], eqs. 20, 21), and the zero set of g = f(x') − y' on the
//! segment is traced from boundary to boundary, or as closed loops on a
//! closed segment ([`trace`], eqs. 22, 23, Algorithm 1). Of its strands the
//! one passing closest to the cluster is the cut; if cutting along it does
//! not separate the segment (a strand ending in a hole, a loop around a
//! handle) the next strands that continue it are added, up to
//! `max_strands`. The crossed triangles are split and the cut opened
//! ([`split`], section 5.2); the segments are the connected components.
//!
//! A cut is refused, with the reason kept as a [`ClusterRefusal`] (as
//! [`Segmenter::cut_features`] returns them),
//! when its strand reaches no boundary and does not close, passes too far
//! from its cluster, does not separate the segment, or would leave a segment
//! under [`CutParams::min_share`] of the whole. Nothing is forced.
pub mod blind;
mod cluster;
mod curve;
mod frame;
mod problem;
mod sides;
mod split;
mod trace;

pub use cluster::clusters;
pub use curve::Curve;
pub use frame::Frame;
pub use problem::{ClusterRefusal, CutProblem};
pub use trace::{CutPoint, LevelSet, Strand, level_values, min_angle, pieces};

use nalgebra::Vector3;

use crate::mesh::Mesh;
use std::collections::HashMap;

use crate::topology::{HalfEdgeOrder, NONE, Topology, head, tail};
use sides::Sides;

/// The `[cut]` section of the configuration.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CutParams {
    /// How the segments are made.
    pub method: Method,
    /// Stop cutting once there are this many segments.
    pub max_segments: usize,
    /// Degree n of the polynomial of eq. (20).
    pub degree: usize,
    /// Clusters with fewer feature vertices are noise, not cutting lines.
    pub min_cluster_size: usize,
    /// Feature vertices at most this many edges apart join one cluster.
    pub cluster_hops: usize,
    /// A crossing within this fraction of its edge's length from a vertex is
    /// moved onto the vertex.
    pub snap: f64,
    /// No triangle made by a cut has an angle under this (degrees), unless
    /// the triangle it was cut from already had one.
    pub min_angle_deg: f64,
    /// A cut that would leave a segment with less than this share of the
    /// whole area is refused, at up to 8 segments ([`Self::min_share`]
    /// scales it for larger budgets).
    pub min_area_share: f64,
    /// The chosen strand must pass within this many mean edge lengths of
    /// its cluster (median over the cluster's vertices).
    pub max_offset: f64,
    /// At most this many strands of S ∩ M make one cut (a strand into a hole
    /// is continued on the hole's other side).
    pub max_strands: usize,
    /// Strands tried in turn as the start of a cut, nearest first, before
    /// the cluster is refused.
    pub tries: usize,
}

/// The default `max_segments`: the budget up to which `min_area_share`
/// holds as given ([`CutParams::min_share`]), and at which the paper's
/// cuts stop when refinement climbs to a larger one
/// (`crate::refine`'s ladder).
pub const BASE_SEGMENTS: usize = 8;

impl CutParams {
    /// The smallest share of the whole area a cut may leave a part with:
    /// `min_area_share` up to [`BASE_SEGMENTS`] segments, scaled down
    /// by `8 / max_segments` beyond, so a part may be as small beside an
    /// even share of the whole as at 8. A fixed 2 % refused every cut the
    /// refinement tried on the small pieces a large budget needs
    /// (`--max-segments 64`: head stopped at 10 pieces with 14 % of its
    /// area in target; at 0.25 % it reaches 28 pieces and 77 %).
    pub fn min_share(&self) -> f64 {
        let n = self.max_segments.max(BASE_SEGMENTS) as f64;
        self.min_area_share * BASE_SEGMENTS as f64 / n
    }
}

impl Default for CutParams {
    fn default() -> Self {
        Self {
            method: Method::Refined,
            max_segments: BASE_SEGMENTS,
            degree: 3,
            min_cluster_size: 10,
            cluster_hops: 2,
            snap: 0.05,
            min_angle_deg: 20.0,
            min_area_share: 0.02,
            max_offset: 6.0,
            max_strands: 4,
            tries: 3,
        }
    }
}

/// One segment: a connected mesh with its provenance.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Segment {
    pub mesh: Mesh,
    /// Per vertex, the input vertex it copies, or [`NONE`] for a new vertex
    /// made on a cut.
    pub source_vertex: Vec<u32>,
    /// Per triangle, the input triangle it is (part of).
    pub source_face: Vec<u32>,
    /// Boundary edges `(a, b)` of this segment that lie on a cut, as its
    /// boundary runs (a → b), with the id of the segment across the cut.
    pub seam_edges: Vec<(u32, u32, u32)>,
}

/// One cutting line as applied.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CutLine {
    /// The cut's number in the segmentation, in the order cuts were made
    /// (unique: segments and refusals refer to it).
    pub id: usize,
    /// The rank of the cluster it cuts (0 is the largest), or of the
    /// refinement candidate.
    pub cluster: usize,
    /// Feature vertices of the cluster in the segment that was cut.
    pub cluster_size: usize,
    /// The degree of f actually fitted (lower than asked when the cluster
    /// cannot determine more).
    pub degree: usize,
    /// f in the normalised variable u = (x' − x_center)/x_scale, see
    /// [`Curve`].
    pub coeffs: Vec<f64>,
    pub x_center: f64,
    pub x_scale: f64,
    /// The plane P and frame of eqs. (15)-(19) the curve lives in.
    pub frame: Frame,
    /// Total 3D length of the cut.
    pub length: f64,
    /// The cut's 3D points, strand after strand (see `strands`); serialised
    /// as their count.
    #[serde(serialize_with = "count")]
    pub points: Vec<[f64; 3]>,
    /// Number of points of each strand, in order.
    pub strands: Vec<usize>,
    /// The cut is made of closed loops.
    pub closed: bool,
    /// Which step of the segmentation made the cut.
    pub kind: CutKind,
}

/// How a job's segments are made (`[cut] method`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The paper's cuts, refined until the patterns meet the target, kept
    /// only if they beat the uncut surface (`refine::plan`).
    #[default]
    Refined,
    /// The paper's cuts alone (section 5), as the paper makes them: no
    /// refinement, no uncut alternative.
    Paper,
    /// The feature-blind baseline: the largest piece split by 2-means on
    /// positions and normals until `max_segments` pieces, then refined like
    /// `refined` (darts). For evaluations, not for production.
    Blind,
}

/// Which step of the segmentation made a cut.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CutKind {
    /// The paper's cut of a feature cluster of the whole input.
    Feature,
    /// Refinement: the paper's method on one segment that flattened badly
    /// (its own features and thresholds).
    Refinement,
    /// Refinement: through the region where a segment's pattern misses the
    /// distortion target.
    WorstRegion,
    /// Refinement: across the segment's pattern, halfway along its long
    /// axis (when the paper's method and the worst region give no cut).
    PatternSplit,
    /// Refinement: across the segment's pattern through the vertex of the
    /// worst region with the largest angle defect, so that vertex lies on
    /// the seam (a saddle, which no dart can relieve, included).
    ApexSplit,
    /// Refinement: a folded segment halved by 2-means on positions and
    /// normals ([`blind`]).
    MeansSplit,
    /// The feature-blind baseline's 2-means split ([`blind`]), not the
    /// paper's.
    Blind,
}

impl std::fmt::Display for CutKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            CutKind::Feature => "feature cut",
            CutKind::Refinement => "refinement cut",
            CutKind::WorstRegion => "worst-region cut",
            CutKind::PatternSplit => "pattern split",
            CutKind::ApexSplit => "apex split",
            CutKind::MeansSplit => "2-means split",
            CutKind::Blind => "feature-blind split",
        })
    }
}

fn count<S: serde::Serializer>(p: &[[f64; 3]], s: S) -> Result<S::Ok, S::Error> {
    s.serialize_u64(p.len() as u64)
}

impl CutLine {
    /// The same with its length and points in mm (`k` mm per input unit)
    /// for the report; the curve and its frame stay in input units, where
    /// eq. (20) was fitted.
    pub fn in_mm(&self, k: f64) -> Self {
        Self {
            length: self.length * k,
            points: self.points.iter().map(|p| p.map(|c| c * k)).collect(),
            ..self.clone()
        }
    }

    /// g = f(x') − y' at `p` (eqs. 22, 23): zero on the cutting surface S.
    pub fn g(&self, p: [f64; 3]) -> f64 {
        let l = self.frame.to_local(p);
        self.curve().eval(l[0]) - l[1]
    }

    fn curve(&self) -> Curve {
        Curve {
            coeffs: self.coeffs.clone(),
            x_center: self.x_center,
            x_scale: self.x_scale,
        }
    }
}

/// A connected part of the input during cutting: its mesh, and per vertex
/// the id of the point it copies (the input vertices are points
/// `0..input_vertices`; every new cut vertex is a new point shared by its
/// copies on both sides).
#[derive(Clone, Debug, Default)]
pub struct Piece {
    pub mesh: Mesh,
    pub point: Vec<u32>,
    pub source_face: Vec<u32>,
}

/// Cuts applied one after another, each to the piece holding its seeds:
/// the paper's segmentation ([`Segmenter::cut_features`]) and any cut a
/// caller asks for on one piece ([`Segmenter::propose`], then
/// [`Segmenter::apply`] if the caller likes the result, e.g. the
/// pipeline's refinement of pieces that flatten badly).
#[derive(Clone)]
pub struct Segmenter<'a> {
    pieces: Vec<Piece>,
    /// Topology of each piece, built when a cut first needs it and kept
    /// while the piece is not cut (refused clusters cost no rebuild).
    topos: Vec<Option<Topology>>,
    /// A number per piece that no other piece, earlier or later, has: lets
    /// a caller keep per-piece results across cuts.
    uids: Vec<u64>,
    next_uid: u64,
    /// Cuts applied so far: the next cut's id.
    cuts_made: usize,
    input_vertices: u32,
    next_point: u32,
    whole_area: f64,
    params: &'a CutParams,
}

/// Which strands of the level set a cut takes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Take {
    /// A cluster's cut (section 5.1): the strand nearest the cluster,
    /// continued by others until it separates the piece.
    Nearest,
    /// A split along a level set of values over the whole piece: all of it
    /// (one strand near a "seed" means nothing when the seeds are the whole
    /// level set), less the strands that only bound parts under
    /// `min_share` of the whole area.
    Whole { min_share: f64 },
}

/// A cut worked out on one piece but not applied: the pieces it would make.
pub struct Proposal {
    which: usize,
    parts: Vec<Piece>,
    added: u32,
    line: CutLine,
}

impl Proposal {
    /// The pieces the cut would make, in place of the piece it cuts.
    pub fn parts(&self) -> &[Piece] {
        &self.parts
    }
}

impl<'a> Segmenter<'a> {
    /// The input's connected components, uncut.
    pub fn new(mesh: &Mesh, topo: &Topology, params: &'a CutParams) -> Self {
        let nv = mesh.positions.len() as u32;
        let point: Vec<u32> = (0..nv).collect();
        let faces: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
        let pieces = split::components(mesh, topo, &point, &faces);
        Self {
            topos: pieces.iter().map(|_| None).collect(),
            uids: (0..pieces.len() as u64).collect(),
            next_uid: pieces.len() as u64,
            cuts_made: 0,
            pieces,
            input_vertices: nv,
            next_point: nv,
            whole_area: area(mesh),
            params,
        }
    }

    /// The pieces so far.
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }

    /// Piece `i`'s share of the whole area.
    pub fn share(&self, i: usize) -> f64 {
        self.share_of(&self.pieces[i])
    }

    /// A piece's (or a proposed part's) share of the whole area.
    fn share_of(&self, piece: &Piece) -> f64 {
        area(&piece.mesh) / self.whole_area
    }

    /// Cuts from here on follow `params` (a larger budget's
    /// [`CutParams::min_share`]).
    pub fn set_params(&mut self, params: &'a CutParams) {
        self.params = params;
    }

    /// Piece `i`'s number, unique over the segmenter's life.
    pub fn uid(&self, i: usize) -> u64 {
        self.uids[i]
    }

    /// The paper's cuts: one per cluster of the `feature` vertices (flags
    /// per input vertex, `topo` the input's), largest first, until
    /// `max_segments` pieces exist. The cuts made, and why the others were
    /// refused.
    pub fn cut_features(
        &mut self,
        topo: &Topology,
        feature: &[bool],
    ) -> (Vec<CutLine>, Vec<ClusterRefusal>) {
        let params = self.params;
        let mut cuts = Vec::new();
        let mut refused = Vec::new();
        let clusters = clusters(
            topo,
            feature,
            params.cluster_hops,
            params.min_cluster_size.max(1),
        );
        for (id, c) in clusters.iter().enumerate() {
            let refuse = |problem| ClusterRefusal {
                cluster: id,
                size: c.len(),
                problem,
            };
            if self.pieces.len() >= params.max_segments {
                refused.push(refuse(CutProblem::MaxSegments {
                    max_segments: params.max_segments,
                }));
                continue;
            }
            match self
                .locate(c)
                .and_then(|(which, local)| self.propose(which, &local, id))
            {
                Ok(p) => cuts.push(self.apply(p)),
                Err(why) => {
                    tracing::debug!(cluster = id, size = c.len(), reason = %why, "cut refused");
                    refused.push(refuse(why));
                }
            }
        }
        (cuts, refused)
    }

    /// The piece holding most of `seeds` (input vertices) and the seeds'
    /// vertices in it.
    pub fn locate(&self, seeds: &[u32]) -> Result<(usize, Vec<u32>), CutProblem> {
        let (which, local) = self.locate_any(seeds).ok_or(CutProblem::NotInASegment)?;
        if local.len() < self.params.min_cluster_size.min(seeds.len()).max(1) {
            return Err(CutProblem::Scattered { left: local.len() });
        }
        Ok((which, local))
    }

    fn locate_any(&self, seeds: &[u32]) -> Option<(usize, Vec<u32>)> {
        let mut at = vec![(NONE, NONE); self.input_vertices as usize];
        for (i, p) in self.pieces.iter().enumerate() {
            for (v, &pt) in p.point.iter().enumerate() {
                if pt < self.input_vertices && at[pt as usize].0 == NONE {
                    at[pt as usize] = (i as u32, v as u32);
                }
            }
        }
        let mut count = vec![0usize; self.pieces.len()];
        for &s in seeds {
            if let Some(&(p, _)) = at.get(s as usize).filter(|a| a.0 != NONE) {
                count[p as usize] += 1;
            }
        }
        let best = (0..count.len()).max_by(|&a, &b| count[a].cmp(&count[b]).then(b.cmp(&a)))?;
        if count[best] == 0 {
            return None;
        }
        let local = seeds
            .iter()
            .filter_map(|&s| at.get(s as usize))
            .filter(|a| a.0 == best as u32)
            .map(|a| a.1)
            .collect();
        Some((best, local))
    }

    /// Works out one cut of piece `which` through its vertices
    /// `local_seeds`, numbered `id` in the report; see the module
    /// documentation. Nothing changes until [`Segmenter::apply`].
    pub fn propose(
        &mut self,
        which: usize,
        local_seeds: &[u32],
        id: usize,
    ) -> Result<Proposal, CutProblem> {
        let p = self.params;
        if local_seeds.is_empty() {
            return Err(CutProblem::NoSeeds);
        }
        if self.topos[which].is_none() {
            self.topos[which] = Some(Topology::build(&self.pieces[which].mesh));
        }
        let mesh = &self.pieces[which].mesh;
        let frame = Frame::fit(mesh, local_seeds).ok_or(CutProblem::NoArea)?;
        let local: Vec<[f64; 2]> = mesh
            .positions
            .iter()
            .map(|&q| {
                let l = frame.to_local(q);
                [l[0], l[1]]
            })
            .collect();
        let seed_xy: Vec<[f64; 2]> = local_seeds.iter().map(|&v| local[v as usize]).collect();
        let curve = Curve::fit(&seed_xy, p.degree).ok_or(CutProblem::CurveFit)?;
        self.propose_level(which, &local, &curve, frame, local_seeds, id, Take::Nearest)
    }

    /// Works out a cut of piece `which` along the level set `phi = level` of
    /// a value per vertex (the refinement's split across a pattern: `phi`
    /// the pattern's coordinate along its long axis). No part may hold less
    /// than `min_share` of the whole area ([`CutParams::min_share`] within
    /// the budget). The report gives it degree 0, `coeffs = [level]`, and
    /// the TLS frame of the vertices next to the level; its S is not a
    /// surface in space.
    pub fn propose_split(
        &mut self,
        which: usize,
        phi: &[f64],
        level: f64,
        min_share: f64,
        id: usize,
    ) -> Result<Proposal, CutProblem> {
        if self.topos[which].is_none() {
            self.topos[which] = Some(Topology::build(&self.pieces[which].mesh));
        }
        let mesh = &self.pieces[which].mesh;
        let Some(topo) = &self.topos[which] else {
            unreachable!("the topology was built above");
        };
        if phi.len() != mesh.vertex_count() || phi.iter().any(|x| !x.is_finite()) {
            return Err(CutProblem::BadLevelValues);
        }
        // the vertices of the edges the level crosses: where the cut runs
        let mut seeds: Vec<u32> = topo
            .edges
            .iter()
            .filter(|&&[a, b]| (phi[a as usize] >= level) != (phi[b as usize] >= level))
            .flatten()
            .copied()
            .collect();
        seeds.sort_unstable();
        seeds.dedup();
        if seeds.is_empty() {
            return Err(CutProblem::LevelMisses { level });
        }
        let frame = Frame::fit(mesh, &seeds).ok_or(CutProblem::NoArea)?;
        // g = f(x') − y' with f ≡ level and y' = phi: zero on the level set
        let local: Vec<[f64; 2]> = phi.iter().map(|&x| [0.0, x]).collect();
        let curve = Curve {
            coeffs: vec![level],
            x_center: 0.0,
            x_scale: 1.0,
        };
        self.propose_level(
            which,
            &local,
            &curve,
            frame,
            &seeds,
            id,
            Take::Whole { min_share },
        )
    }

    /// Works out one cut of piece `which` through its vertices `seeds`:
    /// in the level set `f(x') = y'` of `curve` over the vertices' `local`
    /// coordinates, the strands `take` says. `frame` is reported with the
    /// cut.
    #[allow(clippy::too_many_arguments)]
    fn propose_level(
        &self,
        which: usize,
        local: &[[f64; 2]],
        curve: &Curve,
        frame: Frame,
        local_seeds: &[u32],
        id: usize,
        take: Take,
    ) -> Result<Proposal, CutProblem> {
        let p = self.params;
        let piece = &self.pieces[which];
        let mesh = &piece.mesh;
        let Some(topo) = &self.topos[which] else {
            unreachable!("propose and propose_split build the topology first");
        };
        let ell = mean_edge_length(mesh, topo);
        let level = LevelSet::new(
            mesh,
            topo,
            local,
            curve,
            p.snap,
            p.min_angle_deg.to_radians(),
            1e-9 * ell,
        );
        let strands = level.strands(topo);
        let open_surface = !topo.boundary_loops.is_empty();
        let valid = |s: &Strand| {
            (open_surface || s.closed) && s.points.len() >= if s.closed { 3 } else { 2 }
        };
        let stripped: Vec<Strand>;
        let (parts, added, chosen) = match take {
            Take::Nearest => {
                let candidates = strands
                    .iter()
                    .filter(|s| valid(s))
                    .map(|s| (s.closed, offset(mesh, topo, s, local_seeds), s))
                    .collect();
                self.nearest(piece, topo, candidates, p.max_offset * ell, open_surface)?
            }
            // every piece of the level set, even one a walk left open on a
            // closed surface: together they part the two sides
            Take::Whole { min_share } => {
                stripped = strands
                    .iter()
                    .map(Strand::without_pockets)
                    .filter(|s| s.points.len() >= 2)
                    .collect();
                self.whole(piece, topo, stripped.iter().collect(), min_share)?
            }
        };

        let mut points = Vec::new();
        let mut lengths = Vec::new();
        let mut length = 0.0;
        for s in &chosen {
            let pts: Vec<[f64; 3]> = s
                .points
                .iter()
                .map(|&q| trace::position(mesh, topo, q))
                .collect();
            let closing = (s.closed && pts.len() > 2).then(|| [pts[pts.len() - 1], pts[0]]);
            length += pts
                .windows(2)
                .map(|w| [w[0], w[1]])
                .chain(closing)
                .map(|[a, b]| (Vector3::from(a) - Vector3::from(b)).norm())
                .sum::<f64>();
            lengths.push(pts.len());
            points.extend(pts);
        }
        let line = CutLine {
            id: 0,
            cluster: id,
            cluster_size: local_seeds.len(),
            degree: curve.coeffs.len() - 1,
            coeffs: curve.coeffs.clone(),
            x_center: curve.x_center,
            x_scale: curve.x_scale,
            frame,
            length,
            points,
            strands: lengths,
            closed: chosen[0].closed,
            kind: CutKind::Feature,
        };
        tracing::debug!(
            cluster = id,
            strands = chosen.len(),
            snapped = level.snapped.len(),
            length,
            "cut found"
        );
        Ok(Proposal {
            which,
            parts,
            added,
            line,
        })
    }

    /// Makes a proposed cut: its parts replace the piece it cut.
    pub fn apply(&mut self, proposal: Proposal) -> CutLine {
        let Proposal {
            which,
            parts,
            added,
            mut line,
        } = proposal;
        line.id = self.cuts_made;
        self.cuts_made += 1;
        self.next_point += added;
        let first = self.next_uid;
        self.next_uid += parts.len() as u64;
        self.uids.splice(which..=which, first..self.next_uid);
        self.topos.splice(which..=which, parts.iter().map(|_| None));
        self.pieces.splice(which..=which, parts);
        line
    }

    /// [`Take::Nearest`]: boundary-to-boundary strands first (Algorithm
    /// 1), then loops (a surface closed but for small holes), each nearest
    /// the seeds first (`candidates`: closed, offset, strand); a strand
    /// farther than `limit` does not start the cluster's cut, though any
    /// may continue it.
    #[allow(clippy::type_complexity)]
    fn nearest<'s>(
        &self,
        piece: &Piece,
        topo: &Topology,
        mut candidates: Vec<(bool, f64, &'s Strand)>,
        limit: f64,
        open_surface: bool,
    ) -> Result<(Vec<Piece>, u32, Vec<&'s Strand>), CutProblem> {
        candidates.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let nearest = candidates.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
        if !candidates.iter().any(|c| c.1 <= limit) {
            return Err(if nearest.is_finite() {
                CutProblem::StrandTooFar { nearest, limit }
            } else if open_surface {
                CutProblem::NoStrand
            } else {
                CutProblem::NoClosedLoop
            });
        }
        let mut reasons = Vec::new();
        let near: Vec<usize> = (0..candidates.len())
            .filter(|&i| candidates[i].1 <= limit)
            .take(self.params.tries.max(1))
            .collect();
        for first in near {
            let mut pool: Vec<(f64, &Strand)> = candidates
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != first)
                .map(|(_, c)| (c.1, c.2))
                .collect();
            match self.attempt(piece, topo, candidates[first].2, &mut pool) {
                Ok(found) => return Ok(found),
                Err(why) => reasons.push(why),
            }
        }
        Err(match <[CutProblem; 1]>::try_from(reasons) {
            Ok([one]) => one,
            Err(tries) => CutProblem::Tries { tries },
        })
    }

    /// [`Take::Whole`]: cuts `piece` along every strand of the level set,
    /// which parts the two sides by construction, less the strands
    /// [`Sides::absorb_small`] leaves uncut so that no part holds less than
    /// `min_share`.
    #[allow(clippy::type_complexity)]
    fn whole<'s>(
        &self,
        piece: &Piece,
        topo: &Topology,
        chosen: Vec<&'s Strand>,
        min_share: f64,
    ) -> Result<(Vec<Piece>, u32, Vec<&'s Strand>), CutProblem> {
        if chosen.is_empty() {
            return Err(if topo.boundary_loops.is_empty() {
                CutProblem::NoClosedLoop
            } else {
                CutProblem::NoStrand
            });
        }
        let share =
            |parts: &[Piece]| -> Vec<f64> { parts.iter().map(|q| self.share_of(q)).collect() };
        let opened = split::cut_along(piece, topo, &chosen, self.next_point);
        if opened.parts.len() < 2 {
            return Err(CutProblem::DoesNotSeparate {
                strands: chosen.len(),
            });
        }
        let closed: Vec<bool> = chosen.iter().map(|s| s.closed).collect();
        let mut sides = Sides::new(
            &opened.parts,
            &opened.strand_points,
            &closed,
            share(&opened.parts),
        );
        sides
            .absorb_small(min_share)
            .map_err(|share| CutProblem::SmallPart { share, min_share })?;
        let keep = sides.cut();
        let all = keep.iter().all(|&k| k);
        let mut keep = keep.into_iter();
        let chosen: Vec<&Strand> = chosen
            .into_iter()
            .filter(|_| keep.next().unwrap_or(false))
            .collect();
        // every strand kept: the first cut is the answer
        let opened = if all {
            opened
        } else {
            split::cut_along(piece, topo, &chosen, self.next_point)
        };
        tracing::debug!(
            strands = chosen.len(),
            of = closed.len(),
            parts = opened.parts.len(),
            "level set cut"
        );
        if opened.parts.len() < 2 {
            return Err(CutProblem::DoesNotSeparate {
                strands: chosen.len(),
            });
        }
        let smallest = share(&opened.parts)
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        if smallest < min_share {
            return Err(CutProblem::SmallPart {
                share: smallest,
                min_share,
            });
        }
        Ok((opened.parts, opened.added, chosen))
    }

    /// Cuts `piece` along `first`, continued by strands from `pool` until
    /// it separates (at most `max_strands`); checks the area shares.
    #[allow(clippy::type_complexity)]
    fn attempt<'s>(
        &self,
        piece: &Piece,
        topo: &Topology,
        first: &'s Strand,
        pool: &mut Vec<(f64, &'s Strand)>,
    ) -> Result<(Vec<Piece>, u32, Vec<&'s Strand>), CutProblem> {
        let p = self.params;
        let mut chosen = vec![first];
        let (parts, added) = loop {
            let opened = split::cut_along(piece, topo, &chosen, self.next_point);
            if opened.parts.len() > 1 {
                break (opened.parts, opened.added);
            }
            match continuation(topo, &chosen, pool) {
                Some(s) if chosen.len() < p.max_strands => chosen.push(s),
                _ => {
                    return Err(CutProblem::DoesNotSeparate {
                        strands: chosen.len(),
                    });
                }
            }
        };
        let small = parts
            .iter()
            .map(|q| self.share_of(q))
            .fold(f64::INFINITY, f64::min);
        if small < p.min_share() {
            return Err(CutProblem::SmallPart {
                share: small,
                min_share: p.min_share(),
            });
        }
        Ok((parts, added, chosen))
    }

    /// The segments, with their seams matched across cuts: a boundary
    /// half-edge a → b of one piece is a seam when another piece (or the
    /// same one, across a slit) has the boundary half-edge b → a between the
    /// same points.
    pub fn segments(&self) -> Vec<Segment> {
        let nv = self.input_vertices;
        let boundaries: Vec<Vec<(u32, u32)>> = self
            .pieces
            .iter()
            .map(|p| boundary_half_edges(&p.mesh))
            .collect();
        let mut by_points: HashMap<(u32, u32), u32> = HashMap::new();
        for (i, (p, b)) in self.pieces.iter().zip(&boundaries).enumerate() {
            for &(a, c) in b {
                by_points.insert((p.point[a as usize], p.point[c as usize]), i as u32);
            }
        }
        self.pieces
            .iter()
            .zip(boundaries)
            .map(|(p, b)| {
                let seam_edges = b
                    .iter()
                    .filter_map(|&(a, c)| {
                        let key = (p.point[c as usize], p.point[a as usize]);
                        by_points.get(&key).map(|&other| (a, c, other))
                    })
                    .collect();
                Segment {
                    source_vertex: p
                        .point
                        .iter()
                        .map(|&q| if q < nv { q } else { NONE })
                        .collect(),
                    source_face: p.source_face.clone(),
                    seam_edges,
                    mesh: p.mesh.clone(),
                }
            })
            .collect()
    }
}

/// Half-edges a → b of `mesh` that no face runs b → a along: its boundary,
/// in the order of their faces.
fn boundary_half_edges(mesh: &Mesh) -> Vec<(u32, u32)> {
    let tris = &mesh.triangles;
    let mut out: Vec<(u32, u32, u32)> = Vec::new();
    for run in HalfEdgeOrder::of(tris, mesh.positions.len()).runs(tris) {
        let paired = matches!(run, &[h0, h1] if tail(tris, h0) != tail(tris, h1));
        if !paired {
            out.extend(run.iter().map(|&h| (h, tail(tris, h), head(tris, h))));
        }
    }
    out.sort_unstable();
    out.into_iter().map(|(_, a, b)| (a, b)).collect()
}

/// Median distance from the `seeds` (at most 64 of them, evenly picked) to
/// the nearest point of strand `s`.
fn offset(mesh: &Mesh, topo: &Topology, s: &Strand, seeds: &[u32]) -> f64 {
    let pts: Vec<Vector3<f64>> = s
        .points
        .iter()
        .map(|&q| Vector3::from(trace::position(mesh, topo, q)))
        .collect();
    let step = seeds.len().div_ceil(64).max(1);
    let mut d: Vec<f64> = seeds
        .iter()
        .step_by(step)
        .map(|&v| {
            let p = Vector3::from(mesh.positions[v as usize]);
            pts.iter()
                .map(|q| (q - p).norm_squared())
                .fold(f64::INFINITY, f64::min)
                .sqrt()
        })
        .collect();
    if d.is_empty() {
        return f64::INFINITY;
    }
    let mid = d.len() / 2;
    *d.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The next strand to add when the chosen ones do not separate the segment:
/// on an open segment the nearest candidate that starts or ends on a
/// boundary loop a chosen strand ends on (the line continued across a
/// hole), on a closed one the nearest candidate. Taken out of `candidates`.
fn continuation<'s>(
    topo: &Topology,
    chosen: &[&Strand],
    candidates: &mut Vec<(f64, &'s Strand)>,
) -> Option<&'s Strand> {
    let pick = if topo.boundary_loops.is_empty() {
        (!candidates.is_empty()).then_some(0)
    } else {
        let mut loop_of = vec![NONE; topo.vertex_neighbors.rows()];
        for (i, l) in topo.boundary_loops.iter().enumerate() {
            for &v in l {
                loop_of[v as usize] = i as u32;
            }
        }
        let ends = |s: &Strand| -> [u32; 2] {
            let at = |q: Option<&CutPoint>| match q {
                Some(CutPoint::Vertex(v)) => loop_of[*v as usize],
                Some(CutPoint::Edge { edge, .. }) => {
                    loop_of[topo.edges[*edge as usize][0] as usize]
                }
                None => NONE,
            };
            [at(s.points.first()), at(s.points.last())]
        };
        let touched: Vec<u32> = chosen
            .iter()
            .flat_map(|s| ends(s))
            .filter(|&l| l != NONE)
            .collect();
        candidates
            .iter()
            .position(|(_, s)| ends(s).iter().any(|l| touched.contains(l)))
    }?;
    Some(candidates.remove(pick).1)
}

/// Mean edge length of a mesh.
fn mean_edge_length(mesh: &Mesh, topo: &Topology) -> f64 {
    let p = |v: u32| Vector3::from(mesh.positions[v as usize]);
    let sum: f64 = topo.edges.iter().map(|&[a, b]| (p(a) - p(b)).norm()).sum();
    sum / topo.edges.len().max(1) as f64
}

/// Total area of a mesh.
pub fn area(mesh: &Mesh) -> f64 {
    (0..mesh.triangles.len())
        .map(|f| mesh.triangle_area(f))
        .sum()
}
