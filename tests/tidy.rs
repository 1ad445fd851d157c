//! Tidiness of the sources, checked as a test (after rust-analyzer's `tidy.rs`): every Rust
//! module opens with a `//!` doc, no source is longer than a reader can hold outside its tests,
//! and code speaks of what it does, not of the issues that asked for it.

use std::fs;
use std::path::{Path, PathBuf};

/// The most lines a source file may have before its unit tests (a `#[cfg(test)]` module at its
/// end) or, for test-only files, none at all.
const MAX_LINES: usize = 800;

/// The folders whose `.rs` files are checked, from the workspace root.
const ROOTS: [&str; 5] = ["crates", "src", "xtask/src", "tests", "benches"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn collect(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            if path.file_name().is_some_and(|n| n == "target") {
                continue;
            }
            collect(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn sources() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for r in ROOTS {
        collect(&root().join(r), &mut files);
    }
    files.sort();
    assert!(
        files.len() > 50,
        "found only {} sources under {ROOTS:?}",
        files.len()
    );
    files
}

fn relative(p: &Path) -> String {
    p.strip_prefix(root()).unwrap_or(p).display().to_string()
}

/// Whether a file holds tests only: a `tests.rs`, or a file in a `tests/` or `benches/` folder.
fn is_test_file(p: &Path) -> bool {
    p.file_name().is_some_and(|n| n == "tests.rs")
        || p.components().any(|c| {
            let c = c.as_os_str();
            c == "tests" || c == "benches"
        })
}

/// The lines before a file's unit-test module, if it has one.
fn lines_before_tests(text: &str) -> usize {
    let lines: Vec<&str> = text.lines().collect();
    lines
        .windows(2)
        .position(|w| w[0].trim() == "#[cfg(test)]" && w[1].trim_start().starts_with("mod "))
        .unwrap_or(lines.len())
}

#[test]
fn every_module_opens_with_a_doc() {
    let missing: Vec<String> = sources()
        .iter()
        .filter(|p| {
            let text = fs::read_to_string(p).unwrap();
            let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
            !first.starts_with("//!")
        })
        .map(|p| relative(p))
        .collect();
    assert!(
        missing.is_empty(),
        "modules without a `//!` doc: {missing:?}"
    );
}

#[test]
fn no_source_is_longer_than_a_reader_can_hold() {
    let long: Vec<String> = sources()
        .iter()
        .filter(|p| !is_test_file(p))
        .filter_map(|p| {
            let n = lines_before_tests(&fs::read_to_string(p).unwrap());
            (n > MAX_LINES).then(|| format!("{} ({n} lines)", relative(p)))
        })
        .collect();
    assert!(
        long.is_empty(),
        "sources over {MAX_LINES} lines outside tests: {long:?}"
    );
}

/// Whether `line` names an issue by number ("issue 7", "Issue #12", "issues 3 and 4").
fn names_an_issue(line: &str) -> bool {
    let lower = line.to_lowercase();
    let mut rest = lower.as_str();
    while let Some(at) = rest.find("issue") {
        let after = rest[at + "issue".len()..].trim_start_matches('s');
        let after = after.trim_start().trim_start_matches('#');
        if after.starts_with(|c: char| c.is_ascii_digit()) {
            return true;
        }
        rest = &rest[at + "issue".len()..];
    }
    false
}

#[test]
fn code_names_no_issue_numbers() {
    let mut found = Vec::new();
    for p in sources() {
        if p.ends_with("tests/tidy.rs") {
            continue;
        }
        let text = fs::read_to_string(&p).unwrap();
        for (i, line) in text.lines().enumerate() {
            if names_an_issue(line) {
                found.push(format!("{}:{}: {}", relative(&p), i + 1, line.trim()));
            }
        }
    }
    assert!(found.is_empty(), "issue numbers in code: {found:#?}");
}

#[test]
fn the_issue_pattern_matches_what_it_should() {
    assert!(names_an_issue("// issue 7's floors"));
    assert!(names_an_issue("//! Issue #12 asked"));
    assert!(names_an_issue("see issues 3 and 4"));
    assert!(!names_an_issue("a known issue with NaN"));
    assert!(!names_an_issue("issued 3 rays"));
}

#[test]
fn the_test_boundary_is_found() {
    let text = "//! x\nfn a() {}\n#[cfg(test)]\nmod tests {\n}\n";
    assert_eq!(lines_before_tests(text), 2);
    assert_eq!(lines_before_tests("//! x\nfn a() {}\n"), 2);
}
