//! The indexed triangle mesh every stage works on, and its file formats.
//!
//! A [`Mesh`] is two flat arrays: vertex positions and triangles as vertex
//! indices. Readers return a welded, cleaned mesh (no degenerate, duplicate or
//! unreferenced elements); orientation is made consistent by
//! [`crate::topology`], which needs adjacency.
//!
//! Reading is two steps: a format parser ([`stl`], [`obj`], [`ply`], [`off`])
//! turns bytes into indexed triangles, checking every header count against
//! the file size and the limits before it allocates; then [`clean`] welds
//! coincident vertices and drops degenerate, duplicate and unreferenced
//! elements, counting each. The parsers are small and hand-written (fuzzed by
//! `tests/it/fuzz_readers.rs`) because they must refuse bad counts before
//! allocating and report the file and line of every problem.
use std::io::Read;
use std::path::Path;
use std::time::Instant;

use crate::error::{Error, InputProblem, Result};

mod clean;
mod obj;
mod off;
mod ply;
mod stl;
mod text;
mod units;
mod weld;
mod write;

pub use units::{PLAUSIBLE_MM, Units};

pub use write::{
    PlyColors, PlyEncoding, write_obj, write_obj_to, write_off, write_off_to, write_ply,
    write_ply_to, write_stl, write_stl_to,
};

/// An indexed triangle mesh in input units (`[mesh] units`, millimetres by
/// default).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<[f64; 3]>,
    /// Triangles as indices into `positions`, counter-clockwise seen from the
    /// side the normal points to.
    pub triangles: Vec<[u32; 3]>,
}

#[cfg(test)]
impl Mesh {
    /// The unit square in the plane z = 0, as two triangles: the smallest
    /// disk with a known flattening, for the unit tests (here, where the
    /// modules that test with it import already).
    pub(crate) fn unit_square() -> Self {
        Self {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        }
    }
}

impl Mesh {
    pub fn new(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Self {
        Self {
            positions,
            triangles,
        }
    }

    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Area of triangle `f`.
    pub fn triangle_area(&self, f: usize) -> f64 {
        let [a, b, c] = self.corners(f);
        let n = cross(sub(b, a), sub(c, a));
        0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
    }

    /// Keeps the triangles for which `keep(f)` holds, and the vertices
    /// they use (in their order).
    pub fn retain_triangles(&mut self, mut keep: impl FnMut(usize) -> bool) {
        let mut f = 0;
        self.triangles.retain(|_| {
            f += 1;
            keep(f - 1)
        });
        clean::drop_unreferenced(&mut self.positions, &mut self.triangles);
    }

    /// The three corner positions of triangle `f`.
    #[inline]
    pub fn corners(&self, f: usize) -> [[f64; 3]; 3] {
        let [a, b, c] = self.triangles[f];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(u: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

/// Limits and welding applied while reading. Every count read from a file is
/// checked against the file's size and these limits before it allocates.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReadOptions {
    /// Files larger than this are refused before they are read.
    pub max_bytes: u64,
    /// Meshes with more triangles than this are refused before allocating.
    pub max_triangles: u64,
    /// Vertices closer than this (input units) are welded into one; 0 welds
    /// only exactly coincident positions.
    pub weld_tolerance: f64,
    /// The unit of the file's coordinates.
    pub units: Units,
    /// Connected components with less than this share of the whole area
    /// are scan debris (loose shards, specks, fins split off at
    /// non-manifold edges): reported and left out of the segments.
    pub min_component_share: f64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            max_bytes: 1 << 30,
            max_triangles: 10_000_000,
            weld_tolerance: 0.0,
            units: Units::Mm,
            min_component_share: 0.005,
        }
    }
}

/// The mesh file formats flatcut reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// STL, binary or ASCII (told apart by the size equation 84 + 50·n,
    /// then by `solid` and no NUL byte).
    Stl,
    /// Wavefront OBJ.
    Obj,
    /// Stanford PLY, ASCII or binary of either byte order.
    Ply,
    /// Object File Format (also COFF, NOFF, ... headers).
    Off,
}

impl Format {
    /// The format named by the file's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "stl" => Some(Format::Stl),
            "obj" => Some(Format::Obj),
            "ply" => Some(Format::Ply),
            "off" => Some(Format::Off),
            _ => None,
        }
    }
}

/// What reading a file found and changed.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ReadReport {
    /// Size of the file in bytes.
    pub bytes: u64,
    /// Vertices as stored in the file (for STL, three per triangle).
    pub raw_vertices: usize,
    /// Triangles in the file after fan-triangulating polygons.
    pub raw_triangles: usize,
    /// Vertices merged away by welding.
    pub welded: usize,
    /// Triangles removed because two corners are the same vertex or the area is zero.
    pub degenerate_removed: usize,
    /// Triangles removed because an earlier one has the same three vertices.
    pub duplicate_removed: usize,
    /// Vertices removed because no triangle uses them.
    pub unreferenced_removed: usize,
    /// Wall time of reading, parsing and cleaning, in milliseconds.
    pub read_ms: f64,
}

