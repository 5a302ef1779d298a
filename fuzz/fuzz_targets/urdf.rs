//! URDF text: any bytes as a robot description.
#![no_main]

#[path = "../../crates/ocqs-core/tests/support/hostile.rs"]
mod hostile;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        hostile::urdf(text);
    }
});
