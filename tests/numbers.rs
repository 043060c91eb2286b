//! `docs/NUMBERS.md` checked against the code, so the table cannot drift from it.
//!
//! Every table row whose first cell is a name in backticks is checked; its second cell is
//! the value, in backticks. A name is one of:
//!
//! - `NAME`: a `const NAME: TYPE = VALUE;` (any visibility) defined exactly once in
//!   `robot/src`, `engine/src` and `console/src` together, wherever it lives;
//! - `module::NAME`: the same, among the files with `module` as a folder or file name on
//!   their path (for short names several modules use, such as `grid::CELL_M`);
//! - `Type::field`: the value `impl Default for Type` gives `field`;
//! - `tier.toml:key`: the value of `key = ...` in the scene preset `scenes/tier.toml`.
//!
//! Values compare as numbers where both sides parse as one (`1`, `1.0` and `1.0e0` agree;
//! `_` separators and type suffixes are dropped), element by element inside `(...)` and
//! `[...]`, and as text without whitespace otherwise (`std::f32::consts::` may be left out
//! of the table's text).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

/// The sources searched for constants and `Default` impls, from the workspace root.
const SOURCE_DIRS: [&str; 3] = ["robot/src", "engine/src", "console/src"];

/// Files every one of whose constants must have a row: the paper's constants and the
/// agent's tuning (the rule in ARCHITECTURE.md, "Where a new rule goes").
const FULLY_LISTED: [&str; 2] = ["robot/src/paper.rs", "robot/src/agent/tuning.rs"];

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ sits in the workspace root")
        .to_path_buf()
}

/// One source file: its path from the workspace root and its text.
struct Source {
    path: String,
    text: String,
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("reading {}: {e}", dir.display()))
        .map(|entry| entry.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|ext| ext == "rs") {
            out.push(path);
        }
    }
}

