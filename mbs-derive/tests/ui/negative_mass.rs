use mbs_derive::Multibody;

#[derive(Multibody)]
#[mbs(spec = "tests/ui/specs/negative_mass.toml")]
pub struct Pendulum;

fn main() {}
