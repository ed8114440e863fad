//! The load stage after reading, on the 871k-triangle dragon (from
//! `fetch-large.sh`; skipped with a message when missing): orientation,
//! the half-edge order both orientation and topology need, topology,
//! geometry, and `load::prepare` as a whole (orient + topology +
//! non-manifold check + geometry). Read times are in `benches/read.rs`.

use criterion::{Criterion, criterion_group, criterion_main};
use flatcut::geometry::Geometry;
use flatcut::load::prepare;
use flatcut::mesh::{ReadOptions, read};
use flatcut::topology::{HalfEdgeOrder, Topology, orient};

fn bench(c: &mut Criterion) {
    let Some(path) = flatcut::testing::large_mesh("dragon_vrip.ply") else {
        return;
    };
    let (mesh, report) = read(&path, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let mut g = c.benchmark_group("dragon_871k");
    g.sample_size(10);
    g.bench_function("orient", |b| {
        b.iter_batched_ref(|| mesh.clone(), orient, criterion::BatchSize::LargeInput)
    });
    g.bench_function("half_edge_order", |b| {
        b.iter(|| HalfEdgeOrder::of(&mesh.triangles, mesh.positions.len()))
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
