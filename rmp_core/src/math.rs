//! SO(3) toolbox: the hat and vee maps, the exponential map and the inverse of its
//! right-trivialised differential, projection onto SO(3), and rotation checks.
//!
//! Conventions follow the paper: `Ω^×` is the cross-product matrix (`Ω^× v = Ω × v`),
//! and body-frame kinematics read `Ṙ = R Ω^×` (eqs. 1, 2).

use crate::lanes::Real;
use nalgebra::{Matrix3, Vector3};

/// Tolerance for [`is_rotation`] used to validate user-supplied rotations:
/// `‖RᵀR − I‖_F ≤ ROTATION_TOL` and `|det R − 1| ≤ ROTATION_TOL`.
pub const ROTATION_TOL: f64 = 1e-6;

/// Below this `|θ|²` the exponential map and `dexp⁻¹` use Taylor series that are exact
/// to round-off, avoiding trigonometric functions in the integrator's hot path.
const SERIES_T2: f64 = 1e-2;

/// Whether `|θ|² = t2` takes the trigonometric formulas: not below [`SERIES_T2`], NaN
/// included (as the `else` of `if t2 < SERIES_T2`).
#[inline(always)]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must count as past the series
fn past_series(t2: f64) -> bool {
    !(t2 < SERIES_T2)
}

