//! The `flatcut` command line: `segment`, `inspect`, `nest`, `watch`, `check-config`.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use flatcut::features::{self, Features, Threshold};
use flatcut::load::{Loaded, load};
use flatcut::mesh::{PlyColors, PlyEncoding, write_ply};

/// `eprintln!` of one line: control characters in what a message names (a
/// file called "a<newline>b.stl") are escaped, so each message stays the
/// one line a log reader or a script expects.
macro_rules! say {
    ($($arg:tt)*) => {
        eprintln!("{}", one_line(&format!($($arg)*)))
    };
}

/// `text` with its control characters escaped (`\n`, `\t`, `\u{1b}`):
/// one line, and no tab but those that separate the fields of
/// `flatcut segment`'s output.
fn one_line(text: &str) -> String {
    let mut line = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() {
            line.extend(c.escape_default());
        } else {
            line.push(c);
        }
    }
    line
}

/// Cut scanned 3D surfaces into quasi-developable segments and flatten them
/// into true-scale 2D patterns.
///
/// Exit codes: 0 ok, 1 a job failed, 2 bad usage or configuration.
#[derive(Parser, Debug)]
#[command(name = "flatcut", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Command-line values that replace the configuration's for one run.
#[derive(clap::Args, Debug)]
struct Overrides {
    /// Stop cutting once there are this many segments ([cut] max_segments, default 8).
    #[arg(long, value_name = "N")]
    max_segments: Option<usize>,
    /// Degree of the cutting curve's polynomial, eq. (20) ([cut] degree, default 3).
    #[arg(long, value_name = "N")]
    degree: Option<usize>,
    /// ε1 for P, eq. (4): a number, "positive", or qX for the X-quantile ([features] eps1).
    #[arg(long, value_name = "EPS", value_parser = parse_threshold)]
    eps1: Option<Threshold>,
    /// ε2 for T, eq. (6), as --eps1 ([features] eps2).
    #[arg(long, value_name = "EPS", value_parser = parse_threshold)]
    eps2: Option<Threshold>,
    /// ε3 for H, eq. (9), as --eps1 ([features] eps3).
    #[arg(long, value_name = "EPS", value_parser = parse_threshold)]
    eps3: Option<Threshold>,
    /// ε4 for ϖ, eq. (12), as --eps1 ([features] eps4, default q0.9).
    #[arg(long, value_name = "EPS", value_parser = parse_threshold)]
    eps4: Option<Threshold>,
    /// Largest relative edge-length error a pattern may have ([refine] edge_max_target, default 0.02).
    #[arg(long, value_name = "X")]
    edge_max_target: Option<f64>,
    /// How segments are made ([cut] method): "refined" (default), "paper" (the paper's cuts alone)
    /// or "blind" (the feature-blind baseline, for evaluations).
    #[arg(long, value_name = "METHOD", value_parser = parse_method)]
    method: Option<flatcut::cut::Method>,
}

/// A `[cut] method` name, as the configuration spells it.
fn parse_method(s: &str) -> Result<flatcut::cut::Method, String> {
    serde::Deserialize::deserialize(toml::Value::String(s.into()))
        .map_err(|_| format!("{s:?}: one of refined, paper, blind"))
}

impl Overrides {
    fn apply(&self, mut c: flatcut::config::Config) -> flatcut::config::Config {
        if let Some(n) = self.max_segments {
            c.cut.max_segments = n;
        }
        if let Some(m) = self.method {
            c.cut.method = m;
        }
        if let Some(n) = self.degree {
            c.cut.degree = n;
        }
        for (set, eps) in [
            (&self.eps1, &mut c.features.eps1),
            (&self.eps2, &mut c.features.eps2),
            (&self.eps3, &mut c.features.eps3),
            (&self.eps4, &mut c.features.eps4),
        ] {
            if let Some(t) = set {
                *eps = *t;
            }
        }
        if let Some(x) = self.edge_max_target {
            c.refine.edge_max_target = x;
        }
        c
    }
}

