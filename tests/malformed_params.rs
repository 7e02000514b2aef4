//! Malformed params files are rejected with the file, line and key named.
//!
//! Every `tests/malformed/*.yaml` is a full params file (based on
//! `params/mu030_qs_uniform.yaml`) with one defect. Its first line states what the error
//! must name:
//!
//! ```text
//! # expect: line 6 key rotor.blades "expected an integer"
//! ```
//!
//! `key -` means the error has no parameter key to name (a YAML syntax error, a top-level
//! list); the line and the message fragment are still checked. New files in the directory
//! are picked up without touching this test.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The least number of malformed files the directory must hold.
const MIN_CASES: usize = 12;

/// What a malformed file's first line says its error must contain.
#[derive(Debug)]
struct Expect {
    line: usize,
    /// `None` for `key -`.
    key: Option<String>,
    message: String,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Parses `# expect: line N key KEY "MESSAGE"`.
fn parse_expect(first_line: &str) -> Result<Expect, String> {
    let rest = first_line
        .strip_prefix("# expect:")
        .ok_or_else(|| format!("first line is not '# expect: ...': {first_line:?}"))?;
    let (head, message) = match rest.split_once('"') {
        Some((h, m)) => match m.strip_suffix('"') {
            Some(m) => (h, m.to_string()),
            None => return Err(format!("unterminated message in {first_line:?}")),
        },
        None => return Err(format!("no quoted message in {first_line:?}")),
    };
    let words: Vec<&str> = head.split_whitespace().collect();
    match words.as_slice() {
        ["line", n, "key", k] => {
            let line = n
                .parse::<usize>()
                .map_err(|e| format!("bad line number {n:?} in {first_line:?}: {e}"))?;
            let key = if *k == "-" { None } else { Some(k.to_string()) };
            if message.is_empty() {
                return Err(format!("empty message in {first_line:?}"));
            }
            Ok(Expect { line, key, message })
        }
        _ => Err(format!(
            "expected 'line N key KEY \"MESSAGE\"' in {first_line:?}"
        )),
    }
}

/// The malformed files, sorted.
fn malformed_files() -> Result<Vec<PathBuf>, String> {
    let dir = root().join("tests").join("malformed");
    let rd = std::fs::read_dir(&dir).map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
    let mut files = Vec::new();
    for entry in rd {
        let p = entry
            .map_err(|e| format!("cannot list {}: {e}", dir.display()))?
            .path();
        if p.extension().and_then(|e| e.to_str()) == Some("yaml") {
            files.push(p);
        }
    }
    files.sort();
    Ok(files)
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn read_expect(p: &Path) -> Result<Expect, String> {
    let text = std::fs::read_to_string(p).map_err(|e| format!("cannot read: {e}"))?;
    parse_expect(text.lines().next().unwrap_or(""))
}

/// Checks an error text against the expectation: one error line must name the file with
/// the line (`name.yaml:LINE:`), the key and the message fragment.
fn check_error_text(text: &str, name: &str, ex: &Expect) -> Result<(), String> {
    let at = format!("{name}:{}:", ex.line);
    let line_ok = |l: &str| {
        l.contains(&at)
            && l.contains(&format!(":{}:", ex.line))
            && match ex.key.as_deref() {
                Some(k) => l.contains(k),
                None => true,
            }
            && l.contains(&ex.message)
    };
    if text.lines().any(line_ok) {
        Ok(())
    } else {
        Err(format!(
            "no error line names '{at}', key {:?} and {:?}; got:\n{text}",
            ex.key, ex.message
        ))
    }
}

/// Fails the test with the message of `r`, if any (an assertion, not a panic).
fn ok(r: Result<(), String>) {
    assert!(r.is_ok(), "{}", r.err().unwrap_or_default());
}

fn check_all_malformed() -> Result<(), String> {
    let files = malformed_files()?;
    if files.len() < MIN_CASES {
        return Err(format!(
            "tests/malformed holds {} .yaml files, want at least {MIN_CASES}",
            files.len()
        ));
    }
    let mut failures = Vec::new();
    for path in &files {
        let name = file_name(path);
        let ex = match read_expect(path) {
            Ok(ex) => ex,
            Err(e) => {
                failures.push(format!("{name}: {e}"));
                continue;
            }
        };
        match acf::case::load_case(path, &[]) {
            Ok(_) => failures.push(format!("{name}: accepted, but expected {ex:?}")),
            Err(errs) if errs.is_empty() => failures.push(format!("{name}: Err with no errors")),
            Err(errs) => {
                if let Err(e) = check_error_text(&errs.to_string(), &name, &ex) {
                    failures.push(format!("{name}: {e}"));
                }
            }
        }
    }
    if failures.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} of {} malformed files failed:\n\n{}",
            failures.len(),
            files.len(),
            failures.join("\n\n")
        ))
    }
}

