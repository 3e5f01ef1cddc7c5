use mbs_derive::Multibody;

#[derive(Multibody)]
#[mbs(spec = "tests/ui/specs/pendulum.toml", jacobians = "fast")]
pub struct Pendulum;

fn main() {}
