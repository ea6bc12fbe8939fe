//! The grid of a sweep: `--vary PATH=VALUES` read, the cells as the cartesian product of the
//! values (first `--vary` slowest), and each cell's scenario built by setting its values at field
//! paths of the raw scenario file, then validated like a file.
//!
//! Invariants: a path is a field path as `idcfd check` prints it (`world.Airships.faults[0].onset_s`);
//! the raw file goes through `serde_json::Value` (externally tagged enums are `{"Variant": {...}}`,
//! tuples are arrays) and back, so a path step into an enum's single variant may be written
//! (`reference.Ph.speed_mps`) or left out (`kind.force_n`), as `check` does for each. A value
//! keeps the JSON type of the value it replaces (a whole number for a count or an id). Every
//! error is a [`BadInput`] that names the `--vary` argument or the cell and the path.

use anyhow::Result;
use models::Scenario;
use models::scenario::ScenarioFile;
use serde_json::{Number, Value};

use crate::exit::BadInput;

/// Most cells in one sweep.
pub const CELLS_MAX: usize = 10_000;

/// One `--vary PATH=VALUES`: the path and its values in the order written.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// A field path into the scenario.
    pub path: String,
    /// The values, each a JSON number, boolean or string.
    pub values: Vec<Value>,
}

/// One cell of the grid: its number in cell order and one value per `--vary`, in `--vary` order.
#[derive(Debug, Clone)]
pub struct Cell {
    /// 0-based, in cell order.
    pub index: usize,
    /// One value per `--vary`.
    pub values: Vec<Value>,
}

/// Reads `PATH=VALUES`: a list `1.5,2.0,2.5` or a range `A..B:STEP` (STEP 1 when left out).
pub fn parse_vary(arg: &str) -> Result<Vary> {
    let bad = |why: String| BadInput(format!("--vary `{arg}`: {why}"));
    let (path, values) = arg.split_once('=').ok_or_else(|| bad("expected PATH=VALUES".into()))?;
    let path = path.trim();
    if path.is_empty() {
        return Err(bad("the path is empty".into()).into());
    }
    let values = match values.split_once("..") {
        Some((a, rest)) => range(a.trim(), rest.trim()).map_err(bad)?,
        None => values.split(',').map(|t| token(t.trim())).collect::<Result<Vec<_>, _>>().map_err(bad)?,
    };
    Ok(Vary { path: path.to_owned(), values })
}

/// One listed value: a whole number, a finite number, `true`/`false`, or else a word (a string
/// or a unit variant's name, `Float`).
fn token(t: &str) -> Result<Value, String> {
    if t.is_empty() {
        return Err("an empty value".into());
    }
    if let Ok(i) = t.parse::<i64>() {
        return Ok(Value::from(i));
    }
    if let Ok(u) = t.parse::<u64>() {
        return Ok(Value::from(u));
    }
    if let Ok(x) = t.parse::<f64>() {
        return Number::from_f64(x).map(Value::Number).ok_or_else(|| format!("`{t}` is not finite"));
    }
    match t {
        "true" => Ok(Value::Bool(true)),
        "false" => Ok(Value::Bool(false)),
        _ => Ok(Value::String(t.to_owned())),
    }
}

/// Digits after the decimal point as written (`0.25` → 2); `None` with an exponent.
fn decimals(t: &str) -> Option<usize> {
    if t.contains(['e', 'E']) {
        return None;
    }
    Some(t.split_once('.').map_or(0, |(_, f)| f.len()))
}

