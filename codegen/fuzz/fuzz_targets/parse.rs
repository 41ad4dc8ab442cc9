//! Fuzzes the model-file parser and validator: any input must give a model
//! or a clean list of errors, never a panic.
//! Run: `cd codegen/fuzz && cargo +nightly fuzz run parse corpus/parse` (corpus seeded with models/*.toml).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else { return };
    match eomgen::model::parse_str(src, "fuzz.toml") {
        Ok(model) => {
            let (q, v) = model.initial_state();
            assert_eq!((q.len(), v.len()), (model.nq(), model.nv()));
        }
        Err(errors) => {
            assert!(!errors.is_empty());
            let _ = errors.to_string();
        }
    }
});
