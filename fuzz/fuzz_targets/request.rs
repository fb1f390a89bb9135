//! libFuzzer target: any bytes as a request document, parsed, validated and run within a small
//! work budget ([`tether_fuzz::request`]); a panic is a broken promise.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    tether_fuzz::request(data);
});
