//! The domain crate's modules form no import cycle: the model (geometry, scene, plan, bounds,
//! judge, execution) sits below the planners, and the registry on top of them.
//!
//! The test reads every source file of `src/`, builds the module graph (one node per file: a
//! file module, or a folder module's `mod.rs`) from the paths in code (`use crate::...`,
//! `crate::x::...`, `super::...`, `self::...`, and a parent's paths into its own child modules),
//! and fails naming a cycle with the file and line of each edge. Comments, strings and test code
//! (items under `#[cfg(test)]`, and files only a `#[cfg(test)] mod x;` declares) do not count:
//! tests may use the judge and the registry from anywhere.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// An edge's witness: the file and line of the path that makes it.
type Witness = (String, usize);

/// The module graph: for each module (`crate::...` path without `crate`, `""` for the root),
/// the modules it uses, each with its first witness.
type Graph = BTreeMap<String, BTreeMap<String, Witness>>;

/// Code with comments and the contents of string and character literals blanked out (same
/// length, newlines kept, so that offsets still give line numbers).
fn code_only(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |ch: char| if ch == '\n' { '\n' } else { ' ' };
    let mut i = 0;
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c[i] == '/' && next == Some('*') {
            let mut depth = 0;
            loop {
                if i >= c.len() {
                    break;
                }
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(c[i]));
                    i += 1;
                }
            }
        } else if c[i] == 'r'
            && (next == Some('"') || next == Some('#'))
            && (i == 0 || !(c[i - 1].is_alphanumeric() || c[i - 1] == '_'))
        {
            // Raw string: r"..." or r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while j < c.len() && c[j] == '#' {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            for _ in i..=j {
                out.push(' ');
            }
            j += 1;
            loop {
                if j >= c.len() {
                    break;
                }
                if c[j] == '"' && (0..hashes).all(|k| c.get(j + 1 + k) == Some(&'#')) {
                    for _ in 0..=hashes {
                        out.push(' ');
                    }
                    j += 1 + hashes;
                    break;
                }
                out.push(blank(c[j]));
                j += 1;
            }
            i = j;
        } else if c[i] == '"' {
            out.push('"');
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' && i + 1 < c.len() {
                    out.push(' ');
                    i += 1;
                }
                out.push(blank(c[i]));
                i += 1;
            }
            out.push('"');
            i += 1;
        } else if c[i] == '\'' && (next == Some('\\') || c.get(i + 2) == Some(&'\'')) {
            // A character literal (a lifetime has no closing quote two characters on).
            out.push('\'');
            i += 1;
            if c[i] == '\\' {
                out.push(' ');
                i += 1;
            }
            while i < c.len() && c[i] != '\'' {
                out.push(' ');
                i += 1;
            }
            out.push('\'');
            i += 1;
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// `code` with every item under `#[cfg(test)]` blanked out, and the names of the modules such
/// items declare without a body (`#[cfg(test)] mod x;`).
fn without_tests(code: &str) -> (String, Vec<String>) {
    let mut c: Vec<char> = code.chars().collect();
    let attr: Vec<char> = "#[cfg(test)]".chars().collect();
    let mut test_mods = Vec::new();
    let mut i = 0;
    while i + attr.len() <= c.len() {
        if c[i..i + attr.len()] != attr[..] {
            i += 1;
            continue;
        }
        // The item runs to its first `;` outside braces, or to the brace closing its body.
        let mut j = i + attr.len();
        let mut depth = 0usize;
        while j < c.len() {
            match c[j] {
                '{' => depth += 1,
                '}' => {
                    depth = depth.saturating_sub(1);
                    if depth == 0 {
                        break;
                    }
                }
                ';' if depth == 0 => break,
                _ => {}
            }
            j += 1;
        }
        let item: String = c[i + attr.len()..j.min(c.len())].iter().collect();
        let words: Vec<&str> = item.split_whitespace().collect();
        if let Some(k) = words.iter().position(|w| *w == "mod")
            && let Some(name) = words.get(k + 1)
            && c.get(j) == Some(&';')
        {
            test_mods.push(name.trim_end_matches(';').to_string());
        }
        let end = (j + 1).min(c.len());
        for ch in &mut c[i..end] {
            if *ch != '\n' {
                *ch = ' ';
            }
        }
        i = j + 1;
    }
    (c.into_iter().collect(), test_mods)
}

/// The paths a use tree starting at `c[i]` (just after `prefix::`) names, as segment lists.
fn use_tree(c: &[char], mut i: usize, prefix: &[String], out: &mut Vec<Vec<String>>) -> usize {
    let skip_ws = |c: &[char], mut i: usize| {
        while i < c.len() && c[i].is_whitespace() {
            i += 1;
        }
        i
    };
    i = skip_ws(c, i);
    if c.get(i) == Some(&'{') {
        i += 1;
        loop {
            i = skip_ws(c, i);
            match c.get(i) {
                Some('}') | None => return i + 1,
                Some(',') => i += 1,
                _ => i = use_tree(c, i, prefix, out),
            }
        }
    }
    let start = i;
    while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
        i += 1;
    }
    let mut path = prefix.to_vec();
    if i > start {
        path.push(c[start..i].iter().collect());
    }
    if c.get(i) == Some(&':') && c.get(i + 1) == Some(&':') {
        return use_tree(c, i + 2, &path, out);
    }
    out.push(path);
    i
}

