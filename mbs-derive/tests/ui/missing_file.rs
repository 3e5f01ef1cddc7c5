use mbs_derive::Multibody;

#[derive(Multibody)]
#[mbs(spec = "tests/ui/specs/does_not_exist.toml")]
pub struct Pendulum;

fn main() {}
