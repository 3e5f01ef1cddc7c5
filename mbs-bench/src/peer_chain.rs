//! The open chains of [`Family`] as a neutral list of bodies and revolute joints, the one
//! source of the numbers that the external peers (Pinocchio, MuJoCo) are built from, with its
//! two text forms: the peer-chain file (read by `mbs-bench/python/peer_identity.py` into a
//! `pin.Model` and by `mbs-bench/peers/pinocchio_bench.cpp` into a `pinocchio::Model`) and
//! MJCF ([`PeerChainModel::mjcf`], read by MuJoCo).
//!
//! The numbers are those of the specs ([`crate::family`]): a joint frame is its parent's
//! frame translated by the parent rod's length along −z; the planar chain turns about y, the
//! spatial chain about y and then the new x (a universal joint: two joints in one body, or a
//! massless intermediate joint frame); CoG and inertia tensor about the CoG in the link frame.
//! Gravity is `(0, 0, −9.81)` m/s² ([`crate::peer::GRAVITY`]). Like phyz-rigid's, every
//! joint turns right-handed about its axis, so the coordinates are the spec's, in its order.

use std::fmt::Write as _;

use crate::family::{Family, link_mass_length, spatial_link_cog, spatial_link_inertia};
use crate::peer::{GRAVITY, PeerError};

/// A revolute joint axis of the link frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointAxis {
    /// About x.
    X,
    /// About y.
    Y,
}

impl JointAxis {
    /// `x` or `y`.
    pub fn name(self) -> &'static str {
        match self {
            JointAxis::X => "x",
            JointAxis::Y => "y",
        }
    }

    /// The unit vector.
    pub fn vector(self) -> [f64; 3] {
        match self {
            JointAxis::X => [1.0, 0.0, 0.0],
            JointAxis::Y => [0.0, 1.0, 0.0],
        }
    }
}

/// One rigid link: where its frame sits on its parent's, the joints between them (applied in
/// order, each about an axis of the frame left by the previous one, all at the same origin),
/// and its mass properties.
#[derive(Clone, Debug, PartialEq)]
pub struct PeerLink {
    /// Name of the link (e.g. `rod_3`).
    pub name: String,
    /// Index of the parent link in [`PeerChainModel::links`], `None` for the world.
    pub parent: Option<usize>,
    /// Origin of the link frame in the parent's frame at zero joint angles (m).
    pub origin: [f64; 3],
    /// The joints (coordinate name, axis), in the spec's coordinate order.
    pub joints: Vec<(String, JointAxis)>,
    /// Mass (kg).
    pub mass: f64,
    /// CoG in the link frame (m).
    pub cog: [f64; 3],
    /// Inertia tensor about the CoG in the link frame, `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]`
    /// (kg m², the tensor's entries, not the negated products).
    pub inertia: [f64; 6],
}

/// An open chain of the family as links and joints.
#[derive(Clone, Debug, PartialEq)]
pub struct PeerChainModel {
    /// Model name, e.g. `spatial_chain_5`.
    pub name: String,
    /// Gravity in the world frame (m/s²).
    pub gravity: [f64; 3],
    /// The links, parents before children.
    pub links: Vec<PeerLink>,
}

/// Shortest round-trip decimal form of `v` (Rust's `{:?}` for `f64`), which C's `strtod`,
/// Python's `float` and MuJoCo's parser read back to the same double.
fn num(v: f64) -> String {
    format!("{v:?}")
}

