//! The driven slider-crank's motion and its closed-form slider kinematics, derived by hand: the
//! independent reference of `driven_slider_crank.rs` (motion of `t`) and
//! `input_driven_slider_crank.rs` (the same motion given by inputs). The parameters are those
//! of `specs/driven_slider_crank.toml` and `specs/input_driven_slider_crank.toml`.

/// Crank radius (m).
pub const R: f64 = 0.1;
/// Rod length (m).
pub const L: f64 = 0.3;
/// Mean crank speed (rad/s).
pub const OMEGA: f64 = 12.0;
/// Amplitude of the crank's oscillation about `ω t` (rad).
pub const B: f64 = 0.2;
/// Its angular frequency (rad/s).
pub const NU: f64 = 5.0;

/// `(φ, φ̇, φ̈)` at `t` (rad, rad/s, rad/s²): `φ = ω t + B sin(ν t)`.
pub fn crank(t: f64) -> (f64, f64, f64) {
    (
        OMEGA * t + B * (NU * t).sin(),
        OMEGA + B * NU * (NU * t).cos(),
        -B * NU * NU * (NU * t).sin(),
    )
}

/// The slider position (m), velocity (m/s) and acceleration (m/s²) for a crank at
/// `(φ, φ̇, φ̈)`: `x_s = r cos φ + w`, `w = √(L² − r² sin² φ)`, `ẋ_s = x_s′ φ̇`,
/// `ẍ_s = x_s″ φ̇² + x_s′ φ̈`.
pub fn slider(phi: f64, phid: f64, phidd: f64) -> [f64; 3] {
    let (s, c) = phi.sin_cos();
    let w = (L * L - R * R * s * s).sqrt();
    let x = R * c + w;
    let x1 = -R * s - R * R * s * c / w;
    let x2 = -R * c - R * R * (c * c - s * s) / w - R.powi(4) * s * s * c * c / w.powi(3);
    [x, x1 * phid, x2 * phid * phid + x1 * phidd]
}
