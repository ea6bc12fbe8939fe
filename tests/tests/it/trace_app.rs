//! What the Foxglove app is given by a trace: every embedded schema in the subset its JSON-schema
//! parser reads (the check that would have caught the dropped detector topics), every scene
//! message the whole picture of its topic (a seek loses nothing), attitude on `/tf`, and `/log`
//! lines that name vehicle, motor, kind and the exact time. `tools/checks/trace_check.mjs`
//! checks the same with the app's own reader and the published schemas (README, "Traces").

use serde_json::Value;

use crate::idcfd;
use crate::trace::{case_b_trace, dir};

/// The problems the app's JSON-schema parser (`parseJsonSchema` of the open-source Foxglove
/// Studio / Lichtblick `mcap-support`) throws on, by field path: an object needs `"type":
/// "object"` and `properties`; a field is `boolean`, `string` (plain or base64), `number`,
/// `integer`, an object, an array with typed `items`, or a `oneOf` of numeric constants; anything
/// else, a type union `["number", "null"]` first of all, drops the whole topic.
fn app_schema_problems(schema: &Value, path: &str) -> Vec<String> {
    let mut out = Vec::new();
    if schema["type"] != "object" {
        out.push(format!("{path}: expected \"type\": \"object\", got {}", schema["type"]));
        return out;
    }
    let Some(properties) = schema["properties"].as_object() else {
        out.push(format!("{path}: an object without properties"));
        return out;
    };
    let plain = |t: &Value, at: &str, out: &mut Vec<String>| {
        if t["type"] == "string" && !t["contentEncoding"].is_null() && t["contentEncoding"] != "base64" {
            out.push(format!("{at}: unsupported contentEncoding {}", t["contentEncoding"]));
        }
        matches!(t["type"].as_str(), Some("boolean" | "string" | "number" | "integer"))
    };
    for (name, field) in properties {
        let p = format!("{path}.{name}");
        if let Some(alternatives) = field["oneOf"].as_array() {
            if !alternatives.iter().all(|a| a["const"].is_number()) {
                out.push(format!("{p}: oneOf alternatives must have number values"));
            }
            continue;
        }
        if plain(field, &p, &mut out) {
            continue;
        }
        match field["type"].as_str() {
            Some("object") => out.extend(app_schema_problems(field, &p)),
            Some("array") => {
                let items = &field["items"];
                let at = format!("{p}[]");
                if !items.is_object() {
                    out.push(format!("{p}: an array without items"));
                } else if plain(items, &at, &mut out) {
                } else if items["type"] == "object" {
                    out.extend(app_schema_problems(items, &at));
                } else {
                    out.push(format!("Unsupported type {} for array items of {p}", items["type"]));
                }
            }
            Some(_) | None => out.push(format!("Unsupported type {} for {p}", field["type"])),
        }
    }
    out
}

#[test]
fn every_embedded_schema_is_in_the_apps_subset() {
    for (name, text) in tools::trace::SCHEMAS {
        let s: Value = serde_json::from_str(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(s["title"], name, "a schema's name is its title");
        let problems = app_schema_problems(&s, name);
        assert!(problems.is_empty(), "the app drops every topic of {name}: {problems:?}");
    }
    // The rules can fail: the detector schema as it was, with `["number", "null"]` fields.
    let old = serde_json::json!({
        "type": "object",
        "properties": {
            "dafd_residual_m": {"type": ["number", "null"]},
            "nested": {"type": "object", "properties": {"x": {"type": "null"}}},
            "list": {"type": "array", "items": {"type": ["integer", "null"]}},
            "kind": {"oneOf": [{"const": "a"}]},
        }
    });
    let problems = app_schema_problems(&old, "old");
    assert_eq!(
        problems,
        [
            "Unsupported type [\"number\",\"null\"] for old.dafd_residual_m".to_owned(),
            "old.kind: oneOf alternatives must have number values".to_owned(),
            "Unsupported type [\"integer\",\"null\"] for array items of old.list".to_owned(),
            "Unsupported type \"null\" for old.nested.x".to_owned(),
        ],
        "{problems:?}"
    );
}

/// The JSON messages of one topic: (log time ns, value).
fn messages<'a>(t: &'a tools::trace::Trace, topic: &'a str) -> impl Iterator<Item = (u64, &'a Value)> + 'a {
    t.messages.iter().filter(move |(tp, _, _)| tp == topic).map(|(_, ns, v)| (*ns, v))
}

fn ids(v: &Value) -> Vec<String> {
    v["entities"].as_array().unwrap().iter().map(|e| e["id"].as_str().unwrap().to_owned()).collect()
}