/// A threshold from the command line: a number, `positive`, or `qX`.
fn parse_threshold(s: &str) -> Result<Threshold, String> {
    let bad = || format!("{s:?}: expected a finite number, \"positive\" or qX with 0 <= X <= 1");
    if s == "positive" {
        Ok(Threshold::Positive)
    } else if let Some(q) = s.strip_prefix('q') {
        let q: f64 = q.parse().map_err(|_| bad())?;
        (0.0..=1.0)
            .contains(&q)
            .then_some(Threshold::Quantile(q))
            .ok_or_else(bad)
    } else {
        // (not NaN or ±inf: a threshold no value is above or below; the
        // config file refuses them too)
        s.parse()
            .ok()
            .filter(|x: &f64| x.is_finite())
            .map(Threshold::Value)
            .ok_or_else(bad)
    }
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Process meshes once: one job folder per input under --out.
    Segment {
        /// Input meshes (STL, OBJ, PLY, OFF).
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Folder that receives one job folder per input.
        #[arg(long)]
        out: PathBuf,
        /// Configuration file (defaults are used without one).
        #[arg(long)]
        config: Option<PathBuf>,
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Print topology and features of one mesh: vertices, edges, triangles,
    /// boundary loops, components, genus, non-manifold elements, what reading
    /// repaired, area, bounding box, Σϖ, FLV, the angle defect, thresholds,
    /// flag counts and timings.
    Inspect {
        /// The mesh to inspect.
        input: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
        /// Configuration file: its [mesh] and [features] sections apply.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Also write the mesh as binary PLY with the feature vertices
        /// coloured red (the rest grey).
        #[arg(long, value_name = "FILE")]
        features_ply: Option<PathBuf>,
    },
    /// Evaluate flatcut on meshes and write one Markdown page: flatcut, the
    /// paper's cuts alone and a feature-blind baseline at the same piece
    /// count (all read back from the report.json each run wrote), the peers
    /// of peer_flatten.py (libigl LSCM, ARAP-20, xatlas) in the same run, and
    /// the curve of worst edge_max against pieces (an SVG beside the page).
    Evaluate {
        /// Meshes to evaluate (default: every mesh in --meshes-dir, then the
        /// dragon scans in --large when present).
        meshes: Vec<PathBuf>,
        #[arg(long, default_value = "../shared/data/meshes")]
        meshes_dir: PathBuf,
        /// Folder of the large meshes (../shared/data/fetch-large.sh).
        #[arg(long, default_value = "large-meshes")]
        large: PathBuf,
        /// The page (the plot evaluation_curve.svg is written beside it).
        #[arg(long, default_value = "docs/EVALUATION.md")]
        out: PathBuf,
        /// Where every run's job folder is kept.
        #[arg(long, default_value = "target/evaluation")]
        work: PathBuf,
        /// Configuration for every run (defaults without one).
        #[arg(long)]
        config: Option<PathBuf>,
        /// A Python with numpy, scipy, trimesh, libigl and xatlas (e.g.
        /// .peers/bin/python, see the README); without it the peers are skipped.
        #[arg(long)]
        python: Option<PathBuf>,
        /// The folder of peer_flatten.py.
        #[arg(long, default_value = "../shared/bench")]
        peer_bench: PathBuf,
        /// max_segments of the curve's points (empty: no curve).
        #[arg(long, value_delimiter = ',', default_value = "4,8,16,32,64")]
        curve: Vec<usize>,
        /// Meshes over this many triangles get no curve.
        #[arg(long, default_value_t = 60000)]
        curve_max_triangles: u64,
        /// Reuse the curve's runs an earlier evaluation left in --work.
        #[arg(long)]
        reuse_curve: bool,
    },
    /// Nest the pieces of finished job folders together on one sheet (a
    /// marker of many jobs): reads each job's patterns/segment_NN.dxf,
    /// writes nest.svg, nest.dxf and nest.json (the placements, pieces
    /// labelled JOB/NN) into --out.
    Nest {
        /// Job folders written by `flatcut segment` or the service.
        #[arg(required = true)]
        jobs: Vec<PathBuf>,
        /// The sheet's width in mm ([nest] sheet_width_mm).
        #[arg(long, value_name = "MM")]
        width: f64,
        /// Folder that receives nest.svg, nest.dxf and nest.json.
        #[arg(long)]
        out: PathBuf,
        /// Configuration file: its [nest] section applies (spacing, rotations, time limit, mirror).
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Run the drop-folder daemon.
    Watch {
        /// Configuration file.
        #[arg(long)]
        config: PathBuf,
    },
    /// Validate a configuration file and print the effective values.
    CheckConfig {
        /// Configuration file.
        file: PathBuf,
    },
}

/// `check-config FILE`: the effective configuration as TOML on stdout, or
/// the reason it is refused on stderr (exit 2).
fn check_config(file: &std::path::Path) -> ExitCode {
    let checked = flatcut::config::Config::load(file).and_then(|config| {
        flatcut::daemon::preflight::check(&config, file, false).map(|()| config)
    });
    match checked {
        Ok(config) => {
            for moved in &config.moved {
                say!("flatcut check-config: WARN {}: {moved}", file.display());
            }
            stdout_result(write!(std::io::stdout(), "{}", config.to_toml()))
        }
        Err(e) => {
            say!("flatcut check-config: {e}");
            ExitCode::from(2)
        }
    }
}

/// `watch --config FILE`: runs the service until SIGTERM (exit 0); a bad
/// configuration exits 2, a fatal error while running exits 1.
fn watch(config: &std::path::Path) -> ExitCode {
    match flatcut::daemon::run(config) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            say!("flatcut watch: {e}");
            ExitCode::from(if e.is_usage() { 2 } else { 1 })
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Segment {
            inputs,
            out,
            config,
            overrides,
        } => segment(&inputs, &out, config.as_deref(), &overrides),
        Command::Inspect {
            input,
            json,
            config,
            features_ply,
        } => inspect(&input, json, config.as_deref(), features_ply.as_deref()),
        Command::Evaluate {
            meshes,
            meshes_dir,
            large,
            out,
            work,
            config,
            python,
            peer_bench,
            curve,
            curve_max_triangles,
            reuse_curve,
        } => {
            let meshes = if meshes.is_empty() {
                let mut all = mesh_files(&meshes_dir);
                all.extend(mesh_files(&large));
                all
            } else {
                meshes
            };
            if meshes.is_empty() {
                say!(
                    "flatcut evaluate: no meshes given and none in {} or {}",
                    meshes_dir.display(),
                    large.display()
                );
                return ExitCode::from(2);
            }
            // as the README runs it, whatever path the binary has
            let args: Vec<String> = std::env::args().skip(1).collect();
            let command = format!("cargo run --release -- {}", args.join(" "));
            let options = flatcut::evaluate::Options {
                meshes,
                page: out,
                work: work.clone(),
                config,
                peers: python.map(|python| flatcut::evaluate::Peers {
                    python,
                    bench: peer_bench,
                    work,
                }),
                curve,
                curve_max_triangles,
                reuse_curve,
                exe: std::env::current_exe().unwrap_or_else(|_| "flatcut".into()),
                command,
            };
            match flatcut::evaluate::evaluate(&options) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    say!("flatcut evaluate: {e:#}");
                    ExitCode::from(1)
                }
            }
        }
        Command::Nest {
            jobs,
            width,
            out,
            config,
        } => nest_jobs(&jobs, width, &out, config.as_deref()),
        Command::Watch { config } => watch(&config),
        Command::CheckConfig { file } => check_config(&file),
    }
}

