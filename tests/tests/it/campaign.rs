//! Campaigns that lose nothing and shards that a cluster can re-run: a campaign or a sweep killed
//! with SIGKILL resumes to the bytes of an uninterrupted one; Slurm's array variables (set on a
//! child process) select the shard, also when one shard is re-run alone; `merge` writes the CSV
//! and names duplicates.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use crate::idcfd;

/// A fresh directory for one test.
fn dir(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("idcfd-campaign-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// scenarios/string9.ron cut to `duration_s`, written into `d`.
fn string9(d: &Path, duration_s: &str) -> String {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/string9.ron")).unwrap();
    assert!(text.contains("duration_s: 300.0"), "string9.ron's duration moved");
    let p = d.join("string9.ron");
    std::fs::write(&p, text.replace("duration_s: 300.0", &format!("duration_s: {duration_s}"))).unwrap();
    p.to_str().unwrap().to_owned()
}

fn path(d: &Path, name: &str) -> String {
    d.join(name).to_str().unwrap().to_owned()
}

/// This test binary, re-run as a child that runs `idcfd ARGS…` in-process (see
/// `child_runs_idcfd`), with the environment variables `vars` set.
fn child(args: &[&str], vars: &[(&str, &str)]) -> Command {
    let mut c = Command::new(std::env::current_exe().unwrap());
    c.args(["--exact", "campaign::child_runs_idcfd", "--nocapture", "--test-threads", "1"])
        .env("IDCFD_CHILD_ARGS", args.join("\n"))
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .env_remove("SLURM_ARRAY_TASK_MIN")
        .env_remove("SLURM_ARRAY_TASK_MAX")
        .envs(vars.iter().copied());
    c
}

/// Run as a child process by the tests below: `idcfd` with the arguments of IDCFD_CHILD_ARGS, its
/// stderr on stderr and its exit code as the process's.
#[test]
fn child_runs_idcfd() {
    if let Ok(args) = std::env::var("IDCFD_CHILD_ARGS") {
        let args: Vec<&str> = args.split('\n').collect();
        let (code, _, err) = idcfd(&args);
        #[allow(clippy::print_stderr)] // the parent test reads it
        {
            eprint!("{err}");
        }
        std::process::exit(code);
    }
}

fn lines(p: &str) -> usize {
    std::fs::read(p).map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count())
}

#[test]
fn a_campaign_killed_with_sigkill_resumes_to_the_bytes_of_an_uninterrupted_run() {
    let d = dir("kill");
    let s = string9(&d, "60.0");
    let (whole, whole_csv) = (path(&d, "whole.json"), path(&d, "whole.csv"));
    let (code, _, err) =
        idcfd(&["campaign", &s, "--seeds", "1..40", "--jobs", "2", "--out", &whole, "--csv", &whole_csv]);
    assert_eq!(code, 0, "{err}");
    assert!(!Path::new(&format!("{whole}.runs.jsonl")).exists(), "a finished campaign leaves its journal");

    let (out, csv) = (path(&d, "killed.json"), path(&d, "killed.csv"));
    let journal = format!("{out}.runs.jsonl");
    let args = ["campaign", &s, "--seeds", "1..40", "--jobs", "1", "--out", &out, "--csv", &csv];
    let mut c = child(&args, &[]).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let clock = tools::clock::Stopwatch::start();
    while lines(&journal) < 3 {
        assert!(c.try_wait().unwrap().is_none(), "the campaign ended before it could be killed");
        assert!(clock.seconds() < 120.0, "no journal lines after 120 s");
        std::thread::sleep(Duration::from_millis(5));
    }
    c.kill().unwrap(); // SIGKILL
    c.wait().unwrap();
    let kept = lines(&journal);
    assert!((3..40).contains(&kept), "killed with {kept} of 40 runs journaled: not part-way");
    assert!(!Path::new(&out).exists(), "a killed campaign wrote its document");

    // Without --resume the journal is not thrown away.
    let (code, _, err) = idcfd(&args);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("runs.jsonl holds the runs of an interrupted campaign: pass --resume"), "{err}");

    // Resumed on two threads: the output depends on neither.
    let mut resume = args.to_vec();
    resume[5] = "2";
    resume.push("--resume");
    let (code, _, err) = idcfd(&resume);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains(&format!("{kept} of them from the journal")), "{err}");
    assert!(err.contains(", wall "), "no wall time on stderr: {err}");
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&whole).unwrap(), "resumed ≠ uninterrupted");
    assert_eq!(std::fs::read(&csv).unwrap(), std::fs::read(&whole_csv).unwrap(), "resumed CSV differs");
    assert!(!Path::new(&journal).exists());
}

