//! The lanes table of ARCHITECTURE.md is the one the code uses.

use models::lanes;

#[test]
fn architecture_lanes_table_matches_the_code() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../ARCHITECTURE.md")).unwrap();
    let rows: Vec<(u8, String)> = text
        .lines()
        .filter_map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            // | lane | name | events | why here |
            let n = cells.get(1)?.parse::<u8>().ok()?;
            Some((n, cells.get(2)?.trim_matches('`').to_owned()))
        })
        .collect();
    let code: Vec<(u8, String)> = lanes::ALL.iter().map(|(l, n)| (l.0, (*n).to_owned())).collect();
    assert_eq!(rows, code);
    let mut sorted = code.clone();
    sorted.sort();
    assert_eq!(sorted, code, "lanes are listed in delivery order");
}