/// `flatcut nest`: the pieces of all `jobs` (ids numbered through, labels
/// `JOB/NN`) nested on one sheet of `width` mm; one summary line on stdout.
fn nest_jobs(
    jobs: &[PathBuf],
    width: f64,
    out: &std::path::Path,
    config: Option<&std::path::Path>,
) -> ExitCode {
    let mut config = match config.map(flatcut::config::Config::load).transpose() {
        Ok(c) => c.unwrap_or_default(),
        Err(e) => {
            say!("flatcut nest: {e}");
            return ExitCode::from(2);
        }
    };
    if !(width.is_finite() && width > 0.0) {
        say!("flatcut nest: --width {width}: give the sheet's width in mm, above 0");
        return ExitCode::from(2);
    }
    config.nest.sheet_width_mm = width;
    if let Err(e) = config.validate(std::path::Path::new("the command line")) {
        say!("flatcut nest: {e}");
        return ExitCode::from(2);
    }
    let mut pieces = Vec::new();
    for dir in jobs {
        let name = dir
            .file_name()
            .map_or_else(|| "job".into(), |n| n.to_string_lossy().into_owned());
        match flatcut::export::nest::read_job_pieces(dir, &name, pieces.len()) {
            Ok(p) => pieces.extend(p),
            Err(e) => {
                say!("flatcut nest: {e}");
                return ExitCode::from(1);
            }
        }
    }
    let outcome = flatcut::nest::Outcome::of(&pieces, &config.nest);
    let flatcut::nest::Outcome::Nested(nest) = &outcome else {
        if let flatcut::nest::Outcome::Refused { message, .. } = &outcome {
            say!("flatcut nest: not nested: {message}");
        }
        return ExitCode::from(1);
    };
    if let Some(why) = &nest.fallback {
        say!("flatcut nest: nested on shelves: {why}");
    }
    let labels: Vec<_> = pieces
        .iter()
        .map(|p| serde_json::json!({"id": p.id, "label": p.label}))
        .collect();
    let json = serde_json::json!({"pieces": labels, "nest": outcome});
    let written = std::fs::create_dir_all(out)
        .map_err(|e| format!("{}: cannot create: {e}", out.display()))
        .and_then(|()| {
            flatcut::export::nest::write_nest(out, &pieces, nest).map_err(|e| e.to_string())
        })
        .and_then(|()| {
            let file = out.join("nest.json");
            serde_json::to_vec_pretty(&json)
                .map_err(|e| e.to_string())
                .and_then(|t| {
                    std::fs::write(&file, t).map_err(|e| format!("{}: {e}", file.display()))
                })
        });
    if let Err(e) = written {
        say!("flatcut nest: {e}");
        return ExitCode::from(1);
    }
    stdout_result(writeln!(
        std::io::stdout(),
        "out={}\tpieces={}\tsheet_width_mm={}\tlength_mm={:.1}\tutilisation={:.4}\ttime_s={:.3}",
        out.display(),
        pieces.len(),
        nest.sheet_width_mm,
        nest.length_mm,
        nest.utilisation,
        nest.ms / 1e3
    ))
}

