//! cargo fuzz target: trace reading must never panic nor allocate without bound.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = tools::trace::read_trace(data, true);
});
