//! The reference values the statistics are tested against: `reference.json`, a verbatim
//! copy of `shared/spec/stats-reference.json` (computed independently of the project),
//! kept beside the code so that a clean clone without `shared/` tests the same numbers.

use serde_json::Value;

/// The reference file, parsed.
fn reference() -> Value {
    serde_json::from_str(include_str!("reference.json")).expect("reference.json parses")
}

/// The cases of one section: the array itself, or its `cases` field.
pub(crate) fn cases(section: &str) -> Vec<Value> {
    let root = reference();
    let entry = root.get(section).unwrap_or(&Value::Null);
    let list = entry.get("cases").unwrap_or(entry);
    let list = list.as_array().cloned().unwrap_or_default();
    assert!(
        !list.is_empty(),
        "reference section '{section}' has no cases"
    );
    list
}

/// A number field of a case.
pub(crate) fn num(case: &Value, field: &str) -> f64 {
    let value = case.get(field).and_then(Value::as_f64);
    value.unwrap_or_else(|| panic!("reference case {case} has no number '{field}'"))
}

/// A number-array field of a case.
pub(crate) fn nums(case: &Value, field: &str) -> Vec<f64> {
    let list = case.get(field).and_then(Value::as_array);
    let list = list.unwrap_or_else(|| panic!("reference case {case} has no list '{field}'"));
    list.iter().filter_map(Value::as_f64).collect()
}

/// `got` within `rel` of `want`, relative; a zero `want` must be met within 1e-15.
pub(crate) fn close(got: f64, want: f64, rel: f64) -> bool {
    let tolerance = if want == 0.0 { 1e-15 } else { rel * want.abs() };
    (got - want).abs() <= tolerance
}

/// The copy is the shared file byte for byte, where a checkout has `shared/` beside it.
#[test]
fn reference_copy_is_current() {
    let shared = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/spec/stats-reference.json"
    );
    match std::fs::read_to_string(shared) {
        Ok(text) => assert_eq!(text, include_str!("reference.json"), "copy {shared} again"),
        Err(_) => eprintln!("{shared} not found: the in-repo copy stands alone"),
    }
}
