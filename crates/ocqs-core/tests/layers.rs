//! The layers of ocqs-core (documented in `src/lib.rs`): every module imports only from its own
//! layer or the ones below, and the modules form no cycle.
//!
//! The test reads the sources: from `lib.rs` down every non-test `mod` declaration, it collects
//! the `crate::…` paths (in `use` items and inline) and the `super::` paths that leave a top-level
//! module, with comments, string literals and `#[cfg(test)]` items left out (tests may use any
//! layer). A new top-level module must be given a layer here and in the table of `lib.rs`.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// Layers from the bottom; the façade (`lib.rs`) sits above them all.
const LAYERS: &[&[&str]] = &[
    &["error", "interrupt", "budget", "numeric"],
    &["units"],
    &["profile", "spline", "trajectory"],
    &["options", "report", "task"],
    &["dynamics", "verify", "bounds", "examples"],
    &["lin1983", "ocqs", "strict"],
    &["plan", "retime"],
];

/// The module name of the façade, for the messages.
const FACADE: &str = "lib";

fn layer_of(module: &str) -> Option<usize> {
    if module == FACADE {
        return Some(LAYERS.len());
    }
    LAYERS.iter().position(|l| l.contains(&module))
}

/// The source with comments and the contents of string and char literals removed (their
/// delimiters kept), so that braces and paths in them are not read as code.
fn strip_comments_and_strings(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                let mut depth = 0;
                while i < b.len() {
                    if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
                        depth += 1;
                        i += 2;
                    } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
                        depth -= 1;
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        i += 1;
                    }
                }
            }
            b'r' if matches!(b.get(i + 1), Some(b'"') | Some(b'#')) && !ident_before(b, i) => {
                // raw string r"…" / r#"…"#
                let mut j = i + 1;
                let mut hashes = 0;
                while b.get(j) == Some(&b'#') {
                    hashes += 1;
                    j += 1;
                }
                if b.get(j) != Some(&b'"') {
                    out.push('r');
                    i += 1;
                    continue;
                }
                let close: Vec<u8> = std::iter::once(b'"')
                    .chain(std::iter::repeat_n(b'#', hashes))
                    .collect();
                j += 1;
                while j < b.len() && !b[j..].starts_with(&close) {
                    j += 1;
                }
                out.push_str("\"\"");
                i = j + close.len();
            }
            b'"' => {
                let start = i;
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
                // the file of a `#[path = "…"]` module is kept
                let path_attr = out.trim_end().ends_with("#[path =");
                out.push_str(if path_attr { &src[start..=i] } else { "\"\"" });
                i += 1;
            }
            b'\'' => {
                // a char literal ('x', '\n', '{') or a lifetime ('a)
                let end = if b.get(i + 1) == Some(&b'\\') {
                    b[i + 2..]
                        .iter()
                        .position(|&c| c == b'\'')
                        .map(|p| i + 2 + p)
                } else if b.get(i + 2) == Some(&b'\'') {
                    Some(i + 2)
                } else {
                    // multi-byte char literal
                    let s = &src[i + 1..];
                    let c = s.chars().next().map_or(0, char::len_utf8);
                    (s.as_bytes().get(c) == Some(&b'\'')).then_some(i + 1 + c)
                };
                match end {
                    Some(e) => {
                        out.push_str("' '");
                        i = e + 1;
                    }
                    None => {
                        out.push('\'');
                        i += 1;
                    }
                }
            }
            _ => {
                let c = src[i..].chars().next().unwrap();
                out.push(c);
                i += c.len_utf8();
            }
        }
    }
    out
}

fn ident_before(b: &[u8], i: usize) -> bool {
    i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_')
}

