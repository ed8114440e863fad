//! `flatcut inspect` reports the features as the library computes them, with
//! the thresholds of `--config`, and `--features-ply` colours exactly the
//! feature vertices.

use std::process::Command;

use flatcut::config::Config;
use flatcut::features;
use flatcut::load::load;

#[test]
fn inspect_reports_features_and_writes_the_coloured_ply() {
    let mesh = shared_mesh!("holes.off");
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("flatcut.toml");
    std::fs::write(&cfg, "[features]\neps4 = { quantile = 0.8 }\n").unwrap();
    let ply = dir.path().join("features.ply");
    let out = Command::new(env!("CARGO_BIN_EXE_flatcut"))
        .arg("inspect")
        .arg(&mesh)
        .arg("--json")
        .arg("--config")
        .arg(&cfg)
        .arg("--features-ply")
        .arg(&ply)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();

    let params = Config::load(&cfg).unwrap().job_params();
    let l = load(&mesh, &params.read).unwrap();
    let f = features::compute(&l.mesh, &l.topo, &l.geo, &params.features);
    assert_eq!(json["whole"]["sum_omega"], f.sum_omega);
    assert_eq!(json["whole"]["flv"], f.flv);
    assert_eq!(json["whole"]["angle_defect_sum"], f.angle_defect_sum);
    assert_eq!(json["features"]["eps"], serde_json::json!(f.eps));
    assert_eq!(
        json["features"]["rule"],
        serde_json::json!(["vertex", "triangle", "flatness"])
    );
    assert_eq!(
        json["features"]["counts"],
        serde_json::to_value(f.counts).unwrap()
    );
    // The quantile of the config, not the default 0.9.
    let default = features::compute(&l.mesh, &l.topo, &l.geo, &Default::default());
    assert!(f.eps[3] < default.eps[3] && f.counts.w4 > default.counts.w4);

    // Binary PLY: x y z as f64 then r g b per vertex, after the header.
    let bytes = std::fs::read(&ply).unwrap();
    let end = b"end_header\n";
    let body = bytes.windows(end.len()).position(|w| w == end).unwrap() + end.len();
    let header = String::from_utf8_lossy(&bytes[..body]);
    assert!(header.contains("property uchar red"), "{header}");
    let red = bytes[body..]
        .chunks_exact(27)
        .take(l.mesh.vertex_count())
        .filter(|r| r[24..27] == [220, 30, 30])
        .count();
    assert_eq!(red, f.counts.feature);
    assert!(red > 0);
    let (back, _) = flatcut::mesh::read(&ply, &Default::default()).unwrap();
    assert_eq!(back.vertex_count(), l.mesh.vertex_count());
}

#[test]
fn inspect_refuses_a_bad_features_section() {
    let mesh = shared_mesh!("head.off");
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("bad.toml");
    std::fs::write(&cfg, "[features]\nrule = []\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_flatcut"))
        .arg("inspect")
        .arg(&mesh)
        .arg("--config")
        .arg(&cfg)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml") && err.contains("at least one"),
        "{err}"
    );
}
