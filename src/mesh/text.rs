//! Scanning of the ASCII formats (OBJ, OFF, ASCII PLY and STL) straight from
//! bytes: whitespace-separated tokens, `#` comments where the format has
//! them, line numbers for error messages. No UTF-8 validation of the whole
//! file and no allocation per token.
use crate::error::InputProblem;

/// A cursor over ASCII mesh text.
pub(crate) struct Scanner<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// 1-based number of the line `pos` is on.
    line: usize,
    /// Byte that starts a comment running to the end of the line.
    comment: Option<u8>,
    /// The byte that ends a line: `\n`, or `\r` in a file with no `\n`
    /// at all (classic Mac OS text, which some exporters still write).
    /// Elsewhere a `\r` is a blank, so CRLF ends a line once and a stray
    /// CR in a comment ends nothing. Read as a blank in a CR-only file, the
    /// whole file was one line: an OBJ kept its first vertex and dropped
    /// the rest as extra components, the other formats were refused.
    eol: u8,
}

#[inline]
fn is_blank(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\x0b' | b'\x0c')
}

impl<'a> Scanner<'a> {
    /// A cursor at the start of `bytes`, past a UTF-8 byte order mark
    /// (some Windows editors and exporters write one; read as a token, it
    /// hid an OBJ's first vertex and shifted every index after it).
    pub(crate) fn new(bytes: &'a [u8], comment: Option<u8>) -> Self {
        Scanner {
            bytes,
            pos: bytes.len() - without_bom(bytes).len(),
            line: 1,
            comment,
            eol: if bytes.contains(&b'\n') { b'\n' } else { b'\r' },
        }
    }

    #[inline]
    fn is_break(&self, b: u8) -> bool {
        b == self.eol
    }

    #[inline]
    fn is_blank(&self, b: u8) -> bool {
        is_blank(b) && !self.is_break(b)
    }

    /// Bytes consumed so far.
    pub(crate) fn offset(&self) -> usize {
        self.pos
    }

    /// Bytes not consumed yet.
    pub(crate) fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    /// Skips blanks and a trailing comment, stopping at the end of the line.
    #[inline]
    fn skip_blanks(&mut self) {
        while let Some(&b) = self.bytes.get(self.pos) {
            if self.is_blank(b) {
                self.pos += 1;
            } else if Some(b) == self.comment {
                while self.bytes.get(self.pos).is_some_and(|&b| !self.is_break(b)) {
                    self.pos += 1;
                }
            } else {
                break;
            }
        }
    }

    /// The next token on the current line, or `None` at its end (the line
    /// break is not consumed).
    #[inline]
    pub(crate) fn token_in_line(&mut self) -> Option<&'a [u8]> {
        self.skip_blanks();
        let start = self.pos;
        while self
            .bytes
            .get(self.pos)
            .is_some_and(|&b| !self.is_break(b) && !is_blank(b) && Some(b) != self.comment)
        {
            self.pos += 1;
        }
        (self.pos > start).then(|| &self.bytes[start..self.pos])
    }

    /// Moves to the start of the next line; `false` at the end of the input.
    #[inline]
    pub(crate) fn next_line(&mut self) -> bool {
        match self.bytes[self.pos..]
            .iter()
            .position(|&b| self.is_break(b))
        {
            Some(i) => {
                self.pos += i + 1;
                self.line += 1;
                true
            }
            None => {
                self.pos = self.bytes.len();
                false
            }
        }
    }

    /// The next token on this or a following line, skipping blank and
    /// comment lines; `None` at the end of the input.
    #[inline]
    pub(crate) fn token(&mut self) -> Option<&'a [u8]> {
        loop {
            if let Some(t) = self.token_in_line() {
                return Some(t);
            }
            if !self.next_line() {
                return None;
            }
        }
    }

    /// The next token parsed as a number, or a problem naming `what` and the line.
    pub(crate) fn number<T: Number>(&mut self, what: &str) -> Result<T, InputProblem> {
        let line = self.line;
        match self.token() {
            Some(t) => T::parse(t).ok_or_else(|| self.bad_token(line, what, t)),
            None => Err(InputProblem::Truncated(format!(
                "the file ends where {what} was expected (line {line})"
            ))),
        }
    }

    /// Like [`Scanner::number`], but the number must be on the current line.
    pub(crate) fn number_in_line<T: Number>(&mut self, what: &str) -> Result<T, InputProblem> {
        let line = self.line;
        match self.token_in_line() {
            Some(t) => T::parse(t).ok_or_else(|| self.bad_token(line, what, t)),
            None => Err(self.malformed(&format!("{what} missing"))),
        }
    }

    fn bad_token(&self, line: usize, what: &str, token: &[u8]) -> InputProblem {
        InputProblem::Malformed(format!(
            "line {line}: expected {what}, found {:?}",
            shown(token)
        ))
    }

    /// A malformed-input problem at the current line.
    pub(crate) fn malformed(&self, what: &str) -> InputProblem {
        InputProblem::Malformed(format!("line {}: {what}", self.line))
    }

    /// Refuses anything but blanks and comments after the data the
    /// header `declared` (e.g. "the 100 faces"): a header whose counts
    /// are short of the data would otherwise drop the rest unseen.
    pub(crate) fn end(&mut self, declared: &str) -> Result<(), InputProblem> {
        match self.token() {
            None => Ok(()),
            Some(t) => Err(InputProblem::TrailingData(format!(
                "line {}: {:?} after {declared} the header declares (its counts are short of the file, or two files run together)",
                self.line,
                shown(t)
            ))),
        }
    }
}

/// `bytes` without a leading UTF-8 byte order mark.
pub(crate) fn without_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes)
}

