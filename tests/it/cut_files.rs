//! The cut files of a real scan's job, read back with the `dxf` crate:
//! seam allowance, notches, labels and grain line on their layers.
use std::collections::{BTreeMap, HashSet};
use std::path::Path;

use dxf::entities::EntityType;

use crate::support::{parse_obj, report, segment_with};

type P2 = [f64; 2];
/// Per (seam, notch index): the pieces it is on and its place on the scan.
type Marks = BTreeMap<(usize, usize), Vec<(usize, [f64; 3])>>;

/// What a piece's DXF holds, by layer.
#[derive(Default)]
struct Read {
    closed: BTreeMap<String, Vec<Vec<P2>>>,
    lines: BTreeMap<String, Vec<[P2; 2]>>,
    texts: BTreeMap<String, Vec<String>>,
    /// Notch lines (sew-line end first) with their `seam.index` number.
    notches: Vec<(usize, usize, P2)>,
}

fn read_dxf(path: &Path) -> Read {
    let drawing = dxf::Drawing::load_file(path).unwrap();
    assert_eq!(
        drawing.header.default_drawing_units,
        dxf::enums::Units::Millimeters,
        "{}: $INSUNITS",
        path.display()
    );
    let layers: HashSet<String> = drawing.layers().map(|l| l.name.clone()).collect();
    let mut r = Read::default();
    let mut last_notch: Option<P2> = None;
    for e in drawing.entities() {
        let layer = e.common.layer.clone();
        assert!(layers.contains(&layer), "layer {layer} is in the table");
        match &e.specific {
            EntityType::Polyline(pl) if pl.is_closed() => r.closed.entry(layer).or_default().push(
                pl.vertices()
                    .map(|v| [v.location.x, v.location.y])
                    .collect(),
            ),
            EntityType::Line(l) => {
                let seg = [[l.p1.x, l.p1.y], [l.p2.x, l.p2.y]];
                if layer == "NOTCH" {
                    last_notch = Some(seg[0]);
                }
                r.lines.entry(layer).or_default().push(seg);
            }
            EntityType::Text(t) => {
                if layer == "NOTCH" {
                    let (s, i) = t.value.split_once('.').expect("notch number seam.index");
                    let at = last_notch
                        .take()
                        .expect("a notch's number follows its line");
                    r.notches.push((s.parse().unwrap(), i.parse().unwrap(), at));
                }
                r.texts.entry(layer).or_default().push(t.value.clone());
            }
            _ => {}
        }
    }
    r
}

fn segment_distance(q: P2, a: P2, b: P2) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (q[0] - a[0] - t * dx).hypot(q[1] - a[1] - t * dy)
}

fn loop_distance(q: P2, poly: &[P2]) -> f64 {
    (0..poly.len())
        .map(|i| segment_distance(q, poly[i], poly[(i + 1) % poly.len()]))
        .fold(f64::INFINITY, f64::min)
}

fn inside(poly: &[P2], q: P2) -> bool {
    let mut c = false;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a[1] > q[1]) != (b[1] > q[1])
            && q[0] < a[0] + (q[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
        {
            c = !c;
        }
    }
    c
}

/// Proper crossings of non-adjacent edges of a closed loop.
fn self_crossings(p: &[P2]) -> usize {
    let cross = |a: P2, b: P2, c: P2| (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    let n = p.len();
    let mut count = 0;
    for i in 0..n {
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            let (a, b, c, d) = (p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]);
            if cross(a, b, c) * cross(a, b, d) < 0.0 && cross(c, d, a) * cross(c, d, b) < 0.0 {
                count += 1;
            }
        }
    }
    count
}

