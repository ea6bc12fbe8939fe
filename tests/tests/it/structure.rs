//! The shape of the source tree: no circle among the files of a crate, and no file too long to
//! read at once. Read from the sources themselves, so the check cannot drift from the code.
//!
//! A file depends on another when it names a path into it: a `use crate::…` or `use super::…`
//! statement (braces expanded), or an inline `crate::a::b` or `super::b` path anywhere outside
//! comments. A path resolves to the file that defines its longest module prefix (`a/b.rs` or
//! `a/b/mod.rs`). Paths into the crate root (`lib.rs`) are left out: the root declares every
//! module, so counting them would make every file that names a re-export part of a circle.
//! `main.rs` is a crate of its own (the binary) and has no edges; its length is checked.
//! Everything from a file's first `#[cfg(test)]` line on is its tests and is not read.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The crates whose sources are checked, relative to the workspace root.
const CRATES: [&str; 3] = ["engine/src", "models/src", "tools/src"];

/// Lines a source file may have before its `#[cfg(test)]` module (the house rule of ARCHITECTURE.md).
const LINES_BEFORE_TESTS_MAX: usize = 600;

/// A module path inside one crate: `["detect", "monitor"]`; the crate root is empty.
type ModPath = Vec<String>;

/// One source file: where it is, its module path, and the text before its tests.
struct Source {
    file: PathBuf,
    module: Option<ModPath>,
    body: Vec<String>,
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The sources of one crate, keyed by their path relative to its `src/`.
fn sources(crate_src: &str) -> BTreeMap<String, Source> {
    let root = workspace().join(crate_src);
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    let mut out = BTreeMap::new();
    for file in files {
        let rel = file.strip_prefix(&root).unwrap().to_string_lossy().replace('\\', "/");
        let mut parts: Vec<String> = rel.trim_end_matches(".rs").split('/').map(str::to_owned).collect();
        let module = match parts.last().map(String::as_str) {
            Some("main") => None,
            Some("mod" | "lib") => {
                parts.pop();
                Some(parts)
            }
            _ => Some(parts),
        };
        let text = std::fs::read_to_string(&file).unwrap();
        let body = text
            .lines()
            .take_while(|l| !l.trim_start().starts_with("#[cfg(test)]"))
            .map(str::to_owned)
            .collect();
        out.insert(rel, Source { file, module, body });
    }
    out
}

/// A line without its `//` comment (doc comments included).
fn code(line: &str) -> &str {
    line.find("//").map_or(line, |i| &line[..i])
}

/// Every path a `use` tree names, braces expanded: `a::{b, c::{d, e}}` gives `a::b`, `a::c::d`,
/// `a::c::e`. The tree has no whitespace.
fn expand(prefix: &str, tree: &str, out: &mut Vec<String>) {
    let Some(open) = tree.find('{') else {
        out.push(format!("{prefix}{tree}"));
        return;
    };
    let head = format!("{prefix}{}", &tree[..open]);
    let inner = &tree[open + 1..tree.rfind('}').unwrap()];
    let mut depth = 0_usize;
    let mut item = String::new();
    for ch in inner.chars() {
        match ch {
            ',' if depth == 0 => {
                if !item.is_empty() {
                    expand(&head, &item, out);
                }
                item.clear();
                continue;
            }
            '{' => depth += 1,
            '}' => depth -= 1,
            _ => {}
        }
        item.push(ch);
    }
    if !item.is_empty() {
        expand(&head, &item, out);
    }
}

/// Is this line the start of a `use` statement (`use`, `pub use`, `pub(crate) use`, …)?
fn use_statement_start(line: &str) -> Option<&str> {
    let mut rest = line.trim_start();
    if let Some(r) = rest.strip_prefix("pub") {
        rest = r.trim_start();
        if rest.starts_with('(') {
            rest = rest[rest.find(')')? + 1..].trim_start();
        }
    }
    rest.strip_prefix("use ")
}

/// A `use` statement's tree without whitespace and without its renames (`a::B as C` is `a::B`).
fn use_tree(statement: &str) -> String {
    let mut tree = String::new();
    let mut words = statement.split_whitespace();
    while let Some(word) = words.next() {
        if word == "as" {
            // The new name goes; the punctuation glued to it (`,`, `}`) stays.
            let renamed = words.next().unwrap_or("");
            tree.push_str(renamed.trim_start_matches(|c: char| c.is_ascii_alphanumeric() || c == '_'));
        } else {
            tree.push_str(word);
        }
    }
    tree
}

/// The `crate::` and `super::` paths a file's code names, as written, each once.
fn named_paths(body: &[String]) -> BTreeSet<String> {
    let mut paths = Vec::new();
    let mut statement: Option<String> = None;
    for line in body {
        let line = code(line);
        if statement.is_none()
            && let Some(rest) = use_statement_start(line)
        {
            statement = Some(String::new());
            statement.as_mut().unwrap().push_str(rest);
        } else if let Some(s) = statement.as_mut() {
            s.push_str(line);
        }
        if let Some(s) = statement.take_if(|s| s.contains(';')) {
            expand("", &use_tree(&s[..s.find(';').unwrap()]), &mut paths);
        }
        paths.extend(inline_paths(line));
    }
    paths.into_iter().collect()
}

/// `crate::a::b` and `super::super::c` paths inside a line of code.
fn inline_paths(line: &str) -> Vec<String> {
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut out = Vec::new();
    for start in ["crate::", "super::"] {
        let mut from = 0;
        while let Some(i) = line[from..].find(start).map(|i| i + from) {
            from = i + start.len();
            if line[..i].chars().next_back().is_some_and(|c| ident(c) || c == ':') {
                continue;
            }
            let tail = &line[i..];
            let mut end = 0;
            let mut rest = tail;
            // Segments joined by `::`, each an identifier.
            loop {
                let len = rest.find(|c: char| !ident(c)).unwrap_or(rest.len());
                if len == 0 {
                    break;
                }
                end += len;
                rest = &rest[len..];
                match rest.strip_prefix("::") {
                    Some(r) if r.starts_with(ident) => {
                        end += 2;
                        rest = r;
                    }
                    _ => break,
                }
            }
            from = i + end;
            if tail[..end].contains("::") {
                out.push(tail[..end].to_owned());
            }
        }
    }
    out
}

/// The module a path names from `here`, cut to the longest prefix that is a file of the crate.
fn resolve(here: &[String], path: &str, modules: &BTreeSet<ModPath>) -> Option<ModPath> {
    let mut segs = path.split("::").filter(|s| !s.is_empty() && *s != "self").peekable();
    let mut target: ModPath = match segs.peek().copied() {
        Some("crate") => {
            segs.next();
            Vec::new()
        }
        Some("super") => {
            let mut base = here.to_vec();
            while segs.next_if_eq(&"super").is_some() {
                base.pop();
            }
            base
        }
        _ => return None,
    };
    target.extend(segs.map(str::to_owned));
    while !modules.contains(&target) {
        target.pop()?;
    }
    Some(target)
}

/// The file-to-file dependencies of one crate, by relative file name.
fn graph(files: &BTreeMap<String, Source>) -> BTreeMap<String, BTreeSet<String>> {
    let by_module: BTreeMap<ModPath, String> =
        files.iter().filter_map(|(rel, s)| Some((s.module.clone()?, rel.clone()))).collect();
    let modules: BTreeSet<ModPath> = by_module.keys().cloned().collect();
    let mut edges = BTreeMap::new();
    for (rel, source) in files {
        let Some(here) = &source.module else { continue };
        let targets: BTreeSet<String> = named_paths(&source.body)
            .iter()
            .filter_map(|p| resolve(here, p, &modules))
            .filter(|t| !t.is_empty() && t != here)
            .map(|t| by_module[&t].clone())
            .collect();
        edges.insert(rel.clone(), targets);
    }
    edges
}

/// Tarjan's strongly connected components with more than one file: each is a circle.
fn circles(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct Tarjan<'a> {
        edges: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on_stack: BTreeSet<&'a str>,
        found: Vec<Vec<String>>,
    }
    impl<'a> Tarjan<'a> {
        fn visit(&mut self, v: &'a str) {
            let n = self.index.len();
            self.index.insert(v, n);
            self.low.insert(v, n);
            self.stack.push(v);
            self.on_stack.insert(v);
            for w in &self.edges[v] {
                if !self.index.contains_key(w.as_str()) {
                    self.visit(w);
                    let low = self.low[v].min(self.low[w.as_str()]);
                    self.low.insert(v, low);
                } else if self.on_stack.contains(w.as_str()) {
                    let low = self.low[v].min(self.index[w.as_str()]);
                    self.low.insert(v, low);
                }
            }
            if self.low[v] == self.index[v] {
                let mut component = Vec::new();
                loop {
                    let w = self.stack.pop().unwrap();
                    self.on_stack.remove(w);
                    component.push(w.to_owned());
                    if w == v {
                        break;
                    }
                }
                if component.len() > 1 {
                    component.sort();
                    self.found.push(component);
                }
            }
        }
    }
    let mut t = Tarjan {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        found: Vec::new(),
    };
    for v in edges.keys() {
        if !t.index.contains_key(v.as_str()) {
            t.visit(v);
        }
    }
    t.found.sort();
    t.found
}

