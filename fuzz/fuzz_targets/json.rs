//! The tool-neutral JSON reader on arbitrary text; what it accepts must write back and read
//! back to the same database.
#![no_main]

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    let Ok(text) = std::str::from_utf8(bytes) else { return };
    if let Ok(db) = fdi_io::neutral::parse(text) {
        let json = fdi_io::neutral::to_json(&db).expect("a database read writes");
        let again = fdi_io::neutral::parse(&json).expect("what fdi writes it reads");
        assert_eq!(again.omega, db.omega);
    }
});
