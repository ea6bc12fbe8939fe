//! The PH quintic's absolute rotation index against a 50-digit computation
//! (`tools/checks/ph_rotation_index.py`, its output in golden/ph_rotation_index.txt), and
//! selection never keeping a looping candidate.

use models::ph::{C64, PhQuintic, select};

const TABLE: &str = include_str!("../../../golden/ph_rotation_index.txt");

/// One line of the table: kind, datum, the quintic, the exact index.
fn lines() -> Vec<(String, usize, PhQuintic, f64)> {
    TABLE
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            assert_eq!(f.len(), 9, "{l}");
            let x: Vec<f64> = f[2..9].iter().map(|v| v.parse().unwrap()).collect();
            let w = [C64::new(x[0], x[1]), C64::new(x[2], x[3]), C64::new(x[4], x[5])];
            (f[0].to_owned(), f[1].parse().unwrap(), PhQuintic { p0: C64::new(0.0, 0.0), w }, x[6])
        })
        .collect()
}

#[test]
fn the_rotation_index_matches_the_50_digit_one_and_selection_never_loops() {
    let all = lines();
    assert_eq!(all.len(), 12_000, "3 000 data of four candidates");
    let mut worst = [(0.0f64, 0.0f64); 2]; // (largest relative, largest absolute error) by kind
    for (kind, _, q, exact) in &all {
        let r = q.abs_rotation_index();
        let abs = (r - exact).abs();
        let rel = abs / exact.max(f64::MIN_POSITIVE);
        let k = usize::from(kind == "cusp");
        worst[k] = (worst[k].0.max(rel), worst[k].1.max(abs));
    }
    // The figures of docs/model.md, printed for `--nocapture`.
    #[allow(clippy::print_stdout)]
    {
        println!("random: max relative error {:.1e}, max absolute {:.1e}", worst[0].0, worst[0].1);
        println!("near-cusp: max relative error {:.1e}, max absolute {:.1e}", worst[1].0, worst[1].1);
    }
    // Measured: 1.4e-15 on random data; 2.5e-12 near a cusp, where w(t) passes within 1e-9 of 0
    // and q's roots and w's argument are ill-conditioned there.
    assert!(worst[0].0 < 1e-14 && worst[1].0 < 1e-11, "{worst:?}");
    // Selection: the kept candidate's exact index is the smallest of its datum's four (within
    // the 1e-6 tie of `select`), and near a cusp the looping candidate is never kept.
    let mut looping_candidates = 0;
    for datum in all.chunks(4) {
        let quads: [PhQuintic; 4] = [datum[0].2, datum[1].2, datum[2].2, datum[3].2];
        let kept = select(quads);
        let (_, _, _, kept_exact) = datum.iter().find(|d| d.2 == kept).unwrap();
        let best = datum.iter().map(|d| d.3).fold(f64::INFINITY, f64::min);
        assert!(*kept_exact <= best + 1e-6, "datum {}: kept index {kept_exact}, smallest {best}", datum[0].1);
        looping_candidates += datum.iter().filter(|d| d.3 > best + 0.9).count();
    }
    assert!(looping_candidates > 1000, "the data hold looping candidates to avoid: {looping_candidates}");
}

#[test]
fn the_issue_19_reproducer_no_longer_keeps_the_loop() {
    let (code, out, err) = crate::idcfd(&[
        "path",
        "--waypoints=-49.44905926087508,53.193535930001474,145.7394635720026;-53.499193816857264,54.00543460591431,-166.1805273134901",
        "--tangent-scale",
        "2.4348625350107898",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let kappa = v["kappa_peak_per_m"].as_f64().unwrap();
    let index = v["abs_rotation_index"].as_f64().unwrap();
    assert!((kappa - 0.845).abs() < 1e-3, "max |κ| {kappa}: {out}");
    assert!((index - 0.13519).abs() < 1e-5, "index {index}");
}
