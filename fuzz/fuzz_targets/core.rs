//! libFuzzer target: every input is decoded into one call (or a few) of
//! hydroarm's public API by `hydroarm_fuzz::exercise`, which panics on a
//! contract violation (a non-finite `Ok`, a wrong error, a bad status).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    hydroarm_fuzz::exercise(data);
});
