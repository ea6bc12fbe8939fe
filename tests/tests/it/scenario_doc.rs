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

/// `idcfd check` of `text` with `args`: (exit code, stdout, stderr).
fn check_text(name: &str, text: &str, args: &[&str]) -> (i32, String, String) {
    let dir = std::env::temp_dir().join(format!("idcfd-warn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("{name}.ron"));
    std::fs::write(&p, text).unwrap();
    let mut argv = vec!["check", p.to_str().unwrap()];
    argv.extend_from_slice(args);
    idcfd(&argv)
}

/// The warning codes of `idcfd check --json`.
fn codes(out: &str) -> Vec<String> {
    let v: serde_json::Value = serde_json::from_str(out).unwrap();
    v["warnings"].as_array().unwrap().iter().map(|w| w["code"].as_str().unwrap().to_owned()).collect()
}

#[test]
fn check_warns_about_detection_that_cannot_flag_and_vehicles_nobody_watches() {
    // DAFD without a threshold, a tail nobody follows, a fault before the detectors start.
    let text =
        crate::SHORT_STRING.replace("        network: (", "        detection: (),\n        network: (");
    let (code, out, err) = check_text("no_threshold", &text, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("detection.dafd.threshold_m: DAFD is on without a threshold"), "{out}");
    assert!(out.contains("idcfd calibrate"), "{out}");
    assert!(out.contains("no vehicle follows vehicle 4: DNFD never watches it"), "{out}");
    assert!(out.contains("faults[0].onset_s: the onset 10 s is before the detectors start"), "{out}");
    let (code, out, _) = check_text("no_threshold", &text, &["--json"]);
    assert_eq!(code, 0);
    assert_eq!(codes(&out), ["dafd_without_threshold", "unwatched_vehicles", "fault_before_detection"]);
    let (code, _, err) = check_text("no_threshold", &text, &["--deny-warnings"]);
    assert_eq!(code, 3);
    assert!(err.contains("3 warning(s), denied by --deny-warnings"), "{err}");
    // Case B warns of its tail only.
    let (code, out, _) =
        idcfd(&["check", concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/case_b.ron"), "--json"]);
    assert_eq!(code, 0);
    assert_eq!(codes(&out), ["unwatched_vehicles"]);
    // No detection at all: nothing can detect the fault; none of the detection warnings.
    let (_, out, _) = check_text("bare", crate::SHORT_STRING, &["--json"]);
    assert_eq!(codes(&out), ["fault_undetectable"]);
}

#[test]
fn check_warns_about_faults_nothing_sees_and_monitors_that_never_hear_k() {
    let with = |old: &str, new: &str| {
        crate::SHORT_STRING
            .replace(
                "        network: (",
                "        detection: (start_s: 5.0, dafd: (threshold_m: 0.3)),\n        network: (",
            )
            .replace(old, new)
    };
    // A fault on the tail (DAFD of 3 sees it), while the leader still holds, during an outage.
    let text = with(
        "(vehicle: 2, motor: 1, kind: HardOver(force_n: 3.0), onset_s: 10.0)",
        "(vehicle: 4, motor: 1, kind: HardOver(force_n: 3.0), onset_s: 1.5)",
    )
    .replace(
        "loss: Bernoulli(prob: 0.1)",
        "loss: Bernoulli(prob: 0.1), outages: [(start_s: 1.0, end_s: 3.0)]",
    );
    let (code, out, err) = check_text("blind", &text, &["--json"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        codes(&out),
        ["unwatched_vehicles", "fault_before_detection", "fault_during_hold", "fault_during_outage"]
    );
    // The link from 2 (k) to 4 (monitor of 3) loses every packet: 4 never hears 2's heading.
    let text = with("loss: Bernoulli(prob: 0.1)", "loss_links: [(2, 4, Bernoulli(prob: 1.0))]");
    let (_, out, _) = check_text("deaf", &text, &[]);
    assert!(
        out.contains(
            "DNFD monitor 4 (watching 3) has indegree 1 in G_DNFD: the link 2 → 4 loses every packet"
        ),
        "{out}"
    );
}

#[test]
fn where_places_case_b_at_240_s_on_its_second_straight_heading_north() {
    let case_b = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/case_b.ron");
    let (code, out, err) = idcfd(&["where", case_b, "--at", "240", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let f = &v["formations"][0];
    // 220 s at 0.8 m/s: 176 m, past the first straight (100 m) and corner, on leg 2 of 8.
    assert_eq!(
        (f["leg"].as_u64(), f["legs"].as_u64(), f["straight"].as_bool()),
        (Some(2), Some(8), Some(true))
    );
    assert!((f["travelled_m"].as_f64().unwrap() - 176.0).abs() < 1e-9);
    assert!((f["heading_deg"].as_f64().unwrap() - 90.0).abs() < 1e-6, "{f}");
    assert!((f["reference_m"][0].as_f64().unwrap() - 108.0).abs() < 1e-6, "{f}");
    // A follower's slot is 3 m straight behind (south of) the vehicle it follows; the run puts
    // every follower within 1.5 m of it (the string stretches a little; DNFD's slot gate), the leader within 3 m of
    // the reference (its tracking lag).
    let vs = f["vehicles"].as_array().unwrap();
    assert_eq!(vs.len(), 9);
    for pair in vs.windows(2) {
        let dy = pair[0]["at_m"][1].as_f64().unwrap() - pair[1]["slot_m"][1].as_f64().unwrap();
        assert!((dy - 3.0).abs() < 1e-9, "{pair:?}");
        assert_eq!(pair[1]["follows"], pair[0]["id"]);
        assert!(pair[1]["slot_error_m"].as_f64().unwrap() < 1.5, "{pair:?}");
    }
    assert!(vs[0]["slot_error_m"].as_f64().unwrap() < 3.0, "{vs:?}");
    let (code, text, _) = idcfd(&["where", case_b, "--at", "240"]);
    assert_eq!(code, 0);
    assert!(text.contains("leg 2 of 8 (straight)"), "{text}");
    let (code, _, err) = idcfd(&["where", case_b, "--at", "5000"]);
    assert_eq!(code, 3);
    assert!(err.contains("outside the scenario's [0, 1150] s"), "{err}");
}

#[test]
fn path_evaluates_a_rounded_square_and_a_scenario_reference() {
    let (code, out, err) = idcfd(&["path", "--rounded-square", "0,0,100,8", "--json"]);
    assert_eq!(code, 0, "{err}");
    let square: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(square["segments"].as_array().unwrap().len(), 8);
    assert!(square["kappa_peak_per_m"].as_f64().unwrap() <= 0.5625, "{square}");
    let case_b = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/case_b.ron");
    let (code, out, err) = idcfd(&["path", "--scenario", case_b, "--json"]);
    assert_eq!(code, 0, "{err}");
    let from_file: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(from_file["length_m"], square["length_m"], "the scenario's RoundedSquare is the same path");
    let straight = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/dnfd_straight.ron");
    let (code, _, err) = idcfd(&["path", "--scenario", straight]);
    assert_eq!(code, 3);
    assert!(err.contains("flies a Polyline"), "{err}");
}
