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
    // The same model with its residual Jacobians computed column by column from the emitted
    // residual tangent, to cross-check the two ways of emitting them.
    if let Err(e) = mbs_codegen::Builder::new()
        .spec("../pts-model/specs/pts2d.toml")
        .type_name("Pts2dByTangents")
        .file_name("pts2d_by_tangents.rs")
        .jacobian_mode(mbs_codegen::JacobianMode::ByTangents)
        .generate()
    {
        println!("cargo::error={e}");
    }
}
