//! Pinocchio and MuJoCo are the same model as ours: at seeded states, their mass matrices
//! (`pin.crba`, MuJoCo's `mj_fullM` of `qM`) and bias forces (`pin.nonLinearEffects`,
//! MuJoCo's `qfrc_bias`: `C(q, q̇)q̇ + g(q)`, which is `k − q` in our `M ÿ + k = q`) equal the
//! generic solver's and the generated models' to 1e-10 relative, on both open chain families.
//!
//! Runs `python3 mbs-bench/python/peer_identity.py` (through their Python bindings); the
//! packages `pin` and `mujoco` are pinned in `.ci/requirements.txt`. A missing package fails
//! the test with a message naming it.

use mbs_bench::external::{ExternalPeer, PeerValues, differences_from_generic, python_identity};
use mbs_bench::family::Family;
use mbs_bench::generated::Generated;
use mbs_bench::peer_chain::PeerChainModel;
use mbs_bench::states::{DEFAULT_SEED, seeded_states};
use mbs_runtime::Evaluation;

/// Two independent O(n²) recursive algorithms against ours in double precision: their
/// round-off is ~1e-15 relative (MuJoCo's diagonalisation of `fullinertia` adds a few ulp);
/// 1e-10 leaves room for that and catches any modelling difference (a wrong offset, axis
/// sign, inertia entry or gravity changes entries by 1e-3 or more).
const TOLERANCE: f64 = 1e-10;

/// The members checked: both families, small to medium (the generated models are compiled
/// in for N ≤ 5).
const MEMBERS: [(Family, usize); 7] = [
    (Family::PlanarChain, 1),
    (Family::PlanarChain, 2),
    (Family::PlanarChain, 5),
    (Family::PlanarChain, 10),
    (Family::SpatialChain, 1),
    (Family::SpatialChain, 2),
    (Family::SpatialChain, 5),
];

fn check(family: Family, n: usize, chain: &PeerChainModel, values: &[PeerValues]) {
    let name = family.model_name(n);
    let model = mbs_spec::parse_str(&family.spec(n), "chain.toml").unwrap();
    let dofs = model.open_dofs();
    assert_eq!(chain.dofs(), dofs);
    let states = seeded_states(dofs, 4, DEFAULT_SEED);
    for peer in ExternalPeer::ALL {
        let of_peer: Vec<PeerValues> = values.iter().filter(|v| v.peer == peer).cloned().collect();
        assert_eq!(
            of_peer.len(),
            states.len(),
            "{name}: {} states",
            peer.name()
        );
        let (m, bias) = differences_from_generic(&model, &states, &of_peer).unwrap();
        eprintln!(
            "{name}: {} vs generic: M {m:.1e}, bias {bias:.1e}",
            peer.name()
        );
        assert!(
            m <= TOLERANCE && bias <= TOLERANCE,
            "{name}: {} differs from the generic solver: M {m:e}, bias {bias:e} (relative)",
            peer.name()
        );
        // And from the generated model, where it is compiled in.
        if let Some(generated) = Generated::find(family, n) {
            let generated = (generated.model)();
            let mut out = Evaluation::new(generated.dimensions());
            for v in &of_peer {
                let s = &states[v.state];
                generated.evaluate(&s.y, &s.yd, &[], 0.0, &mut out).unwrap();
                let scale_m = out.mass_matrix.amax();
                let scale_f = out.k.amax().max(out.q.amax());
                for i in 0..dofs {
                    for j in 0..dofs {
                        let d = (out.mass_matrix[(i, j)] - v.mass_matrix[i * dofs + j]).abs();
                        assert!(
                            d <= TOLERANCE * scale_m,
                            "{name}: generated M[{i},{j}] vs {}",
                            peer.name()
                        );
                    }
                    let d = (out.k[i] - out.q[i] - v.bias[i]).abs();
                    assert!(
                        d <= TOLERANCE * scale_f,
                        "{name}: generated bias[{i}] vs {}",
                        peer.name()
                    );
                }
            }
        }
    }
}

/// One Python process for all members (the packages take seconds to import).
#[test]
fn pinocchio_and_mujoco_equal_ours_on_both_chain_families() {
    let chains: Vec<PeerChainModel> = MEMBERS
        .iter()
        .map(|&(family, n)| PeerChainModel::new(family, n).unwrap())
        .collect();
    let states: Vec<_> = chains
        .iter()
        .map(|c| seeded_states(c.dofs(), 4, DEFAULT_SEED))
        .collect();
    let models: Vec<(&PeerChainModel, &[mbs_bench::states::State])> = chains
        .iter()
        .zip(&states)
        .map(|(c, s)| (c, s.as_slice()))
        .collect();
    let dir = std::env::temp_dir().join(format!("mbs-bench-peer-identity-{}", std::process::id()));
    let values = python_identity(&models, &dir).unwrap_or_else(|e| panic!("{e}"));
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(values.len(), MEMBERS.len());
    for ((&(family, n), chain), values) in MEMBERS.iter().zip(&chains).zip(&values) {
        check(family, n, chain, values);
    }
}
