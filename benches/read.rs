//! Read + weld + clean of the large meshes: the 871k-triangle ASCII PLY
//! dragon (from `fetch-large.sh`, skipped with a message when missing) and a
//! 1M-triangle binary STL written by our own writer. Before timing, each
//! file is read once under a counting allocator to report the peak heap per
//! triangle of the whole load (file bytes included), then with the
//! topology built. `*_and_topology` time read + weld + topology together.
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use criterion::{Criterion, criterion_group, criterion_main};
use flatcut::mesh::{Mesh, ReadOptions, read, write_stl};
use flatcut::topology::Topology;

/// Tracks the live and peak heap bytes.
struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator, only adding counters.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(live, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size > layout.size() {
                let grow = new_size - layout.size();
                let live = LIVE.fetch_add(grow, Ordering::Relaxed) + grow;
                PEAK.fetch_max(live, Ordering::Relaxed);
            } else {
                LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// CPU time this thread has run, in ms (Linux; `None` elsewhere). On a
/// machine shared with other work this is what a read costs, where wall
/// time also counts the waiting for a core.
fn thread_cpu_ms() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = stat.split_whitespace().next()?.parse().ok()?;
    Some(ns / 1e6)
}

/// Reads `path` once and prints its time and the peak heap of the load per
/// triangle (the file's bytes included).
fn report_peak(path: &Path) {
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let cpu = thread_cpu_ms();
    let (mesh, report) = read(path, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let cpu = thread_cpu_ms()
        .zip(cpu)
        .map(|(b, a)| b - a)
        .unwrap_or(f64::NAN);
    let peak = PEAK.load(Ordering::Relaxed) - base;
    let topo = Topology::build(&mesh);
    let peak_topo = PEAK.load(Ordering::Relaxed) - base;
    let per = |b: usize| b as f64 / mesh.triangle_count() as f64;
    eprintln!(
        "{}: {} vertices, {} triangles, wall {:.0} ms, thread CPU {cpu:.0} ms, peak heap {:.1} MB = {:.0} bytes/triangle; with the topology ({} edges) {:.0} bytes/triangle",
        path.display(),
        mesh.vertex_count(),
        mesh.triangle_count(),
        report.read_ms,
        peak as f64 / 1e6,
        per(peak),
        topo.edges.len(),
        per(peak_topo)
    );
}

/// A wavy height field of `2·n²` triangles over the unit square.
fn grid(n: u32) -> Mesh {
    let side = n + 1;
    let positions = (0..side * side)
        .map(|i| {
            let (x, y) = (
                f64::from(i % side) / f64::from(n),
                f64::from(i / side) / f64::from(n),
            );
            [x, y, 0.1 * (6.0 * x).sin() * (5.0 * y).cos()]
        })
        .collect();
    let mut triangles = Vec::with_capacity(2 * (n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            let v = j * side + i;
            triangles.push([v, v + 1, v + side + 1]);
            triangles.push([v, v + side + 1, v + side]);
        }
    }
    Mesh::new(positions, triangles)
}

fn bench_read(c: &mut Criterion) {
    let mut group = c.benchmark_group("read");
    group.sample_size(10);
    let opts = ReadOptions::default();

    if let Some(dragon) = flatcut::testing::large_mesh("dragon_vrip.ply") {
        report_peak(&dragon);
        group.bench_function("dragon_ascii_ply_871k", |b| {
            b.iter(|| read(&dragon, &opts).unwrap())
        });
        group.bench_function("dragon_ascii_ply_871k_and_topology", |b| {
            b.iter(|| Topology::build(&read(&dragon, &opts).unwrap().0))
        });
    }

    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("grid_1m.stl");
    write_stl(&stl, &grid(708), true).unwrap();
    report_peak(&stl);
    group.bench_function("binary_stl_1m", |b| b.iter(|| read(&stl, &opts).unwrap()));
    group.bench_function("binary_stl_1m_and_topology", |b| {
        b.iter(|| Topology::build(&read(&stl, &opts).unwrap().0))
    });
    group.finish();
}

criterion_group!(benches, bench_read);
criterion_main!(benches);
