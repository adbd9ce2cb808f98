#![no_main]
//! `cargo fuzz run simulate`: see `pong_fuzz::simulate`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| pong_fuzz::simulate(data));
