//! The stretch colour scale shared by the SVG and PNG exports: `max(σ1, 1/σ2)`
//! of a triangle, 1 (isometric) in blue through green and yellow to red at
//! [`STRETCH_RED`] and beyond.

/// Stretch shown fully red.
pub const STRETCH_RED: f64 = 1.10;

/// RGB colour of a triangle's stretch.
pub fn stretch_rgb(stretch: f64) -> [u8; 3] {
    let t = if stretch.is_finite() {
        ((stretch - 1.0) / (STRETCH_RED - 1.0)).clamp(0.0, 1.0)
    } else {
        1.0
    };
    // blue (0) → green (1/3) → yellow (2/3) → red (1)
    const STOPS: [[f64; 3]; 4] = [
        [40.0, 90.0, 220.0],
        [60.0, 180.0, 75.0],
        [240.0, 210.0, 40.0],
        [215.0, 40.0, 40.0],
    ];
    let x = t * 3.0;
    let i = (x.floor() as usize).min(2);
    let f = x - i as f64;
    let mut c = [0u8; 3];
    for (k, out) in c.iter_mut().enumerate() {
        *out = (STOPS[i][k] + f * (STOPS[i + 1][k] - STOPS[i][k])).round() as u8;
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_of_the_scale() {
        assert_eq!(stretch_rgb(1.0), [40, 90, 220]);
        assert_eq!(stretch_rgb(0.5), [40, 90, 220]);
        assert_eq!(stretch_rgb(STRETCH_RED), [215, 40, 40]);
        assert_eq!(stretch_rgb(f64::INFINITY), [215, 40, 40]);
    }
}
