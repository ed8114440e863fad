//! The rim term: the sides of seams and darts held to their 3D length
//! (issue 12 item 3).
//!
//! A seam's two sides are one 3D curve, flattened in two places (two
//! pieces, or the two lips of a dart or disk seam in one piece). Sewn,
//! butted or welded they must be as long as each other and as the curve,
//! but ARAP spreads a piece's curvature over every edge, the outline's
//! included: on mannequin-devil plain ARAP left seams up to 80 % off.
//!
//! Each side is a [`Chain`] of outline edges with one 3D length `L`; each
//! edge gets its share of `L` (its 3D length, scaled so the shares add up
//! to `L`), `r_e`. The term is `w Σ_e |d_e − t_e|²`, `d_e = u_a − u_b`, and
//! its local step projects each edge onto the vectors of its share's
//! length, `t_e = r_e d_e / |d_e|`: both sides then agree at every point
//! along the seam, so notches placed by 3D position meet.
//!
//! Measured against holding only each side's total (the local step
//! scaling a whole side to `L`): that let the cheapest edges take the
//! whole change, short edges at the seams' ends stretched up to 2.5×
//! (head: worst edge_max 1.49 against 0.61 held edge by edge, seams within
//! 0.4 % and 0.5 %). The free rim of the scan is not held: only seams need
//! it, and holding it too (tried first, inside every flattening) made ARAP
//! fold pieces it had not folded.
//! The term adds edge stencils to a Laplacian whose pattern already has
//! them, so ARAP's one factorisation and SLIM's symbolic analysis stay.

use super::frames::sub2;
use crate::geometry::dist3;

/// One side of a seam or dart: outline edges `(a, b)` (mesh vertices, `a →
/// b` as the outline runs) and the 3D length the side must have.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    pub edges: Vec<[u32; 2]>,
    pub length: f64,
}

/// The chains of one piece, flattened into edge arrays, with the term's
/// weight.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rim {
    edges: Vec<[u32; 2]>,
    /// Chain `c`'s edges are `edges[starts[c]..starts[c + 1]]`.
    starts: Vec<usize>,
    /// Per edge its share of its chain's length (its 3D length, scaled so
    /// a chain's shares add up to the chain's length).
    rest: Vec<f64>,
    /// Per edge, the factor on `weight` ([`Self::relative`]; 1 from
    /// [`Self::new`]).
    stiff: Vec<f64>,
    weight: f64,
}

impl Rim {
    /// No rim term: plain ARAP or SLIM.
    pub fn none() -> Self {
        Self::default()
    }

    /// The chains with a positive length and at least one edge, at
    /// `weight` (dimensionless, against the cotangent weights); each
    /// edge's share from its 3D length in `positions`.
    pub fn new(chains: &[Chain], weight: f64, positions: &[[f64; 3]]) -> Self {
        let mut rim = Self {
            starts: vec![0],
            weight,
            ..Self::default()
        };
        for c in chains
            .iter()
            .filter(|c| !c.edges.is_empty() && c.length > 0.0 && c.length.is_finite())
        {
            rim.edges.extend_from_slice(&c.edges);
            let start = rim.rest.len();
            rim.rest.extend(
                c.edges
                    .iter()
                    .map(|&[a, b]| dist3(positions[a as usize], positions[b as usize])),
            );
            let shares = &mut rim.rest[start..];
            let scale = c.length / shares.iter().sum::<f64>().max(f64::MIN_POSITIVE);
            shares.iter_mut().for_each(|r| *r *= scale);
            rim.starts.push(rim.edges.len());
        }
        rim.stiff = vec![1.0; rim.rest.len()];
        rim
    }

    /// [`Self::new`] with each edge's weight raised by the square of the
    /// mean share over its own, at most 100× (a sliver's edge would make
    /// the system stiff): the term then weighs every edge's relative
    /// error, not its absolute one, so short outline edges are no cheaper
    /// to stretch than long ones. On head subdivided three times (186,752
    /// triangles) the hold with the absolute term left short rim edges
    /// 1.9× their length; with this one its worst piece went 0.92 → 0.53
    /// ([`super::hold_seams`] tries both).
    pub fn relative(chains: &[Chain], weight: f64, positions: &[[f64; 3]]) -> Self {
        let mut rim = Self::new(chains, weight, positions);
        let mean = rim.rest.iter().sum::<f64>() / rim.rest.len().max(1) as f64;
        rim.stiff = rim
            .rest
            .iter()
            .map(|&r| {
                if r > 0.0 {
                    (mean / r).powi(2).clamp(1.0, 100.0)
                } else {
                    1.0
                }
            })
            .collect();
        rim
    }

