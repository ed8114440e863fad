//! The cut S ∩ M: eqs. (22), (23) and Algorithm 1.
//!
//! S is the surface standing on the curve y' = f(x') perpendicular to P
//! (eq. 22), so a point of the mesh lies on S where g = f(x') − y' vanishes.
//! An edge is crossed where g changes sign between its ends; its crossing
//! point is the root of eq. (23) along the edge, found by a bracketed
//! (Illinois) iteration on the exact g, not on a linear interpolation of it
//! (NOTES.md decision 11).
//!
//! Degenerate cases are removed by construction rather than handled one by
//! one: a vertex counts as positive when g ≥ 0, so every triangle has either
//! no crossed edge or exactly two (Fig. 5(a)); the three-crossing case of
//! Fig. 5(b) is two edges crossed by one line, which the per-edge sign test
//! resolves the way the paper simplifies it. A crossing close to a vertex is
//! *snapped*: g is set to 0 there, so the crossing becomes the vertex itself
//! and no sliver is made. Snapping happens within `snap` of an edge's length,
//! and wherever splitting a triangle would make an angle below `min_angle`
//! that the triangle did not already have.
//!
//! Tracing (Algorithm 1, decision 12) walks from a crossed boundary edge
//! through the face's other crossed edge into the next face, until it leaves
//! through another boundary edge; what is left after every boundary start is
//! used up are closed loops (on a closed surface, the only kind).
use crate::cut::curve::Curve;
use crate::geometry::angle_between;
use crate::mesh::Mesh;
use crate::topology::{NONE, Topology, face_of, next};
use nalgebra::Vector3;
use rayon::prelude::*;

/// Iterations of the root search on one edge: far more than the 52 halvings
/// f64 allows; the Illinois steps converge superlinearly.
const ROOT_ITERATIONS: usize = 100;

/// A point of the cut: an original vertex (snapped or exactly on S) or the
/// crossing inside an edge, at `t` from the edge's first vertex
/// (`Topology::edges[e][0]`) to its second.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CutPoint {
    Vertex(u32),
    Edge { edge: u32, t: f64 },
}

/// One connected piece of S ∩ M, in walking order.
#[derive(Clone, Debug)]
pub struct Strand {
    /// The cut's points, consecutive repeats of a vertex merged.
    pub points: Vec<CutPoint>,
    /// A loop (the last point joins the first) rather than a boundary-to-
    /// boundary line.
    pub closed: bool,
}

impl Strand {
    /// The strand without its pockets: where it passes a vertex twice
    /// (snapped crossings can pinch the level set), the stretch between the
    /// two visits is dropped. Cut as it is, that stretch would close off a
    /// sliver of a few triangles hanging on the strand, a part no other
    /// strand bounds.
    pub fn without_pockets(&self) -> Strand {
        let mut points: Vec<CutPoint> = Vec::with_capacity(self.points.len());
        let mut at: std::collections::HashMap<u32, usize> = std::collections::HashMap::new();
        for &p in &self.points {
            if let CutPoint::Vertex(v) = p
                && let Some(&j) = at.get(&v)
            {
                for q in points.drain(j + 1..) {
                    if let CutPoint::Vertex(u) = q {
                        at.remove(&u);
                    }
                }
                continue;
            }
            if let CutPoint::Vertex(v) = p {
                at.insert(v, points.len());
            }
            points.push(p);
        }
        Strand {
            points,
            closed: self.closed,
        }
    }
}

/// The level set g = 0 on one mesh after snapping; see the module docs.
pub struct LevelSet {
    /// g per vertex (eq. 23's left side at the vertex), 0 where snapped.
    pub g: Vec<f64>,
    /// Per edge, the crossing parameter of an interior crossing, NaN where
    /// the edge is not crossed inside (uncrossed, or crossed at a vertex).
    t: Vec<f64>,
    /// Vertices snapped onto S.
    pub snapped: Vec<u32>,
}

#[inline]
fn positive(g: f64) -> bool {
    g >= 0.0
}

