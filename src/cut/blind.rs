//! The feature-blind baseline (issue 17's control, not the paper): a piece
//! split in two by 2-means on where its vertices are and which way they
//! face, ignoring concavity, curvature and flattenability. Splitting the
//! largest piece again and again gives any number of segments made by the
//! same cutting code as the paper's, so an evaluation can tell what the
//! paper's features add.
use nalgebra::Vector3;

use crate::geometry::Geometry;
use crate::mesh::Mesh;
use crate::topology::Topology;

/// Weight of the unit normal against the position scaled to the piece's
/// bounding-box diagonal: 0.5 lets a tube be split around as well as along.
const NORMAL_WEIGHT: f64 = 0.5;

/// Lloyd iterations of the 2-means: it settles in a handful on a piece.
const ITERATIONS: usize = 12;

/// Per vertex, `|x − c₁|² − |x − c₂|²` for the 2-means centres c₁, c₂ of
/// the vertices' features x = (p / diagonal, w·n): the piece splits along
/// the level 0 of it. `None` for a piece of fewer than two vertices.
pub fn two_means(mesh: &Mesh, topo: &Topology) -> Option<Vec<f64>> {
    let n = mesh.vertex_count();
    if n < 2 {
        return None;
    }
    let geo = Geometry::compute(mesh, topo);
    let (lo, hi) = mesh.positions.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), p| {
            let p = Vector3::from(*p);
            (lo.inf(&p), hi.sup(&p))
        },
    );
    let scale = 1.0 / (hi - lo).norm().max(f64::MIN_POSITIVE);
    let x: Vec<[f64; 6]> = (0..n)
        .map(|v| {
            let p = Vector3::from(mesh.positions[v]) * scale;
            let q = geo.vertex_normal[v] * NORMAL_WEIGHT;
            [p.x, p.y, p.z, q.x, q.y, q.z]
        })
        .collect();
    let d2 =
        |a: &[f64; 6], b: &[f64; 6]| a.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum::<f64>();
    // farthest-point start: the vertex farthest from the mean, then the
    // one farthest from it
    let mut mean = [0.0; 6];
    x.iter()
        .for_each(|p| (0..6).for_each(|k| mean[k] += p[k] / n as f64));
    let far = |from: &[f64; 6]| {
        (0..n)
            .max_by(|&a, &b| d2(&x[a], from).total_cmp(&d2(&x[b], from)))
            .unwrap_or(0)
    };
    let a = far(&mean);
    let mut c = [x[a], x[far(&x[a])]];
    for _ in 0..ITERATIONS {
        let mut sum = [[0.0; 6]; 2];
        let mut count = [0usize; 2];
        for p in &x {
            let k = usize::from(d2(p, &c[1]) < d2(p, &c[0]));
            (0..6).for_each(|j| sum[k][j] += p[j]);
            count[k] += 1;
        }
        if count.contains(&0) {
            break;
        }
        for k in 0..2 {
            c[k] = sum[k].map(|s| s / count[k] as f64);
        }
    }
    Some(x.iter().map(|p| d2(p, &c[0]) - d2(p, &c[1])).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::tests::grid;

    /// A flat strip twice as long as wide splits across its length, at
    /// its middle.
    #[test]
    fn a_strip_splits_across_its_middle() {
        let m = grid(20, 10);
        let topo = Topology::build(&m);
        let phi = two_means(&m, &topo).unwrap();
        let xs: Vec<f64> = m.positions.iter().map(|p| p[0]).collect();
        for (x, f) in xs.iter().zip(&phi) {
            if (x - 10.0).abs() > 1.5 {
                // one side negative, the other positive
                assert_eq!(*f < 0.0, (*x < 10.0) == (phi[0] < 0.0), "x {x}: {f}");
            }
        }
    }
}