#[test]
fn the_case_b_trace_gives_the_panels_whole_pictures_attitude_and_exact_log_lines() {
    let p = case_b_trace();
    let t = tools::trace::read_trace(&std::fs::read(&p).unwrap(), true);
    // Every scene message replaces its topic's picture (a delete-all first), so the last one
    // before any seek time is whole: the leader's path is there at every second.
    for topic in ["/scene", tools::trace::PATHS_TOPIC] {
        for (ns, v) in messages(&t, topic) {
            assert_eq!(v["deletions"][0]["type"], 1, "{topic} at {ns}: no delete-all");
        }
    }
    let paths: Vec<(u64, &Value)> = messages(&t, tools::trace::PATHS_TOPIC).collect();
    assert!(!paths.is_empty());
    for second in 0..250u64 {
        let ns = second * 1_000_000_000;
        let last = paths.iter().rev().find(|(t, _)| *t <= ns).map(|(_, v)| *v).expect("a path message at 0");
        assert!(ids(last).contains(&"path_1".to_owned()), "no path of leader 1 after a seek to {second} s");
    }
    let scene: Vec<(u64, &Value)> = messages(&t, "/scene").collect();
    let (_, last) = scene.last().unwrap();
    let airship = last["entities"].as_array().unwrap().iter().find(|e| e["id"] == "airship_2").unwrap();
    assert_eq!(
        (airship["frame_id"].as_str(), airship["frame_locked"].as_bool()),
        (Some("airship_2"), Some(true))
    );
    // `/tf` every sample (10 Hz) with unit quaternions, and vehicle 2's attitude once it climbs
    // away is not the identity.
    let tf: Vec<(u64, &Value)> = messages(&t, "/tf").collect();
    assert_eq!(tf.len(), 2501, "one /tf per sample from 0 to 250 s");
    let mut tilted = 0;
    for (ns, v) in &tf {
        for x in v["transforms"].as_array().unwrap() {
            let q = &x["rotation"];
            let f = |k: &str| q[k].as_f64().unwrap();
            let n = libm::sqrt(f("x") * f("x") + f("y") * f("y") + f("z") * f("z") + f("w") * f("w"));
            assert!((n - 1.0).abs() < 1e-6, "{ns}: {}", x["child_frame_id"]); // components to 1e-7
            tilted += usize::from(x["child_frame_id"] == "airship_2" && f("x").abs() + f("y").abs() > 0.05);
        }
    }
    assert!(tilted > 10, "vehicle 2's pitch and roll are on /tf");
    // Every Plot path of the layout has numeric data.
    let layout: Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/foxglove-layout.json"))
            .unwrap(),
    )
    .unwrap();
    let mut plots = 0;
    for (id, config) in layout["configById"].as_object().unwrap() {
        for path in config["paths"]
            .as_array()
            .map_or(&[][..], Vec::as_slice)
            .iter()
            .filter(|_| id.starts_with("Plot!"))
        {
            let path = path["value"].as_str().unwrap();
            let (topic, field) = path.rsplit_once('.').unwrap();
            let n = messages(&t, topic).filter(|(_, v)| v[field].is_number()).count();
            assert!(n > 100, "{path}: {n} numeric values");
            plots += 1;
        }
    }
    assert!(plots >= 6);
    // The log names vehicle, motor and kind, at the event's time.
    let logs: Vec<(u64, &str)> =
        messages(&t, "/log").map(|(ns, v)| (ns, v["message"].as_str().unwrap())).collect();
    let fault = logs.iter().find(|(_, m)| m.starts_with("fault 0: vehicle ")).expect("the first fault");
    // Case B's first fault: vehicle 2, motor 1 (as the scenario numbers it), a 3.5 N hard-over.
    assert!(
        fault.1.starts_with("fault 0: vehicle 2, motor 1, HardOver") && fault.1.contains("begins at "),
        "{fault:?}"
    );
    let detection = logs.iter().find(|(_, m)| m.starts_with("DAFD: vehicle 3 flags vehicle 2 at ")).unwrap();
    assert!(
        detection.1.ends_with(&format!(" at {}", engine::SimDuration::from_ns(detection.0))),
        "{detection:?}"
    );
    assert!(fault.1.ends_with(&format!(" at {}", engine::SimDuration::from_ns(fault.0))), "{fault:?}");
    assert!(
        logs.iter()
            .any(|(_, m)| m.starts_with("vehicle 2 expelled from the formation by vehicle 3's DAFD alarm"))
    );
}

#[test]
fn case_a_removes_a_lost_leaders_path_and_draws_the_promoted_leaders() {
    let trace = dir().join("case_a.mcap");
    let scenario = format!("{}/../scenarios/case_a.ron", env!("CARGO_MANIFEST_DIR"));
    let (code, _, err) = idcfd(&["run", &scenario, "--until", "170", "--trace", trace.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let t = tools::trace::read_trace(&std::fs::read(&trace).unwrap(), true);
    let logs: Vec<(u64, &str)> =
        messages(&t, "/log").map(|(ns, v)| (ns, v["message"].as_str().unwrap())).collect();
    let lost4 = logs.iter().find(|(_, m)| m.starts_with("vehicle 4 lost at ")).expect("vehicle 4 is lost");
    assert_eq!(
        lost4.1,
        format!("vehicle 4 lost at {}", engine::SimDuration::from_ns(lost4.0)),
        "its exact time"
    );
    let paths: Vec<(u64, &Value)> = messages(&t, tools::trace::PATHS_TOPIC).collect();
    let after = |ns: u64| paths.iter().rev().find(|(t, _)| *t <= ns).map(|(_, v)| ids(v)).unwrap();
    assert!(
        after(lost4.0 - 1).contains(&"path_4".to_owned()),
        "4 leads before its loss: {:?}",
        after(lost4.0 - 1)
    );
    for s in [lost4.0 + 200_000_000, 132_500_000_000, 169_000_000_000] {
        assert!(
            !after(s).contains(&"path_4".to_owned()),
            "a lost leader's path stays at {s}: {:?}",
            after(s)
        );
    }
    assert!(
        after(169_000_000_000).contains(&"path_8".to_owned()),
        "the promoted leader 8: {:?}",
        after(169_000_000_000)
    );
}