/// g(v) = f(x'_v) − y'_v for every vertex given its `(x', y')` (eqs. 22, 23).
pub fn level_values(local: &[[f64; 2]], curve: &Curve) -> Vec<f64> {
    local.par_iter().map(|p| curve.eval(p[0]) - p[1]).collect()
}

/// Root of g along the segment from `a` to `b` (local `(x', y')`), with
/// `ga > 0 > gb` or the reverse: eq. (23) solved for the edge parameter.
fn edge_root(curve: &Curve, a: [f64; 2], b: [f64; 2], ga: f64, gb: f64) -> f64 {
    let g = |t: f64| curve.eval(a[0] + t * (b[0] - a[0])) - (a[1] + t * (b[1] - a[1]));
    let (mut lo, mut hi, mut glo, mut ghi) = (0.0, 1.0, ga, gb);
    let mut side = 0i8;
    for _ in 0..ROOT_ITERATIONS {
        let t = (lo * ghi - hi * glo) / (ghi - glo);
        let t = if t.is_finite() && t > lo && t < hi {
            t
        } else {
            0.5 * (lo + hi)
        };
        let gt = g(t);
        if gt == 0.0 || hi - lo <= 1e-15 {
            return t;
        }
        if positive(gt) == positive(glo) {
            lo = t;
            glo = gt;
            if side == -1 {
                ghi *= 0.5;
            }
            side = -1;
        } else {
            hi = t;
            ghi = gt;
            if side == 1 {
                glo *= 0.5;
            }
            side = 1;
        }
    }
    0.5 * (lo + hi)
}

/// The pieces a triangle is split into when the edges `k` with `cut[k]`
/// carry a crossing inside them (section 5.2). Corners are named 0, 1, 2 and
/// the crossing on edge k (corner k → k + 1) is 3 + k; `pos` holds the six
/// positions. One crossing splits the triangle in two towards the opposite
/// corner; two cut off the triangle at their shared corner and leave a
/// quadrilateral, split along its shorter diagonal. Orientation is kept.
pub fn pieces(cut: [bool; 3], pos: &[Vector3<f64>; 6]) -> ([[usize; 3]; 3], usize) {
    let n = cut.iter().filter(|&&c| c).count();
    let mut out = [[0, 1, 2]; 3];
    match n {
        1 => {
            let k = (0..3).position(|k| cut[k]).unwrap_or(0);
            let (a, b, o) = (k, (k + 1) % 3, (k + 2) % 3);
            out[0] = [a, 3 + k, o];
            out[1] = [3 + k, b, o];
            (out, 2)
        }
        2 => {
            // The lone corner is the one both cut edges touch: edges k and
            // k + 2 meet at corner k.
            let k = (0..3).find(|&k| cut[k] && cut[(k + 2) % 3]).unwrap_or(0);
            let (b, c) = ((k + 1) % 3, (k + 2) % 3);
            let (p, q) = (3 + k, 3 + c);
            out[0] = [k, p, q];
            if (pos[p] - pos[c]).norm() <= (pos[b] - pos[q]).norm() {
                out[1] = [p, b, c];
                out[2] = [p, c, q];
            } else {
                out[1] = [p, b, q];
                out[2] = [b, c, q];
            }
            (out, 3)
        }
        _ => (out, 1),
    }
}

/// The share by which an angle may fall short of the guard and still
/// pass: a piece that keeps its parent's smallest corner computes that
/// angle again from other vertices, equal up to rounding. Without it the
/// tie falls either way with the input's last bits (the same part written
/// in m and in mm was cut differently at a 20° guard, which most scan
/// triangles are under).
const ANGLE_ROUNDING: f64 = 1e-9;

