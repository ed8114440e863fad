//! The cutting curve y' = f(x') in the plane P: eqs. (20), (21).
//!
//! Eq. (20) is a polynomial of degree n fitted to the projected feature
//! vertices by least squares (eq. 21). Three things the paper leaves out make
//! it usable on scans (NOTES.md decision 10):
//! - conditioning: x' is normalised to u = (x' − c)/s ∈ [−1, 1] over the
//!   cluster before the Vandermonde system is solved (by SVD), so the fit
//!   does not depend on where the model sits in space;
//! - robustness: gross outliers (stray feature vertices) are down-weighted by
//!   iteratively reweighted least squares with Tukey's biweight on residuals
//!   scaled by their median absolute deviation;
//! - extension: the cut must run on from the cluster to the boundary, and a
//!   cubic extrapolated past its data swings away, so outside [−1, 1] the
//!   curve continues along its end tangent (a C¹ linear extension).
use nalgebra::{DMatrix, DVector};

/// Tukey biweight tuning constant (95 % efficiency under Gaussian noise).
const TUKEY_C: f64 = 4.685;
/// Reweighting rounds; the weights settle in a handful.
const IRLS_ROUNDS: usize = 20;

/// A fitted curve y' = f(x'), eq. (20), with its normalisation and the
/// C¹ linear extension outside the fitted range.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Curve {
    /// Coefficients b₀..b_n of f in the normalised variable u:
    /// f = Σ b_k u^k (eq. 20's a_{n+1−k} after the change of variable).
    pub coeffs: Vec<f64>,
    /// c: x' of the middle of the cluster's range.
    pub x_center: f64,
    /// s: half the cluster's x' range (u = (x' − c)/s).
    pub x_scale: f64,
}

impl Curve {
    /// Fits eq. (20) of degree at most `degree` to the points `(x', y')` by
    /// robust least squares (eq. 21). The degree drops to what the points can
    /// determine (distinct x' values − 1). `None` for no points or non-finite
    /// input.
    pub fn fit(points: &[[f64; 2]], degree: usize) -> Option<Self> {
        if points.is_empty() || points.iter().flatten().any(|v| !v.is_finite()) {
            return None;
        }
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[0]), hi.max(p[0]))
            });
        let x_center = 0.5 * (lo + hi);
        let x_scale = 0.5 * (hi - lo);
        let mut xs: Vec<f64> = points.iter().map(|p| p[0]).collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * x_scale.max(f64::MIN_POSITIVE));
        let degree = degree.min(xs.len() - 1);
        if x_scale <= 0.0 || degree == 0 {
            let mut ys: Vec<f64> = points.iter().map(|p| p[1]).collect();
            return Some(Self {
                coeffs: vec![median(&mut ys)],
                x_center,
                x_scale: x_scale.max(1.0),
            });
        }
        let u: Vec<f64> = points.iter().map(|p| (p[0] - x_center) / x_scale).collect();
        let y: Vec<f64> = points.iter().map(|p| p[1]).collect();
        let mut w = vec![1.0; points.len()];
        let mut coeffs = weighted_fit(&u, &y, &w, degree)?;
        let mut resid = vec![0.0; points.len()];
        for _ in 0..IRLS_ROUNDS {
            let fit = Self {
                coeffs: coeffs.clone(),
                x_center,
                x_scale,
            };
            for (r, (&ui, &yi)) in resid.iter_mut().zip(u.iter().zip(&y)) {
                *r = (yi - fit.poly(ui)).abs();
            }
            let mut abs = resid.clone();
            let scale = 1.4826 * median(&mut abs);
            if scale <= 1e-12 * (x_scale + coeffs[0].abs()) {
                break;
            }
            let c = TUKEY_C * scale;
            let mut changed = false;
            for (wi, &r) in w.iter_mut().zip(&resid) {
                let t = (r / c).min(1.0);
                let nw = (1.0 - t * t).powi(2);
                changed |= (nw - *wi).abs() > 1e-9;
                *wi = nw;
            }
            if !changed {
                break;
            }
            coeffs = weighted_fit(&u, &y, &w, degree)?;
        }
        Some(Self {
            coeffs,
            x_center,
            x_scale,
        })
    }

    /// The polynomial of eq. (20) in the normalised variable, by Horner.
    #[inline]
    fn poly(&self, u: f64) -> f64 {
        self.coeffs.iter().rev().fold(0.0, |acc, &b| acc * u + b)
    }

    /// d/du of [`Self::poly`].
    #[inline]
    fn poly_slope(&self, u: f64) -> f64 {
        self.coeffs
            .iter()
            .enumerate()
            .skip(1)
            .rev()
            .fold(0.0, |acc, (k, &b)| acc * u + k as f64 * b)
    }

    /// f(x'): eq. (20) inside the fitted range, its end tangent outside.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        let u = (x - self.x_center) / self.x_scale;
        if u > 1.0 {
            self.poly(1.0) + self.poly_slope(1.0) * (u - 1.0)
        } else if u < -1.0 {
            self.poly(-1.0) + self.poly_slope(-1.0) * (u + 1.0)
        } else {
            self.poly(u)
        }
    }
}