/// A shortest cycle through the first file of a circle, inside it: `a.rs → b.rs → a.rs`.
fn one_cycle(edges: &BTreeMap<String, BTreeSet<String>>, component: &[String]) -> String {
    let start = &component[0];
    let inside: BTreeSet<&String> = component.iter().collect();
    let mut came_from: BTreeMap<&String, &String> = BTreeMap::new();
    let mut frontier = vec![start];
    while !frontier.is_empty() {
        let mut next = Vec::new();
        for v in frontier {
            for w in edges[v].iter().filter(|w| inside.contains(w)) {
                if w == start {
                    let mut path = vec![start.as_str()];
                    let mut at = v;
                    while at != start {
                        path.push(at);
                        at = came_from[at];
                    }
                    path.push(start);
                    let last = path.len() - 1;
                    path[1..last].reverse();
                    return path.join(" → ");
                }
                if !came_from.contains_key(w) {
                    came_from.insert(w, v);
                    next.push(w);
                }
            }
        }
        frontier = next;
    }
    unreachable!("a strongly connected component of more than one file has a cycle through each file")
}

#[test]
fn no_circle_among_the_files_of_a_crate() {
    let mut found = Vec::new();
    for crate_src in CRATES {
        let edges = graph(&sources(crate_src));
        for component in circles(&edges) {
            found.push(format!(
                "circle in {crate_src} ({} files: {}), for example {}",
                component.len(),
                component.join(", "),
                one_cycle(&edges, &component)
            ));
        }
    }
    assert!(found.is_empty(), "dependencies between files must go one way:\n{}", found.join("\n"));
}

