//! The `flatcut` command line: `segment`, `inspect`, `watch`, `check-config`.
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
    },
    /// Print topology and features of one mesh.
    Inspect {
        /// The mesh to inspect.
        input: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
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

fn not_yet(what: &str) -> ExitCode {
    eprintln!("flatcut {what}: not implemented yet");
    ExitCode::from(2)
}

/// `check-config FILE`: the effective configuration as TOML on stdout, or
/// the reason it is refused on stderr (exit 2).
fn check_config(file: &std::path::Path) -> ExitCode {
    match flatcut::config::Config::load(file) {
        Ok(config) => {
            print!("{}", config.to_toml());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("flatcut check-config: {e}");
            ExitCode::from(2)
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Segment { .. } => not_yet("segment"),
        Command::Inspect { .. } => not_yet("inspect"),
        Command::Watch { .. } => not_yet("watch"),
        Command::CheckConfig { file } => check_config(&file),
    }
}