/// Weighted least squares in the monomial basis of u ∈ [−1, 1], solved by
/// SVD (eq. 21 with weights).
fn weighted_fit(u: &[f64], y: &[f64], w: &[f64], degree: usize) -> Option<Vec<f64>> {
    let n = u.len();
    let mut a = DMatrix::zeros(n, degree + 1);
    let mut b = DVector::zeros(n);
    for i in 0..n {
        let sw = w[i].sqrt();
        let mut pk = sw;
        for k in 0..=degree {
            a[(i, k)] = pk;
            pk *= u[i];
        }
        b[i] = sw * y[i];
    }
    let sol = a.svd(true, true).solve(&b, 1e-12).ok()?;
    let c: Vec<f64> = sol.iter().copied().collect();
    c.iter().all(|v| v.is_finite()).then_some(c)
}

/// Median by selection; reorders `v`. 0 for an empty slice.
fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mid = v.len() / 2;
    let (_, m, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
    *m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cubic(x: f64) -> f64 {
        0.5 - 0.2 * x + 0.03 * x * x + 0.004 * x * x * x
    }

    #[test]
    fn exact_cubic_is_recovered_far_from_the_origin() {
        // Large offsets in x' would wreck a raw Vandermonde solve.
        let off = 1.0e6;
        let pts: Vec<[f64; 2]> = (0..40)
            .map(|i| {
                let x = -10.0 + 0.5 * i as f64;
                [x + off, cubic(x)]
            })
            .collect();
        let c = Curve::fit(&pts, 3).unwrap();
        for i in 0..=19 {
            let x = -9.5 + i as f64;
            assert!((c.eval(x + off) - cubic(x)).abs() < 1e-6, "at {x}");
        }
    }

    #[test]
    fn outliers_are_rejected() {
        let mut pts: Vec<[f64; 2]> = (0..50)
            .map(|i| {
                let x = i as f64 * 0.2;
                [x, 2.0 * x - 1.0]
            })
            .collect();
        // A few stray feature vertices far off the line.
        for (i, dy) in [(5, 8.0), (17, -6.0), (30, 9.0), (41, 7.0)] {
            pts[i][1] += dy;
        }
        let c = Curve::fit(&pts, 1).unwrap();
        for x in [0.0, 3.0, 9.8] {
            assert!((c.eval(x) - (2.0 * x - 1.0)).abs() < 1e-9, "at {x}");
        }
        // Plain least squares would be pulled off by about 0.36 on average.
        let plain = weighted_fit(
            &pts.iter().map(|p| (p[0] - 4.9) / 4.9).collect::<Vec<_>>(),
            &pts.iter().map(|p| p[1]).collect::<Vec<_>>(),
            &[1.0; 50],
            1,
        )
        .unwrap();
        assert!((plain[0] - (2.0 * 4.9 - 1.0)).abs() > 0.1);
    }

    #[test]
    fn extension_outside_the_range_is_the_end_tangent() {
        let pts: Vec<[f64; 2]> = (0..=20)
            .map(|i| {
                let x = i as f64 * 0.1;
                [x, x * x * x]
            })
            .collect();
        let c = Curve::fit(&pts, 3).unwrap();
        // At x' = 2 (the end) f = 8 and f' = 12: beyond it the line 8 + 12 (x − 2).
        for x in [2.5, 4.0, 10.0] {
            assert!(
                (c.eval(x) - (8.0 + 12.0 * (x - 2.0))).abs() < 1e-8,
                "at {x}"
            );
        }
        // Before the start (f = 0, f' = 0): flat.
        assert!(c.eval(-3.0).abs() < 1e-8);
        // C¹ across the join.
        let h = 1e-6;
        let left = (c.eval(2.0) - c.eval(2.0 - h)) / h;
        let right = (c.eval(2.0 + h) - c.eval(2.0)) / h;
        assert!((left - right).abs() < 1e-4);
    }

    #[test]
    fn degree_drops_to_what_the_points_determine() {
        let c = Curve::fit(&[[0.0, 1.0], [1.0, 3.0]], 3).unwrap();
        assert_eq!(c.coeffs.len(), 2);
        assert!((c.eval(0.5) - 2.0).abs() < 1e-12);
        let c = Curve::fit(&[[1.0, 1.0], [1.0, 3.0], [1.0, 2.0]], 3).unwrap();
        assert_eq!(c.coeffs, vec![2.0]);
        assert!(Curve::fit(&[], 3).is_none());
        assert!(Curve::fit(&[[f64::NAN, 0.0]], 3).is_none());
    }
}
