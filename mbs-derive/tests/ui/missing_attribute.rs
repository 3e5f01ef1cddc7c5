use mbs_derive::Multibody;

#[derive(Multibody)]
pub struct Pendulum;

fn main() {}