#[test]
fn a_journal_of_another_scenario_is_refused_naming_its_line() {
    let d = dir("foreign");
    let s = string9(&d, "10.0");
    let out = path(&d, "a.json");
    assert_eq!(idcfd(&["campaign", &s, "--seeds", "1..2", "--out", &out]).0, 0);
    let line = format!(
        "{{\"scenario\":\"other\",\"scenario_hash\":\"0123\",\"engine_version\":\"{}\",\"seed\":1,\"run\":{{\"seed\":1}}}}\n",
        tools::VERSION
    );
    std::fs::write(format!("{out}.runs.jsonl"), line).unwrap();
    let (code, _, err) = idcfd(&["campaign", &s, "--seeds", "1..2", "--out", &out, "--resume"]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("a.json.runs.jsonl:1: seed 1 was run from scenario other (hash 0123), not string9"),
        "{err}"
    );
}

#[test]
fn a_sweep_killed_with_sigkill_resumes_to_the_bytes_of_an_uninterrupted_run() {
    let d = dir("sweep-kill");
    let s = string9(&d, "40.0");
    let speed = "world.Airships.formations[0].reference.RoundedSquare.speed_mps=0.6,0.8,1.0";
    let sweep = |out: &str, csv: &str, jobs: &'static str| {
        let a = ["sweep", &s, "--vary", speed, "--seeds", "1..6", "--jobs", jobs, "--out", out, "--csv", csv];
        a.map(str::to_owned).to_vec()
    };
    let (whole, whole_csv) = (path(&d, "whole.json"), path(&d, "whole.csv"));
    let (code, _, err) = idcfd(&refs(&sweep(&whole, &whole_csv, "2")));
    assert_eq!(code, 0, "{err}");
    assert!(!Path::new(&format!("{whole}.runs.jsonl")).exists(), "a finished sweep leaves its journal");

    let (out, csv) = (path(&d, "killed.json"), path(&d, "killed.csv"));
    let journal = format!("{out}.runs.jsonl");
    let args = sweep(&out, &csv, "1");
    let mut c = child(&refs(&args), &[]).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let clock = tools::clock::Stopwatch::start();
    // Killed in the second of three cells, so the journal holds whole cells and part of one.
    while lines(&journal) < 8 {
        assert!(c.try_wait().unwrap().is_none(), "the sweep ended before it could be killed");
        assert!(clock.seconds() < 120.0, "no journal lines after 120 s");
        std::thread::sleep(Duration::from_millis(5));
    }
    c.kill().unwrap(); // SIGKILL
    c.wait().unwrap();
    let kept = lines(&journal);
    assert!((8..18).contains(&kept), "killed with {kept} of 18 runs journaled: not part-way");
    assert!(!Path::new(&out).exists(), "a killed sweep wrote its document");
    // A line torn by the kill: dropped, and its run runs again.
    let text = std::fs::read_to_string(&journal).unwrap();
    let first = text.lines().next().unwrap().to_owned();
    std::fs::write(&journal, format!("{text}{}", &first[..first.len() / 2])).unwrap();

    let (code, _, err) = idcfd(&refs(&args));
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("runs.jsonl holds the runs of an interrupted sweep: pass --resume"), "{err}");

    // A journal of another grid is refused, naming its line.
    let foreign = path(&d, "foreign.json");
    let mut line: serde_json::Value = serde_json::from_str(&first).unwrap();
    line["vary"][0]["values"] = serde_json::json!([0.6, 0.9]);
    std::fs::write(format!("{foreign}.runs.jsonl"), format!("{first}\n{line}\n")).unwrap();
    let mut other = sweep(&foreign, &path(&d, "foreign.csv"), "1");
    other.push("--resume".to_owned());
    let (code, _, err) = idcfd(&refs(&other));
    assert_eq!(code, 3, "{err}");
    let want = "foreign.json.runs.jsonl:2: cell 0, seed 1 was run on the grid \
                world.Airships.formations[0].reference.RoundedSquare.speed_mps=0.6,0.9, this sweep's is \
                world.Airships.formations[0].reference.RoundedSquare.speed_mps=0.6,0.8,1.0";
    assert!(err.contains(want), "{err}");
    assert!(!Path::new(&foreign).exists());

    // Resumed on two threads: the output depends on neither.
    let mut resume = sweep(&out, &csv, "2");
    resume.push("--resume".to_owned());
    let (code, _, err) = idcfd(&refs(&resume));
    assert_eq!(code, 0, "{err}");
    assert!(err.contains(&format!("{kept} of 18 runs from the journal, wall ")), "{err}");
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&whole).unwrap(), "resumed ≠ uninterrupted");
    assert_eq!(std::fs::read(&csv).unwrap(), std::fs::read(&whole_csv).unwrap(), "resumed CSV differs");
    assert!(!Path::new(&journal).exists());
}

