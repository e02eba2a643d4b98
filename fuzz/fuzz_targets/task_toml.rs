//! libFuzzer entry point of the `task_toml` target; the body is [`softplan_fuzz::task_toml`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| softplan_fuzz::task_toml(data));
