//! `acf paper` in shards: `--shard K/N` flies the selected cases i (in [`CASES`] order,
//! after `--only`) with i mod N = K - 1 and writes `OUT/part-K-of-N.json`; [`merge`]
//! joins the parts of every shard into the paper.json, paper.md and plots one run
//! writes, the run directories gathered under `OUT/runs/`.
//!
//! The part's name carries K and N, so the shards may share one OUT (a shared file
//! system: the runs land in one `runs/`) or each have its own. A part holds the shard,
//! what the report is of (`paper`: the selected cases, the `-p` overrides, a SHA-256 of
//! each selected case's params file, the git commit; `fingerprint`: the SHA-256 of that
//! object), the shard's command line, and each of its cases' outcome: exit code, error,
//! wall time, run directory and its whole summary.json.

use super::{CaseOutcome, CASES};
use crate::shard::{
    check_cover, copy_dir, first_difference, part_shard, read_part, sha256_hex, Shard,
};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// The `format` of a paper part file.
pub const PART_FORMAT: &str = "acf-paper-part/1";

/// A shard's part file name: `part-K-of-N.json`.
pub fn part_name(shard: Shard) -> String {
    format!("part-{}-of-{}.json", shard.index, shard.count)
}

/// The selected cases in [`CASES`] order (`only` empty: all).
pub fn selected(only: &[String]) -> Vec<&'static str> {
    CASES
        .iter()
        .filter(|c| only.is_empty() || only.iter().any(|o| o == c.name))
        .map(|c| c.name)
        .collect()
}

/// The selected cases of one shard.
pub fn share(only: &[String], shard: Shard) -> Vec<String> {
    selected(only)
        .into_iter()
        .enumerate()
        .filter(|(i, _)| shard.owns(*i))
        .map(|(_, n)| n.to_string())
        .collect()
}

/// What a report is of: the selected cases, the overrides, a SHA-256 of each selected
/// case's params file ("missing" when it cannot be read) and the git commit.
pub fn identity(params_dir: &Path, only: &[String], overrides: &[String], git: &str) -> Value {
    let sel = selected(only);
    let hashes: serde_json::Map<String, Value> = sel
        .iter()
        .map(|name| {
            let h = std::fs::read(params_dir.join(format!("{name}.yaml")))
                .map(|b| sha256_hex(&b))
                .unwrap_or_else(|_| "missing".into());
            (name.to_string(), json!(h))
        })
        .collect();
    json!({
        "selected": sel,
        "overrides": overrides,
        "params_sha256": hashes,
        "git_commit": git,
    })
}

/// The fingerprint of an [`identity`].
pub fn fingerprint(identity: &Value) -> String {
    sha256_hex(identity.to_string().as_bytes())
}

