//! Every kind of bad input gives a typed error that names the file and the
//! problem, never a panic, and counts are refused before they allocate.
use std::path::Path;

use flatcut::error::{Error, InputProblem};
use flatcut::mesh::{Format, ReadOptions, read, read_bytes};

fn problem(bytes: &[u8], format: Format) -> InputProblem {
    problem_with(bytes, format, &ReadOptions::default())
}

fn problem_with(bytes: &[u8], format: Format, opts: &ReadOptions) -> InputProblem {
    match read_bytes(bytes, format, Path::new("bad.mesh"), opts) {
        Ok((mesh, _)) => panic!("{format:?} accepted: {mesh:?}"),
        Err(Error::Input { file, problem }) => {
            assert_eq!(file, Path::new("bad.mesh"));
            problem
        }
        Err(other) => panic!("not an input error: {other}"),
    }
}

/// The mesh `bytes` read as `format`, which must be accepted.
fn accepted(bytes: &[u8], format: Format) -> flatcut::mesh::Mesh {
    read_bytes(
        bytes,
        format,
        Path::new("good.mesh"),
        &ReadOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{format:?} refused: {e}"))
    .0
}

/// A binary STL with the given header count and records.
fn binary_stl(claimed: u32, records: &[[f32; 9]]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend(claimed.to_le_bytes());
    for r in records {
        b.extend([0u8; 12]);
        for v in r {
            b.extend(v.to_le_bytes());
        }
        b.extend([0, 0]);
    }
    b
}

const TRIANGLE: [f32; 9] = [0., 0., 0., 1., 0., 0., 0., 1., 0.];
const ALL: [Format; 4] = [Format::Stl, Format::Obj, Format::Ply, Format::Off];

#[test]
fn empty_file() {
    for format in ALL {
        assert!(
            matches!(problem(b"", format), InputProblem::Empty),
            "{format:?}"
        );
    }
}

#[test]
fn truncated_binary_stl() {
    let mut b = binary_stl(2, &[TRIANGLE, TRIANGLE]);
    b.truncate(b.len() - 7);
    match problem(&b, Format::Stl) {
        InputProblem::CountBeyondFile {
            count: 2,
            needed: 184,
            available: 177,
            ..
        } => {}
        p => panic!("{p}"),
    }
}

/// A binary STL whose header starts with "solid" (as many exporters write
/// it) and whose size is off is refused as the binary file it is, by its
/// triangle count, not as a truncated ASCII STL.
#[test]
fn a_binary_stl_headed_solid_is_judged_as_binary() {
    let mut b = binary_stl(2, &[TRIANGLE, TRIANGLE]);
    b[..12].copy_from_slice(b"solid part 1");
    let mut long = b.clone();
    long.push(b'\n');
    match problem(&long, Format::Stl) {
        InputProblem::NotAMesh(why) => assert!(why.contains("2 triangles need 184 bytes"), "{why}"),
        p => panic!("{p}"),
    }
    b.truncate(b.len() - 7);
    assert!(
        matches!(
            problem(&b, Format::Stl),
            InputProblem::CountBeyondFile {
                count: 2,
                needed: 184,
                available: 177,
                ..
            }
        ),
        "{}",
        problem(&b, Format::Stl)
    );
}

#[test]
fn stl_claiming_four_billion_triangles_in_84_bytes() {
    // Refused from the header alone: 84 + 50·4e9 bytes would be needed.
    match problem(&binary_stl(4_000_000_000, &[]), Format::Stl) {
        InputProblem::CountBeyondFile {
            count: 4_000_000_000,
            needed,
            available: 84,
            ..
        } => {
            assert_eq!(needed, 84 + 50 * 4_000_000_000)
        }
        p => panic!("{p}"),
    }
}

#[test]
fn off_counts_beyond_the_file() {
    match problem(b"OFF\n4000000000 1 0\n0 0 0\n", Format::Off) {
        InputProblem::CountBeyondFile {
            what: "vertex",
            count: 4_000_000_000,
            ..
        } => {}
        p => panic!("{p}"),
    }
    match problem(b"OFF\n3 999999999 0\n0 0 0\n1 0 0\n0 1 0\n", Format::Off) {
        InputProblem::CountBeyondFile {
            what: "face",
            count: 999_999_999,
            ..
        } => {}
        p => panic!("{p}"),
    }
}

#[test]
fn ply_element_counts_beyond_the_file() {
    let ascii =
        b"ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n\
property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n";
    match problem(ascii, Format::Ply) {
        InputProblem::CountBeyondFile {
            what: "PLY vertex",
            count: 4_000_000_000,
            ..
        } => {}
        p => panic!("{p}"),
    }
    let binary = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
property float y\nproperty float z\nelement face 2000000\nproperty list uchar int vertex_indices\nend_header\n";
    let mut b = binary.to_vec();
    b.extend([0u8; 36]);
    match problem(&b, Format::Ply) {
        InputProblem::CountBeyondFile {
            what: "PLY face",
            count: 2_000_000,
            // (the 36 bytes are the vertices': none is left for a face)
            available: 0,
            ..
        } => {}
        p => panic!("{p}"),
    }
}

#[test]
fn ply_list_longer_than_the_file() {
    let mut b = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\n\
property float y\nproperty float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n"
        .to_vec();
    b.extend([0u8; 36]);
    b.extend(u32::MAX.to_be_bytes());
    b.extend([0u8; 12]);
    match problem(&b, Format::Ply) {
        InputProblem::CountBeyondFile {
            what: "PLY list item",
            count,
            ..
        } => {
            assert_eq!(count, u64::from(u32::MAX))
        }
        p => panic!("{p}"),
    }
}

#[test]
fn truncated_binary_ply() {
    let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nproperty float quality\nend_header\n"
        .to_vec();
    b.extend([0u8; 36]);
    // A quad: its 16 index bytes are there, its quality float is not (the
    // counts alone fit: a face needs at least 1 + 3·4 + 4 bytes).
    b.extend([4u8]);
    b.extend([0u8; 16]);
    assert!(matches!(
        problem(&b, Format::Ply),
        InputProblem::Truncated(_)
    ));
}

#[test]
fn obj_zero_and_out_of_range_indices() {
    let v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    for (face, bad) in [("f 0 1 2", 0), ("f 1 2 9", 9), ("f 1/1 2/2 -4/4", -4)] {
        match problem(format!("{v}f 1 2 3\n{face}\n").as_bytes(), Format::Obj) {
            InputProblem::IndexOutOfRange {
                face: 1,
                index,
                vertices: 3,
            } => assert_eq!(index, bad),
            p => panic!("{face}: {p}"),
        }
    }
}

#[test]
fn off_and_ply_out_of_range_indices() {
    match problem(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", Format::Off) {
        InputProblem::IndexOutOfRange {
            face: 0,
            index: 3,
            vertices: 3,
        } => {}
        p => panic!("{p}"),
    }
    let ply = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n";
    match problem(ply, Format::Ply) {
        InputProblem::IndexOutOfRange {
            face: 0,
            index: -1,
            vertices: 3,
        } => {}
        p => panic!("{p}"),
    }
}

#[test]
fn nan_and_infinite_coordinates() {
    let cases: [(Vec<u8>, Format, u64); 5] = [
        (b"OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n".to_vec(), Format::Off, 1),
        (b"v 0 0 0\nv 1 0 0\nv 0 1 inf\nf 1 2 3\n".to_vec(), Format::Obj, 2),
        (
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
element face 1\nproperty list uchar int vertex_indices\nend_header\n-infinity 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
                .to_vec(),
            Format::Ply,
            0,
        ),
        (binary_stl(1, &[[0., 0., 0., 1., 0., 0., 0., 1., f32::NAN]]), Format::Stl, 2),
        (
            b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e999 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n"
                .to_vec(),
            Format::Stl,
            1,
        ),
    ];
    for (bytes, format, at) in cases {
        match problem(&bytes, format) {
            InputProblem::NonFinite { vertex, value } => {
                assert_eq!(vertex, at, "{format:?}");
                assert!(!value.is_finite());
            }
            p => panic!("{format:?}: {p}"),
        }
    }
}

#[test]
fn coordinates_whose_areas_overflow_are_refused() {
    // 1e160 is finite, but its square is not: every area would be inf.
    for (bytes, format) in [
        (
            &b"OFF\n3 1 0\n0 0 0\n1e160 0 0\n0 1 0\n3 0 1 2\n"[..],
            Format::Off,
        ),
        (
            &b"v 0 0 0\nv 1 0 0\nv 0 -1e80 0\nf 1 2 3\n"[..],
            Format::Obj,
        ),
    ] {
        match problem(bytes, format) {
            InputProblem::OutOfRange { value, limit, .. } => {
                assert!(value.abs() > limit, "{format:?}: {value} within {limit}")
            }
            p => panic!("{format:?}: {p}"),
        }
    }
    // At the limit the geometry stays finite: accepted.
    let area = area_read(&corner_triangle(1e75));
    assert!(area.is_finite() && area > 0.0, "area {area}");
}

/// An OFF right triangle with legs of length `leg` at the origin.
fn corner_triangle(leg: f64) -> String {
    format!("OFF\n3 1 0\n0 0 0\n{leg:e} 0 0\n0 {leg:e} 0\n3 0 1 2\n")
}

/// The area of OFF text as read, which must be accepted.
fn area_read(off: &str) -> f64 {
    let mesh = accepted(off.as_bytes(), Format::Off);
    flatcut::geometry::Geometry::compute(&mesh, &flatcut::topology::Topology::build(&mesh)).area()
}

#[test]
fn a_mesh_too_small_to_compute_with_is_refused() {
    // 1e-100 across: every area's square underflows; a flat grid this
    // size reached the flattening, which failed on a singular system.
    match problem(corner_triangle(1e-100).as_bytes(), Format::Off) {
        InputProblem::TooSmall { extent, limit } => {
            assert!(extent < limit, "{extent} not below {limit}")
        }
        p => panic!("{p}"),
    }
    // Just above the limit the triangle keeps its area: accepted.
    let area = area_read(&corner_triangle(2e-60));
    assert!(area > 0.0, "area {area}");
}

/// An OBJ vertex followed by a statement on its line (lines joined by a
/// lone CR in an LF file) is refused: the joined vertex was dropped
/// unseen, and the faces then named other vertices than the file's.
#[test]
fn an_obj_vertex_line_holding_another_statement_is_refused() {
    let joined = b"v 0 0 0\rv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\n";
    match problem(joined, Format::Obj) {
        InputProblem::Malformed(why) => {
            assert!(why.contains("line 1") && why.contains("\"v\""), "{why}")
        }
        p => panic!("{p}"),
    }
    // a w or a colour after x y z is numbers: read
    let mesh = accepted(
        b"v 0 0 0 1\nv 1 0 0 0.5 0.5 0.5\nv 0 1 0\nf 1 2 3\n",
        Format::Obj,
    );
    assert_eq!(mesh.vertex_count(), 3);
}

/// A text format given something that is not text says what it is:
/// gzip-compressed, UTF-16 or binary, not "the mesh has no triangles".
#[test]
fn a_text_format_given_no_text_says_what_it_is() {
    let utf16: Vec<u8> = [0xff, 0xfe]
        .into_iter()
        .chain("OFF\n3 1 0\n".bytes().flat_map(|b| [b, 0]))
        .collect();
    let cases: [(&[u8], Format, &str); 4] = [
        (&[0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3], Format::Obj, "gzip"),
        (&utf16, Format::Off, "UTF-16"),
        (
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\n\0f 1 2 3\n",
            Format::Obj,
            "binary data",
        ),
        (b"OFF\n\0\x01\x02", Format::Off, "binary data"),
    ];
    for (bytes, format, what) in cases {
        match problem(bytes, format) {
            InputProblem::NotAMesh(why) => assert!(why.contains(what), "{format:?}: {why}"),
            p => panic!("{format:?}: {p}"),
        }
    }
    // Only a refusal is named so: an OBJ padded with NULs after its data
    // (each a statement OBJ does not know, skipped) still reads.
    let padded = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n\0\0\0\0";
    assert_eq!(accepted(padded, Format::Obj).triangle_count(), 1);
}

#[test]
fn no_triangles() {
    let cases: [(&[u8], Format); 6] = [
        (b"OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", Format::Off),
        (b"v 0 0 0\nv 1 0 0\n# no faces\n", Format::Obj),
        (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n", Format::Ply),
        (b"solid empty\nendsolid empty\n", Format::Stl),
        // Only degenerate triangles: a repeated corner, then collinear corners.
        (b"OFF\n3 2 0\n0 0 0\n1 0 0\n2 0 0\n3 0 0 1\n3 0 1 2\n", Format::Off),
        (&binary_stl(0, &[]), Format::Stl),
    ];
    for (bytes, format) in cases {
        assert!(
            matches!(problem(bytes, format), InputProblem::NoTriangles),
            "{format:?}"
        );
    }
}

#[test]
fn not_a_mesh() {
    let png = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x10\0\0\0\x10\x08\x06\0\0\0";
    for format in [Format::Stl, Format::Ply, Format::Off, Format::Obj] {
        assert!(
            matches!(problem(png, format), InputProblem::NotAMesh(_)),
            "{format:?}"
        );
    }
    // Any text is OBJ syntax (unknown statements are skipped): a non-mesh
    // text has no triangles.
    assert!(matches!(
        problem(b"hello, world\n", Format::Obj),
        InputProblem::NoTriangles
    ));
    assert!(matches!(
        problem(b"hello, world\n", Format::Off),
        InputProblem::NotAMesh(_)
    ));
    assert!(matches!(
        problem(
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n",
            Format::Ply
        ),
        InputProblem::NotAMesh(_)
    ));
}

#[test]
fn malformed_text() {
    let cases: [(&[u8], Format); 4] = [
        (
            b"OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n",
            Format::Off,
        ),
        (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", Format::Obj),
        (b"v 0 0 0\nv 1 0 0\nf 1 2\n", Format::Obj),
        (
            b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\nendfacet\nendsolid\n",
            Format::Stl,
        ),
    ];
    for (bytes, format) in cases {
        match problem(bytes, format) {
            InputProblem::Malformed(m) => assert!(m.starts_with("line "), "{m}"),
            p => panic!("{format:?}: {p}"),
        }
    }
}

/// One unit square (two triangles) in each text format.
fn square_texts() -> [(Vec<u8>, Format); 4] {
    let facet = |a: [u8; 3]| {
        let c = |v: u8| ["0 0 0", "1 0 0", "1 1 0", "0 1 0"][v as usize];
        format!(
            "facet normal 0 0 1\nouter loop\nvertex {}\nvertex {}\nvertex {}\nendloop\nendfacet\n",
            c(a[0]),
            c(a[1]),
            c(a[2])
        )
    };
    [
        (
            b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n".to_vec(),
            Format::Obj,
        ),
        (
            b"OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n".to_vec(),
            Format::Off,
        ),
        (
            b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n\
0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n"
                .to_vec(),
            Format::Ply,
        ),
        (
            format!(
                "solid sq\n{}{}endsolid sq\n",
                facet([0, 1, 2]),
                facet([0, 2, 3])
            )
            .into_bytes(),
            Format::Stl,
        ),
    ]
}

/// A UTF-8 byte order mark before the text is skipped: read as a token it
/// hid an OBJ's first vertex, every index after it one off, and the job
/// published a mesh of five times the area (adversarial run).
#[test]
fn a_byte_order_mark_is_skipped() {
    for (text, format) in square_texts() {
        let plain = read_bytes(&text, format, Path::new("a"), &ReadOptions::default())
            .unwrap_or_else(|e| panic!("{format:?}: {e}"))
            .0;
        let mut marked = b"\xEF\xBB\xBF".to_vec();
        marked.extend(&text);
        let read = read_bytes(&marked, format, Path::new("a"), &ReadOptions::default())
            .unwrap_or_else(|e| panic!("{format:?} with a BOM: {e}"))
            .0;
        assert_eq!(read.positions, plain.positions, "{format:?}");
        assert_eq!(read.triangles, plain.triangles, "{format:?}");
        assert_eq!(read.triangle_count(), 2, "{format:?}");
    }
}

/// A header whose counts are short of the data, or data run on past it,
/// is refused: read as declared, half a mesh was published as `target`
/// (adversarial run). Blanks, line breaks and comments after the end are
/// fine.
#[test]
fn data_past_the_declared_end_is_refused() {
    for (text, format) in square_texts() {
        let mut fine = text.clone();
        fine.extend(b"\n\n  \n");
        read_bytes(&fine, format, Path::new("a"), &ReadOptions::default())
            .unwrap_or_else(|e| panic!("{format:?}: {e}"));
    }
    let short_off = b"OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n# end\n";
    let short_ply =
        b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";
    for (bytes, format) in [(&short_off[..], Format::Off), (&short_ply[..], Format::Ply)] {
        match problem(bytes, format) {
            InputProblem::TrailingData(m) => assert!(m.contains("after"), "{m}"),
            p => panic!("{format:?}: {p}"),
        }
    }
    let mut binary = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
property float y\nproperty float z\nend_header\n"
        .to_vec();
    binary.extend([0u8; 36 + 5]);
    match problem(&binary, Format::Ply) {
        InputProblem::TrailingData(m) => assert!(m.starts_with("5 bytes"), "{m}"),
        p => panic!("{p}"),
    }
}

/// An ASCII STL cut off between two facets parses: it must still end its
/// solid (published as 25 of its 200 triangles, `target`, before).
#[test]
fn an_ascii_stl_cut_between_facets_is_truncated() {
    let (text, _) = square_texts()[3].clone();
    let text = String::from_utf8(text).unwrap();
    let cut = &text[..text
        .find("facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 1 0")
        .unwrap()];
    match problem(cut.as_bytes(), Format::Stl) {
        InputProblem::Truncated(m) => assert!(m.contains("endsolid"), "{m}"),
        p => panic!("{p}"),
    }
    let mid = &text[..text.rfind("endfacet").unwrap()];
    assert!(matches!(
        problem(mid.as_bytes(), Format::Stl),
        InputProblem::Truncated(_)
    ));
}

/// The area of a mesh read from `text`.
fn area_of(text: &[u8], format: Format) -> f64 {
    let (m, _) = read_bytes(text, format, Path::new("a"), &ReadOptions::default())
        .unwrap_or_else(|e| panic!("{format:?}: {e}"));
    (0..m.triangle_count()).map(|f| m.triangle_area(f)).sum()
}

/// A concave polygon face is triangulated by ear clipping, not fanned
/// from its first corner: an L of area 3 whose first corner is the
/// concave one (a fan from there covers 4, folded), in OBJ, OFF and PLY;
/// a convex quad keeps its fan; a polygon that crosses itself (a bow
/// tie) is refused, typed. A 40-corner star was read with 9.6 times its
/// area and published (adversarial run).
#[test]
fn concave_polygons_are_ear_clipped_and_crossing_ones_refused() {
    // the L: (1,1) is the reflex corner
    let l = "1 1 0\n2 1 0\n2 2 0\n0 2 0\n0 0 0\n1 0 0\n";
    let obj = format!(
        "{}f 1 2 3 4 5 6\n",
        l.lines().map(|v| format!("v {v}\n")).collect::<String>()
    );
    let off = format!("OFF\n6 1 0\n{l}6 0 1 2 3 4 5\n");
    let ply = format!(
        "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\n\
property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n{l}6 0 1 2 3 4 5\n"
    );
    for (text, format) in [(obj, Format::Obj), (off, Format::Off), (ply, Format::Ply)] {
        let a = area_of(text.as_bytes(), format);
        assert!((a - 3.0).abs() < 1e-12, "{format:?}: area {a}");
    }
    // a convex quad: its fan, as before
    let (quad, _) = read_bytes(
        b"v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nf 1 2 3 4\n",
        Format::Obj,
        Path::new("q"),
        &ReadOptions::default(),
    )
    .unwrap();
    assert_eq!(quad.triangles, [[0, 1, 2], [0, 2, 3]]);
    let bowtie = b"v 0 0 0\nv 1 1 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 4\n";
    match problem(bowtie, Format::Obj) {
        InputProblem::SelfCrossing {
            face: 0,
            corners: 4,
        } => {}
        p => panic!("{p}"),
    }
}

#[test]
fn over_the_byte_limit() {
    let opts = ReadOptions {
        max_bytes: 10,
        ..ReadOptions::default()
    };
    let bytes = b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    match problem_with(bytes, Format::Off, &opts) {
        InputProblem::OverLimit {
            actual, limit: 10, ..
        } => assert_eq!(actual, bytes.len() as u64),
        p => panic!("{p}"),
    }
    // From a file, refused on its size before it is read.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.off");
    std::fs::write(&path, bytes).unwrap();
    let err = read(&path, &opts).unwrap_err();
    assert!(matches!(
        &err,
        Error::Input {
            problem: InputProblem::OverLimit { .. },
            ..
        }
    ));
    assert_eq!(
        err.to_string(),
        format!(
            "{}: file size in bytes is {}, over the configured limit of 10",
            path.display(),
            bytes.len()
        )
    );
}

#[test]
fn over_the_triangle_limit() {
    let opts = ReadOptions {
        max_triangles: 1,
        ..ReadOptions::default()
    };
    let quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
    let ply = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
element face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n";
    let cases: [(&[u8], Format); 5] = [
        (&binary_stl(2, &[TRIANGLE, TRIANGLE]), Format::Stl),
        (
            b"OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n",
            Format::Off,
        ),
        (
            b"OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n",
            Format::Off,
        ),
        (quad.as_bytes(), Format::Obj),
        (ply, Format::Ply),
    ];
    for (bytes, format) in cases {
        match problem_with(bytes, format, &opts) {
            InputProblem::OverLimit {
                what: "triangle count",
                actual: 2,
                limit: 1,
            } => {}
            p => panic!("{format:?}: {p}"),
        }
    }
}

#[test]
fn unknown_extension_and_missing_file() {
    let err = read(Path::new("/nonexistent/mesh.xyz"), &ReadOptions::default()).unwrap_err();
    assert!(
        matches!(err, Error::Input { problem: InputProblem::UnknownFormat(ref e), .. } if e == "xyz")
    );
    let err = read(Path::new("/nonexistent/mesh.stl"), &ReadOptions::default()).unwrap_err();
    assert!(matches!(
        err,
        Error::Input {
            problem: InputProblem::Io(_),
            ..
        }
    ));
    assert!(err.to_string().starts_with("/nonexistent/mesh.stl: "));
}

#[test]
fn every_message_is_one_line_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &[u8]); 4] = [
        ("empty.stl", b""),
        ("short.stl", &binary_stl(4_000_000_000, &[])),
        ("index.obj", b"v 0 0 0\nf 0 1 2\n"),
        ("junk.ply", b"\x00\x01garbage\n\n"),
    ];
    for (name, bytes) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let message = read(&path, &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            message.starts_with(&format!("{}: ", path.display())),
            "{message}"
        );
        assert!(!message.contains('\n'), "{message}");
    }
}
