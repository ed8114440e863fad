//! Test support: entry points that the integration tests and the benchmarks
//! call and the pipeline does not (it decides segments and flattenings in
//! `refine::plan`). Public only because the tests and benches are separate
//! crates; not part of the API a caller should build on.
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::cut::{ClusterRefusal, CutLine, CutParams, CutProblem, Segment, Segmenter};
use crate::flatten::frames::{Frame, area_floor, of_mesh};
use crate::flatten::slim::Slim;
use crate::flatten::tutte::tutte;
use crate::flatten::{Analysis, FlattenError, FlattenParams, Pattern, flatten};
use crate::mesh::Mesh;
use crate::topology::Topology;

/// The result of [`segment`].
#[derive(Clone, Debug, Default)]
pub struct Segmentation {
    pub segments: Vec<Segment>,
    pub cuts: Vec<CutLine>,
    /// The clusters not cut, and why.
    pub refused: Vec<ClusterRefusal>,
}

/// Cuts `mesh` along the cutting lines of the clusters of its `feature`
/// vertices (one flag per input vertex), largest cluster first, until
/// `max_segments` segments exist or no cluster is left. The segments start
/// as the input's connected components.
pub fn segment(mesh: &Mesh, topo: &Topology, feature: &[bool], params: &CutParams) -> Segmentation {
    let mut segmenter = Segmenter::new(mesh, topo, params);
    let (cuts, refused) = segmenter.cut_features(topo, feature);
    Segmentation {
        segments: segmenter.segments(),
        cuts,
        refused,
    }
}

/// One cut through the given `seeds` (input vertices, e.g. a feature cluster
/// or the worst region of a flattening), on the component holding most of
/// them. The segments of the whole mesh after the cut, and the line; or the
/// reason the cut was refused.
pub fn cut_once(
    mesh: &Mesh,
    topo: &Topology,
    seeds: &[u32],
    params: &CutParams,
) -> Result<(Vec<Segment>, CutLine), CutProblem> {
    let mut segmenter = Segmenter::new(mesh, topo, params);
    let (which, local) = segmenter.locate(seeds)?;
    let proposal = segmenter.propose(which, &local, 0)?;
    let line = segmenter.apply(proposal);
    Ok((segmenter.segments(), line))
}

/// Flatten every segment, in parallel, the reweighted rounds aimed at
/// `target`.
pub fn flatten_all(
    segments: &[Mesh],
    params: &FlattenParams,
    target: f64,
) -> Vec<Result<Pattern, FlattenError>> {
    segments
        .par_iter()
        .map(|m| flatten(m, params, target))
        .collect()
}

/// [`crate::flatten::hold_seams`] by its ladder of ever stronger holds
/// alone, without the retry of SLIM's holds where the ladder's raised
/// `edge_max`: what the retry is measured against.
pub fn hold_seams_by_ladder(
    mesh: &Mesh,
    pattern: &Pattern,
    chains: &[crate::flatten::rim::Chain],
    params: &FlattenParams,
    target: f64,
    tolerance: f64,
) -> Result<Option<Pattern>, FlattenError> {
    crate::flatten::hold::ladder_only(mesh, pattern, chains, params, target, tolerance)
}

/// `mesh`, flattened as one piece, split by refinement's first apex split
/// (through the vertex of its worst region with the largest angle defect).
/// `None` where it has no apex split or the split is refused.
pub fn apex_split(
    mesh: &Mesh,
    params: &crate::params::JobParams,
) -> crate::error::Result<Option<crate::refine::ApexSplitParts>> {
    crate::refine::first_apex_split(mesh, params)
}

/// The shared real meshes the tests and benches read:
/// `$FLATCUT_MESHES`, else `../shared/data/meshes` beside the repository.
/// `None`, with a `SKIPPED` line on stderr naming the folder, when it is
/// missing: a machine without the data skips visibly instead of failing.
pub fn shared_meshes() -> Option<PathBuf> {
    let dir = data_path("FLATCUT_MESHES", "../shared/data/meshes");
    if !dir.is_dir() {
        eprintln!(
            "SKIPPED: shared test meshes not found at {} (set FLATCUT_MESHES)",
            dir.display()
        );
        return None;
    }
    Some(dir)
}

/// The large mesh `name` of `fetch-large.sh` (the dragons):
/// `$FLATCUT_LARGE_MESHES/name`, else `large-meshes/name` in the
/// repository, where `.ci/run` fetches them. `None`, with a `SKIPPED` line
/// on stderr naming the file, when it is missing.
pub fn large_mesh(name: &str) -> Option<PathBuf> {
    let path = data_path("FLATCUT_LARGE_MESHES", "large-meshes").join(name);
    if !path.is_file() {
        eprintln!(
            "SKIPPED: {} missing (run ../shared/data/fetch-large.sh large-meshes, or set FLATCUT_LARGE_MESHES)",
            path.display()
        );
        return None;
    }
    Some(path)
}

