//! The whole configuration, one TOML file. Every key has a default, so an empty
//! file (or none) runs out of the box; an unknown key is an error that names it
//! (`deny_unknown_fields` on every section), because a misspelt key silently
//! falling back to its default is the worst kind of configuration bug.
//!
//! Each section is a struct with `#[serde(default)]`: a stage adds its own
//! section by adding one field to [`Config`] holding its parameter struct.
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::mesh::{ReadOptions, Units};
use crate::report::Accept;

/// Why a configuration file was refused.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{}: cannot read: {source}", file.display())]
    Read {
        file: PathBuf,
        source: std::io::Error,
    },
    /// Syntax errors, unknown keys and wrong types; toml's message names the
    /// key and the line.
    #[error("{}: {message}", file.display())]
    Parse { file: PathBuf, message: String },
    #[error("{}: {key}: {problem}", file.display())]
    Invalid {
        file: PathBuf,
        key: &'static str,
        problem: String,
    },
}

/// `jobs.workers` above this many per core is refused: each worker holds a
/// whole job's meshes and systems in memory, and beyond the cores they only
/// wait for each other.
const MAX_WORKERS_PER_CORE: usize = 4;

/// The closest notches a pattern may ask for, mm: one per 1e-12 mm of seam
/// took 24 GB before the kernel killed the job (adversarial run); a
/// cutter cannot place two notches closer anyway.
pub const MIN_NOTCH_SPACING_MM: f64 = 1.0;

/// The largest seam allowance or sheet thickness, mm: a thickness of 1e9
/// mm laid the mid-surface out past any size and ran out of memory
/// (adversarial run); no sheet cut flat is a metre thick.
pub const MAX_SHEET_MM: f64 = 1000.0;

/// `nest.time_limit_ms` above a minute is refused: the nest runs inside a
/// job, and a job's throughput should not hang on it.
const MAX_NEST_MS: u64 = 60_000;

/// A `log.level` filter: comma-separated directives, each a level or
/// `target=level` (tracing's `EnvFilter` would take an unknown word as a
/// target and then log nothing).
fn check_log_filter(filter: &str) -> Result<(), String> {
    const LEVELS: [&str; 6] = ["off", "error", "warn", "info", "debug", "trace"];
    let directives: Vec<&str> = filter
        .split(',')
        .map(str::trim)
        .filter(|d| !d.is_empty())
        .collect();
    if directives.is_empty() {
        return Err("empty: name a level (off, error, warn, info, debug, trace)".to_owned());
    }
    for d in directives {
        let level = d.rsplit_once('=').map_or(d, |(_, l)| l);
        if !LEVELS.iter().any(|l| l.eq_ignore_ascii_case(level)) {
            return Err(format!(
                "{d:?} is neither a level (off, error, warn, info, debug, trace) nor target=level"
            ));
        }
    }
    tracing_subscriber::EnvFilter::try_new(filter)
        .map(drop)
        .map_err(|e| e.to_string())
}

/// The effective configuration.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    pub paths: Paths,
    pub watch: Watch,
    pub jobs: Jobs,
    pub log: Log,
    pub mesh: MeshSection,
    pub features: crate::features::FeatureParams,
    pub cut: crate::cut::CutParams,
    pub flatten: crate::flatten::FlattenParams,
    pub refine: crate::params::RefineParams,
    pub pattern: crate::params::PatternParams,
    pub nest: crate::nest::NestParams,
    /// Keys of an earlier release that were read under their new names
    /// ([`Config::log_moved`] logs them).
    #[serde(skip)]
    pub moved: Vec<MovedKey>,
}

/// A key read under its new name: `[from_section] from` is now
/// `[to_section] to`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MovedKey {
    pub from_section: &'static str,
    pub from: &'static str,
    pub to_section: &'static str,
    pub to: &'static str,
}

impl std::fmt::Display for MovedKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "[{}] {} is now [{}] {}: it was read as that; rename it (the old name goes in a later release)",
            self.from_section, self.from, self.to_section, self.to
        )
    }
}

