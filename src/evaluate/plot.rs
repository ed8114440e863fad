//! The trade-off plot: worst edge_max against pieces, one small panel per
//! mesh, log-log, three series. Plain SVG text: a plotting crate would
//! bring a font stack and raster back ends into the product binary for a
//! few polylines.
use std::fmt::Write as _;

/// A curve of the plot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Series {
    Flatcut,
    Blind,
    Xatlas,
}

impl Series {
    const ALL: [Series; 3] = [Series::Flatcut, Series::Blind, Series::Xatlas];

    pub fn label(self) -> &'static str {
        match self {
            Series::Flatcut => "flatcut (paper's cuts, refined)",
            Series::Blind => "feature-blind baseline",
            Series::Xatlas => "xatlas",
        }
    }

    fn colour(self) -> &'static str {
        match self {
            Series::Flatcut => "#1f77b4",
            Series::Blind => "#ff7f0e",
            Series::Xatlas => "#2ca02c",
        }
    }
}

const PANEL_W: f64 = 300.0;
const PANEL_H: f64 = 220.0;
const COLUMNS: usize = 3;
/// Plot area inside a panel: left, top, right, bottom margins.
const MARGIN: [f64; 4] = [52.0, 28.0, 14.0, 36.0];
const LEGEND_H: f64 = 34.0;

/// A point of the plot: its series, pieces and worst edge_max.
pub type Point = (Series, usize, f64);

/// The SVG of `panels`: per mesh name its points.
pub fn svg(panels: &[(String, &[Point])]) -> String {
    let rows = panels.len().div_ceil(COLUMNS).max(1);
    let (w, h) = (PANEL_W * COLUMNS as f64, LEGEND_H + PANEL_H * rows as f64);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="11">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    for (i, series) in Series::ALL.iter().enumerate() {
        let x = 12.0 + 270.0 * i as f64;
        let _ = writeln!(
            s,
            r#"<circle cx="{}" cy="17" r="4" fill="{c}"/><text x="{}" y="21">{}</text>"#,
            x + 4.0,
            x + 14.0,
            series.label(),
            c = series.colour()
        );
    }
    if panels.is_empty() {
        let _ = writeln!(
            s,
            r#"<text x="12" y="{}">no curve was measured</text>"#,
            LEGEND_H + 20.0
        );
    }
    for (k, (name, points)) in panels.iter().enumerate() {
        let ox = PANEL_W * (k % COLUMNS) as f64;
        let oy = LEGEND_H + PANEL_H * (k / COLUMNS) as f64;
        panel(&mut s, ox, oy, name, points);
    }
    s.push_str("</svg>\n");
    s
}

/// One mesh's panel with its top-left corner at (ox, oy).
fn panel(s: &mut String, ox: f64, oy: f64, name: &str, points: &[Point]) {
    let [ml, mt, mr, mb] = MARGIN;
    let (x0, y0, x1, y1) = (ox + ml, oy + mt, ox + PANEL_W - mr, oy + PANEL_H - mb);
    let finite = || {
        points
            .iter()
            .filter(|p| p.2.is_finite() && p.2 > 0.0 && p.1 > 0)
    };
    let max_pieces = finite().map(|p| p.1).max().unwrap_or(64).max(2) as f64;
    let (lo, hi) = finite().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.2), b.max(p.2))
    });
    let (ylo, yhi) = if lo.is_finite() {
        (
            10f64.powf(lo.log10().floor()),
            10f64.powf(hi.log10().ceil().max(lo.log10().floor() + 1.0)),
        )
    } else {
        (0.01, 1.0)
    };
    let xmax = 2f64.powf(max_pieces.log2().ceil());
    let px = |n: f64| x0 + (x1 - x0) * n.log2() / xmax.log2();
    let py = |e: f64| y1 - (y1 - y0) * (e.log10() - ylo.log10()) / (yhi.log10() - ylo.log10());
    let _ = writeln!(
        s,
        r##"<rect x="{x0}" y="{y0}" width="{}" height="{}" fill="none" stroke="#999"/><text x="{x0}" y="{}" font-weight="bold">{}</text>"##,
        x1 - x0,
        y1 - y0,
        y0 - 8.0,
        escape(name)
    );
    let mut n = 1.0;
    while n <= xmax {
        let x = px(n);
        let _ = writeln!(
            s,
            r##"<line x1="{x}" y1="{y1}" x2="{x}" y2="{}" stroke="#999"/><text x="{x}" y="{}" text-anchor="middle">{n}</text>"##,
            y1 + 4.0,
            y1 + 15.0
        );
        n *= 2.0;
    }
    let mut e = ylo;
    while e <= yhi * 1.0001 {
        let y = py(e);
        let _ = writeln!(
            s,
            r##"<line x1="{}" y1="{y}" x2="{x0}" y2="{y}" stroke="#999"/><text x="{}" y="{}" text-anchor="end">{e}</text>"##,
            x0 - 4.0,
            x0 - 6.0,
            y + 4.0
        );
        e *= 10.0;
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">pieces</text><text x="{}" y="{}" text-anchor="middle" transform="rotate(-90 {} {})">worst edge_max</text>"#,
        0.5 * (x0 + x1),
        y1 + 29.0,
        ox + 12.0,
        0.5 * (y0 + y1),
        ox + 12.0,
        0.5 * (y0 + y1)
    );
    for series in Series::ALL {
        let mut pts: Vec<(f64, f64)> = finite()
            .filter(|p| p.0 == series)
            .map(|p| (px(p.1 as f64), py(p.2)))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let c = series.colour();
        let path: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
        let _ = writeln!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{c}" stroke-width="1.5"/>"#,
            path.join(" ")
        );
        for (x, y) in pts {
            let _ = writeln!(s, r#"<circle cx="{x:.1}" cy="{y:.1}" r="3" fill="{c}"/>"#);
        }
    }
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each series is drawn as a polyline with a circle per point, and a
    /// panel per mesh.
    #[test]
    fn every_point_is_drawn() {
        let pts = [
            (Series::Flatcut, 4, 0.2),
            (Series::Flatcut, 8, 0.1),
            (Series::Blind, 8, 0.3),
            (Series::Xatlas, 12, 0.05),
        ];
        let s = svg(&[("a.off".into(), &pts), ("b.off".into(), &pts[..1])]);
        assert_eq!(s.matches("<circle").count(), 3 + 4 + 1, "legend + points");
        assert_eq!(s.matches("<polyline").count(), 6);
        assert!(s.contains("a.off") && s.contains("b.off"));
    }
}