#[test]
fn every_malformed_file_is_rejected_naming_file_line_and_key() {
    ok(check_all_malformed());
    let n = malformed_files().unwrap().len() as u64;
    common::fault_case(
        "rogue inputs",
        "malformed params files (tests/malformed): each refused naming file, line and key",
        &[("rogue_tried", n), ("rogue_refused", n)],
    );
}

#[test]
fn expect_line_parser() {
    let ex = parse_expect(r#"# expect: line 14 key rotor.blades "expected an integer""#);
    assert!(
        matches!(&ex, Ok(Expect { line: 14, key: Some(k), message })
            if k == "rotor.blades" && message == "expected an integer"),
        "{ex:?}"
    );
    let ex = parse_expect(r#"# expect: line 3 key - "invalid YAML""#);
    assert!(
        matches!(
            &ex,
            Ok(Expect {
                line: 3,
                key: None,
                ..
            })
        ),
        "{ex:?}"
    );
    assert!(parse_expect("# a comment").is_err());
    assert!(parse_expect(r#"# expect: line x key a "m""#).is_err());
    assert!(parse_expect(r#"# expect: line 3 key a "m"#).is_err());
}

/// Runs `acf params check FILE` from the package root: exit code, stdout, stderr.
fn params_check(file: &str) -> Result<(Option<i32>, String, String), String> {
    let out = Command::new(env!("CARGO_BIN_EXE_acf"))
        .args(["params", "check", file])
        .current_dir(root())
        .output()
        .map_err(|e| format!("cannot run acf params check {file}: {e}"))?;
    Ok((
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    ))
}

fn check_binary_rejects(name: &str) -> Result<(), String> {
    let rel = format!("tests/malformed/{name}");
    let ex = read_expect(&root().join(&rel)).map_err(|e| format!("{rel}: {e}"))?;
    let (code, _stdout, stderr) = params_check(&rel)?;
    if code != Some(2) {
        return Err(format!(
            "acf params check {rel}: exit code {code:?}, want 2; stderr:\n{stderr}"
        ));
    }
    check_error_text(&stderr, name, &ex).map_err(|e| format!("acf params check {rel}: {e}"))?;
    // The path is printed as given on the command line.
    if !stderr.contains(&rel) {
        return Err(format!("stderr does not name {rel}:\n{stderr}"));
    }
    Ok(())
}

#[test]
fn binary_params_check_rejects_malformed_files_with_exit_2() {
    ok(check_binary_rejects("unknown_parameter.yaml"));
    ok(check_binary_rejects("solidity_inconsistent.yaml"));
}

fn check_binary_accepts(rel: &str) -> Result<(), String> {
    let (code, stdout, stderr) = params_check(rel)?;
    if code != Some(0) {
        return Err(format!(
            "acf params check {rel}: exit code {code:?}, want 0; stderr:\n{stderr}"
        ));
    }
    if !stdout.contains(&format!("{rel}: ok")) {
        return Err(format!("acf params check {rel}: stdout:\n{stdout}"));
    }
    Ok(())
}

/// Every params file shipped in params/ is accepted (the corpus grows with the cases).
#[test]
fn binary_params_check_accepts_shipped_cases() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("params");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .expect("params/ exists")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".yaml"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 4,
        "expected the shipped cases in params/, found {files:?}"
    );
    for f in files {
        ok(check_binary_accepts(&format!("params/{f}")));
    }
}
