//! CHI2: a user detector beside DAFD and DNFD, and the `idcfd` command line with it registered.
//!
//! What it shows: a detector that is not in the paper, written outside `models` against
//! `models::detect::api::FaultDetector`, registered by name through `tools::library::Bench`, and
//! run on the benchmark's scenarios by the same `run`, `campaign` and `sweep` (docs/writing-a-detector.md).
//!
//! The test: each follower tracks the relative position of the vehicle it follows, ρ = x_j − x_i
//! as its proximity sensor measures it (σ = 0.1 m), with an α–β tracker (constant velocity; the
//! gains of `alpha_beta_gains` for a design acceleration `accel_mps2`, default 0.4 m/s², the
//! onboard tracker's). Its innovation ν = ρ − ρ̂⁻ has, in steady state, the variance
//! S = σ²/(1 − α) per axis, so q = ‖ν‖²/S is χ²(2) for a target that moves as modelled; the test
//! sums q over the last N = `window_s`/T_s samples (default 2 s, 20 samples: χ²(40) nominally) and
//! names j after `confirm_samples` (default 3) consecutive sums above `threshold`. The threshold is
//! 1.3 × the largest sum over fault-free calibration runs (`calibrate-chi2` below, DAFD's rule); without
//! one the detector only records.
//!
//! ```text
//!   Measured ──▶ monitor i ──▶ PROXIMITY, (DAFD, DNFD,) CHI2 ── Claim ──▶ trust rules ──▶ Alarm
//!                  ρ_ij ──▶ α–β ──▶ ν ──▶ Σ_N ‖ν‖²/S > threshold (3 samples)
//! ```
//!
//! Usage (every `idcfd` command, with CHI2 registered):
//!   cargo run --release -p tools --example chi2 -- sweep tools/examples/chi2/hard_over.ron --vary ... --out F
//!   cargo run --release -p tools --example chi2 -- calibrate-chi2 tools/examples/chi2/case_b_nofault.ron --seeds 1001..1040 --jobs 2
//!   cargo run --release -p tools --example chi2 -- bench OUT_DIR [--jobs 2]   (case B, the two families alone and beside DAFD, DNFD)

use std::collections::VecDeque;
use std::io::Write;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use models::airship::control::alpha_beta_gains;
use models::detect::api::{Claim, Evidence, FaultDetector, Sample, Setup};
use models::event::Detector;
use models::formation::FollowEdge;
use models::geom::Vec2;
use tools::library::Bench;

/// The registered name.
const NAME: &str = "CHI2";

/// The largest windowed sum seen with the gates open: (sum, monitor id), over every run of a
/// calibration (the order of runs does not matter: a maximum, ties to the lower id).
type Peak = Arc<Mutex<Option<(f64, u32)>>>;

/// One vehicle's CHI2.
#[derive(Clone, Debug)]
struct Chi2 {
    id: u32,
    threshold: Option<f64>,
    window: usize,
    confirm: u32,
    gains: (f64, f64),
    period_s: f64,
    variance_m2: f64,
    target: Option<u32>,
    /// The track (position, velocity) of the target's relative position.
    track: Option<(Vec2, Vec2)>,
    terms: VecDeque<f64>,
    over: u32,
    peak: Option<Peak>,
}

impl Chi2 {
    fn new(s: Setup<'_>, peak: Option<Peak>) -> Chi2 {
        let p = |k: &str, default: f64| s.params.get(k).copied().unwrap_or(default);
        let period_s = s.rt.period_ns as f64 * 1e-9;
        let sigma_m = 0.1;
        let gains = alpha_beta_gains(p("accel_mps2", 0.4), sigma_m, period_s);
        Chi2 {
            id: s.id,
            // Calibration records only.
            threshold: if peak.is_some() { None } else { s.params.get("threshold").copied() },
            window: libm::round(p("window_s", 2.0) / period_s).max(1.0) as usize,
            confirm: p("confirm_samples", 3.0).max(1.0) as u32,
            gains,
            period_s,
            variance_m2: sigma_m * sigma_m / (1.0 - gains.0),
            target: None,
            track: None,
            terms: VecDeque::new(),
            over: 0,
            peak,
        }
    }

    fn restart(&mut self) {
        self.track = None;
        self.terms.clear();
        self.over = 0;
    }

    /// One tracker step on measurement `z`: the normalised squared innovation, if tracking.
    fn innovation(&mut self, z: Vec2) -> Option<f64> {
        let (alpha, beta) = self.gains;
        let Some((x, v)) = self.track else {
            self.track = Some((z, Vec2::zeros()));
            return None;
        };
        let predicted = x + v * self.period_s;
        let nu = z - predicted;
        self.track = Some((predicted + nu * alpha, v + nu * (beta / self.period_s)));
        Some((nu[0] * nu[0] + nu[1] * nu[1]) / self.variance_m2)
    }
}

impl FaultDetector for Chi2 {
    fn name(&self) -> Detector {
        Detector::User(NAME)
    }

