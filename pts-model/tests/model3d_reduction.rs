//! The planar model as the special case of the spatial one (MODEL3D.md, "The planar model as a
//! special case"): with the symmetric spec, the sledge held by practically rigid guides and
//! travel loop (`k = 1e14 N/m`, error bound 2.4e-8, `model3d::reduction`) and the planar
//! inputs split over the actuator pairs, the in-plane modes are the planar model's six modes
//! and the chapter-5 comfort figures are the planar ones, both to 1e-6 relative. The planar
//! figures are computed here from the planar model, not copied.

use mbs_runtime::ModelNames;
use pts_model::model::Pts2dModel;
use pts_model::model3d::Pts3dModel;
use pts_model::model3d::modes::named_modes;
use pts_model::model3d::reduction::{hold_sledge, inputs_from_planar};
use pts_model::model3d::simulation::{RunOptions, simulate_chapter5};
use pts_model::scenario::eq4_inputs;

/// The planar Eq. 4 inputs by name, and the same mapped onto the held spatial model.
fn mapped_inputs(planar: &Pts2dModel, spatial: &Pts3dModel) -> Vec<f64> {
    let u = eq4_inputs(planar).unwrap();
    let named: Vec<(&str, f64)> = (0..u.len()).map(|i| (planar.input_name(i), u[i])).collect();
    inputs_from_planar(spatial, &named).unwrap()
}

#[test]
fn in_plane_modes_equal_the_planar_six() {
    let planar = Pts2dModel::new();
    let mut spatial = Pts3dModel::new();
    hold_sledge(&mut spatial).unwrap();
    let u = mapped_inputs(&planar, &spatial);
    let planar_modes = pts_model::modes::closed_loop_modes(&planar).unwrap();
    assert_eq!(planar_modes.len(), 6);
    let spatial_modes = named_modes(&spatial, &u).unwrap();
    assert_eq!(spatial_modes.len(), 18);
    // In-plane: the kinetic energy all in x, z, pitch (the symmetric linearization is block
    // diagonal, so the share is 1 to rounding); below 1 kHz: not the held sledge's (~1e5 Hz).
    let in_plane: Vec<_> = spatial_modes
        .iter()
        .filter(|m| m.in_plane_share > 1.0 - 1e-9 && m.frequency_hz < 1e3)
        .collect();
    let out_of_plane = spatial_modes
        .iter()
        .filter(|m| m.in_plane_share < 1e-9 && m.frequency_hz < 1e3)
        .count();
    assert_eq!(in_plane.len(), 6, "{spatial_modes:#?}");
    // Below 1 kHz every mode is in the plane or out of it (the sledge's x and y modes above
    // are degenerate, equal guides and mass, so their computed shapes may mix the two).
    let slow = spatial_modes
        .iter()
        .filter(|m| m.frequency_hz < 1e3)
        .count();
    assert_eq!((slow, out_of_plane), (12, 6), "{spatial_modes:#?}");
    for (p, s) in planar_modes.iter().zip(&in_plane) {
        let (re, im) = (p.eigenvalue.re, p.eigenvalue.im);
        let error = ((s.eigenvalue[0] - re).powi(2) + (s.eigenvalue[1] - im).powi(2)).sqrt()
            / p.eigenvalue.norm();
        eprintln!(
            "{:>12.6} Hz vs planar {:>12.6} Hz ({}): relative eigenvalue error {error:e}",
            s.frequency_hz, p.frequency_hz, s.direction
        );
        // The series-stiffness bound of the held sledge is 2.4e-8 (reduction module docs).
        assert!(error <= 1e-6, "{s:?} vs {p:?}: {error:e}");
    }
}

#[test]
fn chapter5_comfort_figures_equal_the_planar_ones() {
    let planar = Pts2dModel::new();
    let planar_run = pts_model::simulation::simulate(
        &planar,
        &pts_model::simulation::SimulationOptions::default(),
        |_| {},
    )
    .unwrap();
    let mut spatial = Pts3dModel::new();
    hold_sledge(&mut spatial).unwrap();
    let u = mapped_inputs(&planar, &spatial);
    let run = simulate_chapter5(&spatial, u, &RunOptions::default()).unwrap();
    let (p, s) = (&planar_run.comfort, &run.comfort);
    let figures = [
        ("peak", p.peak_abs_acc_mg, s.peak_abs_acc_mg),
        (
            "peak 5-10 s",
            p.peak_abs_acc_mg_5_10.unwrap(),
            s.peak_abs_acc_mg_5_10.unwrap(),
        ),
        (
            "rms 5-10 s",
            p.rms_abs_acc_mg_5_10.unwrap(),
            s.rms_abs_acc_mg_5_10.unwrap(),
        ),
    ];
    for (name, planar_mg, spatial_mg) in figures {
        let error = (spatial_mg - planar_mg).abs() / planar_mg;
        eprintln!("{name}: {spatial_mg} mg vs planar {planar_mg} mg, relative {error:e}");
        // Held-sledge bound 2.4e-8 plus both integrations at rtol 1e-10 (~1e-8 on |a|).
        assert!(
            error <= 1e-6,
            "{name}: {spatial_mg} vs {planar_mg} ({error:e})"
        );
    }
    // The motion stays in the plane and the loops closed.
    let lateral = run
        .samples
        .iter()
        .fold(0.0_f64, |m, s| m.max(s.cabin_acceleration[1].abs()));
    assert!(
        lateral <= 1e-9,
        "out-of-plane cabin acceleration {lateral:e} m/s²"
    );
    let residual = run
        .samples
        .iter()
        .fold(0.0_f64, |m, s| m.max(s.closing_residual));
    assert!(residual <= 1e-10, "closing residual {residual:e} m");
    eprintln!("{} Radau steps, {:.1} s", run.steps, run.comfort.wall_s);
}
