use mbs_derive::Multibody;

#[derive(Multibody)]
#[mbs(spek = "tests/ui/specs/pendulum.toml")]
pub struct Pendulum;

fn main() {}
