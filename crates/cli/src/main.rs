//! The softplan command-line tool.
fn main() {}
