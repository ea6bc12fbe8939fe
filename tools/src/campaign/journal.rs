//! The journal of a campaign: one JSON line per finished run, beside the output, so that a campaign
//! killed part-way keeps every run it finished and `--resume` runs only the others.
//!
//! Invariants: a line is written whole, with its newline, in one `write` call as soon as its run
//! ends (in the order runs end, not seed order), so after a kill every line but possibly the last
//! is complete. Each line names the scenario hash and the engine version (with its commit) it was
//! run by; a line of another scenario or binary, of a seed outside the campaign's seeds or of a
//! seed already read is an error naming the line, never silently mixed in. A last line without
//! its newline was torn by the kill: it is dropped, and that seed runs again. The run's summary is
//! stored as written, and serde_json's `float_roundtrip` reads every number back to the same bits,
//! so a resumed campaign's document is byte-identical to an uninterrupted one.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context as _, Result};
use serde_json::{Value, json};

use crate::exit::BadInput;

/// What every line of one campaign's journal must agree with.
#[derive(Clone, Debug)]
pub struct Identity {
    /// The scenario's name, for messages.
    pub scenario: String,
    /// The fingerprint of the scenario file's bytes.
    pub scenario_hash: String,
    /// `idcfd --version` of the binary that runs the campaign.
    pub engine_version: String,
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
    /// A new, empty journal at `path` (an existing file is replaced).
    pub fn create(path: &Path, identity: Identity) -> Result<Journal> {
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        Ok(Journal { path: path.to_owned(), file: Mutex::new(file), identity })
    }

    /// Opens the journal at `path` to resume: the runs of its complete lines, by seed, each checked
    /// against `identity` and `seeds`; a torn last line is cut off so new lines follow the last
    /// complete one. A missing file is an empty journal.
    pub fn resume(path: &Path, identity: Identity, seeds: &[u64]) -> Result<(Journal, BTreeMap<u64, Value>)> {
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(BadInput(format!("{}: cannot read: {e}", path.display())).into()),
        };
        let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let runs = read_lines(path, &bytes[..complete], &identity, seeds)?;
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .with_context(|| format!("opening {}", path.display()))?;
        file.set_len(complete as u64)
            .with_context(|| format!("cutting the torn line of {}", path.display()))?;
        Ok((Journal { path: path.to_owned(), file: Mutex::new(file), identity }, runs))
    }

    /// Appends the run of `seed` as one line.
    pub fn append(&self, seed: u64, run: &Value) -> Result<()> {
        let id = &self.identity;
        let line = json!({
            "scenario": id.scenario,
            "scenario_hash": id.scenario_hash,
            "engine_version": id.engine_version,
            "seed": seed,
            "run": run,
        });
        let mut text = serde_json::to_string(&line).context("serialising a journal line")?;
        text.push('\n');
        let mut file =
            self.file.lock().map_err(|_| anyhow::anyhow!("a worker panicked writing the journal"))?;
        file.write_all(text.as_bytes()).with_context(|| format!("writing {}", self.path.display()))
    }

    /// Deletes the journal once the campaign's document is written.
    pub fn remove(self) -> Result<()> {
        std::fs::remove_file(&self.path).with_context(|| format!("removing {}", self.path.display()))
    }
}

/// The runs of the complete lines `text` of the journal `path`.
fn read_lines(path: &Path, text: &[u8], id: &Identity, seeds: &[u64]) -> Result<BTreeMap<u64, Value>> {
    let (first, last) = (seeds.first().copied().unwrap_or(0), seeds.last().copied().unwrap_or(0));
    let mut runs = BTreeMap::new();
    let mut line_of = BTreeMap::new();
    for (i, line) in text.split(|&b| b == b'\n').filter(|l| !l.is_empty()).enumerate() {
        let at = format!("{}:{}", path.display(), i + 1);
        let bad = |why: String| -> anyhow::Error { BadInput(format!("{at}: {why}")).into() };
        let v: Value = serde_json::from_slice(line).map_err(|e| bad(format!("not a journal line: {e}")))?;
        let seed = v["seed"].as_u64().ok_or_else(|| bad("no seed".to_owned()))?;
        let field = |k: &str| v[k].as_str().unwrap_or("");
        if field("scenario_hash") != id.scenario_hash {
            return Err(bad(format!(
                "seed {seed} was run from scenario {} (hash {}), not {} (hash {})",
                field("scenario"),
                field("scenario_hash"),
                id.scenario,
                id.scenario_hash
            )));
        }
        if field("engine_version") != id.engine_version {
            return Err(bad(format!(
                "seed {seed} was run by idcfd {}, this is idcfd {}",
                field("engine_version"),
                id.engine_version
            )));
        }
        if seeds.binary_search(&seed).is_err() {
            return Err(bad(format!(
                "seed {seed} is not one of this campaign's {} seeds ({first} to {last})",
                seeds.len()
            )));
        }
        if let Some(before) = line_of.insert(seed, i + 1) {
            return Err(bad(format!("seed {seed} again (first on line {before})")));
        }
        let run = v
            .get("run")
            .filter(|r| r["seed"] == seed)
            .ok_or_else(|| bad(format!("no run of seed {seed}")))?;
        runs.insert(seed, run.clone());
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn identity() -> Identity {
        Identity { scenario: "s".into(), scenario_hash: "h1".into(), engine_version: "v1".into() }
    }

    fn temp(name: &str) -> PathBuf {
        std::env::temp_dir().join(format!("idcfd-journal-{}-{name}", std::process::id()))
    }

    fn run(seed: u64) -> Value {
        json!({ "seed": seed, "x_m": 0.1 + seed as f64 / 3.0 })
    }

    #[test]
    fn complete_lines_are_read_back_bit_for_bit_and_a_torn_last_line_is_cut_off() {
        let p = temp("torn.jsonl");
        let j = Journal::create(&p, identity()).unwrap();
        for s in [3, 1] {
            j.append(s, &run(s)).unwrap();
        }
        drop(j);
        let mut text = std::fs::read(&p).unwrap();
        let whole = text.len();
        text.extend_from_slice(br#"{"scenario":"s","scenario_hash":"h1","seed":2,"ru"#);
        std::fs::write(&p, &text).unwrap();
        let (j, runs) = Journal::resume(&p, identity(), &[1, 2, 3]).unwrap();
        assert_eq!(runs.keys().copied().collect::<Vec<_>>(), [1, 3]);
        assert_eq!(runs[&3], run(3));
        assert_eq!(std::fs::metadata(&p).unwrap().len(), whole as u64, "the torn line is cut off");
        j.append(2, &run(2)).unwrap();
        let (_, runs) = Journal::resume(&p, identity(), &[1, 2, 3]).unwrap();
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
            Journal::create(&p, identity()).unwrap().append(seeds[0], &run(seeds[0])).unwrap();
            Journal::create(&second, writer).unwrap().append(seeds[1], &run(seeds[1])).unwrap();
            let mut text = std::fs::read(&p).unwrap();
            text.extend(std::fs::read(&second).unwrap());
            std::fs::write(&p, text).unwrap();
            let e = Journal::resume(&p, identity(), &[1, 2]).unwrap_err();
            assert!(e.downcast_ref::<BadInput>().is_some());
            let msg =
                e.to_string().replace(&format!("idcfd-journal-{}-foreign", std::process::id()), "journal");
            assert!(msg.ends_with(want), "{msg}");
        }
        std::fs::remove_file(&p).unwrap();
    }
}