/// Why `bytes`, given as a text format (`format`: "OBJ", "OFF") and
/// refused, are not text at all: gzip-compressed, UTF-16, or binary (a NUL
/// byte in the first 4 KiB). Parsed as text such files had no statement
/// the format knows and were refused as "the mesh has no triangles".
pub(crate) fn not_text(bytes: &[u8], format: &str) -> Option<InputProblem> {
    let why = if bytes.starts_with(&[0x1f, 0x8b]) {
        "gzip-compressed data: decompress it first".to_owned()
    } else if bytes.starts_with(&[0xff, 0xfe]) || bytes.starts_with(&[0xfe, 0xff]) {
        format!("UTF-16 text: write the {format} file as UTF-8 or ASCII")
    } else if bytes[..bytes.len().min(4096)].contains(&0) {
        format!("binary data (a NUL byte in its first 4 KiB), not {format} text")
    } else {
        return None;
    };
    Some(InputProblem::NotAMesh(why))
}

/// A token for an error message: lossy UTF-8, at most 40 bytes.
pub(crate) fn shown(token: &[u8]) -> String {
    String::from_utf8_lossy(&token[..token.len().min(40)]).into_owned()
}

/// Numbers parsed from one whole token.
pub(crate) trait Number: Sized {
    fn parse(token: &[u8]) -> Option<Self>;
}

impl Number for f64 {
    #[inline]
    fn parse(token: &[u8]) -> Option<f64> {
        fast_float2::parse(token).ok()
    }
}

impl Number for u64 {
    #[inline]
    fn parse(token: &[u8]) -> Option<u64> {
        let digits = token.strip_prefix(b"+").unwrap_or(token);
        if digits.is_empty() {
            return None;
        }
        if digits.len() <= 19 {
            // At most 19 digits: below 10^19 < 2^64, no overflow possible.
            let mut n = 0u64;
            for &b in digits {
                let d = b.wrapping_sub(b'0');
                if d > 9 {
                    return None;
                }
                n = n * 10 + u64::from(d);
            }
            return Some(n);
        }
        digits.iter().try_fold(0u64, |n, &b| {
            let d = b.wrapping_sub(b'0');
            if d > 9 {
                return None;
            }
            n.checked_mul(10)?.checked_add(u64::from(d))
        })
    }
}

impl Number for i64 {
    #[inline]
    fn parse(token: &[u8]) -> Option<i64> {
        match token.strip_prefix(b"-") {
            Some(digits) if !digits.starts_with(b"+") => {
                let n = u64::parse(digits)?;
                0i64.checked_sub_unsigned(n)
            }
            Some(_) => None,
            None => i64::try_from(u64::parse(token)?).ok(),
        }
    }
}

/// True when `bytes`, after leading whitespace, starts with `word`
/// (ASCII case-insensitive).
pub(crate) fn starts_with_word(bytes: &[u8], word: &[u8]) -> bool {
    let start = bytes
        .iter()
        .position(|&b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    bytes[start..]
        .get(..word.len())
        .is_some_and(|w| w.eq_ignore_ascii_case(word))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_lines_and_comments() {
        let mut s = Scanner::new(
            b"OFF # header\n\n  3 1\t0\r\n# only a comment\n1.5 -2",
            Some(b'#'),
        );
        assert_eq!(s.token(), Some(&b"OFF"[..]));
        assert_eq!(s.token_in_line(), None);
        assert_eq!(s.number::<u64>("count").ok(), Some(3));
        assert_eq!(s.line, 3);
        assert_eq!(s.number_in_line::<u64>("count").ok(), Some(1));
        assert_eq!(s.number_in_line::<u64>("count").ok(), Some(0));
        assert!(s.number_in_line::<u64>("count").is_err());
        assert_eq!(s.number::<f64>("x").ok(), Some(1.5));
        assert_eq!(s.line, 5);
        assert_eq!(s.number::<i64>("y").ok(), Some(-2));
        assert!(matches!(
            s.number::<f64>("z"),
            Err(InputProblem::Truncated(_))
        ));
    }

    #[test]
    fn integers_reject_overflow_and_junk() {
        assert_eq!(u64::parse(b"18446744073709551615"), Some(u64::MAX));
        assert_eq!(u64::parse(b"18446744073709551616"), None);
        assert_eq!(u64::parse(b"12a"), None);
        assert_eq!(u64::parse(b""), None);
        assert_eq!(u64::parse(b"+"), None);
        assert_eq!(i64::parse(b"-9223372036854775808"), Some(i64::MIN));
        assert_eq!(i64::parse(b"-9223372036854775809"), None);
        assert_eq!(i64::parse(b"-+1"), None);
        assert_eq!(i64::parse(b"-"), None);
    }

    #[test]
    fn floats_parse_as_the_standard_library_does() {
        let tokens = [
            "1.5",
            "+1.5",
            "-0",
            "-0.0",
            "1e5",
            "1E-5",
            ".5",
            "5.",
            "nan",
            "NaN",
            "inf",
            "-infinity",
            "1e999",
            "4.9e-324",
            "0.1",
            "3.14159265358979323846264338327950288",
            "0x10",
            "1_0",
            "",
            "-",
            "+",
            "e5",
            "1e",
            "1.2.3",
            "--1",
            "1,5",
        ];
        for t in tokens {
            let ours = f64::parse(t.as_bytes());
            let std = t.parse::<f64>().ok();
            assert_eq!(ours.map(f64::to_bits), std.map(f64::to_bits), "{t:?}");
        }
    }

    #[test]
    fn starts_with_word_ignores_case_and_leading_space() {
        assert!(starts_with_word(b"  \nSOLID x", b"solid"));
        assert!(!starts_with_word(b"sol", b"solid"));
    }
}
