//! Generate the PTS model through `mbs_codegen::Builder` (the build-script path), so that the
//! integration tests compile and lint the emitted source as ordinary code.

/// Every spec file in the repository, generated for `tests/generated_vs_generic.rs` as
/// `agree_<stem>.rs` with type `Agree<Stem>`.
const AGREEMENT_SPECS: [(&str, &str); 16] = [
    ("../pts-model/specs/pts2d.toml", "Pts2d"),
    ("specs/pts2d_frames.toml", "Pts2dFrames"),
    ("specs/double_pendulum.toml", "DoublePendulum"),
    ("specs/slider_crank.toml", "SliderCrank"),
    (
        "specs/spatial_double_pendulum.toml",
        "SpatialDoublePendulum",
    ),
    ("specs/spring_mass.toml", "SpringMass"),
    ("specs/spatial_bushings.toml", "SpatialBushings"),
    ("specs/distance_pendulum.toml", "DistancePendulum"),
    ("specs/spatial_joints.toml", "SpatialJoints"),
    ("specs/force_laws.toml", "ForceLaws"),
    ("specs/prescribed_motion.toml", "PrescribedMotion"),
    ("specs/periodic_rail.toml", "PeriodicRail"),
    ("specs/driven_slider_crank.toml", "DrivenSliderCrank"),
    ("specs/driven_guides.toml", "DrivenGuides"),
    (
        "specs/input_driven_slider_crank.toml",
        "InputDrivenSliderCrank",
    ),
    ("specs/combined_features.toml", "CombinedFeatures"),
];

fn main() {
    for (spec, name) in AGREEMENT_SPECS {
        let stem = std::path::Path::new(spec)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("spec");
        if let Err(e) = mbs_codegen::Builder::new()
            .spec(spec)
            .type_name(&format!("Agree{name}"))
            .file_name(&format!("agree_{stem}.rs"))
            .generate()
        {
            println!("cargo::error={e}");
        }
    }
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
