//! The scaling family: specs of N-link systems, generated programmatically as TOML text in the
//! format of `mbs-spec/SPEC.md`.
//!
//! - [`Family::PlanarChain`]: a planar pendulum of N uniform rods hinged end to end (about +y),
//!   hanging from the world origin. `f^b = f = N`, no closures.
//! - [`Family::SpatialChain`]: a spatial pendulum of N rods, each hinged to its parent by a
//!   universal joint (about the parent's y, then the new x), with a full inertia tensor
//!   (products of inertia non-zero) and a CoG off the rod axis, so nothing decouples.
//!   `f^b = f = 2N`.
//! - [`Family::FourBarChain`]: N planar crank–rocker four-bar loops side by side, each closed by
//!   a point closure (coupler end = rocker tip), neighbours coupled by a rotational
//!   spring-damper from rocker i to crank i+1. `f^b = 3N`, `q = 2N`, `f = N` (the cranks are
//!   minimal). The reference configuration satisfies the closures exactly.
//!
//! This file uses only `std` and `mbs-codegen` (a build-dependency too): the build script
//! includes it (`#[path]`) to write the specs it generates code for.

use std::fmt::Write as _;

use mbs_codegen::JacobianMode;

/// The sizes of the scaling study: N links (or loops).
pub const SIZES: [usize; 6] = [1, 2, 5, 10, 20, 50];

/// One family of scalable test systems.
// The names say what each system is; the shared suffix is the point.
#[allow(clippy::enum_variant_names)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// Planar N-link pendulum chain.
    PlanarChain,
    /// Spatial N-link chain with two rotations per link.
    SpatialChain,
    /// Chain of N coupled planar four-bar loops.
    FourBarChain,
}

/// Four-bar geometry (m): ground pivot distance, crank, coupler and rocker lengths (a Grashof
/// crank–rocker: shortest + longest = 1.3 ≤ 1.8 = sum of the others), and the spacing of
/// neighbouring loops along x.
const GROUND: f64 = 1.0;
const CRANK: f64 = 0.3;
const COUPLER: f64 = 1.0;
const ROCKER: f64 = 0.8;
const SPACING: f64 = 1.2;
/// Crank angle of the reference configuration (rad), about +y.
const CRANK_REFERENCE: f64 = -1.0;

impl Family {
    /// All families, in report order.
    pub const ALL: [Family; 3] = [
        Family::PlanarChain,
        Family::SpatialChain,
        Family::FourBarChain,
    ];

    /// Short name, e.g. `planar_chain`.
    pub fn name(self) -> &'static str {
        match self {
            Family::PlanarChain => "planar_chain",
            Family::SpatialChain => "spatial_chain",
            Family::FourBarChain => "fourbar_chain",
        }
    }

    /// The spec model's name for `n` links, e.g. `planar_chain_5`.
    pub fn model_name(self, n: usize) -> String {
        format!("{}_{n}", self.name())
    }

    /// `(f^b, q, f)`: open-loop coordinates, closing conditions, minimal coordinates.
    pub fn dimensions(self, n: usize) -> (usize, usize, usize) {
        match self {
            Family::PlanarChain => (n, 0, n),
            Family::SpatialChain => (2 * n, 0, 2 * n),
            Family::FourBarChain => (3 * n, 2 * n, n),
        }
    }

    /// Whether the family has no closed loops (so phyz-rigid can model it).
    pub fn is_open(self) -> bool {
        !matches!(self, Family::FourBarChain)
    }

    /// The spec (TOML) of the `n`-link member; `n ≥ 1`.
    pub fn spec(self, n: usize) -> String {
        let n = n.max(1);
        match self {
            Family::PlanarChain => planar_chain(n),
            Family::SpatialChain => spatial_chain(n),
            Family::FourBarChain => fourbar_chain(n),
        }
    }
}

/// Mass (kg) and length (m) of link `i` (1-based) of the chains: slightly different per link so
/// that no two links are alike.
pub fn link_mass_length(i: usize) -> (f64, f64) {
    let k = (i - 1) % 4;
    (1.0 + 0.25 * k as f64, 0.5 + 0.05 * k as f64)
}

