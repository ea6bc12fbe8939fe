//! The journal of a campaign or a sweep: one JSON line per finished run, beside the output, so
//! that a run killed part-way keeps every run it finished and `--resume` runs only the others.
//!
//! Invariants: a line is written whole, with its newline, in one `write` call as soon as its run
//! ends (in the order runs end, not seed order), so after a kill every line but possibly the last
//! is complete. Each line names the scenario hash and the engine version (with its commit) it was
//! run by, and a sweep's line also its grid (`vary`) and its cell; a line of another scenario,
//! binary or grid, of a run outside the runs asked for or of a run already read is an error naming
//! the line, never silently mixed in. A last line without its newline was torn by the kill: it is
//! dropped, and that run runs again. The run's summary is stored as written, and serde_json's
//! `float_roundtrip` reads every number back to the same bits, so a resumed campaign's or sweep's
//! document is byte-identical to an uninterrupted one. A run is keyed by (cell, seed); a
//! campaign's runs are all of cell 0, which its lines do not write.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context as _, Result};
use serde_json::{Value, json};

use crate::exit::BadInput;

/// A run's key: (cell index, seed); the cell is 0 in a campaign.
pub type RunKey = (usize, u64);

/// The runs read back from a journal, in key order.
pub type Done = BTreeMap<RunKey, Value>;

/// What every line of one campaign's or sweep's journal must agree with.
#[derive(Clone, Debug)]
pub struct Identity {
    /// The scenario's name, for messages.
    pub scenario: String,
    /// The fingerprint of the (base) scenario file's bytes.
    pub scenario_hash: String,
    /// `idcfd --version` of the binary that runs the campaign.
    pub engine_version: String,
    /// A sweep's grid, as its document's `vary` array; `None` for a campaign.
    pub grid: Option<Value>,
}

impl Identity {
    /// "campaign" or "sweep", for messages.
    fn kind(&self) -> &'static str {
        match self.grid {
            Some(_) => "sweep",
            None => "campaign",
        }
    }

    /// A run's name in messages: `seed 3` in a campaign, `cell 1, seed 3` in a sweep.
    fn run_name(&self, (cell, seed): RunKey) -> String {
        match self.grid {
            Some(_) => format!("cell {cell}, seed {seed}"),
            None => format!("seed {seed}"),
        }
    }
}

/// An open journal, appended to by the worker threads.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: Mutex<File>,
    identity: Identity,
}

/// The journal's path for the output `out`: `out` with `.runs.jsonl` appended.
pub fn path_for(out: &Path) -> PathBuf {
    let mut p = out.as_os_str().to_owned();
    p.push(".runs.jsonl");
    PathBuf::from(p)
}

impl Journal {
    /// The journal of the output `out`: with `resume`, the runs it holds (see [`Journal::resume`]);
    /// without, a new one, and a left-over journal that is not empty is refused rather than
    /// overwritten.
    pub fn open(out: &Path, resume: bool, identity: Identity, wanted: &[RunKey]) -> Result<(Journal, Done)> {
        let path = path_for(out);
        if resume {
            return Journal::resume(&path, identity, wanted);
        }
        if std::fs::metadata(&path).is_ok_and(|m| m.len() > 0) {
            return Err(BadInput(format!(
                "{} holds the runs of an interrupted {}: pass --resume to finish it, or delete it to start again",
                path.display(),
                identity.kind()
            ))
            .into());
        }
        Ok((Journal::create(&path, identity)?, Done::new()))
    }

    /// A new, empty journal at `path` (an existing file is replaced).
    pub fn create(path: &Path, identity: Identity) -> Result<Journal> {
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        Ok(Journal { path: path.to_owned(), file: Mutex::new(file), identity })
    }