/// The module graph of a crate's source files (`files`: path under `src/` and text).
fn module_graph(files: &[(String, String)]) -> Graph {
    let module_of = |path: &str| -> String {
        let p = path.trim_end_matches(".rs");
        let p = p.strip_suffix("/mod").unwrap_or(p);
        if p == "lib" || p == "main" {
            String::new()
        } else {
            p.replace('/', "::")
        }
    };
    let mut code: BTreeMap<String, (String, String)> = BTreeMap::new();
    let mut test_only: BTreeSet<String> = BTreeSet::new();
    for (path, text) in files {
        let module = module_of(path);
        let (c, test_mods) = without_tests(&code_only(text));
        for m in test_mods {
            test_only.insert(join(&module, &m));
        }
        code.insert(module, (path.clone(), c));
    }
    // A test-only module's children are test-only too.
    let modules: BTreeSet<String> = code
        .keys()
        .filter(|m| {
            !test_only
                .iter()
                .any(|t| *m == t || m.starts_with(&format!("{t}::")))
        })
        .cloned()
        .collect();
    let node_of = |segments: &[String]| -> Option<String> {
        (0..=segments.len())
            .rev()
            .map(|k| segments[..k].join("::"))
            .find(|m| modules.contains(m))
    };
    let mut graph = Graph::new();
    for module in &modules {
        let (path, c) = &code[module];
        let chars: Vec<char> = c.chars().collect();
        let here: Vec<String> = if module.is_empty() {
            Vec::new()
        } else {
            module.split("::").map(String::from).collect()
        };
        let children: BTreeSet<String> = modules
            .iter()
            .filter_map(|m| {
                let rest = if module.is_empty() {
                    Some(m.as_str())
                } else {
                    m.strip_prefix(&format!("{module}::"))
                };
                rest.filter(|r| !r.is_empty() && !r.contains("::"))
                    .map(String::from)
            })
            .collect();
        let edges = graph.entry(module.clone()).or_default();
        let mut i = 0;
        while i < chars.len() {
            let at_start = i == 0
                || !(chars[i - 1].is_alphanumeric() || chars[i - 1] == '_' || chars[i - 1] == ':');
            if !at_start || !(chars[i].is_alphabetic() || chars[i] == '_') {
                i += 1;
                continue;
            }
            let mut j = i;
            while j < chars.len() && (chars[j].is_alphanumeric() || chars[j] == '_') {
                j += 1;
            }
            let word: String = chars[i..j].iter().collect();
            let followed = chars.get(j) == Some(&':') && chars.get(j + 1) == Some(&':');
            if !followed {
                i = j;
                continue;
            }
            // The module the path starts from.
            let mut base: Vec<String> = match word.as_str() {
                "crate" => Vec::new(),
                "self" => here.clone(),
                "super" => here[..here.len().saturating_sub(1)].to_vec(),
                w if children.contains(w) => {
                    let mut b = here.clone();
                    b.push(w.to_string());
                    b
                }
                _ => {
                    i = j;
                    continue;
                }
            };
            let mut k = j + 2;
            // `super::super::...`
            while chars[k..].starts_with(&['s', 'u', 'p', 'e', 'r', ':', ':']) && word == "super" {
                base.pop();
                k += 7;
            }
            let mut paths = Vec::new();
            let end = use_tree(&chars, k, &base, &mut paths);
            let line = 1 + chars[..i].iter().filter(|&&ch| ch == '\n').count();
            for p in paths {
                if let Some(target) = node_of(&p)
                    && target != *module
                {
                    edges.entry(target).or_insert_with(|| (path.clone(), line));
                }
            }
            i = end.max(j);
        }
    }
    graph
}

