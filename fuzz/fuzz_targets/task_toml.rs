//! Task files: any bytes as the text of a TOML task file.
#![no_main]

#[path = "../../crates/ocqs-core/tests/support/hostile.rs"]
mod hostile;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        hostile::toml_task(text);
    }
});
