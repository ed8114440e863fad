//! The load stage after reading, on the 871k-triangle dragon (from
//! `fetch-large.sh`; skipped with a message when missing): orientation,
//! topology, geometry, and `load::prepare` as a whole (orient + topology +
//! non-manifold check + geometry). Read times are in `benches/read.rs`.
use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use flatcut::geometry::Geometry;
use flatcut::load::prepare;
use flatcut::mesh::{ReadOptions, read};
use flatcut::topology::{Topology, orient};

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
    let (mesh, report) = read(&path, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let mut g = c.benchmark_group("dragon_871k");
    g.sample_size(10);
    g.bench_function("orient", |b| {
        b.iter_batched_ref(|| mesh.clone(), orient, criterion::BatchSize::LargeInput)
    });
    g.bench_function("topology_build", |b| b.iter(|| Topology::build(&mesh)));
    let topo = Topology::build(&mesh);
    g.bench_function("geometry", |b| b.iter(|| Geometry::compute(&mesh, &topo)));
    g.bench_function("prepare", |b| {
        b.iter_batched(
            || (mesh.clone(), report.clone()),
            |(m, r)| prepare(m, r, ReadOptions::default().min_component_share),
            criterion::BatchSize::LargeInput,
        )
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
