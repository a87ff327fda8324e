#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| billow_fuzz::cape_import(data));
