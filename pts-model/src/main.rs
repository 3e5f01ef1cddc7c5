//! `pts`: simulate, analyse and benchmark the PTS cabin model.

fn main() {
    eprintln!("usage: pts <simulate|equilibrium|modes|bench>");
    std::process::exit(2);
}
