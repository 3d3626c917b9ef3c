//! Fuzz target: any bytes as a scenario file. The loader and validation must never panic,
//! every rejection (text that is not UTF-8 included) must be a located message naming the
//! file, and every accepted file must assemble into a closed loop (or say why not) without
//! panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;
use oosim_scenario::assemble::ClosedLoop;
use oosim_scenario::Scenario;

fuzz_target!(|data: &[u8]| {
    match Scenario::from_toml_bytes(data, "fuzz.toml") {
        Ok(loaded) => {
            if let Err(e) = ClosedLoop::from_scenario(&loaded.scenario, 0) {
                assert!(!e.to_string().is_empty());
            }
            assert!(oosim_scenario::name_fault(&loaded.scenario.name).is_none());
        }
        Err(e) => {
            let text = e.to_string();
            assert!(text.starts_with("fuzz.toml:"), "{text}");
            let loc = e.location().expect("bytes in memory are always readable");
            assert!(loc.line >= 1 && loc.column >= 1, "{text}");
            // The span is in the text as shown (invalid UTF-8 replaced by U+FFFD).
            let shown = String::from_utf8_lossy(data);
            assert!(
                loc.span.start <= loc.span.end && loc.span.end <= shown.len(),
                "{text}"
            );
        }
    }
});