/// Smallest inner angle of a triangle.
pub fn min_angle(a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> f64 {
    angle_between(&(b - a), &(c - a))
        .min(angle_between(&(c - b), &(a - b)))
        .min(angle_between(&(a - c), &(b - c)))
}

impl LevelSet {
    /// Crossings of g = 0 on every edge, snapped as the module docs say:
    /// within `snap` (a fraction of the edge's length) of a vertex, and where
    /// a split would create an angle below `min_angle` (radians) that its
    /// triangle did not have. A vertex with |g| ≤ `on_surface` is on S to
    /// rounding and counts as exactly on it.
    pub fn new(
        mesh: &Mesh,
        topo: &Topology,
        local: &[[f64; 2]],
        curve: &Curve,
        snap: f64,
        min_angle_rad: f64,
        on_surface: f64,
    ) -> Self {
        let mut g = level_values(local, curve);
        for x in &mut g {
            if x.abs() <= on_surface {
                *x = 0.0;
            }
        }
        let t: Vec<f64> = topo
            .edges
            .par_iter()
            .map(|&[a, b]| {
                let (ga, gb) = (g[a as usize], g[b as usize]);
                if positive(ga) == positive(gb) || ga == 0.0 || gb == 0.0 {
                    f64::NAN
                } else {
                    edge_root(curve, local[a as usize], local[b as usize], ga, gb)
                }
            })
            .collect();
        let mut level = Self {
            g: std::mem::take(&mut g),
            t,
            snapped: Vec::new(),
        };
        // Snap by distance along the edge.
        for e in 0..topo.edges.len() {
            let t = level.t[e];
            if t.is_nan() || t.min(1.0 - t) >= snap {
                continue;
            }
            let [a, b] = topo.edges[e];
            level.snap(topo, if t < 0.5 { a } else { b });
        }
        // Snap where a split would make a sliver, until none would.
        let mut faces: Vec<u32> = (0..mesh.triangles.len() as u32)
            .filter(|&f| level.has_interior_crossing(topo, f))
            .collect();
        while !faces.is_empty() {
            let mut touched = Vec::new();
            for &f in &faces {
                if !level.has_interior_crossing(topo, f) {
                    continue;
                }
                if let Some(v) = level.sliver_snap(mesh, topo, f, min_angle_rad) {
                    level.snap(topo, v);
                    touched.extend_from_slice(topo.vertex_faces.row(v as usize));
                }
            }
            touched.sort_unstable();
            touched.dedup();
            touched.retain(|&f| level.has_interior_crossing(topo, f));
            faces = touched;
        }
        level.snapped.sort_unstable();
        level
    }

    /// Puts vertex `v` on S: its crossings move to the vertex.
    fn snap(&mut self, topo: &Topology, v: u32) {
        if self.g[v as usize] == 0.0 {
            return;
        }
        self.g[v as usize] = 0.0;
        self.snapped.push(v);
        for &f in topo.vertex_faces.row(v as usize) {
            for h in 3 * f..3 * f + 3 {
                let e = topo.half_edge_edge[h as usize] as usize;
                let [a, b] = topo.edges[e];
                if a == v || b == v {
                    self.t[e] = f64::NAN;
                }
            }
        }
    }

    #[inline]
    fn crossed(&self, topo: &Topology, e: usize) -> bool {
        let [a, b] = topo.edges[e];
        positive(self.g[a as usize]) != positive(self.g[b as usize])
    }

    fn has_interior_crossing(&self, topo: &Topology, f: u32) -> bool {
        (0..3).any(|k| !self.t[topo.half_edge_edge[(3 * f + k) as usize] as usize].is_nan())
    }

    /// The crossing parameter on half-edge `h`, measured from its tail.
    fn half_edge_t(&self, mesh: &Mesh, topo: &Topology, h: u32) -> f64 {
        let e = topo.half_edge_edge[h as usize] as usize;
        let t = self.t[e];
        let tail = mesh.triangles[face_of(h) as usize][(h % 3) as usize];
        if topo.edges[e][0] == tail { t } else { 1.0 - t }
    }

    /// Corner positions and crossings of face `f`, as [`pieces`] wants them.
    fn face_layout(&self, mesh: &Mesh, topo: &Topology, f: u32) -> ([bool; 3], [Vector3<f64>; 6]) {
        let c = mesh.corners(f as usize).map(Vector3::from);
        let mut pos = [c[0], c[1], c[2], c[0], c[1], c[2]];
        let mut cut = [false; 3];
        for k in 0..3 {
            let t = self.half_edge_t(mesh, topo, 3 * f + k as u32);
            if !t.is_nan() {
                cut[k] = true;
                pos[3 + k] = c[k] + (c[(k + 1) % 3] - c[k]) * t;
            }
        }
        (cut, pos)
    }

    /// If splitting face `f` makes an angle under `min(min_angle, the face's
    /// own smallest angle)`, the vertex to snap: the nearer end of the
    /// crossing closest to an end.
    fn sliver_snap(&self, mesh: &Mesh, topo: &Topology, f: u32, min_angle_rad: f64) -> Option<u32> {
        let (cut, pos) = self.face_layout(mesh, topo, f);
        let limit =
            min_angle_rad.min(min_angle(&pos[0], &pos[1], &pos[2])) * (1.0 - ANGLE_ROUNDING);
        let (tris, n) = pieces(cut, &pos);
        let ok = tris[..n]
            .iter()
            .all(|t| min_angle(&pos[t[0]], &pos[t[1]], &pos[t[2]]) >= limit);
        if ok {
            return None;
        }
        let tri = mesh.triangles[f as usize];
        (0..3)
            .filter(|&k| cut[k])
            .map(|k| {
                let t = self.half_edge_t(mesh, topo, 3 * f + k as u32);
                let v = if t < 0.5 { tri[k] } else { tri[(k + 1) % 3] };
                (t.min(1.0 - t), v)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
            .map(|(_, v)| v)
    }

    /// The cut point of crossed edge `e`.
    fn point(&self, topo: &Topology, e: u32) -> CutPoint {
        let t = self.t[e as usize];
        if !t.is_nan() {
            return CutPoint::Edge { edge: e, t };
        }
        // Crossed at a vertex: the end with g = 0 (the positive end).
        let [a, b] = topo.edges[e as usize];
        if self.g[a as usize] == 0.0 {
            CutPoint::Vertex(a)
        } else {
            CutPoint::Vertex(b)
        }
    }

    /// The other crossed half-edge of the face of `h`.
    fn exit(&self, topo: &Topology, h: u32) -> u32 {
        let (h1, h2) = (next(h), next(next(h)));
        if self.crossed(topo, topo.half_edge_edge[h1 as usize] as usize) {
            h1
        } else {
            h2
        }
    }

    /// All strands of S ∩ M (Algorithm 1): first every line from a crossed
    /// boundary edge to another, then the closed loops left.
    pub fn strands(&self, topo: &Topology) -> Vec<Strand> {
        let nh = topo.twin.len();
        let mut visited = vec![false; nh];
        let mut out = Vec::new();
        let crossed_h = |h: usize| self.crossed(topo, topo.half_edge_edge[h] as usize);
        for start in 0..nh {
            if topo.twin[start] != NONE || visited[start] || !crossed_h(start) {
                continue;
            }
            out.push(self.walk(topo, start as u32, &mut visited));
        }
        for start in 0..nh {
            if visited[start] || !crossed_h(start) {
                continue;
            }
            out.push(self.walk(topo, start as u32, &mut visited));
        }
        out
    }

    /// Walks from half-edge `start` into its face and on until a boundary
    /// edge or `start` again.
    fn walk(&self, topo: &Topology, start: u32, visited: &mut [bool]) -> Strand {
        let mut edges = vec![topo.half_edge_edge[start as usize]];
        let mut h = start;
        let mut closed = false;
        visited[h as usize] = true;
        loop {
            let x = self.exit(topo, h);
            visited[x as usize] = true;
            let t = topo.twin[x as usize];
            if t == start {
                closed = true;
                break;
            }
            edges.push(topo.half_edge_edge[x as usize]);
            if t == NONE || visited[t as usize] {
                break;
            }
            visited[t as usize] = true;
            h = t;
        }
        let mut points: Vec<CutPoint> = Vec::with_capacity(edges.len());
        for &e in &edges {
            let p = self.point(topo, e);
            if points.last() != Some(&p) {
                points.push(p);
            }
        }
        if closed && points.len() > 1 && points.first() == points.last() {
            points.pop();
        }
        Strand { points, closed }
    }
}

/// Position of a cut point on `mesh`.
pub fn position(mesh: &Mesh, topo: &Topology, p: CutPoint) -> [f64; 3] {
    match p {
        CutPoint::Vertex(v) => mesh.positions[v as usize],
        CutPoint::Edge { edge, t } => {
            let [a, b] = topo.edges[edge as usize];
            let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
            [
                pa[0] + t * (pb[0] - pa[0]),
                pa[1] + t * (pb[1] - pa[1]),
                pa[2] + t * (pb[2] - pa[2]),
            ]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::tests::grid;

    /// A strand that passes vertex 3 twice loses the pocket between the
    /// visits (3 → 7 → e → 3), and keeps the rest in order.
    #[test]
    fn a_strand_loses_its_pockets() {
        let e = |edge| CutPoint::Edge { edge, t: 0.5 };
        let v = CutPoint::Vertex;
        let s = Strand {
            points: vec![e(0), v(3), v(7), e(9), v(3), e(4), v(5)],
            closed: false,
        };
        let t = s.without_pockets();
        assert_eq!(t.points, vec![e(0), v(3), e(4), v(5)]);
        assert!(!t.closed);
        // nothing to drop: unchanged
        assert_eq!(t.without_pockets().points, t.points);
    }

    /// A curve y' = f(x') through the given points (x', y').
    fn curve(pts: &[[f64; 2]], degree: usize) -> Curve {
        Curve::fit(pts, degree).unwrap()
    }

    fn xy(m: &Mesh) -> Vec<[f64; 2]> {
        m.positions.iter().map(|p| [p[0], p[1]]).collect()
    }

    #[test]
    fn straight_line_across_a_grid_is_one_strand_with_exact_crossings() {
        // y = 2.3 crosses a 6 × 5 grid of unit squares from x = 0 to x = 6.
        let m = grid(6, 5);
        let t = Topology::build(&m);
        let c = curve(&[[0.0, 2.3], [6.0, 2.3]], 1);
        let l = LevelSet::new(&m, &t, &xy(&m), &c, 0.05, 0.0, 0.0);
        assert!(l.snapped.is_empty());
        let s = l.strands(&t);
        assert_eq!(s.len(), 1);
        assert!(!s[0].closed);
        // Seven vertical edges and six diagonals are crossed.
        assert_eq!(s[0].points.len(), 13);
        for &p in &s[0].points {
            assert!(matches!(p, CutPoint::Edge { .. }));
            assert!((position(&m, &t, p)[1] - 2.3).abs() < 1e-12);
        }
        // It runs from boundary to boundary: x = 0 to x = 6.
        let xs = [
            position(&m, &t, s[0].points[0])[0],
            position(&m, &t, *s[0].points.last().unwrap())[0],
        ];
        assert!(xs.contains(&0.0) && xs.contains(&6.0));
    }

    #[test]
    fn root_is_on_the_curve_not_on_the_chord() {
        // f = 0.5 x² + 0.1 crosses the edge x = 1, y ∈ [0, 1] at y = 0.6,
        // and the diagonal y = x at x = 1 − √0.8, where the chord of g
        // between the ends would put it at 0.2.
        let c = curve(&[[0.0, 0.1], [1.0, 0.6], [2.0, 2.1]], 2);
        let t = edge_root(&c, [1.0, 0.0], [1.0, 1.0], c.eval(1.0), c.eval(1.0) - 1.0);
        assert!((t - 0.6).abs() < 1e-12);
        let x: f64 = 1.0 - (1.0f64 - 0.2).sqrt();
        let t = edge_root(&c, [0.0, 0.0], [1.0, 1.0], c.eval(0.0), c.eval(1.0) - 1.0);
        assert!((t - x).abs() < 1e-12, "{t} vs {x}");
    }

    #[test]
    fn crossings_near_vertices_snap() {
        // y = 2.02 passes 0.02 above the grid row y = 2: every crossing is
        // within 5 % of an edge's length from a vertex, so the cut runs
        // through the row's vertices exactly and along its edges.
        let m = grid(6, 5);
        let t = Topology::build(&m);
        let c = curve(&[[0.0, 2.02], [6.0, 2.02]], 1);
        let l = LevelSet::new(&m, &t, &xy(&m), &c, 0.05, 0.0, 0.0);
        assert_eq!(l.snapped.len(), 7);
        let s = l.strands(&t);
        assert_eq!(s.len(), 1);
        assert_eq!(s[0].points.len(), 7);
        for &p in &s[0].points {
            let CutPoint::Vertex(v) = p else {
                panic!("not snapped: {p:?}")
            };
            assert_eq!(m.positions[v as usize][1], 2.0);
        }
    }

    #[test]
    fn slivers_are_snapped_away() {
        // Without distance snapping (snap = 0) a line 0.02 off a row would
        // cut 1° slivers; the angle guard snaps them.
        let m = grid(6, 5);
        let t = Topology::build(&m);
        let c = curve(&[[0.0, 2.02], [6.0, 2.02]], 1);
        let guard = 10f64.to_radians();
        let l = LevelSet::new(&m, &t, &xy(&m), &c, 0.0, guard, 0.0);
        assert!(!l.snapped.is_empty());
        for f in 0..m.triangles.len() as u32 {
            let (cut, pos) = l.face_layout(&m, &t, f);
            let (tris, n) = pieces(cut, &pos);
            for tri in &tris[..n] {
                assert!(min_angle(&pos[tri[0]], &pos[tri[1]], &pos[tri[2]]) >= guard);
            }
        }
    }

    #[test]
    fn circle_on_a_closed_strip_of_grid_is_a_loop() {
        // A circle of radius 2.2 around (3, 3) on a 6 × 6 grid, as g = f − y
        // would not give: build g directly from a level set to test walking.
        let m = grid(6, 6);
        let t = Topology::build(&m);
        let c = curve(&[[0.0, 0.0], [1.0, 0.0]], 1);
        // Local coordinates chosen so g = r² − 2.2²-like sign pattern:
        // (x', y') = (0, d² − 4.84) gives g = −y'.
        let local: Vec<[f64; 2]> = m
            .positions
            .iter()
            .map(|p| [0.5, (p[0] - 3.0).powi(2) + (p[1] - 3.0).powi(2) - 4.84])
            .collect();
        let l = LevelSet::new(&m, &t, &local, &c, 0.0, 0.0, 0.0);
        let s = l.strands(&t);
        assert_eq!(s.len(), 1);
        assert!(s[0].closed);
        assert!(s[0].points.len() >= 8);
    }

    #[test]
    fn split_pieces_keep_area_and_orientation() {
        let pos = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(2.0, 0.0, 0.0),
            Vector3::new(0.0, 3.0, 0.0),
            Vector3::new(0.7, 0.0, 0.0),
            Vector3::new(1.0, 1.5, 0.0),
            Vector3::new(0.0, 2.1, 0.0),
        ];
        let area = |t: &[usize; 3]| 0.5 * (pos[t[1]] - pos[t[0]]).cross(&(pos[t[2]] - pos[t[0]])).z;
        for cut in [
            [true, false, false],
            [false, true, false],
            [false, false, true],
            [true, true, false],
            [false, true, true],
            [true, false, true],
        ] {
            let (tris, n) = pieces(cut, &pos);
            assert_eq!(n, 1 + cut.iter().filter(|&&c| c).count());
            let total: f64 = tris[..n].iter().map(area).sum();
            assert!((total - 3.0).abs() < 1e-12, "{cut:?}");
            assert!(tris[..n].iter().all(|t| area(t) > 0.0), "{cut:?}");
        }
    }
}
