//! STL, binary and ASCII. Binary is recognised by the size equation
//! `84 + 50·n` (n from the header) and not by the word `solid`, which many
//! binary exporters write into the 80-byte header; a file that fails the
//! equation is ASCII when it starts with `solid` and holds no NUL byte in
//! its first 134 ([`has_nul`]), else a binary STL of the wrong size. Corners are welded exactly
//! while reading, so the raw triangle soup is never stored.
use super::text::{Scanner, shown, starts_with_word, without_bom};
use super::weld::{Bits, ExactWelder};
use super::{Parsed, ReadOptions, check_triangle_limit};
use crate::error::InputProblem;

const HEADER: u64 = 84;
const RECORD: u64 = 50;

pub(super) fn parse(bytes: &[u8], opts: &ReadOptions) -> Result<Parsed, InputProblem> {
    let len = bytes.len() as u64;
    let claimed = bytes
        .get(80..84)
        .map(|c| u64::from(u32::from_le_bytes([c[0], c[1], c[2], c[3]])));
    match claimed {
        Some(n) if HEADER + RECORD * n == len => parse_binary(bytes, n, opts),
        _ if starts_with_word(without_bom(bytes), b"solid") && !has_nul(bytes) => {
            parse_ascii(bytes, opts)
        }
        None => Err(InputProblem::NotAMesh(format!(
            "{len} bytes is shorter than a binary STL header (84) and is not ASCII STL text (starting with \"solid\", no NUL byte)"
        ))),
        Some(n) => {
            let needed = HEADER + RECORD * n;
            if len < needed {
                Err(InputProblem::CountBeyondFile {
                    what: "binary STL triangle",
                    count: n,
                    needed,
                    available: len,
                })
            } else {
                Err(InputProblem::NotAMesh(format!(
                    "neither ASCII STL text (starting with \"solid\", no NUL byte) nor binary STL: the header's {n} triangles need {needed} bytes, the file has {len}"
                )))
            }
        }
    }
}

/// A NUL byte in the header and first record: binary (its header's
/// padding, its floats' zero bytes), even where the header starts with
/// `solid`, as many exporters write it. Text never holds one. A binary STL
/// whose size is off by a byte was read as text and refused as a truncated
/// ASCII STL ("ends after 0 facets"), not as the binary file it is.
fn has_nul(bytes: &[u8]) -> bool {
    bytes[..bytes.len().min((HEADER + RECORD) as usize)].contains(&0)
}

fn parse_binary(bytes: &[u8], n: u64, opts: &ReadOptions) -> Result<Parsed, InputProblem> {
    check_triangle_limit(n, opts)?;
    // n fits: the file holds 50·n bytes, and the limit was checked.
    let n = n as usize;
    // A closed mesh has about n/2 vertices; an open one a few more.
    let mut welder = ExactWelder::with_capacity(n / 2 + n / 16 + 3);
    let mut triangles = Vec::with_capacity(n);
    for (f, record) in bytes[HEADER as usize..]
        .chunks_exact(RECORD as usize)
        .enumerate()
    {
        let mut tri = [0u32; 3];
        for (k, corner) in tri.iter_mut().enumerate() {
            let at = 12 + 12 * k;
            let c = |i: usize| {
                let b = &record[at + 4 * i..at + 4 * i + 4];
                f32::from_le_bytes([b[0], b[1], b[2], b[3]])
            };
            let q = [c(0), c(1), c(2)];
            if let Some(&value) = q.iter().find(|v| !v.is_finite()) {
                return Err(InputProblem::NonFinite {
                    vertex: (3 * f + k) as u64,
                    value: f64::from(value),
                });
            }
            *corner = welder.insert(Bits::of_f32(q), q.map(f64::from))?;
        }
        triangles.push(tri);
    }
    Ok(Parsed {
        positions: welder.positions,
        triangles,
        raw_vertices: 3 * n,
        exactly_welded: true,
        polygons: Vec::new(),
    })
}

