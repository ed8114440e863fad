//! Stanford PLY: `ascii`, `binary_little_endian` and `binary_big_endian`.
//! The `vertex` element's `x`, `y`, `z` (any numeric type) and the `face`
//! element's integer list `vertex_indices` (or `vertex_index`, any integer
//! count and item type) are read; every other property and element is
//! skipped. Polygons are fan-triangulated. All element counts are checked
//! against the bytes that follow the header before anything is allocated.
use super::text::{Number, Scanner, shown};
use super::weld::vertex_id;
use super::{Parsed, ReadOptions, check_triangle_limit, fan_face};
use crate::error::InputProblem;

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &[u8]) -> Option<Scalar> {
        Some(match name {
            b"char" | b"int8" => Scalar::I8,
            b"uchar" | b"uint8" => Scalar::U8,
            b"short" | b"int16" => Scalar::I16,
            b"ushort" | b"uint16" => Scalar::U16,
            b"int" | b"int32" => Scalar::I32,
            b"uint" | b"uint32" => Scalar::U32,
            b"float" | b"float32" => Scalar::F32,
            b"double" | b"float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Clone, Copy, Debug)]
enum Property {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

/// What the reader does with a property.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    Skip,
    /// Coordinate 0, 1 or 2 of a vertex.
    Coordinate(usize),
    /// The vertex list of a face.
    Corners,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    properties: Vec<(Property, Role)>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Binary { big_endian: bool },
}

pub(super) fn parse(bytes: &[u8], opts: &ReadOptions) -> Result<Parsed, InputProblem> {
    let (encoding, elements, body) = parse_header(bytes)?;
    let nv = elements
        .iter()
        .find(|e| e.name == "vertex")
        .map_or(0, |e| e.count);
    let nf = elements
        .iter()
        .find(|e| e.properties.iter().any(|p| p.1 == Role::Corners))
        .map_or(0, |e| e.count);
    check_counts(&elements, encoding, body.len() as u64)?;
    check_triangle_limit(nf, opts)?;
    vertex_id(nv as usize)?;
    // Both fit in memory: bounded by the file size just checked.
    let mut positions = Vec::with_capacity(nv as usize);
    let mut triangles = Vec::with_capacity(nf as usize);
    let mut polygons = Vec::new();
    let mut reader = match encoding {
        Encoding::Ascii => Body::Ascii {
            s: Scanner::new(body, None),
            first: true,
        },
        Encoding::Binary { big_endian } => Body::Binary {
            bytes: body,
            pos: 0,
            big_endian,
        },
    };
    let mut polygon: Vec<u32> = Vec::new();
    let mut face = 0u64;
    for element in &elements {
        if element.properties.is_empty() && matches!(encoding, Encoding::Binary { .. }) {
            continue; // takes no bytes, however many there are
        }
        for _ in 0..element.count {
            let mut p = [0.0; 3];
            reader.start_element();
            for &(property, role) in &element.properties {
                match (property, role) {
                    (Property::Scalar(ty), Role::Coordinate(k)) => p[k] = reader.float(ty)?,
                    (Property::Scalar(ty), _) => reader.skip_scalar(ty)?,
                    (Property::List { count, item }, role) => {
                        let n = reader.integer(count)?;
                        let n = u64::try_from(n)
                            .map_err(|_| reader.malformed("a negative list length"))?;
                        reader.check_room(n, item)?;
                        if role != Role::Corners {
                            reader.skip_list(n, item)?;
                            continue;
                        }
                        if n < 3 {
                            return Err(reader.malformed(&format!(
                                "face {face} has {n} vertices (at least 3 needed)"
                            )));
                        }
                        check_triangle_limit(triangles.len() as u64 + n - 2, opts)?;
                        polygon.clear();
                        for _ in 0..n {
                            let i = reader.integer(item)?;
                            match u32::try_from(i) {
                                Ok(v) if u64::from(v) < nv => polygon.push(v),
                                _ => {
                                    return Err(InputProblem::IndexOutOfRange {
                                        face,
                                        index: i,
                                        vertices: nv,
                                    });
                                }
                            }
                        }
                        fan_face(face, &polygon, &mut triangles, &mut polygons);
                        face += 1;
                    }
                }
            }
            if element.name == "vertex" {
                if let Some(&value) = p.iter().find(|c| !c.is_finite()) {
                    return Err(InputProblem::NonFinite {
                        vertex: positions.len() as u64,
                        value,
                    });
                }
                positions.push(p);
            }
        }
    }
    reader.end()?;
    Ok(Parsed {
        raw_vertices: positions.len(),
        positions,
        triangles,
        exactly_welded: false,
        polygons,
    })
}

/// Reads the header up to `end_header`; returns the encoding, the elements
/// and the bytes after the header.
fn parse_header(bytes: &[u8]) -> Result<(Encoding, Vec<Element>, &[u8]), InputProblem> {
    let not_ply =
        || InputProblem::NotAMesh("does not start with the PLY magic line \"ply\"".into());
    let mut s = Scanner::new(bytes, None);
    if s.token_in_line() != Some(b"ply") || s.token_in_line().is_some() {
        return Err(not_ply());
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        if !s.next_line() {
            return Err(InputProblem::Truncated(
                "the PLY header has no end_header".into(),
            ));
        }
        match s.token_in_line() {
            Some(b"format") => {
                encoding = Some(match s.token_in_line() {
                    Some(b"ascii") => Encoding::Ascii,
                    Some(b"binary_little_endian") => Encoding::Binary { big_endian: false },
                    Some(b"binary_big_endian") => Encoding::Binary { big_endian: true },
                    other => {
                        return Err(s.malformed(&format!(
                            "unknown PLY format {:?}",
                            shown(other.unwrap_or_default())
                        )));
                    }
                });
            }
            Some(b"element") => {
                let name = s
                    .token_in_line()
                    .ok_or_else(|| s.malformed("element without a name"))?;
                let count = s.number_in_line::<u64>("an element count")?;
                elements.push(Element {
                    name: String::from_utf8_lossy(name).into_owned(),
                    count,
                    properties: Vec::new(),
                });
            }
            Some(b"property") => {
                let element = elements
                    .last_mut()
                    .ok_or_else(|| s.malformed("property before any element"))?;
                let scalar = |s: &mut Scanner| {
                    let t = s.token_in_line().unwrap_or_default();
                    Scalar::from_name(t)
                        .ok_or_else(|| s.malformed(&format!("unknown PLY type {:?}", shown(t))))
                };
                let first = s.token_in_line().unwrap_or_default();
                let property = if first == b"list" {
                    let count = scalar(&mut s)?;
                    let item = scalar(&mut s)?;
                    if !count.is_integer() {
                        return Err(s.malformed("a list length type must be an integer type"));
                    }
                    Property::List { count, item }
                } else {
                    let ty = Scalar::from_name(first).ok_or_else(|| {
                        s.malformed(&format!("unknown PLY type {:?}", shown(first)))
                    })?;
                    Property::Scalar(ty)
                };
                let name = s
                    .token_in_line()
                    .ok_or_else(|| s.malformed("property without a name"))?;
                let role = match (element.name.as_str(), name, property) {
                    ("vertex", b"x", Property::Scalar(_)) => Role::Coordinate(0),
                    ("vertex", b"y", Property::Scalar(_)) => Role::Coordinate(1),
                    ("vertex", b"z", Property::Scalar(_)) => Role::Coordinate(2),
                    ("face", b"vertex_indices" | b"vertex_index", Property::List { item, .. }) => {
                        if !item.is_integer() {
                            return Err(s.malformed("face vertex indices must be an integer type"));
                        }
                        Role::Corners
                    }
                    _ => Role::Skip,
                };
                element.properties.push((property, role));
            }
            Some(b"end_header") => break,
            Some(b"comment" | b"obj_info") | None => {}
            Some(other) => {
                return Err(s.malformed(&format!("unknown PLY header line {:?}", shown(other))));
            }
        }
    }
    s.next_line();
    let encoding = encoding
        .ok_or_else(|| InputProblem::NotAMesh("the PLY header has no format line".into()))?;
    if let Some(v) = elements.iter().find(|e| e.name == "vertex") {
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            if !v.properties.iter().any(|p| p.1 == Role::Coordinate(k)) {
                return Err(InputProblem::NotAMesh(format!(
                    "the vertex element has no property {axis}"
                )));
            }
        }
    }
    Ok((encoding, elements, &bytes[s.offset()..]))
}

/// Refuses element counts whose smallest possible encoding does not fit in
/// the `available` body bytes (a face needs at least three indices).
fn check_counts(
    elements: &[Element],
    encoding: Encoding,
    available: u64,
) -> Result<(), InputProblem> {
    // ASCII: at least one character and one separator per number; the last
    // number of the file may lack its separator.
    let slack = u64::from(encoding == Encoding::Ascii);
    let mut needed = 0u64;
    for e in elements {
        let per_element: u64 = e
            .properties
            .iter()
            .map(|&(p, role)| {
                let min_items: usize = if role == Role::Corners { 3 } else { 0 };
                match (encoding, p) {
                    (Encoding::Ascii, Property::Scalar(_)) => 2,
                    (Encoding::Ascii, Property::List { .. }) => 2 + 2 * min_items as u64,
                    (_, Property::Scalar(t)) => t.size() as u64,
                    (_, Property::List { count, item }) => {
                        (count.size() + min_items * item.size()) as u64
                    }
                }
            })
            .sum();
        // An ASCII element is a line, so at least its line break.
        let per_element = per_element.max(u64::from(encoding == Encoding::Ascii));
        let need = e.count.saturating_mul(per_element);
        needed = needed.saturating_add(need);
        if needed > available + slack {
            let what = match e.name.as_str() {
                "vertex" => "PLY vertex",
                "face" => "PLY face",
                _ => "PLY element",
            };
            return Err(InputProblem::CountBeyondFile {
                what,
                count: e.count,
                needed: need,
                // what the elements before leave of the body, at least
                available: (available + slack).saturating_sub(needed - need),
            });
        }
    }
    Ok(())
}

/// The bytes after the header, in either encoding.
enum Body<'a> {
    /// One element per line; `first` is set until the element's first value
    /// is read (that one may follow blank lines).
    Ascii { s: Scanner<'a>, first: bool },
    Binary {
        bytes: &'a [u8],
        pos: usize,
        big_endian: bool,
    },
}

impl Body<'_> {
    /// Moves to the next element: in ASCII, to the next line (text after
    /// the declared properties is ignored).
    fn start_element(&mut self) {
        if let Body::Ascii { s, first } = self {
            if s.offset() > 0 {
                s.next_line();
            }
            *first = true;
        }
    }

    /// The next ASCII value of the current element.
    fn ascii_token<'s>(s: &mut Scanner<'s>, first: &mut bool) -> Option<&'s [u8]> {
        if std::mem::take(first) {
            s.token()
        } else {
            s.token_in_line()
        }
    }

    fn ascii_number<T: Number>(
        s: &mut Scanner,
        first: &mut bool,
        what: &str,
    ) -> Result<T, InputProblem> {
        match Self::ascii_token(s, first) {
            Some(t) => T::parse(t)
                .ok_or_else(|| s.malformed(&format!("expected {what}, found {:?}", shown(t)))),
            None if s.remaining() == 0 => Err(InputProblem::Truncated(
                "the PLY data ends before its last element".into(),
            )),
            None => Err(s.malformed(&format!("{what} missing"))),
        }
    }

    /// The next `n` bytes of a binary body.
    fn take(bytes: &[u8], pos: &mut usize, n: usize) -> Result<usize, InputProblem> {
        let at = *pos;
        if bytes.len() - at < n {
            return Err(InputProblem::Truncated(format!(
                "the binary PLY data ends after {} bytes, inside an element",
                bytes.len()
            )));
        }
        *pos += n;
        Ok(at)
    }

    fn float(&mut self, ty: Scalar) -> Result<f64, InputProblem> {
        match self {
            Body::Ascii { s, first } => Self::ascii_number(s, first, "a number"),
            Body::Binary {
                bytes,
                pos,
                big_endian,
            } => {
                let at = Self::take(bytes, pos, ty.size())?;
                Ok(decode(&bytes[at..], ty, *big_endian))
            }
        }
    }

    fn integer(&mut self, ty: Scalar) -> Result<i64, InputProblem> {
        match self {
            Body::Ascii { s, first } => Self::ascii_number(s, first, "an integer"),
            Body::Binary {
                bytes,
                pos,
                big_endian,
            } => {
                let at = Self::take(bytes, pos, ty.size())?;
                // Integer types of up to 32 bits are exact in f64.
                Ok(decode(&bytes[at..], ty, *big_endian) as i64)
            }
        }
    }

    fn skip_scalar(&mut self, ty: Scalar) -> Result<(), InputProblem> {
        match self {
            Body::Ascii { s, first } => match Self::ascii_token(s, first) {
                Some(_) => Ok(()),
                None => Err(s.malformed("a value missing")),
            },
            Body::Binary { bytes, pos, .. } => Self::take(bytes, pos, ty.size()).map(|_| ()),
        }
    }

    /// Refuses a list length that cannot fit in the rest of the body.
    fn check_room(&self, n: u64, item: Scalar) -> Result<(), InputProblem> {
        let (available, per_item) = match self {
            Body::Ascii { s, .. } => (s.remaining() as u64, 2),
            Body::Binary { bytes, pos, .. } => ((bytes.len() - pos) as u64, item.size() as u64),
        };
        let needed = n.saturating_mul(per_item);
        // ASCII: the file's last number may lack its separator.
        if needed > available + u64::from(matches!(self, Body::Ascii { .. })) {
            return Err(InputProblem::CountBeyondFile {
                what: "PLY list item",
                count: n,
                needed,
                available,
            });
        }
        Ok(())
    }

    fn skip_list(&mut self, n: u64, item: Scalar) -> Result<(), InputProblem> {
        for _ in 0..n {
            self.skip_scalar(item)?;
        }
        Ok(())
    }

    /// Refuses data after the last element the header declares (in
    /// binary, anything but a trailing line break or blanks).
    fn end(&mut self) -> Result<(), InputProblem> {
        match self {
            Body::Ascii { s, .. } => s.end("the elements"),
            Body::Binary { bytes, pos, .. } => {
                let rest = &bytes[*pos..];
                if rest.iter().all(u8::is_ascii_whitespace) {
                    Ok(())
                } else {
                    Err(InputProblem::TrailingData(format!(
                        "{} bytes after the elements the header declares (its counts are short of the file, or two files run together)",
                        rest.len()
                    )))
                }
            }
        }
    }

    fn malformed(&self, what: &str) -> InputProblem {
        match self {
            Body::Ascii { s, .. } => s.malformed(what),
            Body::Binary { pos, .. } => {
                InputProblem::Malformed(format!("PLY body byte {pos}: {what}"))
            }
        }
    }
}

