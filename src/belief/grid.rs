//! A regular grid on the belief simplex with Freudenthal-triangulation interpolation
//! (Lovejoy 1991).

use std::collections::HashMap;
use std::hash::BuildHasherDefault;

use crate::error::{Error, Result};
use crate::hash::FxHasher;

/// The most grid points a [`SimplexGrid`] may have.
///
/// # Example
/// ```
/// use cirl::belief::{MAX_GRID_POINTS, SimplexGrid};
/// assert!(MAX_GRID_POINTS >= 1_000_000);
/// assert!(SimplexGrid::new(20, 100).is_err()); // C(119, 19) points
/// ```
pub const MAX_GRID_POINTS: u64 = 10_000_000;

/// The grid of beliefs over `n` objectives whose entries are multiples of `1/k`: the
/// `C(k + n − 1, n − 1)` points `b = c / k` with `c` a vector of non-negative integers
/// summing to `k`, in lexicographically decreasing order of `c` (the first point is
/// the vertex θ = 0).
///
/// [`SimplexGrid::interpolate`] writes a belief as a convex combination of the `n`
/// corners of the Freudenthal simplex that contains it. Piecewise-linear interpolation of
/// grid values is exact at grid points and for functions linear on each simplex.
///
/// # Example
/// ```
/// use cirl::belief::SimplexGrid;
/// let g = SimplexGrid::new(3, 2)?;
/// assert_eq!(g.len(), 6); // C(4, 2)
/// assert_eq!(g.point(0), &[1.0, 0.0, 0.0]);
/// let mut w = Vec::new();
/// g.interpolate(&[0.2, 0.3, 0.5], &mut w)?;
/// // b = Σ λ_i·point_i with Σ λ = 1
/// let mut b = [0.0; 3];
/// for &(i, l) in &w {
///     for (x, p) in b.iter_mut().zip(g.point(i)) {
///         *x += l * p;
///     }
/// }
/// assert!(b.iter().zip([0.2, 0.3, 0.5]).all(|(x, y)| (x - y).abs() < 1e-12));
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "GridShape", into = "GridShape")
)]
pub struct SimplexGrid {
    dim: usize,
    resolution: usize,
    points: Vec<Vec<f64>>,
    index: HashMap<Box<[u32]>, usize, BuildHasherDefault<FxHasher>>,
}

impl SimplexGrid {
    /// The grid over `objectives` objectives at resolution `k`.
    ///
    /// # Errors
    /// [`Error::EmptySet`] for 0 objectives; [`Error::InvalidParameter`] for `k = 0`;
    /// [`Error::BudgetExceeded`] for more than [`MAX_GRID_POINTS`] points.
    pub fn new(objectives: usize, k: usize) -> Result<Self> {
        if objectives == 0 {
            return Err(Error::EmptySet { what: "objectives of a belief grid", context: None });
        }
        crate::prob::check_resolution(k)?;
        // C(k + n − 1, n − 1) as f64, to refuse huge grids before allocating.
        let size: f64 = (1..objectives).map(|i| (k + i) as f64 / i as f64).product();
        if size > MAX_GRID_POINTS as f64 + 0.5 {
            return Err(Error::BudgetExceeded { what: "belief grid points", needed: size, limit: MAX_GRID_POINTS });
        }
        let mut counts = Vec::new();
        let mut c = vec![0u32; objectives];
        compositions(0, k as u32, &mut c, &mut counts);
        let points = counts.iter().map(|c| c.iter().map(|&x| f64::from(x) / k as f64).collect()).collect();
        let index = counts.into_iter().enumerate().map(|(i, c)| (c.into_boxed_slice(), i)).collect();
        Ok(Self { dim: objectives, resolution: k, points, index })
    }

    /// The number of grid points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always false: a grid has at least the simplex's vertices.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The resolution `k`.
    pub fn resolution(&self) -> usize {
        self.resolution
    }

    /// The number of objectives.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Grid point `i` as a belief.
    pub fn point(&self, i: usize) -> &[f64] {
        &self.points[i]
    }

    /// All grid points, in order.
    ///
    /// # Example
    /// ```
    /// let g = cirl::belief::SimplexGrid::new(2, 2).unwrap();
    /// assert_eq!(g.points().len(), 3);
    /// assert_eq!(g.points()[1], vec![0.5, 0.5]);
    /// ```
    pub fn points(&self) -> &[Vec<f64>] {
        &self.points
    }

    /// The Freudenthal interpolation weights of belief `b`: `out` gets `(grid index, λ)`
    /// pairs with `λ > 0`, `Σ λ = 1` and `Σ λ·point = b` (up to rounding). With
    /// `x_i = k·Σ_{j ≥ i} b_j`, `v = ⌊x⌋` and `d = x − v` sorted decreasingly by a
    /// permutation `p`, the corners are `v`, `v + e_p1`, `v + e_p1 + e_p2`, … with weights
    /// `1 − d_p1`, `d_p1 − d_p2`, …, `d_p(n−1)`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] unless `b` has one entry per objective, and the
    /// distribution errors if it is not a distribution.
    ///
    /// # Example
    /// ```
    /// let g = cirl::belief::SimplexGrid::new(2, 4)?;
    /// let mut w = Vec::new();
    /// g.interpolate(&[0.6, 0.4], &mut w)?; // between (0.75, 0.25) and (0.5, 0.5)
    /// w.sort_by_key(|&(i, _)| i);
    /// assert_eq!(w.len(), 2);
    /// assert!((w[0].1 - 0.4).abs() < 1e-12 && (w[1].1 - 0.6).abs() < 1e-12);
    /// assert!(g.interpolate(&[1.0], &mut w).is_err());
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn interpolate(&self, b: &[f64], out: &mut Vec<(usize, f64)>) -> Result<()> {
        if b.len() != self.dim {
            return Err(Error::LengthMismatch { what: "belief", expected: self.dim, found: b.len() });
        }
        crate::prob::check_distribution("belief", None, b)?;
        self.weights(b, out);
        Ok(())
    }

