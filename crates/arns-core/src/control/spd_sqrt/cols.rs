//! Column-array kernels of the square root (`x[j][i]` = element (i, j)).

use super::Cols;

pub(super) fn identity<const C: usize>() -> Cols<C> {
    let mut x = [[0.0; C]; C];
    for (i, col) in x.iter_mut().enumerate() {
        col[i] = 1.0;
    }
    x
}

/// out = x y for column arrays (out[j] = Σ_k x[k] y[j][k]).
#[inline(always)]
pub(super) fn mul<const C: usize>(x: &Cols<C>, y: &Cols<C>, out: &mut Cols<C>) {
    for (oj, yj) in out.iter_mut().zip(y) {
        *oj = [0.0; C];
        for (xk, ykj) in x.iter().zip(yj) {
            for (o, xik) in oj.iter_mut().zip(xk) {
                *o += xik * ykj;
            }
        }
    }
}

pub(super) fn transpose<const C: usize>(x: &Cols<C>, out: &mut Cols<C>) {
    for (j, col) in out.iter_mut().enumerate() {
        for (i, o) in col.iter_mut().enumerate() {
            *o = x[i][j];
        }
    }
}

/// Σ_k x_k y_k, ascending k.
#[inline(always)]
pub(super) fn dot<const C: usize>(x: &[f64; C], y: &[f64; C]) -> f64 {
    let mut acc = 0.0;
    for (a, b) in x.iter().zip(y) {
        acc += a * b;
    }
    acc
}
