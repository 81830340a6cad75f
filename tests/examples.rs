//! Every example of `rot --help`, of each subcommand's `--help` and of the
//! README runs as shown and prints what is shown.
//!
//! In `--help`, an example is a line indented by two spaces under
//! `Examples:`, followed by its expected output indented by six. In the
//! README's `rot` section, commands are the lines of the ```sh block and
//! expected output lines follow them as `# text`.

use std::path::{Path, PathBuf};
use std::process::Command;

struct Example {
    source: String,
    command: String,
    output: Vec<String>,
}

mod common;

fn rot(args: &[&str]) -> String {
    let (code, out, _) = common::rot(args, "");
    assert_eq!(code, 0, "rot {args:?} fails");
    out
}

fn subcommands() -> Vec<String> {
    let help = rot(&["--help"]);
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(str::to_owned)
        .collect()
}

fn help_examples(sub: &str) -> Vec<Example> {
    let help = rot(&[sub, "--help"]);
    let mut out: Vec<Example> = Vec::new();
    let mut inside = false;
    for l in help.lines() {
        if l.starts_with("Examples:") {
            inside = true;
        } else if inside && l.trim().is_empty() {
            inside = false;
        } else if inside {
            if let Some(cmd) = l.strip_prefix("      ") {
                out.last_mut()
                    .expect("output after a command")
                    .output
                    .push(cmd.to_owned());
            } else if let Some(cmd) = l.strip_prefix("  ") {
                out.push(Example {
                    source: format!("rot {sub} --help"),
                    command: cmd.to_owned(),
                    output: Vec::new(),
                });
            }
        }
    }
    out
}

fn readme_examples() -> Vec<Example> {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md"))
        .expect("README.md");
    let section = readme
        .split("## The `rot` tool")
        .nth(1)
        .expect("the README has a `rot` section");
    let block = section
        .split("```sh\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("a sh block");
    let mut out: Vec<Example> = Vec::new();
    for l in block.lines() {
        if let Some(o) = l.strip_prefix("# ") {
            out.last_mut()
                .expect("output after a command")
                .output
                .push(o.to_owned());
        } else if !l.trim().is_empty() {
            out.push(Example {
                source: "README.md".into(),
                command: l.to_owned(),
                output: Vec::new(),
            });
        }
    }
    out
}

/// The first input file an example names (a word with a structure-file
/// or text extension, not after `-o`) that `dir` does not hold.
fn missing_input(command: &str, dir: &Path) -> Option<String> {
    let words: Vec<&str> = command.split_whitespace().collect();
    words.iter().enumerate().find_map(|(i, w)| {
        let named = [
            ".pdb", ".cif", ".xyz", ".gz", ".txt", ".json", ".xtc", ".dcd", ".gro",
        ]
        .iter()
        .any(|e| w.ends_with(e));
        let output =
            i > 0 && (words[i - 1] == "-o" || words[i - 1] == "--output" || words[i - 1] == ">");
        (named && !output && !dir.join(w).exists()).then(|| (*w).to_owned())
    })
}

/// A directory with the input files the examples name.
fn workdir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("rot-examples-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let atom = "ATOM      1  N   ALA A   1      11.104   6.134  -6.504  1.00  0.00           N  \n\
                ATOM      2  CA  ALA A   1      11.639   6.071  -5.147  1.00  0.00           C  \n";
    std::fs::write(d.join("in.pdb"), format!("REMARK   1 EXAMPLE\n{atom}END\n")).unwrap();
    std::fs::write(
        d.join("in.cif"),
        "data_X\nloop_\n_atom_site.id\n_atom_site.Cartn_x\n_atom_site.Cartn_y\n_atom_site.Cartn_z\n\
         1 11.104 6.134 -6.504\n2 11.639 6.071 -5.147\n",
    )
    .unwrap();
    std::fs::write(
        d.join("in.xyz"),
        "2\nexample\nN 11.104 6.134 -6.504\nC 11.639 6.071 -5.147\n",
    )
    .unwrap();
    d
}

#[test]
fn every_example_runs_as_shown_and_prints_what_is_shown() {
    let mut examples = readme_examples();
    let subs = subcommands();
    assert!(subs.len() >= 4, "{subs:?}");
    for s in &subs {
        let ex = help_examples(s);
        assert!(ex.len() >= 2, "rot {s} --help has {} examples", ex.len());
        examples.extend(ex);
    }
    let dir = workdir();
    let bin = Path::new(env!("CARGO_BIN_EXE_rot")).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut failures = Vec::new();
    let mut skipped = Vec::new();
    for e in &examples {
        if let Some(f) = missing_input(&e.command, &dir) {
            skipped.push(format!("{}: `{}` (needs {f})", e.source, e.command));
            continue;
        }
        let out = Command::new("sh")
            .args(["-c", &e.command])
            .current_dir(&dir)
            .env("PATH", &path)
            .output()
            .expect("sh runs");
        let stdout = String::from_utf8_lossy(&out.stdout);
        let got: Vec<&str> = stdout.lines().collect();
        if !out.status.success() {
            failures.push(format!(
                "{}: `{}` exits {:?}: {}",
                e.source,
                e.command,
                out.status.code(),
                String::from_utf8_lossy(&out.stderr)
            ));
        } else if !e.output.is_empty() && got != e.output {
            failures.push(format!(
                "{}: `{}` prints\n{}\nnot\n{}",
                e.source,
                e.command,
                got.join("\n"),
                e.output.join("\n")
            ));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    if !skipped.is_empty() {
        eprintln!(
            "not run, their input files are not provided here:\n{}",
            skipped.join("\n")
        );
    }
    // Every README example and every example of convert, transform,
    // factorize and demo runs.
    assert!(
        !skipped.iter().any(|s| s.starts_with("README")
            || ["convert", "transform", "factorize", "demo"]
                .iter()
                .any(|c| s.starts_with(&format!("rot {c} --help")))),
        "{skipped:?}"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