    /// Opens the journal at `path` to resume: the runs of its complete lines, by key, each checked
    /// against `identity` and `wanted` (sorted); a torn last line is cut off so new lines follow
    /// the last complete one. A missing file is an empty journal.
    pub fn resume(path: &Path, identity: Identity, wanted: &[RunKey]) -> Result<(Journal, Done)> {
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(BadInput(format!("{}: cannot read: {e}", path.display())).into()),
        };
        let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let runs = read_lines(path, &bytes[..complete], &identity, wanted)?;
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .with_context(|| format!("opening {}", path.display()))?;
        file.set_len(complete as u64)
            .with_context(|| format!("cutting the torn line of {}", path.display()))?;
        Ok((Journal { path: path.to_owned(), file: Mutex::new(file), identity }, runs))
    }

    /// Appends the run of `seed` in `cell` (0 in a campaign) as one line.
    pub fn append(&self, cell: usize, seed: u64, run: &Value) -> Result<()> {
        let id = &self.identity;
        let mut line = json!({
            "scenario": id.scenario,
            "scenario_hash": id.scenario_hash,
            "engine_version": id.engine_version,
        });
        if let Some(grid) = &id.grid {
            line["vary"] = grid.clone();
            line["cell"] = json!(cell);
        }
        line["seed"] = json!(seed);
        line["run"] = run.clone();
        let mut text = serde_json::to_string(&line).context("serialising a journal line")?;
        text.push('\n');
        let mut file =
            self.file.lock().map_err(|_| anyhow::anyhow!("a worker panicked writing the journal"))?;
        file.write_all(text.as_bytes()).with_context(|| format!("writing {}", self.path.display()))
    }

    /// Deletes the journal once the document is written.
    pub fn remove(self) -> Result<()> {
        std::fs::remove_file(&self.path).with_context(|| format!("removing {}", self.path.display()))
    }
}

/// A grid as `--vary` arguments: `PATH=V1,V2; PATH=…`, or `none` for a campaign's line.
fn grid_text(grid: &Value) -> String {
    let Some(varies) = grid.as_array() else { return "none".to_owned() };
    let one = |v: &Value| {
        let values: Vec<String> = v["values"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|x| x.as_str().map_or(x.to_string(), str::to_owned))
            .collect();
        format!("{}={}", v["path"].as_str().unwrap_or("?"), values.join(","))
    };
    varies.iter().map(one).collect::<Vec<_>>().join("; ")
}

/// Why the runs asked for do not include `key`.
fn not_wanted(id: &Identity, key: RunKey, wanted: &[RunKey]) -> String {
    let seeds = wanted.iter().map(|k| k.1);
    let (first, last) = (seeds.clone().min().unwrap_or(0), seeds.max().unwrap_or(0));
    match id.grid {
        Some(_) => format!(
            "{} is not one of this sweep's {} runs (cells 0 to {}, seeds {first} to {last})",
            id.run_name(key),
            wanted.len(),
            wanted.iter().map(|k| k.0).max().unwrap_or(0)
        ),
        None => format!(
            "{} is not one of this campaign's {} seeds ({first} to {last})",
            id.run_name(key),
            wanted.len()
        ),
    }
}

