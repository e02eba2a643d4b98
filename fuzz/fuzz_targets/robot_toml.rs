//! libFuzzer entry point of the `robot_toml` target; the body is [`softplan_fuzz::robot_toml`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| softplan_fuzz::robot_toml(data));
