use mbs_derive::Multibody;

#[derive(Multibody)]
#[mbs(spec = "tests/ui/specs/syntax_error.toml")]
pub struct Pendulum;

fn main() {}