/// part-K-of-N.json of a shard whose cases ended in `outcomes` (those of [`CASES`]
/// not in its share are left out).
pub fn part_json(shard: Shard, identity: &Value, command: &str, outcomes: &[CaseOutcome]) -> Value {
    let sel: Vec<&str> = identity["selected"]
        .as_array()
        .map(|a| a.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let cases: Vec<Value> = outcomes
        .iter()
        .filter(|o| o.selected)
        .map(|o| {
            json!({
                "name": o.name,
                "index": sel.iter().position(|n| *n == o.name),
                "exit_code": o.exit_code,
                "run_dir": o.run_dir.as_ref().map(|d| d.display().to_string()),
                "summary": o.summary,
                "error": o.error,
                "wall_s": o.wall_s,
            })
        })
        .collect();
    json!({
        "format": PART_FORMAT,
        "shard": {"index": shard.index, "count": shard.count},
        "fingerprint": fingerprint(identity),
        "paper": identity,
        "command": command,
        "cases": cases,
    })
}

/// Write a shard's part into `out`; returns its path.
pub fn write_part(out: &Path, shard: Shard, part: &Value) -> Result<PathBuf, String> {
    let p = out.join(part_name(shard));
    std::fs::write(&p, serde_json::to_string_pretty(part).unwrap_or_default())
        .map_err(|e| format!("cannot write {}: {e}", p.display()))?;
    Ok(p)
}

/// One part read.
struct Part {
    path: PathBuf,
    shard: Shard,
    v: Value,
}

/// Where a case's run directory is now: under the part's own `runs/` (the shard's OUT,
/// wherever it was copied to), else as recorded.
fn find_run_dir(part: &Path, recorded: &Path) -> Option<PathBuf> {
    let name = recorded.file_name()?;
    let beside = part
        .parent()
        .map(|d| d.join("runs").join(name))
        .filter(|d| d.join("summary.json").is_file());
    beside.or_else(|| {
        recorded
            .join("summary.json")
            .is_file()
            .then(|| recorded.to_path_buf())
    })
}

/// What [`merge`] gathered.
pub struct Merged {
    /// One outcome per case of [`CASES`], as `run_cases` returns them.
    pub outcomes: Vec<CaseOutcome>,
    /// The shards' command lines, by shard.
    pub commands: Vec<String>,
    /// The commit the shards were built from.
    pub git_commit: String,
    /// Run directories not found (the report is written from the parts' summaries;
    /// its links to their plots do not resolve).
    pub missing_runs: Vec<String>,
}

/// Check the parts (one sweep of the same cases, every shard 1..=N once, each holding
/// exactly its share of the cases) and gather their outcomes, each run directory
/// copied (hard-linked where it can) into `out/runs/` unless it is there already.
pub fn merge(paths: &[PathBuf], out: &Path) -> Result<Merged, String> {
    let mut parts = Vec::new();
    for path in paths {
        let v = read_part(path, PART_FORMAT)?;
        let shard = part_shard(path, &v)?;
        if fingerprint(&v["paper"]) != v["fingerprint"].as_str().unwrap_or("") {
            return Err(format!(
                "{}: its fingerprint does not match its cases (the part was edited?)",
                path.display()
            ));
        }
        parts.push(Part {
            path: path.clone(),
            shard,
            v,
        });
    }
    if let Some(first) = parts.first() {
        for p in &parts[1..] {
            if p.v["fingerprint"] != first.v["fingerprint"] {
                let what = first_difference(&first.v["paper"], &p.v["paper"])
                    .unwrap_or_else(|| "fingerprint".into());
                return Err(format!(
                    "{} is from a different `acf paper` than {} (cases/params differ: {what})",
                    p.path.display(),
                    first.path.display()
                ));
            }
        }
    }
    let cover: Vec<(PathBuf, Shard)> = parts.iter().map(|p| (p.path.clone(), p.shard)).collect();
    let n = check_cover(&cover)?;
    parts.sort_by_key(|p| p.shard.index);
    let sel: Vec<String> = parts[0].v["paper"]["selected"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(Value::as_str)
                .map(String::from)
                .collect()
        })
        .unwrap_or_default();
    let mut found: Vec<Option<CaseOutcome>> = vec![None; sel.len()];
    let runs = out.join("runs");
    let mut missing_runs = Vec::new();
    for p in &parts {
        let shown = p.path.display();
        let cases = p.v["cases"]
            .as_array()
            .ok_or_else(|| format!("{shown}: no cases"))?;
        for c in cases {
            let name = c["name"].as_str().unwrap_or("");
            let Some(i) = sel.iter().position(|s| s == name) else {
                return Err(format!("{shown}: case {name:?} is not one of the selected"));
            };
            if Shard::of(i, n) != p.shard.index {
                return Err(format!(
                    "{shown} (shard {}) holds case {name}, which belongs to shard {}/{n}",
                    p.shard.text(),
                    Shard::of(i, n)
                ));
            }
            if found[i].is_some() {
                return Err(format!("{shown}: case {name} given twice"));
            }
            let mut o = CaseOutcome {
                name: name.into(),
                selected: true,
                exit_code: c["exit_code"].as_i64().map(|x| x as i32),
                run_dir: None,
                summary: Some(c["summary"].clone()).filter(|s| !s.is_null()),
                error: c["error"].as_str().map(String::from),
                wall_s: c["wall_s"].as_f64().unwrap_or(0.0),
            };
            if let Some(rec) = c["run_dir"].as_str().map(PathBuf::from) {
                let name = rec.file_name().map(PathBuf::from).unwrap_or_default();
                let dest = runs.join(&name);
                match find_run_dir(&p.path, &rec) {
                    Some(src) => {
                        let same = matches!(
                            (src.canonicalize(), dest.canonicalize()),
                            (Ok(a), Ok(b)) if a == b
                        );
                        if !same && !dest.exists() {
                            copy_dir(&src, &dest)?;
                        }
                    }
                    None if dest.join("summary.json").is_file() => {}
                    None => missing_runs.push(rec.display().to_string()),
                }
                o.run_dir = Some(dest);
            }
            found[i] = Some(o);
        }
        let lacking: Vec<&str> = sel
            .iter()
            .enumerate()
            .filter(|(i, _)| p.shard.owns(*i) && found[*i].is_none())
            .map(|(_, s)| s.as_str())
            .collect();
        if !lacking.is_empty() {
            return Err(format!(
                "{shown} (shard {}) lacks case(s) {}: run that shard again",
                p.shard.text(),
                lacking.join(", ")
            ));
        }
    }
    let mut found: Vec<CaseOutcome> = found.into_iter().flatten().collect();
    let outcomes = CASES
        .iter()
        .map(|c| match found.iter().position(|o| o.name == c.name) {
            Some(i) => found.swap_remove(i),
            None => CaseOutcome::not_selected(c.name),
        })
        .collect();
    Ok(Merged {
        outcomes,
        commands: parts
            .iter()
            .map(|p| p.v["command"].as_str().unwrap_or("").to_string())
            .collect(),
        git_commit: parts[0].v["paper"]["git_commit"]
            .as_str()
            .unwrap_or("unknown")
            .to_string(),
        missing_runs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shares_follow_the_case_order() {
        let s = |k| Shard { index: k, count: 4 };
        assert_eq!(
            share(&[], s(1)),
            ["paper_mu015_qs", "mu030_qs_uniform_elastic"]
        );
        assert_eq!(share(&[], s(4)), ["paper_mu030_rfa"]);
        let only = vec![
            "mu030_rfa_uniform_elastic".to_string(),
            "paper_mu015_qs".to_string(),
        ];
        assert_eq!(share(&only, s(1)), ["paper_mu015_qs"]);
        assert_eq!(share(&only, s(2)), ["mu030_rfa_uniform_elastic"]);
        assert!(share(&only, s(3)).is_empty());
        assert_eq!(part_name(s(2)), "part-2-of-4.json");
    }

    /// The outcomes of two parts come back in CASES order, with the run directories
    /// gathered under the output's runs/; a missing shard and a part of another
    /// selection are refused, naming the file.
    #[test]
    fn parts_merge_into_the_outcomes_of_one_run() {
        let tmp = std::env::temp_dir().join(format!("acf-paper-shard-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&tmp);
        let only: Vec<String> = vec!["paper_mu015_qs".into(), "paper_mu030_qs".into()];
        let id = identity(Path::new("/nonexistent"), &only, &[], "abc");
        let mut paths = Vec::new();
        for (k, name) in [(1, "paper_mu015_qs"), (2, "paper_mu030_qs")] {
            let shard = Shard { index: k, count: 2 };
            assert_eq!(share(&only, shard), [name]);
            let dir = tmp.join(format!("s{k}"));
            let run = dir.join("runs").join(format!("{name}-20260101T000000Z"));
            std::fs::create_dir_all(&run).unwrap();
            std::fs::write(run.join("summary.json"), "{}").unwrap();
            let mut o = CaseOutcome::ran(name, json!({"status": "ok", "revolutions": k}));
            o.run_dir = Some(run);
            let part = part_json(shard, &id, &format!("acf paper --shard {k}/2"), &[o]);
            paths.push(write_part(&dir, shard, &part).unwrap());
        }
        let out = tmp.join("merged");
        let m = merge(&[paths[1].clone(), paths[0].clone()], &out).unwrap();
        assert_eq!(
            m.commands,
            ["acf paper --shard 1/2", "acf paper --shard 2/2"]
        );
        assert_eq!(m.git_commit, "abc");
        assert!(m.missing_runs.is_empty());
        let names: Vec<&str> = m.outcomes.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, CASES.iter().map(|c| c.name).collect::<Vec<_>>());
        let o = &m.outcomes[2];
        assert_eq!(o.summary.as_ref().unwrap()["revolutions"], 2);
        let run = o.run_dir.as_ref().unwrap();
        assert!(run.starts_with(out.join("runs")) && run.join("summary.json").is_file());
        assert!(!m.outcomes[1].selected);
        let e = merge(&paths[..1], &out).err().unwrap();
        assert!(e.contains("shard 2/2 missing"), "{e}");
        let other = identity(Path::new("/nonexistent"), &only[..1], &[], "abc");
        let shard = Shard { index: 2, count: 2 };
        let p = write_part(&tmp, shard, &part_json(shard, &other, "x", &[])).unwrap();
        let e = merge(&[paths[0].clone(), p.clone()], &out).err().unwrap();
        assert!(
            e.contains(&format!("{} is from a different `acf paper`", p.display()))
                && e.contains("cases/params differ: params_sha256"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&tmp);
    }
}
