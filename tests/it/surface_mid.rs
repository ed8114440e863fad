//! `[pattern] surface = "mid"`: a sheet of thickness t laid on the scan is
//! flattened along its mid-surface, so a tube of radius r unrolls to a
//! width of 2π(r + t/2), whichever way the scan's faces were wound.
use std::f64::consts::TAU;

use flatcut::mesh::{Mesh, write_obj};

use crate::support::{parse_obj, periodic_grid, report, segment_with};

const R: f64 = 50.0;
const T: f64 = 10.0;
const AROUND: usize = 256;

/// An open tube of radius `R` mm, 120 mm long, normals outward unless
/// `inward`.
fn tube(inward: bool) -> Mesh {
    let mut m = periodic_grid(AROUND, 24, true, false, |u, v| {
        [R * (TAU * u).cos(), R * (TAU * u).sin(), 120.0 * v]
    });
    if inward {
        m.triangles.iter_mut().for_each(|t| t.swap(1, 2));
    }
    m
}

/// The distances in the pattern between the two copies of each vertex of
/// the disk seam that opened the tube: the unrolled width.
fn widths(obj: &str) -> Vec<f64> {
    let (v, vt, _) = parse_obj(obj);
    let mut w = Vec::new();
    for i in 0..v.len() {
        for j in i + 1..v.len() {
            let same = (0..3).all(|c| (v[i][c] - v[j][c]).abs() < 1e-9);
            if same {
                w.push((vt[i][0] - vt[j][0]).hypot(vt[i][1] - vt[j][1]));
            }
        }
    }
    w
}

fn unrolled_width(inward: bool) {
    let dir = tempfile::tempdir().unwrap();
    let input = dir
        .path()
        .join(if inward { "inward.obj" } else { "outward.obj" });
    write_obj(&input, &tube(inward), None).unwrap();
    let config = dir.path().join("mid.toml");
    std::fs::write(
        &config,
        format!("[pattern]\nthickness_mm = {T}\nsurface = \"mid\"\n"),
    )
    .unwrap();
    let out = dir.path().join("out");
    let run = segment_with(&[&input], &out, Some(&config));
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let job = std::fs::read_dir(&out)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let r = report(&job);
    assert_eq!(r["surface"]["flattened"], "mid");
    assert_eq!(r["surface"]["folded_triangles"], 0);
    assert_eq!(
        r["surface"]["against_normals_components"],
        u64::from(inward)
    );
    // chords scale as (r + t/2) / r on a prism, so the area does too (to
    // 1e-6: the end rows' normals lean a little with the triangulation)
    let change = r["surface"]["area_change"].as_f64().unwrap();
    assert!((change - T / 2.0 / R).abs() < 1e-6, "area change {change}");
    assert_eq!(
        r["segments"].as_array().unwrap().len(),
        1,
        "a tube is one piece"
    );
    let obj = std::fs::read_to_string(job.join("segments/segment_00.obj")).unwrap();
    let w = widths(&obj);
    assert_eq!(w.len(), 25, "one copy per seam vertex, 25 rows");
    let want = TAU * (R + T / 2.0);
    for x in w {
        assert!((x / want - 1.0).abs() < 1e-3, "width {x} mm, want {want}");
    }
}

#[test]
fn a_tube_unrolls_to_the_circumference_of_its_mid_surface() {
    unrolled_width(false);
}

#[test]
fn an_inward_wound_tube_is_offset_away_from_its_axis_too() {
    unrolled_width(true);
}