/// `flatcut inspect`: the `whole` and `features` objects of a job report,
/// as text or JSON; with `--features-ply`, the feature vertices as colours.
fn inspect(
    input: &std::path::Path,
    json: bool,
    config: Option<&std::path::Path>,
    features_ply: Option<&std::path::Path>,
) -> ExitCode {
    let params = match config.map(flatcut::config::Config::load).transpose() {
        Ok(c) => c.unwrap_or_default().job_params(),
        Err(e) => {
            say!("flatcut inspect: {e}");
            return ExitCode::from(2);
        }
    };
    if let Err(e) = regular_file(input) {
        say!("flatcut: {e}");
        return ExitCode::from(1);
    }
    let loaded = match load(input, &params.read) {
        Ok(l) => l,
        Err(e) => {
            say!("flatcut: {e}");
            return ExitCode::from(1);
        }
    };
    let start = std::time::Instant::now();
    let feats = features::compute(&loaded.mesh, &loaded.topo, &loaded.geo, &params.features);
    let features_ms = start.elapsed().as_secs_f64() * 1e3;
    if let Some(path) = features_ply {
        let colors = feats.vertex_colors();
        if let Err(e) = write_ply(
            path,
            &loaded.mesh,
            PlyEncoding::BinaryLittleEndian,
            PlyColors::Vertex(&colors),
        ) {
            say!("flatcut: {e}");
            return ExitCode::from(1);
        }
    }
    if json {
        let mut whole = serde_json::to_value(&loaded.whole).unwrap_or_default();
        whole["sum_omega"] = feats.sum_omega.into();
        whole["flv"] = feats.flv.into();
        whole["angle_defect_sum"] = feats.angle_defect_sum.into();
        let value = serde_json::json!({
            "file": input,
            "whole": whole,
            "features": { "eps": feats.eps, "rule": feats.rule, "counts": feats.counts },
            "components": loaded.components,
            "timings_ms": {
                "read": loaded.read_ms,
                "topology": loaded.topology_ms,
                "features": features_ms,
            },
        });
        match serde_json::to_string_pretty(&value) {
            Ok(s) => stdout_result(writeln!(std::io::stdout(), "{s}")),
            Err(e) => {
                say!("flatcut: {}: {e}", input.display());
                ExitCode::from(1)
            }
        }
    } else {
        let mut out = std::io::stdout().lock();
        stdout_result(
            print_inspection(&mut out, input, &loaded)
                .and_then(|()| print_features(&mut out, &feats, features_ms)),
        )
    }
}

