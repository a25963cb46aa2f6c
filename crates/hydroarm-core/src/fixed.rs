//! Fixed-capacity vectors and matrices whose length is the arm's, not the
//! type's: an arm's q has n = (1 if it slews) + K entries, K its number of
//! links, known only once its description is loaded. They live inline (no
//! heap), so the real-time paths can return them by value.
//!
//! Inputs are taken as anything that views as `&[f64]` ([`AsCoords`]):
//! slices, arrays, `Vec<f64>`, nalgebra vectors and [`FixedVec`] itself.

use crate::prelude::*;
use core::fmt;
use core::ops::{Deref, DerefMut, Index, IndexMut};

/// Largest number of links K of an arm.
pub const MAX_LINKS: usize = 6;
/// Largest number of named points of an arm (linkage pins included).
pub const MAX_POINTS: usize = 64;
/// Largest number of active coordinates n = 1 + K (slew + strokes).
pub const MAX_COORDS: usize = MAX_LINKS + 1;
/// Largest number of dependent coordinates: four per loop (a four-bar has
/// the joint, cylinder, rocker and coupler angles).
pub const MAX_DEPENDENT: usize = 4 * MAX_LINKS;

/// A vector of at most `CAP` numbers, stored inline. Dereferences to
/// `[f64]` of its length.
#[derive(Clone, Copy, PartialEq)]
pub struct FixedVec<const CAP: usize> {
    data: [f64; CAP],
    len: usize,
}

/// A vector in q-space (q, q̇, q̈, τq): n ≤ [`MAX_COORDS`] entries.
pub type Coords = FixedVec<MAX_COORDS>;
/// A vector in z-space (dependent angles and their rates, λ):
/// ≤ [`MAX_DEPENDENT`] entries.
pub type Dependent = FixedVec<MAX_DEPENDENT>;

impl<const CAP: usize> FixedVec<CAP> {
    /// The capacity.
    pub const CAPACITY: usize = CAP;

    /// `len` zeros. `len` above the capacity is cut to it.
    #[inline]
    pub const fn zeros(len: usize) -> Self {
        FixedVec { data: [0.0; CAP], len: if len < CAP { len } else { CAP } }
    }

    /// A copy of `v`; `None` if it is longer than the capacity.
    #[inline]
    pub fn from_slice(v: &[f64]) -> Option<Self> {
        if v.len() > CAP {
            return None;
        }
        let mut out = Self::zeros(v.len());
        out.data[..v.len()].copy_from_slice(v);
        Some(out)
    }

    /// The entries as a slice.
    #[inline]
    pub fn as_slice(&self) -> &[f64] {
        &self.data[..self.len]
    }

    /// The entries as a mutable slice.
    #[inline]
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.data[..self.len]
    }

    /// Euclidean norm.
    #[inline]
    pub fn norm(&self) -> f64 {
        self.iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    /// Largest |a_i − b_i| (∞ if the lengths differ).
    pub fn max_abs_diff(&self, other: &(impl AsCoords + ?Sized)) -> f64 {
        let b = other.coords();
        if b.len() != self.len {
            return f64::INFINITY;
        }
        self.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
    }

    /// The entries as a fixed-size nalgebra vector, if the length is `N`.
    #[inline]
    pub fn to_svector<const N: usize>(&self) -> Option<nalgebra::SVector<f64, N>> {
        (self.len == N).then(|| nalgebra::SVector::<f64, N>::from_fn(|i, _| self.data[i]))
    }

    /// Appends a value (ignored when full; the callers size it first).
    #[inline]
    pub(crate) fn push(&mut self, x: f64) {
        if let Some(slot) = self.data.get_mut(self.len) {
            *slot = x;
            self.len += 1;
        }
    }
}

impl<const CAP: usize> Deref for FixedVec<CAP> {
    type Target = [f64];
    #[inline]
    fn deref(&self) -> &[f64] {
        self.as_slice()
    }
}

impl<const CAP: usize> DerefMut for FixedVec<CAP> {
    #[inline]
    fn deref_mut(&mut self) -> &mut [f64] {
        self.as_mut_slice()
    }
}

impl<const CAP: usize> fmt::Debug for FixedVec<CAP> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

impl<const CAP: usize, const N: usize> From<[f64; N]> for FixedVec<CAP> {
    /// Panics at compile time if N > CAP: a const assertion, not a runtime
    /// panic.
    fn from(v: [f64; N]) -> Self {
        const { assert!(N <= CAP, "array longer than the FixedVec capacity") };
        let mut out = Self::zeros(N);
        out.data[..N].copy_from_slice(&v);
        out
    }
}