/// `args` as the `&str`s that `idcfd` and `child` take.
fn refs(args: &[String]) -> Vec<&str> {
    args.iter().map(String::as_str).collect()
}

fn run(c: &mut Command) -> Output {
    c.stdout(Stdio::null()).output().unwrap()
}

#[test]
fn slurm_arrays_select_shards_and_one_shard_re_run_alone_merges_with_the_others() {
    let d = dir("slurm");
    let s = string9(&d, "20.0");
    let whole = path(&d, "whole.json");
    let whole_csv = path(&d, "whole.csv");
    assert_eq!(idcfd(&["campaign", &s, "--seeds", "1..8", "--out", &whole, "--csv", &whole_csv]).0, 0);
    let part = |i: u64| path(&d, &format!("part{i}.json"));
    let task = |id: &'static str, min: &'static str, max: &'static str, count: &'static str| {
        [
            ("SLURM_ARRAY_TASK_ID", id),
            ("SLURM_ARRAY_TASK_MIN", min),
            ("SLURM_ARRAY_TASK_MAX", max),
            ("SLURM_ARRAY_TASK_COUNT", count),
        ]
    };
    let ids = ["0", "1", "2", "3"];
    for (i, id) in ids.into_iter().enumerate() {
        let p = part(i as u64);
        let o = run(&mut child(
            &["campaign", &s, "--seeds", "1..8", "--shard", "auto", "--out", &p],
            &task(id, "0", "3", "4"),
        ));
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    }
    // `sbatch --array=2`: a one-task array; its count is not the campaign's.
    std::fs::remove_file(part(2)).unwrap();
    let alone = task("2", "2", "2", "1");
    let o =
        run(&mut child(&["campaign", &s, "--seeds", "1..8", "--shard", "auto", "--out", &part(2)], &alone));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("the job array is 2-2, not 0-0") && err.contains("pass --shards N"), "{err}");
    let args = ["campaign", &s, "--seeds", "1..8", "--shard", "auto", "--shards", "4", "--out", &part(2)];
    let o = run(&mut child(&args, &alone));
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    // An array numbered 1-4 is refused, with the numbering to use.
    let args =
        ["campaign", &s, "--seeds", "1..8", "--shard", "auto", "--shards", "4", "--out", &path(&d, "x.json")];
    let o = run(&mut child(&args, &task("4", "1", "4", "4")));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains("SLURM_ARRAY_TASK_ID = 4 is not below --shards 4: number the array's tasks from 0"),
        "{err}"
    );

    let (merged, merged_csv) = (path(&d, "merged.json"), path(&d, "merged.csv"));
    let parts: Vec<String> = (0..4).map(part).collect();
    let mut args: Vec<&str> = vec!["merge"];
    args.extend(parts.iter().map(String::as_str));
    args.extend(["--out", &merged, "--csv", &merged_csv]);
    let (code, _, err) = idcfd(&args);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read(&merged).unwrap(), std::fs::read(&whole).unwrap(), "merged ≠ unsharded");
    assert_eq!(
        std::fs::read(&merged_csv).unwrap(),
        std::fs::read(&whole_csv).unwrap(),
        "merged CSV ≠ unsharded"
    );

    // Shard 0 copied over part 2: the copy is named as a duplicate, and the shard it hides as missing.
    std::fs::copy(part(0), part(2)).unwrap();
    let (code, _, err) = idcfd(&args);
    assert_eq!(code, 3, "{err}");
    let want =
        format!("shard 0 given twice: {} is a duplicate of {}; missing shard(s) 2 of 4", part(2), part(0));
    assert!(err.contains(&want), "{err}");
}

