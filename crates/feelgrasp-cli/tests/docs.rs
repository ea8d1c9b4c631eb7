//! The documentation against the binary: no unresolved merges, and every
//! command the docs show in a code block is one the binary knows.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository's root, two folders above this crate.
fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .expect("the crate lies two folders below the repository root")
        .to_path_buf()
}

/// README.md and every file under docs/.
fn doc_files() -> Vec<PathBuf> {
    let root = repo_root();
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("docs/ exists")
        .map(|entry| entry.expect("a readable docs/ entry").path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

#[test]
fn no_document_holds_merge_markers() {
    let mut found = Vec::new();
    for file in doc_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for (number, line) in text.lines().enumerate() {
            if line.starts_with("<<<<<<< ") || line.starts_with(">>>>>>> ") || line == "=======" {
                found.push(format!("{}:{}: {line}", file.display(), number + 1));
            }
        }
    }
    assert!(found.is_empty(), "unresolved merges:\n{}", found.join("\n"));
}

#[test]
fn no_section_heading_is_repeated_within_a_document() {
    for file in doc_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        let mut in_code = false;
        let mut seen = std::collections::HashSet::new();
        for line in text.lines() {
            if line.starts_with("```") {
                in_code = !in_code;
                continue;
            }
            if !in_code && line.starts_with("## ") {
                assert!(
                    seen.insert(line.to_string()),
                    "{}: the section {line:?} appears twice",
                    file.display()
                );
            }
        }
    }
}

/// The subcommands that documentation code blocks run as `feelgrasp NAME ...`.
fn documented_subcommands() -> Vec<(PathBuf, String)> {
    let mut found = Vec::new();
    for file in doc_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        let mut in_code = false;
        for line in text.lines() {
            if line.starts_with("```") {
                in_code = !in_code;
                continue;
            }
            let mut words = line.split_whitespace();
            if in_code && words.next() == Some("feelgrasp") {
                if let Some(sub) = words.next() {
                    if sub.chars().all(|c| c.is_ascii_lowercase() || c == '-') {
                        found.push((file.clone(), sub.to_string()));
                    }
                }
            }
        }
    }
    found
}

#[test]
fn every_documented_subcommand_exists() {
    let subcommands = documented_subcommands();
    assert!(
        subcommands.iter().any(|(_, sub)| sub == "quality"),
        "the reader of the docs found no `feelgrasp quality` line: is it broken?"
    );
    for (file, sub) in subcommands {
        let status = Command::new(env!("CARGO_BIN_EXE_feelgrasp"))
            .args([sub.as_str(), "--help"])
            .output()
            .unwrap()
            .status;
        assert!(
            status.success(),
            "{} shows `feelgrasp {sub}`, which the binary does not know",
            file.display()
        );
    }
}
