//! The scenario file: RON schema, validation with field paths, and the validated [`Scenario`].
//!
//! Invariants: every schema struct and enum denies unknown fields; enums are externally tagged;
//! no `flatten`. Units stand in field names (`duration_s`, `remote_prob`). A file is parsed once,
//! validated once, and turned into typed parameters: models never see RON text. Every error
//! found is reported (up to [`ERRORS_MAX`]), each with `file:line:col` (syntax and schema errors)
//! or a field path (validation errors).

pub mod airships;
mod checker;
pub mod distribution;
mod error;
mod locate;
pub mod mission;
pub mod reflect;
mod schema;
mod validate;
mod validated;
pub mod warnings;

pub use airships::{AirshipWorld, VehicleSetup};
pub use error::{ERRORS_MAX, ErrorKind, FILE_BYTES_MAX, NESTING_MAX, ScenarioError, ScenarioErrors};
pub use schema::{
    EdgeSpec, FormationSpec, PlantSpec, ReferenceSpec, ScenarioFile, ThreatSpec, TimeSpec, WorldSpec,
};
pub use validated::{Scenario, World};
pub use warnings::{Warning, warnings};

impl ScenarioFile {
    /// Parses scenario text into the raw schema, without validating it; `file` names it in
    /// error messages (syntax and schema errors carry `file:line:col`).
    pub fn parse(text: &str, file: &str) -> Result<ScenarioFile, ScenarioErrors> {
        let fail = |errors| ScenarioErrors { file: file.to_owned(), errors };
        if text.len() > FILE_BYTES_MAX {
            return Err(fail(vec![ScenarioError {
                kind: ErrorKind::TooLarge,
                path: String::new(),
                line_col: None,
                message: format!("file is {} bytes, more than the {FILE_BYTES_MAX} accepted", text.len()),
            }]));
        }
        // Implicit `Some`: an optional field is written as its value (`motor: 1`, `force_n: 3.5`).
        ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
            .with_recursion_limit(NESTING_MAX)
            .from_str(text)
            .map_err(|e| {
                let (line, col) = (e.span.start.line, e.span.start.col);
                let message = match (
                    distribution::misplaced_hint(text, line, col),
                    reflect::syntax_hint(text, line, col),
                ) {
                    (Some(hint), _) => format!("{}: {hint}", e.code),
                    (None, Some(hint)) => format!("{hint} (RON: {})", e.code),
                    (None, None) => e.code.to_string(),
                };
                fail(vec![ScenarioError {
                    kind: ErrorKind::Syntax,
                    path: locate::field_path_at(text, line, col),
                    line_col: Some((line, col)),
                    message,
                }])
            })
    }
}

impl Scenario {
    /// Parses and validates scenario text; `file` names it in error messages.
    pub fn parse(text: &str, file: &str) -> Result<Scenario, ScenarioErrors> {
        Scenario::parse_with(text, file, &crate::detect::api::Registry::new())
    }

    /// Validates a raw scenario (parsed, or built by a program such as `idcfd sweep`); `file`
    /// names it in error messages, which carry field paths.
    pub fn from_file(raw: &ScenarioFile, file: &str) -> Result<Scenario, ScenarioErrors> {
        Scenario::from_file_with(raw, file, &crate::detect::api::Registry::new())
    }

    /// [`Scenario::parse`] with user detectors: `detection.custom` may name those in `registry`.
    pub fn parse_with(
        text: &str,
        file: &str,
        registry: &crate::detect::api::Registry,
    ) -> Result<Scenario, ScenarioErrors> {
        Scenario::from_file_with(&ScenarioFile::parse(text, file)?, file, registry)
    }

    /// [`Scenario::from_file`] with user detectors: `detection.custom` may name those in
    /// `registry`, and the built simulation runs them.
    pub fn from_file_with(
        raw: &ScenarioFile,
        file: &str,
        registry: &crate::detect::api::Registry,
    ) -> Result<Scenario, ScenarioErrors> {
        validate::validate(raw, registry).map_err(|errors| ScenarioErrors { file: file.to_owned(), errors })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use engine::SimDuration;

    const GOOD: &str = r#"(
        name: "t",
        seed: 3,
        duration_s: 2.5,
        world: Phold(lps: 4, init_events: 2, remote_prob: 0.5, mean_increment_s: 1.0),
    )"#;

    #[test]
    fn parses_a_good_file() {
        let s = Scenario::parse(GOOD, "t.ron").unwrap();
        assert_eq!(s.duration, SimDuration::from_ms(2500).unwrap());
        assert_eq!(s.seed, 3);
        let World::Phold(p) = s.world else { panic!("not PHOLD") };
        assert_eq!(p.lps, 4);
        assert_eq!(p.mean_increment_ns, 1e9);
    }

    #[test]
    fn an_unknown_field_is_positioned() {
        let text = GOOD.replace("seed: 3", "seed: 3, colour: 1");
        let e = Scenario::parse(&text, "t.ron").unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("t.ron:3:"), "{msg}");
        assert!(msg.contains("colour"), "{msg}");
    }

    #[test]
    fn every_validation_error_is_reported_with_its_path() {
        let text = GOOD
            .replace("remote_prob: 0.5", "remote_prob: 1.5")
            .replace("lps: 4", "lps: 0")
            .replace("duration_s: 2.5", "duration_s: -1.0");
        let e = Scenario::parse(&text, "t.ron").unwrap_err();
        let paths: Vec<&str> = e.errors.iter().map(|e| e.path.as_str()).collect();
        assert_eq!(paths, ["duration_s", "world.Phold.lps", "world.Phold.remote_prob"]);
        assert!(e.to_string().contains("t.ron: world.Phold.remote_prob: must be in [0, 1], got 1.5"));
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let text = format!("{}{}", "(".repeat(10_000), ")".repeat(10_000));
        assert!(Scenario::parse(&text, "deep.ron").is_err());
    }
}