/// The inertia tensor about the CoG (kg m², `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]`, the tensor's
/// entries, as the spec format takes them) of spatial link `i`: a rod along −z with
/// products of inertia. Diagonally dominant, so positive definite; the axial moment
/// (0.004 m: a rod of radius 9 cm) is large enough that the principal moments satisfy the
/// triangle inequality A + B ≥ C with a margin of 4.7 % or more on every link (with the
/// former 0.002 m, links 4, 8, 12, … missed it by 0.7 %: no rigid body has such a tensor).
pub fn spatial_link_inertia(i: usize) -> [f64; 6] {
    let (m, l) = link_mass_length(i);
    let transverse = m * l * l / 12.0;
    let axial = 0.004 * m;
    [
        transverse,
        1.05 * transverse,
        axial,
        0.02 * transverse,
        0.3 * axial,
        -0.2 * axial,
    ]
}

/// The CoG of spatial link `i` in its frame (m): half way down the rod, slightly off its axis.
pub fn spatial_link_cog(i: usize) -> [f64; 3] {
    let (_, l) = link_mass_length(i);
    [0.01, -0.005, -l / 2.0]
}

fn header(out: &mut String, name: &str, dimension: &str, gravity: &str) {
    writeln!(
        out,
        "[model]\nname = \"{name}\"\ndimension = \"{dimension}\""
    )
    .unwrap();
    writeln!(out, "gravity = {gravity}\n").unwrap();
}

fn planar_chain(n: usize) -> String {
    let mut s = String::new();
    writeln!(
        s,
        "# Planar {n}-link pendulum chain (generated by mbs-bench)."
    )
    .unwrap();
    header(
        &mut s,
        &format!("planar_chain_{n}"),
        "planar",
        "[0, \"-g\"]",
    );
    s.push_str("[parameters]\ng = 9.81\n");
    for i in 1..=n {
        let (m, l) = link_mass_length(i);
        writeln!(
            s,
            "m_{i} = {m:?}\nl_{i} = {l:?}\nI_{i} = \"m_{i} * l_{i}^2 / 12\""
        )
        .unwrap();
    }
    for i in 1..=n {
        writeln!(
            s,
            "\n[[coordinates]]\nname = \"phi_{i}\"\nkind = \"rotational\""
        )
        .unwrap();
    }
    for i in 1..=n {
        writeln!(s, "\n[[frames]]\nname = \"link_{i}\"").unwrap();
        if i > 1 {
            let p = i - 1;
            writeln!(s, "parent = \"link_{p}\"\ntranslation = [0, \"-l_{p}\"]").unwrap();
        }
        writeln!(s, "rotations = [{{ axis = \"y\", angle = \"phi_{i}\" }}]").unwrap();
    }
    for i in 1..=n {
        writeln!(
            s,
            "\n[[bodies]]\nname = \"rod_{i}\"\nframe = \"link_{i}\"\nmass = \"m_{i}\"\n\
             inertia = \"I_{i}\"\ncog = [0, \"-l_{i} / 2\"]"
        )
        .unwrap();
    }
    writeln!(
        s,
        "\n[[points]]\nname = \"tip\"\nframe = \"link_{n}\"\nposition = [0, \"-l_{n}\"]\n\n\
         [[outputs]]\nname = \"tip_position\"\npoint = \"tip\"\nquantity = \"position\""
    )
    .unwrap();
    s
}

