//! Flattens each mesh given on the command line as one piece and prints
//! flatcut's distortion figures and time in the table format of
//! `shared/bench/peer_flatten.py`, so the two can be set side by side.
//!
//! usage: cargo run --release --example flatten_table -- MESH... [--arap-iters N] [--reweight-rounds N] [--obj DIR]
//!
//! Each mesh gets a `flatcut-arap` row (LSCM then ARAP, the fallback off,
//! the method to set beside libigl's ARAP) and, when that pattern folds and
//! flatcut's default flattening replaces it by the injective fallback, a
//! `flatcut-fallback` row (Tutte + SLIM) with what a user actually gets.
//!
//! `--reweight-rounds N` sets the reweighted ARAP rounds (default 3; 0 is
//! plain ARAP), for the reweighting's effect on the same pieces.
//!
//! With `--obj DIR`, each flattened mesh is written as `DIR/<stem>.obj` with
//! its UVs (the default flattening), so `peer_flatten.py`'s `metrics()` can
//! recompute the figures.
use std::time::Instant;

use flatcut::flatten::{FlattenParams, Start, flatten};
use flatcut::mesh::{ReadOptions, read};
use flatcut::topology::orient;

/// `%.4g`, as Python prints it.
fn g4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let exp = x.abs().log10().floor() as i32;
    if !(-5..4).contains(&exp) {
        let s = format!("{:.3e}", x);
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        let e: i32 = e.parse().unwrap_or(0);
        return format!("{m}e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs());
    }
    let decimals = (3 - exp).max(0) as usize;
    let s = format!("{:.*}", decimals, x);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn main() -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let mut params = FlattenParams::default();
    let target = flatcut::params::RefineParams::default().edge_max_target;
    let mut paths = Vec::new();
    let mut obj_dir: Option<std::path::PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--arap-iters" {
            params.arap_max_iterations = args.next().unwrap_or_default().parse()?;
        } else if a == "--reweight-rounds" {
            params.reweight_rounds = args.next().unwrap_or_default().parse()?;
        } else if a == "--obj" {
            obj_dir = args.next().map(Into::into);
        } else {
            paths.push(a);
        }
    }
    let cols = [
        "mesh",
        "triangles",
        "peer",
        "charts",
        "ms",
        "edge_rms",
        "edge_max",
        "area_ratio",
        "stretch_max",
        "flipped",
        "overlaps",
        "iters",
    ];
    println!("| {} |", cols.join(" | "));
    println!("|{}", "---|".repeat(cols.len()));
    let arap_only = FlattenParams {
        fallback_max_triangles: 0,
        ..params.clone()
    };
    for path in paths {
        let (mut mesh, _) = read(path.as_ref(), &ReadOptions::default())?;
        orient(&mut mesh);
        // a segment read back welds along its darts (one mesh, its seams
        // closed again): opened into a disk as the pipeline opens it
        let mesh = match flatcut::surgery::make_disk(&mesh) {
            Ok(disk) => disk.mesh,
            Err(e) => {
                eprintln!("{path}: {e}");
                continue;
            }
        };
        let name = path.rsplit('/').next().unwrap_or(&path);
        let row = |peer: &str, p: &flatcut::flatten::Pattern, ms: f64| {
            let d = p.distortion;
            println!(
                "| {name} | {} | {peer} | 1 | {ms:.1} | {} | {} | {} | {} | {} | {} | {} |",
                mesh.triangle_count(),
                g4(d.edge_rms),
                g4(d.edge_max),
                g4(d.area_ratio),
                g4(d.stretch_max),
                d.flipped,
                d.overlaps,
                p.arap_iterations
            );
        };
        let start = Instant::now();
        let arap = flatten(&mesh, &arap_only, target)?;
        row("flatcut-arap", &arap, start.elapsed().as_secs_f64() * 1e3);
        let start = Instant::now();
        let p = flatten(&mesh, &params, target)?;
        let ms = start.elapsed().as_secs_f64() * 1e3;
        if p.start == Start::Tutte {
            row("flatcut-fallback", &p, ms);
        }
        if let Some(dir) = &obj_dir {
            let stem = std::path::Path::new(&path).file_stem().unwrap_or_default();
            flatcut::mesh::write_obj(&dir.join(stem).with_extension("obj"), &mesh, Some(&p.uv))?;
        }
    }
    Ok(())
}