fn sources() -> Vec<Source> {
    let root = workspace_root();
    let mut files = Vec::new();
    for dir in SOURCE_DIRS {
        rust_files(&root.join(dir), &mut files);
    }
    files
        .into_iter()
        .map(|path| Source {
            text: fs::read_to_string(&path).unwrap(),
            path: path
                .strip_prefix(&root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/"),
        })
        .collect()
}

/// A `const` definition found in the sources.
#[derive(Debug)]
struct ConstDef {
    name: String,
    value: String,
    path: String,
}

/// The text of `source` with line comments blanked, so doc comments that show a
/// `const` are not read as one.
fn without_line_comments(text: &str) -> String {
    text.lines()
        .map(|line| {
            if line.trim_start().starts_with("//") {
                ""
            } else {
                line
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every `const NAME: TYPE = VALUE;` in `text`.
fn const_defs(source: &Source) -> Vec<ConstDef> {
    let text = without_line_comments(&source.text);
    let mut defs = Vec::new();
    let mut rest = text.as_str();
    while let Some(at) = rest.find("const ") {
        let before = rest[..at].chars().next_back();
        let after = &rest[at + "const ".len()..];
        rest = after;
        if before.is_some_and(|c| !(c.is_whitespace() || c == ')')) {
            continue; // part of a longer word
        }
        let name: String = after
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        let tail = after[name.len()..].trim_start();
        if name.is_empty() || !tail.starts_with(':') {
            continue; // `const fn`, `const {` and the like
        }
        let Some(value) = value_after_type(&tail[1..]) else {
            continue; // an associated constant without a value
        };
        defs.push(ConstDef {
            name,
            value,
            path: source.path.clone(),
        });
    }
    defs
}

/// The value in `TYPE = VALUE;`: from the first `=` outside brackets to the next `;`
/// outside brackets (a type or a value may hold one: `[f32; 3]`). `None` where a `;`
/// comes first.
fn value_after_type(text: &str) -> Option<String> {
    let mut depth = 0i32;
    let mut start = None;
    for (i, c) in text.char_indices() {
        match c {
            '(' | '[' | '{' => depth += 1,
            ')' | ']' | '}' => depth -= 1,
            '=' if depth == 0 && start.is_none() => start = Some(i + 1),
            ';' if depth == 0 => return start.map(|s| text[s..i].trim().to_string()),
            _ => {}
        }
    }
    None
}

/// Whether `path` has `module` as a folder or as a file name without `.rs`.
fn path_has_module(path: &str, module: &str) -> bool {
    path.split('/')
        .any(|part| part == module || part.strip_suffix(".rs") == Some(module))
}

/// The body of `impl Default for ty { ... }`, exactly one in the sources.
fn default_impl(sources: &[Source], ty: &str) -> Result<String, String> {
    let header = format!("impl Default for {ty} {{");
    let mut found = Vec::new();
    for source in sources {
        let text = without_line_comments(&source.text);
        let mut rest = text.as_str();
        while let Some(at) = rest.find(&header) {
            let body = &rest[at + header.len()..];
            let mut depth = 1usize;
            let mut end = body.len();
            for (i, c) in body.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            end = i;
                            break;
                        }
                    }
                    _ => {}
                }
            }
            found.push(body[..end].to_string());
            rest = &body[end..];
        }
    }
    match found.len() {
        1 => Ok(found.remove(0)),
        n => Err(format!("`impl Default for {ty}` is defined {n} times")),
    }
}

/// The value of `field: VALUE,` in a `Default` body.
fn default_field(body: &str, ty: &str, field: &str) -> Result<String, String> {
    let prefix = format!("{field}:");
    let values: Vec<&str> = body
        .lines()
        .map(str::trim)
        .filter_map(|line| line.strip_prefix(&prefix))
        .map(|value| value.trim().trim_end_matches(',').trim())
        .collect();
    match values.as_slice() {
        [value] => Ok((*value).to_string()),
        _ => Err(format!(
            "`impl Default for {ty}` sets `{field}` {} times (one line each expected)",
            values.len()
        )),
    }
}

/// The value of `key = VALUE` in a scene preset, exactly once in the file.
fn preset_value(file: &str, key: &str) -> Result<String, String> {
    let path = workspace_root().join("scenes").join(file);
    let text = fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let values: Vec<String> = text
        .lines()
        .filter_map(|line| {
            let (k, v) = line.split_once('=')?;
            (k.trim() == key).then(|| {
                let v = v.split('#').next().unwrap_or_default();
                v.trim().to_string()
            })
        })
        .collect();
    match values.as_slice() {
        [value] => Ok(value.clone()),
        _ => Err(format!("scenes/{file} sets `{key}` {} times", values.len())),
    }
}

/// A row of the tables: the name and the value the table gives.
#[derive(Debug)]
struct Row {
    name: String,
    value: String,
}

/// The backticked text of a table cell, if the whole cell is one code span.
fn code_span(cell: &str) -> Option<&str> {
    cell.trim().strip_prefix('`')?.strip_suffix('`')
}

fn table_rows(markdown: &str) -> Vec<Row> {
    markdown
        .lines()
        .filter(|line| line.trim_start().starts_with('|'))
        .filter_map(|line| {
            let cells: Vec<&str> = line.trim().trim_matches('|').split('|').collect();
            let name = code_span(cells.first()?)?;
            let value = code_span(cells.get(1)?)
                .unwrap_or_else(|| panic!("docs/NUMBERS.md, row `{name}`: value not in backticks"));
            Some(Row {
                name: name.to_string(),
                value: value.to_string(),
            })
        })
        .collect()
}

fn normalized(value: &str) -> String {
    let mut text: String = value.chars().filter(|c| !c.is_whitespace()).collect();
    for prefix in ["std::f32::consts::", "std::f64::consts::"] {
        text = text.replace(prefix, "");
    }
    text.replace(",]", "]").replace(",)", ")")
}

fn as_number(value: &str) -> Option<f64> {
    let plain = value.replace('_', "");
    let digits = ["f32", "f64", "usize", "u64", "u32", "u8", "i64", "i32"]
        .iter()
        .find_map(|suffix| plain.strip_suffix(suffix))
        .unwrap_or(&plain);
    digits.parse().ok()
}

/// The items of a flat `(a, b)` or `[a, b]`, if `value` is one.
fn items(value: &str) -> Option<(char, Vec<&str>)> {
    let open = value.chars().next()?;
    let close = match open {
        '(' => ')',
        '[' => ']',
        _ => return None,
    };
    let inner = value.strip_prefix(open)?.strip_suffix(close)?;
    if inner.contains(['(', ')', '[', ']']) {
        return None;
    }
    Some((open, inner.split(',').collect()))
}

fn same_value(table: &str, code: &str) -> bool {
    let (table, code) = (normalized(table), normalized(code));
    if table == code {
        return true;
    }
    if let (Some(a), Some(b)) = (as_number(&table), as_number(&code)) {
        return a == b;
    }
    match (items(&table), items(&code)) {
        (Some((a_open, a)), Some((b_open, b))) => {
            a_open == b_open
                && a.len() == b.len()
                && a.iter().zip(&b).all(|(x, y)| same_value(x, y))
        }
        _ => false,
    }
}

/// The value the code gives `name`, or why it cannot be read.
fn code_value(name: &str, sources: &[Source], defs: &[ConstDef]) -> Result<String, String> {
    if let Some((file, key)) = name.split_once(".toml:") {
        return preset_value(&format!("{file}.toml"), key);
    }
    let (scope, item) = match name.rsplit_once("::") {
        Some((scope, item)) => (Some(scope), item),
        None => (None, name),
    };
    if let Some(ty) = scope.filter(|s| s.starts_with(|c: char| c.is_ascii_uppercase())) {
        return default_field(&default_impl(sources, ty)?, ty, item);
    }
    let found: Vec<&ConstDef> = defs
        .iter()
        .filter(|d| d.name == item && scope.is_none_or(|m| path_has_module(&d.path, m)))
        .collect();
    match found.as_slice() {
        [def] => Ok(def.value.clone()),
        [] => Err("no such constant".to_string()),
        many => Err(format!(
            "defined {} times: {}",
            many.len(),
            many.iter()
                .map(|d| d.path.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )),
    }
}

fn numbers_md() -> String {
    fs::read_to_string(workspace_root().join("docs/NUMBERS.md")).unwrap()
}

#[test]
fn every_row_of_docs_numbers_has_the_value_the_code_has() {
    let sources = sources();
    let defs: Vec<ConstDef> = sources.iter().flat_map(const_defs).collect();
    let rows = table_rows(&numbers_md());
    assert!(
        rows.len() >= 60,
        "only {} rows read from docs/NUMBERS.md",
        rows.len()
    );
    let mut problems = Vec::new();
    let mut seen = BTreeSet::new();
    for row in &rows {
        if !seen.insert(row.name.as_str()) {
            problems.push(format!("`{}`: listed twice", row.name));
        }
        match code_value(&row.name, &sources, &defs) {
            Ok(code) if same_value(&row.value, &code) => {}
            Ok(code) => problems.push(format!(
                "`{}`: docs/NUMBERS.md says `{}`, the code says `{code}`",
                row.name, row.value
            )),
            Err(why) => problems.push(format!("`{}`: {why}", row.name)),
        }
    }
    assert!(
        problems.is_empty(),
        "docs/NUMBERS.md disagrees with the code:\n  {}",
        problems.join("\n  ")
    );
}

#[test]
fn every_paper_and_tuning_constant_has_a_row() {
    let rows = table_rows(&numbers_md());
    let listed: BTreeSet<&str> = rows
        .iter()
        .map(|row| row.name.rsplit("::").next().unwrap_or(&row.name))
        .collect();
    let sources = sources();
    let missing: Vec<String> = sources
        .iter()
        .filter(|s| FULLY_LISTED.contains(&s.path.as_str()))
        .flat_map(const_defs)
        .filter(|def| !listed.contains(def.name.as_str()))
        .map(|def| format!("{} ({})", def.name, def.path))
        .collect();
    assert!(
        missing.is_empty(),
        "constants without a row in docs/NUMBERS.md: {}",
        missing.join(", ")
    );
    assert!(
        sources.iter().any(|s| s.path == FULLY_LISTED[0]),
        "robot/src/paper.rs not found"
    );
}

#[test]
fn the_checker_reads_values_as_the_table_means_them() {
    assert!(same_value("10", "10.0"));
    assert!(same_value("40000", "40_000"));
    assert!(same_value("(-10, 4)", "(-10.0, 4.0)"));
    assert!(same_value(
        "[PI, FRAC_PI_2]",
        "[\n    std::f32::consts::PI,\n    std::f32::consts::FRAC_PI_2,\n]"
    ));
    assert!(!same_value("10", "10.5"));
    assert!(!same_value("(12, 9)", "(12, 8)"));
    let source = Source {
        path: "robot/src/agent/tuning.rs".to_string(),
        text: "/// const FAKE: f32 = 1.0;\npub(crate) const A_M: f32 = 2.0;\nconst B: [f32; 2] = [1.0, 2.0];\nconst fn f() {}\n".to_string(),
    };
    let defs = const_defs(&source);
    let found: Vec<(&str, &str)> = defs
        .iter()
        .map(|d| (d.name.as_str(), d.value.as_str()))
        .collect();
    assert_eq!(found, [("A_M", "2.0"), ("B", "[1.0, 2.0]")]);
    assert!(path_has_module(
        "engine/src/world/fast/occluders.rs",
        "occluders"
    ));
    assert!(path_has_module(
        "engine/src/perception/lite/detector.rs",
        "lite"
    ));
    assert!(!path_has_module(
        "engine/src/perception/lite.rs",
        "perception/lite"
    ));
}