/// `A..B[:STEP]`: A + i·STEP for i = 0, 1, … up to B, B included when it is on the grid (within
/// 1e-9 of a step). Each value is computed by one multiplication (no running sum, so no drift)
/// and rounded to the most decimals written in A, B and STEP (`0.1..0.3:0.1` gives 0.3, not
/// 0.30000000000000004). Whole-number A, B and STEP give whole numbers.
fn range(a: &str, rest: &str) -> Result<Vec<Value>, String> {
    let (b, step) = match rest.split_once(':') {
        Some((b, s)) => (b.trim(), s.trim()),
        None => (rest, "1"),
    };
    let num = |t: &str| -> Result<f64, String> {
        let x: f64 = t.parse().map_err(|_| format!("`{t}` is not a number"))?;
        if x.is_finite() { Ok(x) } else { Err(format!("`{t}` is not finite")) }
    };
    let (x0, x1, dx) = (num(a)?, num(b)?, num(step)?);
    if dx <= 0.0 {
        return Err(format!("the step must be above 0, got {step}: the range is empty"));
    }
    if x1 < x0 {
        return Err(format!("{b} is below {a}: the range is empty"));
    }
    let steps = ((x1 - x0) / dx + 1e-9).floor();
    if steps >= CELLS_MAX as f64 {
        return Err(format!("more than {CELLS_MAX} values"));
    }
    let n = steps as u64 + 1;
    let ints = [a, b, step].iter().map(|t| t.parse::<i64>()).collect::<Result<Vec<i64>, _>>();
    if let Ok(ints) = ints {
        return (0..n as i64)
            .map(|i| {
                let x = i.checked_mul(ints[2]).and_then(|d| d.checked_add(ints[0]));
                x.map(Value::from).ok_or_else(|| "a value beyond the whole-number range".to_owned())
            })
            .collect();
    }
    let places = [a, b, step].iter().map(|t| decimals(t)).collect::<Option<Vec<usize>>>();
    let round = |x: f64| match &places {
        Some(p) => format!("{x:.*}", p.iter().copied().max().unwrap_or(0)).parse().unwrap_or(x),
        None => x,
    };
    (0..n)
        .map(|i| {
            let x = round(x0 + i as f64 * dx);
            Number::from_f64(x).map(Value::Number).ok_or_else(|| format!("{x} is not finite"))
        })
        .collect()
}

/// The cells: the cartesian product of the values, the first `--vary` slowest.
pub fn cells(varies: &[Vary]) -> Result<Vec<Cell>> {
    let mut count: usize = 1;
    for v in varies {
        count = count.saturating_mul(v.values.len());
    }
    if count > CELLS_MAX {
        return Err(
            BadInput(format!("the grid has {count} cells, more than the {CELLS_MAX} accepted")).into()
        );
    }
    let cells = (0..count)
        .map(|index| {
            // The cell number in mixed radix, the last `--vary` the lowest digit.
            let mut rest = index;
            let mut values = vec![Value::Null; varies.len()];
            for (k, v) in varies.iter().enumerate().rev() {
                values[k] = v.values[rest % v.values.len()].clone();
                rest /= v.values.len();
            }
            Cell { index, values }
        })
        .collect();
    Ok(cells)
}

/// `path = value, …` of a cell, for messages.
pub fn describe(varies: &[Vary], cell: &Cell) -> String {
    let pairs: Vec<String> =
        varies.iter().zip(&cell.values).map(|(v, x)| format!("{} = {x}", v.path)).collect();
    format!("cell {} ({})", cell.index, pairs.join(", "))
}

/// One step of a path: a field name (or a tuple position, `poles.0`) or a list index (`[2]`).
#[derive(Debug)]
enum Step<'a> {
    Field(&'a str),
    Index(usize),
}

fn steps(path: &str) -> Result<Vec<Step<'_>>, String> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if name.is_empty() && out.is_empty() {
            return Err("a path starts with a field name".into());
        }
        if !name.is_empty() {
            out.push(Step::Field(name));
        }
        while let Some(r) = rest.strip_prefix('[') {
            let (i, after) = r.split_once(']').ok_or_else(|| format!("`{part}`: an unclosed `[`"))?;
            out.push(Step::Index(i.parse().map_err(|_| format!("`[{i}]` is not a list index"))?));
            rest = after;
        }
        if !rest.is_empty() || (name.is_empty() && part.is_empty()) {
            return Err(format!("`{part}` is not a field name or a list index"));
        }
    }
    Ok(out)
}

/// What a JSON value is, for messages.
fn what(v: &Value) -> String {
    match v {
        Value::Null => "not set".into(),
        Value::Bool(_) => "a boolean".into(),
        Value::Number(_) => "a number".into(),
        Value::String(s) => format!("`{s}`"),
        Value::Array(a) => format!("a list of {}", a.len()),
        Value::Object(_) => "a section".into(),
    }
}