/// A binary scalar as f64 (exact for every type but `double`, which is itself).
fn decode(b: &[u8], ty: Scalar, big_endian: bool) -> f64 {
    fn arr<const N: usize>(b: &[u8], big_endian: bool) -> [u8; N] {
        let mut a = [0u8; N];
        a.copy_from_slice(&b[..N]);
        if big_endian {
            a.reverse();
        }
        a
    }
    match ty {
        Scalar::I8 => f64::from(b[0] as i8),
        Scalar::U8 => f64::from(b[0]),
        Scalar::I16 => f64::from(i16::from_le_bytes(arr(b, big_endian))),
        Scalar::U16 => f64::from(u16::from_le_bytes(arr(b, big_endian))),
        Scalar::I32 => f64::from(i32::from_le_bytes(arr(b, big_endian))),
        Scalar::U32 => f64::from(u32::from_le_bytes(arr(b, big_endian))),
        Scalar::F32 => f64::from(f32::from_le_bytes(arr(b, big_endian))),
        Scalar::F64 => f64::from_le_bytes(arr(b, big_endian)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 4\n\
property float x\nproperty float y\nproperty double z\nproperty uchar red\nproperty list uchar int extra\n\
element face 1\nproperty uchar flags\nproperty list ushort uint vertex_index\n\
element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n\
0 0 0 255 2 7 7\n1 0 0 255 0\n\n1 1 0 255 1 9\n0 1 0.5 255 0\n0 4 0 1 2 3\n0 1\n";

    #[test]
    fn ascii_with_extra_properties_and_elements() {
        let p = parse(ASCII.as_bytes(), &ReadOptions::default()).unwrap();
        assert_eq!(
            p.positions,
            vec![[0.0; 3], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.5]]
        );
        assert_eq!(p.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn binary_big_endian_with_char_indices() {
        let mut b = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\n\
property double y\nproperty double z\nelement face 1\nproperty list uint8 int8 vertex_indices\nend_header\n"
            .to_vec();
        for v in [0.0f64, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
            b.extend(v.to_be_bytes());
        }
        b.extend([3u8, 0, 1, 2]);
        let p = parse(&b, &ReadOptions::default()).unwrap();
        assert_eq!(p.positions[2], [0.0, 1.0, 0.0]);
        assert_eq!(p.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn a_count_beyond_the_file_is_refused_before_reading() {
        let text = ASCII.replace("element face 1", "element face 1000000000");
        assert!(matches!(
            parse(text.as_bytes(), &ReadOptions::default()),
            Err(InputProblem::CountBeyondFile {
                what: "PLY face",
                count: 1_000_000_000,
                ..
            })
        ));
    }
}
