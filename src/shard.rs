//! Sharding a study over machines: `--shard K/N` of `acf sweep` and `acf paper` runs
//! the K-th of N deterministic shares of the work, and `merge` joins the parts. The
//! batch engine (a Slurm array, a Kubernetes Indexed Job) runs the shards; nothing
//! here schedules.
//!
//! K counts from 1 (`1/N` .. `N/N`, as a Slurm array `--array=1-N` numbers its tasks;
//! a Kubernetes Indexed Job's 0-based `JOB_COMPLETION_INDEX` is given as index + 1).
//! Item i of the canonical order (0-based: the sweep's units, the paper's selected
//! cases) belongs to shard `i mod N + 1`, whatever `--workers` is.

use serde_json::Value;
use std::path::{Path, PathBuf};

/// One share of N: index K in 1..=N.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K, 1-based.
    pub index: usize,
    /// N, the number of shards.
    pub count: usize,
}

impl Shard {
    /// Parse `K/N` (K in 1..=N); errors name the flag and the value.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = |why: &str| format!("--shard {text:?}: {why}");
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| bad("give K/N, e.g. 1/4 (K in 1..=N)"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("N is not a whole number"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| bad("K is not a whole number"))?;
        if n == 0 {
            return Err(bad("N must be at least 1"));
        }
        if !(1..=n).contains(&k) {
            return Err(bad(&format!(
                "K must be in 1..={n} (shards count from 1; a 0-based index i is shard i+1)"
            )));
        }
        Ok(Shard { index: k, count: n })
    }

    /// Whether item `i` (0-based, canonical order) belongs to this shard.
    pub fn owns(&self, i: usize) -> bool {
        i % self.count + 1 == self.index
    }

    /// The shard of item `i` among `count` shards.
    pub fn of(i: usize, count: usize) -> usize {
        i % count.max(1) + 1
    }

    /// As written on the command line: "K/N".
    pub fn text(&self) -> String {
        format!("{}/{}", self.index, self.count)
    }
}

/// SHA-256 of `bytes`, lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    openssl::sha::sha256(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// A part file read as JSON, errors naming the file; `format` is the `"format"` the
/// part must have.
pub fn read_part(path: &Path, format: &str) -> Result<Value, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let v: Value = serde_json::from_slice(&bytes)
        .map_err(|e| format!("{}: not a part file (not JSON: {e})", path.display()))?;
    if v["format"] != format {
        return Err(format!(
            "{}: not a part file of this command (format {}, expected {format:?})",
            path.display(),
            v["format"]
        ));
    }
    Ok(v)
}

/// The shard K/N a part says it is, checked; errors name the file.
pub fn part_shard(path: &Path, v: &Value) -> Result<Shard, String> {
    let k = v["shard"]["index"].as_u64();
    let n = v["shard"]["count"].as_u64();
    match (k, n) {
        (Some(k), Some(n)) if n >= 1 && (1..=n).contains(&k) => Ok(Shard {
            index: k as usize,
            count: n as usize,
        }),
        _ => Err(format!(
            "{}: shard {} is not K/N with K in 1..=N",
            path.display(),
            v["shard"]
        )),
    }
}

/// The first key at which two JSON objects differ, with both values, for an error
/// message; None when equal.
pub fn first_difference(a: &Value, b: &Value) -> Option<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| {
                let (u, w) = (&x.get(k), &y.get(k));
                (u != w).then(|| {
                    let show = |v: &Option<&Value>| v.map_or("(none)".into(), |v| v.to_string());
                    let (su, sw) = (show(u), show(w));
                    let cut = |s: String| {
                        if s.chars().count() > 200 {
                            format!("{}...", s.chars().take(200).collect::<String>())
                        } else {
                            s
                        }
                    };
                    format!("{k}: {} vs {}", cut(su), cut(sw))
                })
            })
        }
        _ => (a != b).then(|| format!("{a} vs {b}")),
    }
}

