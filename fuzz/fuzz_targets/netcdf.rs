//! The Capytaine NetCDF reader (NetCDF-3 and NetCDF-4/HDF5) on arbitrary bytes: `Ok` or `Err`,
//! never a panic, an abort or an allocation beyond the reader's limits.
#![no_main]

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    if let Ok(db) = fdi_io::capytaine::parse(bytes) {
        assert!(db.omega.iter().all(|w| w.is_finite() && *w > 0.0));
    }
});