/// Refuses what is not a regular file (a FIFO would block the read, a
/// device would be read without end); a link to a regular file is fine.
fn regular_file(input: &std::path::Path) -> Result<(), String> {
    let meta = std::fs::metadata(input).map_err(|e| format!("{}: {e}", input.display()))?;
    if meta.is_file() {
        Ok(())
    } else {
        let what = if meta.is_dir() {
            "a folder"
        } else {
            "a special file (FIFO, socket or device)"
        };
        Err(format!("{}: not a regular file: {what}", input.display()))
    }
}

/// The exit status for what was written to stdout: a reader that closed
/// the pipe early (`| head`) is not an error.
fn stdout_result(r: std::io::Result<()>) -> ExitCode {
    match r.and_then(|()| std::io::stdout().flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            say!("flatcut: stdout: {e}");
            ExitCode::from(1)
        }
    }
}

fn print_features(out: &mut impl Write, f: &Features, ms: f64) -> std::io::Result<()> {
    writeln!(
        out,
        "  sum_omega {:.6}  FLV {:.6e}  angle defect sum(2pi - theta) {:.6}",
        f.sum_omega, f.flv, f.angle_defect_sum
    )?;
    let c = &f.counts;
    writeln!(
        out,
        "  eps {:.6e} {:.6e} {:.6e} {:.6e}  counts w1 {}  w2 {}  w3 {}  w4 {}  feature {}",
        f.eps[0], f.eps[1], f.eps[2], f.eps[3], c.w1, c.w2, c.w3, c.w4, c.feature
    )?;
    let rule: Vec<&str> = f.rule.iter().map(|r| r.name()).collect();
    writeln!(out, "  rule {}  (features {ms:.1} ms)", rule.join(" & "))
}

fn print_inspection(
    out: &mut impl Write,
    input: &std::path::Path,
    l: &Loaded,
) -> std::io::Result<()> {
    let w = &l.whole;
    writeln!(out, "{}", input.display())?;
    writeln!(
        out,
        "  vertices {}  edges {}  triangles {}",
        w.vertices, w.edges, w.triangles
    )?;
    writeln!(
        out,
        "  boundary loops {} ({} cycles, {} edges)  components {}  euler {}  genus {}",
        w.boundary_loops, w.boundary_cycles, w.boundary_edges, w.components, w.euler, w.genus
    )?;
    writeln!(
        out,
        "  non-manifold edges {}  vertices {} (split into {} copies)",
        w.non_manifold_edges, w.non_manifold_vertices, w.split_vertices
    )?;
    if w.non_orientable_components > 0 {
        // (a Klein bottle read "boundary loops 2 (2 cycles, 0 edges)" with
        // nothing to say why)
        writeln!(
            out,
            "  non-orientable components {}: one-sided, cut open where their triangles disagree (the boundary and non-manifold counts include that cut)",
            w.non_orientable_components
        )?;
    }
    writeln!(
        out,
        "  read: {} bytes, {} raw vertices welded to {}, removed {} degenerate, {} duplicate triangles, {} unreferenced vertices; {} faces flipped to orient",
        w.read.bytes,
        w.read.raw_vertices,
        w.read.raw_vertices - w.read.welded,
        w.read.degenerate_removed,
        w.read.duplicate_removed,
        w.read.unreferenced_removed,
        w.flipped_faces
    )?;
    writeln!(
        out,
        "  area {:.6}  bbox [{:.4}, {:.4}, {:.4}] .. [{:.4}, {:.4}, {:.4}]",
        w.area,
        w.bbox_min[0],
        w.bbox_min[1],
        w.bbox_min[2],
        w.bbox_max[0],
        w.bbox_max[1],
        w.bbox_max[2]
    )?;
    writeln!(
        out,
        "  time: read {:.1} ms, topology {:.1} ms",
        l.read_ms, l.topology_ms
    )
}

