//! Every member of the scaling family validates with `mbs_spec::parse_str` and has the sizes
//! its construction promises; the four-bar reference configuration closes the loops.

use mbs_bench::family::{Family, SIZES, fourbar_reference};
use mbs_runtime::{GenericModel, Multibody};

#[test]
fn every_member_validates_with_the_right_sizes() {
    for family in Family::ALL {
        for n in SIZES {
            let spec = family.spec(n);
            let model = mbs_spec::parse_str(&spec, &format!("{}.toml", family.model_name(n)))
                .unwrap_or_else(|d| panic!("{}: {}", family.model_name(n), d.one_line()));
            let (open, constraints, minimal) = match family {
                Family::PlanarChain => (n, 0, n),
                Family::SpatialChain => (2 * n, 0, 2 * n),
                Family::FourBarChain => (3 * n, 2 * n, n),
            };
            assert_eq!(
                (
                    model.open_dofs(),
                    model.constraint_count(),
                    model.minimal_dofs()
                ),
                (open, constraints, minimal),
                "{}",
                family.model_name(n)
            );
            assert_eq!(family.dimensions(n), (open, constraints, minimal));
            assert_eq!(
                model.bodies.len(),
                if family == Family::FourBarChain {
                    3 * n
                } else {
                    n
                }
            );
        }
    }
}

#[test]
fn fourbar_reference_closes_every_loop() {
    // Independently of the spec: the crank tip plus the coupler reaches the rocker tip.
    let (phi, psi, chi) = fourbar_reference();
    let e = |b: f64| [b.cos(), -b.sin()];
    let p = [0.3 * e(phi)[0], 0.3 * e(phi)[1]];
    let end = [p[0] + e(phi + psi)[0], p[1] + e(phi + psi)[1]];
    let tip = [1.0 + 0.8 * e(chi)[0], 0.8 * e(chi)[1]];
    assert!((end[0] - tip[0]).abs() < 1e-12 && (end[1] - tip[1]).abs() < 1e-12);
    // And through the spec: the closing conditions vanish at the reference of the 5-loop chain.
    let model = mbs_spec::parse_str(&Family::FourBarChain.spec(5), "fourbar.toml").unwrap();
    let generic = GenericModel::new(&model).unwrap();
    let mut y = vec![0.0; 15];
    generic.reference_coordinates(&mut y).unwrap();
    let mut c = vec![1.0; 10];
    generic.closing_conditions(&y, &mut c).unwrap();
    assert!(c.iter().all(|v| v.abs() < 1e-12), "{c:?}");
}
