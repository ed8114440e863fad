//! The crate's typed errors. Every error that input can cause names the file
//! and says what is wrong with it, in one line.
use std::path::PathBuf;

/// What is wrong with an input mesh file.
#[derive(Debug, thiserror::Error)]
pub enum InputProblem {
    #[error("the file is empty")]
    Empty,
    #[error("{0}")]
    Malformed(String),
    #[error("the mesh has no triangles")]
    NoTriangles,
    #[error("unsupported file extension {0:?} (expected stl, obj, ply or off)")]
    UnknownFormat(String),
    #[error("{what} is {actual}, over the configured limit of {limit}")]
    OverLimit {
        what: &'static str,
        actual: u64,
        limit: u64,
    },
    #[error("read failed: {0}")]
    Io(#[from] std::io::Error),
    /// The bytes are not any variant of the format the extension names.
    #[error("not a mesh file: {0}")]
    NotAMesh(String),
    /// The file ends before the data its header or syntax announced.
    #[error("truncated: {0}")]
    Truncated(String),
    /// The file goes on past the data its header declared.
    #[error("data past the end: {0}")]
    TrailingData(String),
    /// A count in the header cannot fit in the file: refused before allocating.
    #[error("{what} count {count} needs at least {needed} bytes but only {available} follow")]
    CountBeyondFile {
        what: &'static str,
        count: u64,
        needed: u64,
        available: u64,
    },
    /// A face refers to a vertex that does not exist (or to index 0 in OBJ).
    #[error("face {face} refers to vertex {index}, but the file has {vertices} vertices")]
    IndexOutOfRange {
        face: u64,
        index: i64,
        vertices: u64,
    },
    /// A polygon face that crosses itself (or is not flat enough to lay
    /// into its plane): no triangulation of it covers its area once.
    #[error(
        "face {face}, a polygon of {corners} corners, crosses itself: triangulate it in the exporter"
    )]
    SelfCrossing { face: u64, corners: usize },
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate ({value})")]
    NonFinite { vertex: u64, value: f64 },
    /// A vertex coordinate so large that areas computed from it overflow.
    #[error(
        "vertex {vertex} has a coordinate {value:e} beyond ±{limit:e}: its areas would overflow (wrong units or a corrupt file?)"
    )]
    OutOfRange { vertex: u64, value: f64, limit: f64 },
    /// The mesh is too small to compute with (`mesh::MIN_EXTENT`).
    #[error(
        "the mesh is {extent:e} units across, below {limit:e}: its areas would underflow to 0 (wrong units or a corrupt file?)"
    )]
    TooSmall { extent: f64, limit: f64 },
}

/// The crate's error type.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An input mesh could not be read or is not usable.
    #[error("{}: {problem}", file.display())]
    Input {
        file: PathBuf,
        problem: InputProblem,
    },
    /// A segment could not be flattened (a `flatten::FlattenError`, which
    /// converts into this).
    #[error(transparent)]
    Flatten(Box<dyn std::error::Error + Send + Sync>),
    /// A file flatcut wrote earlier (a finished job's pattern, read back
    /// by `flatcut nest`) could not be read or is not what it wrote.
    #[error("{}: cannot read: {message}", file.display())]
    Read { file: PathBuf, message: String },
    /// Writing an output failed.
    #[error("{}: cannot write: {source}", file.display())]
    Output {
        file: PathBuf,
        source: std::io::Error,
    },
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
