//! `idcfd sweep`: the grid and its cell order, outputs that do not depend on `--jobs` or on
//! sharding, bad `--vary` arguments refused with exit 3 naming the path, and the round trip of
//! every shipped scenario through the JSON form the sweep edits; every benchmark family
//! (scenarios/bench/) passes `idcfd check` and every value of its documented grid builds.

use std::path::PathBuf;

use models::Scenario;
use models::scenario::ScenarioFile;
use serde_json::{Value, json};
use tools::sweep::grid::{self, Vary};

use crate::idcfd;

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("idcfd-it-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn short() -> String {
    let p = temp("short.ron");
    std::fs::write(&p, crate::SHORT_STRING).unwrap();
    p.to_str().unwrap().to_owned()
}

fn values(v: &Vary) -> Vec<Value> {
    v.values.clone()
}

#[test]
fn ranges_include_an_end_on_the_grid_and_round_to_the_decimals_written() {
    let v = |s: &str| values(&grid::parse_vary(&format!("p={s}")).unwrap());
    assert_eq!(v("1.0..3.5:0.5"), [json!(1.0), json!(1.5), json!(2.0), json!(2.5), json!(3.0), json!(3.5)]);
    assert_eq!(v("1.0..3.4:0.5"), [json!(1.0), json!(1.5), json!(2.0), json!(2.5), json!(3.0)]);
    assert_eq!(v("0.1..0.3:0.1"), [json!(0.1), json!(0.2), json!(0.3)]);
    assert_eq!(v("2..5"), [json!(2), json!(3), json!(4), json!(5)]);
    assert_eq!(v("120..560:220"), [json!(120), json!(340), json!(560)]);
    assert_eq!(v("1.5, 2, Float,true"), [json!(1.5), json!(2), json!("Float"), json!(true)]);
}

#[test]
fn the_grid_is_the_cartesian_product_with_the_first_vary_slowest() {
    let varies = [grid::parse_vary("a=1,2").unwrap(), grid::parse_vary("b=x,y,z").unwrap()];
    let cells = grid::cells(&varies).unwrap();
    let got: Vec<(usize, Vec<Value>)> = cells.into_iter().map(|c| (c.index, c.values)).collect();
    let want: Vec<(usize, Vec<Value>)> = [(1, "x"), (1, "y"), (1, "z"), (2, "x"), (2, "y"), (2, "z")]
        .iter()
        .enumerate()
        .map(|(i, (a, b))| (i, vec![json!(a), json!(b)]))
        .collect();
    assert_eq!(got, want);
}

