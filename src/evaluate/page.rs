//! `docs/EVALUATION.md`: the results as Markdown, every flatcut figure
//! read from a run's `report.json`, every peer figure from the peers' own
//! output in the same run.
use std::fmt::Write as _;
use std::path::Path;

use super::plot::Series;
use super::run::{Job, Variant, get};
use super::{MeshResult, Options, name_of};

/// A number to 4 significant digits ("–" when not a number).
pub fn g4(x: f64) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-4..6).contains(&mag) {
        return format!("{x:.3e}");
    }
    format!("{x:.*}", (3 - mag).max(0) as usize)
}

/// Which of two figures is lower, to 4 significant digits.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Win {
    Flatcut,
    Baseline,
    Tie,
}

fn win(flatcut: f64, baseline: f64) -> Win {
    if g4(flatcut) == g4(baseline) {
        Win::Tie
    } else if flatcut < baseline {
        Win::Flatcut
    } else {
        Win::Baseline
    }
}

pub fn render(o: &Options, results: &[MeshResult], plot: &Path) -> String {
    let mut s = String::new();
    header(&mut s, o);
    verdict_on_features(&mut s, results);
    results_table(&mut s, results);
    peers_table(&mut s, o, results);
    let plot_name = plot
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let _ = writeln!(
        s,
        "\n## Worst edge_max against pieces\n\n![worst edge_max against pieces]({plot_name})\n\n\
         flatcut and the feature-blind baseline at `max_segments` = {}; xatlas at chart budgets \
         of the same numbers (its chart area capped at the mesh's area over the budget). \
         The points (pieces, worst edge_max):\n",
        o.curve
            .iter()
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(s, "| mesh | series | points |\n|---|---|---|");
    for r in results.iter().filter(|r| !r.curve.is_empty()) {
        for series in [Series::Flatcut, Series::Blind, Series::Xatlas] {
            let mut pts: Vec<_> = r.curve.iter().filter(|p| p.0 == series).collect();
            pts.sort_by_key(|p| p.1);
            if pts.is_empty() {
                continue;
            }
            let list: Vec<String> = pts
                .iter()
                .map(|p| format!("({}, {})", p.1, g4(p.2)))
                .collect();
            let _ = writeln!(
                s,
                "| {} | {} | {} |",
                name_of(&r.mesh),
                series.label(),
                list.join(" ")
            );
        }
    }
    per_mesh(&mut s, results);
    s
}

fn header(s: &mut String, o: &Options) {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines().find_map(|l| {
                l.strip_prefix("model name")
                    .map(|v| v.trim_start_matches([' ', '\t', ':']).to_owned())
            })
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mem = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| {
            t.lines().find_map(|l| {
                l.strip_prefix("MemTotal:")
                    .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
            })
        })
        .map_or_else(
            || "unknown".into(),
            |kb| format!("{:.0} GiB", kb / 1048576.0),
        );
    let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease")
        .map_or_else(|_| "unknown".into(), |k| k.trim().to_owned());
    let now = humantime::format_rfc3339_seconds(std::time::SystemTime::now());
    let _ = writeln!(
        s,
        "# flatcut evaluation\n\n\
         Made by `{}` on {now} with flatcut {}. Machine: {cpu}, {cores} cores, {mem} RAM, Linux {kernel}.\n\n\
         Every flatcut figure below is read from the `report.json` that `flatcut segment` wrote for \
         that run (job folders under `{}`); times are wall clock, peak memory is the job process's \
         peak resident set. Distortion is measured on the pattern at true scale (CONTRACT.md \
         \"Distortion\"): edge_max is the worst relative edge-length error of the worst piece, \
         edge_rms pooled over all edges. The paper's own figure of merit (FLV) rises for any \
         partition (its cut never changes Σϖ, see `../shared/paper/NOTES.md`), so only these \
         figures can say whether its features help.",
        o.command,
        env!("CARGO_PKG_VERSION"),
        o.work.display()
    );
}

fn job(r: &MeshResult, pick: fn(Variant) -> bool) -> Option<&Job> {
    r.jobs
        .iter()
        .find(|(v, _)| pick(*v))
        .and_then(|(_, j)| j.as_ref().ok())
}