/// The hat map `v ↦ v^×`, with `v^× w = v × w`.
///
/// # Example
/// ```
/// use nalgebra::Vector3;
/// use rmp_core::math::hat;
/// let (v, w) = (Vector3::new(1.0, 2.0, 3.0), Vector3::new(-0.5, 0.1, 2.0));
/// assert!((hat(&v) * w - v.cross(&w)).norm() < 1e-15);
/// ```
#[inline]
pub fn hat(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The vee map, inverse of [`hat`] on skew-symmetric matrices (it reads the
/// skew part of any matrix: `vee(M) = vee((M − Mᵀ)/2)`).
///
/// # Example
/// ```
/// use nalgebra::Vector3;
/// use rmp_core::math::{hat, vee};
/// let v = Vector3::new(0.3, -1.0, 2.5);
/// assert_eq!(vee(&hat(&v)), v);
/// ```
#[inline]
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(0.5 * (m[(2, 1)] - m[(1, 2)]), 0.5 * (m[(0, 2)] - m[(2, 0)]), 0.5 * (m[(1, 0)] - m[(0, 1)]))
}

/// The exponential map of SO(3) (Rodrigues' formula): `exp(θ^×)` rotates by `|θ|`
/// about `θ/|θ|`. Near `θ = 0` the coefficients use their Taylor series, so the
/// result is orthogonal to round-off for every `θ`.
///
/// # Example
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use rmp_core::math::so3_exp;
/// use std::f64::consts::PI;
/// let r = so3_exp(&Vector3::new(0.0, PI, 0.0)); // half turn about e2
/// assert!((r - Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, -1.0))).norm() < 1e-15);
/// assert_eq!(so3_exp(&Vector3::zeros()), Matrix3::identity()); // the edge case
/// ```
#[inline]
pub fn so3_exp(theta: &Vector3<f64>) -> Matrix3<f64> {
    so3_exp_of(theta)
}

/// [`so3_exp`] for any [`Real`]: lanes with `|θ|² ≥ SERIES_T2` (or NaN) take the
/// trigonometric formula one by one, in `f64`.
#[inline(always)]
pub(crate) fn so3_exp_of<T: Real>(theta: &Vector3<T>) -> Matrix3<T> {
    let t2 = theta.dot(theta);
    let c = |x: f64| T::splat(x);
    let one = T::one();
    // sin t / t and (1 − cos t)/t² by their Taylor series through t⁸: for t² < 0.01 the
    // first omitted terms, t¹⁰/11! and t¹⁰/12!, are below 3e-18, under round-off.
    // An env step (|θ| = h |Ω|, h = 0.01 s) takes this branch while |Ω| < 10 rad/s.
    let mut a = one
        - t2 * c(1.0 / 6.0)
            * (one - t2 * c(1.0 / 20.0) * (one - t2 * c(1.0 / 42.0) * (one - t2 * c(1.0 / 72.0))));
    let mut b = c(0.5)
        * (one
            - t2 * c(1.0 / 12.0)
                * (one - t2 * c(1.0 / 30.0) * (one - t2 * c(1.0 / 56.0) * (one - t2 * c(1.0 / 90.0)))));
    if T::any_lane(t2, past_series) {
        so3_exp_trig(t2, &mut a, &mut b);
    }
    // exp(θ^×) = I + a θ^× + b (θ^×)², with (θ^×)² = θθᵀ − |θ|² I.
    let (x, y, z) = (theta.x, theta.y, theta.z);
    let d = one - b * t2;
    Matrix3::new(
        d + b * x * x,
        b * x * y - a * z,
        b * x * z + a * y,
        b * x * y + a * z,
        d + b * y * y,
        b * y * z - a * x,
        b * x * z - a * y,
        b * y * z + a * x,
        d + b * z * z,
    )
}

/// The coefficients of [`so3_exp_of`] for the lanes past the series.
#[cold]
#[inline(never)]
fn so3_exp_trig<T: Real>(t2: T, a: &mut T, b: &mut T) {
    for i in 0..T::LANES {
        let t2 = t2.lane(i);
        if past_series(t2) {
            let t = t2.sqrt();
            a.set_lane(i, t.sin() / t);
            b.set_lane(i, (1.0 - t.cos()) / t2);
        }
    }
}

/// Inverse of the right-trivialised differential of `exp`: if `R(t) = R₀ exp(θ(t)^×)`
/// and `Ṙ = R Ω^×`, then `θ̇ = dexp_inv(θ, Ω) = Ω + ½ θ×Ω + c(|θ|) θ×(θ×Ω)` with
/// `c(t) = 1/t² − (1 + cos t)/(2 t sin t)` (→ 1/12 as t → 0). This is what the
/// Runge–Kutta–Munthe-Kaas stages integrate.
///
/// # Example
/// ```
/// use nalgebra::Vector3;
/// use rmp_core::math::dexp_inv;
/// let w = Vector3::new(0.1, 0.2, 0.3);
/// assert_eq!(dexp_inv(&Vector3::zeros(), &w), w); // identity at θ = 0
/// // along θ itself the map is the identity
/// let th = Vector3::new(0.3, -0.2, 0.5);
/// assert!((dexp_inv(&th, &th) - th).norm() < 1e-15);
/// ```
#[inline]
pub fn dexp_inv(theta: &Vector3<f64>, omega: &Vector3<f64>) -> Vector3<f64> {
    dexp_inv_of(theta, omega)
}

/// [`dexp_inv`] for any [`Real`]: lanes with `|θ|² ≥ SERIES_T2` (or NaN) take the
/// trigonometric formula one by one, in `f64`.
#[inline(always)]
pub(crate) fn dexp_inv_of<T: Real>(theta: &Vector3<T>, omega: &Vector3<T>) -> Vector3<T> {
    let t2 = theta.dot(theta);
    let k = |x: f64| T::splat(x);
    // Taylor series through t⁶; the first omitted term t⁸/47 900 160 is below 3e-16
    // relative to 1/12 for t² < 0.01, and c multiplies a term O(t²) smaller than Ω.
    let mut c = k(1.0 / 12.0) + t2 * (k(1.0 / 720.0) + t2 * (k(1.0 / 30240.0) + t2 * k(1.0 / 1209600.0)));
    if T::any_lane(t2, past_series) {
        dexp_inv_trig(t2, &mut c);
    }
    let tw = theta.cross(omega);
    omega + tw * k(0.5) + theta.cross(&tw) * c
}

/// The coefficient of [`dexp_inv_of`] for the lanes past the series.
#[cold]
#[inline(never)]
fn dexp_inv_trig<T: Real>(t2: T, c: &mut T) {
    for i in 0..T::LANES {
        let t2 = t2.lane(i);
        if past_series(t2) {
            let t = t2.sqrt();
            c.set_lane(i, 1.0 / t2 - (1.0 + t.cos()) / (2.0 * t * t.sin()));
        }
    }
}

/// Frobenius norm of `RᵀR − I`: zero exactly on the orthogonal group.
///
/// # Example
/// ```
/// use nalgebra::Matrix3;
/// use rmp_core::math::orthogonality_error;
/// assert_eq!(orthogonality_error(&Matrix3::identity()), 0.0);
/// assert!(orthogonality_error(&(Matrix3::identity() * 1.1)) > 0.3);
/// ```
#[inline]
pub fn orthogonality_error(r: &Matrix3<f64>) -> f64 {
    (r.transpose() * r - Matrix3::identity()).norm()
}

/// Whether `r` is a rotation to within `tol`: orthogonal (`‖RᵀR − I‖_F ≤ tol`),
/// with determinant `1 ± tol`, and finite.
///
/// # Example
/// ```
/// use nalgebra::Matrix3;
/// use rmp_core::math::{is_rotation, ROTATION_TOL};
/// assert!(is_rotation(&Matrix3::identity(), ROTATION_TOL));
/// let reflection = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, -1.0));
/// assert!(!is_rotation(&reflection, ROTATION_TOL)); // orthogonal, det = −1
/// ```
pub fn is_rotation(r: &Matrix3<f64>, tol: f64) -> bool {
    r.iter().all(|x| x.is_finite()) && orthogonality_error(r) <= tol && (r.determinant() - 1.0).abs() <= tol
}

/// The rotation nearest to `m` in the Frobenius norm (the orthogonal polar
/// factor, from the SVD `m = U Σ Vᵀ`: `R = U diag(1, 1, det(UVᵀ)) Vᵀ`). Used for
/// the paper's `R_L(0)`, printed to four decimals (NOTES.md, erratum 4).
///
/// # Example
/// ```
/// use nalgebra::Matrix3;
/// use rmp_core::math::{project_to_so3, orthogonality_error};
/// let m = Matrix3::new(1.001, 0.002, 0.0, -0.001, 0.999, 0.0, 0.0, 0.0, 1.0);
/// let r = project_to_so3(&m);
/// assert!(orthogonality_error(&r) < 1e-14 && (r.determinant() - 1.0).abs() < 1e-14);
/// ```
pub fn project_to_so3(m: &Matrix3<f64>) -> Matrix3<f64> {
    let svd = m.svd(true, true);
    let (u, vt) = (svd.u.expect("u requested"), svd.v_t.expect("v_t requested"));
    let d = (u * vt).determinant().signum();
    u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt
}

/// The rotation of `angle` radians about the unit vector along `axis`.
///
/// # Example
/// ```
/// use nalgebra::Vector3;
/// use rmp_core::math::axis_angle;
/// let r = axis_angle(&Vector3::new(0.0, 0.0, 2.0), std::f64::consts::FRAC_PI_2);
/// assert!((r * Vector3::x() - Vector3::y()).norm() < 1e-15);
/// ```
pub fn axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    so3_exp(&(axis.normalize() * angle))
}
