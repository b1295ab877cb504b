//! libFuzzer target: arbitrary bytes decoded into vehicle parameters, task options, inputs and
//! actions for `Batch::step` and `TaskBatch::step` (see `truck_core_fuzz::run`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| truck_core_fuzz::run(data));
