//! libFuzzer entry point of the `sim_settings_json` target; the body is [`softplan_fuzz::sim_settings_json`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| softplan_fuzz::sim_settings_json(data));