fn join(module: &str, child: &str) -> String {
    if module.is_empty() {
        child.to_string()
    } else {
        format!("{module}::{child}")
    }
}

/// A cycle of `graph`, as its modules in order with the first repeated at the end, or `None`.
fn find_cycle(graph: &Graph) -> Option<Vec<String>> {
    // Depth-first search with colours: absent = new, 1 = on the stack, 2 = done.
    let mut colour: BTreeMap<&str, u8> = BTreeMap::new();
    let mut stack: Vec<&str> = Vec::new();
    fn visit<'a>(
        g: &'a Graph,
        v: &'a str,
        colour: &mut BTreeMap<&'a str, u8>,
        stack: &mut Vec<&'a str>,
    ) -> Option<Vec<String>> {
        colour.insert(v, 1);
        stack.push(v);
        for w in g.get(v).into_iter().flat_map(|e| e.keys()) {
            match colour.get(w.as_str()) {
                Some(1) => {
                    let from = stack.iter().position(|&s| s == w).unwrap_or(0);
                    let mut cycle: Vec<String> =
                        stack[from..].iter().map(|s| s.to_string()).collect();
                    cycle.push(w.clone());
                    return Some(cycle);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(g, w, colour, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        colour.insert(v, 2);
        None
    }
    for v in graph.keys() {
        if !colour.contains_key(v.as_str())
            && let Some(c) = visit(graph, v, &mut colour, &mut stack)
        {
            return Some(c);
        }
    }
    None
}

/// The cycle as one line per edge: `a -> b (src/a.rs:12)`.
fn describe(graph: &Graph, cycle: &[String]) -> String {
    let name = |m: &str| {
        if m.is_empty() {
            "crate".to_string()
        } else {
            m.to_string()
        }
    };
    cycle
        .windows(2)
        .map(|e| {
            let (file, line) = &graph[&e[0]][&e[1]];
            format!("{} -> {} (src/{file}:{line})", name(&e[0]), name(&e[1]))
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every `.rs` file under `dir`, as (path under `dir` with `/`, text), sorted.
fn sources(dir: &Path) -> Vec<(String, String)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(String, String)>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .expect("a readable source folder")
            .map(|e| e.expect("a directory entry").path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(root, &p, out);
            } else if p.extension().is_some_and(|e| e == "rs") {
                let rel = p.strip_prefix(root).expect("under the root");
                let rel = rel.to_string_lossy().replace('\\', "/");
                out.push((
                    rel,
                    std::fs::read_to_string(&p).expect("a readable source file"),
                ));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out
}

fn fixture(files: &[(&str, &str)]) -> Graph {
    let files: Vec<(String, String)> = files
        .iter()
        .map(|(p, t)| (p.to_string(), t.to_string()))
        .collect();
    module_graph(&files)
}

#[test]
fn the_domain_crate_has_no_import_cycle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let graph = module_graph(&sources(&src));
    // The graph was read: the judge uses the scene, the registry the planners, and so on.
    for (from, to) in [
        ("validate", "scene"),
        ("validate", "bounds"),
        ("registry", "planners::optimal"),
        ("planners::optimal", "planners::optimal::search"),
        ("planners::optimal::search", "planners::optimal::rules"),
        ("planners::fvs", "bounds"),
        ("generate", "dependency"),
    ] {
        assert!(
            graph[from].contains_key(to),
            "no edge {from} -> {to}: {graph:?}"
        );
    }
    assert!(graph.len() >= 30, "only {} modules read", graph.len());
    if let Some(cycle) = find_cycle(&graph) {
        panic!(
            "import cycle among the domain crate's modules:\n{}",
            describe(&graph, &cycle)
        );
    }
}

#[test]
fn a_cycle_is_found_and_named() {
    let g = fixture(&[
        ("lib.rs", "pub mod a;\npub mod b;\npub mod c;\n"),
        ("a.rs", "use crate::c::X;\n"),
        (
            "b.rs",
            "//! Uses crate::a::Y in a comment only.\nuse crate::{c::Z, c};\n",
        ),
        (
            "c.rs",
            "pub fn g() {\n    let s = \"crate::a\";\n    crate::b::h(s)\n}\n",
        ),
    ]);
    let cycle = find_cycle(&g).expect("the cycle c -> b -> c");
    assert_eq!(cycle.len(), 3, "{cycle:?}");
    let text = describe(&g, &cycle);
    assert!(text.contains("b -> c (src/b.rs:2)"), "{text}");
    assert!(text.contains("c -> b (src/c.rs:3)"), "{text}");
    assert!(!g["c"].contains_key("a"), "a string counted: {g:?}");
    assert!(!g["b"].contains_key("a"), "a comment counted: {g:?}");
}

#[test]
fn folder_modules_super_paths_and_a_parent_naming_its_children_count() {
    // p (p/mod.rs) uses its child q by a relative path; q reaches back with `super::`.
    let g = fixture(&[
        ("lib.rs", "pub mod p;\n"),
        ("p/mod.rs", "mod q;\nmod r;\npub use q::Q;\npub struct P;\n"),
        ("p/q.rs", "pub struct Q(super::P);\n"),
        ("p/r.rs", "use super::super::p::q::Q;\n"),
    ]);
    assert!(g["p"].contains_key("p::q"), "{g:?}");
    assert!(g["p::q"].contains_key("p"), "{g:?}");
    assert!(g["p::r"].contains_key("p::q"), "{g:?}");
    let cycle = find_cycle(&g).expect("p -> p::q -> p");
    assert_eq!(describe(&g, &cycle).lines().count(), 2);
}

#[test]
fn test_code_does_not_count() {
    let g = fixture(&[
        (
            "lib.rs",
            "pub mod a;\npub mod b;\n#[cfg(test)]\nmod scenes;\n",
        ),
        (
            "a.rs",
            "use crate::b::B;\n#[cfg(test)]\nfn only_in_tests() { let c = '}'; }\npub struct A;\n",
        ),
        (
            "b.rs",
            "pub struct B;\n#[cfg(test)]\nmod tests {\n    use crate::a::A;\n    const S: &str = r#\"}\"#;\n}\n",
        ),
        ("scenes.rs", "use crate::a::A;\nuse crate::b::B;\n"),
    ]);
    assert!(g["a"].contains_key("b"));
    assert!(!g["b"].contains_key("a"), "{g:?}");
    assert!(!g.contains_key("scenes"), "{g:?}");
    assert_eq!(find_cycle(&g), None);
}
