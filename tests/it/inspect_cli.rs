//! `flatcut inspect` as a user runs it: the counts of every shared mesh, and
//! bad input reported as exit code 1 with one line naming the file.

use crate::support;
use std::path::Path;
use std::process::{Command, Output};

fn inspect(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flatcut"))
        .arg("inspect")
        .args(args)
        .output()
        .expect("the flatcut binary runs")
}

fn inspect_json(path: &Path) -> serde_json::Value {
    let out = inspect(&[path.as_os_str(), "--json".as_ref()]);
    assert!(
        out.status.success(),
        "{}: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("inspect --json prints JSON")
}

/// (file, vertices after welding, triangles, boundary loops, components), as
/// in `../shared/data/README.md`.
const TABLE: &[(&str, u64, u64, u64, u64)] = &[
    ("mannequin-devil.off", 12977, 25888, 1, 1),
    ("head.off", 1487, 2918, 3, 1),
    ("holes.off", 4291, 8288, 7, 1),
    ("three_peaks.off", 1907, 3671, 1, 1),
    ("cylinder_locally_refined.off", 8285, 16442, 1, 1),
    ("ALSTOM_TEST4.off", 1138, 2033, 6, 6),
    ("patch-01.off", 735, 1396, 1, 1),
    ("blade.off", 8231, 16222, 2, 1),
    ("mushroom.off", 2337, 4608, 1, 1),
    ("horizons.off", 1682, 3200, 2, 2),
    ("fandisk.off", 6475, 12946, 0, 1),
    ("elephant.off", 2775, 5558, 0, 1),
    ("man.off", 17495, 34986, 0, 1),
    ("cheese.off", 8629, 17786, 0, 1),
    ("pig.stl", 8642, 16848, 5, 17),
];

#[test]
fn inspect_json_gives_the_readme_counts_for_every_shared_mesh() {
    let Some(dir) = support::shared_meshes() else {
        return;
    };
    for &(name, v, f, loops, comps) in TABLE {
        let j = inspect_json(&dir.join(name));
        let w = &j["whole"];
        let got = (
            w["vertices"].as_u64(),
            w["triangles"].as_u64(),
            w["boundary_loops"].as_u64(),
            w["components"].as_u64(),
        );
        assert_eq!(got, (Some(v), Some(f), Some(loops), Some(comps)), "{name}");
        assert_eq!(
            j["components"].as_array().map(Vec::len),
            Some(comps as usize)
        );
        assert!(w["area"].as_f64().is_some_and(|a| a > 0.0), "{name}");
        assert!(w["edges"].as_u64().is_some_and(|e| e > f), "{name}");
    }
}

#[test]
fn genus_of_the_closed_shared_meshes() {
    let Some(dir) = support::shared_meshes() else {
        return;
    };
    for (name, genus) in [("elephant.off", 3), ("cheese.off", 133), ("fandisk.off", 0)] {
        let j = inspect_json(&dir.join(name));
        assert_eq!(j["whole"]["genus"].as_i64(), Some(genus), "{name}");
        assert_eq!(j["whole"]["euler"].as_i64(), Some(2 - 2 * genus), "{name}");
    }
}

#[test]
fn pig_reports_its_non_manifold_vertices() {
    let path = shared_mesh!("pig.stl");
    let w = inspect_json(&path)["whole"].clone();
    assert_eq!(w["non_manifold_vertices"].as_u64(), Some(421));
    assert!(w["split_vertices"].as_u64().is_some_and(|s| s >= 421));
    assert!(w["boundary_cycles"].as_u64() > w["boundary_loops"].as_u64());
}

#[test]
fn bad_input_exits_1_with_one_line_naming_the_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cases: &[(&str, &[u8])] = &[
        ("empty.stl", b""),
        ("short.stl", &[0u8; 90]),
        ("huge_count.stl", &{
            let mut b = vec![0u8; 84];
            b[80..84].copy_from_slice(&4_000_000_000u32.to_le_bytes());
            b
        }),
        ("nan.obj", b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
        ("zero_index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
        ("no_faces.off", b"OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"),
        ("text.ply", b"this is not a mesh\n"),
        ("mesh.xyz", b"0 0 0\n"),
    ];
    for (name, bytes) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).expect("write case");
        let out = inspect(&[path.as_os_str()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(err.contains(name), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(path.exists(), "{name} must not be removed");
    }
}
