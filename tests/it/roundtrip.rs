//! A shared mesh written in every format flatcut writes reads back to the
//! same counts and area (and, for the formats that store `f64`, to the very
//! same mesh).

use std::path::Path;

use flatcut::mesh::{
    Format, Mesh, PlyColors, PlyEncoding, ReadOptions, read, read_bytes, write_obj, write_obj_to,
    write_off, write_off_to, write_ply, write_ply_to, write_stl, write_stl_to,
};

fn area(mesh: &Mesh) -> f64 {
    (0..mesh.triangle_count())
        .map(|f| {
            let [p, q, r] = mesh.corners(f);
            let u = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
            let v = [r[0] - p[0], r[1] - p[1], r[2] - p[2]];
            let n = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
        })
        .sum()
}

fn read_back(path: &Path) -> Mesh {
    read(path, &ReadOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

fn round_trip(name: &str) {
    let source = shared_mesh!(name);
    let original = read_back(&source);
    let dir = tempfile::tempdir().unwrap();
    let at = |file: &str| dir.path().join(file);

    // Formats that keep f64 coordinates reproduce the mesh exactly.
    let uv: Vec<[f64; 2]> = original.positions.iter().map(|p| [p[0], p[1]]).collect();
    let face_colors = vec![[10u8, 20, 30]; original.triangle_count()];
    let vertex_colors = vec![[200u8, 100, 0]; original.vertex_count()];
    write_obj(&at("plain.obj"), &original, None).unwrap();
    write_obj(&at("uv.obj"), &original, Some(&uv)).unwrap();
    write_off(&at("m.off"), &original).unwrap();
    for (file, enc, colors) in [
        (
            "ascii.ply",
            PlyEncoding::Ascii,
            PlyColors::Face(&face_colors),
        ),
        (
            "le.ply",
            PlyEncoding::BinaryLittleEndian,
            PlyColors::Face(&face_colors),
        ),
        (
            "be.ply",
            PlyEncoding::BinaryBigEndian,
            PlyColors::Vertex(&vertex_colors),
        ),
        (
            "plain.ply",
            PlyEncoding::BinaryLittleEndian,
            PlyColors::None,
        ),
    ] {
        write_ply(&at(file), &original, enc, colors).unwrap();
    }
    for file in [
        "plain.obj",
        "uv.obj",
        "m.off",
        "ascii.ply",
        "le.ply",
        "be.ply",
        "plain.ply",
    ] {
        assert_eq!(read_back(&at(file)), original, "{name} via {file}");
    }

    // STL stores f32 corners: same counts, area equal to f32 precision.
    write_stl(&at("binary.stl"), &original, true).unwrap();
    write_stl(&at("ascii.stl"), &original, false).unwrap();
    let a = area(&original);
    for file in ["binary.stl", "ascii.stl"] {
        let back = read_back(&at(file));
        assert_eq!(
            (back.vertex_count(), back.triangle_count()),
            (original.vertex_count(), original.triangle_count()),
            "{name} via {file}"
        );
        let rel = (area(&back) - a).abs() / a;
        assert!(rel < 1e-6, "{name} via {file}: area {} vs {a}", area(&back));
    }
}

#[test]
fn head_off_round_trips_through_every_format() {
    round_trip("head.off");
}

#[test]
fn mannequin_devil_round_trips_through_every_format() {
    round_trip("mannequin-devil.off");
}

#[test]
fn pig_stl_round_trips_through_every_format() {
    round_trip("pig.stl");
}

/// Every text format reads the same with `\n`, `\r\n` and lone `\r` line
/// ends (classic Mac OS text), and a stray `\r` in an LF file's comment
/// ends no line. With `\r` read as a blank, a lone-CR file
/// was one line: an OBJ lost every vertex but the first to its "extra
/// components", and OFF, PLY and STL were refused as truncated or not a
/// mesh.
#[test]
fn text_formats_read_the_same_with_any_line_end() {
    let source = shared_mesh!("head.off");
    let original = read_back(&source);
    let mut texts: Vec<(Format, Vec<u8>)> = Vec::new();
    let mut text = Vec::new();
    write_obj_to(&mut text, &original, None).unwrap();
    texts.push((Format::Obj, std::mem::take(&mut text)));
    write_off_to(&mut text, &original).unwrap();
    texts.push((Format::Off, std::mem::take(&mut text)));
    write_ply_to(&mut text, &original, PlyEncoding::Ascii, PlyColors::None).unwrap();
    texts.push((Format::Ply, std::mem::take(&mut text)));
    write_stl_to(&mut text, &original, false).unwrap();
    texts.push((Format::Stl, std::mem::take(&mut text)));
    let opts = ReadOptions::default();
    for (format, lf) in texts {
        assert!(!lf.contains(&b'\r'));
        let as_read = |bytes: &[u8], end: &str| {
            read_bytes(bytes, format, Path::new("ends"), &opts)
                .unwrap_or_else(|e| panic!("{format:?} with {end}: {e}"))
                .0
        };
        let want = as_read(&lf, "LF");
        let with =
            |end: &[u8]| -> Vec<u8> { lf.split(|&b| b == b'\n').collect::<Vec<_>>().join(end) };
        assert_eq!(as_read(&with(b"\r\n"), "CRLF"), want, "{format:?} CRLF");
        assert_eq!(as_read(&with(b"\r"), "CR"), want, "{format:?} CR");
        // a stray CR in a comment of an LF file ends nothing
        if matches!(format, Format::Obj | Format::Off) {
            let first = lf.iter().position(|&b| b == b'\n').unwrap() + 1;
            let stray = [
                &lf[..first],
                b"# a stray\r1 2 3 in a comment\n",
                &lf[first..],
            ]
            .concat();
            assert_eq!(as_read(&stray, "a stray CR"), want, "{format:?} stray CR");
        }
        assert_eq!(want.triangle_count(), original.triangle_count());
    }
}
