//! The documentation holds: every relative link in the README,
//! ARCHITECTURE.md and `docs/` resolves to a file in the repository, and the
//! command-line reference (`docs/cli.md`) carries each command's `--help`
//! exactly as the program prints it. `UPDATE_DOCS=1 cargo test --test docs`
//! rewrites the `--help` blocks after a flag changes.

#![allow(clippy::unwrap_used, reason = "tests")]

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The Markdown files whose links are checked.
fn documents() -> Vec<PathBuf> {
    let mut out = vec![root().join("README.md"), root().join("ARCHITECTURE.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    out.extend(docs);
    out
}

/// The targets of the inline links `[text](target)` in `markdown`.
fn links(markdown: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = markdown;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        if let Some(end) = rest.find(')') {
            out.push(rest[..end].to_owned());
        }
    }
    out
}

/// The relative links of `markdown` (a file in `dir`) that name no file or
/// folder: web addresses and in-page anchors are left alone, an anchor after
/// a path is dropped.
fn broken_links(markdown: &str, dir: &Path) -> Vec<String> {
    links(markdown)
        .into_iter()
        .filter(|l| !l.starts_with("http://") && !l.starts_with("https://") && !l.starts_with('#'))
        .filter(|l| {
            let path = l.split('#').next().unwrap_or("");
            !dir.join(path).exists()
        })
        .collect()
}

#[test]
fn every_relative_link_resolves() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).unwrap();
        checked += links(&text).len();
        for l in broken_links(&text, doc.parent().unwrap()) {
            broken.push(format!("{}: {l}", doc.display()));
        }
    }
    assert!(checked > 20, "only {checked} links found");
    assert_eq!(broken, Vec::<String>::new());
}

#[test]
fn a_broken_link_is_found() {
    let dir = root().join("docs");
    let text = "[ok](../README.md) [web](https://example.org) [here](#x) \
                [anchor](cli.md#overview) [gone](missing.md) [up](../nope/x.rs)";
    assert_eq!(broken_links(text, &dir), vec!["missing.md", "../nope/x.rs"]);
}

/// `casimir ARGS --help`, as the program prints it.
fn help(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_casimir"))
        .args(args)
        .arg("--help")
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    assert!(out.status.success(), "{args:?} --help failed");
    String::from_utf8(out.stdout).unwrap()
}

/// The subcommands `casimir --help` lists.
fn subcommands() -> Vec<String> {
    let top = help(&[]);
    top.split("Commands:")
        .nth(1)
        .unwrap()
        .split("Options:")
        .next()
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|w| *w != "help")
        .map(str::to_owned)
        .collect()
}

/// The block of `doc` between `<!-- help:NAME -->` and `<!-- /help -->`:
/// its ```` ```text ```` fence's contents, or `None`.
fn help_block<'a>(doc: &'a str, name: &str) -> Option<&'a str> {
    let start = doc.find(&format!("<!-- help:{name} -->\n```text\n"))?;
    let body = &doc[start..];
    let body = &body[body.find("```text\n")? + 8..];
    body.split("```\n<!-- /help -->").next()
}

#[test]
fn the_cli_reference_holds_every_commands_help() {
    let path = root().join("docs/cli.md");
    let mut doc = std::fs::read_to_string(&path).unwrap();
    let names: Vec<String> = std::iter::once("casimir".to_owned())
        .chain(subcommands())
        .collect();
    assert!(names.len() >= 7, "{names:?}");
    let update = std::env::var_os("UPDATE_DOCS").is_some();
    let mut stale = Vec::new();
    for name in &names {
        let args: Vec<&str> = if name == "casimir" {
            Vec::new()
        } else {
            vec![name.as_str()]
        };
        let printed = help(&args);
        match help_block(&doc, name) {
            Some(block) if block == printed => {}
            Some(block) if update => {
                doc = doc.replacen(block, &printed, 1);
            }
            None if update => {
                doc.push_str(&format!(
                    "\n### `{}`\n\n<!-- help:{name} -->\n```text\n{printed}```\n<!-- /help -->\n",
                    if name == "casimir" {
                        "casimir".to_owned()
                    } else {
                        format!("casimir {name}")
                    }
                ));
            }
            _ => stale.push(name.clone()),
        }
    }
    if update {
        std::fs::write(&path, doc).unwrap();
    }
    assert_eq!(
        stale,
        Vec::<String>::new(),
        "docs/cli.md's --help blocks are stale or missing; run UPDATE_DOCS=1 cargo test --test docs"
    );
}

#[test]
fn a_stale_help_block_is_found() {
    let doc = "<!-- help:fate -->\n```text\nUsage: casimir fate\n```\n<!-- /help -->\n";
    assert_eq!(help_block(doc, "fate"), Some("Usage: casimir fate\n"));
    assert_eq!(help_block(doc, "simulate"), None);
    let printed = help(&["fate"]);
    assert_ne!(help_block(doc, "fate"), Some(printed.as_str()));
}