/// The value at `path` in `root`, for writing.
fn slot<'a>(root: &'a mut Value, path: &str) -> Result<&'a mut Value, String> {
    let mut cur = root;
    let mut at = String::new();
    for step in steps(path)? {
        let here = if at.is_empty() { "the scenario".to_owned() } else { at.clone() };
        match step {
            Step::Index(i) => {
                let n = cur
                    .as_array()
                    .map(Vec::len)
                    .ok_or_else(|| format!("{here} is {}, not a list", what(cur)))?;
                if i >= n {
                    return Err(format!("{here}[{i}]: index out of range, {here} has {n} element(s)"));
                }
                cur = &mut cur[i];
                at.push_str(&format!("[{i}]"));
            }
            Step::Field(name) => {
                if let Some(n) = cur.as_array().map(Vec::len) {
                    // A tuple's position, as `check` prints it (`poles.0`, `loss_links[0].2`).
                    let i: usize =
                        name.parse().map_err(|_| format!("{here} is a list: `{name}` is not a position"))?;
                    if i >= n {
                        return Err(format!("{here}.{i}: position out of range, {here} has {n}"));
                    }
                    cur = &mut cur[i];
                } else {
                    let Some(map) = cur.as_object() else {
                        return Err(format!("{here} is {}: it has no field `{name}`", what(cur)));
                    };
                    if !map.contains_key(name) {
                        // An enum's one variant may be left out of the path (`kind.force_n`).
                        let variant = match map.iter().next() {
                            Some((k, v))
                                if map.len() == 1 && k.starts_with(char::is_uppercase) && v.is_object() =>
                            {
                                Some(k.clone())
                            }
                            Some(_) | None => None,
                        };
                        let inner = variant.as_ref().and_then(|k| map[k].as_object());
                        if inner.is_none_or(|m| !m.contains_key(name)) {
                            let fields: Vec<&str> = inner.unwrap_or(map).keys().map(String::as_str).collect();
                            return Err(format!(
                                "{here} has no field `{name}` (its fields: {})",
                                fields.join(", ")
                            ));
                        }
                        if let Some(k) = variant {
                            cur = &mut cur[k.as_str()];
                        }
                    }
                    cur = &mut cur[name];
                }
                if !at.is_empty() {
                    at.push('.');
                }
                at.push_str(name);
            }
        }
    }
    Ok(cur)
}

/// `new` in the JSON type of `old`: a number for a number (a whole number for a count or an id),
/// a boolean for a boolean; anything where the base has no value or a section (an unset option,
/// a variant replaced by another), for the schema to judge.
fn typed(old: &Value, new: &Value) -> Result<Value, String> {
    let whole = old.is_u64() || old.is_i64();
    match (old, new) {
        (Value::Number(_), Value::Number(n)) if whole => {
            if n.is_u64() || n.is_i64() {
                Ok(new.clone())
            } else {
                Err(format!("expects a whole number, got {n}"))
            }
        }
        (Value::Number(_), Value::Number(n)) => n
            .as_f64()
            .and_then(Number::from_f64)
            .map(Value::Number)
            .ok_or_else(|| format!("{n} is not finite")),
        (Value::Number(_), _) => Err(format!("expects a number, got {}", what(new))),
        (Value::Bool(_), Value::Bool(_)) => Ok(new.clone()),
        (Value::Bool(_), _) => Err(format!("expects true or false, got {}", what(new))),
        (Value::String(_), Value::String(_)) => Ok(new.clone()),
        (Value::String(_), Value::Number(n)) => Ok(Value::String(n.to_string())),
        (Value::String(_), _) => Ok(new.clone()),
        (Value::Null | Value::Array(_) | Value::Object(_), _) => Ok(new.clone()),
    }
}

/// Checks every path against the base scenario, so a misspelt path is named once, not per cell.
pub fn check_paths(base: &Value, varies: &[Vary]) -> Result<()> {
    for v in varies {
        let mut copy = base.clone();
        slot(&mut copy, &v.path).map_err(|e| BadInput(format!("--vary {}: {e}", v.path)))?;
    }
    Ok(())
}

/// The cell's scenario: the base with the cell's values set, back through the schema, validated.
pub fn build(
    base: &Value,
    varies: &[Vary],
    cell: &Cell,
    file: &str,
    registry: &models::detect::api::Registry,
) -> Result<Scenario> {
    let name = describe(varies, cell);
    let mut v = base.clone();
    for (vary, x) in varies.iter().zip(&cell.values) {
        let at = slot(&mut v, &vary.path).map_err(|e| BadInput(format!("{name}: {}: {e}", vary.path)))?;
        *at = typed(at, x).map_err(|e| BadInput(format!("{name}: {}: {e}", vary.path)))?;
    }
    let raw: ScenarioFile = serde_json::from_value(v)
        .map_err(|e| BadInput(format!("{name}: the scenario no longer fits the schema: {e}")))?;
    Scenario::from_file_with(&raw, file, registry).map_err(|e| BadInput(format!("{name}: {e}")).into())
}
