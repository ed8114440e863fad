//! Wavefront OBJ: `v x y z` and `f` with `a`, `a/b`, `a/b/c` or `a//c`
//! corners (1-based; negative indices count back from the last vertex read).
//! Polygons are fan-triangulated; every other statement (`vt`, `vn`, `o`,
//! `g`, `usemtl`, `s`, ...) and `#` comments are skipped.
use super::text::{Number, Scanner, shown};
use super::{Parsed, ReadOptions, check_triangle_limit, fan_face};
use crate::error::InputProblem;

pub(super) fn parse(bytes: &[u8], opts: &ReadOptions) -> Result<Parsed, InputProblem> {
    let mut s = Scanner::new(bytes, Some(b'#'));
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut polygons = Vec::new();
    let mut polygon: Vec<u32> = Vec::new();
    // Faces read so far, and the largest positive index they use (checked
    // against the vertex count at the end: a face may precede its vertices).
    let mut faces = 0u64;
    let mut max_index: Option<(u64, u64)> = None;
    loop {
        match s.token_in_line() {
            Some(b"v") => {
                let p = [
                    s.number_in_line::<f64>("vertex x")?,
                    s.number_in_line::<f64>("vertex y")?,
                    s.number_in_line::<f64>("vertex z")?,
                ];
                if let Some(&value) = p.iter().find(|c| !c.is_finite()) {
                    return Err(InputProblem::NonFinite {
                        vertex: positions.len() as u64,
                        value,
                    });
                }
                // What follows x y z (a w, or a colour) is numbers: a
                // statement there is a line joined to this one (by a lone
                // CR in an LF file), whose vertex was dropped unseen.
                while let Some(extra) = s.token_in_line() {
                    if f64::parse(extra).is_none() {
                        return Err(s.malformed(&format!(
                            "expected a number after the vertex's x y z (w or a colour), found {:?}: is a line break missing?",
                            shown(extra)
                        )));
                    }
                }
                positions.push(p);
            }
            Some(b"f") => {
                polygon.clear();
                while let Some(corner) = s.token_in_line() {
                    let index = corner.split(|&b| b == b'/').next().unwrap_or_default();
                    let Some(i) = i64::parse(index) else {
                        return Err(s.malformed(&format!(
                            "expected a vertex index, found {:?}",
                            shown(corner)
                        )));
                    };
                    let out_of_range = || InputProblem::IndexOutOfRange {
                        face: faces,
                        index: i,
                        vertices: positions.len() as u64,
                    };
                    let v = match i {
                        0 => return Err(out_of_range()),
                        1.. => {
                            let v = i as u64 - 1;
                            if max_index.is_none_or(|(_, m)| v > m) {
                                max_index = Some((faces, v));
                            }
                            u32::try_from(v).map_err(|_| out_of_range())?
                        }
                        _ => {
                            let back = i.unsigned_abs();
                            let len = positions.len() as u64;
                            if back > len {
                                return Err(out_of_range());
                            }
                            (len - back) as u32
                        }
                    };
                    polygon.push(v);
                }
                if polygon.len() < 3 {
                    return Err(s.malformed(&format!(
                        "a face with {} vertices (at least 3 needed)",
                        polygon.len()
                    )));
                }
                check_triangle_limit((triangles.len() + polygon.len() - 2) as u64, opts)?;
                fan_face(faces, &polygon, &mut triangles, &mut polygons);
                faces += 1;
            }
            _ => {}
        }
        if !s.next_line() {
            break;
        }
    }
    if let Some((face, v)) = max_index.filter(|&(_, v)| v >= positions.len() as u64) {
        return Err(InputProblem::IndexOutOfRange {
            face,
            index: (v + 1) as i64,
            vertices: positions.len() as u64,
        });
    }
    super::weld::vertex_id(positions.len())?;
    Ok(Parsed {
        raw_vertices: positions.len(),
        positions,
        triangles,
        exactly_welded: false,
        polygons,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_str(text: &str) -> Result<Parsed, InputProblem> {
        parse(text.as_bytes(), &ReadOptions::default())
    }

    #[test]
    fn all_corner_forms_negative_indices_and_skipped_statements() {
        let text = "# cube corner\no thing\ng group\nusemtl red\ns 1\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1.0\n\
vt 0 0\nvn 0 0 1\nf 1 2/1 3/1/1\nf -4//1 -2 -1\nl 1 2\nf 1/1 2/2 3/3 4/4\nunknown line here\n";
        let p = parse_str(text).unwrap();
        assert_eq!(p.positions.len(), 4);
        assert_eq!(
            p.triangles,
            vec![[0, 1, 2], [0, 2, 3], [0, 1, 2], [0, 2, 3]]
        );
    }

    #[test]
    fn face_before_its_vertices_is_accepted() {
        let p = parse_str("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
        assert_eq!(p.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn zero_and_out_of_range_indices_are_refused() {
        let base = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        for (face, index) in [("f 0 1 2", 0), ("f 1 2 4", 4), ("f -4 1 2", -4)] {
            match parse_str(&format!("{base}{face}\n")) {
                Err(InputProblem::IndexOutOfRange {
                    index: i,
                    vertices: 3,
                    ..
                }) => {
                    assert_eq!(i, index)
                }
                other => panic!("{face}: {other:?}"),
            }
        }
    }
}