/// The keys that moved into `[refine]` when the refinement's policy got its
/// own section; read under the old names for one release.
const MOVED: [MovedKey; 3] = [
    MovedKey {
        from_section: "flatten",
        from: "edge_max_target",
        to_section: "refine",
        to: "edge_max_target",
    },
    MovedKey {
        from_section: "flatten",
        from: "refine_min_gain",
        to_section: "refine",
        to: "min_gain",
    },
    MovedKey {
        from_section: "flatten",
        from: "max_darts",
        to_section: "refine",
        to: "max_darts",
    },
];

/// The daemon's folders. Relative paths resolve against the working directory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Paths {
    pub inbox: PathBuf,
    pub outbox: PathBuf,
    /// Holds `processing/`, `archive/` and the daemon's bookkeeping; one per
    /// instance (two instances may share inbox, outbox and failed, not state).
    pub state: PathBuf,
    pub failed: PathBuf,
    pub logs: PathBuf,
    pub status: PathBuf,
    /// A Prometheus text-format file (for node_exporter's textfile
    /// collector), rewritten atomically with the status; none when unset.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub metrics: Option<PathBuf>,
}

impl Default for Paths {
    fn default() -> Self {
        Self {
            inbox: "var/inbox".into(),
            outbox: "var/outbox".into(),
            state: "var/state".into(),
            failed: "var/failed".into(),
            logs: "var/logs".into(),
            status: "var/status.json".into(),
            metrics: None,
        }
    }
}

/// How the inbox is watched and when a file counts as complete.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Watch {
    /// A file is taken once its size and mtime have not changed for this long
    /// and its mtime is at least this old.
    pub settle_ms: u64,
    /// Full re-listing of the inbox even without events.
    pub rescan_s: u64,
    /// Poll instead of inotify (network shares, where inotify sees nothing).
    pub poll: bool,
    /// Poll interval when `poll` is set.
    pub poll_interval_ms: u64,
    /// Extensions taken from the inbox (compared case-insensitively).
    pub extensions: Vec<String>,
    /// Take NAME only once NAME.done exists (the marker is removed on claim).
    pub require_done_marker: bool,
}

impl Default for Watch {
    fn default() -> Self {
        Self {
            settle_ms: 2000,
            rescan_s: 30,
            poll: false,
            poll_interval_ms: 2000,
            extensions: ["stl", "obj", "ply", "off"].map(String::from).to_vec(),
            require_done_marker: false,
        }
    }
}

/// What happens to the input after a successful job.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OnSuccess {
    Archive,
    Delete,
}

/// What happens to an input whose content (sha256) was already processed
/// successfully under another name. Logged either way.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Duplicates {
    /// Process it again (a new job folder).
    Reprocess,
    /// Do not process it: the input goes where a success goes.
    Skip,
}

/// Workers, retries, limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Jobs {
    /// Job slots: jobs that run at once; 0 means one per core.
    pub workers: usize,
    /// Compute threads of each job slot's own pool (its flattenings and
    /// cuts run on them, never another job's); 0 means one per core.
    pub threads: usize,
    /// Claimed files waiting for a worker, beyond those running.
    pub queue: usize,
    /// Attempts (crashes or timeouts) before a file goes to `failed/`.
    pub max_attempts: u32,
    /// Time limit of one job.
    pub timeout_s: u64,
    /// Files larger than this are refused before they are read.
    pub max_bytes: u64,
    /// Meshes with more triangles than this are refused before allocating.
    pub max_triangles: u64,
    pub on_success: OnSuccess,
    pub duplicates: Duplicates,
    /// On SIGTERM, how long running jobs may take to finish.
    pub shutdown_grace_s: u64,
    /// The lowest verdict that is published ("target", "cuttable", "any");
    /// a job below it goes to `failed/` with its report beside the error
    /// file (and `flatcut segment` exits 1).
    pub accept: Accept,
}