    /// [`interpolate`](Self::interpolate) for a belief the solver produced (one entry per
    /// objective, a distribution).
    pub(crate) fn weights(&self, b: &[f64], out: &mut Vec<(usize, f64)>) {
        out.clear();
        let (n, k) = (self.dim, self.resolution as f64);
        if n == 1 {
            out.push((0, 1.0));
            return;
        }
        // x_i = k·Σ_{j ≥ i} b_j, non-increasing, x_0 = k.
        let mut x = vec![0.0; n];
        let mut acc = 0.0;
        for i in (0..n).rev() {
            acc += b[i];
            x[i] = (k * acc).clamp(0.0, k);
        }
        x[0] = k;
        for i in 1..n {
            x[i] = x[i].min(x[i - 1]);
        }
        let mut v: Vec<i64> = x.iter().map(|&xi| xi.floor() as i64).collect();
        let d: Vec<f64> = x.iter().zip(&v).map(|(xi, vi)| (xi - *vi as f64).clamp(0.0, 1.0)).collect();
        let mut order: Vec<usize> = (1..n).collect();
        order.sort_by(|&a, &b| d[b].total_cmp(&d[a]).then(a.cmp(&b)));
        let mut push = |v: &[i64], w: f64| {
            if w > 0.0 {
                let counts: Vec<u32> =
                    (0..n).map(|i| (v[i] - if i + 1 < n { v[i + 1] } else { 0 }).max(0) as u32).collect();
                let idx = self.index.get(counts.as_slice()).copied().expect("Freudenthal corners are grid points");
                out.push((idx, w));
            }
        };
        push(&v, 1.0 - d[order[0]]);
        for m in 0..order.len() {
            v[order[m]] += 1;
            let next = order.get(m + 1).map_or(0.0, |&j| d[j]);
            push(&v, d[order[m]] - next);
        }
    }

    /// The interpolated value `Σ λ_i·values[i]` of per-point vectors of length `width`
    /// stored back to back (`values[i·width .. (i+1)·width]`), added into `out`, scaled by
    /// `scale`. `weights` is scratch space for [`SimplexGrid::interpolate`].
    pub(crate) fn add_interpolated(
        &self,
        b: &[f64],
        values: &[f64],
        width: usize,
        scale: f64,
        weights: &mut Vec<(usize, f64)>,
        out: &mut [f64],
    ) {
        self.weights(b, weights);
        for &(i, l) in weights.iter() {
            for (o, v) in out.iter_mut().zip(&values[i * width..(i + 1) * width]) {
                *o += scale * l * v;
            }
        }
    }
}

/// The serialized form of a [`SimplexGrid`]: its shape; deserializing rebuilds the points.
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
struct GridShape {
    objectives: usize,
    resolution: usize,
}

#[cfg(feature = "serde")]
impl TryFrom<GridShape> for SimplexGrid {
    type Error = Error;
    fn try_from(g: GridShape) -> Result<Self> {
        Self::new(g.objectives, g.resolution)
    }
}

#[cfg(feature = "serde")]
impl From<SimplexGrid> for GridShape {
    fn from(g: SimplexGrid) -> Self {
        Self { objectives: g.dim, resolution: g.resolution }
    }
}

/// All vectors of non-negative integers summing to `left` from position `i` on, in
/// lexicographically decreasing order.
fn compositions(i: usize, left: u32, c: &mut Vec<u32>, out: &mut Vec<Vec<u32>>) {
    if i + 1 == c.len() {
        c[i] = left;
        out.push(c.clone());
        return;
    }
    for x in (0..=left).rev() {
        c[i] = x;
        compositions(i + 1, left - x, c, out);
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // grid points are exact multiples of 1/k
mod tests {
    use super::*;

    #[test]
    fn grid_points_are_exact_and_counted() {
        for (n, k, len) in [(1, 3, 1), (2, 1, 2), (2, 4, 5), (3, 3, 10), (4, 2, 10), (6, 4, 126)] {
            let g = SimplexGrid::new(n, k).unwrap();
            assert_eq!(g.len(), len, "n = {n}, k = {k}");
            for p in g.points() {
                assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn a_grid_point_interpolates_to_itself() {
        let g = SimplexGrid::new(3, 4).unwrap();
        let mut w = Vec::new();
        for i in 0..g.len() {
            g.interpolate(g.point(i), &mut w).unwrap();
            assert_eq!(w, vec![(i, 1.0)], "point {i}: {:?}", g.point(i));
        }
    }

    #[test]
    fn bad_grids_are_errors() {
        assert!(matches!(SimplexGrid::new(0, 2), Err(Error::EmptySet { .. })));
        assert!(matches!(SimplexGrid::new(2, 0), Err(Error::InvalidParameter { .. })));
        assert!(matches!(SimplexGrid::new(20, 100), Err(Error::BudgetExceeded { .. })));
    }
}