/// The 3D point (mm) of a pattern point (mm) on a piece's outline: found
/// on the OBJ's nearest boundary edge (`vt` in input units), interpolated.
fn to_3d(obj: &crate::support::Obj, q: P2, k: f64) -> ([f64; 3], f64) {
    let (v, vt, f) = obj;
    let mut edges = HashSet::new();
    for t in f {
        for i in 0..3 {
            edges.insert((t[i], t[(i + 1) % 3]));
        }
    }
    let uv = |i: usize| [vt[i][0] * k, vt[i][1] * k];
    edges
        .iter()
        .filter(|&&(a, b)| !edges.contains(&(b, a)))
        .map(|&(a, b)| {
            let (pa, pb) = (uv(a), uv(b));
            let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
            let t =
                (((q[0] - pa[0]) * dx + (q[1] - pa[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
            let p3 = [0, 1, 2].map(|c| (v[a][c] + t * (v[b][c] - v[a][c])) * k);
            (p3, segment_distance(q, pa, pb))
        })
        .min_by(|x, y| x.1.total_cmp(&y.1))
        .unwrap()
}

/// Runs `flatcut segment INPUT` with the configuration `toml` in a folder
/// `name` of `dir`; the job folder (named after the input's stem).
fn job(dir: &Path, name: &str, input: &Path, toml: &str) -> std::path::PathBuf {
    let config = dir.join(format!("{name}.toml"));
    std::fs::write(&config, toml).unwrap();
    let out = dir.join(name);
    let run = segment_with(&[input], &out, Some(&config));
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    out.join(input.file_stem().unwrap())
}

#[test]
fn head_cut_files_carry_allowance_notches_labels_and_grain() {
    let mesh = shared_mesh!("head.off");
    let dir = tempfile::tempdir().unwrap();
    // the head at the size of a head: centimetres
    let job = job(
        dir.path(),
        "out",
        &mesh,
        "[mesh]\nunits = \"cm\"\n[pattern]\nseam_allowance_mm = 10\nnotch_spacing_mm = 20\n",
    );
    let r = report(&job);
    let k = r["summary"]["mm_per_unit"].as_f64().unwrap();
    assert_eq!(r["pattern"]["seam_allowance_mm"], 10.0);
    let segments = r["segments"].as_array().unwrap();
    let mut notches = Marks::new();
    for (id, s) in segments.iter().enumerate() {
        let d = read_dxf(&job.join(s["files"]["dxf"].as_str().unwrap()));
        let [cut, sew] = ["CUT", "SEW"].map(|l| {
            let loops = &d.closed[l];
            assert_eq!(loops.len(), 1, "piece {id}: one {l} line");
            loops[0].clone()
        });
        assert_eq!(
            self_crossings(&cut),
            0,
            "piece {id}: the cut line crosses itself"
        );
        if s["distortion"]["overlaps"] == 0 {
            assert_eq!(
                self_crossings(&sew),
                0,
                "piece {id}: the sew line crosses itself"
            );
        }
        // every point of the cut line is 10 mm from the sew line (vertices
        // and mid-edges: round corners too, to their chords' sag) ...
        let n = cut.len();
        for i in 0..n {
            let (a, b) = (cut[i], cut[(i + 1) % n]);
            for q in [a, [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]] {
                let e = loop_distance(q, &sew);
                assert!(
                    (e - 10.0).abs() <= 0.05,
                    "piece {id}: cut line at {e} mm from the sew line"
                );
            }
        }
        // ... and the sew line inside it, at least 10 mm in (more only in
        // hollows the cut line bridges)
        for &q in &sew {
            assert!(
                inside(&cut, q),
                "piece {id}: sew point outside the cut line"
            );
            assert!(loop_distance(q, &cut) >= 10.0 - 0.05, "piece {id}");
        }
        // label and grain line on their layers, the grain inside the piece
        let label = d.texts.get("TEXT").cloned().unwrap_or_default();
        assert!(
            label.iter().any(|t| t == &format!("head piece {id:02}")),
            "piece {id}: label {label:?}"
        );
        let grain = &d.lines["GRAIN"];
        let g = grain[0];
        assert!(
            (g[1][0] - g[0][0]).hypot(g[1][1] - g[0][1]) > 1.0,
            "piece {id}: grain line"
        );
        assert!(
            inside(&sew, g[0]) && inside(&sew, g[1]),
            "piece {id}: grain line leaves the piece"
        );
        let obj = parse_obj(
            &std::fs::read_to_string(job.join(s["files"]["obj"].as_str().unwrap())).unwrap(),
        );
        assert_eq!(d.notches.len(), r["pattern"]["notches"][id], "piece {id}");
        for &(seam, index, at) in &d.notches {
            assert!(
                loop_distance(at, &sew) < 1e-3,
                "piece {id}: notch off the sew line"
            );
            let (p3, off) = to_3d(&obj, at, k);
            assert!(
                off < 1e-3,
                "piece {id}: notch {off} mm off the OBJ's outline"
            );
            notches.entry((seam, index)).or_default().push((id, p3));
        }
    }
    // every seam's notches: in the same count and order on both sides, at
    // the same places of the scan
    let seams = r["seams"].as_array().unwrap();
    let mut compared = 0;
    for (sid, seam) in seams.iter().enumerate() {
        let pieces: Vec<usize> = seam["pieces"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p.as_u64().unwrap() as usize)
            .collect();
        let marks: Vec<_> = notches.range((sid, 0)..(sid + 1, 0)).collect();
        let l3 = seam["length_3d"].as_f64().unwrap();
        assert!(marks.len() >= 2, "seam {sid}: notches at both ends");
        assert!(
            marks.len() as f64 >= l3 / 20.0,
            "seam {sid}: {} notches on {l3} mm",
            marks.len()
        );
        for (i, ((_, index), sides)) in marks.iter().enumerate() {
            assert_eq!(*index, i, "seam {sid}: notches numbered in order");
            let on: Vec<usize> = sides.iter().map(|s| s.0).collect();
            let expected = if pieces.len() == 2 {
                pieces.clone()
            } else {
                vec![pieces[0]; 2]
            };
            let mut sorted = on.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, expected, "seam {sid} notch {i}: one on each side");
            let (a, b) = (sides[0].1, sides[1].1);
            let apart =
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
            assert!(
                apart < 0.1,
                "seam {sid} notch {i}: sides {apart} mm apart on the scan"
            );
            compared += 1;
        }
    }
    assert!(compared > 2 * seams.len(), "{compared} notch pairs");
    eprintln!(
        "head: {} seams, {compared} notch pairs compared",
        seams.len()
    );
}

/// The value of attribute `name` in an SVG element's text.
fn attr<'a>(element: &'a str, name: &str) -> &'a str {
    let key = format!(" {name}=\"");
    let start = element
        .find(&key)
        .unwrap_or_else(|| panic!("{name} in {element}"))
        + key.len();
    &element[start..start + element[start..].find('"').unwrap()]
}

fn num(element: &str, name: &str) -> f64 {
    attr(element, name).parse().unwrap()
}

/// Whether two convex quads overlap (separating axes; a quad may be a
/// segment `[p, q, q, p]`, whose zero-length edges give no axis).
fn overlap(a: &[P2; 4], b: &[P2; 4]) -> bool {
    [a, b].iter().all(|quad| {
        (0..4).all(|i| {
            let (p, q) = (quad[i], quad[(i + 1) % 4]);
            let axis = [q[1] - p[1], p[0] - q[0]];
            if axis == [0.0, 0.0] {
                return true;
            }
            let span = |r: &[P2; 4]| {
                let d: Vec<f64> = r.iter().map(|v| v[0] * axis[0] + v[1] * axis[1]).collect();
                (
                    d.iter().copied().fold(f64::INFINITY, f64::min),
                    d.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                )
            };
            let ((a0, a1), (b0, b1)) = (span(a), span(b));
            a1 > b0 && b1 > a0
        })
    })
}

/// What an SVG draws, in page coordinates (y down).
struct Drawn {
    /// Each seam label's text and box.
    seams: Vec<(String, [P2; 4])>,
    /// The boxes of the piece label's lines.
    lines: Vec<[P2; 4]>,
    /// The sew line's points.
    sew: Vec<P2>,
}

/// The boxes of the seam labels and of the piece label's lines in an SVG,
/// and its sew line.
fn svg_boxes(svg: &str) -> Drawn {
    const CHAR: f64 = 0.65; // DejaVu Sans digits and capitals: 0.63 em
    let mut seams = Vec::new();
    let mut lines = Vec::new();
    for element in svg.split("<text").skip(1) {
        let text = &element[element.find('>').unwrap() + 1..element.find("</text>").unwrap()];
        let (x, y, size) = (
            num(element, "x"),
            num(element, "y"),
            num(element, "font-size"),
        );
        let w = CHAR * size * text.chars().count() as f64;
        match attr(element, "class") {
            "seam" => {
                let rotate = attr(element, "transform");
                let angle: f64 = rotate["rotate(".len()..]
                    .split(' ')
                    .next()
                    .unwrap()
                    .parse()
                    .unwrap();
                let (c, s) = (angle.to_radians().cos(), angle.to_radians().sin());
                let corners = [
                    (-0.5 * w, -0.5 * size),
                    (0.5 * w, -0.5 * size),
                    (0.5 * w, 0.5 * size),
                    (-0.5 * w, 0.5 * size),
                ]
                .map(|(u, v)| [x + c * u - s * v, y + s * u + c * v]);
                seams.push((text.to_owned(), corners));
            }
            "label" => lines.push([
                [x, y - size],
                [x + w, y - size],
                [x + w, y + 0.25 * size],
                [x, y + 0.25 * size],
            ]),
            _ => {}
        }
    }
    let sew = svg.split("<path class=\"sew\"").nth(1).expect("a sew line");
    let d = attr(sew, "d");
    let sew = d
        .trim_end_matches('Z')
        .split(['M', 'L'])
        .filter(|p| !p.is_empty())
        .map(|p| {
            let mut it = p.split(' ').map(|c| c.parse::<f64>().unwrap());
            [it.next().unwrap(), it.next().unwrap()]
        })
        .collect();
    Drawn { seams, lines, sew }
}

#[test]
fn head_svg_labels_do_not_overlap_each_other_or_the_outline() {
    let mesh = shared_mesh!("head.off");
    let dir = tempfile::tempdir().unwrap();
    let job = job(
        dir.path(),
        "out",
        &mesh,
        "[mesh]\nunits = \"cm\"\n[pattern]\nseam_allowance_mm = 10\n",
    );
    let r = report(&job);
    let (mut labelled, mut seam_sides) = (0, 0);
    for s in r["segments"].as_array().unwrap() {
        let id = s["id"].as_u64().unwrap();
        let svg = std::fs::read_to_string(job.join(s["files"]["svg"].as_str().unwrap())).unwrap();
        let Drawn { seams, lines, sew } = svg_boxes(&svg);
        assert!(lines.len() >= 3, "piece {id}: its label");
        for l in &lines {
            assert!(inside(&sew, l[0]), "piece {id}: its label inside");
            for k in 0..sew.len() {
                let (a, b) = (sew[k], sew[(k + 1) % sew.len()]);
                assert!(
                    !overlap(l, &[a, b, b, a]),
                    "piece {id}: its label crosses the sew line"
                );
            }
        }
        for (i, (text, quad)) in seams.iter().enumerate() {
            for (other, q) in &seams[i + 1..] {
                assert!(!overlap(quad, q), "piece {id}: {text} overlaps {other}");
            }
            for l in &lines {
                assert!(!overlap(quad, l), "piece {id}: {text} overlaps the label");
            }
            for k in 0..sew.len() {
                let (a, b) = (sew[k], sew[(k + 1) % sew.len()]);
                assert!(
                    !overlap(quad, &[a, b, b, a]),
                    "piece {id}: {text} crosses the sew line"
                );
            }
            assert!(inside(&sew, quad[0]), "piece {id}: {text} inside the piece");
        }
        // every partner named at least once
        let partners: HashSet<String> = seams.iter().map(|(t, _)| t.clone()).collect();
        labelled += partners.len();
        seam_sides += s["neighbours"].as_array().unwrap().len();
        // and every seam with room along it for its label: 20 mm is twice
        // the widest label at the smallest size the labeller tries
        for seam in r["seams"].as_array().unwrap() {
            let pieces: Vec<u64> = seam["pieces"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| p.as_u64().unwrap())
                .collect();
            if seam["kind"] == "seam"
                && seam["length_3d"].as_f64().unwrap() >= 20.0
                && pieces.contains(&id)
            {
                let other = pieces.iter().find(|&&p| p != id).unwrap();
                assert!(
                    partners
                        .iter()
                        .any(|t| t.ends_with(&format!("to {other:02}"))),
                    "piece {id}: its {:.1} mm seam to {other:02} has no label",
                    seam["length_3d"].as_f64().unwrap()
                );
            }
        }
    }
    eprintln!("head: {labelled} of {seam_sides} seam sides labelled");
    assert!(
        labelled * 10 >= seam_sides * 9,
        "{labelled} of {seam_sides} seam sides labelled"
    );
}

/// The unit direction of a closed loop's principal axis (of its points).
fn principal_axis(points: &[P2]) -> P2 {
    let n = points.len() as f64;
    let c = points
        .iter()
        .fold([0.0; 2], |s, p| [s[0] + p[0] / n, s[1] + p[1] / n]);
    let (mut xx, mut xy, mut yy) = (0.0, 0.0, 0.0);
    for p in points {
        let (x, y) = (p[0] - c[0], p[1] - c[1]);
        xx += x * x;
        xy += x * y;
        yy += y * y;
    }
    let a = 0.5 * (2.0 * xy).atan2(xx - yy);
    [a.cos(), a.sin()]
}

/// Half a cylinder about z, 200 mm tall and 157 mm around, as `half.obj`
/// in `dir`: it flattens uncut into one long piece whose long axis is the
/// cylinder's z.
fn half_cylinder(dir: &Path) -> std::path::PathBuf {
    let mesh = crate::support::quad_grid(40, 40, false, false, |i, j| {
        let t = std::f64::consts::PI * i as f64 / 40.0;
        [50.0 * t.cos(), 50.0 * t.sin(), 200.0 * j as f64 / 40.0]
    });
    let input = dir.join("half.obj");
    flatcut::mesh::write_obj(&input, &mesh, None).unwrap();
    input
}

#[test]
fn aama_flavour_is_one_block_on_numbered_layers() {
    let dir = tempfile::tempdir().unwrap();
    let input = half_cylinder(dir.path());
    let job = job(
        dir.path(),
        "aama",
        &input,
        "[pattern]\nseam_allowance_mm = 5\ndxf_flavour = \"aama\"\n",
    );
    let drawing = dxf::Drawing::load_file(job.join("patterns/segment_00.dxf")).unwrap();
    let blocks: Vec<_> = drawing.blocks().collect();
    assert_eq!(blocks.len(), 1);
    assert_eq!(blocks[0].name, "segment_00");
    let on = |layer: &str| {
        blocks[0]
            .entities
            .iter()
            .filter(|e| e.common.layer == layer)
            .count()
    };
    assert_eq!(
        on("1"),
        2,
        "the cut line and the Piece Name text on layer 1"
    );
    assert_eq!(on("14"), 1, "the sew line on layer 14");
    assert!(on("7") >= 1 && on("15") >= 3, "grain on 7, label on 15");
    assert!(blocks[0].entities.iter().any(|e| matches!(&e.specific,
        EntityType::Text(t) if t.value == "Piece Name: segment_00")));
    let inserts: Vec<_> = drawing
        .entities()
        .filter_map(|e| match &e.specific {
            EntityType::Insert(i) => Some(i.name.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(inserts, ["segment_00"], "the block inserted once");
}

#[test]
fn grain_follows_the_pattern_or_a_scan_axis() {
    let dir = tempfile::tempdir().unwrap();
    let input = half_cylinder(dir.path());
    // x runs around the cylinder; y runs up one half and down the other, so
    // it carries onto no direction and the principal axis stands in
    for (grain, along) in [("principal", true), ("z", true), ("x", false), ("y", true)] {
        let toml = format!("[pattern]\ngrain = \"{grain}\"\n");
        let job = job(dir.path(), grain, &input, &toml);
        let r = report(&job);
        assert_eq!(r["segments"].as_array().unwrap().len(), 1, "uncut");
        let d = read_dxf(&job.join("patterns/segment_00.dxf"));
        let axis = principal_axis(&d.closed["CUT"][0]);
        let [a, b] = d.lines["GRAIN"][0];
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let cos = ((b[0] - a[0]) * axis[0] + (b[1] - a[1]) * axis[1]).abs() / len;
        if along {
            assert!(cos > 0.99, "grain {grain}: {cos} to the long axis");
        } else {
            assert!(cos < 0.1, "grain {grain}: {cos} to the long axis");
        }
    }
}
