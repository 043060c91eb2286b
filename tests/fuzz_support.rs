//! What the fuzz targets (`fuzz_*.rs`, docs/FUZZING.md) share: the case count; a
//! structure-aware mutator over a parsed document tree (a scene, a preset, an episode
//! record) that deletes fields, swaps numbers for NaN, infinities, huge or negative ones,
//! swaps values for strings or empty containers and lengthens arrays; damage to the text
//! it serialises to; a watchdog for hangs; and a tally of the branches reached.

use std::io::Write;

use proptest::prelude::*;
use proptest::test_runner::Config;
use toml::Value;

/// The environment variable that sets every fuzz target's case count (for the
/// million-case runs: `HEROIC_FUZZ_CASES=1000000`).
pub const CASES_VAR: &str = "HEROIC_FUZZ_CASES";

/// The proptest configuration of one fuzz property: `ci_cases` cases on an ordinary
/// `cargo test`, or `HEROIC_FUZZ_CASES / cost` (at least one) when the variable is set; a
/// property whose case builds a world or steps a mission has a `cost` above 1. Failures
/// are not persisted to files: a failure found becomes a `regression_*.rs` test.
pub fn config(ci_cases: u32, cost: u32) -> Config {
    let cases = std::env::var(CASES_VAR)
        .ok()
        .and_then(|v| v.trim().parse::<u32>().ok())
        .map_or(ci_cases, |n| (n / cost.max(1)).max(1));
    Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    }
}

/// Numbers a hand-edited file could hold that a parser must survive.
pub const ODD_NUMBERS: &[f64] = &[
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e39,
    -1e39,
    3.4e38,
    -3.4e38,
    1e30,
    1e9,
    -1.0,
    -0.0,
    0.0,
    1e-45,
    0.5,
    2.0,
    1e300,
];

/// Integers likewise.
pub const ODD_INTEGERS: &[i64] = &[
    -1,
    0,
    1,
    2,
    255,
    65_536,
    4_294_967_295,
    4_294_967_296,
    i64::MAX,
    i64::MIN,
];

/// One edit of a document tree, applied at the node [`Edit::at`] selects.
#[derive(Clone, Debug)]
pub enum Change {
    /// The node is removed from its table or array (the root is emptied).
    Delete,
    /// The node becomes one of [`ODD_NUMBERS`].
    Float(usize),
    /// The node becomes one of [`ODD_INTEGERS`].
    Integer(usize),
    /// The node becomes a string.
    Text(String),
    /// The node becomes a boolean.
    Bool(bool),
    /// The node becomes an empty array.
    EmptyArray,
    /// The node becomes an empty table.
    EmptyTable,
    /// An array is lengthened to this many elements by repeating its own; another node
    /// becomes an array of this many copies of itself.
    Lengthen(usize),
    /// A table gains an unknown key.
    ExtraKey(String),
}

/// A [`Change`] at node number `at` of the tree in pre-order (taken modulo the node
/// count, so any number selects a node).
#[derive(Clone, Debug)]
pub struct Edit {
    /// The node, modulo the node count.
    pub at: usize,
    /// What happens to it.
    pub change: Change,
}

/// Any change, arrays lengthened to at most `max_len` elements.
pub fn change(max_len: usize) -> impl Strategy<Value = Change> {
    prop_oneof![
        3 => Just(Change::Delete),
        4 => (0..ODD_NUMBERS.len()).prop_map(Change::Float),
        2 => (0..ODD_INTEGERS.len()).prop_map(Change::Integer),
        2 => any::<String>().prop_map(Change::Text),
        1 => any::<bool>().prop_map(Change::Bool),
        1 => Just(Change::EmptyArray),
        1 => Just(Change::EmptyTable),
        1 => (0..=max_len).prop_map(Change::Lengthen),
        1 => "[a-z_]{1,12}".prop_map(Change::ExtraKey),
    ]
}

