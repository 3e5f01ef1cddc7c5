//! The compiled generated members agree with the generic solver (an independent derivation)
//! on seeded states, for all six quantities, and their evaluators return the same checksum.

use mbs_bench::generated::GENERATED;
use mbs_bench::states::{DEFAULT_SEED, seeded_states};
use mbs_runtime::{Evaluation, GenericModel, Multibody};

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-10 * scale.max(1.0)
}

#[test]
fn generated_members_agree_with_the_generic_solver() {
    assert!(!GENERATED.is_empty());
    for member in GENERATED {
        let name = member.family.model_name(member.links);
        let model = mbs_spec::parse_str(&member.family.spec(member.links), "m.toml").unwrap();
        let generic = GenericModel::new(&model).unwrap();
        let generated = (member.model)();
        let dims = generic.dimensions();
        assert_eq!(generated.dimensions(), dims, "{name}");
        let (mut a, mut b) = (Evaluation::new(dims), Evaluation::new(dims));
        let states = seeded_states(dims.open_coordinates, 4, DEFAULT_SEED);
        let mut evaluator = (member.evaluator)(DEFAULT_SEED, 4);
        for (i, s) in states.iter().enumerate() {
            generic.evaluate(&s.y, &s.yd, &[], 0.0, &mut a).unwrap();
            generated.evaluate(&s.y, &s.yd, &[], 0.0, &mut b).unwrap();
            let scale = a.mass_matrix.amax() + a.k.amax() + a.q.amax();
            let pairs = [
                (&a.mass_matrix, &b.mass_matrix),
                (&a.closing_jacobian, &b.closing_jacobian),
            ];
            for (x, y) in pairs {
                for (u, v) in x.iter().zip(y.iter()) {
                    assert!(close(*u, *v, scale), "{name}: {u} vs {v}");
                }
            }
            for (x, y) in [
                (&a.k, &b.k),
                (&a.q, &b.q),
                (&a.c, &b.c),
                (&a.gamma, &b.gamma),
            ] {
                for (u, v) in x.iter().zip(y.iter()) {
                    assert!(close(*u, *v, scale), "{name}: {u} vs {v}");
                }
            }
            let checksum = evaluator(i);
            assert!(
                close(checksum, a.mass_matrix[(0, 0)] + a.k[0], scale),
                "{name}"
            );
        }
    }
}