/// `solid` … `facet normal` … `outer loop` `vertex x y z` ×3 `endloop`
/// `endfacet` … `endsolid`; several solids may follow each other.
fn parse_ascii(bytes: &[u8], opts: &ReadOptions) -> Result<Parsed, InputProblem> {
    let mut s = Scanner::new(bytes, None);
    let mut welder = ExactWelder::with_capacity(0);
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut corners: Option<([u32; 3], usize)> = None;
    let mut raw_vertices = 0usize;
    let mut lower = [0u8; 8];
    // (a file cut off between facets still parses: it must end its solid)
    let (mut in_solid, mut in_facet) = (false, false);
    while let Some(tok) = s.token() {
        // Keywords in any case (some exporters write `SOLID`, `FACET`, ...).
        let keyword: &[u8] = match lower.get_mut(..tok.len()) {
            Some(buf) => {
                buf.copy_from_slice(tok);
                buf.make_ascii_lowercase();
                buf
            }
            None => tok,
        };
        match keyword {
            b"solid" | b"endsolid" | b"facet" => {
                in_solid = keyword != b"endsolid";
                in_facet = keyword == b"facet";
                // A name, or `normal nx ny nz`: nothing we use.
                s.next_line();
            }
            b"outer" => {
                if !s
                    .token_in_line()
                    .is_some_and(|t| t.eq_ignore_ascii_case(b"loop"))
                {
                    return Err(s.malformed("expected \"outer loop\""));
                }
                corners = Some(([0; 3], 0));
            }
            b"vertex" => {
                let Some((tri, k)) = corners.as_mut() else {
                    return Err(s.malformed("\"vertex\" outside \"outer loop\""));
                };
                if *k == 3 {
                    return Err(s.malformed("more than three vertices in a facet"));
                }
                let p = [
                    s.number_in_line::<f64>("vertex x")?,
                    s.number_in_line::<f64>("vertex y")?,
                    s.number_in_line::<f64>("vertex z")?,
                ];
                if let Some(&value) = p.iter().find(|v| !v.is_finite()) {
                    return Err(InputProblem::NonFinite {
                        vertex: raw_vertices as u64,
                        value,
                    });
                }
                raw_vertices += 1;
                tri[*k] = welder.insert(Bits::of(p), p)?;
                *k += 1;
            }
            b"endloop" => match corners.take() {
                Some((tri, 3)) => {
                    check_triangle_limit(triangles.len() as u64 + 1, opts)?;
                    triangles.push(tri);
                }
                _ => return Err(s.malformed("a facet without exactly three vertices")),
            },
            b"endfacet" => in_facet = false,
            _ => {
                return Err(s.malformed(&format!("unexpected {:?} in ASCII STL", shown(tok))));
            }
        }
    }
    if corners.is_some() || in_facet {
        return Err(InputProblem::Truncated(
            "the file ends inside a facet".into(),
        ));
    }
    if in_solid {
        return Err(InputProblem::Truncated(format!(
            "the file ends after {} facets with no \"endsolid\"",
            triangles.len()
        )));
    }
    Ok(Parsed {
        positions: welder.positions,
        triangles,
        raw_vertices,
        exactly_welded: true,
        polygons: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_two_solids() {
        let text = b"solid a\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid a\n\
solid b\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid b\n";
        let p = parse(text, &ReadOptions::default()).unwrap();
        assert_eq!(p.raw_vertices, 6);
        assert_eq!(p.positions.len(), 4);
        assert_eq!(p.triangles, vec![[0, 1, 2], [1, 3, 2]]);
    }

    #[test]
    fn ascii_keywords_in_capitals() {
        let text = b"SOLID A\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX 0 0 0\nVERTEX 1 0 0\nVERTEX 0 1 0\nENDLOOP\nENDFACET\nENDSOLID A\n";
        assert_eq!(
            parse(text, &ReadOptions::default())
                .unwrap()
                .triangles
                .len(),
            1
        );
    }

    #[test]
    fn binary_header_starting_with_solid_is_binary() {
        let mut b = b"solid but binary".to_vec();
        b.resize(80, b' ');
        b.extend(1u32.to_le_bytes());
        for v in [0f32, 0., 1., 0., 0., 0., 1., 0., 0., 0., 1., 0.] {
            b.extend(v.to_le_bytes());
        }
        b.extend([0, 0]);
        let p = parse(&b, &ReadOptions::default()).unwrap();
        assert_eq!(p.triangles.len(), 1);
        assert_eq!(p.positions[1], [1.0, 0.0, 0.0]);
    }
}
