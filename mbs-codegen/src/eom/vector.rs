//! Three-vector and 3×3-matrix algebra over arena expressions, skipping exact zeros so that a
//! planar model (whose y-components and off-plane rotations are exact zeros) stays small.

use crate::symbolic::{Arena, ExprId};

/// A spatial vector `[x, y, z]` of expressions.
pub type Vec3 = [ExprId; 3];

/// A 3×3 matrix of expressions, row-major (`m[row][column]`).
pub type Mat3 = [[ExprId; 3]; 3];

/// `a + b`, without building a node when either side is an exact zero.
pub fn add(arena: &mut Arena, a: ExprId, b: ExprId) -> ExprId {
    if arena.is_zero(a) {
        b
    } else if arena.is_zero(b) {
        a
    } else {
        arena.add(a, b)
    }
}

/// `a − b`, without building a node when either side is an exact zero.
pub fn sub(arena: &mut Arena, a: ExprId, b: ExprId) -> ExprId {
    if arena.is_zero(b) {
        a
    } else if arena.is_zero(a) {
        arena.neg(b)
    } else {
        arena.sub(a, b)
    }
}

/// `a · b`, an exact zero when either factor is one, and the other factor when one is `1`.
pub fn mul(arena: &mut Arena, a: ExprId, b: ExprId) -> ExprId {
    if arena.is_zero(a) || arena.is_zero(b) {
        return arena.zero();
    }
    match (arena.as_number(a), arena.as_number(b)) {
        (Some(x), _) if x == 1.0 => b,
        (_, Some(x)) if x == 1.0 => a,
        _ => arena.mul(a, b),
    }
}

/// The sum of the non-zero terms (an exact zero for none).
pub fn sum(arena: &mut Arena, terms: &[ExprId]) -> ExprId {
    let nonzero: Vec<ExprId> = terms.iter().copied().filter(|&t| !arena.is_zero(t)).collect();
    match nonzero.as_slice() {
        [] => arena.zero(),
        [single] => *single,
        _ => arena.sum(&nonzero),
    }
}

/// `Σ a_i b_i` over the pairs where neither factor is an exact zero.
pub fn dot_terms(arena: &mut Arena, a: &[ExprId], b: &[ExprId]) -> ExprId {
    let products: Vec<ExprId> = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| mul(arena, x, y))
        .collect();
    sum(arena, &products)
}

/// The zero vector.
pub fn zero(arena: &mut Arena) -> Vec3 {
    let z = arena.zero();
    [z, z, z]
}

/// The identity matrix.
pub fn identity(arena: &mut Arena) -> Mat3 {
    let (z, o) = (arena.zero(), arena.one());
    [[o, z, z], [z, o, z], [z, z, o]]
}

/// Whether every component is an exact zero.
pub fn is_zero(arena: &Arena, v: &Vec3) -> bool {
    v.iter().all(|&c| arena.is_zero(c))
}

/// `a + b`
pub fn vadd(arena: &mut Arena, a: &Vec3, b: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| add(arena, a[i], b[i]))
}

/// `a − b`
pub fn vsub(arena: &mut Arena, a: &Vec3, b: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| sub(arena, a[i], b[i]))
}

/// `s · v`
pub fn scale(arena: &mut Arena, s: ExprId, v: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| mul(arena, s, v[i]))
}

/// `a · b`
pub fn dot(arena: &mut Arena, a: &Vec3, b: &Vec3) -> ExprId {
    dot_terms(arena, a, b)
}

/// `a × b`
pub fn cross(arena: &mut Arena, a: &Vec3, b: &Vec3) -> Vec3 {
    let component = |arena: &mut Arena, i: usize, j: usize| {
        let p = mul(arena, a[i], b[j]);
        let m = mul(arena, a[j], b[i]);
        sub(arena, p, m)
    };
    [
        component(arena, 1, 2),
        component(arena, 2, 0),
        component(arena, 0, 1),
    ]
}

/// `m v`
pub fn mat_vec(arena: &mut Arena, m: &Mat3, v: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| dot_terms(arena, &m[i], v))
}

/// `mᵀ v`
pub fn mat_t_vec(arena: &mut Arena, m: &Mat3, v: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| {
        let column = [m[0][i], m[1][i], m[2][i]];
        dot_terms(arena, &column, v)
    })
}

/// `a b`
pub fn mat_mul(arena: &mut Arena, a: &Mat3, b: &Mat3) -> Mat3 {
    [0, 1, 2].map(|i| {
        [0, 1, 2].map(|j| {
            let column = [b[0][j], b[1][j], b[2][j]];
            dot_terms(arena, &a[i], &column)
        })
    })
}

/// `aᵀ`
pub fn transpose(m: &Mat3) -> Mat3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[j][i]))
}

/// The elementary rotation about coordinate axis `axis` (0, 1, 2 for x, y, z) by `angle`, the
/// right-handed matrix mapping rotated-frame coordinates to the original frame's.
pub fn elementary_rotation(arena: &mut Arena, axis: usize, angle: ExprId) -> Mat3 {
    let (c, s) = (arena.cos(angle), arena.sin(angle));
    let ns = arena.neg(s);
    let (z, o) = (arena.zero(), arena.one());
    match axis {
        0 => [[o, z, z], [z, c, ns], [z, s, c]],
        1 => [[c, z, s], [z, o, z], [ns, z, c]],
        _ => [[c, ns, z], [s, c, z], [z, z, o]],
    }
}

/// The symmetric inertia tensor from `[I_xx, I_yy, I_zz, I_xy, I_xz, I_yz]`.
pub fn inertia_tensor(entries: &[ExprId; 6]) -> Mat3 {
    let [xx, yy, zz, xy, xz, yz] = *entries;
    [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
}

/// `½ vee(a − aᵀ)`: the axial vector of the skew part of `a`.
pub fn skew_axial(arena: &mut Arena, a: &Mat3) -> Vec3 {
    let half = arena.num(0.5);
    let pairs = [(2, 1), (0, 2), (1, 0)];
    pairs.map(|(i, j)| {
        let d = sub(arena, a[i][j], a[j][i]);
        mul(arena, half, d)
    })
}
