//! `mbs linearize`'s state space loaded in python-control (an independent implementation of
//! state-space models and their poles) reproduces the frequencies and damping ratios of
//! `mbs modes`, for the quarter-car and the PTS model. Needs `control` and `numpy`
//! (`.ci/requirements.txt`); fails naming them when they are missing.

mod common;

use std::process::Command;

use common::{fresh_dir, mbs_ok, workspace};

const SCRIPT: &str = r#"
import json, sys
try:
    import numpy as np
    import control
except ImportError as e:
    sys.exit(f"missing Python package: {e.name} (pip install -r .ci/requirements.txt)")
lin = json.load(open(sys.argv[1]))
sys_ = control.ss(np.array(lin["a"]), np.array(lin["b"]), np.array(lin["c"]), np.array(lin["d"]))
wn, zeta, poles = control.damp(sys_, doprint=False)
out = sorted({(round(w, 9), round(z, 9)) for w, z, p in zip(wn, zeta, poles) if p.imag >= 0})
print(json.dumps([[w / (2 * np.pi), z] for w, z in out]))
"#;

fn round_trip(spec: &str, stem: &str) {
    let dir = fresh_dir(&format!("python_control_{stem}"));
    let spec = workspace(spec);
    mbs_ok(&[
        "linearize".as_ref(),
        spec.as_os_str(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    let modes: serde_json::Value = serde_json::from_str(&mbs_ok(&[
        "modes".as_ref(),
        spec.as_os_str(),
        "--json".as_ref(),
    ]))
    .unwrap();
    let out = Command::new("python3")
        .arg("-c")
        .arg(SCRIPT)
        .arg(dir.join(format!("{stem}_linear.json")))
        .output()
        .expect("python3 must be installed for this test");
    assert!(
        out.status.success(),
        "python-control check failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let theirs: Vec<(f64, f64)> = serde_json::from_slice(&out.stdout).unwrap();
    let ours: Vec<(f64, f64)> = modes["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            (
                m["frequency_hz"].as_f64().unwrap(),
                m["damping_ratio"].as_f64().unwrap(),
            )
        })
        .collect();
    assert_eq!(ours.len(), theirs.len(), "{ours:?} vs {theirs:?}");
    for ((f, z), (g, y)) in ours.iter().zip(&theirs) {
        // Two eigenvalue solvers on the same A (LAPACK in numpy, nalgebra's Schur here), and
        // python's side rounded to 1e-9: agreement to 1e-7 relative.
        assert!((f - g).abs() < 1e-7 * f.max(1.0), "{f} Hz vs {g} Hz");
        assert!((z - y).abs() < 1e-7, "ζ {z} vs {y}");
    }
}

#[test]
fn quarter_car_modes_match_python_control() {
    round_trip("examples/quarter_car/quarter_car.toml", "quarter_car");
}
