//! A sweep in shards: `acf sweep --shard K/N` flies the units i with i mod N = K - 1
//! (the canonical order of [`SweepSpec::units`]) and writes `part.json` beside its
//! bag; [`merge`] joins the parts of every shard into the sweep.json, bag, plots and
//! table one unsharded run writes.
//!
//! part.json holds the shard (K, N), the sweep it belongs to (`sweep`: the spec, the
//! unit list, the `-p` overrides, a SHA-256 of each family's resolved case, the git
//! commit; `fingerprint`: the SHA-256 of that object), the fields of sweep.json that
//! come from the case alone (`head`), and each finished unit's measurements, floats
//! exact (serde_json's `float_roundtrip`; non-finite ones as the strings "NaN", "inf",
//! "-inf").

use super::bag::{unit_topic, SweepBag, UNIT_TOPICS};
use super::json::families_json;
use super::plots::write_sweep_plots;
use super::spec::{Family, SweepSpec, Unit};
use super::table::table;
use super::unit::UnitResult;
use crate::case::Case;
use crate::shard::{check_cover, first_difference, part_shard, read_part, sha256_hex, Shard};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// The `format` of a sweep's part.json.
pub const PART_FORMAT: &str = "acf-sweep-part/1";

/// The part file's name in a shard's run directory.
pub const PART_FILE: &str = "part.json";

/// A float as JSON, exact: a number, or "NaN" / "inf" / "-inf".
fn num(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else if x.is_nan() {
        json!("NaN")
    } else if x > 0.0 {
        json!("inf")
    } else {
        json!("-inf")
    }
}

/// A float of [`num`] back.
fn float(v: &Value, what: &str) -> Result<f64, String> {
    match v {
        Value::Number(n) => n
            .as_f64()
            .ok_or_else(|| format!("{what}: {n} is not a float")),
        Value::String(s) if s == "NaN" => Ok(f64::NAN),
        Value::String(s) if s == "inf" => Ok(f64::INFINITY),
        Value::String(s) if s == "-inf" => Ok(f64::NEG_INFINITY),
        other => Err(format!("{what}: {other} is not a number")),
    }
}

fn uint(v: &Value, what: &str) -> Result<u64, String> {
    v.as_u64()
        .ok_or_else(|| format!("{what}: {v} is not a whole number"))
}

fn array<'a>(v: &'a Value, what: &str) -> Result<&'a Vec<Value>, String> {
    v.as_array()
        .ok_or_else(|| format!("{what}: {v} is not an array"))
}

fn complex(v: &Value, what: &str) -> Result<(f64, f64), String> {
    match v.as_array().map(Vec::as_slice) {
        Some([a, b]) => Ok((float(a, what)?, float(b, what)?)),
        _ => Err(format!("{what}: {v} is not [re, im]")),
    }
}

fn complexes(v: &Value, what: &str) -> Result<Vec<(f64, f64)>, String> {
    array(v, what)?.iter().map(|z| complex(z, what)).collect()
}

fn pair(z: &(f64, f64)) -> Value {
    json!([num(z.0), num(z.1)])
}

