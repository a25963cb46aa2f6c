//! LU factorisation with partial pivoting of a fixed-size matrix's leading
//! block: RODAS's W = I/(γh) − J, solved once per stage.

use nalgebra::{SMatrix, SVector};

/// LU factorisation with partial pivoting of the leading n × n block (the
/// padding rows and columns of W are the identity scaled and stay apart).
pub(crate) struct Lu<const N: usize> {
    m: SMatrix<f64, N, N>,
    piv: [usize; N],
    n: usize,
}

impl<const N: usize> Lu<N> {
    /// Factorises the leading n × n block of m; `None` if it is singular.
    pub(crate) fn new(mut m: SMatrix<f64, N, N>, n: usize) -> Option<Self> {
        let n = n.min(N);
        let mut piv = [0usize; N];
        for (i, p) in piv.iter_mut().enumerate() {
            *p = i;
        }
        for c in 0..n {
            let mut p = c;
            for r in c + 1..n {
                if m[(r, c)].abs() > m[(p, c)].abs() {
                    p = r;
                }
            }
            if !(m[(p, c)].abs() > 0.0) {
                return None;
            }
            if p != c {
                m.swap_rows(p, c);
                piv.swap(p, c);
            }
            let inv = 1.0 / m[(c, c)];
            for r in c + 1..n {
                let f = m[(r, c)] * inv;
                m[(r, c)] = f;
                for cc in c + 1..n {
                    let v = m[(c, cc)];
                    m[(r, cc)] -= f * v;
                }
            }
        }
        Some(Lu { m, piv, n })
    }

    /// x with W x = b.
    pub(crate) fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        let n = self.n;
        let mut x = SVector::<f64, N>::zeros();
        for i in 0..n {
            x[i] = b[self.piv[i]];
        }
        for i in 0..n {
            for j in 0..i {
                let v = self.m[(i, j)] * x[j];
                x[i] -= v;
            }
        }
        for i in (0..n).rev() {
            for j in i + 1..n {
                let v = self.m[(i, j)] * x[j];
                x[i] -= v;
            }
            x[i] /= self.m[(i, i)];
        }
        // The padding: W is diagonal there.
        for i in n..N {
            x[i] = b[i] / self.m[(i, i)];
        }
        x
    }
}
