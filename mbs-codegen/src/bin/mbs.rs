//! `mbs`: check a spec, print the generated code, or its statistics.

fn main() {
    eprintln!("usage: mbs <check|emit|stats> SPEC");
    std::process::exit(2);
}