/// One to `max_edits` edits.
pub fn edits(max_edits: usize, max_len: usize) -> impl Strategy<Value = Vec<Edit>> {
    proptest::collection::vec(
        (any::<usize>(), change(max_len)).prop_map(|(at, change)| Edit { at, change }),
        1..=max_edits,
    )
}

/// How many nodes the tree has (the root counted).
pub fn node_count(v: &Value) -> usize {
    1 + match v {
        Value::Array(a) => a.iter().map(node_count).sum(),
        Value::Table(t) => t.values().map(node_count).sum(),
        _ => 0,
    }
}

/// Applies the edits in order.
pub fn apply(root: &mut Value, edits: &[Edit]) {
    for edit in edits {
        let target = edit.at % node_count(root);
        let mut counter = 0;
        visit(root, target, &mut counter, &edit.change);
    }
}

fn visit(v: &mut Value, target: usize, counter: &mut usize, change: &Change) -> bool {
    if *counter == target {
        change_node(v, change);
        return true;
    }
    *counter += 1;
    let deleting = matches!(change, Change::Delete);
    match v {
        Value::Array(a) => {
            for i in 0..a.len() {
                if deleting && *counter == target {
                    a.remove(i);
                    return true;
                }
                if a.get_mut(i)
                    .is_some_and(|x| visit(x, target, counter, change))
                {
                    return true;
                }
            }
        }
        Value::Table(t) => {
            let keys: Vec<String> = t.keys().cloned().collect();
            for k in keys {
                if deleting && *counter == target {
                    t.remove(&k);
                    return true;
                }
                if t.get_mut(&k)
                    .is_some_and(|x| visit(x, target, counter, change))
                {
                    return true;
                }
            }
        }
        _ => {}
    }
    false
}

fn change_node(v: &mut Value, change: &Change) {
    let old: &Value = v;
    let new = match change {
        Change::Delete => match old {
            Value::Array(_) => Value::Array(Vec::new()),
            _ => Value::Table(toml::Table::new()),
        },
        Change::Float(i) => Value::Float(ODD_NUMBERS.get(*i).copied().unwrap_or(f64::NAN)),
        Change::Integer(i) => Value::Integer(ODD_INTEGERS.get(*i).copied().unwrap_or(-1)),
        Change::Text(s) => Value::String(s.clone()),
        Change::Bool(b) => Value::Boolean(*b),
        Change::EmptyArray => Value::Array(Vec::new()),
        Change::EmptyTable => Value::Table(toml::Table::new()),
        Change::Lengthen(n) => match old {
            Value::Array(a) if !a.is_empty() => {
                let mut out = Vec::with_capacity(*n);
                while out.len() < *n {
                    out.extend(a.iter().take(*n - out.len()).cloned());
                }
                Value::Array(out)
            }
            other => Value::Array(vec![other.clone(); *n]),
        },
        Change::ExtraKey(k) => match old {
            Value::Table(t) => {
                let mut t = t.clone();
                t.insert(k.clone(), Value::Integer(1));
                Value::Table(t)
            }
            other => other.clone(),
        },
    };
    *v = new;
}

/// The tree as JSON text (NaN and the infinities become `null`, as serde_json writes
/// them), or `None` where it has no JSON form.
pub fn to_json(v: &Value) -> Option<String> {
    serde_json::to_string(v).ok()
}

/// The tree as TOML text (NaN and the infinities as TOML's `nan` and `inf`), or `None`
/// where it has no TOML form (a root that is not a table).
pub fn to_toml(v: &Value) -> Option<String> {
    toml::to_string(v).ok()
}

