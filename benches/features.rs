//! All features of section 4 (`features::compute`: P, T, H, θ, ϖ, thresholds,
//! flags, rule) on the 871k-triangle dragon (from `fetch-large.sh`; skipped
//! with a message when missing), after loading: with rayon's default pool and
//! in a one-thread pool, to see what the parallel loops buy on this machine.
//! Also Σϖ alone (the per-segment call) and geometry + features together
//! (eqs. 1-2 are part of the paper's features).

use criterion::{Criterion, criterion_group, criterion_main};
use flatcut::features::{self, FeatureParams};
use flatcut::geometry::Geometry;
use flatcut::load::load;
use flatcut::mesh::ReadOptions;

fn bench(c: &mut Criterion) {
    let Some(path) = flatcut::testing::large_mesh("dragon_vrip.ply") else {
        return;
    };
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
    for (name, pool) in [("rayon", None), ("one thread", Some(&one))] {
        let run = || features::compute(&l.mesh, &l.topo, &l.geo, &params);
        let (wall, cpu) = cpu_and_wall(10, || match pool {
            Some(p) => drop(p.install(run)),
            None => drop(run()),
        });
        eprintln!("features ({name}): wall {wall:.1} ms, CPU of all threads {cpu:.1} ms per call");
    }
}

/// CPU time of all this process's threads, in ms (Linux; 0 elsewhere). On a
/// machine shared with other work this is what the call costs, where wall
/// time also counts the waiting for a core.
fn process_cpu_ms() -> f64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return 0.0;
    };
    tasks
        .filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .sum::<f64>()
        / 1e6
}

/// Mean wall and CPU time in ms of `n` calls of `f`.
fn cpu_and_wall(n: usize, mut f: impl FnMut()) -> (f64, f64) {
    let (cpu0, t0) = (process_cpu_ms(), std::time::Instant::now());
    for _ in 0..n {
        f();
    }
    let wall = t0.elapsed().as_secs_f64() * 1e3 / n as f64;
    (wall, (process_cpu_ms() - cpu0) / n as f64)
}

criterion_group!(benches, bench);
criterion_main!(benches);
