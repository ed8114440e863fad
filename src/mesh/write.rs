//! Writers for the formats flatcut reads: OBJ (optionally with one UV per
//! vertex), PLY (ASCII or binary, optionally coloured per vertex or face),
//! STL (binary or ASCII) and OFF. Each `write_*_to` writes to any
//! [`Write`]; each `write_*` buffers into a file and names it in its error.
//! Coordinates are written in full precision (shortest text that reads back
//! to the same `f64`; STL is `f32` by definition).
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use super::Mesh;
use crate::error::{Error, Result};

/// PLY body encoding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlyEncoding {
    Ascii,
    BinaryLittleEndian,
    BinaryBigEndian,
}

/// Optional RGB colours in a PLY file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlyColors<'a> {
    None,
    /// One colour per vertex.
    Vertex(&'a [[u8; 3]]),
    /// One colour per triangle.
    Face(&'a [[u8; 3]]),
}

/// Creates `path` and runs `write` on a buffered writer for it.
fn to_file(path: &Path, write: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>) -> Result<()> {
    let out = |source| Error::Output {
        file: path.to_path_buf(),
        source,
    };
    let mut w = BufWriter::with_capacity(1 << 16, File::create(path).map_err(out)?);
    write(&mut w).map_err(out)?;
    w.flush().map_err(out)
}

fn check_len(what: &str, len: usize, expected: usize) -> io::Result<()> {
    if len == expected {
        Ok(())
    } else {
        Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{len} {what} given for {expected} elements"),
        ))
    }
}

/// Wavefront OBJ; with `uv`, one `vt` per vertex and faces `f a/a b/b c/c`.
pub fn write_obj(path: &Path, mesh: &Mesh, uv: Option<&[[f64; 2]]>) -> Result<()> {
    to_file(path, |w| write_obj_to(w, mesh, uv))
}

/// [`write_obj`] to any writer.
pub fn write_obj_to(w: &mut impl Write, mesh: &Mesh, uv: Option<&[[f64; 2]]>) -> io::Result<()> {
    writeln!(
        w,
        "# flatcut: {} vertices, {} triangles",
        mesh.vertex_count(),
        mesh.triangle_count()
    )?;
    for [x, y, z] in &mesh.positions {
        writeln!(w, "v {x:?} {y:?} {z:?}")?;
    }
    if let Some(uv) = uv {
        check_len("UVs", uv.len(), mesh.vertex_count())?;
        for [u, v] in uv {
            writeln!(w, "vt {u:?} {v:?}")?;
        }
    }
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| i + 1);
        if uv.is_some() {
            writeln!(w, "f {a}/{a} {b}/{b} {c}/{c}")?;
        } else {
            writeln!(w, "f {a} {b} {c}")?;
        }
    }
    Ok(())
}

/// Stanford PLY with `double` coordinates and `uint` indices.
pub fn write_ply(path: &Path, mesh: &Mesh, enc: PlyEncoding, colors: PlyColors) -> Result<()> {
    to_file(path, |w| write_ply_to(w, mesh, enc, colors))
}

