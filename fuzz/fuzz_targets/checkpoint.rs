#![no_main]
//! `cargo fuzz run checkpoint`: see `pong_fuzz::checkpoint`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| pong_fuzz::checkpoint(data));
