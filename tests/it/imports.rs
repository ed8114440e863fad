//! The crate's modules import one way: the graph of `crate::` paths between
//! the top-level modules of `src/` has no cycle. The test prints the graph
//! as layers (each module above everything it imports) and checks that
//! ARCHITECTURE.md shows the same graph.
//!
//! `cargo test --test it imports -- --nocapture` prints it.
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Graph = BTreeMap<String, BTreeSet<String>>;

/// Replaces comments, string and char literals by spaces (newlines kept), so
/// only code is scanned.
fn strip(src: &str) -> String {
    let c: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let blank = |out: &mut String, ch: char| out.push(if ch == '\n' { '\n' } else { ' ' });
    let mut i = 0;
    while i < c.len() {
        let at = |k: usize| c.get(i + k).copied().unwrap_or('\0');
        if at(0) == '/' && at(1) == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if at(0) == '/' && at(1) == '*' {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    blank(&mut out, c[i]);
                    i += 1;
                }
            }
        } else if at(0) == 'r'
            && (at(1) == '"' || (at(1) == '#' && (at(2) == '"' || at(2) == '#')))
            && !(i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_'))
        {
            // raw string r"..." / r#"..."#
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            j += 1; // the opening quote
            let close: String = std::iter::once('"')
                .chain(std::iter::repeat_n('#', hashes))
                .collect();
            let rest: String = c[j..].iter().collect();
            let len = rest
                .find(&close)
                .map_or(rest.chars().count(), |b| rest[..b].chars().count());
            rest.chars().take(len).for_each(|ch| blank(&mut out, ch));
            i = j + len + 1 + hashes;
        } else if at(0) == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    blank(&mut out, c[i]);
                    i += 1;
                }
                if i < c.len() {
                    blank(&mut out, c[i]);
                    i += 1;
                }
            }
            i += 1;
        } else if at(0) == '\'' && (at(1) == '\\' || at(2) == '\'') {
            // a char literal ('x', '\n', '\u{..}'), not a lifetime
            i += 1;
            while i < c.len() && c[i] != '\'' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
        } else {
            out.push(at(0));
            i += 1;
        }
    }
    out
}

fn tokens(code: &str) -> Vec<String> {
    let mut toks = Vec::new();
    let c: Vec<char> = code.chars().collect();
    let mut i = 0;
    while i < c.len() {
        if c[i].is_alphanumeric() || c[i] == '_' {
            let s = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            toks.push(c[s..i].iter().collect());
        } else if c[i] == ':' && c.get(i + 1) == Some(&':') {
            toks.push("::".into());
            i += 2;
        } else {
            if !c[i].is_whitespace() {
                toks.push(c[i].to_string());
            }
            i += 1;
        }
    }
    toks
}

