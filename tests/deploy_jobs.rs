//! The batch-engine job files in deploy/ (a study past one machine runs on Slurm or
//! Kubernetes, not on a scheduler of ours): the Slurm scripts pass `bash -n` and,
//! run with an array task's environment and a stand-in acf, call `acf sweep --shard
//! K/N` / `acf paper --shard K/N` and the merges with the arguments the README gives;
//! the Kubernetes jobs parse as YAML, the shards' Job is Indexed with completions =
//! parallelism = the N of its `--shard`, and its script, run for an index, calls
//! `acf sweep --shard K/N` with K = JOB_COMPLETION_INDEX + 1.

use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("acf-deploy-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A stand-in acf that writes its arguments, one a line, to $ARGS_FILE.
fn fake_acf(dir: &Path) -> PathBuf {
    let p = dir.join("acf");
    std::fs::write(&p, "#!/bin/sh\nprintf '%s\\n' \"$@\" > \"$ARGS_FILE\"\n").unwrap();
    let mut perm = std::fs::metadata(&p).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut perm, 0o755);
    std::fs::set_permissions(&p, perm).unwrap();
    p
}

/// Run `script` (a file, or `-c TEXT`) under `shell` with only `env` (and PATH) set;
/// returns (exit code, the stand-in's arguments, stderr).
fn run(
    shell: &str,
    script: &[&str],
    env: &[(&str, String)],
    cwd: &Path,
) -> (i32, Vec<String>, String) {
    let args_file = cwd.join("args.txt");
    let _ = std::fs::remove_file(&args_file);
    let o = Command::new(shell)
        .args(script)
        .env_clear()
        .env("PATH", std::env::var("PATH").unwrap_or_default())
        .env("ARGS_FILE", &args_file)
        .envs(env.iter().map(|(k, v)| (k, v)))
        .current_dir(cwd)
        .output()
        .unwrap();
    let args = std::fs::read_to_string(&args_file)
        .unwrap_or_default()
        .lines()
        .map(String::from)
        .collect();
    (
        o.status.code().unwrap_or(-1),
        args,
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn slurm(name: &str) -> String {
    format!("{ROOT}/deploy/slurm/{name}")
}

#[test]
fn slurm_scripts_are_valid_bash() {
    let dir = Path::new(ROOT).join("deploy/slurm");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "sbatch") {
            let o = Command::new("bash").arg("-n").arg(&p).output().unwrap();
            assert!(
                o.status.success(),
                "bash -n {}: {}",
                p.display(),
                String::from_utf8_lossy(&o.stderr)
            );
            let text = std::fs::read_to_string(&p).unwrap();
            assert!(text.starts_with("#!"), "{}: no #! line", p.display());
            n += 1;
        }
    }
    assert_eq!(n, 4, "sweep and paper: an array and a merge each");
    for f in ["sweep_array.sbatch", "paper_array.sbatch"] {
        let text = std::fs::read_to_string(slurm(f)).unwrap();
        assert!(text.contains("\n#SBATCH --array=1-"), "{f}");
        assert!(text.contains("--dependency=afterok:$jobid"), "{f}");
        assert!(text.contains("SLURM_ARRAY_TASK_ID") && text.contains("SLURM_ARRAY_TASK_COUNT"));
    }
}