/// Which shards of N are given: the parts by shard index; errors name the files of a
/// shard given twice, a part of another N, and the shards missing.
pub fn check_cover(parts: &[(PathBuf, Shard)]) -> Result<usize, String> {
    let Some((first, s0)) = parts.first() else {
        return Err("no part files given".into());
    };
    let n = s0.count;
    let mut seen: Vec<Option<&Path>> = vec![None; n];
    for (p, s) in parts {
        if s.count != n {
            return Err(format!(
                "{} is shard {} but {} is shard {}: parts of different shardings (wrong N)",
                p.display(),
                s.text(),
                first.display(),
                s0.text()
            ));
        }
        if let Some(other) = seen[s.index - 1] {
            return Err(format!(
                "shard {} given twice: {} and {}",
                s.text(),
                other.display(),
                p.display()
            ));
        }
        seen[s.index - 1] = Some(p);
    }
    let missing: Vec<String> = (1..=n)
        .filter(|k| seen[k - 1].is_none())
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "shard {} missing: give the part of every shard 1/{n} .. {n}/{n}",
            missing.join(", ")
        ));
    }
    Ok(n)
}

/// Copy the directory `src` to `dst` (which must not exist), hard-linking each file
/// when both are on one file system, else copying it.
pub fn copy_dir(src: &Path, dst: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dst).map_err(|e| format!("{}: {e}", dst.display()))?;
    let entries = std::fs::read_dir(src).map_err(|e| format!("{}: {e}", src.display()))?;
    for e in entries {
        let e = e.map_err(|e| format!("{}: {e}", src.display()))?;
        let (from, to) = (e.path(), dst.join(e.file_name()));
        let ty = e
            .file_type()
            .map_err(|e| format!("{}: {e}", from.display()))?;
        if ty.is_dir() {
            copy_dir(&from, &to)?;
        } else if std::fs::hard_link(&from, &to).is_err() {
            std::fs::copy(&from, &to)
                .map_err(|e| format!("cannot copy {} to {}: {e}", from.display(), to.display()))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_values_are_checked_and_name_the_flag() {
        assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
        assert_eq!(Shard::parse("1/1").unwrap().text(), "1/1");
        for (bad, want) in [
            ("0/3", "K must be in 1..=3"),
            ("4/3", "K must be in 1..=3"),
            ("1/0", "N must be at least 1"),
            ("3", "give K/N"),
            ("a/3", "K is not"),
            ("1/x", "N is not"),
            ("-1/3", "K is not"),
        ] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.starts_with(&format!("--shard \"{bad}\"")), "{e}");
            assert!(e.contains(want), "{bad}: {e}");
        }
    }

    #[test]
    fn every_item_has_exactly_one_shard() {
        for n in 1..5 {
            for i in 0..11 {
                let owners: Vec<usize> = (1..=n)
                    .filter(|&k| Shard { index: k, count: n }.owns(i))
                    .collect();
                assert_eq!(owners, vec![Shard::of(i, n)]);
            }
        }
    }

    #[test]
    fn cover_refuses_duplicates_other_n_and_gaps() {
        let s = |k, n| Shard { index: k, count: n };
        let p = |x: &str| PathBuf::from(x);
        assert_eq!(check_cover(&[(p("a"), s(2, 2)), (p("b"), s(1, 2))]), Ok(2));
        let e = check_cover(&[(p("a"), s(1, 2)), (p("b"), s(1, 2))]).unwrap_err();
        assert!(e.contains("1/2 given twice: a and b"), "{e}");
        let e = check_cover(&[(p("a"), s(1, 2)), (p("b"), s(2, 3))]).unwrap_err();
        assert!(e.contains("b is shard 2/3 but a is shard 1/2"), "{e}");
        let e = check_cover(&[(p("a"), s(1, 3)), (p("b"), s(3, 3))]).unwrap_err();
        assert!(e.contains("shard 2/3 missing"), "{e}");
    }
}