/// [`write_ply`] to any writer.
pub fn write_ply_to(
    w: &mut impl Write,
    mesh: &Mesh,
    enc: PlyEncoding,
    colors: PlyColors,
) -> io::Result<()> {
    let (vertex_colors, face_colors) = match colors {
        PlyColors::None => (None, None),
        PlyColors::Vertex(c) => (Some(c), None),
        PlyColors::Face(c) => (None, Some(c)),
    };
    if let Some(c) = vertex_colors {
        check_len("vertex colours", c.len(), mesh.vertex_count())?;
    }
    if let Some(c) = face_colors {
        check_len("face colours", c.len(), mesh.triangle_count())?;
    }
    let format = match enc {
        PlyEncoding::Ascii => "ascii",
        PlyEncoding::BinaryLittleEndian => "binary_little_endian",
        PlyEncoding::BinaryBigEndian => "binary_big_endian",
    };
    let rgb = "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    write!(
        w,
        "ply\nformat {format} 1.0\ncomment flatcut\nelement vertex {}\n\
         property double x\nproperty double y\nproperty double z\n{}\
         element face {}\nproperty list uchar uint vertex_indices\n{}end_header\n",
        mesh.vertex_count(),
        if vertex_colors.is_some() { rgb } else { "" },
        mesh.triangle_count(),
        if face_colors.is_some() { rgb } else { "" },
    )?;
    let big = enc == PlyEncoding::BinaryBigEndian;
    let f64_bytes = |v: f64| {
        if big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    };
    let u32_bytes = |v: u32| {
        if big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    };
    for (i, p) in mesh.positions.iter().enumerate() {
        let color = vertex_colors.map(|c| c[i]);
        if enc == PlyEncoding::Ascii {
            write!(w, "{:?} {:?} {:?}", p[0], p[1], p[2])?;
            if let Some([r, g, b]) = color {
                write!(w, " {r} {g} {b}")?;
            }
            writeln!(w)?;
        } else {
            for &c in p {
                w.write_all(&f64_bytes(c))?;
            }
            if let Some(c) = color {
                w.write_all(&c)?;
            }
        }
    }
    for (i, t) in mesh.triangles.iter().enumerate() {
        let color = face_colors.map(|c| c[i]);
        if enc == PlyEncoding::Ascii {
            write!(w, "3 {} {} {}", t[0], t[1], t[2])?;
            if let Some([r, g, b]) = color {
                write!(w, " {r} {g} {b}")?;
            }
            writeln!(w)?;
        } else {
            w.write_all(&[3])?;
            for &v in t {
                w.write_all(&u32_bytes(v))?;
            }
            if let Some(c) = color {
                w.write_all(&c)?;
            }
        }
    }
    Ok(())
}

/// STL, binary (`f32` little-endian records) or ASCII, with each facet's
/// unit normal (zero for a degenerate triangle).
pub fn write_stl(path: &Path, mesh: &Mesh, binary: bool) -> Result<()> {
    to_file(path, |w| write_stl_to(w, mesh, binary))
}

/// [`write_stl`] to any writer.
pub fn write_stl_to(w: &mut impl Write, mesh: &Mesh, binary: bool) -> io::Result<()> {
    let normals = (0..mesh.triangle_count()).map(|f| unit_normal(mesh.corners(f)));
    if binary {
        let count = u32::try_from(mesh.triangle_count()).map_err(|_| {
            io::Error::new(
                io::ErrorKind::InvalidInput,
                "over 2^32 triangles for binary STL",
            )
        })?;
        let mut header = [b' '; 80];
        header[..18].copy_from_slice(b"flatcut binary STL");
        w.write_all(&header)?;
        w.write_all(&count.to_le_bytes())?;
        for (f, n) in normals.enumerate() {
            let mut record = [0u8; 50];
            let values = std::iter::once(n).chain(mesh.corners(f)).flatten();
            for (slot, v) in record.chunks_exact_mut(4).zip(values) {
                slot.copy_from_slice(&(v as f32).to_le_bytes());
            }
            w.write_all(&record)?;
        }
    } else {
        writeln!(w, "solid flatcut")?;
        for (f, [nx, ny, nz]) in normals.enumerate() {
            writeln!(w, "facet normal {nx:?} {ny:?} {nz:?}\n outer loop")?;
            for p in mesh.corners(f) {
                let [x, y, z] = p.map(|c| c as f32);
                writeln!(w, "  vertex {x:?} {y:?} {z:?}")?;
            }
            writeln!(w, " endloop\nendfacet")?;
        }
        writeln!(w, "endsolid flatcut")?;
    }
    Ok(())
}

/// The unit normal of a triangle, or zero when it has no area.
fn unit_normal([p, q, r]: [[f64; 3]; 3]) -> [f64; 3] {
    let u = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
    let v = [r[0] - p[0], r[1] - p[1], r[2] - p[2]];
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if len > 0.0 {
        n.map(|c| c / len)
    } else {
        [0.0; 3]
    }
}

/// Object File Format: `OFF`, counts, vertices, triangles.
pub fn write_off(path: &Path, mesh: &Mesh) -> Result<()> {
    to_file(path, |w| write_off_to(w, mesh))
}

/// [`write_off`] to any writer.
pub fn write_off_to(w: &mut impl Write, mesh: &Mesh) -> io::Result<()> {
    writeln!(
        w,
        "OFF\n{} {} 0",
        mesh.vertex_count(),
        mesh.triangle_count()
    )?;
    for [x, y, z] in &mesh.positions {
        writeln!(w, "{x:?} {y:?} {z:?}")?;
    }
    for [a, b, c] in &mesh.triangles {
        writeln!(w, "3 {a} {b} {c}")?;
    }
    Ok(())
}