    /// Whether there is no term at all (no chain, or weight 0).
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty() || self.weight <= 0.0
    }

    /// The same chains at `factor` times the weight.
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            weight: self.weight * factor,
            ..self.clone()
        }
    }

    /// The same term aimed past where a solve left each side, so that the
    /// next solve lands on the lengths: chain `c`'s shares divided by
    /// `1 + m_c`, its mismatch at `uv` against `truth` (the term at the
    /// chains' 3D lengths). A penalty of finite weight stops short of its
    /// targets wherever the rest of the energy pulls back; moving the
    /// targets by what each side missed (the multiplier update of an
    /// augmented Lagrangian) closes that gap without raising the weight,
    /// whose price in `edge_max` [`super::hold_seams`] bounds.
    pub fn aimed_past(&self, truth: &Rim, uv: &[[f64; 2]]) -> Self {
        let mut aimed = self.clone();
        for (c, m) in truth.mismatches(uv).into_iter().enumerate() {
            let factor = 1.0 / (1.0 + m);
            if factor.is_finite() && factor > 0.0 {
                aimed.rest[self.starts[c]..self.starts[c + 1]]
                    .iter_mut()
                    .for_each(|r| *r *= factor);
            }
        }
        aimed
    }

    /// Edges of all chains: the stencils `(a, b, w)` a Laplacian adds.
    pub fn stencils(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        let w = self.weight;
        self.edges
            .iter()
            .zip(&self.stiff)
            .filter(move |_| w > 0.0)
            .map(move |(&[a, b], &k)| (a as usize, b as usize, w * k))
    }

    /// Scratch for [`Self::local_step`]: one target per edge.
    pub fn targets(&self) -> Vec<[f64; 2]> {
        vec![[0.0; 2]; self.edges.len()]
    }

    /// Edge `e`'s vector at `uv`, its length, and its share.
    #[inline]
    fn edge(&self, e: usize, uv: &[[f64; 2]]) -> ([f64; 2], f64, f64) {
        let [a, b] = self.edges[e];
        let d = sub2(uv[a as usize], uv[b as usize]);
        (d, (d[0] * d[0] + d[1] * d[1]).sqrt(), self.rest[e])
    }

    /// The term's energy at `uv`: `w Σ_e (|d_e| − r_e)²`.
    pub fn energy(&self, uv: &[[f64; 2]]) -> f64 {
        if self.is_empty() {
            return 0.0;
        }
        let e: f64 = (0..self.edges.len())
            .map(|e| {
                let (_, l, r) = self.edge(e, uv);
                self.stiff[e] * (l - r).powi(2)
            })
            .sum();
        self.weight * e
    }

    /// The local step: every edge's target, its current direction at its
    /// share's length, into `targets`; returns the term's energy at `uv`.
    /// A collapsed edge keeps its last target.
    pub fn local_step(&self, uv: &[[f64; 2]], targets: &mut [[f64; 2]]) -> f64 {
        if self.is_empty() {
            return 0.0;
        }
        let mut energy = 0.0;
        for (e, t) in targets.iter_mut().enumerate() {
            let (d, l, r) = self.edge(e, uv);
            if l > 0.0 {
                *t = [r * d[0] / l, r * d[1] / l];
            }
            energy += self.stiff[e] * (l - r).powi(2);
        }
        self.weight * energy
    }

    /// Adds the term's right-hand side, `w t_e` at `a` and `−w t_e` at `b`,
    /// through `add(vertex, dimension, value)`.
    pub fn add_rhs(&self, targets: &[[f64; 2]], mut add: impl FnMut(usize, usize, f64)) {
        if self.is_empty() {
            return;
        }
        for ((&[a, b], t), &k) in self.edges.iter().zip(targets).zip(&self.stiff) {
            for (d, &td) in t.iter().enumerate() {
                add(a as usize, d, self.weight * k * td);
                add(b as usize, d, -self.weight * k * td);
            }
        }
    }

    /// Each chain's 2D length at `uv` over its 3D length, minus one: the
    /// relative mismatch of every side.
    pub fn mismatches(&self, uv: &[[f64; 2]]) -> Vec<f64> {
        self.starts
            .windows(2)
            .map(|w| {
                let (l2, l3) = (w[0]..w[1]).fold((0.0, 0.0), |(l2, l3), e| {
                    let (_, l, r) = self.edge(e, uv);
                    (l2 + l, l3 + r)
                });
                l2 / l3 - 1.0
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight side of edges 1, 1 and 2 (3D), laid out twice as long,
    /// held to length 2: the shares are ½, ½ and 1, the targets those
    /// lengths along the edges, the energy w Σ (|d| − r)².
    #[test]
    fn the_local_step_gives_each_edge_its_share_of_the_side() {
        let positions = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [4.0, 0.0, 0.0],
        ];
        let uv = [[0.0, 0.0], [2.0, 0.0], [4.0, 0.0], [8.0, 0.0]];
        let side = Chain {
            edges: vec![[1, 0], [2, 1], [3, 2]],
            length: 2.0,
        };
        let rim = Rim::new(std::slice::from_ref(&side), 10.0, &positions);
        let mut t = rim.targets();
        let e = rim.local_step(&uv, &mut t);
        assert_eq!(t, vec![[0.5, 0.0], [0.5, 0.0], [1.0, 0.0]]);
        let expected = 10.0 * (1.5f64.powi(2) * 2.0 + 3.0f64.powi(2));
        assert!((e - expected).abs() < 1e-12, "{e} against {expected}");
        assert_eq!(rim.energy(&uv), e);
        assert!((rim.mismatches(&uv)[0] - 3.0).abs() < 1e-15);
        // laid out at its shares, the term is zero
        let at_length = [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert_eq!(rim.local_step(&at_length, &mut t), 0.0);
        assert_eq!(rim.mismatches(&at_length), vec![0.0]);
    }

    /// Two sides, one laid out 10 % long and one 20 % short: aimed past,
    /// the first's shares shrink by 1/1.1 and the second's grow by 1/0.8,
    /// so a layout at the aimed shares is off by the opposite amounts; and
    /// at the lengths already, the aim does not move.
    #[test]
    fn aiming_past_moves_each_sides_shares_by_what_it_missed() {
        let positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [3.0, 0.0, 0.0]];
        let sides = [
            Chain {
                edges: vec![[0, 1]],
                length: 1.0,
            },
            Chain {
                edges: vec![[1, 2]],
                length: 2.0,
            },
        ];
        let truth = Rim::new(&sides, 10.0, &positions);
        let uv = [[0.0, 0.0], [1.1, 0.0], [2.7, 0.0]];
        let m = truth.mismatches(&uv);
        assert!(
            (m[0] - 0.1).abs() < 1e-12 && (m[1] + 0.2).abs() < 1e-12,
            "{m:?}"
        );
        let aimed = truth.scaled(3.0).aimed_past(&truth, &uv);
        assert_eq!(aimed.weight, 30.0);
        let expected = [1.0 / 1.1, 2.0 / 0.8];
        for (r, e) in aimed.rest.iter().zip(expected) {
            assert!((r - e).abs() < 1e-12, "{r} against {e}");
        }
        let at_aim = [
            [0.0, 0.0],
            [expected[0], 0.0],
            [expected[0] + expected[1], 0.0],
        ];
        let off = truth.mismatches(&at_aim);
        assert!((off[0] - (1.0 / 1.1 - 1.0)).abs() < 1e-12, "{off:?}");
        assert!((off[1] - (1.0 / 0.8 - 1.0)).abs() < 1e-12, "{off:?}");
        let at_length = [[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]];
        assert_eq!(truth.aimed_past(&truth, &at_length).rest, truth.rest);
    }

    /// A straight side of edges 0.2, 0.4 and 1.2 (3D; mean share 0.6),
    /// each laid out 10 % long. The absolute term costs each edge
    /// w (0.1 r)², so the short ones are cheapest to stretch; the relative
    /// term costs an edge under the mean share w (0.1 · 0.6)², the same
    /// for both short ones, and the long one as before; its stencils carry
    /// those weights (w · 9, w · 2.25, w), and its targets are the same.
    #[test]
    fn the_relative_term_costs_short_edges_their_relative_error() {
        let positions = [
            [0.0, 0.0, 0.0],
            [0.2, 0.0, 0.0],
            [0.6, 0.0, 0.0],
            [1.8, 0.0, 0.0],
        ];
        let uv = [[0.0, 0.0], [0.22, 0.0], [0.66, 0.0], [1.98, 0.0]];
        let side = Chain {
            edges: vec![[0, 1], [1, 2], [2, 3]],
            length: 1.8,
        };
        let (plain, relative) = (
            Rim::new(std::slice::from_ref(&side), 2.0, &positions),
            Rim::relative(std::slice::from_ref(&side), 2.0, &positions),
        );
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12 * b.abs().max(1.0);
        let expected = 2.0 * (0.02f64.powi(2) + 0.04f64.powi(2) + 0.12f64.powi(2));
        assert!(close(plain.energy(&uv), expected), "{}", plain.energy(&uv));
        let expected = 2.0 * (2.0 * 0.06f64.powi(2) + 0.12f64.powi(2));
        assert!(
            close(relative.energy(&uv), expected),
            "{} against {expected}",
            relative.energy(&uv)
        );
        let weights: Vec<f64> = relative.stencils().map(|(_, _, w)| w).collect();
        for (w, e) in weights.iter().zip([18.0, 4.5, 2.0]) {
            assert!(close(*w, e), "{weights:?}");
        }
        let (mut a, mut b) = (plain.targets(), relative.targets());
        plain.local_step(&uv, &mut a);
        relative.local_step(&uv, &mut b);
        assert_eq!(a, b);
    }

    #[test]
    fn empty_or_zero_length_chains_add_nothing() {
        let positions = [[0.0; 3], [1.0, 0.0, 0.0]];
        let chains = [
            Chain {
                edges: vec![],
                length: 1.0,
            },
            Chain {
                edges: vec![[0, 1]],
                length: 0.0,
            },
        ];
        let rim = Rim::new(&chains, 10.0, &positions);
        assert!(rim.is_empty());
        assert_eq!(rim.stencils().count(), 0);
        let one = [Chain {
            edges: vec![[0, 1]],
            length: 1.0,
        }];
        assert!(Rim::new(&one, 0.0, &positions).is_empty());
        assert!(!Rim::new(&one, 1.0, &positions).is_empty());
    }
}
