//! Continuous algebraic Riccati equation (CARE):
//! AᵀP + PA − PBR⁻¹BᵀP + Q = 0 (seed paper eqs. 7/21).
//!
//! nalgebra has no Schur reordering, so Laub's method is not available; the
//! solver uses the matrix sign function of the Hamiltonian
//! H = [[A, −BR⁻¹Bᵀ], [−Q, −Aᵀ]] (Newton iteration with determinant
//! scaling), whose stable invariant subspace [I; P] gives the stabilising
//! solution, then polishes P with Newton–Kleinman steps (each a Lyapunov
//! equation solved through its Kronecker form, fine for the small n of
//! guidance models). Sign-function method: Roberts (1980), Byers (1987) for
//! the determinant scaling; Newton–Kleinman: Kleinman (1968).

use nalgebra::DMatrix;
use thiserror::Error;

/// Why no stabilising solution was returned.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RiccatiError {
    #[error("matrix dimensions do not fit: {0}")]
    Dimensions(String),
    #[error("R must be symmetric positive definite")]
    RNotPositiveDefinite,
    #[error("Q must be symmetric positive semi-definite")]
    QNotPositiveSemiDefinite,
    #[error(
        "no stabilising solution: the Hamiltonian has eigenvalues on or near the imaginary axis \
         (is (A, B) stabilisable and (A, Q) detectable?)"
    )]
    NoStabilizingSolution,
}

/// The stabilising solution P of the CARE and the optimal gain K = R⁻¹BᵀP.
#[derive(Debug, Clone, PartialEq)]
pub struct CareSolution {
    pub p: DMatrix<f64>,
    pub k: DMatrix<f64>,
}

/// Residual AᵀP + PA − PBR⁻¹BᵀP + Q.
pub fn care_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> DMatrix<f64> {
    let r_inv = r.clone().try_inverse().unwrap_or_else(|| DMatrix::from_element(r.nrows(), r.ncols(), f64::NAN));
    a.transpose() * p + p * a - p * b * r_inv * b.transpose() * p + q
}

/// Solves the CARE for the stabilising P.
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<CareSolution, RiccatiError> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) || n == 0 {
        return Err(RiccatiError::Dimensions(format!(
            "A {:?}, B {:?}, Q {:?}, R {:?}",
            a.shape(),
            b.shape(),
            q.shape(),
            r.shape()
        )));
    }
    if !is_symmetric(r) || r.clone().cholesky().is_none() {
        return Err(RiccatiError::RNotPositiveDefinite);
    }
    if !is_symmetric(q) {
        return Err(RiccatiError::QNotPositiveSemiDefinite);
    }
    let q_scale = q.amax().max(1.0);
    if q.clone().symmetric_eigen().eigenvalues.min() < -1e-12 * q_scale {
        return Err(RiccatiError::QNotPositiveSemiDefinite);
    }
    let r_inv = r.clone().try_inverse().ok_or(RiccatiError::RNotPositiveDefinite)?;
    let g = b * &r_inv * b.transpose();

    // Hamiltonian.
    let mut h = DMatrix::<f64>::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));

    let w = matrix_sign(h)?;
    let eye = DMatrix::<f64>::identity(n, n);
    let w11 = w.view((0, 0), (n, n)).clone_owned();
    let w12 = w.view((0, n), (n, n)).clone_owned();
    let w21 = w.view((n, 0), (n, n)).clone_owned();
    let w22 = w.view((n, n), (n, n)).clone_owned();
    // (W + I)[I; P] = 0  ⇒  [W12; W22 + I] P = −[W11 + I; W21].
    let mut lhs = DMatrix::<f64>::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n)).copy_from(&w12);
    lhs.view_mut((n, 0), (n, n)).copy_from(&(w22 + &eye));
    let mut rhs = DMatrix::<f64>::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n)).copy_from(&(-(w11 + &eye)));
    rhs.view_mut((n, 0), (n, n)).copy_from(&(-w21));
    let p = lhs.svd(true, true).solve(&rhs, 1e-14).map_err(|_| RiccatiError::NoStabilizingSolution)?;
    let mut p = symmetrize(&p);

    // Newton–Kleinman polishing.
    for _ in 0..4 {
        let k = &r_inv * b.transpose() * &p;
        let ak = a - b * &k;
        let rhs = -(q + k.transpose() * r * &k);
        let next = symmetrize(&solve_lyapunov(&ak, &rhs).ok_or(RiccatiError::NoStabilizingSolution)?);
        let change = (&next - &p).amax();
        p = next;
        if change <= 1e-15 * p.amax().max(1.0) {
            break;
        }
    }
    if p.iter().any(|x| !x.is_finite()) {
        return Err(RiccatiError::NoStabilizingSolution);
    }
    let k = &r_inv * b.transpose() * &p;
    // The solution must stabilise: all closed-loop eigenvalues in the open left half-plane.
    let closed = a - b * &k;
    let stable = closed.complex_eigenvalues().iter().all(|l| l.re < 0.0);
    if !stable {
        return Err(RiccatiError::NoStabilizingSolution);
    }
    Ok(CareSolution { p, k })
}

fn is_symmetric(m: &DMatrix<f64>) -> bool {
    let scale = m.amax().max(1.0);
    (m - m.transpose()).amax() <= 1e-12 * scale && m.iter().all(|x| x.is_finite())
}