    fn watch_followed(&mut self, s: &Sample<'_>, _ev: &mut Evidence, j: FollowEdge) -> Option<Claim> {
        if self.target != Some(j.vehicle) {
            self.target = Some(j.vehicle);
            self.restart();
        }
        let Some(z) = s.rel_m(j.vehicle) else {
            self.restart();
            return None;
        };
        let q = self.innovation(z)?;
        self.terms.push_back(q);
        if self.terms.len() > self.window {
            self.terms.pop_front();
        }
        let g = s.gates;
        if self.terms.len() < self.window || !(g.started && !g.held && g.self_ok) {
            self.over = 0;
            return None;
        }
        // Summed afresh (20 terms): no running sum to drift.
        let sum: f64 = self.terms.iter().sum();
        if let Some(peak) = &self.peak
            && let Ok(mut p) = peak.lock()
            && p.is_none_or(|(v, id)| sum > v || (sum == v && self.id < id))
        {
            *p = Some((sum, self.id));
        }
        self.over = if self.threshold.is_some_and(|t| sum > t) { self.over + 1 } else { 0 };
        (self.over >= self.confirm).then_some(Claim { suspect: j.vehicle, score: sum, loss: false })
    }

    fn hold(&mut self) {
        self.over = 0;
    }

    fn clone_box(&self) -> Box<dyn FaultDetector> {
        Box::new(self.clone())
    }
}

/// The bench with CHI2 registered (recording its peak into `peak` when given).
fn bench(peak: Option<Peak>) -> Bench {
    let mut b = Bench::new();
    b.register(NAME, move |s| Box::new(Chi2::new(s, peak.clone())));
    b
}

/// `calibrate-chi2 FILE --seeds A..B [--jobs J]`: the largest fault-free windowed sum and 1.3 × it.
fn calibrate(args: &[String]) -> anyhow::Result<()> {
    let file = args.first().ok_or_else(|| anyhow::anyhow!("calibrate: FILE --seeds A..B [--jobs J]"))?;
    let flag = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1));
    let seeds = flag("--seeds").ok_or_else(|| anyhow::anyhow!("calibrate: --seeds A..B"))?;
    let (a, b) = tools::campaign::parse_range(seeds).map_err(|e| anyhow::anyhow!("--seeds: {e}"))?;
    let jobs = flag("--jobs").map_or(Ok(1), |j| j.parse::<usize>())?;
    let peak: Peak = Arc::new(Mutex::new(None));
    let b2 = bench(Some(Arc::clone(&peak)));
    let scenario = b2.load(file)?;
    let seeds: Vec<u64> = (a..=b).collect();
    let runs = tools::campaign::run_seeds(&scenario, &seeds, jobs)?;
    let named = runs.iter().filter(|r| r["detections"].as_array().is_some_and(|d| !d.is_empty())).count();
    let Some((max, id)) = *peak.lock().map_err(|_| anyhow::anyhow!("peak lock"))? else {
        anyhow::bail!("no CHI2 sum was evaluated: does {file} name CHI2 in detection.custom?")
    };
    let mut out = std::io::stdout();
    writeln!(
        out,
        "calibrate {NAME} {}: {} fault-free runs (seeds {a}..{b}): windowed sum max {max:.2} (monitor {id}); {named} runs with a detection of another detector",
        scenario.name,
        seeds.len()
    )?;
    writeln!(out, "threshold: {:.2}  // 1.3 × {max:.2}", 1.3 * max)?;
    Ok(())
}

/// `bench OUT_DIR [--jobs J]`: case B and its fault-free twin (seeds 1..100), the hard-over size
/// and float onset families (seeds 1..20) with CHI2 alone and CHI2 beside DAFD and DNFD, every
/// output in OUT_DIR (`case_b.json`, `case_b_nofault.json`, `hard_over.json`, `float_onset.json`,
/// `hard_over_beside.json`, `float_onset_beside.json`).
fn run_bench(args: &[String]) -> anyhow::Result<()> {
    let dir = PathBuf::from(args.first().ok_or_else(|| anyhow::anyhow!("bench: OUT_DIR [--jobs J]"))?);
    let jobs = match args.iter().position(|a| a == "--jobs").and_then(|i| args.get(i + 1)) {
        Some(j) => j.parse::<usize>()?,
        None => 2,
    };
    std::fs::create_dir_all(&dir)?;
    let b = bench(None);
    let here = "tools/examples/chi2";
    for name in ["case_b", "case_b_nofault"] {
        b.campaign(format!("{here}/{name}.ron"), (1, 100), jobs, &dir.join(format!("{name}.json")))?;
    }
    let hard_over: &[&str] =
        &["world.Airships.faults[0].vehicle=1,5,9", "world.Airships.faults[0].kind.force_n=1.0..3.5:0.5"];
    let float: &[&str] = &["world.Airships.faults[0].onset_s=101,242,382,523,664,805,945,1086"];
    for name in ["hard_over", "float_onset", "hard_over_beside", "float_onset_beside"] {
        let vary = if name.starts_with("hard_over") { hard_over } else { float };
        b.sweep(format!("{here}/{name}.ron"), vary, (1, 20), jobs, &dir.join(format!("{name}.json")))?;
    }
    Ok(())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let code = match args.get(1).map(String::as_str) {
        Some("calibrate-chi2") => report(calibrate(&args[2..])),
        Some("bench") => report(run_bench(&args[2..])),
        _ => bench(None).main(&args),
    };
    std::process::exit(code);
}

/// The exit code of a subcommand of this example, its error on stderr.
fn report(r: anyhow::Result<()>) -> i32 {
    match r {
        Ok(()) => 0,
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "error: {e:#}");
            tools::exit::code_of(&e)
        }
    }
}
