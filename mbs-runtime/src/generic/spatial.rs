//! Small fixed-size vector and matrix algebra over [`Real`]: 3-vectors `[S; 3]` and row-major
//! 3×3 matrices `[[S; 3]; 3]`.
//!
//! nalgebra's `Vector3`/`Matrix3` would need the dual number to implement its whole scalar
//! trait hierarchy (num-traits, simba); the dozen operations below are simpler to own.

use super::real::Real;

/// A 3-vector (world or frame components).
pub(crate) type Vec3<S> = [S; 3];
/// A row-major 3×3 matrix.
pub(crate) type Mat3<S> = [[S; 3]; 3];

/// The zero vector.
pub(crate) fn zero3<S: Real>() -> Vec3<S> {
    [S::zero(); 3]
}

/// The identity matrix.
pub(crate) fn identity<S: Real>() -> Mat3<S> {
    let (o, z) = (S::constant(1.0), S::zero());
    [[o, z, z], [z, o, z], [z, z, o]]
}

/// `a + b`
pub(crate) fn add<S: Real>(a: Vec3<S>, b: Vec3<S>) -> Vec3<S> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a − b`
pub(crate) fn sub<S: Real>(a: Vec3<S>, b: Vec3<S>) -> Vec3<S> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `s a`
pub(crate) fn scale<S: Real>(s: S, a: Vec3<S>) -> Vec3<S> {
    [s * a[0], s * a[1], s * a[2]]
}

/// `a · b`
pub(crate) fn dot<S: Real>(a: Vec3<S>, b: Vec3<S>) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a × b`
pub(crate) fn cross<S: Real>(a: Vec3<S>, b: Vec3<S>) -> Vec3<S> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `A x`
pub(crate) fn mat_vec<S: Real>(a: &Mat3<S>, x: Vec3<S>) -> Vec3<S> {
    [dot(a[0], x), dot(a[1], x), dot(a[2], x)]
}

/// `Aᵀ x`
pub(crate) fn mat_t_vec<S: Real>(a: &Mat3<S>, x: Vec3<S>) -> Vec3<S> {
    let mut out = zero3();
    for (i, row) in a.iter().enumerate() {
        for (o, &aij) in out.iter_mut().zip(row) {
            *o += aij * x[i];
        }
    }
    out
}

/// `A B`
pub(crate) fn mat_mul<S: Real>(a: &Mat3<S>, b: &Mat3<S>) -> Mat3<S> {
    let mut out = [[S::zero(); 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    out
}

/// `Aᵀ`
pub(crate) fn transpose<S: Real>(a: &Mat3<S>) -> Mat3<S> {
    let mut out = *a;
    for (i, row) in a.iter().enumerate() {
        for (j, &aij) in row.iter().enumerate() {
            out[j][i] = aij;
        }
    }
    out
}

/// `A + B`
pub(crate) fn mat_add<S: Real>(a: &Mat3<S>, b: &Mat3<S>) -> Mat3<S> {
    let mut out = *a;
    for (o, r) in out.iter_mut().zip(b) {
        *o = add(*o, *r);
    }
    out
}

/// `A − B`
pub(crate) fn mat_sub<S: Real>(a: &Mat3<S>, b: &Mat3<S>) -> Mat3<S> {
    let mut out = *a;
    for (o, r) in out.iter_mut().zip(b) {
        *o = sub(*o, *r);
    }
    out
}

/// The cross-product matrix `ã` with `ã x = a × x`.
pub(crate) fn skew<S: Real>(a: Vec3<S>) -> Mat3<S> {
    let z = S::zero();
    [[z, -a[2], a[1]], [a[2], z, -a[0]], [-a[1], a[0], z]]
}

/// `½ vee(X − Xᵀ)`: the axial vector of the skew-symmetric part of `X`.
pub(crate) fn half_vee_antisymmetric<S: Real>(x: &Mat3<S>) -> Vec3<S> {
    let h = S::constant(0.5);
    [
        h * (x[2][1] - x[1][2]),
        h * (x[0][2] - x[2][0]),
        h * (x[1][0] - x[0][1]),
    ]
}

/// The elementary rotation about axis `axis` (0, 1, 2 = x, y, z) by `angle` (rad), right-handed:
/// about y `[[c, 0, s], [0, 1, 0], [−s, 0, c]]`.
pub(crate) fn elementary_rotation<S: Real>(axis: usize, angle: S) -> Mat3<S> {
    let (s, c) = angle.sin_cos();
    let (o, z) = (S::constant(1.0), S::zero());
    match axis {
        0 => [[o, z, z], [z, c, -s], [z, s, c]],
        1 => [[c, z, s], [z, o, z], [-s, z, c]],
        _ => [[c, -s, z], [s, c, z], [z, z, o]],
    }
}

/// Column `j` of `A`.
pub(crate) fn column<S: Real>(a: &Mat3<S>, j: usize) -> Vec3<S> {
    [a[0][j], a[1][j], a[2][j]]
}
