//! All features of section 4 (`features::compute`: P, T, H, θ, ϖ, thresholds,
//! flags, rule) on the 871k-triangle dragon (from `fetch-large.sh`; skipped
//! with a message when missing), after loading: with rayon's default pool and
//! in a one-thread pool, to see what the parallel loops buy on this machine.
//! Also Σϖ alone (the per-segment call) and geometry + features together
//! (eqs. 1-2 are part of the paper's features).
use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use flatcut::features::{self, FeatureParams};
use flatcut::geometry::Geometry;
use flatcut::load::load;
use flatcut::mesh::ReadOptions;

fn large_meshes() -> PathBuf {
    std::env::var_os("FLATCUT_LARGE_MESHES")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("large-meshes"))
}

fn bench(c: &mut Criterion) {
    let path = large_meshes().join("dragon_vrip.ply");
    if !path.is_file() {
        eprintln!(
            "SKIPPED: {} missing (run ../shared/data/fetch-large.sh large-meshes)",
            path.display()
        );
        return;
    }
    let l = load(&path, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let params = FeatureParams::default();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap_or_else(|e| panic!("{e}"));
    let mut g = c.benchmark_group("dragon_871k");
    g.sample_size(10);
    g.bench_function("features_rayon", |b| {
        b.iter(|| features::compute(&l.mesh, &l.topo, &l.geo, &params))
    });
    g.bench_function("features_one_thread", |b| {
        b.iter(|| one.install(|| features::compute(&l.mesh, &l.topo, &l.geo, &params)))
    });
    g.bench_function("sum_omega", |b| {
        b.iter(|| features::sum_omega(&l.mesh, &l.topo, &l.geo))
    });
    g.bench_function("geometry_and_features", |b| {
        b.iter(|| {
            let geo = Geometry::compute(&l.mesh, &l.topo);
            features::compute(&l.mesh, &l.topo, &geo, &params)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
