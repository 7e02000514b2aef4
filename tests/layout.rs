//! The shape of the code, checked: no import circle between the modules of a crate, no
//! function in the physics and control libraries over 120 lines unless its doc comment
//! says why, and every parameter key of the three nodes written once in their source.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a source file under a crate's src/ (lib.rs and main.rs: "").
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).expect("under src");
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts.join("::")
}

/// Source text without comments and string literals, so that paths in docs or
/// messages are not taken for imports.
fn code_only(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let mut in_str = false;
        let mut prev = ' ';
        let mut kept = String::new();
        let chars: Vec<char> = line.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            if !in_str && c == '/' && chars.get(i + 1) == Some(&'/') {
                break;
            }
            if c == '"' && prev != '\\' {
                in_str = !in_str;
            } else if !in_str {
                kept.push(c);
            }
            prev = c;
            i += 1;
        }
        out.push_str(&kept);
        out.push('\n');
    }
    out
}

/// The crate-internal modules a file refers to: every `crate::a::b::...` path, and the
/// members of `use crate::{...}` groups, resolved to the deepest module that exists.
fn references(code: &str, modules: &BTreeSet<String>) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut add = |path: &str| {
        let segs: Vec<&str> = path.split("::").filter(|s| !s.is_empty()).collect();
        for n in (1..=segs.len()).rev() {
            let m = segs[..n].join("::");
            if modules.contains(&m) {
                out.insert(m);
                return;
            }
        }
    };
    let bytes = code.as_bytes();
    let mut at = 0;
    while let Some(i) = code[at..].find("crate::") {
        let start = at + i + "crate::".len();
        if code[start..].starts_with('{') {
            let end = code[start..]
                .find('}')
                .map(|e| start + e)
                .unwrap_or(code.len());
            for item in code[start + 1..end].split(',') {
                add(item.trim().split(['{', ' ']).next().unwrap_or(""));
            }
            at = end;
            continue;
        }
        let mut end = start;
        while end < bytes.len()
            && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'_' || bytes[end] == b':')
        {
            end += 1;
        }
        add(&code[start..end]);
        at = end.max(start);
    }
    out
}

/// Cycles of a directed graph (one representative path each), by depth-first search.
fn cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    fn visit(
        n: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
        found: &mut Vec<Vec<String>>,
    ) {
        if let Some(pos) = stack.iter().position(|s| s == n) {
            found.push(stack[pos..].to_vec());
            return;
        }
        if done.contains(n) {
            return;
        }
        stack.push(n.to_string());
        for m in graph.get(n).into_iter().flatten() {
            visit(m, graph, stack, done, found);
        }
        stack.pop();
        done.insert(n.to_string());
    }
    let mut found = Vec::new();
    let mut done = BTreeSet::new();
    for n in graph.keys() {
        visit(n, graph, &mut Vec::new(), &mut done, &mut found);
    }
    found
}

const CRATES: [&str; 9] = [
    "src",
    "nodes/rotor_sim/src",
    "nodes/rotor_sim/node/src",
    "nodes/hub_analyzer/src",
    "nodes/acf_controller/src",
    "nodes/common/src",
    "nodes/ros/src",
    "nodes/bag/src",
    "msg/src",
];

#[test]
fn no_import_circles_between_modules() {
    let mut problems = Vec::new();
    for krate in CRATES {
        let src = root().join(krate);
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        let modules: BTreeSet<String> = files.iter().map(|f| module_of(&src, f)).collect();
        let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for f in &files {
            let m = module_of(&src, f);
            let code = code_only(&std::fs::read_to_string(f).unwrap());
            let refs = references(&code, &modules);
            // A module using its own parent or children is one unit, not a circle.
            let refs = refs
                .into_iter()
                .filter(|r| {
                    !r.is_empty()
                        && *r != m
                        && !m.starts_with(&format!("{r}::"))
                        && !r.starts_with(&format!("{m}::"))
                })
                .collect();
            graph.insert(m, refs);
        }
        for c in cycles(&graph) {
            problems.push(format!("{krate}: {}", c.join(" -> ")));
        }
    }
    assert!(
        problems.is_empty(),
        "import circles:\n{}",
        problems.join("\n")
    );
}

