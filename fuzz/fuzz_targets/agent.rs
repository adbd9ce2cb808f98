#![no_main]
//! `cargo fuzz run agent`: see `pong_fuzz::agent`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| pong_fuzz::agent(data));