fn symmetrize(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// sign(H) by the scaled Newton iteration Z ← (Z/c + c·Z⁻¹)/2, c = |det Z|^(1/2n).
fn matrix_sign(mut z: DMatrix<f64>) -> Result<DMatrix<f64>, RiccatiError> {
    let dim = z.nrows() as f64;
    for _ in 0..100 {
        let det = z.determinant();
        if !(det.is_finite() && det != 0.0) {
            return Err(RiccatiError::NoStabilizingSolution);
        }
        let c = det.abs().powf(1.0 / dim);
        let inv = z.clone().try_inverse().ok_or(RiccatiError::NoStabilizingSolution)?;
        let next = (&z / c + inv * c) * 0.5;
        let change = (&next - &z).norm();
        let size = next.norm();
        z = next;
        if change <= 1e-13 * size {
            return Ok(z);
        }
    }
    Err(RiccatiError::NoStabilizingSolution)
}

/// Solves AᵀX + XA = C through (I ⊗ Aᵀ + Aᵀ ⊗ I)·vec(X) = vec(C) (column-major vec).
fn solve_lyapunov(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let at = a.transpose();
    let kron = eye.kronecker(&at) + at.kronecker(&eye);
    let vec_c = DMatrix::from_column_slice(n * n, 1, c.as_slice());
    let x = kron.lu().solve(&vec_c)?;
    Some(DMatrix::from_column_slice(n, n, x.as_slice()))
}

/// The double-integrator error model of the seed paper (eq. 12):
/// x = [d, ḋ], A = [[0, 1], [0, 0]], B = [0, 1]ᵀ.
pub fn double_integrator() -> (DMatrix<f64>, DMatrix<f64>) {
    (DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]), DMatrix::from_row_slice(2, 1, &[0.0, 1.0]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's closed form, eqs. (22)–(25), with Q = diag(q1², q2²), R = 1.
    fn closed_form(q1: f64, q2: f64) -> DMatrix<f64> {
        let p22 = (2.0 * q1 + q2 * q2).sqrt();
        DMatrix::from_row_slice(2, 2, &[q1 * p22, q1, q1, p22])
    }

    #[test]
    fn double_integrator_identity_weights() {
        let (a, b) = double_integrator();
        let q = DMatrix::identity(2, 2);
        let r = DMatrix::identity(1, 1);
        let s = solve_care(&a, &b, &q, &r).unwrap();
        let sqrt3 = 3f64.sqrt();
        let expected = DMatrix::from_row_slice(2, 2, &[sqrt3, 1.0, 1.0, sqrt3]);
        assert!((&s.p - expected).amax() < 1e-12, "{}", s.p);
        assert!((s.k[(0, 0)] - 1.0).abs() < 1e-12 && (s.k[(0, 1)] - sqrt3).abs() < 1e-12);
        assert!(care_residual(&a, &b, &q, &r, &s.p).amax() < 1e-12);
    }

    #[test]
    fn matches_paper_closed_form_eqs_22_to_25() {
        let (a, b) = double_integrator();
        let r = DMatrix::identity(1, 1);
        for &(q1, q2) in
            &[(1.0, 1.0), (2.0, 1.0), (0.5, 1.0), (1e-3, 1.0), (1e3, 0.0), (1e4, 1.0), (3.7, 2.2), (1.0, 10f64.sqrt())]
        {
            let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![q1 * q1, q2 * q2]));
            let s = solve_care(&a, &b, &q, &r).unwrap();
            let cf = closed_form(q1, q2);
            let scale = cf.amax().max(1.0);
            assert!((&s.p - &cf).amax() <= 1e-9 * scale, "q1={q1} q2={q2}: {} vs {}", s.p, cf);
            let res = care_residual(&a, &b, &q, &r, &s.p).amax();
            assert!(res <= 1e-9 * scale.powi(2), "q1={q1} q2={q2}: residual {res}");
            // det P = q1(q1 + q2²) > 0 (paper after eq. 25).
            let det = s.p.determinant();
            assert!((det - q1 * (q1 + q2 * q2)).abs() <= 1e-9 * scale * scale);
        }
    }

    #[test]
    fn general_system_residual_is_tiny() {
        // A non-trivial 3-state, 2-input system (open-loop unstable).
        let a = DMatrix::from_row_slice(3, 3, &[0.2, 1.0, 0.0, 0.0, -0.3, 1.0, 0.5, 0.0, 0.1]);
        let b = DMatrix::from_row_slice(3, 2, &[0.0, 1.0, 1.0, 0.0, 0.3, 0.2]);
        let q = DMatrix::from_row_slice(3, 3, &[2.0, 0.3, 0.0, 0.3, 1.0, 0.1, 0.0, 0.1, 0.5]);
        let r = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.1, 2.0]);
        let s = solve_care(&a, &b, &q, &r).unwrap();
        assert!(care_residual(&a, &b, &q, &r, &s.p).amax() < 1e-11);
        assert!(s.p.clone().cholesky().is_some(), "P must be positive definite");
    }

    #[test]
    fn undetectable_weights_are_an_error() {
        // Q = diag(0, 1): d is not seen by the cost; no stabilising solution.
        let (a, b) = double_integrator();
        let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.0, 1.0]));
        let r = DMatrix::identity(1, 1);
        assert_eq!(solve_care(&a, &b, &q, &r), Err(RiccatiError::NoStabilizingSolution));
    }

    #[test]
    fn rejects_bad_weights() {
        let (a, b) = double_integrator();
        let q = DMatrix::identity(2, 2);
        assert_eq!(solve_care(&a, &b, &q, &DMatrix::from_element(1, 1, 0.0)), Err(RiccatiError::RNotPositiveDefinite));
        let neg = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![-1.0, 1.0]));
        assert_eq!(solve_care(&a, &b, &neg, &DMatrix::identity(1, 1)), Err(RiccatiError::QNotPositiveSemiDefinite));
        assert!(matches!(
            solve_care(&a, &b, &DMatrix::identity(3, 3), &DMatrix::identity(1, 1)),
            Err(RiccatiError::Dimensions(_))
        ));
    }
}