/// Text damage after serialising: cut at a byte (moved back to a character boundary)
/// and a token spliced in at a byte.
#[derive(Clone, Debug)]
pub struct Damage {
    /// Where to cut, as a fraction of the length in 1/65536ths; `None` keeps it whole.
    pub cut: Option<u16>,
    /// A token and where to splice it, likewise.
    pub splice: Option<(u16, &'static str)>,
}

/// Tokens that break JSON or TOML text, or make it hold what the format forbids.
pub const TOKENS: &[&str] = &[
    "NaN",
    "nan",
    "-inf",
    "Infinity",
    "1e999",
    "-1e999",
    "\"",
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "=",
    "\n[[entities]]\n",
    "\u{0}",
    "\u{feff}",
    "é",
    "99999999999999999999999",
];

/// Damage or none.
pub fn damage() -> impl Strategy<Value = Damage> {
    (
        proptest::option::weighted(0.3, any::<u16>()),
        proptest::option::weighted(0.3, (any::<u16>(), proptest::sample::select(TOKENS))),
    )
        .prop_map(|(cut, splice)| Damage { cut, splice })
}

/// The text with the damage done.
pub fn damaged(text: &str, damage: &Damage) -> String {
    let at = |frac: u16| {
        let mut i = (text.len() as u64 * u64::from(frac) / 65_536) as usize;
        while !text.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    let mut out = match damage.splice {
        Some((frac, token)) => {
            let i = at(frac);
            format!("{}{token}{}", &text[..i], &text[i..])
        }
        None => text.to_string(),
    };
    if let Some(frac) = damage.cut {
        let mut i = (out.len() as u64 * u64::from(frac) / 65_536) as usize;
        while !out.is_char_boundary(i) {
            i -= 1;
        }
        out.truncate(i);
    }
    out
}

/// The environment variable that sets how long one watched case may run, seconds.
pub const CASE_LIMIT_VAR: &str = "HEROIC_FUZZ_CASE_LIMIT_S";

/// The case being watched: when it started and what it is.
static WATCHED: std::sync::Mutex<Option<(std::time::Instant, String)>> =
    std::sync::Mutex::new(None);

/// Runs `body` under a watchdog: a case still running after `HEROIC_FUZZ_CASE_LIMIT_S`
/// seconds (60 unless set) is a hang, and ends the process with `input` printed (a hang
/// cannot be caught and shrunk like a panic). One watchdog thread serves every case.
pub fn watched<T>(input: impl FnOnce() -> String, body: impl FnOnce() -> T) -> T {
    static THREAD: std::sync::OnceLock<()> = std::sync::OnceLock::new();
    THREAD.get_or_init(|| {
        let limit_s = std::env::var(CASE_LIMIT_VAR)
            .ok()
            .and_then(|v| v.trim().parse::<f64>().ok())
            .unwrap_or(60.0);
        std::thread::spawn(move || loop {
            std::thread::sleep(std::time::Duration::from_millis(250));
            let watched = WATCHED
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            if let Some((started, input)) = watched.as_ref() {
                if started.elapsed().as_secs_f64() > limit_s {
                    // Past the test harness's capture, which would drop it at the exit.
                    let _ = writeln!(
                        std::io::stderr(),
                        "fuzz watchdog: a case ran over {limit_s} s on input:\n{input}"
                    );
                    std::process::exit(124);
                }
            }
        });
    });
    let set = |v| {
        *WATCHED
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner) = v
    };
    set(Some((std::time::Instant::now(), input())));
    let out = body();
    set(None);
    out
}

/// Counts an outcome of a property (`"loaded"`, `"refused"`, ...). With
/// `HEROIC_FUZZ_TALLY` set, the counts so far are printed at every power of two of any one
/// of them, so a long run shows how often each branch was reached.
pub fn tally(outcome: &'static str) {
    static COUNTS: std::sync::Mutex<std::collections::BTreeMap<&'static str, u64>> =
        std::sync::Mutex::new(std::collections::BTreeMap::new());
    static SHOW: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    if !*SHOW.get_or_init(|| std::env::var_os("HEROIC_FUZZ_TALLY").is_some()) {
        return;
    }
    let mut counts = COUNTS
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let n = counts.entry(outcome).or_insert(0);
    *n += 1;
    if n.is_power_of_two() {
        let _ = writeln!(std::io::stderr(), "fuzz tally: {counts:?}");
    }
}
