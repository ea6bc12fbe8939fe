//! cargo fuzz target: scenario parsing and validation must never panic.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = models::Scenario::parse(text, "fuzz.ron");
    }
});
