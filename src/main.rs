//! The `rot` command-line tool.

fn main() {}
