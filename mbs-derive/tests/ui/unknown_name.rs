use mbs_derive::Multibody;

#[derive(Multibody)]
#[mbs(spec = "tests/ui/specs/unknown_name.toml")]
pub struct Pendulum;

fn main() {}
