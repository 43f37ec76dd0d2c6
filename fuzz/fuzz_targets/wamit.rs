//! The WAMIT `.1` reader, and the `.out` and `.cfg` parsers, on arbitrary text.
#![no_main]

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    let text = String::from_utf8_lossy(bytes);
    for iperout in [None, Some(2)] {
        let options = fdi_io::wamit::WamitOptions { iperout, ..Default::default() };
        if let Ok(db) = fdi_io::wamit::parse(&text, &options) {
            assert!(db.omega.windows(2).all(|w| w[0] < w[1]));
        }
    }
    let _ = fdi_io::wamit::parse_out(&text);
    let _ = fdi_io::wamit::parse_cfg(&text);
});
