use mbs_derive::Multibody;

#[derive(Multibody)]
#[mbs(spec = "tests/ui/specs/pendulum.toml")]
pub struct Pendulum<T>(T);

fn main() {}
