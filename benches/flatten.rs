//! Flattening a synthetic disk of 100k and of 1M triangles (targets: 1 s
//! and 10 s on the 2-core machine): a wavy height field over a square, so
//! ARAP has real work (it is not developable) and no mesh file is needed.
//! Each is timed from the coarse copy's pattern (the default) and from
//! LSCM (`_lscm`).
//!
//! The seam hold (`hold_seams`: the sides alone, with the free rim, and
//! with the relative term, side by side) is timed on the 100k disk's
//! pattern with the first quarter of its outline held as one side at its
//! 3D length (`hold_100k_quarter_side`): the dense-scan case, where the
//! rest of the outline is free rim. The minimax descent is timed after
//! it, on the held pattern with the same side held
//! (`minimax_100k_quarter_side`).
//!
//! The injective fallback is timed on mannequin-devil.off as one piece
//! (25 888 triangles; ARAP from LSCM folds it, so it is flattened again from
//! Tutte's embedding by SLIM), from the shared test meshes; and SLIM from
//! Tutte's embedding of a finger (`testing::finger`, a tube of length 12,
//! `fallback_finger_stalled`), where it stalls and goes on from
//! progressive references.
//!
//! `cargo bench --bench flatten` (set FLATCUT_BENCH_1M=0 to skip the large
//! one).
use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use flatcut::flatten::{FlattenParams, flatten, hold_seams, minimax};
use flatcut::mesh::Mesh;

/// `n × n` quads over a 100 × 100 square, z = 4 sin(x/9) cos(y/13).
fn wavy_disk(n: usize) -> Mesh {
    let mut positions = Vec::with_capacity((n + 1) * (n + 1));
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (100.0 * i as f64 / n as f64, 100.0 * j as f64 / n as f64);
            positions.push([x, y, 4.0 * (x / 9.0).sin() * (y / 13.0).cos()]);
        }
    }
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut triangles = Vec::with_capacity(2 * n * n);
    for j in 0..n {
        for i in 0..n {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh::new(positions, triangles)
}

fn bench(c: &mut Criterion) {
    let params = FlattenParams::default();
    let target = flatcut::params::RefineParams::default().edge_max_target;
    let mut g = c.benchmark_group("flatten");
    g.sample_size(10).warm_up_time(Duration::from_millis(100));
    let mut sizes = vec![("100k", 224)];
    if std::env::var("FLATCUT_BENCH_1M").map_or(true, |v| v != "0") {
        sizes.push(("1M", 707));
    }
    // each size from the coarse copy's pattern (the default from
    // `coarse_from_triangles` on) and from LSCM, side by side
    let lscm = FlattenParams {
        coarse_from_triangles: 0,
        ..params.clone()
    };
    for (name, n) in sizes {
        let mesh = wavy_disk(n);
        g.measurement_time(Duration::from_secs(if n > 500 { 60 } else { 10 }));
        for (start, p) in [("", &params), ("_lscm", &lscm)] {
            let name = format!("{name}{start}");
            let pattern = flatten(&mesh, p, target).expect("the synthetic disk flattens");
            eprintln!(
                "{name}: {} triangles, start {:?}, {} ARAP iterations (converged: {}), {:?}",
                mesh.triangle_count(),
                pattern.start,
                pattern.arap_iterations,
                pattern.arap_converged,
                pattern.distortion
            );
            g.bench_function(name, |b| b.iter(|| flatten(black_box(&mesh), p, target)));
        }
        if n < 500 {
            bench_hold(&mut g, &mesh, &params, target);
        }
    }
    // SLIM from Tutte's embedding where it stalls and goes on from
    // progressive references (the fallback's iterations and tolerance)
    let finger = flatcut::testing::finger(12.0);
    let slim = || {
        flatcut::testing::from_tutte(&finger, |topo, _, mut uv, mut slim| {
            slim.run(
                &mut uv,
                &topo.boundary_loops[0],
                params.arap_max_iterations,
                params.fallback_tolerance,
            )
            .map(|run| (run, uv))
        })
    };
    match slim() {
        Ok((run, _)) => eprintln!(
            "finger: {} triangles, SLIM from Tutte {run:?}",
            finger.triangle_count()
        ),
        Err(e) => eprintln!("finger: {e}"),
    }
    g.measurement_time(Duration::from_secs(10));
    g.bench_function("fallback_finger_stalled", |b| b.iter(slim));
    let Some(devil) = flatcut::testing::shared_meshes().map(|d| d.join("mannequin-devil.off"))
    else {
        g.finish();
        return;
    };
    match flatcut::load::load(&devil, &Default::default()) {
        Ok(l) => {
            let disk = flatcut::surgery::make_disk(&l.mesh).expect("mannequin opens into a disk");
            let p = flatten(&disk.mesh, &params, target).expect("mannequin flattens");
            eprintln!(
                "mannequin-devil whole: start {:?}, {} iterations, {:?}",
                p.start, p.arap_iterations, p.distortion
            );
            g.measurement_time(Duration::from_secs(30));
            g.bench_function("fallback_mannequin_devil_26k", |b| {
                b.iter(|| flatten(black_box(&disk.mesh), &params, target))
            });
        }
        Err(e) => eprintln!("SKIPPED fallback: {}: {e}", devil.display()),
    }
    g.finish();
}

/// `hold_seams` on `mesh`'s pattern with the first quarter of its outline
/// held as one side at its 3D length, then `minimax` on the held pattern.
fn bench_hold(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    mesh: &Mesh,
    params: &FlattenParams,
    target: f64,
) {
    let tolerance = flatcut::params::RefineParams::default().seam_tolerance;
    let pattern = flatten(mesh, params, target).expect("the synthetic disk flattens");
    let chains = [flatcut::testing::outline_side(
        mesh,
        &pattern.outline,
        pattern.outline.len() / 4,
    )];
    let hold = || {
        hold_seams(
            black_box(mesh),
            &pattern,
            &chains,
            params,
            target,
            tolerance,
        )
    };
    match hold() {
        Ok(held) => eprintln!(
            "hold_100k_quarter_side: {} triangles, edge_max {} unheld, held {:?}",
            mesh.triangle_count(),
            pattern.distortion.edge_max,
            held.map(|p| p.distortion.edge_max)
        ),
        Err(e) => eprintln!("hold_100k_quarter_side: {e}"),
    }
    g.bench_function("hold_100k_quarter_side", |b| b.iter(hold));
    // the minimax descent after the hold, the same side held
    let held = hold().ok().flatten().unwrap_or_else(|| pattern.clone());
    let descend = || minimax(black_box(mesh), &held, &chains, params, target, tolerance);
    match descend() {
        Ok(down) => eprintln!(
            "minimax_100k_quarter_side: edge_max {} held, after {:?}",
            held.distortion.edge_max,
            down.map(|p| (p.distortion.edge_max, p.distortion.edge_rms))
        ),
        Err(e) => eprintln!("minimax_100k_quarter_side: {e}"),
    }
    g.bench_function("minimax_100k_quarter_side", |b| b.iter(descend));
}

criterion_group!(benches, bench);
criterion_main!(benches);
