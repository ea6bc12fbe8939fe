//! docs/scenario.md against the schema: every struct and enum that serde sees has its section,
//! every field and variant (and every field of a struct variant, as `Variant.field`) its row, and
//! nothing else is listed; `idcfd check --explain` prints a row; the warnings of `idcfd check`.

use std::collections::{BTreeMap, BTreeSet};

use models::scenario::reflect::Schema;

use crate::idcfd;

const DOC: &str = include_str!("../../../docs/scenario.md");

/// The sections of the doc (`### \`Name\``) and the first cell of each row of their tables.
fn doc_rows() -> BTreeMap<String, BTreeSet<String>> {
    let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut section: Option<String> = None;
    for line in DOC.lines() {
        if let Some(rest) = line.strip_prefix("### `") {
            let name = rest.split('`').next().unwrap().to_owned();
            assert!(out.insert(name.clone(), BTreeSet::new()).is_none(), "section {name} twice");
            section = Some(name);
        } else if let (Some(s), Some(rest)) = (&section, line.strip_prefix("| `")) {
            let cell = rest.split('`').next().unwrap().to_owned();
            assert!(out.get_mut(s).unwrap().insert(cell.clone()), "row {s}.{cell} twice");
            assert_eq!(line.matches(" | ").count(), 5, "row {s}.{cell} needs its six cells: {line}");
        }
    }
    out
}

/// What the doc must list, from the traced schema.
fn schema_rows() -> BTreeMap<String, BTreeSet<String>> {
    let s = Schema::of_scenario();
    let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (name, fields) in &s.structs {
        if name.contains("::") {
            continue;
        }
        out.entry((*name).to_owned()).or_default().extend(fields.iter().map(|f| (*f).to_owned()));
    }
    for (name, variants) in &s.enums {
        let rows = out.entry((*name).to_owned()).or_default();
        for (v, _) in variants {
            rows.insert((*v).to_owned());
            if let Some(fields) = s.structs.get(format!("{name}::{v}").as_str()) {
                rows.extend(fields.iter().map(|f| format!("{v}.{f}")));
            }
        }
    }
    out
}

#[test]
fn docs_scenario_md_lists_every_section_field_and_variant_of_the_schema_and_nothing_else() {
    let (doc, schema) = (doc_rows(), schema_rows());
    assert!(schema.len() > 20 && schema.values().map(BTreeSet::len).sum::<usize>() > 200, "{schema:?}");
    let mut problems = Vec::new();
    for (section, rows) in &schema {
        match doc.get(section) {
            None => problems.push(format!("no section `{section}` (rows {rows:?})")),
            Some(d) => {
                for r in rows.difference(d) {
                    problems.push(format!("section `{section}` has no row `{r}`"));
                }
                for r in d.difference(rows) {
                    problems.push(format!("section `{section}` lists `{r}`, which the schema does not have"));
                }
            }
        }
    }
    for section in doc.keys().filter(|s| !schema.contains_key(*s)) {
        problems.push(format!("section `{section}` is not in the schema"));
    }
    assert!(problems.is_empty(), "docs/scenario.md is out of date:\n{}", problems.join("\n"));
}

#[test]
fn check_explain_prints_the_row_of_a_field_and_rejects_an_unknown_one() {
    let (code, out, _) = idcfd(&["check", "--explain", "threshold_m"]);
    assert_eq!(code, 0);
    assert!(out.contains("### `DafdSettings`") && out.contains("idcfd calibrate"), "{out}");
    let (code, out, _) = idcfd(&["check", "--explain", "EdgeSpec.los_deg"]);
    assert_eq!(code, 0);
    assert!(out.contains("behind-right") && !out.contains("PlantSpec"), "{out}");
    let (code, _, err) = idcfd(&["check", "--explain", "colour"]);
    assert_eq!(code, 3);
    assert!(err.contains("no field or variant `colour`"), "{err}");
}
