//! phyz-rigid is the same model: its CRBA mass matrix and RNEA bias forces equal the generic
//! solver's `M^b` and `k^b − q^b` on the open chains, at seeded states (so the timed
//! comparison compares equal work).

use mbs_bench::family::Family;
use mbs_bench::peer::PeerChain;
use mbs_bench::states::{DEFAULT_SEED, seeded_states};
use mbs_runtime::{Evaluation, GenericModel, Multibody};

fn compare(family: Family, n: usize) {
    let model = mbs_spec::parse_str(&family.spec(n), "chain.toml").unwrap();
    let generic = GenericModel::new(&model).unwrap();
    let mut peer = PeerChain::new(family, n).unwrap();
    let dofs = peer.dofs();
    assert_eq!(dofs, model.open_dofs());
    let mut ours = Evaluation::new(generic.dimensions());
    let (mut m, mut bias) = (vec![0.0; dofs * dofs], vec![0.0; dofs]);
    for s in seeded_states(dofs, 8, DEFAULT_SEED) {
        generic.evaluate(&s.y, &s.yd, &[], 0.0, &mut ours).unwrap();
        peer.evaluate(&s.y, &s.yd, &mut m, &mut bias);
        let scale = ours.mass_matrix.amax();
        for i in 0..dofs {
            for j in 0..dofs {
                let diff = (ours.mass_matrix[(i, j)] - m[i * dofs + j]).abs();
                // Round-off of two different O(n²) algorithms: 1e-12 relative.
                assert!(
                    diff <= 1e-12 * scale,
                    "{family:?} {n}: M[{i},{j}] {} vs {}",
                    ours.mass_matrix[(i, j)],
                    m[i * dofs + j]
                );
            }
            let ours_bias = ours.k[i] - ours.q[i];
            let force_scale = ours.k.amax().max(ours.q.amax());
            assert!(
                (ours_bias - bias[i]).abs() <= 1e-11 * force_scale,
                "{family:?} {n}: bias[{i}] {ours_bias} vs {}",
                bias[i]
            );
        }
    }
}

#[test]
fn planar_chain_mass_matrix_and_bias_match_phyz_rigid() {
    for n in [1, 2, 5, 10] {
        compare(Family::PlanarChain, n);
    }
}

#[test]
fn spatial_chain_mass_matrix_and_bias_match_phyz_rigid() {
    for n in [1, 2, 5] {
        compare(Family::SpatialChain, n);
    }
}

#[test]
fn closed_loops_are_refused() {
    assert!(PeerChain::new(Family::FourBarChain, 2).is_err());
}