/// `code` without the items marked `#[cfg(test)]` (a `mod x;` line, or an item up to its closing
/// brace).
fn strip_test_items(code: &str) -> String {
    let mut out = String::with_capacity(code.len());
    let mut rest = code;
    while let Some(p) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..p]);
        let item = &rest[p + "#[cfg(test)]".len()..];
        let semi = item.find(';');
        let brace = item.find('{');
        let end = match (semi, brace) {
            (Some(s), Some(b)) if s < b => s + 1,
            (Some(s), None) => s + 1,
            (_, Some(b)) => {
                let mut depth = 0usize;
                let mut e = item.len();
                for (k, c) in item[b..].char_indices() {
                    match c {
                        '{' => depth += 1,
                        '}' => {
                            depth -= 1;
                            if depth == 0 {
                                e = b + k + 1;
                                break;
                            }
                        }
                        _ => {}
                    }
                }
                e
            }
            (None, None) => item.len(),
        };
        rest = &item[end..];
    }
    out.push_str(rest);
    out
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The identifier at the start of `s`.
fn ident(s: &str) -> &str {
    let e = s.find(|c: char| !is_ident(c)).unwrap_or(s.len());
    &s[..e]
}

/// The top-level modules a piece of code names through `crate::`, from module path `here`
/// (`["strict", "torque"]` for `src/strict/torque.rs`), including `crate::{a, b::c}` groups and
/// `super::` chains that climb to the crate root.
fn imports(code: &str, here: &[String]) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let add_group = |s: &str, out: &mut BTreeSet<String>| {
        // s starts right after `{`: the first identifier of each comma-separated entry at depth 0
        let mut depth = 0;
        let mut start = true;
        for (k, c) in s.char_indices() {
            match c {
                '{' => depth += 1,
                '}' if depth == 0 => break,
                '}' => depth -= 1,
                ',' if depth == 0 => start = true,
                c if start && is_ident(c) => {
                    let name = ident(&s[k..]);
                    if name != "self" {
                        out.insert(name.to_string());
                    }
                    start = false;
                }
                _ => {}
            }
        }
    };
    let bytes = code.as_bytes();
    for (p, _) in code.match_indices("crate::") {
        if p > 0 && (is_ident(bytes[p - 1] as char) || bytes[p - 1] == b'$') {
            continue;
        }
        let rest = &code[p + "crate::".len()..];
        if let Some(g) = rest.strip_prefix('{') {
            add_group(g, &mut out);
        } else {
            out.insert(ident(rest).to_string());
        }
    }
    for (p, _) in code.match_indices("super::") {
        let after_path = p >= 2 && bytes[p - 2..p] == *b"::";
        if after_path || (p > 0 && is_ident(bytes[p - 1] as char)) {
            continue;
        }
        let mut rest = &code[p..];
        let mut ups = 0;
        while let Some(r) = rest.strip_prefix("super::") {
            ups += 1;
            rest = r;
        }
        if ups >= here.len() {
            // climbed to the crate root: the next segment is a top-level module
            if let Some(g) = rest.strip_prefix('{') {
                add_group(g, &mut out);
            } else {
                out.insert(ident(rest).to_string());
            }
        }
    }
    out
}

/// The non-test child modules a file declares (`mod x;` / `pub mod x;` / `pub(crate) mod x;`),
/// with the file of a `#[path = "…"]` attribute on the line before.
fn child_mods(code: &str) -> Vec<(String, Option<String>)> {
    let mut out = Vec::new();
    let mut path = None;
    for line in code.lines() {
        let t = line.trim();
        if let Some(p) = t.strip_prefix("#[path = \"") {
            path = p.split('"').next().map(str::to_string);
            continue;
        }
        let t = t
            .strip_prefix("pub(crate) ")
            .or_else(|| t.strip_prefix("pub(super) "))
            .or_else(|| t.strip_prefix("pub "))
            .unwrap_or(t);
        if let Some(r) = t.strip_prefix("mod ") {
            let name = ident(r);
            if r[name.len()..].trim_start().starts_with(';') {
                out.push((name.to_string(), path.take()));
            }
        }
        path = None;
    }
    out
}

struct Source {
    /// Module path, e.g. `["strict", "torque"]`; empty for `lib.rs`.
    path: Vec<String>,
    imports: BTreeSet<String>,
}