/// A finished unit as part.json holds it; `index` is its place in the canonical order.
pub fn unit_json(index: usize, r: &UnitResult) -> Value {
    json!({
        "index": index,
        "name": r.unit.name,
        "family": r.unit.family,
        "harmonic": r.unit.harmonic,
        "trim_deg": r.trim_deg.iter().map(|x| num(*x)).collect::<Vec<_>>(),
        "trim_revolutions": r.trim_revolutions,
        "baseline": r.baseline.iter().map(|(n, zs)| json!({
            "harmonic": n,
            "blades": zs.iter().map(pair).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "points": r.points.iter().map(|p| p.iter().map(pair).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "point_revolutions": r.point_revolutions,
        "moment_scale": num(r.moment_scale),
    })
}

/// A unit of part.json back: its canonical index and measurements.
pub fn unit_from_json(v: &Value) -> Result<(usize, UnitResult), String> {
    let name = v["name"]
        .as_str()
        .ok_or_else(|| format!("unit without a name: {v}"))?
        .to_string();
    let what = |k: &str| format!("unit {name}: {k}");
    let trim: Vec<f64> = array(&v["trim_deg"], &what("trim_deg"))?
        .iter()
        .map(|x| float(x, &what("trim_deg")))
        .collect::<Result<_, _>>()?;
    let trim_deg: [f64; 6] = trim
        .try_into()
        .map_err(|_| format!("{}: not 6 angles", what("trim_deg")))?;
    let baseline = array(&v["baseline"], &what("baseline"))?
        .iter()
        .map(|b| {
            Ok((
                uint(&b["harmonic"], &what("baseline harmonic"))? as u32,
                complexes(&b["blades"], &what("baseline"))?,
            ))
        })
        .collect::<Result<Vec<_>, String>>()?;
    let points = array(&v["points"], &what("points"))?
        .iter()
        .map(|p| complexes(p, &what("points")))
        .collect::<Result<Vec<_>, _>>()?;
    let point_revolutions = array(&v["point_revolutions"], &what("point_revolutions"))?
        .iter()
        .map(|n| uint(n, &what("point_revolutions")))
        .collect::<Result<Vec<_>, _>>()?;
    let r = UnitResult {
        unit: Unit {
            family: uint(&v["family"], &what("family"))? as usize,
            harmonic: uint(&v["harmonic"], &what("harmonic"))? as u32,
            name: name.clone(),
        },
        trim_deg,
        trim_revolutions: uint(&v["trim_revolutions"], &what("trim_revolutions"))?,
        baseline,
        points,
        point_revolutions,
        moment_scale: float(&v["moment_scale"], &what("moment_scale"))?,
    };
    Ok((uint(&v["index"], &what("index"))? as usize, r))
}

/// What a sweep is, for telling the parts of one sweep from another's: the spec, the
/// unit list, the user's `-p` overrides, a SHA-256 of each family's resolved case (so
/// the same parameters read from another checkout's path are the same sweep) and the
/// git commit.
pub fn identity(
    cases: &[Case],
    spec: &SweepSpec,
    user_text: &[(String, String, String)],
    git: &str,
) -> Value {
    let case_hashes: Vec<String> = cases
        .iter()
        .map(|c| {
            sha256_hex(format!("{:?}", (&c.rotor, &c.scaling, &c.run, &c.analyzer)).as_bytes())
        })
        .collect();
    json!({
        "case": cases.first().map(|c| c.name.clone()),
        "harmonics": spec.harmonics,
        "phases_deg": spec.phases_deg.iter().map(|x| num(*x)).collect::<Vec<_>>(),
        "amplitude_rad": num(spec.amplitude),
        "families": spec.families.iter().map(|f| json!({"model": f.model, "cf": num(f.cf)})).collect::<Vec<_>>(),
        "settle_tol": num(spec.settle_tol),
        "max_point_revs": spec.max_point_revs,
        "max_trim_revs": spec.max_trim_revs,
        "overrides": user_text.iter().map(|(n, k, v)| format!("{n}:{k}:={v}")).collect::<Vec<_>>(),
        "family_cases_sha256": case_hashes,
        "units": spec.units().iter().map(|u| u.name.clone()).collect::<Vec<_>>(),
        "git_commit": git,
    })
}

/// The fingerprint of a sweep's [`identity`]: SHA-256 of its JSON text.
pub fn fingerprint(identity: &Value) -> String {
    sha256_hex(identity.to_string().as_bytes())
}

/// The spec a part's identity describes.
fn spec_of(id: &Value) -> Result<SweepSpec, String> {
    let floats = |k: &str| -> Result<Vec<f64>, String> {
        array(&id[k], k)?.iter().map(|x| float(x, k)).collect()
    };
    Ok(SweepSpec {
        harmonics: array(&id["harmonics"], "harmonics")?
            .iter()
            .map(|h| uint(h, "harmonics").map(|h| h as u32))
            .collect::<Result<_, _>>()?,
        phases_deg: floats("phases_deg")?,
        amplitude: float(&id["amplitude_rad"], "amplitude_rad")?,
        families: array(&id["families"], "families")?
            .iter()
            .map(|f| {
                Ok(Family {
                    model: f["model"]
                        .as_str()
                        .ok_or_else(|| format!("families: {f} has no model"))?
                        .to_string(),
                    cf: float(&f["cf"], "families cf")?,
                })
            })
            .collect::<Result<_, String>>()?,
        settle_tol: float(&id["settle_tol"], "settle_tol")?,
        max_point_revs: uint(&id["max_point_revs"], "max_point_revs")? as usize,
        max_trim_revs: uint(&id["max_trim_revs"], "max_trim_revs")? as usize,
    })
}

/// What one shard's run adds to its part.json.
pub struct ShardRun<'a> {
    /// The shard.
    pub shard: Shard,
    /// [`identity`] of the sweep.
    pub identity: Value,
    /// [`super::json::sweep_head`] of the sweep.
    pub head: Value,
    /// The units it finished, each with its canonical index.
    pub results: &'a [(usize, UnitResult)],
    /// The errors of the units that failed, and the bag's.
    pub errors: &'a [String],
    /// Wall time, s.
    pub seconds: f64,
    /// Units at once.
    pub workers: usize,
    /// "in_process" or "dds".
    pub transport: &'a str,
}

/// part.json of one shard.
pub fn part_json(run: &ShardRun) -> Value {
    json!({
        "format": PART_FORMAT,
        "shard": {"index": run.shard.index, "count": run.shard.count},
        "fingerprint": fingerprint(&run.identity),
        "sweep": run.identity,
        "head": run.head,
        "units_of_shard": run.identity["units"].as_array().map(|u| u.iter().enumerate()
            .filter(|(i, _)| run.shard.owns(*i)).map(|(_, n)| n.clone()).collect::<Vec<_>>()),
        "units": run.results.iter().map(|(i, r)| unit_json(*i, r)).collect::<Vec<_>>(),
        "errors": run.errors,
        "wall_time_s": run.seconds,
        "workers": run.workers,
        "transport": run.transport,
    })
}

/// A part given on the command line: a part.json, or a shard's run directory holding one.
pub fn part_path(arg: &Path) -> PathBuf {
    if arg.is_dir() {
        arg.join(PART_FILE)
    } else {
        arg.to_path_buf()
    }
}

/// One part read and checked against the others.
struct Part {
    path: PathBuf,
    shard: Shard,
    v: Value,
}

impl Part {
    /// The shard's run directory: where its bag and logs are.
    fn dir(&self) -> PathBuf {
        self.path
            .parent()
            .map(Path::to_path_buf)
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or_else(|| PathBuf::from("."))
    }
}

/// The parts read, their shards covering 1..=N once each, every part of the same sweep
/// as the first, and each holding exactly its share of the units; the spec and the
/// units' results in canonical order.
fn check_parts(paths: &[PathBuf]) -> Result<(Vec<Part>, SweepSpec, Vec<UnitResult>), String> {
    let mut parts = Vec::new();
    for p in paths {
        let path = part_path(p);
        let v = read_part(&path, PART_FORMAT)?;
        let shard = part_shard(&path, &v)?;
        parts.push(Part { path, shard, v });
    }
    for p in &parts {
        if fingerprint(&p.v["sweep"]) != p.v["fingerprint"].as_str().unwrap_or("") {
            return Err(format!(
                "{}: its fingerprint does not match its sweep (the part was edited?)",
                p.path.display()
            ));
        }
    }
    if let Some(first) = parts.first() {
        for p in &parts[1..] {
            if p.v["fingerprint"] != first.v["fingerprint"] {
                let what = first_difference(&first.v["sweep"], &p.v["sweep"])
                    .unwrap_or_else(|| "fingerprint".into());
                return Err(format!(
                    "{} is from a different sweep than {} (spec/params differ: {what})",
                    p.path.display(),
                    first.path.display()
                ));
            }
        }
    }
    let cover: Vec<(PathBuf, Shard)> = parts.iter().map(|p| (p.path.clone(), p.shard)).collect();
    let n = check_cover(&cover)?;
    parts.sort_by_key(|p| p.shard.index);
    let first = &parts[0];
    let spec = spec_of(&first.v["sweep"]).map_err(|e| format!("{}: {e}", first.path.display()))?;
    let units = spec.units();
    let names: Vec<Value> = units.iter().map(|u| json!(u.name)).collect();
    if first.v["sweep"]["units"].as_array() != Some(&names) {
        return Err(format!(
            "{}: its unit list is not the one its spec makes",
            first.path.display()
        ));
    }
    let mut results: Vec<Option<UnitResult>> = vec![None; units.len()];
    for p in &parts {
        let shown = p.path.display();
        for u in array(&p.v["units"], "units").map_err(|e| format!("{shown}: {e}"))? {
            let (i, r) = unit_from_json(u).map_err(|e| format!("{shown}: {e}"))?;
            let Some(want) = units.get(i) else {
                return Err(format!("{shown}: unit index {i} is not in the sweep"));
            };
            if want.name != r.unit.name
                || want.family != r.unit.family
                || want.harmonic != r.unit.harmonic
            {
                return Err(format!(
                    "{shown}: unit {} at index {i}, where the sweep has {}",
                    r.unit.name, want.name
                ));
            }
            if Shard::of(i, n) != p.shard.index {
                return Err(format!(
                    "{shown} (shard {}) holds unit {}, which belongs to shard {}/{n}",
                    p.shard.text(),
                    r.unit.name,
                    Shard::of(i, n)
                ));
            }
            if results[i].is_some() {
                return Err(format!("{shown}: unit {} given twice", r.unit.name));
            }
            results[i] = Some(r);
        }
        let missing: Vec<&str> = units
            .iter()
            .enumerate()
            .filter(|(i, _)| p.shard.owns(*i) && results[*i].is_none())
            .map(|(_, u)| u.name.as_str())
            .collect();
        if !missing.is_empty() {
            let errors = p.v["errors"]
                .as_array()
                .filter(|e| !e.is_empty())
                .map(|e| {
                    let e: Vec<&str> = e.iter().filter_map(Value::as_str).collect();
                    format!(" (its errors: {})", e.join("; "))
                })
                .unwrap_or_default();
            return Err(format!(
                "{shown} (shard {}) lacks unit(s) {}{errors}: run that shard again",
                p.shard.text(),
                missing.join(", ")
            ));
        }
        if let Some(e) = p.v["errors"].as_array().filter(|e| !e.is_empty()) {
            return Err(format!("{shown}: the shard recorded errors: {e:?}"));
        }
    }
    Ok((parts, spec, results.into_iter().flatten().collect()))
}

/// Copy every part's bag into one, each unit's topics added in canonical order.
fn merge_bags(parts: &[Part], units: &[Unit], bag: &SweepBag) -> Result<u64, String> {
    for u in units {
        bag.add_unit(&u.name);
    }
    let mut n = 0;
    for p in parts {
        let dir = p.dir();
        let own: std::collections::HashSet<String> = units
            .iter()
            .enumerate()
            .filter(|(i, _)| p.shard.owns(*i))
            .flat_map(|(_, u)| UNIT_TOPICS.iter().map(|s| unit_topic(&u.name, s)))
            .collect();
        let msgs = acf_bag::read_messages(&dir).map_err(|e| {
            format!(
                "the bag of {} (shard {}) in {}: {e}",
                p.path.display(),
                p.shard.text(),
                dir.display()
            )
        })?;
        for (topic, t, cdr) in msgs {
            if !own.contains(&topic) {
                return Err(format!(
                    "the bag in {} (shard {}) holds {topic}, not a topic of its units",
                    dir.display(),
                    p.shard.text()
                ));
            }
            bag.put_cdr(&topic, t, &cdr);
            n += 1;
        }
    }
    Ok(n)
}

/// The node logs of each part's units and the first params.yaml (over DDS), copied.
fn copy_logs(parts: &[Part], units: &[Unit], out: &Path) -> Result<(), String> {
    let mut params_done = false;
    for p in parts {
        let dir = p.dir();
        for (_, u) in units.iter().enumerate().filter(|(i, _)| p.shard.owns(*i)) {
            for node in ["rotor_sim", "hub_analyzer"] {
                let name = format!("{}.{node}.log", u.name);
                let from = dir.join(&name);
                if from.is_file() {
                    std::fs::copy(&from, out.join(&name))
                        .map_err(|e| format!("cannot copy {}: {e}", from.display()))?;
                }
            }
        }
        let params = dir.join("params.yaml");
        if !params_done && params.is_file() {
            std::fs::copy(&params, out.join("params.yaml"))
                .map_err(|e| format!("cannot copy {}: {e}", params.display()))?;
            params_done = true;
        }
    }
    Ok(())
}

/// `acf sweep merge PART...`: check the parts, then write into `out` (default
/// `bags/<case>-sweep-<UTC stamp>`) the bag, sweep.json, the plots and the table one
/// unsharded run writes. sweep.json is that run's bit for bit but for the fields
/// about the run itself: `wall_time_s` (the shards' sum), `workers` (the most any shard
/// ran at once), `transport` (the shards', comma-joined when they differ) and `bag`
/// (`out`). Returns (table, sweep.json, files) as [`super::run`] does.
pub fn merge(
    paths: &[PathBuf],
    out: Option<&Path>,
) -> Result<(String, Value, Vec<PathBuf>), String> {
    let (parts, spec, results) = check_parts(paths)?;
    let n = parts.len();
    let head = &parts[0].v["head"];
    if !head.is_object() {
        return Err(format!("{}: no head", parts[0].path.display()));
    }
    let case = head["case"].as_str().unwrap_or("sweep").to_string();
    let dir = out.map(Path::to_path_buf).unwrap_or_else(|| {
        Path::new("bags").join(format!("{case}-sweep-{}", crate::time::utc_stamp()))
    });
    if dir.join("sweep.json").exists() {
        return Err(format!(
            "{} already holds a sweep.json: give another --out",
            dir.display()
        ));
    }
    let bag = SweepBag::create(&dir)?;
    let units = spec.units();
    let copied = merge_bags(&parts, &units, &bag);
    let finished = bag.finish();
    copied?;
    finished?;
    copy_logs(&parts, &units, &dir)?;
    let seconds: f64 = parts
        .iter()
        .map(|p| p.v["wall_time_s"].as_f64().unwrap_or(0.0))
        .sum();
    let workers = parts
        .iter()
        .filter_map(|p| p.v["workers"].as_u64())
        .max()
        .unwrap_or(1);
    let mut transports: Vec<&str> = parts
        .iter()
        .filter_map(|p| p.v["transport"].as_str())
        .collect();
    transports.sort();
    transports.dedup();
    let mut json = head.clone();
    json["wall_time_s"] = json!(seconds);
    json["families"] = families_json(&spec, &results);
    json["transport"] = json!(transports.join(","));
    json["workers"] = json!(workers);
    json["errors"] = json!(Vec::<String>::new());
    json["bag"] = json!(dir.display().to_string());
    let path = dir.join("sweep.json");
    std::fs::write(
        &path,
        serde_json::to_string_pretty(&json).unwrap_or_default(),
    )
    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let (mut files, plot_errors) = write_sweep_plots(&dir, &spec, &results);
    for e in plot_errors {
        eprintln!("acf sweep merge: plot not written: {e}");
    }
    files.insert(0, path);
    let mut t = table(&spec, &results);
    t += &format!(
        "{} units merged from {n} shards ({} s wall in all), {}\nbag: {}\n",
        results.len(),
        seconds.round(),
        json["transport"].as_str().unwrap_or(""),
        dir.display()
    );
    Ok((t, json, files))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_unit_round_trips_exactly() {
        let r = UnitResult {
            unit: Unit {
                family: 1,
                harmonic: 3,
                name: "rfa_cf060_n3".into(),
            },
            trim_deg: [2.0, 8.123456789012345, -0.1, 1e-300, f64::NAN, 0.0],
            trim_revolutions: 17,
            baseline: vec![(3, vec![(0.1 + 0.2, -1.0 / 3.0), (f64::INFINITY, 5e-324)])],
            points: vec![vec![(std::f64::consts::PI, -0.0)], vec![(1.0, 2.0)]],
            point_revolutions: vec![3, 4],
            moment_scale: 3104.123456789,
        };
        let text = serde_json::to_string_pretty(&unit_json(4, &r)).unwrap();
        let back: Value = serde_json::from_str(&text).unwrap();
        let (i, s) = unit_from_json(&back).unwrap();
        assert_eq!(i, 4);
        let bits = |u: &UnitResult| {
            let mut b: Vec<u64> = u.trim_deg.iter().map(|x| x.to_bits()).collect();
            for (_, zs) in &u.baseline {
                b.extend(zs.iter().flat_map(|z| [z.0.to_bits(), z.1.to_bits()]));
            }
            for p in &u.points {
                b.extend(p.iter().flat_map(|z| [z.0.to_bits(), z.1.to_bits()]));
            }
            b.push(u.moment_scale.to_bits());
            b
        };
        assert_eq!(bits(&r), bits(&s));
        assert_eq!(s.unit.name, r.unit.name);
        assert_eq!(s.point_revolutions, r.point_revolutions);
        assert!(unit_from_json(&json!({"name": "x", "trim_deg": [1.0]}))
            .unwrap_err()
            .contains("unit x: trim_deg"));
    }
}