impl PeerChainModel {
    /// The `n`-link member of an open family.
    pub fn new(family: Family, n: usize) -> Result<PeerChainModel, PeerError> {
        let mut links = Vec::with_capacity(n);
        for i in 1..=n.max(1) {
            let origin = if i == 1 {
                [0.0; 3]
            } else {
                [0.0, 0.0, -link_mass_length(i - 1).1]
            };
            let (mass, l) = link_mass_length(i);
            let parent = i.checked_sub(2);
            let link = match family {
                Family::PlanarChain => {
                    // The spec gives the planar moment about y only; the other two are
                    // irrelevant for motion about y and set equal (as in `peer.rs`).
                    let moment = mass * l * l / 12.0;
                    PeerLink {
                        name: format!("rod_{i}"),
                        parent,
                        origin,
                        joints: vec![(format!("phi_{i}"), JointAxis::Y)],
                        mass,
                        cog: [0.0, 0.0, -l / 2.0],
                        inertia: [moment, moment, moment, 0.0, 0.0, 0.0],
                    }
                }
                Family::SpatialChain => PeerLink {
                    name: format!("rod_{i}"),
                    parent,
                    origin,
                    joints: vec![
                        (format!("theta_{i}"), JointAxis::Y),
                        (format!("psi_{i}"), JointAxis::X),
                    ],
                    mass,
                    cog: spatial_link_cog(i),
                    inertia: spatial_link_inertia(i),
                },
                Family::FourBarChain => return Err(PeerError::ClosedLoops(family.name())),
            };
            links.push(link);
        }
        Ok(PeerChainModel {
            name: family.model_name(n.max(1)),
            gravity: [0.0, 0.0, -GRAVITY],
            links,
        })
    }

    /// Number of joint coordinates.
    pub fn dofs(&self) -> usize {
        self.links.iter().map(|l| l.joints.len()).sum()
    }

    /// The peer-chain file: `gravity gx gy gz`; per joint `joint NAME PARENT AXIS ox oy oz`
    /// (joints numbered from 1 in file order, PARENT 0 = the world; a link's second joint
    /// sits on its first with a zero offset); per link `body JOINT mass cx cy cz ixx iyy izz
    /// ixy ixz iyz` on its last joint. `#` lines are comments.
    pub fn chain_file(&self) -> String {
        let mut s = format!(
            "# mbs-bench peer chain `{}` (see mbs-bench/src/peer_chain.rs)\n",
            self.name
        );
        let g = self.gravity;
        writeln!(s, "gravity {} {} {}", num(g[0]), num(g[1]), num(g[2])).unwrap();
        // Index of the last joint of each link (the joint its body hangs on).
        let mut last_joint = Vec::with_capacity(self.links.len());
        let mut next = 1usize;
        for link in &self.links {
            let mut parent = link.parent.map_or(0, |p| last_joint[p]);
            for (k, (name, axis)) in link.joints.iter().enumerate() {
                let o = if k == 0 { link.origin } else { [0.0; 3] };
                writeln!(
                    s,
                    "joint {name} {parent} {} {} {} {}",
                    axis.name(),
                    num(o[0]),
                    num(o[1]),
                    num(o[2])
                )
                .unwrap();
                parent = next;
                next += 1;
            }
            last_joint.push(parent);
            let [c0, c1, c2] = link.cog;
            let i = link.inertia;
            writeln!(
                s,
                "body {parent} {} {} {} {} {} {} {} {} {} {}",
                num(link.mass),
                num(c0),
                num(c1),
                num(c2),
                num(i[0]),
                num(i[1]),
                num(i[2]),
                num(i[3]),
                num(i[4]),
                num(i[5])
            )
            .unwrap();
        }
        s
    }