#[test]
fn a_sweep_does_not_depend_on_jobs_and_its_shards_merge_to_the_same_bytes() {
    let s = short();
    let force = "world.Airships.faults[0].kind.force_n=2.0,3.5";
    let onset = "world.Airships.faults[0].onset_s=5..10:5";
    let sweep = |extra: &[&str], out: &PathBuf| {
        let mut args = vec!["sweep", &s, "--vary", force, "--vary", onset, "--seeds", "1..3"];
        args.extend(extra);
        args.extend(["--out", out.to_str().unwrap()]);
        let (code, _, err) = idcfd(&args);
        assert_eq!(code, 0, "{err}");
    };
    let (j1, j2, csv) = (temp("j1.json"), temp("j2.json"), temp("j1.csv"));
    sweep(&["--jobs", "1", "--csv", csv.to_str().unwrap()], &j1);
    sweep(&["--jobs", "2"], &j2);
    let whole = std::fs::read(&j1).unwrap();
    assert_eq!(whole, std::fs::read(&j2).unwrap(), "--jobs changed the output");
    let parts: Vec<PathBuf> = (0..4).map(|i| temp(&format!("part{i}.json"))).collect();
    for (i, p) in parts.iter().enumerate() {
        sweep(&["--shard", &format!("{i}/4"), "--jobs", "2"], p);
    }
    let merged = temp("merged.json");
    let mut args = vec!["merge"];
    args.extend(parts.iter().rev().map(|p| p.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap()]);
    let (code, _, err) = idcfd(&args);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read(&merged).unwrap(), whole, "merged shards differ from the unsharded sweep");

    // Cells in cell order (force slowest), each with its values, its runs and their aggregate.
    let doc: Value = serde_json::from_slice(&whole).unwrap();
    let cells = doc["cells"].as_array().unwrap();
    let got: Vec<(f64, u64)> = cells
        .iter()
        .map(|c| {
            let v = &c["values"];
            let f = v["world.Airships.faults[0].kind.force_n"].as_f64().unwrap();
            (f, v["world.Airships.faults[0].onset_s"].as_u64().unwrap())
        })
        .collect();
    assert_eq!(got, [(2.0, 5), (2.0, 10), (3.5, 5), (3.5, 10)]);
    for c in cells {
        assert_eq!(c["aggregate"]["runs"], 3, "{}", c["aggregate"]);
        let runs = c["runs"].as_array().unwrap();
        let seeds: Vec<u64> = runs.iter().map(|r| r["seed"].as_u64().unwrap()).collect();
        assert_eq!(seeds, [1, 2, 3]);
        // The value reached the run: its fault starts at the cell's onset.
        let onset = c["values"]["world.Airships.faults[0].onset_s"].as_f64().unwrap();
        assert!(
            runs.iter().all(|r| r["faults"][0]["onset_s"].as_f64() == Some(onset)),
            "{}",
            runs[0]["faults"]
        );
    }
    assert_ne!(cells[0]["runs"][0]["fingerprint"], cells[2]["runs"][0]["fingerprint"]);
    // One CSV line per (cell, seed), the cell's values first.
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(
        lines[0].starts_with("world.Airships.faults[0].kind.force_n,world.Airships.faults[0].onset_s,seed,"),
        "{}",
        lines[0]
    );
    assert_eq!(lines.len(), 1 + 4 * 3);
    assert!(lines[1].starts_with("2.0,5,1,") && lines[12].starts_with("3.5,10,3,"), "{text}");
    // A shard from another grid is refused.
    let other = temp("other.json");
    let (code, _, err) = idcfd(&[
        "sweep",
        &s,
        "--vary",
        force,
        "--seeds",
        "1..3",
        "--shard",
        "3/4",
        "--out",
        other.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (p0, p1, p2) = (parts[0].to_str().unwrap(), parts[1].to_str().unwrap(), parts[2].to_str().unwrap());
    let (code, _, err) =
        idcfd(&["merge", p0, p1, p2, other.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("vary"), "{err}");
    let (code, _, err) = idcfd(&["merge", p0, p1, p2, "--out", merged.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("shard 3 of 4 is missing"), "{err}");
}

/// `idcfd sweep SHORT --vary ARG`: exit 3, the message contains every `want`, and no output.
fn refused(vary: &[&str], want: &[&str]) {
    let s = short();
    let out = temp("refused.json");
    let _ = std::fs::remove_file(&out);
    let mut args = vec!["sweep", &s, "--seeds", "1..2", "--out", out.to_str().unwrap()];
    for v in vary {
        args.extend(["--vary", v]);
    }
    let (code, _, err) = idcfd(&args);
    assert_eq!(code, 3, "{vary:?}: {err}");
    for w in want {
        assert!(err.contains(w), "{vary:?}: `{w}` not in {err}");
    }
    assert!(!out.exists(), "{vary:?}: an output was written");
}

#[test]
fn bad_sweep_inputs_exit_3_naming_the_path_or_the_cell() {
    // An unknown field, with the fields there are.
    refused(
        &["world.Airships.faults[0].onset=1,2"],
        &["--vary world.Airships.faults[0].onset:", "has no field `onset`", "onset_s"],
    );
    // A list index out of range.
    refused(&["world.Airships.faults[1].onset_s=1,2"], &["world.Airships.faults[1]: index out of range"]);
    // A field of a variant the base does not have.
    refused(&["world.Airships.faults[0].kind.ramp_s=1,2"], &["has no field `ramp_s`"]);
    // Values of the wrong type: a fraction for an id, a word for a time.
    refused(
        &["world.Airships.faults[0].vehicle=2,2.5"],
        &["cell 1 (world.Airships.faults[0].vehicle = 2.5)", "expects a whole number, got 2.5"],
    );
    refused(
        &["world.Airships.faults[0].onset_s=soon"],
        &["world.Airships.faults[0].onset_s: expects a number"],
    );
    // Empty ranges.
    refused(&["world.Airships.faults[0].onset_s=10..5:1"], &["onset_s=10..5:1", "the range is empty"]);
    refused(&["world.Airships.faults[0].onset_s=5..10:0"], &["the range is empty"]);
    refused(&["world.Airships.faults[0].onset_s="], &["an empty value"]);
    // A value the validation refuses, in one cell of several: that cell and the path are named.
    refused(
        &["world.Airships.faults[0].kind.force_n=1.0,9.0"],
        &[
            "cell 1 (world.Airships.faults[0].kind.force_n = 9.0)",
            "world.Airships.faults[0].kind.force_n: must be in",
        ],
    );
    refused(&["world.Airships.faults[0].vehicle=2,12"], &["cell 1", "no vehicle 12 in the scenario"]);
    // A variant name that the schema does not know.
    refused(
        &["world.Airships.faults[0].kind=Float,Burst"],
        &["cell 1", "no longer fits the schema", "Burst"],
    );
    // The same path twice.
    refused(&["seed=1,2", "seed=3"], &["given twice"]);
}

/// The `.ron` files of a folder of the repository, sorted; at least ten of them.
fn ron_files(folder: &str) -> Vec<PathBuf> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join(folder);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.retain(|p| p.extension().is_some_and(|e| e == "ron"));
    files.sort();
    assert!(files.len() >= 10, "{files:?}");
    files
}

#[test]
fn every_shipped_scenario_survives_the_round_trip_through_json_unchanged() {
    let files = ron_files("scenarios");
    for p in files {
        let name = p.file_name().unwrap().to_str().unwrap().to_owned();
        let text = std::fs::read_to_string(&p).unwrap();
        let raw = ScenarioFile::parse(&text, &name).unwrap();
        let back: ScenarioFile = serde_json::from_value(serde_json::to_value(&raw).unwrap()).unwrap();
        assert_eq!(back, raw, "{name}");
        assert_eq!(
            Scenario::from_file(&back, &name).unwrap(),
            Scenario::parse(&text, &name).unwrap(),
            "{name}"
        );
    }
}

/// The `--vary` arguments of the sweep command a benchmark file's header documents (after the
/// line `// The sweep:`; tools/bench/run.py reads the same lines).
fn documented_varies(text: &str, name: &str) -> Vec<String> {
    let command: String = text
        .lines()
        .skip_while(|l| *l != "// The sweep:")
        .skip(1)
        .take_while(|l| l.starts_with("//"))
        .map(|l| l.trim_start_matches("//").trim().trim_end_matches('\\'))
        .collect::<Vec<_>>()
        .join(" ");
    assert!(command.starts_with(&format!("idcfd sweep scenarios/bench/{name} ")), "{name}: {command:?}");
    assert!(command.contains("--seeds 1..20 "), "{name}: {command:?}");
    command.split("--vary '").skip(1).map(|s| s.split('\'').next().unwrap().to_owned()).collect()
}

#[test]
fn every_benchmark_scenario_passes_check_and_builds_every_value_of_its_documented_sweep() {
    let files = ron_files("scenarios/bench");
    for p in files {
        let name = p.file_name().unwrap().to_str().unwrap().to_owned();
        let (code, out, err) = idcfd(&["check", p.to_str().unwrap()]);
        assert_eq!(code, 0, "{name}: {err}");
        assert!(out.contains(": ok ("), "{name}: {out}");
        let text = std::fs::read_to_string(&p).unwrap();
        let varies: Vec<Vary> =
            documented_varies(&text, &name).iter().map(|a| grid::parse_vary(a).unwrap()).collect();
        assert!(!varies.is_empty(), "{name}");
        let base = serde_json::to_value(ScenarioFile::parse(&text, &name).unwrap()).unwrap();
        grid::check_paths(&base, &varies).unwrap();
        // Every value of every --vary, each on the base (not the whole grid: a scenario's checks
        // cost about 0.1 s, and a value the checks refuse is refused in any cell).
        for vary in &varies {
            let alone = std::slice::from_ref(vary);
            for cell in grid::cells(alone).unwrap() {
                grid::build(&base, alone, &cell, &name, &Default::default())
                    .unwrap_or_else(|e| panic!("{name}: {e}"));
            }
        }
    }
}