fn verdict_on_features(s: &mut String, results: &[MeshResult]) {
    let pairs: Vec<(String, &Job, &Job)> = results
        .iter()
        .filter_map(|r| {
            let f = job(r, |v| v == Variant::Flatcut)?;
            let b = job(r, |v| matches!(v, Variant::Blind(_)))?;
            Some((name_of(&r.mesh), f, b))
        })
        .collect();
    let _ = writeln!(s, "\n## What the paper's features are worth\n");
    // only a baseline with as many pieces as flatcut is a fair comparison;
    // its 2-means halving cannot always be cut (a level set in many
    // strands, or no closed loop on a closed piece), and then it stops short
    let (equal, short): (Vec<_>, Vec<_>) =
        pairs.iter().partition(|(_, f, b)| f.pieces() == b.pieces());
    let count = |w: Win, figure: fn(&Job) -> f64| {
        equal
            .iter()
            .filter(|(_, f, b)| win(figure(f), figure(b)) == w)
            .count()
    };
    if equal.is_empty() {
        let _ = writeln!(
            s,
            "On no mesh did the baseline reach flatcut's piece count, so nothing is compared."
        );
    } else {
        let n = equal.len();
        let worst: fn(&Job) -> f64 = Job::worst_edge_max;
        let seam: fn(&Job) -> f64 = Job::seam_length;
        let (fe, be, te) = (
            count(Win::Flatcut, worst),
            count(Win::Baseline, worst),
            count(Win::Tie, worst),
        );
        let (fs, bs, ts) = (
            count(Win::Flatcut, seam),
            count(Win::Baseline, seam),
            count(Win::Tie, seam),
        );
        let _ = writeln!(
            s,
            "flatcut (the paper's concave-region and flattenability cuts, refined) against the \
             feature-blind baseline (the largest piece halved by 2-means on positions and normals, \
             then refined by the same code), on the {n} meshes where the baseline made as many \
             pieces as flatcut:\n\n\
             - **worst edge_max**: flatcut lower on {fe}, the baseline lower on {be}, equal on {te};\n\
             - **seam length** (Σ of seams, darts and disk seams, 3D): flatcut shorter on {fs}, the \
             baseline shorter on {bs}, equal on {ts}.\n"
        );
        // a lead of one mesh out of many is no finding
        let margin = (n / 10).max(2);
        let plain = if be >= fe + margin {
            "On these meshes the paper's features do **not** beat a feature-blind split on worst \
             distortion: at the same number of pieces, halving by position and normal gives \
             flatter pieces more often than cutting along concave regions."
        } else if fe >= be + margin {
            "On these meshes the paper's features help: at the same number of pieces, cutting \
             along concave regions gives flatter pieces more often than a feature-blind split."
        } else {
            "On these meshes neither is clearly better on worst distortion: each wins on about as \
             many meshes (a lead under max(2, a tenth of the meshes) counts as even), so the \
             features are not shown to be worth their cost here."
        };
        let _ = writeln!(s, "{plain}\n");
    }
    if !short.is_empty() {
        let names: Vec<String> = short
            .iter()
            .map(|(name, f, b)| format!("{name} ({} of {})", b.pieces(), f.pieces()))
            .collect();
        let _ = writeln!(
            s,
            "Not compared: on {} meshes the baseline stopped short of flatcut's piece count, \
             because no piece's 2-means halving could be cut: {}.\n",
            short.len(),
            names.join(", ")
        );
    }
    let _ = writeln!(
        s,
        "| mesh | flatcut pieces | baseline pieces | flatcut edge_max | baseline edge_max | flatcut seams mm | baseline seams mm |\n|---|---|---|---|---|---|---|"
    );
    for (name, f, b) in &pairs {
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {} | {} | {} | {} |",
            f.pieces(),
            b.pieces(),
            g4(f.worst_edge_max()),
            g4(b.worst_edge_max()),
            g4(f.seam_length()),
            g4(b.seam_length())
        );
    }
}

fn results_table(s: &mut String, results: &[MeshResult]) {
    let _ = writeln!(
        s,
        "\n## Results\n\n\
         | mesh | F | method | pieces | verdict | worst edge_max | worst edge_p99 | edge_rms | flips | overlaps | worst seam mismatch | cut length mm | seam length mm | time s | peak MiB |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in results {
        for (v, j) in &r.jobs {
            let name = name_of(&r.mesh);
            match j {
                Ok(j) => {
                    let _ = writeln!(
                        s,
                        "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                        j.triangles(),
                        v.label(),
                        j.pieces(),
                        get(&j.report, &["summary", "verdict"])
                            .as_str()
                            .unwrap_or("?"),
                        g4(j.worst_edge_max()),
                        g4(j.f(&["summary", "worst_edge_p99"])),
                        g4(j.f(&["summary", "edge_rms"])),
                        j.f(&["summary", "flipped"]),
                        j.f(&["summary", "overlaps"]),
                        g4(j.f(&["summary", "worst_seam_mismatch"])),
                        g4(j.cut_length()),
                        g4(j.seam_length()),
                        g4(j.f(&["timings_ms", "total"]) / 1e3),
                        g4(j.peak_rss_mb),
                    );
                }
                Err(e) => {
                    let _ = writeln!(
                        s,
                        "| {name} | | {} | failed: {} |||||||||||",
                        v.label(),
                        e.to_string().replace('|', "/")
                    );
                }
            }
        }
    }
}