    /// The chain as MJCF for MuJoCo: nested bodies, each with its hinge joints (MuJoCo
    /// applies a body's joints in order, each about its axis in the frame left by the
    /// previous one) and an explicit `<inertial>` (`fullinertia` about the CoG); no geoms, so
    /// no contacts; zero damping, stiffness, armature and friction loss, no limits; the
    /// contact and constraint stages disabled. The integrator and time step play no part in
    /// `qM` and `qfrc_bias`.
    pub fn mjcf(&self) -> String {
        let g = self.gravity;
        let mut s = format!(
            "<!-- mbs-bench peer chain `{}` (see mbs-bench/src/peer_chain.rs) -->\n\
             <mujoco model=\"{}\">\n  \
             <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"true\"/>\n  \
             <option gravity=\"{} {} {}\" timestep=\"0.001\" integrator=\"Euler\">\n    \
             <flag contact=\"disable\" constraint=\"disable\"/>\n  </option>\n  \
             <default>\n    <joint damping=\"0\" stiffness=\"0\" armature=\"0\" frictionloss=\"0\" limited=\"false\"/>\n  </default>\n  \
             <worldbody>\n",
            self.name,
            self.name,
            num(g[0]),
            num(g[1]),
            num(g[2])
        );
        // The chains are paths: each link's parent is the one before it.
        let mut depth = 0usize;
        for (k, link) in self.links.iter().enumerate() {
            debug_assert_eq!(link.parent, k.checked_sub(1));
            let pad = "  ".repeat(depth + 2);
            let o = link.origin;
            writeln!(
                s,
                "{pad}<body name=\"{}\" pos=\"{} {} {}\">",
                link.name,
                num(o[0]),
                num(o[1]),
                num(o[2])
            )
            .unwrap();
            for (name, axis) in &link.joints {
                let a = axis.vector();
                writeln!(
                    s,
                    "{pad}  <joint name=\"{name}\" type=\"hinge\" pos=\"0 0 0\" axis=\"{} {} {}\"/>",
                    num(a[0]),
                    num(a[1]),
                    num(a[2])
                )
                .unwrap();
            }
            let c = link.cog;
            let i = link.inertia;
            writeln!(
                s,
                "{pad}  <inertial pos=\"{} {} {}\" mass=\"{}\" fullinertia=\"{} {} {} {} {} {}\"/>",
                num(c[0]),
                num(c[1]),
                num(c[2]),
                num(link.mass),
                num(i[0]),
                num(i[1]),
                num(i[2]),
                num(i[3]),
                num(i[4]),
                num(i[5])
            )
            .unwrap();
            depth += 1;
        }
        for d in (0..depth).rev() {
            writeln!(s, "{}</body>", "  ".repeat(d + 2)).unwrap();
        }
        s += "  </worldbody>\n</mujoco>\n";
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spatial_chain_file_numbers_joints_and_hangs_bodies_on_the_last_joint() {
        let chain = PeerChainModel::new(Family::SpatialChain, 2).unwrap();
        assert_eq!(chain.dofs(), 4);
        let text = chain.chain_file();
        let joints: Vec<&str> = text.lines().filter(|l| l.starts_with("joint")).collect();
        // Link 2 hangs at the end of rod 1 (l_1 = 0.5 m), on joint 2 (psi_1).
        assert_eq!(
            joints,
            [
                "joint theta_1 0 y 0.0 0.0 0.0",
                "joint psi_1 1 x 0.0 0.0 0.0",
                "joint theta_2 2 y 0.0 0.0 -0.5",
                "joint psi_2 3 x 0.0 0.0 0.0",
            ]
        );
        let bodies: Vec<&str> = text.lines().filter(|l| l.starts_with("body")).collect();
        assert!(bodies[0].starts_with("body 2 1.0 0.01 -0.005 -0.25 "));
        assert!(bodies[1].starts_with("body 4 1.25 "));
    }

    #[test]
    fn mjcf_nests_one_body_per_link_with_its_joints() {
        let chain = PeerChainModel::new(Family::PlanarChain, 3).unwrap();
        let xml = chain.mjcf();
        assert_eq!(xml.matches("<body ").count(), 3);
        assert_eq!(xml.matches("</body>").count(), 3);
        assert_eq!(xml.matches("type=\"hinge\"").count(), 3);
        assert!(xml.contains("gravity=\"0.0 0.0 -9.81\""));
        assert!(xml.contains("<body name=\"rod_3\" pos=\"0.0 0.0 -0.55\">"));
        assert!(PeerChainModel::new(Family::FourBarChain, 1).is_err());
    }
}
