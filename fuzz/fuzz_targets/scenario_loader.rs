//! Fuzz target: any bytes as a scenario file. The loader and validation must never panic,
//! every rejection must be a located message naming the file, and every accepted file must
//! assemble into a closed loop (or say why not) without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;
use oosim_scenario::assemble::ClosedLoop;
use oosim_scenario::Scenario;

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    match Scenario::from_toml_str(src, "fuzz.toml") {
        Ok(loaded) => {
            if let Err(e) = ClosedLoop::from_scenario(&loaded.scenario, 0) {
                assert!(!e.to_string().is_empty());
            }
        }
        Err(e) => {
            let text = e.to_string();
            assert!(text.starts_with("fuzz.toml:"), "{text}");
            let loc = e.location().expect("text input is always readable");
            assert!(loc.line >= 1 && loc.column >= 1, "{text}");
            assert!(
                loc.span.start <= loc.span.end && loc.span.end <= src.len(),
                "{text}"
            );
        }
    }
});
