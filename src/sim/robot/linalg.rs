//! Small dense linear algebra shared by the reduced-coordinate engines ([`super::planar`],
//! [`super::floating`]): the Cholesky factor of a fixed-size symmetric positive definite matrix
//! and the solve with it, in plain `f64` arithmetic in a fixed order (the same bits natively and
//! in wasm).

// Index loops over matrix entries read as the linear algebra they are.
#![allow(clippy::needless_range_loop)]

/// Factors the symmetric positive definite `a` in place into its lower Cholesky factor; false if
/// it is not positive definite.
pub fn cholesky_factor<const N: usize>(a: &mut [[f64; N]; N]) -> bool {
    for j in 0..N {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j][j] = d;
        for i in j + 1..N {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / d;
        }
    }
    true
}

/// Solves L Lᵀ x = b in place, `l` from [`cholesky_factor`].
pub fn cholesky_solve<const N: usize>(l: &[[f64; N]; N], b: &mut [f64; N]) {
    for i in 0..N {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * b[k];
        }
        b[i] = s / l[i][i];
    }
    for i in (0..N).rev() {
        let mut s = b[i];
        for k in i + 1..N {
            s -= l[k][i] * b[k];
        }
        b[i] = s / l[i][i];
    }
}
