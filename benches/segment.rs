//! Features + cutting (`features::compute` then `testing::segment`) on a
//! ~100k-triangle scan, with and without writing the segments as OBJ (into
//! memory, so disk speed is not measured). The mesh is mannequin-devil.off
//! (25 888 triangles, from the shared test meshes) refined 1 → 4 by edge
//! midpoints: 103 552 triangles of the same surface. The 202k-triangle
//! dragon (`dragon_vrip_res2.ply` from `fetch-large.sh`) runs too when
//! present. Each is skipped with a message when its file is missing.

use criterion::{Criterion, criterion_group, criterion_main};
use flatcut::cut::CutParams;
use flatcut::features::{self, FeatureParams};
use flatcut::load::{Loaded, load};
use flatcut::mesh::{ReadOptions, write_obj_to};
use flatcut::testing::{segment, subdivide};

fn segment_and_write(l: &Loaded, write: bool) -> usize {
    let f = features::compute(&l.mesh, &l.topo, &l.geo, &FeatureParams::default());
    let s = segment(&l.mesh, &l.topo, &f.feature, &CutParams::default());
    if write {
        let mut out = Vec::new();
        for g in &s.segments {
            write_obj_to(&mut out, &g.mesh, None).unwrap_or_else(|e| panic!("{e}"));
        }
        return out.len();
    }
    s.segments.len()
}

fn bench_one(c: &mut Criterion, name: &str, l: &Loaded) {
    let mut g = c.benchmark_group(name);
    g.sample_size(10);
    g.bench_function("features_and_cut", |b| {
        b.iter(|| segment_and_write(l, false))
    });
    g.bench_function("features_cut_and_write_obj", |b| {
        b.iter(|| segment_and_write(l, true))
    });
    g.finish();
}

fn bench(c: &mut Criterion) {
    if let Some(devil) = flatcut::testing::shared_meshes().map(|d| d.join("mannequin-devil.off")) {
        let l = load(&devil, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let fine = flatcut::load::prepare(subdivide(&l.mesh), Default::default(), 0.0);
        bench_one(c, "mannequin_devil_x4_103k", &fine);
    }
    if let Some(dragon) = flatcut::testing::large_mesh("dragon_vrip_res2.ply") {
        let l = load(&dragon, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        bench_one(c, "dragon_res2_202k", &l);
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