/// Functions of the physics and control libraries, their lengths and whether their doc
/// comment gives a reason for the length ("long because" or "one piece because").
fn long_functions(limit: usize) -> Vec<String> {
    let mut out = Vec::new();
    for krate in [
        "nodes/rotor_sim/src",
        "nodes/hub_analyzer/src",
        "nodes/acf_controller/src",
    ] {
        let mut files = Vec::new();
        rust_files(&root().join(krate), &mut files);
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            let lines: Vec<&str> = text.lines().collect();
            for (i, l) in lines.iter().enumerate() {
                let t = l.trim_start();
                let indent = &l[..l.len() - t.len()];
                let is_fn = ["fn ", "pub fn ", "pub(crate) fn ", "pub(super) fn "]
                    .iter()
                    .any(|p| t.starts_with(p));
                if !is_fn {
                    continue;
                }
                let Some(end) = lines[i + 1..]
                    .iter()
                    .position(|x| *x == format!("{indent}}}"))
                else {
                    continue;
                };
                let len = end + 2;
                let doc: String = lines[..i]
                    .iter()
                    .rev()
                    .take_while(|x| {
                        x.trim_start().starts_with("///") || x.trim_start().starts_with("#[")
                    })
                    .copied()
                    .collect();
                let reason = doc.contains("long because") || doc.contains("one piece because");
                if len > limit && !reason {
                    out.push(format!("{}:{} {} lines: {}", f.display(), i + 1, len, t));
                }
            }
        }
    }
    out
}

#[test]
fn no_physics_function_over_120_lines_without_a_reason() {
    let long = long_functions(120);
    assert!(
        long.is_empty(),
        "functions over 120 lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn each_parameter_key_is_written_once() {
    let decls: Vec<(String, Vec<acf_common::ParamDecl>)> = vec![
        (
            "nodes/rotor_sim".into(),
            rotor_sim_node::params::declarations(),
        ),
        (
            "nodes/hub_analyzer".into(),
            hub_analyzer::node_params::declarations(),
        ),
        (
            "nodes/acf_controller".into(),
            acf_controller::node_params::declarations(),
        ),
    ];
    let mut files = Vec::new();
    // The node adapters, where parameters are declared and read. (The physics crate's
    // own validation messages name the key they are about, so that a bad blade
    // table is reported at its key; those are messages, not declarations.)
    for dir in [
        "nodes/rotor_sim/node/src",
        "nodes/hub_analyzer/src",
        "nodes/hub_analyzer/node/src",
        "nodes/acf_controller/src",
        "nodes/acf_controller/node/src",
    ] {
        rust_files(&root().join(dir), &mut files);
    }
    let texts: Vec<String> = files
        .iter()
        .map(|f| std::fs::read_to_string(f).unwrap())
        .collect();
    let mut problems = Vec::new();
    for (node, ds) in &decls {
        for d in ds {
            let quoted = format!("\"{}\"", d.name);
            let n: usize = texts.iter().map(|t| t.matches(&quoted).count()).sum();
            if n != 1 {
                problems.push(format!("{node}: {quoted} appears {n} times"));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// colcon builds only the messages msg/CMakeLists.txt names: every msg/msg/*.msg must
/// be there, or a ROS 2 user cannot decode its topic (RotorState was missing).
#[test]
fn every_message_is_in_the_colcon_build() {
    let cmake = std::fs::read_to_string(root().join("msg/CMakeLists.txt")).unwrap();
    let mut missing = Vec::new();
    for e in std::fs::read_dir(root().join("msg/msg")).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if name.ends_with(".msg") && !cmake.contains(&format!("\"msg/{name}\"")) {
            missing.push(name);
        }
    }
    assert!(missing.is_empty(), "msg/CMakeLists.txt omits {missing:?}");
}