fn collect(src_dir: &Path) -> Vec<Source> {
    let mut out = Vec::new();
    // (file, module path, directory of its children)
    let mut todo: Vec<(PathBuf, Vec<String>, PathBuf)> =
        vec![(src_dir.join("lib.rs"), vec![], src_dir.to_path_buf())];
    while let Some((file, path, dir)) = todo.pop() {
        let text = fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let code = strip_test_items(&strip_comments_and_strings(&text));
        for (m, at) in child_mods(&code) {
            let mut child = path.clone();
            child.push(m.clone());
            if let Some(at) = at {
                // relative to the declaring file's directory
                let f = file.parent().unwrap().join(at);
                let d = f.with_extension("");
                todo.push((f, child, d));
                continue;
            }
            let flat = dir.join(format!("{m}.rs"));
            let nested = dir.join(&m).join("mod.rs");
            if flat.exists() {
                todo.push((flat, child, dir.join(&m)));
            } else if nested.exists() {
                todo.push((nested, child, dir.join(&m)));
            } else {
                panic!("{}: module {m} not found", file.display());
            }
        }
        out.push(Source {
            imports: imports(&code, &path),
            path,
        });
    }
    out
}

/// The top-level module graph: module → modules it imports (itself excluded).
fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for s in collect(&src) {
        let from = s
            .path
            .first()
            .cloned()
            .unwrap_or_else(|| FACADE.to_string());
        let deps = g.entry(from.clone()).or_default();
        deps.extend(s.imports.into_iter().filter(|m| *m != from));
    }
    g
}

/// A cycle of the graph, if any (depth-first search).
fn find_cycle(g: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for m in g.get(n).into_iter().flatten() {
            match state.get(m.as_str()).copied().unwrap_or(0) {
                1 => {
                    let i = stack.iter().position(|x| x == m).unwrap();
                    let mut c = stack[i..].to_vec();
                    c.push(m.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(m, g, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in g.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(n, g, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

fn describe(g: &BTreeMap<String, BTreeSet<String>>) -> String {
    g.iter()
        .map(|(k, v)| {
            format!(
                "  {k} -> {}",
                v.iter().cloned().collect::<Vec<_>>().join(", ")
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn every_module_imports_down_only() {
    let g = graph();
    let mut wrong = Vec::new();
    for (from, deps) in &g {
        let Some(lf) = layer_of(from) else {
            wrong.push(format!(
                "module `{from}` has no layer (add it to LAYERS and lib.rs)"
            ));
            continue;
        };
        for to in deps {
            match layer_of(to) {
                None => wrong.push(format!("`{from}` imports `{to}`, which has no layer")),
                Some(lt) if lt > lf => wrong.push(format!(
                    "`{from}` (layer {lf}) imports `{to}` (layer {lt}, above it)"
                )),
                _ => {}
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "{}\nimports:\n{}",
        wrong.join("\n"),
        describe(&g)
    );
}

#[test]
fn the_modules_form_no_cycle() {
    let g = graph();
    if let Some(c) = find_cycle(&g) {
        panic!(
            "import cycle {}\nimports:\n{}",
            c.join(" -> "),
            describe(&g)
        );
    }
}

/// The checker itself finds what it must: an upward import, a grouped import, a climbing
/// `super::`, and it ignores comments, strings and test items.
#[test]
fn the_checker_reads_imports() {
    let code = strip_test_items(&strip_comments_and_strings(
        "use crate::{task::Task, units::{AngleUnit, PathMode}};\n\
         // use crate::plan;\n\
         let s = \"crate::strict\"; let c = '{';\n\
         fn f() { crate::trajectory::poly_eval(); super::super::bounds::x(); super::sibling(); }\n\
         #[cfg(test)]\nmod tests { use crate::plan::plan; }\n\
         #[cfg(test)]\nmod more;\n",
    ));
    let got = imports(&code, &["verify".to_string(), "torque".to_string()]);
    let want: BTreeSet<String> = ["task", "units", "trajectory", "bounds"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(got, want);
    assert!(child_mods(&code).is_empty());
    let mut g = BTreeMap::new();
    g.insert("a".to_string(), BTreeSet::from(["b".to_string()]));
    g.insert("b".to_string(), BTreeSet::from(["a".to_string()]));
    assert!(find_cycle(&g).is_some());
}
