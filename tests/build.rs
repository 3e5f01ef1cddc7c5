//! Generate the PTS model through `mbs_codegen::Builder` (the build-script path), so that the
//! integration tests compile and lint the emitted source as ordinary code.

fn main() {
    if let Err(e) = mbs_codegen::Builder::new()
        .spec("../pts-model/specs/pts2d.toml")
        .type_name("Pts2d")
        .generate()
    {
        println!("cargo::error={e}");
    }
}