/// `$var`, else `default` taken from the repository's folder.
fn data_path(var: &str, default: &str) -> PathBuf {
    std::env::var_os(var)
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join(default))
}

/// Each triangle of `m` into four through its edge midpoints (shared per
/// edge): the same surface at four times the triangles, for the benches'
/// large inputs.
pub fn subdivide(m: &Mesh) -> Mesh {
    let mut positions = m.positions.clone();
    let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
    let mut at = |a: u32, b: u32, positions: &mut Vec<[f64; 3]>| {
        *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
            let (p, q) = (positions[a as usize], positions[b as usize]);
            positions.push([
                (p[0] + q[0]) / 2.0,
                (p[1] + q[1]) / 2.0,
                (p[2] + q[2]) / 2.0,
            ]);
            (positions.len() - 1) as u32
        })
    };
    let mut triangles = Vec::with_capacity(4 * m.triangles.len());
    for &[a, b, c] in &m.triangles {
        let (ab, bc, ca) = (
            at(a, b, &mut positions),
            at(b, c, &mut positions),
            at(c, a, &mut positions),
        );
        triangles.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    Mesh::new(positions, triangles)
}

/// A polar grid: the centre vertex 0, then `rings` rings of `around`
/// vertices at radius parameter r = 1..=rings, mapped by `f(r, angle)`.
pub fn polar(rings: usize, around: usize, f: impl Fn(f64, f64) -> [f64; 3]) -> Mesh {
    let mut positions = vec![f(0.0, 0.0)];
    for r in 1..=rings {
        for k in 0..around {
            positions.push(f(
                r as f64 / rings as f64,
                std::f64::consts::TAU * k as f64 / around as f64,
            ));
        }
    }
    let id = |r: usize, k: usize| (1 + (r - 1) * around + k % around) as u32;
    let mut triangles = Vec::new();
    for k in 0..around {
        triangles.push([0, id(1, k), id(1, k + 1)]);
    }
    for r in 1..rings {
        for k in 0..around {
            triangles.push([id(r, k), id(r + 1, k), id(r + 1, k + 1)]);
            triangles.push([id(r, k), id(r + 1, k + 1), id(r, k + 1)]);
        }
    }
    Mesh::new(positions, triangles)
}

/// A finger: a tube of radius 1 and length `tube` closed by a hemisphere,
/// open at its base, as a [`polar`] grid of 96 rings of 24 (the tip at
/// the centre). Tutte's embedding crowds the tube into the disk's centre,
/// squashed by about e^(−tube), so SLIM from it stalls on steps a tiny
/// share of their length and goes on from progressive references (the
/// injective fallback's hard case, like the long limbs of a body scan).
pub fn finger(tube: f64) -> Mesh {
    let tip = std::f64::consts::FRAC_PI_2;
    polar(96, 24, |s, a| {
        let t = s * (tip + tube);
        if t < tip {
            [t.sin() * a.cos(), t.sin() * a.sin(), t.cos()]
        } else {
            [a.cos(), a.sin(), tip - t]
        }
    })
}

/// Tutte's embedding of the disk `m` at its area and plain SLIM on it
/// (Tutte's system and SLIM's have the same pattern: one analysis), for
/// `f` with the topology and the frames.
pub fn from_tutte<R>(m: &Mesh, f: impl FnOnce(&Topology, &[Frame], Vec<[f64; 2]>, Slim) -> R) -> R {
    let topo = Topology::build(m);
    let fr = of_mesh(m);
    let area: f64 = fr.iter().map(|f| f.area).sum();
    let analysis = Analysis::default();
    let uv = tutte(
        &m.positions,
        &topo.boundary_loops[0],
        &topo.vertex_neighbors,
        area,
        &analysis,
    )
    .unwrap();
    let slim = Slim::new(
        &topo.vertex_neighbors,
        &m.triangles,
        &fr,
        area_floor(&fr),
        crate::flatten::rim::Rim::none(),
        &analysis,
    );
    f(&topo, &fr, uv, slim)
}

/// The first `count` edges of `outline` (a pattern's outline loop on
/// `mesh`) as one seam side at their 3D length.
pub fn outline_side(mesh: &Mesh, outline: &[u32], count: usize) -> crate::flatten::rim::Chain {
    let n = outline.len();
    let edges: Vec<[u32; 2]> = (0..count)
        .map(|i| [outline[i], outline[(i + 1) % n]])
        .collect();
    let length = edges
        .iter()
        .map(|&[a, b]| {
            crate::geometry::dist3(mesh.positions[a as usize], mesh.positions[b as usize])
        })
        .sum();
    crate::flatten::rim::Chain { edges, length }
}