impl Default for Jobs {
    fn default() -> Self {
        let read = ReadOptions::default();
        Self {
            workers: 0,
            threads: 0,
            queue: 4,
            max_attempts: 3,
            timeout_s: 600,
            max_bytes: read.max_bytes,
            max_triangles: read.max_triangles,
            on_success: OnSuccess::Archive,
            duplicates: Duplicates::Reprocess,
            shutdown_grace_s: 30,
            accept: Accept::Cuttable,
        }
    }
}

impl Jobs {
    /// The worker count with 0 resolved to the number of cores.
    pub fn worker_count(&self) -> usize {
        match self.workers {
            0 => cores(),
            n => n,
        }
    }

    /// The compute threads per job slot, 0 resolved to the number of cores.
    pub fn thread_count(&self) -> usize {
        match self.threads {
            0 => cores(),
            n => n,
        }
    }
}

fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Log file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LogFormat {
    Json,
    Text,
}

/// Logging: the file under `paths.logs`, and stderr (always human-readable).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Log {
    pub format: LogFormat,
    /// A tracing filter: `info`, `debug`, `flatcut=debug,info`, ...
    pub level: String,
    /// `flatcut.jsonl` is rotated when it reaches this size.
    pub max_file_bytes: u64,
    /// Rotated files kept (`flatcut.jsonl.1` .. `.N`); older ones are removed.
    pub max_files: usize,
}

impl Default for Log {
    fn default() -> Self {
        Self {
            format: LogFormat::Json,
            level: "info".into(),
            max_file_bytes: 16 << 20,
            max_files: 5,
        }
    }
}

/// Mesh reading options that are not limits (the limits live in `[jobs]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MeshSection {
    /// Vertices closer than this (input units) are welded into one.
    pub weld_tolerance: f64,
    /// The unit of input coordinates: "mm", "cm", "m" or "in".
    pub units: Units,
    /// Components under this share of the area are debris, left out.
    pub min_component_share: f64,
}

impl Default for MeshSection {
    fn default() -> Self {
        let r = ReadOptions::default();
        Self {
            weld_tolerance: r.weld_tolerance,
            units: r.units,
            min_component_share: r.min_component_share,
        }
    }
}

impl Config {
    /// Reads and validates `file`.
    pub fn load(file: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(file).map_err(|source| ConfigError::Read {
            file: file.to_owned(),
            source,
        })?;
        Self::parse(&text, file)
    }

    /// Logs a WARN for every key read under its old name (once the caller's
    /// logging is set up).
    pub fn log_moved(&self, file: &Path) {
        for moved in &self.moved {
            tracing::warn!(file = %file.display(), "{moved}");
        }
    }

    /// Parses and validates TOML text; `file` only names it in errors.
    /// Keys of [`MOVED`] are read under their new names and listed in
    /// [`Config::moved`]; both names at once is an error.
    pub fn parse(text: &str, file: &Path) -> Result<Self, ConfigError> {
        let parse_error = |e: toml::de::Error| {
            let line = e
                .span()
                .map(|s| 1 + text[..s.start.min(text.len())].matches('\n').count());
            ConfigError::Parse {
                file: file.to_owned(),
                message: match line {
                    Some(l) => format!("line {l}: {}", e.message()),
                    None => e.message().to_owned(),
                },
            }
        };
        let mut table: toml::Table = toml::from_str(text).map_err(parse_error)?;
        let mut moved = Vec::new();
        for m in MOVED {
            let Some(value) = table
                .get_mut(m.from_section)
                .and_then(|v| v.as_table_mut())
                .and_then(|t| t.remove(m.from))
            else {
                continue;
            };
            let to = table
                .entry(m.to_section)
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            let Some(to) = to.as_table_mut() else {
                continue; // not a table: the typed parse below says so
            };
            if to.contains_key(m.to) {
                return Err(ConfigError::Parse {
                    file: file.to_owned(),
                    message: format!(
                        "[{}] {} and [{}] {} are the same key (the first is its old name): keep one",
                        m.from_section, m.from, m.to_section, m.to
                    ),
                });
            }
            to.insert(m.to.to_owned(), value);
            moved.push(m);
        }
        // without moved keys the text itself is parsed, so errors keep
        // their line numbers
        let mut config: Self = if moved.is_empty() {
            toml::from_str(text).map_err(parse_error)?
        } else {
            toml::Value::Table(table).try_into().map_err(parse_error)?
        };
        config.moved = moved;
        config.validate(file)?;
        Ok(config)
    }