/// `flatcut segment`: one job folder per input under `out`, named by the
/// input's stem (`scan`, then `scan-2`, ... for inputs of the same stem in
/// one run, or where that name holds something other than an earlier job
/// folder, or the input), each built under a temporary name and renamed
/// into place (replacing an earlier run's job folder of the same name). One summary line
/// per input on stdout, the log on stderr. Exit 0 only if every input
/// succeeded.
fn segment(
    inputs: &[PathBuf],
    out: &std::path::Path,
    config: Option<&std::path::Path>,
    overrides: &Overrides,
) -> ExitCode {
    init_cli_logging();
    let config = match config.map(|f| {
        let c = flatcut::config::Config::load(f)?;
        c.log_moved(f);
        Ok::<_, flatcut::config::ConfigError>(c)
    }) {
        Some(Ok(c)) => overrides.apply(c),
        None => overrides.apply(Default::default()),
        Some(Err(e)) => {
            say!("flatcut segment: {e}");
            return ExitCode::from(2);
        }
    };
    if let Err(e) = config.validate(std::path::Path::new("the command line")) {
        say!("flatcut segment: {e}");
        return ExitCode::from(2);
    }
    if let Err(e) = std::fs::create_dir_all(out) {
        say!("flatcut segment: {}: cannot create: {e}", out.display());
        return ExitCode::from(2);
    }
    let params = config.job_params();
    let mut failed = 0usize;
    let mut taken = std::collections::HashSet::new();
    let mut stdout = std::io::stdout().lock();
    for input in inputs {
        let stem = input
            .file_stem()
            .map_or_else(|| "job".into(), |s| s.to_string_lossy().into_owned());
        let name = flatcut::fsutil::numbered_names(&stem)
            .find(|n| !taken.contains(n) && replaceable(&out.join(n), input))
            .unwrap_or_else(|| stem.clone());
        if name != stem && !taken.contains(&stem) {
            tracing::warn!(file = %input.display(),
                "{} is not a flatcut job folder, or holds the input: left as it is, the job goes to {name}",
                out.join(&stem).display());
        }
        let dest = out.join(&name);
        taken.insert(name);
        let line = match regular_file(input)
            .map_err(anyhow::Error::msg)
            .and_then(|()| run_one(input, &params, &dest))
        {
            Ok(job) => {
                let s = &job.summary;
                let accepted = config.jobs.accept.admits(s.verdict);
                let outcome = if accepted { "done" } else { "below_accept" };
                if s.verdict == flatcut::report::Verdict::Target {
                    tracing::info!(file = %input.display(), outcome, verdict = %s.verdict,
                        pieces = s.pieces, worst_edge_max = s.worst_edge_max, ms = job.wall_ms,
                        "wrote {}", dest.display());
                } else {
                    tracing::warn!(file = %input.display(), outcome, verdict = %s.verdict,
                        pieces = s.pieces, pieces_in_target = s.pieces_in_target,
                        worst_edge_max = s.worst_edge_max, worst_piece = s.worst_piece,
                        ms = job.wall_ms, "wrote {}", dest.display());
                }
                if !accepted {
                    failed += 1;
                    say!(
                        "flatcut: {}: verdict {} is below jobs.accept = {} (report in {})",
                        input.display(),
                        s.verdict,
                        config.jobs.accept,
                        dest.display()
                    );
                }
                format!(
                    "input={}\toutcome={outcome}\tout={}\tpieces={}\tverdict={}\tedge_max={:.6}\ttime_s={:.3}\tpeak_rss_mb={:.1}",
                    one_line(&input.display().to_string()),
                    one_line(&dest.display().to_string()),
                    s.pieces,
                    s.verdict,
                    s.worst_edge_max,
                    job.wall_ms / 1e3,
                    peak_rss_mb()
                )
            }
            Err(e) => {
                failed += 1;
                say!("flatcut: {e}");
                format!(
                    "input={}\toutcome=failed",
                    one_line(&input.display().to_string())
                )
            }
        };
        if let Err(e) = writeln!(stdout, "{line}")
            && e.kind() != std::io::ErrorKind::BrokenPipe
        {
            say!("flatcut: stdout: {e}");
        }
    }
    if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// The mesh files (STL, OBJ, PLY, OFF) in `dir`, by name; none when `dir`
/// cannot be read.
fn mesh_files(dir: &std::path::Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                ["stl", "obj", "ply", "off"].contains(&e.to_ascii_lowercase().as_str())
            })
        })
        .collect();
    files.sort();
    files
}