/// Indexed triangles as a parser found them, before cleaning.
#[derive(Debug, Default)]
struct Parsed {
    positions: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
    /// Vertices as stored in the file (differs from `positions.len()` when the
    /// parser welded exactly coincident corners itself, as STL's does).
    raw_vertices: usize,
    /// True when `positions` holds no two exactly coincident points already.
    exactly_welded: bool,
    /// The faces of more than three corners ([`fan_face`]).
    polygons: Vec<Polygon>,
}

/// Reads a mesh file, format by extension, and cleans it (see [`read_bytes`]).
pub fn read(path: &Path, opts: &ReadOptions) -> Result<(Mesh, ReadReport)> {
    let start = Instant::now();
    let input = |problem| Error::Input {
        file: path.to_path_buf(),
        problem,
    };
    let format = Format::from_path(path).ok_or_else(|| {
        let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
        input(InputProblem::UnknownFormat(ext.unwrap_or_default()))
    })?;
    let io = |e| input(InputProblem::Io(e));
    let file = std::fs::File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    check_byte_limit(len, opts).map_err(input)?;
    // Read at most one byte past the limit, in case the file grew since.
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(opts.max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(io)?;
    let (mesh, mut report) = read_bytes(&bytes, format, path, opts)?;
    report.read_ms = start.elapsed().as_secs_f64() * 1e3;
    Ok((mesh, report))
}

/// Parses `bytes` as `format` and cleans the result: welds coincident
/// vertices (within `opts.weld_tolerance`), then removes degenerate and
/// duplicate triangles and unreferenced vertices. `name` only labels errors.
pub fn read_bytes(
    bytes: &[u8],
    format: Format,
    name: &Path,
    opts: &ReadOptions,
) -> Result<(Mesh, ReadReport)> {
    let start = Instant::now();
    // A text format that cannot make sense of what it was given says what
    // that is when it can tell (gzip, UTF-16, binary), instead of the
    // problem the parse ran into ("the mesh has no triangles": OBJ skips
    // what it does not know). Only a refusal is renamed: a file that
    // reads is never refused for what it looks like.
    let text = match format {
        Format::Obj => Some("OBJ"),
        Format::Off => Some("OFF"),
        // (PLY checks its magic line; STL's binary form holds NULs)
        Format::Ply | Format::Stl => None,
    };
    let input = |problem| Error::Input {
        file: name.to_path_buf(),
        problem: match problem {
            InputProblem::NoTriangles
            | InputProblem::NotAMesh(_)
            | InputProblem::Malformed(_)
            | InputProblem::Truncated(_) => text
                .and_then(|f| text::not_text(bytes, f))
                .unwrap_or(problem),
            problem => problem,
        },
    };
    check_byte_limit(bytes.len() as u64, opts).map_err(input)?;
    if bytes.is_empty() {
        return Err(input(InputProblem::Empty));
    }
    let mut parsed = match format {
        Format::Stl => stl::parse(bytes, opts),
        Format::Off => off::parse(bytes, opts),
        Format::Obj => obj::parse(bytes, opts),
        Format::Ply => ply::parse(bytes, opts),
    }
    .map_err(input)?;
    let polygons = std::mem::take(&mut parsed.polygons);
    untangle(&mut parsed, &polygons).map_err(input)?;
    let raw_vertices = parsed.raw_vertices;
    let raw_triangles = parsed.triangles.len();
    let (mesh, counts) = clean::clean(parsed, opts.weld_tolerance).map_err(input)?;
    let report = ReadReport {
        bytes: bytes.len() as u64,
        raw_vertices,
        raw_triangles,
        welded: counts.welded,
        degenerate_removed: counts.degenerate,
        duplicate_removed: counts.duplicate,
        unreferenced_removed: counts.unreferenced,
        read_ms: start.elapsed().as_secs_f64() * 1e3,
    };
    tracing::debug!(
        file = %name.display(),
        vertices = mesh.vertex_count(),
        triangles = mesh.triangle_count(),
        welded = report.welded,
        ms = report.read_ms,
        "read mesh"
    );
    Ok((mesh, report))
}

fn check_byte_limit(len: u64, opts: &ReadOptions) -> Result<(), InputProblem> {
    if len > opts.max_bytes {
        return Err(InputProblem::OverLimit {
            what: "file size in bytes",
            actual: len,
            limit: opts.max_bytes,
        });
    }
    Ok(())
}

/// Refuses a triangle count over the limit; parsers call it before allocating.
/// Triangles are indexed by `u32`, which bounds the limit too.
fn check_triangle_limit(count: u64, opts: &ReadOptions) -> Result<(), InputProblem> {
    let limit = opts.max_triangles.min(u64::from(u32::MAX));
    if count > limit {
        return Err(InputProblem::OverLimit {
            what: "triangle count",
            actual: count,
            limit,
        });
    }
    Ok(())
}

/// Fan-triangulates a polygon around its first vertex.
fn fan(polygon: &[u32], triangles: &mut Vec<[u32; 3]>) {
    if let Some((&first, rest)) = polygon.split_first() {
        triangles.extend(rest.windows(2).map(|w| [first, w[0], w[1]]));
    }
}

/// [`fan`] of face `face` of the file, remembered in `polygons` where it
/// has more than three corners: [`untangle`] checks those once the
/// positions are known.
fn fan_face(
    face: u64,
    polygon: &[u32],
    triangles: &mut Vec<[u32; 3]>,
    polygons: &mut Vec<Polygon>,
) {
    if polygon.len() > 3 {
        polygons.push(Polygon {
            face,
            first: triangles.len(),
            corners: polygon.len(),
        });
    }
    fan(polygon, triangles);
}

/// A face of more than three corners, as [`fan_face`] laid it into the
/// triangles from `first`.
#[derive(Debug, Clone, Copy)]
struct Polygon {
    face: u64,
    first: usize,
    corners: usize,
}

/// Triangulates again, by ear clipping (earcut on the polygon turned into
/// its plane), each polygon whose fan folds: one of its triangles faces
/// against the polygon's (Newell) normal, as from a concave corner. A fan
/// of a concave polygon overlaps itself: a 40-corner star read so had
/// 9.6 times its area, and was published as `cuttable` (adversarial
/// run). A polygon that crosses itself, so that ear clipping does not
/// cover its area exactly, is refused. Convex polygons keep their fan.
fn untangle(parsed: &mut Parsed, polygons: &[Polygon]) -> Result<(), InputProblem> {
    let mut cutter = earcut::Earcut::new();
    let (mut corners, mut flat, mut ears) = (Vec::new(), Vec::new(), Vec::<u32>::new());
    for p in polygons {
        let fan = &parsed.triangles[p.first..p.first + p.corners - 2];
        corners.clear();
        corners.extend_from_slice(&fan[0]);
        corners.extend(fan[1..].iter().map(|t| t[2]));
        let at = |v: u32| parsed.positions[v as usize];
        let normal = newell(corners.iter().map(|&v| at(v)));
        let (mut against, mut spread) = (false, 0.0);
        for t in fan {
            let [a, b, c] = t.map(at);
            let n = cross(sub(b, a), sub(c, a));
            // (a fan triangle of no area, at a repeated or collinear
            // corner, folds nothing: cleaning drops it)
            against |= n[0] * normal[0] + n[1] * normal[1] + n[2] * normal[2] < 0.0;
            spread += (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        }
        // a polygon whose vector area is nothing beside its triangles'
        // (a bow tie) crosses itself whichever way its fan turns
        let no_area = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2])
            .sqrt()
            <= 1e-9 * spread;
        let folds = against || (spread > 0.0 && no_area);
        if !folds {
            continue;
        }
        let points: Vec<[f64; 3]> = corners.iter().map(|&v| at(v)).collect();
        let crosses = || InputProblem::SelfCrossing {
            face: p.face,
            corners: p.corners,
        };
        if !earcut::utils3d::project3d_to_2d(&points, points.len(), &mut flat) {
            return Err(crosses());
        }
        cutter.earcut(flat.iter().copied(), &[] as &[u32], &mut ears);
        if ears.len() != 3 * (p.corners - 2)
            || earcut::deviation(flat.iter().copied(), &[] as &[u32], &ears) > 1e-9
        {
            return Err(crosses());
        }
        for (t, ear) in parsed.triangles[p.first..p.first + p.corners - 2]
            .iter_mut()
            .zip(ears.chunks_exact(3))
        {
            *t = [ear[0], ear[1], ear[2]].map(|k| corners[k as usize]);
        }
    }
    Ok(())
}

/// The Newell normal of a polygon's corners (its vector area, doubled).
fn newell(points: impl Iterator<Item = [f64; 3]> + Clone) -> [f64; 3] {
    let mut n = [0.0; 3];
    let next = points.clone().skip(1).chain(points.clone().take(1));
    for (p, q) in points.zip(next) {
        n[0] += (p[1] - q[1]) * (p[2] + q[2]);
        n[1] += (p[2] - q[2]) * (p[0] + q[0]);
        n[2] += (p[0] - q[0]) * (p[1] + q[1]);
    }
    n
}
