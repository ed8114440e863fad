//! The stretch colour scale shared by the SVG and PNG exports, tied to the
//! job's target: a triangle's stretch `max(σ1, 1/σ2)` less 1 (its worst
//! relative change of length) is blue at 0, yellow at `edge_max_target` and
//! red at twice the target and beyond. A piece within its target is blue to
//! yellow; red marks where it is twice over, not merely "stretched".

/// Colour stops: position on the scale (0 at no stretch, 1/2 at the
/// target, 1 at twice the target) and colour.
const STOPS: [(f64, [f64; 3]); 4] = [
    (0.0, [40.0, 90.0, 220.0]),
    (0.25, [60.0, 180.0, 75.0]),
    (0.5, [240.0, 210.0, 40.0]),
    (1.0, [215.0, 40.0, 40.0]),
];

/// Steps the SVG's stretch map is drawn in (one path per step).
pub const BINS: usize = 16;

/// The colour scale of a job with `target` (`edge_max_target`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scale {
    pub target: f64,
}

impl Scale {
    /// Where `stretch` sits on the scale, 0..=1 (1 for a triangle with no
    /// stretch figure: a degenerate one).
    pub fn position(self, stretch: f64) -> f64 {
        let t = (stretch - 1.0) / (2.0 * self.target);
        if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    /// RGB colour of a position on the scale.
    pub fn at(position: f64) -> [u8; 3] {
        let x = position.clamp(0.0, 1.0);
        let i = STOPS.iter().rposition(|s| s.0 <= x).unwrap_or(0).min(2);
        let ((x0, c0), (x1, c1)) = (STOPS[i], STOPS[i + 1]);
        let f = (x - x0) / (x1 - x0);
        [0, 1, 2].map(|k| (c0[k] + f * (c1[k] - c0[k])).round() as u8)
    }

    /// RGB colour of a triangle's stretch.
    pub fn rgb(self, stretch: f64) -> [u8; 3] {
        Self::at(self.position(stretch))
    }

    /// The step of [`BINS`] a stretch falls in.
    pub fn bin(self, stretch: f64) -> usize {
        ((self.position(stretch) * BINS as f64) as usize).min(BINS - 1)
    }

    /// The colour a step is drawn in (its middle's).
    pub fn bin_rgb(bin: usize) -> [u8; 3] {
        Self::at((bin as f64 + 0.5) / BINS as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_middle_of_the_scale() {
        let s = Scale { target: 0.02 };
        assert_eq!(s.rgb(1.0), [40, 90, 220]);
        assert_eq!(s.rgb(0.5), [40, 90, 220]);
        assert_eq!(s.rgb(1.02), [240, 210, 40], "the target is yellow");
        assert_eq!(s.rgb(1.04), [215, 40, 40]);
        assert_eq!(s.rgb(3.0), [215, 40, 40]);
        assert_eq!(s.rgb(f64::INFINITY), [215, 40, 40]);
        assert_eq!(s.bin(1.0), 0);
        assert_eq!(s.bin(9.0), BINS - 1);
    }
}
