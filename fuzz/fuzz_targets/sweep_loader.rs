//! Fuzz target: any bytes as a sweep file, over a fixed short base scenario (any `base` or
//! `bases.scenario` path reads it). Loading must never panic, every rejection of the sweep file
//! must be located inside it, and an accepted sweep must be bounded (at most `MAX_RUNS` runs,
//! a plain-file-name `name`) and give its first and last run's scenario (or say why not)
//! without panicking.
#![no_main]

use std::path::{Path, PathBuf};

use libfuzzer_sys::fuzz_target;
use oosim_report::sweep::{Sweep, SweepError, MAX_RUNS};

const BASE: &str = "name = \"b\"\nduration = 1.0\n[controller]\nsample_period = 0.1\n\
                    [reference]\nkind = \"hold\"\nposition = 0.5\n";

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else {
        return; // the bytes-to-text step is the scenario loader's, fuzzed there
    };
    let read = |p: &str| Ok((PathBuf::from(p), BASE.to_owned()));
    match Sweep::from_toml_str(src, Path::new("fuzz.toml"), read) {
        Ok(sweep) => {
            let runs = sweep.runs();
            assert!(runs >= 1 && runs <= MAX_RUNS, "{runs} runs");
            assert!(oosim_scenario::name_fault(&sweep.name).is_none());
            for k in [0, runs / 2, runs - 1] {
                let spec = sweep.spec(k);
                let _ = sweep.scenario(&spec, false);
            }
        }
        Err(SweepError::Invalid(e)) => {
            let text = e.to_string();
            assert!(text.starts_with("fuzz.toml:"), "{text}");
            assert!(e.line >= 1 && e.column >= 1, "{text}");
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});
