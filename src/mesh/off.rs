//! Object File Format (ASCII): a header `OFF` (or `COFF`, `NOFF`, `STOFF`,
//! ... for colours, normals, texture coordinates), the counts
//! `vertices faces edges`, one vertex per line (`x y z`, extra columns
//! ignored) and one face per line (`n i1 … in`, extra columns ignored).
//! `#` starts a comment. Polygons are fan-triangulated.
use super::text::{Scanner, shown};
use super::{Parsed, ReadOptions, check_triangle_limit, fan_face};
use crate::error::InputProblem;

/// Fewest bytes a vertex line takes (`0 0 0\n`) and a face line (`3 0 1 2\n`).
const MIN_VERTEX_BYTES: u64 = 6;
const MIN_FACE_BYTES: u64 = 8;

pub(super) fn parse(bytes: &[u8], opts: &ReadOptions) -> Result<Parsed, InputProblem> {
    let mut s = Scanner::new(bytes, Some(b'#'));
    let header = s.token().unwrap_or_default();
    check_header(header)?;
    let nv: u64 = s.number("the vertex count")?;
    let nf: u64 = s.number("the face count")?;
    let _edges: u64 = s.number("the edge count")?;
    s.next_line();

    let available = s.remaining() as u64 + 1; // the last line may lack its '\n'
    for (what, count, min) in [
        ("vertex", nv, MIN_VERTEX_BYTES),
        ("face", nf, MIN_FACE_BYTES),
    ] {
        let needed = count.saturating_mul(min);
        if needed > available {
            return Err(InputProblem::CountBeyondFile {
                what,
                count,
                needed,
                available: available - 1,
            });
        }
    }
    check_triangle_limit(nf, opts)?;
    let nv = nv as usize; // both fit: bounded by the file size above
    let nf = nf as usize;

    let mut positions = Vec::with_capacity(nv);
    for v in 0..nv {
        let p = [
            s.number::<f64>("vertex x")?,
            s.number_in_line::<f64>("vertex y")?,
            s.number_in_line::<f64>("vertex z")?,
        ];
        if let Some(&value) = p.iter().find(|c| !c.is_finite()) {
            return Err(InputProblem::NonFinite {
                vertex: v as u64,
                value,
            });
        }
        positions.push(p);
        s.next_line();
    }

    let mut triangles = Vec::with_capacity(nf);

    let mut polygons = Vec::new();
    let mut polygon: Vec<u32> = Vec::new();
    for f in 0..nf {
        let n: u64 = s.number("a face's vertex count")?;
        if n < 3 {
            return Err(s.malformed(&format!("face {f} has {n} vertices (at least 3 needed)")));
        }
        polygon.clear();
        for _ in 0..n {
            let i: u64 = s.number_in_line("a vertex index")?;
            if i >= nv as u64 {
                return Err(InputProblem::IndexOutOfRange {
                    face: f as u64,
                    index: i64::try_from(i).unwrap_or(i64::MAX),
                    vertices: nv as u64,
                });
            }
            polygon.push(i as u32);
        }
        check_triangle_limit((triangles.len() + polygon.len() - 2) as u64, opts)?;
        fan_face(f as u64, &polygon, &mut triangles, &mut polygons);
        s.next_line();
    }
    s.end(&format!("the {nf} faces"))?;
    Ok(Parsed {
        positions,
        triangles,
        raw_vertices: nv,
        exactly_welded: false,
        polygons,
    })
}

/// `[ST][C][N][4][n]OFF`: texture, colour and normal variants are read (their
/// extra columns skipped); 4D and n-dimensional ones are refused.
fn check_header(header: &[u8]) -> Result<(), InputProblem> {
    let Some(prefix) = header.strip_suffix(b"OFF") else {
        return Err(InputProblem::NotAMesh(format!(
            "expected an OFF header, found {:?}",
            shown(header)
        )));
    };
    let prefix = prefix.strip_prefix(b"ST").unwrap_or(prefix);
    let prefix = prefix.strip_prefix(b"C").unwrap_or(prefix);
    let prefix = prefix.strip_prefix(b"N").unwrap_or(prefix);
    if prefix.is_empty() {
        Ok(())
    } else {
        Err(InputProblem::NotAMesh(format!(
            "unsupported OFF variant {:?} (only 3D OFF, COFF, NOFF, STOFF)",
            shown(header)
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_colours_and_a_quad() {
        let text = b"COFF\n# a comment\n4 1 0\n0 0 0 255 0 0\n1 0 0 255 0 0 # red\n\n1 1 0 0 255 0\n0 1 0 0 0 255\n4 0 1 2 3 200 200 200\n";
        let p = parse(text, &ReadOptions::default()).unwrap();
        assert_eq!(p.positions.len(), 4);
        assert_eq!(p.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn counts_on_the_header_line() {
        let p = parse(
            b"OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2",
            &ReadOptions::default(),
        )
        .unwrap();
        assert_eq!(p.triangles.len(), 1);
    }

    #[test]
    fn four_dimensional_is_refused() {
        assert!(matches!(
            parse(b"4OFF\n0 0 0\n", &ReadOptions::default()),
            Err(InputProblem::NotAMesh(_))
        ));
    }
}