#[test]
fn the_job_script_finds_the_binary_from_the_submit_dir_or_its_own_checkout_not_the_working_dir() {
    let d = dir("sbatch");
    // The script copied to d/tools/slurm/, so that "its own checkout" is d.
    std::fs::create_dir_all(d.join("tools/slurm")).unwrap();
    let script = d.join("tools/slurm/campaign.sbatch");
    std::fs::copy(concat!(env!("CARGO_MANIFEST_DIR"), "/../tools/slurm/campaign.sbatch"), &script).unwrap();
    let stub = |root: &Path| {
        std::fs::create_dir_all(root.join("target/release")).unwrap();
        let p = root.join("target/release/idcfd");
        std::fs::write(&p, format!("#!/bin/sh\necho \"{}\" \"$@\"\n", root.display())).unwrap();
        Command::new("chmod").arg("+x").arg(&p).status().unwrap();
    };
    let (submit, elsewhere) = (d.join("submit"), d.join("elsewhere"));
    std::fs::create_dir_all(&elsewhere).unwrap();
    stub(&elsewhere); // a binary in the working directory must not be the one used
    let job = |submit_dir: Option<&Path>| {
        let mut c = Command::new("bash");
        c.arg(&script).args(["s.ron", "1", "8", "out/p", "4"]).current_dir(&elsewhere);
        c.env_remove("IDCFD")
            .env_remove("SLURM_SUBMIT_DIR")
            .env("SLURM_ARRAY_TASK_ID", "3")
            .env("SLURM_CPUS_PER_TASK", "2");
        if let Some(s) = submit_dir {
            c.env("SLURM_SUBMIT_DIR", s);
        }
        c.output().unwrap()
    };
    let o = job(Some(&submit));
    assert_eq!(o.status.code(), Some(1), "no binary anywhere but the working directory must fail");
    assert!(String::from_utf8_lossy(&o.stderr).contains("no idcfd binary"), "{o:?}");
    stub(&d);
    let o = job(None);
    assert_eq!(String::from_utf8_lossy(&o.stdout).split(' ').next(), Some(d.to_str().unwrap()), "{o:?}");
    stub(&submit);
    let o = job(Some(&submit));
    let args = "campaign s.ron --seeds 1..8 --jobs 2 --shard auto --shards 4 --resume --out out/p.part3.json --csv out/p.part3.csv";
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), format!("{} {args}", submit.display()), "{o:?}");
}