/// The top-level modules that the code of the module at `module` (its path
/// below the crate root, e.g. `["cut", "trace"]`) names, through
/// `crate::a`, `crate::{a, b}` or `super::…` paths that reach the root.
/// `root` is what names the crate (`crate`, or the library's name in the
/// binary).
fn referenced(src: &str, module: &[String], root: &str) -> BTreeSet<String> {
    let t = tokens(&strip(src));
    let mut found = BTreeSet::new();
    // inline `mod name { … }`: (name, brace depth at its opening)
    let mut inline: Vec<usize> = Vec::new();
    let mut depth = 0usize;
    let mut i = 0;
    let tok = |k: usize| t.get(k).map_or("", String::as_str);
    // the first segment of each element of a group `{ a::x, b, … }` at `k`
    let group = |mut k: usize, found: &mut BTreeSet<String>| {
        let mut d = 0;
        let mut first = true;
        while k < t.len() {
            match tok(k) {
                "{" => d += 1,
                "}" => {
                    d -= 1;
                    if d == 0 {
                        break;
                    }
                }
                "," if d == 1 => first = true,
                s if d == 1 && first => {
                    if s != "self" && s != "*" {
                        found.insert(s.to_string());
                    }
                    first = false;
                }
                _ => {}
            }
            k += 1;
        }
    };
    while i < t.len() {
        match tok(i) {
            "mod" if tok(i + 2) == "{" => {
                inline.push(depth);
                depth += 1;
                i += 3;
                continue;
            }
            "{" => depth += 1,
            "}" => {
                depth = depth.saturating_sub(1);
                if inline.last() == Some(&depth) {
                    inline.pop();
                }
            }
            s if (s == root || s == "super")
                && tok(i + 1) == "::"
                && tok(i.wrapping_sub(1)) != "::" =>
            {
                let mut k = i;
                let mut level = module.len() + inline.len();
                if s == "super" {
                    while tok(k) == "super" && tok(k + 1) == "::" {
                        level = level.saturating_sub(1);
                        k += 2;
                    }
                } else {
                    level = 0;
                    k += 2;
                }
                if level == 0 {
                    if tok(k) == "{" {
                        group(k, &mut found);
                    } else if tok(k) != "*" {
                        found.insert(tok(k).to_string());
                    }
                }
                i = k;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    found
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src/ is readable") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The import graph of `src/`: every top-level module (and `main`, the
/// binary, through `flatcut::` paths) with the modules it imports.
fn graph() -> Graph {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).expect("src/lib.rs");
    let modules: BTreeSet<String> = tokens(&strip(&lib))
        .windows(3)
        .filter(|w| w[0] == "mod" && w[2] == ";")
        .map(|w| w[1].clone())
        .collect();
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut g: Graph = modules
        .iter()
        .map(|m| (m.clone(), BTreeSet::new()))
        .collect();
    for file in files {
        let rel = file.strip_prefix(&src).expect("under src/");
        let mut module: Vec<String> = rel
            .with_extension("")
            .iter()
            .map(|p| p.to_string_lossy().into_owned())
            .collect();
        if module.last().is_some_and(|m| m == "mod") {
            module.pop();
        }
        let (node, root) = match module[0].as_str() {
            "lib" => continue,
            "main" => {
                module.clear();
                ("main (binary)".to_string(), "flatcut")
            }
            m => (m.to_string(), "crate"),
        };
        let text = std::fs::read_to_string(&file).expect("a readable source file");
        let uses = referenced(&text, &module, root);
        for m in &uses {
            assert!(
                modules.contains(m),
                "{}: `{m}` is not a module of src/lib.rs (the scanner misread a path?)",
                file.display()
            );
        }
        g.entry(node.clone())
            .or_default()
            .extend(uses.into_iter().filter(|m| *m != node));
    }
    g
}

/// Layers bottom up, each module in the first layer above all it imports;
/// `Err` names the modules left on a cycle.
fn layers(g: &Graph) -> Result<Vec<Vec<String>>, Vec<String>> {
    let mut level: BTreeMap<&str, usize> = BTreeMap::new();
    while level.len() < g.len() {
        let ready: Vec<(&str, usize)> = g
            .iter()
            .filter(|(m, _)| !level.contains_key(m.as_str()))
            .filter_map(|(m, deps)| {
                deps.iter()
                    .map(|d| level.get(d.as_str()).map(|l| l + 1))
                    .try_fold(0, |a, l| l.map(|l| a.max(l)))
                    .map(|l| (m.as_str(), l))
            })
            .collect();
        if ready.is_empty() {
            return Err(g
                .keys()
                .filter(|m| !level.contains_key(m.as_str()))
                .cloned()
                .collect());
        }
        level.extend(ready);
    }
    let mut out = vec![Vec::new(); level.values().max().map_or(0, |l| l + 1)];
    for (m, l) in level {
        out[l].push(m.to_string());
    }
    Ok(out)
}

/// The graph as ARCHITECTURE.md shows it: top layer first, each module with
/// what it imports.
fn render(g: &Graph, layers: &[Vec<String>]) -> String {
    let mut s = String::new();
    for (l, mods) in layers.iter().enumerate().rev() {
        for m in mods {
            let deps: Vec<&str> = g[m].iter().map(String::as_str).collect();
            let deps = if deps.is_empty() {
                "-".to_string()
            } else {
                deps.join(", ")
            };
            s += &format!("{l:>2}  {m:<14} → {deps}\n");
        }
    }
    s
}

#[test]
fn the_module_imports_have_no_cycle() {
    let g = graph();
    let layers = layers(&g).unwrap_or_else(|left| {
        let mut s = String::new();
        for m in &left {
            let on: Vec<&String> = g[m].iter().filter(|d| left.contains(d)).collect();
            s += &format!("  {m} → {on:?}\n");
        }
        panic!("the imports of src/ have a cycle: these modules are on it or above it (each with what it imports among them):\n{s}")
    });
    let text = render(&g, &layers);
    println!("{text}");
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("ARCHITECTURE.md"))
            .expect("ARCHITECTURE.md");
    let begin = "<!-- import graph: begin -->\n```\n";
    let shown = doc
        .split_once(begin)
        .and_then(|(_, rest)| rest.split_once("```\n<!-- import graph: end -->"))
        .map(|(g, _)| g);
    assert_eq!(
        shown,
        Some(text.as_str()),
        "ARCHITECTURE.md's import graph (between the `import graph` markers) is not the graph of src/; it is:\n{text}"
    );
}

#[test]
fn the_scanner_reads_paths_not_comments() {
    let src = r#"
        //! See [`crate::report`].
        use crate::mesh::Mesh;
        use crate::{cut::Segment, flatten::{self, Pattern}};
        /* crate::daemon */
        const S: &str = "crate::config";
        fn f<'a>(x: &'a str) -> char { let _ = crate::fsutil::sha256_file; 'c' }
        mod tests {
            use super::*;
            use super::super::geometry;
        }
    "#;
    let found = referenced(src, &["export".into(), "svg".into()], "crate");
    let want: BTreeSet<String> = ["cut", "flatten", "fsutil", "mesh"]
        .map(String::from)
        .into();
    assert_eq!(found, want);
    let at_top = referenced(
        "mod tests { use super::*; }\nuse super::x;",
        &["a".into()],
        "crate",
    );
    assert_eq!(at_top, ["x".to_string()].into());
}