/// Array task 3 of 4 flies shard 3/4 into OUT/shard-3; the merge takes every part.
#[test]
fn slurm_sweep_array_task_and_merge() {
    let d = tmp("slurm-sweep");
    let acf = fake_acf(&d).display().to_string();
    let out = d.join("out").display().to_string();
    let task = |id: &str, min: &str, extra: &[(&str, String)]| {
        let mut env = vec![
            ("ACF", acf.clone()),
            ("OUT", out.clone()),
            ("SLURM_ARRAY_TASK_ID", id.to_string()),
            ("SLURM_ARRAY_TASK_COUNT", "4".into()),
            ("SLURM_ARRAY_TASK_MIN", min.to_string()),
            ("SLURM_ARRAY_TASK_MAX", "4".into()),
            ("SLURM_ARRAY_JOB_ID", "77".into()),
        ];
        env.extend(extra.iter().cloned());
        run("bash", &[&slurm("sweep_array.sbatch")], &env, &d)
    };
    let (code, args, err) = task("3", "1", &[]);
    assert_eq!(code, 0, "{err}");
    let want: Vec<String> = [
        "sweep",
        "params/table2_correlation_rotor.yaml",
        "--in-process",
        "--workers",
        "1",
        "--quiet",
        "--shard",
        "3/4",
        "--out",
        &format!("{out}/shard-3"),
    ]
    .map(String::from)
    .to_vec();
    assert_eq!(args, want);
    // An array not numbered 1..N is refused, unless SHARDS says N (a task flown again).
    let (code, _, err) = task("3", "2", &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--array=1-N"), "{err}");
    let (code, args, err) = task("3", "3", &[("SHARDS", "4".into())]);
    assert_eq!(code, 0, "{err}");
    assert!(args.contains(&"3/4".to_string()), "{args:?}");
    let (code, _, err) = run("bash", &[&slurm("sweep_array.sbatch")], &[], &d);
    assert_ne!(code, 0);
    assert!(err.contains("--array=1-N"), "{err}");

    for k in 1..=2 {
        std::fs::create_dir_all(d.join(format!("out/shard-{k}"))).unwrap();
        std::fs::write(d.join(format!("out/shard-{k}/part.json")), "{}").unwrap();
    }
    let env = [("ACF", acf.clone()), ("OUT", out.clone())];
    let (code, args, err) = run("bash", &[&slurm("sweep_merge.sbatch")], &env, &d);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        args,
        [
            "sweep".to_string(),
            "merge".into(),
            format!("{out}/shard-1/part.json"),
            format!("{out}/shard-2/part.json"),
            "--out".into(),
            format!("{out}/merged"),
        ]
    );
    let (code, _, err) = run("bash", &[&slurm("sweep_merge.sbatch")], &env[..1], &d);
    assert_ne!(code, 0);
    assert!(err.contains("OUT"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn slurm_paper_array_task_and_merge() {
    let d = tmp("slurm-paper");
    let acf = fake_acf(&d).display().to_string();
    let out = d.join("out").display().to_string();
    let env = [
        ("ACF", acf.clone()),
        ("OUT", out.clone()),
        (
            "PAPER_ARGS",
            "--only paper_mu015_qs --only paper_mu030_qs".into(),
        ),
        ("SLURM_ARRAY_TASK_ID", "2".into()),
        ("SLURM_ARRAY_TASK_COUNT", "2".into()),
    ];
    let (code, args, err) = run("bash", &[&slurm("paper_array.sbatch")], &env, &d);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        args.join(" "),
        format!("paper --only paper_mu015_qs --only paper_mu030_qs --shard 2/2 --out {out}")
    );
    for k in 1..=2 {
        std::fs::write(d.join(format!("out/part-{k}-of-2.json")), "{}").unwrap();
    }
    let (code, args, err) = run("bash", &[&slurm("paper_merge.sbatch")], &env[..2], &d);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        args.join(" "),
        format!("paper merge {out}/part-1-of-2.json {out}/part-2-of-2.json --out {out}")
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// The YAML documents of `text` as JSON (every scalar a string), or the parser's error.
fn yaml_docs(text: &str) -> Result<Vec<Value>, String> {
    use saphyr_parser::{Event, Parser};
    enum Frame {
        Seq(Vec<Value>),
        Map(serde_json::Map<String, Value>, Option<String>),
    }
    let mut parser = Parser::new_from_str(text);
    let mut stack: Vec<Frame> = Vec::new();
    let mut docs = Vec::new();
    while let Some(item) = parser.next_event() {
        let (event, span) = item.map_err(|e| format!("{e}"))?;
        let done = match event {
            Event::Scalar(t, ..) => Some(Value::String(t.into_owned())),
            Event::SequenceStart(..) => {
                stack.push(Frame::Seq(Vec::new()));
                None
            }
            Event::MappingStart(..) => {
                stack.push(Frame::Map(Default::default(), None));
                None
            }
            Event::SequenceEnd | Event::MappingEnd => match stack.pop() {
                Some(Frame::Seq(v)) => Some(Value::Array(v)),
                Some(Frame::Map(m, None)) => Some(Value::Object(m)),
                _ => return Err(format!("unbalanced at line {}", span.start.line())),
            },
            Event::Alias(_) => return Err("alias".into()),
            _ => None,
        };
        if let Some(v) = done {
            match stack.last_mut() {
                Some(Frame::Seq(items)) => items.push(v),
                Some(Frame::Map(m, key)) => match key.take() {
                    None => *key = Some(v.as_str().ok_or("non-scalar key")?.to_string()),
                    Some(k) => {
                        if m.insert(k.clone(), v).is_some() {
                            return Err(format!("duplicate key {k}"));
                        }
                    }
                },
                None => docs.push(v),
            }
        }
    }
    Ok(docs)
}

fn yaml(name: &str) -> Value {
    let p = format!("{ROOT}/deploy/kubernetes/{name}");
    let text = std::fs::read_to_string(&p).unwrap();
    let docs = yaml_docs(&text).unwrap_or_else(|e| panic!("{p}: {e}"));
    assert_eq!(docs.len(), 1, "{p}: one document");
    docs.into_iter().next().unwrap()
}

/// The container's `sh -c` script, with /results moved under `dir`.
fn script(job: &Value, dir: &Path) -> String {
    let c = &job["spec"]["template"]["spec"]["containers"][0];
    assert_eq!(c["command"][0], "/bin/sh");
    assert_eq!(c["command"][1], "-c");
    c["command"][2]
        .as_str()
        .unwrap()
        .replace("/results", &dir.join("results").display().to_string())
}

#[test]
fn kubernetes_indexed_job_and_its_merge() {
    assert!(
        yaml_docs("a: [1, 2\n").is_err(),
        "the YAML check finds errors"
    );
    assert!(yaml_docs("a: 1\na: 2\n").is_err());
    let job = yaml("sweep_indexed_job.yaml");
    assert_eq!(job["apiVersion"], "batch/v1");
    assert_eq!(job["kind"], "Job");
    let spec = &job["spec"];
    assert_eq!(spec["completionMode"], "Indexed");
    let n = spec["completions"].as_str().unwrap();
    assert_eq!(spec["parallelism"], json!(n), "parallelism = completions");
    let pod = &spec["template"]["spec"];
    assert_eq!(pod["restartPolicy"], "Never");
    let claim = &pod["volumes"][0]["persistentVolumeClaim"]["claimName"];
    assert_eq!(claim, "acf-results");

    let d = tmp("k8s");
    std::fs::create_dir_all(d.join("target/release")).unwrap();
    let fake = fake_acf(&d);
    std::fs::rename(&fake, d.join("target/release/acf")).unwrap();
    let text = script(&job, &d);
    assert!(text.contains(&format!("--shard \"$K/{n}\"")), "{text}");
    let (code, _, err) = run("sh", &["-n", "-c", &text], &[], &d);
    assert_eq!(code, 0, "sh -n: {err}");
    let (code, args, err) = run(
        "sh",
        &["-c", &text],
        &[("JOB_COMPLETION_INDEX", "2".into())],
        &d,
    );
    assert_eq!(code, 0, "{err}");
    let res = d.join("results").display().to_string();
    assert_eq!(
        args.join(" "),
        format!(
            "sweep params/table2_correlation_rotor.yaml --in-process --workers 2 --quiet --shard 3/{n} --out {res}/sweep/shard-3"
        )
    );

    let merge = yaml("sweep_merge_job.yaml");
    assert_eq!(merge["kind"], "Job");
    assert!(merge["spec"].get("completionMode").is_none());
    let text = script(&merge, &d);
    for k in 1..=2 {
        std::fs::create_dir_all(d.join(format!("results/sweep/shard-{k}"))).unwrap();
        std::fs::write(d.join(format!("results/sweep/shard-{k}/part.json")), "{}").unwrap();
    }
    let (code, args, err) = run("sh", &["-c", &text], &[], &d);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        args.join(" "),
        format!(
            "sweep merge {res}/sweep/shard-1/part.json {res}/sweep/shard-2/part.json --out {res}/sweep/merged"
        )
    );
    let note = std::fs::read_to_string(format!("{ROOT}/deploy/kubernetes/sweep_indexed_job.yaml"))
        .unwrap();
    assert!(note.contains("kubectl wait --for=condition=complete job/acf-sweep-shards"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn kubernetes_paper_job_and_its_merge() {
    let job = yaml("paper_indexed_job.yaml");
    assert_eq!(job["kind"], "Job");
    let spec = &job["spec"];
    assert_eq!(spec["completionMode"], "Indexed");
    let n = spec["completions"].as_str().unwrap();
    assert_eq!(spec["parallelism"], json!(n), "parallelism = completions");
    assert_eq!(spec["template"]["spec"]["restartPolicy"], "Never");

    let d = tmp("k8s-paper");
    std::fs::create_dir_all(d.join("target/release")).unwrap();
    let fake = fake_acf(&d);
    std::fs::rename(&fake, d.join("target/release/acf")).unwrap();
    let text = script(&job, &d);
    let (code, _, err) = run("sh", &["-n", "-c", &text], &[], &d);
    assert_eq!(code, 0, "sh -n: {err}");
    let (code, args, err) = run(
        "sh",
        &["-c", &text],
        &[("JOB_COMPLETION_INDEX", "0".into())],
        &d,
    );
    assert_eq!(code, 0, "{err}");
    let res = d.join("results").display().to_string();
    assert_eq!(
        args.join(" "),
        format!("paper --shard 1/{n} --out {res}/paper")
    );

    let merge = yaml("paper_merge_job.yaml");
    assert!(merge["spec"].get("completionMode").is_none());
    let text = script(&merge, &d);
    assert!(text.contains(&format!("part-*-of-{n}.json")), "{text}");
    for k in 1..=2 {
        std::fs::write(d.join(format!("results/paper/part-{k}-of-{n}.json")), "{}").unwrap();
    }
    let (code, args, err) = run("sh", &["-c", &text], &[], &d);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        args.join(" "),
        format!(
            "paper merge {res}/paper/part-1-of-{n}.json {res}/paper/part-2-of-{n}.json --out {res}/paper"
        )
    );
    let note = std::fs::read_to_string(format!("{ROOT}/deploy/kubernetes/paper_indexed_job.yaml"))
        .unwrap();
    assert!(note.contains("kubectl wait --for=condition=complete job/acf-paper-shards"));
    let _ = std::fs::remove_dir_all(&d);
}