fn spatial_chain(n: usize) -> String {
    let mut s = String::new();
    writeln!(
        s,
        "# Spatial {n}-link chain, universal joints (y then x), full inertia tensors \
         (generated by mbs-bench)."
    )
    .unwrap();
    header(
        &mut s,
        &format!("spatial_chain_{n}"),
        "spatial",
        "[0, 0, \"-g\"]",
    );
    s.push_str("[parameters]\ng = 9.81\n");
    for i in 1..=n {
        let (m, l) = link_mass_length(i);
        let inertia = spatial_link_inertia(i);
        let cog = spatial_link_cog(i);
        writeln!(s, "m_{i} = {m:?}\nl_{i} = {l:?}").unwrap();
        for (name, value) in ["Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"]
            .iter()
            .zip(inertia)
        {
            writeln!(s, "{name}_{i} = {value:?}").unwrap();
        }
        writeln!(s, "cx_{i} = {:?}\ncy_{i} = {:?}", cog[0], cog[1]).unwrap();
    }
    for i in 1..=n {
        for c in ["theta", "psi"] {
            writeln!(
                s,
                "\n[[coordinates]]\nname = \"{c}_{i}\"\nkind = \"rotational\""
            )
            .unwrap();
        }
    }
    for i in 1..=n {
        writeln!(s, "\n[[frames]]\nname = \"link_{i}\"").unwrap();
        if i > 1 {
            let p = i - 1;
            writeln!(s, "parent = \"link_{p}\"\ntranslation = [0, 0, \"-l_{p}\"]").unwrap();
        }
        writeln!(
            s,
            "rotations = [{{ axis = \"y\", angle = \"theta_{i}\" }}, \
             {{ axis = \"x\", angle = \"psi_{i}\" }}]"
        )
        .unwrap();
    }
    for i in 1..=n {
        writeln!(
            s,
            "\n[[bodies]]\nname = \"rod_{i}\"\nframe = \"link_{i}\"\nmass = \"m_{i}\"\n\
             inertia = [\"Ixx_{i}\", \"Iyy_{i}\", \"Izz_{i}\", \"Ixy_{i}\", \"Ixz_{i}\", \"Iyz_{i}\"]\n\
             cog = [\"cx_{i}\", \"cy_{i}\", \"-l_{i} / 2\"]"
        )
        .unwrap();
    }
    writeln!(
        s,
        "\n[[points]]\nname = \"tip\"\nframe = \"link_{n}\"\nposition = [0, 0, \"-l_{n}\"]\n\n\
         [[outputs]]\nname = \"tip_position\"\npoint = \"tip\"\nquantity = \"position\""
    )
    .unwrap();
    s
}

/// The angle β (about +y) of the direction `v = [x, z]`: `R(β) [1, 0] = [cos β, −sin β]`.
fn planar_angle(x: f64, z: f64) -> f64 {
    (-z).atan2(x)
}

/// The closed reference configuration of one four-bar loop at crank angle
/// `CRANK_REFERENCE`: `(φ, ψ, χ)` = crank angle, coupler angle relative to the crank, rocker
/// angle (rad), elbow up.
pub fn fourbar_reference() -> (f64, f64, f64) {
    let phi = CRANK_REFERENCE;
    let (px, pz) = (CRANK * phi.cos(), -CRANK * phi.sin());
    let (bx, bz) = (GROUND, 0.0);
    // Intersection of the circles |X − P| = coupler and |X − B| = rocker.
    let (dx, dz) = (bx - px, bz - pz);
    let d = (dx * dx + dz * dz).sqrt();
    let a = (COUPLER * COUPLER - ROCKER * ROCKER + d * d) / (2.0 * d);
    let h = (COUPLER * COUPLER - a * a).sqrt();
    let (mx, mz) = (px + a * dx / d, pz + a * dz / d);
    // Of the two intersections take the upper one (larger z).
    let candidates = [
        (mx - h * dz / d, mz + h * dx / d),
        (mx + h * dz / d, mz - h * dx / d),
    ];
    let (qx, qz) = if candidates[0].1 >= candidates[1].1 {
        candidates[0]
    } else {
        candidates[1]
    };
    let coupler_absolute = planar_angle(qx - px, qz - pz);
    let chi = planar_angle(qx - bx, qz - bz);
    (phi, coupler_absolute - phi, chi)
}