/// Anything that can be read as a slice of coordinates.
pub trait AsCoords {
    /// The entries.
    fn coords(&self) -> &[f64];
}

impl AsCoords for [f64] {
    #[inline]
    fn coords(&self) -> &[f64] {
        self
    }
}
impl<const N: usize> AsCoords for [f64; N] {
    #[inline]
    fn coords(&self) -> &[f64] {
        self
    }
}
impl AsCoords for Vec<f64> {
    #[inline]
    fn coords(&self) -> &[f64] {
        self
    }
}
impl<const N: usize> AsCoords for nalgebra::SVector<f64, N> {
    #[inline]
    fn coords(&self) -> &[f64] {
        self.as_slice()
    }
}
impl<const CAP: usize> AsCoords for FixedVec<CAP> {
    #[inline]
    fn coords(&self) -> &[f64] {
        self.as_slice()
    }
}
impl<T: AsCoords + ?Sized> AsCoords for &T {
    #[inline]
    fn coords(&self) -> &[f64] {
        (**self).coords()
    }
}

/// A matrix of at most `R × C` numbers, stored inline (column-major, as
/// nalgebra), with its own row and column counts.
#[derive(Clone, Copy, PartialEq)]
pub struct FixedMat<const R: usize, const C: usize> {
    data: nalgebra::SMatrix<f64, R, C>,
    rows: usize,
    cols: usize,
}

/// An n × n matrix in q-space (M̄).
pub type CoordMatrix = FixedMat<MAX_COORDS, MAX_COORDS>;
/// A 3 × n Jacobian of a point (∂E/∂q).
pub type PointJacobian = FixedMat<3, MAX_COORDS>;

impl<const R: usize, const C: usize> FixedMat<R, C> {
    /// A `rows × cols` zero matrix (cut to the capacity).
    #[inline]
    pub fn zeros(rows: usize, cols: usize) -> Self {
        FixedMat { data: nalgebra::SMatrix::zeros(), rows: rows.min(R), cols: cols.min(C) }
    }

    /// Number of rows.
    #[inline]
    pub fn nrows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    #[inline]
    pub fn ncols(&self) -> usize {
        self.cols
    }

    /// Entry (i, j); `None` outside the matrix.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> Option<f64> {
        (i < self.rows && j < self.cols).then(|| self.data[(i, j)])
    }

    /// The used part as a nalgebra view (no copy, no allocation).
    pub fn view(&self) -> nalgebra::DMatrixView<'_, f64, nalgebra::U1, nalgebra::Const<R>> {
        self.data.view((0, 0), (self.rows, self.cols))
    }

    /// The matrix as a fixed-size nalgebra matrix, if its shape is `N × M`.
    pub fn to_smatrix<const N: usize, const M: usize>(&self) -> Option<nalgebra::SMatrix<f64, N, M>> {
        (self.rows == N && self.cols == M).then(|| nalgebra::SMatrix::<f64, N, M>::from_fn(|i, j| self.data[(i, j)]))
    }

    /// Row-major copy of the entries into `out` (length rows·cols); false
    /// if `out` has another length.
    pub fn write_row_major(&self, out: &mut [f64]) -> bool {
        if out.len() != self.rows * self.cols {
            return false;
        }
        for i in 0..self.rows {
            for j in 0..self.cols {
                out[i * self.cols + j] = self.data[(i, j)];
            }
        }
        true
    }

    /// Every entry finite.
    pub(crate) fn all_finite(&self) -> bool {
        (0..self.cols).all(|j| (0..self.rows).all(|i| self.data[(i, j)].is_finite()))
    }
}

impl<const R: usize, const C: usize> Index<(usize, usize)> for FixedMat<R, C> {
    type Output = f64;
    /// Entry (i, j). Indices outside the used part but inside the capacity
    /// read the (zero) padding; outside the capacity they panic, as
    /// nalgebra's indexing does. Use [`FixedMat::get`] for a checked read.
    #[inline]
    fn index(&self, ij: (usize, usize)) -> &f64 {
        &self.data[ij]
    }
}

impl<const R: usize, const C: usize> IndexMut<(usize, usize)> for FixedMat<R, C> {
    #[inline]
    fn index_mut(&mut self, ij: (usize, usize)) -> &mut f64 {
        &mut self.data[ij]
    }
}

impl<const R: usize, const C: usize> fmt::Debug for FixedMat<R, C> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut l = f.debug_list();
        for i in 0..self.rows {
            let row: FixedVec<C> = FixedVec::from_slice(&(0..self.cols).map(|j| self.data[(i, j)]).collect::<Vec<_>>()).unwrap_or(FixedVec::zeros(0));
            l.entry(&row);
        }
        l.finish()
    }
}
