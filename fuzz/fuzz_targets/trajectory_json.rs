//! libFuzzer entry point of the `trajectory_json` target; the body is [`softplan_fuzz::trajectory_json`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| softplan_fuzz::trajectory_json(data));
