#![no_main]
//! `cargo fuzz run config`: see `pong_fuzz::config`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| pong_fuzz::config(data));
