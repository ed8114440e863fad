//! Which inbox names are inputs, and the safe names used for outputs.
//!
//! Scanner stations, copy tools and editors leave all kinds of files beside
//! the real ones: partial downloads, lock files, macOS resource forks. Only a
//! visible name with an allowed extension and no temporary marker is an
//! input; everything else is left alone.

/// Suffixes of files that are still being written by some tool.
const TEMPORARY_SUFFIXES: [&str; 5] = [".part", ".tmp", "~", ".crdownload", ".partial"];

/// Why an inbox name is not an input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ignored {
    /// Starts with a dot (includes `.~lock.*` and `._*`).
    Hidden,
    /// A temporary or partial file (`.part`, `.tmp`, `~`, ...).
    Temporary,
    /// An extension not in the allow-list (includes `NAME.done` markers).
    Extension,
}

/// Whether `name` is an input under the allow-list `extensions`.
pub fn classify(name: &str, extensions: &[String]) -> Result<(), Ignored> {
    if name.starts_with('.') {
        return Err(Ignored::Hidden);
    }
    let lower = name.to_ascii_lowercase();
    if TEMPORARY_SUFFIXES.iter().any(|s| lower.ends_with(s)) {
        return Err(Ignored::Temporary);
    }
    match lower.rsplit_once('.') {
        Some((stem, ext))
            if !stem.is_empty() && extensions.iter().any(|e| e.eq_ignore_ascii_case(ext)) =>
        {
            Ok(())
        }
        _ => Err(Ignored::Extension),
    }
}

/// A name safe to create in an output folder: ASCII letters, digits, `.`,
/// `-` and `_` kept, anything else (path separators, spaces, control and
/// non-ASCII characters) replaced by `_`; never hidden, never empty, at most
/// 120 bytes.
pub fn sanitize(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .take(120)
        .collect();
    if s.starts_with('.') {
        s.replace_range(..1, "_");
    }
    if s.is_empty() {
        s.push('_');
    }
    s
}

/// The job folder's name for input `name`: its sanitised stem.
pub fn job_folder_name(name: &str) -> String {
    let stem = match name.rfind('.') {
        Some(i) if i > 0 => &name[..i],
        _ => name,
    };
    sanitize(stem)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exts() -> Vec<String> {
        ["stl", "obj", "ply", "off"].map(String::from).to_vec()
    }

    #[test]
    fn inputs_are_visible_names_with_allowed_extensions() {
        for ok in ["head.off", "SCAN.STL", "a.b.ply", "face 01.obj"] {
            assert_eq!(classify(ok, &exts()), Ok(()), "{ok}");
        }
    }

    #[test]
    fn hidden_temporary_and_unknown_names_are_ignored() {
        use Ignored::*;
        for (name, why) in [
            (".hidden.stl", Hidden),
            (".~lock.scan.stl#", Hidden),
            ("._scan.stl", Hidden),
            ("scan.stl.part", Temporary),
            ("scan.stl.tmp", Temporary),
            ("scan.stl~", Temporary),
            ("scan.stl.done", Extension),
            ("notes.txt", Extension),
            ("stl", Extension),
            ("noext", Extension),
        ] {
            assert_eq!(classify(name, &exts()), Err(why), "{name}");
        }
    }

    #[test]
    fn sanitized_names_cannot_escape_or_hide() {
        assert_eq!(sanitize("../../etc/passwd"), "_._.._etc_passwd");
        assert_eq!(sanitize(".."), "_.");
        assert_eq!(sanitize("façade scan"), "fa_ade_scan");
        assert_eq!(sanitize(""), "_");
        assert_eq!(job_folder_name("head.off"), "head");
        assert_eq!(job_folder_name("a b.c.stl"), "a_b.c");
        assert_eq!(sanitize(&"x".repeat(300)).len(), 120);
    }
}
