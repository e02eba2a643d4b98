//! libFuzzer entry point of the `trajectory_csv` target; the body is [`softplan_fuzz::trajectory_csv`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| softplan_fuzz::trajectory_csv(data));
