//! libFuzzer entry point of the `urdf` target; the body is [`softplan_fuzz::urdf`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| softplan_fuzz::urdf(data));