/// The process's peak resident memory so far (Linux `VmHWM`), MiB; 0 where
/// the kernel does not say. With one input it is that job's peak.
fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        })
        .map_or(0.0, |kb| kb / 1024.0)
}

/// Whether the job folder of `input` may take the name `dest`: nothing is
/// there, or an earlier job folder (its `report.json` written by
/// flatcut) that does not hold `input`. Replacing whatever was there
/// deleted a user's folder of the input's stem, the input in it
/// (`flatcut segment --out OUT OUT/scan/scan.off`; adversarial run).
fn replaceable(dest: &std::path::Path, input: &std::path::Path) -> bool {
    let Ok(meta) = std::fs::symlink_metadata(dest) else {
        return true;
    };
    let holds_input = match (dest.canonicalize(), input.canonicalize()) {
        (Ok(d), Ok(i)) => i.starts_with(d),
        _ => true,
    };
    let ours = meta.is_dir()
        && std::fs::read(dest.join("report.json"))
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
            .is_some_and(|r| r.get("flatcut_version").is_some());
    ours && !holds_input
}

/// Runs one job into a temporary sibling of `dest` and publishes it.
fn run_one(
    input: &std::path::Path,
    params: &flatcut::pipeline::JobParams,
    dest: &std::path::Path,
) -> anyhow::Result<flatcut::pipeline::JobSummary> {
    use anyhow::Context;
    let built = flatcut::fsutil::temp_sibling(dest);
    std::fs::create_dir(&built).with_context(|| format!("{}: cannot create", built.display()))?;
    let summary = match flatcut::pipeline::run(input, params, &built) {
        Ok(s) => s,
        Err(e) => {
            let _ = std::fs::remove_dir_all(&built);
            return Err(anyhow::anyhow!("{e}"));
        }
    };
    let old = flatcut::fsutil::temp_sibling(dest);
    let replaced = std::fs::rename(dest, &old).is_ok();
    flatcut::fsutil::publish_dir(&built, dest)
        .with_context(|| format!("{}: cannot publish", dest.display()))?;
    if replaced {
        std::fs::remove_dir_all(&old)
            .with_context(|| format!("{}: cannot remove", old.display()))?;
    }
    Ok(summary)
}

/// Human-readable progress on stderr for the one-shot commands; `RUST_LOG`
/// overrides the level (default `info`; dependencies' chatter at WARN
/// unless it names them, as in the daemon's log). Colours only on a
/// terminal and without `NO_COLOR`.
fn init_cli_logging() {
    use std::io::IsTerminal;
    let filter =
        flatcut::daemon::log_filter(&std::env::var("RUST_LOG").unwrap_or_else(|_| "info".into()));
    let colour = std::io::stderr().is_terminal()
        && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty());
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(colour)
        .with_writer(std::io::stderr)
        .with_target(false)
        .try_init();
}