#[test]
fn no_source_file_is_longer_than_600_lines_before_its_tests() {
    let mut found = Vec::new();
    for crate_src in CRATES {
        for source in sources(crate_src).values() {
            if source.body.len() > LINES_BEFORE_TESTS_MAX {
                let rel = source.file.strip_prefix(workspace()).unwrap_or(&source.file).display().to_string();
                found.push(format!("{rel}: {} lines before its tests", source.body.len()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "a source file must fit in one read (at most {LINES_BEFORE_TESTS_MAX} lines before `#[cfg(test)]`):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_reader_sees_use_trees_inline_paths_and_super() {
    let body: Vec<String> = [
        "use crate::{event::Ev, detect::{monitor::Alarm, dafd as d}};",
        "use crate::network as net;",
        "pub(crate) use super::super::x::Y; // crate::ignored::in_comment",
        "use crate::ph::{",
        "    path::Path,",
        "};",
        "fn f() { let _ = crate::network::Packet::new(); pub(crate) struct S; }",
    ]
    .map(str::to_owned)
    .to_vec();
    let paths: Vec<String> = named_paths(&body).into_iter().collect();
    assert_eq!(
        paths,
        [
            "crate::detect::dafd",
            "crate::detect::monitor::Alarm",
            "crate::event::Ev",
            "crate::network",
            "crate::network::Packet::new",
            "crate::ph",
            "crate::ph::path::Path",
            "super::super::x::Y",
        ]
    );
    let modules: BTreeSet<ModPath> = [
        vec![],
        vec!["detect".to_owned()],
        vec!["detect".to_owned(), "dafd".to_owned()],
        vec!["x".to_owned()],
    ]
    .into_iter()
    .collect();
    let here = ["detect".to_owned(), "monitor".to_owned()];
    assert_eq!(
        resolve(&here, "crate::detect::dafd::Dafd", &modules),
        Some(vec!["detect".into(), "dafd".into()])
    );
    assert_eq!(resolve(&here, "super::super::x::Y", &modules), Some(vec!["x".into()]));
    assert_eq!(resolve(&here, "super::Alarm", &modules), Some(vec!["detect".into()]));
    assert_eq!(resolve(&here, "std::fmt", &modules), None);
}