    /// Checks values the types allow but the service cannot use; `file`
    /// names the source in the error (the key is named too).
    pub fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        let invalid = |key, problem: &str| ConfigError::Invalid {
            file: file.to_owned(),
            key,
            problem: problem.to_owned(),
        };
        if self.jobs.max_attempts == 0 {
            return Err(invalid("jobs.max_attempts", "must be at least 1"));
        }
        if self.jobs.timeout_s == 0 {
            return Err(invalid("jobs.timeout_s", "must be at least 1"));
        }
        if self.watch.rescan_s == 0 {
            return Err(invalid("watch.rescan_s", "must be at least 1"));
        }
        if self.watch.poll_interval_ms == 0 {
            return Err(invalid("watch.poll_interval_ms", "must be at least 1"));
        }
        if self.watch.extensions.is_empty() {
            return Err(invalid("watch.extensions", "must list at least one"));
        }
        if let Some(e) = self
            .watch
            .extensions
            .iter()
            .find(|e| e.is_empty() || e.contains(['.', '/']))
        {
            return Err(invalid(
                "watch.extensions",
                &format!("{e:?} is not an extension (write \"stl\", not \".stl\")"),
            ));
        }
        if !(self.mesh.weld_tolerance >= 0.0 && self.mesh.weld_tolerance.is_finite()) {
            return Err(invalid("mesh.weld_tolerance", "must be finite and >= 0"));
        }
        if !(0.0..1.0).contains(&self.mesh.min_component_share) {
            return Err(invalid("mesh.min_component_share", "must be in [0, 1)"));
        }
        if self.log.max_file_bytes < 4096 {
            return Err(invalid("log.max_file_bytes", "must be at least 4096"));
        }
        check_log_filter(&self.log.level).map_err(|p| invalid("log.level", &p))?;
        let cores = cores();
        for (key, n) in [
            ("jobs.workers", self.jobs.workers),
            ("jobs.threads", self.jobs.threads),
        ] {
            if n > MAX_WORKERS_PER_CORE * cores {
                return Err(invalid(
                    key,
                    &format!(
                        "{n} is more than {MAX_WORKERS_PER_CORE} per core of this machine ({cores} cores: at most {}); 0 means one per core",
                        MAX_WORKERS_PER_CORE * cores
                    ),
                ));
            }
        }
        for (key, x) in [
            ("refine.edge_max_target", self.refine.edge_max_target),
            ("refine.unusable_edge_p99", self.refine.unusable_edge_p99),
            ("refine.seam_tolerance", self.refine.seam_tolerance),
        ] {
            if !(x > 0.0 && x.is_finite()) {
                return Err(invalid(key, &format!("{x} must be finite and > 0")));
            }
        }
        let w = self.flatten.seam_weight;
        if !(w >= 0.0 && w.is_finite()) {
            return Err(invalid(
                "flatten.seam_weight",
                &format!("{w} must be finite and >= 0 (0: seams not held)"),
            ));
        }
        let gain = self.refine.min_gain;
        if !(0.0..1.0).contains(&gain) {
            return Err(invalid(
                "refine.min_gain",
                &format!("{gain} must be in [0, 1) (a share of the error a change must remove)"),
            ));
        }
        for (key, mm) in [
            ("pattern.seam_allowance_mm", self.pattern.seam_allowance_mm),
            ("pattern.notch_spacing_mm", self.pattern.notch_spacing_mm),
            ("pattern.thickness_mm", self.pattern.thickness_mm),
        ] {
            if !(mm >= 0.0 && mm.is_finite()) {
                return Err(invalid(key, &format!("{mm} must be finite and >= 0")));
            }
        }
        if self.pattern.notch_spacing_mm < MIN_NOTCH_SPACING_MM {
            return Err(invalid(
                "pattern.notch_spacing_mm",
                &format!(
                    "must be at least {MIN_NOTCH_SPACING_MM} mm (the notches at a seam's ends are always there)"
                ),
            ));
        }
        for (key, mm) in [
            ("pattern.seam_allowance_mm", self.pattern.seam_allowance_mm),
            ("pattern.thickness_mm", self.pattern.thickness_mm),
        ] {
            if mm > MAX_SHEET_MM {
                return Err(invalid(
                    key,
                    &format!("{mm} must be at most {MAX_SHEET_MM} mm"),
                ));
            }
        }
        for (key, x) in [
            ("flatten.arap_tolerance", self.flatten.arap_tolerance),
            (
                "flatten.fallback_tolerance",
                self.flatten.fallback_tolerance,
            ),
        ] {
            if !(x > 0.0 && x.is_finite()) {
                return Err(invalid(key, &format!("{x} must be finite and > 0")));
            }
        }
        let p = &self.paths;
        let folders = [
            ("paths.inbox", &p.inbox),
            ("paths.outbox", &p.outbox),
            ("paths.failed", &p.failed),
            ("paths.state", &p.state),
        ];
        for (i, (key, a)) in folders.iter().enumerate() {
            if let Some((other, _)) = folders[i + 1..].iter().find(|(_, b)| b == a) {
                return Err(invalid(
                    key,
                    &format!(
                        "is the same folder as {other} ({}): a job's outputs or a failed input would be taken again as new input",
                        a.display()
                    ),
                ));
            }
        }
        if self.pattern.surface == crate::surface::Surface::Mid && self.pattern.thickness_mm == 0.0
        {
            return Err(invalid(
                "pattern.surface",
                "\"mid\" needs pattern.thickness_mm > 0 (the mid-surface of a sheet of no thickness is the scan)",
            ));
        }
        let nest = &self.nest;
        for (key, v) in [
            ("nest.sheet_width_mm", nest.sheet_width_mm),
            ("nest.spacing_mm", nest.spacing_mm),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(invalid(key, &format!("{v} must be finite and >= 0")));
            }
        }
        if nest.sheet_width_mm > crate::nest::MAX_LENGTH_MM {
            return Err(invalid(
                "nest.sheet_width_mm",
                &format!(
                    "{} must be at most {} mm (the nest works in f32)",
                    nest.sheet_width_mm,
                    crate::nest::MAX_LENGTH_MM
                ),
            ));
        }
        if !(1..=MAX_NEST_MS).contains(&nest.time_limit_ms) {
            return Err(invalid(
                "nest.time_limit_ms",
                &format!("{} must be in 1..={MAX_NEST_MS}", nest.time_limit_ms),
            ));
        }
        if nest.enabled() && 2.0 * nest.spacing_mm >= nest.sheet_width_mm {
            return Err(invalid(
                "nest.spacing_mm",
                "twice the spacing (one to each edge) leaves no sheet width",
            ));
        }
        for (key, n) in [
            ("cut.max_segments", self.cut.max_segments),
            ("cut.degree", self.cut.degree),
        ] {
            if n == 0 {
                return Err(invalid(key, "must be at least 1"));
            }
        }
        // a crossing snaps to the nearer end: beyond half the edge both
        // ends would claim it
        if !(0.0..=0.5).contains(&self.cut.snap) {
            return Err(invalid("cut.snap", "must be in [0, 0.5]"));
        }
        // a triangle's smallest angle is at most 60°
        if !(0.0..60.0).contains(&self.cut.min_angle_deg) {
            return Err(invalid("cut.min_angle_deg", "must be in [0, 60)"));
        }
        Ok(())
    }

    /// The keys (`section.key`) whose values differ between `self` and `other`.
    pub fn changed_keys(&self, other: &Config) -> Vec<String> {
        let table = |c: &Config| match toml::Value::try_from(c) {
            Ok(toml::Value::Table(t)) => t,
            _ => toml::Table::new(),
        };
        let (a, b) = (table(self), table(other));
        let empty = toml::Table::new();
        let mut changed = Vec::new();
        let sections: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
        for section in sections {
            let section_of = |t: &toml::Table| match t.get(section) {
                Some(toml::Value::Table(s)) => s.clone(),
                _ => empty.clone(),
            };
            let (x, y) = (section_of(&a), section_of(&b));
            let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            changed.extend(
                keys.into_iter()
                    .filter(|k| x.get(*k) != y.get(*k))
                    .map(|k| format!("{section}.{k}")),
            );
        }
        changed
    }

    /// The effective configuration as TOML, defaults filled in.
    pub fn to_toml(&self) -> String {
        // Serialising plain structs of strings, numbers and lists cannot fail.
        toml::to_string(self).unwrap_or_default()
    }

    /// The reading options of a job: limits from `[jobs]`, welding from `[mesh]`.
    pub fn read_options(&self) -> ReadOptions {
        ReadOptions {
            max_bytes: self.jobs.max_bytes,
            max_triangles: self.jobs.max_triangles,
            weld_tolerance: self.mesh.weld_tolerance,
            units: self.mesh.units,
            min_component_share: self.mesh.min_component_share,
        }
    }

    /// The pipeline's parameters for one job.
    pub fn job_params(&self) -> crate::params::JobParams {
        crate::params::JobParams {
            read: self.read_options(),
            features: self.features.clone(),
            cut: self.cut.clone(),
            flatten: self.flatten.clone(),
            refine: self.refine.clone(),
            pattern: self.pattern.clone(),
            nest: self.nest.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Config, ConfigError> {
        Config::parse(text, Path::new("test.toml"))
    }

    #[test]
    fn empty_file_gives_the_contract_defaults() {
        let c = parse("").unwrap();
        assert_eq!(c, Config::default());
        assert_eq!(c.paths.inbox, PathBuf::from("var/inbox"));
        assert_eq!(c.watch.settle_ms, 2000);
        assert_eq!(c.watch.rescan_s, 30);
        assert_eq!(c.jobs.max_attempts, 3);
        assert_eq!(c.jobs.timeout_s, 600);
        assert_eq!(c.jobs.max_bytes, 1_073_741_824);
        assert_eq!(c.jobs.max_triangles, 10_000_000);
        assert_eq!(c.jobs.on_success, OnSuccess::Archive);
        assert_eq!(c.log.format, LogFormat::Json);
    }

    #[test]
    fn unknown_key_is_an_error_naming_it() {
        let e = parse("[watch]\nsettle_msec = 5\n").unwrap_err().to_string();
        assert!(e.contains("settle_msec"), "{e}");
        let e = parse("[nonsense]\n").unwrap_err().to_string();
        assert!(e.contains("nonsense"), "{e}");
    }

    #[test]
    fn a_mid_surface_needs_a_thickness() {
        let e = parse("[pattern]\nsurface = \"mid\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("pattern.surface"), "{e}");
        let e = parse("[pattern]\nthickness_mm = -1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("pattern.thickness_mm"), "{e}");
        let c =
            parse("[pattern]\nthickness_mm = 8\nsurface = \"mid\"\nside = \"normals\"\n").unwrap();
        assert_eq!(c.pattern.surface, crate::surface::Surface::Mid);
        assert_eq!(c.pattern.side, crate::surface::Side::Normals);
    }

    #[test]
    fn wrong_type_and_bad_values_are_refused() {
        assert!(parse("[jobs]\nworkers = \"two\"\n").is_err());
        assert!(parse("[jobs]\non_success = \"shred\"\n").is_err());
        let e = parse("[jobs]\nmax_attempts = 0\n").unwrap_err().to_string();
        assert!(e.contains("jobs.max_attempts"), "{e}");
        let e = parse("[pattern]\nseam_allowance_mm = -1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("pattern.seam_allowance_mm"), "{e}");
        for bad in [
            "[pattern]\nnotch_spacing_mm = 0\n",
            "[pattern]\nnotch_spacing_mm = 1e-12\n",
        ] {
            let e = parse(bad).unwrap_err().to_string();
            assert!(e.contains("pattern.notch_spacing_mm"), "{e}");
        }
        // values that passed and ran the job out of memory, or panicked
        for (bad, key) in [
            (
                "[pattern]\nthickness_mm = 1e9\nsurface = \"mid\"\n",
                "pattern.thickness_mm",
            ),
            (
                "[pattern]\nseam_allowance_mm = 1e6\n",
                "pattern.seam_allowance_mm",
            ),
            ("[nest]\nsheet_width_mm = 1e39\n", "nest.sheet_width_mm"),
            (
                "[flatten]\narap_tolerance = nan\n",
                "flatten.arap_tolerance",
            ),
            (
                "[paths]\ninbox = \"/srv/x\"\noutbox = \"/srv/x/\"\n",
                "paths.inbox",
            ),
            ("[paths]\nfailed = \"var/inbox\"\n", "paths.inbox"),
        ] {
            let e = parse(bad).unwrap_err().to_string();
            assert!(e.contains(key), "{bad}: {e}");
        }
        assert!(parse("[pattern]\ngrain = \"w\"\n").is_err());
        let e = parse("[watch]\nextensions = [\".stl\"]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("watch.extensions"), "{e}");
    }

    #[test]
    fn log_filters_are_levels_or_target_levels() {
        for ok in [
            "info",
            "WARN",
            "flatcut=debug,info",
            "flatcut::daemon=trace, warn",
        ] {
            assert_eq!(check_log_filter(ok), Ok(()), "{ok}");
        }
        for bad in ["loud", "", " , ", "flatcut=loud", "info,chatty"] {
            assert!(check_log_filter(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn limits_reach_the_read_options() {
        let c = parse("[jobs]\nmax_bytes = 10\nmax_triangles = 20\n[mesh]\nweld_tolerance = 0.5\n")
            .unwrap();
        let r = c.read_options();
        assert_eq!(
            (r.max_bytes, r.max_triangles, r.weld_tolerance),
            (10, 20, 0.5)
        );
    }

    #[test]
    fn printed_config_parses_back_to_itself() {
        let c = parse("[jobs]\nworkers = 3\n[watch]\npoll = true\n").unwrap();
        assert_eq!(parse(&c.to_toml()).unwrap(), c);
    }

    #[test]
    fn changed_keys_name_section_and_key() {
        let a = parse("[jobs]\nworkers = 2\n").unwrap();
        let b = parse("[jobs]\nworkers = 3\n[watch]\nextensions = [\"off\"]\n").unwrap();
        assert_eq!(a.changed_keys(&b), ["jobs.workers", "watch.extensions"]);
        assert!(a.changed_keys(&a).is_empty());
    }

    #[test]
    fn nest_keys_are_checked() {
        let c =
            parse("[nest]\nsheet_width_mm = 0\nrotations = \"0,180\"\nmirror = true\n").unwrap();
        assert!(!c.nest.enabled());
        assert_eq!(c.nest.rotations, crate::nest::Rotations::Grain);
        assert!(c.job_params().nest.mirror);
        for (bad, key) in [
            ("[nest]\nsheet_width_mm = -1\n", "nest.sheet_width_mm"),
            ("[nest]\ntime_limit_ms = 0\n", "nest.time_limit_ms"),
            (
                "[nest]\nsheet_width_mm = 5\nspacing_mm = 3\n",
                "nest.spacing_mm",
            ),
        ] {
            let e = parse(bad).unwrap_err().to_string();
            assert!(e.contains(key), "{e}");
        }
        assert!(parse("[nest]\nrotations = \"45\"\n").is_err());
    }

    #[test]
    fn shipped_config_file_is_the_defaults() {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/flatcut.toml");
        assert_eq!(Config::load(&file).unwrap(), Config::default());
    }
}
