//! The integration tests, in one binary: each file a module, the helpers
//! they share in `support`. (One binary per file linked the whole crate
//! 21 times: most of `cargo test`'s time and of `target`'s size.)
#[macro_use]
mod support;

mod bad_input;
mod cli_oneshot;
mod complete_jobs;
mod cut_files;
mod cut_meshes;
mod cut_synthetic;
mod daemon_config;
mod daemon_deploy;
mod daemon_recovery;
mod daemon_slots;
mod daemon_verdict;
mod daemon_watch;
mod evaluate;
mod export_patterns;
mod features_cli;
mod features_shared;
mod flatten_coarse;
mod flatten_disk;
mod flatten_injective;
mod flatten_memo;
mod flatten_minimax;
mod flatten_seams;
mod flatten_shared;
mod flatten_synthetic;
mod fuzz_readers;
mod imports;
mod inspect_cli;
mod nest;
mod read_shared;
mod refine;
mod roundtrip;
mod segment_cli;
mod surface_mid;
