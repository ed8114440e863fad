//! Shared helpers for the integration tests.
#![allow(dead_code)]
use std::path::PathBuf;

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
