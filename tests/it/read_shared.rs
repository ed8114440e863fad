//! Every shared real mesh reads to the vertex and triangle counts of
//! `../shared/data/README.md` (vertices after welding).

use flatcut::mesh::{ReadOptions, read};

fn assert_counts(name: &str, vertices: usize, triangles: usize) {
    let path = shared_mesh!(name);
    let (mesh, report) = read(&path, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        (mesh.vertex_count(), mesh.triangle_count()),
        (vertices, triangles),
        "{name}: {report:?}"
    );
    assert!(
        mesh.triangles
            .iter()
            .flatten()
            .all(|&v| (v as usize) < vertices)
    );
}

macro_rules! counts {
    ($($test:ident: $file:literal => $v:literal, $f:literal;)*) => {
        $(#[test] fn $test() { assert_counts($file, $v, $f); })*
    };
}

counts! {
    mannequin_devil: "mannequin-devil.off" => 12977, 25888;
    head: "head.off" => 1487, 2918;
    holes: "holes.off" => 4291, 8288;
    three_peaks: "three_peaks.off" => 1907, 3671;
    cylinder_locally_refined: "cylinder_locally_refined.off" => 8285, 16442;
    alstom_test4: "ALSTOM_TEST4.off" => 1138, 2033;
    patch_01: "patch-01.off" => 735, 1396;
    blade: "blade.off" => 8231, 16222;
    mushroom: "mushroom.off" => 2337, 4608;
    horizons: "horizons.off" => 1682, 3200;
    fandisk: "fandisk.off" => 6475, 12946;
    elephant: "elephant.off" => 2775, 5558;
    man: "man.off" => 17495, 34986;
    cheese: "cheese.off" => 8629, 17786;
    pig: "pig.stl" => 8642, 16848;
}

#[test]
fn pig_stl_is_binary_with_one_corner_per_triangle_stored() {
    let path = shared_mesh!("pig.stl");
    let (_, report) = read(&path, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(report.raw_vertices, 50544);
    assert_eq!(report.raw_vertices - report.welded, 8642);
    assert_eq!(report.bytes, 84 + 50 * 16848);
}
