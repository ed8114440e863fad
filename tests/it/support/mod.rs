//! Shared helpers of the integration tests: the shared real meshes (and the
//! skip when they are absent), the synthetic grids most tests build their
//! surfaces from, the cut checker and the daemon harness.
pub mod cut_check;
pub mod daemon;

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

use flatcut::features::{FeatureParams, Features};
use flatcut::load::{Loaded, load};
use flatcut::mesh::{Mesh, ReadOptions};

/// The default `[refine] edge_max_target`, which flattening's reweighted
/// rounds aim at.
pub fn target() -> f64 {
    flatcut::params::RefineParams::default().edge_max_target
}

pub use flatcut::testing::{large_mesh, shared_meshes};

/// `shared_meshes()/name`, or return from the calling test with a skip message.
macro_rules! shared_mesh {
    ($name:expr) => {
        match $crate::support::shared_meshes() {
            Some(d) => d.join($name),
            None => return,
        }
    };
}

/// Held by the tests that assert wall-clock bounds on a running service
/// (grace periods, time limits): all tests share one process now, and these
/// run one at a time so two services do not slow each other past a bound.
pub fn timed() -> MutexGuard<'static, ()> {
    static TIMED: Mutex<()> = Mutex::new(());
    // A failed test poisons the lock; the next one may still run.
    TIMED.lock().unwrap_or_else(|e| e.into_inner())
}

/// An `nu × nv` grid of quads, each split in two counter-clockwise, with the
/// vertex of column `i`, row `j` at `f(i, j)`. Wrapping in u (or v) joins the
/// last column (row) to the first: `nu` (`nv`) vertices around instead of
/// `nu + 1`. Vertices are numbered row by row.
pub fn quad_grid(
    nu: usize,
    nv: usize,
    wrap_u: bool,
    wrap_v: bool,
    f: impl Fn(usize, usize) -> [f64; 3],
) -> Mesh {
    let (cu, cv) = (
        if wrap_u { nu } else { nu + 1 },
        if wrap_v { nv } else { nv + 1 },
    );
    let mut positions = Vec::new();
    for j in 0..cv {
        for i in 0..cu {
            positions.push(f(i, j));
        }
    }
    let id = |i: usize, j: usize| ((j % cv) * cu + (i % cu)) as u32;
    let mut triangles = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh::new(positions, triangles)
}

/// A grid over (u, v) ∈ [0,1]², optionally periodic in u and/or v, mapped by `f`.
pub fn periodic_grid(
    nu: usize,
    nv: usize,
    wrap_u: bool,
    wrap_v: bool,
    f: impl Fn(f64, f64) -> [f64; 3],
) -> Mesh {
    quad_grid(nu, nv, wrap_u, wrap_v, |i, j| {
        f(i as f64 / nu as f64, j as f64 / nv as f64)
    })
}

/// A `nu × nv` quad grid over [0,1]², each quad split in two, mapped by `f`.
pub fn grid(nu: usize, nv: usize, f: impl Fn(f64, f64) -> [f64; 3]) -> Mesh {
    periodic_grid(nu, nv, false, false, f)
}

/// A small curved panel written as a binary STL into `dir`: one radian of
/// a cylinder of radius 100 mm, 100 mm long, 16 × 16 quads (512
/// triangles). A valid job of a few tens of milliseconds, for the tests of
/// the service's file handling, where a real scan's pipeline time is only
/// waiting (patch-01's jobs took 0.35 s each, this one's 0.05 s).
pub fn small_panel(dir: &Path) -> PathBuf {
    let mesh = grid(16, 16, |u, v| {
        [100.0 * u.sin(), 100.0 * v, 100.0 * (1.0 - u.cos())]
    });
    let path = dir.join("small-panel.stl");
    flatcut::mesh::write_stl(&path, &mesh, true).unwrap();
    path
}

pub use flatcut::testing::{finger, from_tutte, polar};

/// Positions, UVs and triangles as read back from an OBJ.
pub type Obj = (Vec<[f64; 3]>, Vec<[f64; 2]>, Vec<[usize; 3]>);

/// A minimal OBJ reader for `v x y z`, `vt u v` and `f a/a b/b c/c` lines,
/// independent of flatcut's: what the tests recompute the report from.
pub fn parse_obj(text: &str) -> Obj {
    let (mut v, mut vt, mut f) = (Vec::new(), Vec::new(), Vec::new());
    for line in text.lines() {
        let mut it = line.split_whitespace();
        let num = |s: Option<&str>| s.unwrap().parse::<f64>().unwrap();
        match it.next() {
            Some("v") => v.push([num(it.next()), num(it.next()), num(it.next())]),
            Some("vt") => vt.push([num(it.next()), num(it.next())]),
            Some("f") => {
                let idx: Vec<usize> = it
                    .map(|c| {
                        let (a, b) = c.split_once('/').unwrap();
                        assert_eq!(a, b, "one vt per vertex");
                        a.parse::<usize>().unwrap() - 1
                    })
                    .collect();
                f.push([idx[0], idx[1], idx[2]]);
            }
            _ => {}
        }
    }
    (v, vt, f)
}

/// Runs `flatcut segment INPUTS --out OUT [--config CONFIG]`.
pub fn segment_with(
    inputs: &[&std::path::Path],
    out: &std::path::Path,
    config: Option<&std::path::Path>,
) -> std::process::Output {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_flatcut"));
    cmd.arg("segment").args(inputs).arg("--out").arg(out);
    if let Some(c) = config {
        cmd.arg("--config").arg(c);
    }
    cmd.output().expect("the flatcut binary runs")
}

/// Runs the flatcut binary with `args` and returns its output, failing the
/// test with its stderr unless it exits 0.
pub fn flatcut_ok<S: AsRef<std::ffi::OsStr>>(
    args: impl IntoIterator<Item = S>,
) -> std::process::Output {
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_flatcut"))
        .args(args)
        .output()
        .expect("the flatcut binary runs");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    run
}

/// A job folder's `report.json`.
pub fn report(dir: &std::path::Path) -> serde_json::Value {
    let text = std::fs::read(dir.join("report.json")).expect("report.json exists");
    serde_json::from_slice(&text).expect("report.json is JSON")
}

/// A mesh file loaded at the default read options, or a panic naming it.
pub fn loaded(path: &std::path::Path) -> Loaded {
    load(path, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// The paper's features of a loaded mesh at the default parameters.
pub fn features_of(l: &Loaded) -> Features {
    flatcut::features::compute(&l.mesh, &l.topo, &l.geo, &FeatureParams::default())
}

/// A seam side's 2D length at `uv` over its 3D length, minus one.
pub fn side_off(side: &flatcut::flatten::rim::Chain, uv: &[[f64; 2]]) -> f64 {
    let l2: f64 = side
        .edges
        .iter()
        .map(|&[a, b]| {
            let (p, q) = (uv[a as usize], uv[b as usize]);
            (p[0] - q[0]).hypot(p[1] - q[1])
        })
        .sum();
    l2 / side.length - 1.0
}
