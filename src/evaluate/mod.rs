//! `flatcut evaluate`: one page (`docs/EVALUATION.md`) that says how well
//! flatcut does on real meshes against what people use instead, and
//! whether the paper's features are worth it.
//!
//! Why a subcommand and not an example: users evaluate on *their* scans
//! with their config (`flatcut evaluate my/*.stl --config site.toml`), and
//! the tests reach the installed binary. Why child processes: every figure
//! is read back from the `report.json` that `flatcut segment` wrote (the
//! same file a user gets), and each job's peak memory is its own process's.
//!
//! Per mesh it runs, with the same configuration: flatcut (`[cut] method =
//! "refined"`), the paper's cuts alone (`"paper"`), and the feature-blind
//! baseline (`"blind"`) at flatcut's piece count, all flattened and refined
//! by the same code; the peers of `../shared/bench/peer_flatten.py` (libigl
//! LSCM, ARAP, xatlas) when a Python with them is given; and on the smaller
//! meshes the curve of worst edge_max against pieces (flatcut and the
//! baseline at `max_segments` = 4 … 64, xatlas at chart budgets) drawn by
//! [`plot`].
mod page;
mod peers;
mod plot;
mod run;

use std::path::{Path, PathBuf};

pub use run::{Job, Variant};

/// What to evaluate and where to write it.
#[derive(Clone, Debug)]
pub struct Options {
    pub meshes: Vec<PathBuf>,
    /// The page; the plot is written beside it.
    pub page: PathBuf,
    /// Job folders of every run, kept for inspection.
    pub work: PathBuf,
    pub config: Option<PathBuf>,
    /// The peers' Python and the folder of `peer_flatten.py`; `None` skips them.
    pub peers: Option<peers::Peers>,
    /// `max_segments` of the curve's points.
    pub curve: Vec<usize>,
    /// Meshes over this many triangles get no curve (its runs are many).
    pub curve_max_triangles: u64,
    /// Take the curve's runs an earlier evaluation left in `work` instead
    /// of running them again (the curve uses only pieces and edge_max).
    pub reuse_curve: bool,
    /// The flatcut binary that runs the jobs.
    pub exe: PathBuf,
    /// The command line that reproduces the page, printed on it.
    pub command: String,
}

pub use peers::Peers;

/// Why a run of the evaluation gave no figures: shown on the page in its row.
#[derive(Debug, thiserror::Error)]
pub enum Failure {
    #[error("{}: cannot run: {source}", program.display())]
    Spawn {
        program: PathBuf,
        source: std::io::Error,
    },
    /// The job failed; the last line flatcut printed about it.
    #[error("{0}")]
    Job(String),
    #[error("{}: {source}", file.display())]
    Read {
        file: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not JSON: {source}", file.display())]
    Json {
        file: PathBuf,
        source: serde_json::Error,
    },
    /// A peer script exited with an error; its last line of stderr.
    #[error("{}: {message}", script.display())]
    Peer { script: PathBuf, message: String },
}

/// Everything measured on one mesh.
#[derive(Debug)]
pub struct MeshResult {
    pub mesh: PathBuf,
    /// flatcut, the paper's cuts alone, the baseline at flatcut's pieces.
    pub jobs: Vec<(Variant, Result<Job, Failure>)>,
    pub peers: Vec<peers::PeerRow>,
    /// The curve's points.
    pub curve: Vec<plot::Point>,
    pub peer_error: Option<Failure>,
}

/// Runs the evaluation and writes the page and the plot; progress on stderr.
pub fn evaluate(o: &Options) -> anyhow::Result<()> {
    use anyhow::Context;
    std::fs::create_dir_all(&o.work)
        .with_context(|| format!("{}: cannot create", o.work.display()))?;
    let mut results = Vec::new();
    for mesh in &o.meshes {
        eprintln!("evaluate: {}", mesh.display());
        results.push(evaluate_mesh(o, mesh));
    }
    let plot_file = o.page.with_file_name("evaluation_curve.svg");
    let curves: Vec<_> = results
        .iter()
        .filter(|r| !r.curve.is_empty())
        .map(|r| (name_of(&r.mesh), r.curve.as_slice()))
        .collect();
    if let Some(dir) = o.page.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create", dir.display()))?;
    }
    std::fs::write(&plot_file, plot::svg(&curves))
        .with_context(|| format!("{}: cannot write", plot_file.display()))?;
    let text = page::render(o, &results, &plot_file);
    std::fs::write(&o.page, text).with_context(|| format!("{}: cannot write", o.page.display()))?;
    eprintln!(
        "evaluate: wrote {} and {}",
        o.page.display(),
        plot_file.display()
    );
    Ok(())
}

fn evaluate_mesh(o: &Options, mesh: &Path) -> MeshResult {
    let dir = o.work.join(name_of(mesh));
    let flatcut = run::job(o, mesh, &dir, Variant::Flatcut);
    let pieces = flatcut.as_ref().map_or(8, |j| j.pieces().max(1));
    let paper = run::job(o, mesh, &dir, Variant::Paper);
    let blind = run::job(o, mesh, &dir, Variant::Blind(pieces));
    let small = flatcut
        .as_ref()
        .is_ok_and(|j| j.triangles() <= o.curve_max_triangles);
    let mut curve = Vec::new();
    if small {
        for &k in &o.curve {
            for (series, variant) in [
                (plot::Series::Flatcut, Variant::Curve(k)),
                (plot::Series::Blind, Variant::Blind(k)),
            ] {
                let earlier = o.reuse_curve.then(|| run::earlier(mesh, &dir, variant));
                let j = match earlier.flatten() {
                    Some(j) => Ok(j),
                    None => run::job(o, mesh, &dir, variant),
                };
                if let Ok(j) = j {
                    curve.push((series, j.pieces(), j.worst_edge_max()));
                }
            }
        }
    }
    let (mut peer_rows, mut peer_error) = (Vec::new(), None);
    if let Some(p) = &o.peers {
        match p.flatten(mesh) {
            Ok(rows) => peer_rows = rows,
            Err(e) => peer_error = Some(e),
        }
        if small {
            match p.xatlas_curve(mesh, &o.curve) {
                Ok(points) => curve.extend(
                    points
                        .into_iter()
                        .map(|(n, e)| (plot::Series::Xatlas, n, e)),
                ),
                Err(e) => peer_error = Some(e),
            }
        }
    }
    MeshResult {
        mesh: mesh.to_owned(),
        jobs: vec![
            (Variant::Flatcut, flatcut),
            (Variant::Paper, paper),
            (Variant::Blind(pieces), blind),
        ],
        peers: peer_rows,
        curve,
        peer_error,
    }
}

/// A mesh's file name, as the page names it.
fn name_of(mesh: &Path) -> String {
    mesh.file_name().map_or_else(
        || mesh.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}
