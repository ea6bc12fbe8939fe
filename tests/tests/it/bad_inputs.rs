//! The bad-input catalogue (`tests/bad_inputs/*.ron`, written by `make.py` there): every file is
//! rejected with exit 3 and a message that gives `file:line:col` or a field path, without a panic
//! and without writing a trace; each message is pinned in `golden/bad_inputs/`.

use std::path::PathBuf;

use crate::idcfd;

fn catalogue() -> Vec<PathBuf> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/bad_inputs"));
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    files
}

/// After `file:` comes a position (`12:5: …`) or a field path (`world.Airships.plant.mass_kg: …`).
fn positioned_or_field_path(msg: &str, file: &str) -> bool {
    let Some(at) = msg.find(&format!("{file}:")) else { return false };
    let rest = &msg[at + file.len() + 1..];
    if rest.starts_with(|c: char| c.is_ascii_digit()) {
        return true;
    }
    let path = rest.trim_start().split(": ").next().unwrap_or("");
    !path.is_empty() && !path.contains(' ')
}

#[test]
fn every_catalogued_bad_input_is_a_clear_error_with_exit_3() {
    let files = catalogue();
    assert!(files.len() >= 40, "only {} bad inputs", files.len());
    let tmp = std::env::temp_dir().join(format!("idcfd-bad-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    for path in &files {
        let name = path.file_stem().unwrap().to_str().unwrap().to_owned();
        let file = format!("{name}.ron");
        let text = std::fs::read_to_string(path).unwrap();
        let msg = match models::Scenario::parse(&text, &file) {
            Ok(_) => panic!("{file} was accepted"),
            Err(e) => e.to_string(),
        };
        assert!(positioned_or_field_path(&msg, &file), "{file}: neither positioned nor a field path: {msg}");
        let p = path.to_str().unwrap();
        let (code, _, err) = idcfd(&["check", p]);
        assert_eq!(code, 3, "{file}: {err}");
        let trace = tmp.join(format!("{name}.mcap"));
        let (code, _, err) = idcfd(&["run", p, "--trace", trace.to_str().unwrap()]);
        assert_eq!(code, 3, "{file}: {err}");
        assert!(!trace.exists(), "{file}: a trace was written for a bad input");
        insta::with_settings!({ snapshot_path => "../../../golden/bad_inputs", prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!(name.clone(), msg);
        });
    }
}

#[test]
fn a_huge_file_and_a_binary_file_are_refused_before_parsing() {
    let tmp = std::env::temp_dir().join(format!("idcfd-bad-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let huge = tmp.join("huge.ron");
    let mut text = String::from("(name: \"huge\", seed: 1, duration_s: 1.0, world: Phold(lps: 1)) //");
    text.push_str(&"x".repeat(17 << 20));
    std::fs::write(&huge, text).unwrap();
    let (code, _, err) = idcfd(&["check", huge.to_str().unwrap()]);
    assert_eq!(code, 3);
    assert!(err.contains("bytes, more than the 16777216 accepted"), "{err}");
    let binary = tmp.join("binary.ron");
    std::fs::write(&binary, [0x28u8, 0xff, 0xfe, 0x00, 0x81]).unwrap();
    let (code, _, err) = idcfd(&["check", binary.to_str().unwrap()]);
    assert_eq!(code, 3);
    assert!(err.contains("binary.ron"), "{err}");
}