/// The runs of the complete lines `text` of the journal `path`.
fn read_lines(path: &Path, text: &[u8], id: &Identity, wanted: &[RunKey]) -> Result<Done> {
    let mut runs = Done::new();
    let mut line_of = BTreeMap::new();
    let no_grid = Value::Null;
    let grid = id.grid.as_ref().unwrap_or(&no_grid);
    for (i, line) in text.split(|&b| b == b'\n').filter(|l| !l.is_empty()).enumerate() {
        let at = format!("{}:{}", path.display(), i + 1);
        let bad = |why: String| -> anyhow::Error { BadInput(format!("{at}: {why}")).into() };
        let v: Value = serde_json::from_slice(line).map_err(|e| bad(format!("not a journal line: {e}")))?;
        let seed = v["seed"].as_u64().ok_or_else(|| bad("no seed".to_owned()))?;
        let cell = match v.get("cell") {
            Some(c) => Some(
                c.as_u64()
                    .and_then(|c| usize::try_from(c).ok())
                    .ok_or_else(|| bad(format!("cell {c} is not a cell index")))?,
            ),
            None => None,
        };
        let key = (cell.unwrap_or(0), seed);
        let name = match cell {
            Some(c) => format!("cell {c}, seed {seed}"),
            None => format!("seed {seed}"),
        };
        let field = |k: &str| v[k].as_str().unwrap_or("");
        if field("scenario_hash") != id.scenario_hash {
            return Err(bad(format!(
                "{} was run from scenario {} (hash {}), not {} (hash {})",
                name,
                field("scenario"),
                field("scenario_hash"),
                id.scenario,
                id.scenario_hash
            )));
        }
        if field("engine_version") != id.engine_version {
            return Err(bad(format!(
                "{} was run by idcfd {}, this is idcfd {}",
                name,
                field("engine_version"),
                id.engine_version
            )));
        }
        let line_grid = v.get("vary").unwrap_or(&no_grid);
        if line_grid != grid {
            return Err(bad(format!(
                "{} was run on the grid {}, this {}'s is {}",
                name,
                grid_text(line_grid),
                id.kind(),
                grid_text(grid)
            )));
        }
        match (cell, &id.grid) {
            (None, Some(_)) => return Err(bad(format!("{name}: no cell, in a sweep's journal"))),
            (Some(_), None) => return Err(bad(format!("{name}: a cell, in a campaign's journal"))),
            (Some(_), Some(_)) | (None, None) => {}
        }
        if wanted.binary_search(&key).is_err() {
            return Err(bad(not_wanted(id, key, wanted)));
        }
        if let Some(before) = line_of.insert(key, i + 1) {
            return Err(bad(format!("{} again (first on line {before})", name)));
        }
        let run =
            v.get("run").filter(|r| r["seed"] == seed).ok_or_else(|| bad(format!("no run of {}", name)))?;
        runs.insert(key, run.clone());
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn identity() -> Identity {
        Identity { scenario: "s".into(), scenario_hash: "h1".into(), engine_version: "v1".into(), grid: None }
    }

    fn temp(name: &str) -> PathBuf {
        std::env::temp_dir().join(format!("idcfd-journal-{}-{name}", std::process::id()))
    }

    fn keys(seeds: &[u64]) -> Vec<RunKey> {
        seeds.iter().map(|&s| (0, s)).collect()
    }

    fn run(seed: u64) -> Value {
        json!({ "seed": seed, "x_m": 0.1 + seed as f64 / 3.0 })
    }

    #[test]
    fn complete_lines_are_read_back_bit_for_bit_and_a_torn_last_line_is_cut_off() {
        let p = temp("torn.jsonl");
        let j = Journal::create(&p, identity()).unwrap();
        for s in [3, 1] {
            j.append(0, s, &run(s)).unwrap();
        }
        drop(j);
        let mut text = std::fs::read(&p).unwrap();
        let whole = text.len();
        text.extend_from_slice(br#"{"scenario":"s","scenario_hash":"h1","seed":2,"ru"#);
        std::fs::write(&p, &text).unwrap();
        let (j, runs) = Journal::resume(&p, identity(), &keys(&[1, 2, 3])).unwrap();
        assert_eq!(runs.keys().copied().collect::<Vec<_>>(), keys(&[1, 3]));
        assert_eq!(runs[&(0, 3)], run(3));
        assert_eq!(std::fs::metadata(&p).unwrap().len(), whole as u64, "the torn line is cut off");
        j.append(0, 2, &run(2)).unwrap();
        let (_, runs) = Journal::resume(&p, identity(), &keys(&[1, 2, 3])).unwrap();
        assert_eq!(runs.len(), 3);
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn a_line_of_another_scenario_binary_or_seed_range_is_an_error_naming_the_line() {
        let p = temp("foreign.jsonl");
        let other = Identity { scenario_hash: "h2".into(), ..identity() };
        let newer = Identity { engine_version: "v2".into(), ..identity() };
        for (writer, seeds, want) in [
            (other, vec![1, 2], "journal.jsonl:2: seed 2 was run from scenario s (hash h2), not s (hash h1)"),
            (newer, vec![1, 2], "journal.jsonl:2: seed 2 was run by idcfd v2, this is idcfd v1"),
            (
                identity(),
                vec![1, 9],
                "journal.jsonl:2: seed 9 is not one of this campaign's 2 seeds (1 to 2)",
            ),
            (identity(), vec![1, 1], "journal.jsonl:2: seed 1 again (first on line 1)"),
        ] {
            let second = temp("second.jsonl");
            Journal::create(&p, identity()).unwrap().append(0, seeds[0], &run(seeds[0])).unwrap();
            Journal::create(&second, writer).unwrap().append(0, seeds[1], &run(seeds[1])).unwrap();
            let mut text = std::fs::read(&p).unwrap();
            text.extend(std::fs::read(&second).unwrap());
            std::fs::write(&p, text).unwrap();
            let e = Journal::resume(&p, identity(), &keys(&[1, 2])).unwrap_err();
            assert!(e.downcast_ref::<BadInput>().is_some());
            let msg =
                e.to_string().replace(&format!("idcfd-journal-{}-foreign", std::process::id()), "journal");
            assert!(msg.ends_with(want), "{msg}");
        }
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn a_sweeps_lines_carry_their_cell_and_a_line_of_another_grid_or_a_campaign_is_refused() {
        let grid = |v: &[f64]| Some(json!([{ "path": "a.b", "values": v }]));
        let sweep = Identity { grid: grid(&[1.0, 2.0]), ..identity() };
        let wanted = [(0, 1), (0, 2), (1, 1), (1, 2)];
        let p = temp("sweep.jsonl");
        let j = Journal::create(&p, sweep.clone()).unwrap();
        j.append(1, 2, &run(2)).unwrap();
        j.append(0, 2, &run(2)).unwrap();
        drop(j);
        let (_, runs) = Journal::resume(&p, sweep.clone(), &wanted).unwrap();
        assert_eq!(runs.keys().copied().collect::<Vec<_>>(), [(0, 2), (1, 2)]);
        let other = temp("sweep-other.jsonl");
        for (writer, cell, want) in [
            (
                Identity { grid: grid(&[1.0, 3.0]), ..identity() },
                1,
                "sweep.jsonl:3: cell 1, seed 1 was run on the grid a.b=1.0,3.0, this sweep's is a.b=1.0,2.0",
            ),
            (identity(), 0, "sweep.jsonl:3: seed 1 was run on the grid none, this sweep's is a.b=1.0,2.0"),
            (
                sweep.clone(),
                2,
                "sweep.jsonl:3: cell 2, seed 1 is not one of this sweep's 4 runs (cells 0 to 1, seeds 1 to 2)",
            ),
        ] {
            Journal::create(&other, writer).unwrap().append(cell, 1, &run(1)).unwrap();
            let mut text = std::fs::read(&p).unwrap();
            text.extend(std::fs::read(&other).unwrap());
            let q = temp("sweep-mixed.jsonl");
            std::fs::write(&q, text).unwrap();
            let e = Journal::resume(&q, sweep.clone(), &wanted).unwrap_err();
            assert!(e.downcast_ref::<BadInput>().is_some());
            let msg =
                e.to_string().replace(&format!("idcfd-journal-{}-sweep-mixed", std::process::id()), "sweep");
            assert!(msg.ends_with(want), "{msg}");
        }
        // And the other way round: a sweep's line in a campaign's journal.
        let e = Journal::resume(&p, identity(), &keys(&[1, 2])).unwrap_err();
        assert!(
            e.to_string()
                .ends_with(":1: cell 1, seed 2 was run on the grid a.b=1.0,2.0, this campaign's is none"),
            "{e}"
        );
        std::fs::remove_file(&p).unwrap();
    }
}