fn peers_table(s: &mut String, o: &Options, results: &[MeshResult]) {
    let _ = writeln!(s, "\n## Against the peers\n");
    let Some(p) = &o.peers else {
        let _ = writeln!(s, "The peers were not run (no `--python`).");
        return;
    };
    let _ = writeln!(
        s,
        "`{} {}/peer_flatten.py MESH --peers lscm,arap,xatlas` in the same run: libigl LSCM \
         and ARAP-20 (one piece; only on a mesh that is one disk) and xatlas (its own charts). \
         Ratios are flatcut's figure over the peer's (time: flatcut's whole job, the peer's \
         own call).\n\n\
         | mesh | peer | charts | time s | edge_rms | edge_max | flipped | time ratio | edge_max ratio | pieces ratio |\n\
         |---|---|---|---|---|---|---|---|---|---|",
        p.python.display(),
        p.bench.display()
    );
    for r in results {
        let name = name_of(&r.mesh);
        if let Some(e) = &r.peer_error {
            let _ = writeln!(
                s,
                "| {name} | failed: {} |||||||||",
                e.to_string().replace('|', "/")
            );
        }
        let Some(f) = job(r, |v| v == Variant::Flatcut) else {
            continue;
        };
        for peer in &r.peers {
            let _ = writeln!(
                s,
                "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                peer.peer,
                peer.charts,
                g4(peer.ms / 1e3),
                g4(peer.edge_rms),
                g4(peer.edge_max),
                peer.flipped,
                g4(f.f(&["timings_ms", "total"]) / peer.ms),
                g4(f.worst_edge_max() / peer.edge_max),
                g4(f.pieces() as f64 / peer.charts.max(1) as f64),
            );
        }
    }
}

/// Per mesh, the paper's Table-1 columns for the whole and each segment of
/// flatcut's run, and its time per stage.
fn per_mesh(s: &mut String, results: &[MeshResult]) {
    let _ = writeln!(
        s,
        "\n## Per mesh: the paper's Table 1 and the time per stage (flatcut)\n"
    );
    for r in results {
        let Some(j) = job(r, |v| v == Variant::Flatcut) else {
            continue;
        };
        let name = name_of(&r.mesh);
        let w = &j.report["whole"];
        let _ = writeln!(
            s,
            "<details><summary>{name}: {} pieces</summary>\n\n\
             | part | V | E | F | Σϖ | FLV |\n|---|---|---|---|---|---|\n\
             | whole | {} | {} | {} | {} | {} |",
            j.pieces(),
            w["vertices"],
            w["edges"],
            w["triangles"],
            g4(w["sum_omega"].as_f64().unwrap_or(f64::NAN)),
            g4(w["flv"].as_f64().unwrap_or(f64::NAN)),
        );
        for seg in j.report["segments"].as_array().into_iter().flatten() {
            let _ = writeln!(
                s,
                "| segment {} | {} | {} | {} | {} | {} |",
                seg["id"],
                seg["vertices"],
                seg["edges"],
                seg["triangles"],
                g4(seg["sum_omega"].as_f64().unwrap_or(f64::NAN)),
                g4(seg["flv"].as_f64().unwrap_or(f64::NAN)),
            );
        }
        let t = |k: &str| g4(j.f(&["timings_ms", k]));
        let _ = writeln!(
            s,
            "\nms: load {}, features {}, cut {}, flatten {}, write {}, total {}; peak {} MiB\n\n</details>\n",
            t("load"),
            t("features"),
            t("cut"),
            t("flatten"),
            t("write"),
            t("total"),
            g4(j.peak_rss_mb)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_significant_digits() {
        assert_eq!(g4(0.129533), "0.1295");
        assert_eq!(g4(38.51), "38.51");
        assert_eq!(g4(59051.0), "59051");
        assert_eq!(g4(0.0), "0");
        assert_eq!(g4(f64::NAN), "–");
        assert_eq!(g4(2.5e-7), "2.500e-7");
    }
}
