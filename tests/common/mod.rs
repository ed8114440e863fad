//! Shared helpers for the integration tests.
#![allow(dead_code)]
use std::f64::consts::TAU;
use std::path::PathBuf;

use flatcut::mesh::Mesh;

/// The shared real meshes: `$FLATCUT_MESHES`, else `../shared/data/meshes`
/// beside the repository. `None` (and a message on stderr) when absent, so a
/// test can skip instead of failing on a machine without the data.
pub fn meshes_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("FLATCUT_MESHES")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/meshes"));
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "SKIPPED: shared test meshes not found at {} (set FLATCUT_MESHES)",
            dir.display()
        );
        None
    }
}

/// `meshes_dir()/name`, or return from the calling test with a skip message.
#[macro_export]
macro_rules! shared_mesh {
    ($name:expr) => {
        match common::meshes_dir() {
            Some(d) => d.join($name),
            None => return,
        }
    };
}

/// A polar grid: the centre vertex 0, then `rings` rings of `around`
/// vertices at radius parameter r = 1..=rings, mapped by `f(r, angle)`.
pub fn polar(rings: usize, around: usize, f: impl Fn(f64, f64) -> [f64; 3]) -> Mesh {
    let mut positions = vec![f(0.0, 0.0)];
    for r in 1..=rings {
        for k in 0..around {
            positions.push(f(r as f64 / rings as f64, TAU * k as f64 / around as f64));
        }
    }
    let id = |r: usize, k: usize| (1 + (r - 1) * around + k % around) as u32;
    let mut triangles = Vec::new();
    for k in 0..around {
        triangles.push([0, id(1, k), id(1, k + 1)]);
    }
    for r in 1..rings {
        for k in 0..around {
            triangles.push([id(r, k), id(r + 1, k), id(r + 1, k + 1)]);
            triangles.push([id(r, k), id(r + 1, k + 1), id(r, k + 1)]);
        }
    }
    Mesh::new(positions, triangles)
}