fn fourbar_chain(n: usize) -> String {
    let (phi, psi, chi) = fourbar_reference();
    let mut s = String::new();
    writeln!(
        s,
        "# Chain of {n} planar four-bar loops coupled by rotational springs (generated by \
         mbs-bench)."
    )
    .unwrap();
    header(
        &mut s,
        &format!("fourbar_chain_{n}"),
        "planar",
        "[0, \"-g\"]",
    );
    writeln!(
        s,
        "[parameters]\ng = 9.81\nground = {GROUND:?}\nr = {CRANK:?}\nL = {COUPLER:?}\n\
         b = {ROCKER:?}\nspacing = {SPACING:?}\nm_crank = 1.0\nm_coupler = 2.0\nm_rocker = 1.5\n\
         I_crank = \"m_crank * r^2 / 12\"\nI_coupler = \"m_coupler * L^2 / 12\"\n\
         I_rocker = \"m_rocker * b^2 / 12\"\nk_c = 50.0\nd_c = 0.5"
    )
    .unwrap();
    for i in 1..=n {
        for (name, reference, minimal) in
            [("phi", phi, true), ("psi", psi, false), ("chi", chi, false)]
        {
            writeln!(
                s,
                "\n[[coordinates]]\nname = \"{name}_{i}\"\nkind = \"rotational\"\n\
                 reference = {reference:?}\nminimal = {minimal}"
            )
            .unwrap();
        }
    }
    for i in 1..=n {
        let x = (i - 1) as f64;
        writeln!(
            s,
            "\n[[frames]]\nname = \"crank_{i}\"\ntranslation = [\"{x:?} * spacing\", 0]\n\
             rotations = [{{ axis = \"y\", angle = \"phi_{i}\" }}]\n\n\
             [[frames]]\nname = \"coupler_{i}\"\nparent = \"crank_{i}\"\ntranslation = [\"r\", 0]\n\
             rotations = [{{ axis = \"y\", angle = \"psi_{i}\" }}]\n\n\
             [[frames]]\nname = \"rocker_{i}\"\ntranslation = [\"{x:?} * spacing + ground\", 0]\n\
             rotations = [{{ axis = \"y\", angle = \"chi_{i}\" }}]"
        )
        .unwrap();
    }
    for i in 1..=n {
        for (body, frame, length) in [
            ("crank", "crank", "r"),
            ("coupler", "coupler", "L"),
            ("rocker", "rocker", "b"),
        ] {
            writeln!(
                s,
                "\n[[bodies]]\nname = \"{body}_body_{i}\"\nframe = \"{frame}_{i}\"\n\
                 mass = \"m_{body}\"\ninertia = \"I_{body}\"\ncog = [\"{length} / 2\", 0]"
            )
            .unwrap();
        }
        writeln!(
            s,
            "\n[[points]]\nname = \"coupler_end_{i}\"\nframe = \"coupler_{i}\"\nposition = [\"L\", 0]\n\n\
             [[points]]\nname = \"rocker_tip_{i}\"\nframe = \"rocker_{i}\"\nposition = [\"b\", 0]\n\n\
             [[closures]]\ntype = \"point\"\nname = \"joint_{i}\"\na = \"coupler_end_{i}\"\nb = \"rocker_tip_{i}\""
        )
        .unwrap();
    }
    for i in 1..n {
        let j = i + 1;
        writeln!(
            s,
            "\n[[couplings]]\ntype = \"rotational\"\nname = \"link_spring_{i}\"\na = \"rocker_{i}\"\n\
             b = \"crank_{j}\"\nstiffness = \"k_c\"\ndamping = \"d_c\""
        )
        .unwrap();
    }
    writeln!(
        s,
        "\n[[outputs]]\nname = \"last_rocker_tip\"\npoint = \"rocker_tip_{n}\"\nquantity = \"position\""
    )
    .unwrap();
    s
}

/// The members whose generated code is compiled into this crate (by its build script): small
/// ones always, the larger ones with `full` (the `full-scaling` feature) up to N = 20 in every
/// family, and N = 50 as well with `fifty` (the `scaling-50` feature, which implies
/// `full-scaling`). N = 50 is a feature of its own because of its build time: the spatial
/// chain's `evaluate` alone is 4.6 MB of source there, and the full release build with N = 20
/// in already takes about 9 minutes on the 2-core machine.
/// The sizes are the same in every family.
pub fn compiled_sizes(full: bool, fifty: bool) -> &'static [usize] {
    match (full || fifty, fifty) {
        (false, _) => &[1, 2, 5],
        (true, false) => &[1, 2, 5, 10, 20],
        (true, true) => &[1, 2, 5, 10, 20, 50],
    }
}

/// How member `n`'s residual Jacobians are generated, by the build script, the scaling
/// report's code-size columns and its compile times alike: the default (by tangents), or not
/// at all from N = 50. The benchmarks time `M`, `k` and `q` only; from N = 50 the residual
/// tangent would more than double the source (spatial chain: 10.3 MB with it, 4.6 MB
/// without).
pub fn jacobian_mode(n: usize) -> JacobianMode {
    if n < 50 {
        JacobianMode::ByTangents
    } else {
        JacobianMode::Omitted
    }
}

/// The Rust type name of a member, e.g. `PlanarChain5`.
pub fn type_name(family: Family, n: usize) -> String {
    let camel: String = family
        .name()
        .split('_')
        .map(|part| {
            let mut chars = part.chars();
            chars.next().map_or_else(String::new, |first| {
                first.to_uppercase().chain(chars).collect::<String>()
            })
        })
        .collect();
    format!("{camel}{n}")
}
