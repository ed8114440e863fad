//! The peers, run in the same evaluation: `peer_flatten.py` (libigl LSCM,
//! ARAP-20, xatlas) for the side-by-side table, and `tools/xatlas_curve.py`
//! (embedded here, written into the work folder) for xatlas's points of
//! the curve. Both print JSON lines, read here.
use std::path::{Path, PathBuf};
use std::process::Command;

use serde::Deserialize;

use super::Failure;

/// xatlas at several chart budgets; reuses `peer_flatten.py`'s metrics.
const XATLAS_CURVE: &str = include_str!("../../tools/xatlas_curve.py");

/// A Python with numpy, scipy, trimesh, libigl and xatlas, and the folder
/// of `peer_flatten.py`.
#[derive(Clone, Debug)]
pub struct Peers {
    pub python: PathBuf,
    pub bench: PathBuf,
    /// Where the curve script is written.
    pub work: PathBuf,
}

/// One peer's figures on one mesh, as `peer_flatten.py --json` prints them.
#[derive(Clone, Debug, Deserialize)]
pub struct PeerRow {
    pub peer: String,
    pub charts: usize,
    pub ms: f64,
    pub edge_rms: f64,
    pub edge_max: f64,
    pub flipped: u64,
}

#[derive(Deserialize)]
struct CurvePoint {
    charts: usize,
    edge_max: f64,
}

impl Peers {
    /// libigl LSCM, ARAP-20 and xatlas on `mesh` (libigl only on a disk:
    /// the script skips the others and says so on stderr).
    pub fn flatten(&self, mesh: &Path) -> Result<Vec<PeerRow>, Failure> {
        let script = self.bench.join("peer_flatten.py");
        let mut cmd = Command::new(&self.python);
        cmd.arg(&script)
            .arg(mesh)
            .args(["--peers", "lscm,arap,xatlas", "--json"]);
        lines(cmd, &script)
    }

    /// xatlas's (charts, worst edge_max) at chart budgets `budgets`.
    pub fn xatlas_curve(
        &self,
        mesh: &Path,
        budgets: &[usize],
    ) -> Result<Vec<(usize, f64)>, Failure> {
        let script = self.work.join("xatlas_curve.py");
        std::fs::write(&script, XATLAS_CURVE).map_err(|source| Failure::Read {
            file: script.clone(),
            source,
        })?;
        let mut cmd = Command::new(&self.python);
        cmd.arg(&script).arg(&self.bench).arg(mesh);
        cmd.arg("1").args(budgets.iter().map(|b| b.to_string()));
        let points: Vec<CurvePoint> = lines(cmd, &script)?;
        Ok(points.into_iter().map(|p| (p.charts, p.edge_max)).collect())
    }
}

/// Runs `cmd` and parses each stdout line that is a JSON object.
fn lines<T: for<'de> Deserialize<'de>>(mut cmd: Command, script: &Path) -> Result<Vec<T>, Failure> {
    let peer = |message: String| Failure::Peer {
        script: script.to_owned(),
        message,
    };
    let out = cmd.output().map_err(|e| peer(format!("cannot run: {e}")))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(peer(err.lines().last().unwrap_or("failed").to_owned()));
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| l.starts_with('{'))
        .map(|l| {
            // Python's json writes an infinite stretch as `Infinity`, which
            // is not JSON: read it as null (stretch_max is not used here)
            let l = l.replace("-Infinity", "null").replace("Infinity", "null");
            serde_json::from_str(&l).map_err(|e| peer(format!("{e}: {l}")))
        })
        .collect()
}
