//! A regular grid on the belief simplex with Freudenthal-triangulation interpolation
//! (Lovejoy 1991).

use std::collections::HashMap;
use std::hash::BuildHasherDefault;

use crate::error::{Error, Result, check_len};
use crate::hash::FxHasher;
use crate::limits::{self, Limits};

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
/// assert_eq!(g.point(0)?, &[1.0, 0.0, 0.0]);
/// assert!(g.point(g.len()).is_err());
/// let mut w = Vec::new();
/// g.interpolate(&[0.2, 0.3, 0.5], &mut w)?;
/// // b = Σ λ_i·point_i with Σ λ = 1
/// let mut b = [0.0; 3];
/// for &(i, l) in &w {
///     for (x, p) in b.iter_mut().zip(g.point(i)?) {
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
    /// The grid over `objectives` objectives at resolution `k`, within the default
    /// [`Limits`].
    ///
    /// # Errors
    /// As [`with_limits`](Self::with_limits).
    pub fn new(objectives: usize, k: usize) -> Result<Self> {
        Self::with_limits(objectives, k, &Limits::default())
    }

    /// The grid over `objectives` objectives at resolution `k`, if its
    /// `C(k + n − 1, n − 1)` points fit in the memory budget.
    ///
    /// # Errors
    /// [`Error::EmptySet`] for 0 objectives; [`Error::InvalidParameter`] for `k = 0` or
    /// `k > 2^32 − 1` (grid coordinates are 32-bit counts); [`Error::BudgetExceeded`]
    /// if the points (`n` coordinates each, and an index entry) would need more than the
    /// memory budget. The count is estimated in floating point before anything is
    /// allocated.
    ///
    /// # Example
    /// ```
    /// use cirl::{Error, belief::SimplexGrid, limits::Limits};
    /// assert!(SimplexGrid::new(20, 100).is_err()); // C(119, 19) ≈ 7·10^20 points
    /// let small = Limits::default().with_memory(1 << 20)?;
    /// let e = SimplexGrid::with_limits(4, 40, &small).unwrap_err(); // 12 341 points, 1.6 MB
    /// assert!(matches!(e, Error::BudgetExceeded { .. }), "{e}");
    /// assert_eq!(SimplexGrid::with_limits(4, 10, &small)?.len(), 286);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn with_limits(objectives: usize, k: usize, limits: &Limits) -> Result<Self> {
        if objectives == 0 {
            return Err(Error::EmptySet { what: "objectives of a belief grid", context: None });
        }
        crate::prob::check_resolution(k)?;
        let expected = "a grid resolution of at most 2^32 − 1";
        let k32 =
            u32::try_from(k).or(Err(Error::InvalidParameter { name: "resolution", value: k as f64, expected }))?;
        let size = Self::count(objectives, k);
        limits.check_memory("bytes of the belief grid's points", size * Self::bytes_per_point(objectives))?;
        let points_len = size as usize; // exact: the estimate fits in memory, so in usize
        let mut points = Vec::with_capacity(points_len);
        let mut index = HashMap::with_capacity_and_hasher(points_len, BuildHasherDefault::default());
        let mut c = vec![0u32; objectives];
        c[0] = k32;
        loop {
            points.push(c.iter().map(|&x| f64::from(x) / k as f64).collect());
            index.insert(c.clone().into_boxed_slice(), points.len() - 1);
            if !next_composition(&mut c) {
                break;
            }
        }
        Ok(Self { dim: objectives, resolution: k, points, index })
    }

    /// `C(k + n − 1, n − 1)`, in floating point: exact while the count is below 2^53, and
    /// `+∞` once it passes 10^30 (no grid is that large). It takes `min(k, n − 1)` steps,
    /// each factor at least 1, so it stops early on huge inputs.
    pub(crate) fn count(objectives: usize, k: usize) -> f64 {
        let top = k as f64 + (objectives as f64 - 1.0); // k + n − 1
        let m = k.min(objectives.saturating_sub(1));
        let mut c = 1.0f64;
        for i in 1..=m {
            c = c * (top - m as f64 + i as f64) / i as f64;
            if c > 1e30 {
                return f64::INFINITY;
            }
        }
        c.round()
    }

    /// The estimated bytes of one grid point: its coordinates, its index key and the
    /// containers' overhead.
    pub(crate) fn bytes_per_point(objectives: usize) -> f64 {
        limits::bytes::<f64>(objectives as f64) + limits::bytes::<u32>(objectives as f64) + 80.0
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
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`] for `i ≥ len()`.
    pub fn point(&self, i: usize) -> Result<&[f64]> {
        Ok(&self.points[crate::error::check_id("grid point", i, self.points.len())?])
    }

    /// Grid point `i < len()`.
    pub(crate) fn point_at(&self, i: usize) -> &[f64] {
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
        check_len("belief", self.dim, b.len())?;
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

/// The composition after `c` in lexicographically decreasing order (same sum), in place;
/// false after the last one, `(0, …, 0, k)`. Decrements the last non-zero entry before
/// the end and moves everything after it, plus one, to the next position.
fn next_composition(c: &mut [u32]) -> bool {
    let n = c.len();
    if n < 2 {
        return false;
    }
    let Some(i) = (0..n - 1).rev().find(|&i| c[i] > 0) else {
        return false;
    };
    let tail: u32 = c[i + 1..].iter().sum();
    c[i] -= 1;
    c[i + 1] = tail + 1;
    for x in &mut c[i + 2..] {
        *x = 0;
    }
    true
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
            g.interpolate(g.point_at(i), &mut w).unwrap();
            assert_eq!(w, vec![(i, 1.0)], "point {i}: {:?}", g.point_at(i));
        }
    }

    #[test]
    fn bad_grids_are_errors() {
        assert!(matches!(SimplexGrid::new(0, 2), Err(Error::EmptySet { .. })));
        assert!(matches!(SimplexGrid::new(2, 0), Err(Error::InvalidParameter { .. })));
        assert!(matches!(SimplexGrid::new(20, 100), Err(Error::BudgetExceeded { .. })));
        // Sizes that would wrap or truncate are refused before anything is allocated.
        assert!(matches!(SimplexGrid::new(2, usize::MAX), Err(Error::InvalidParameter { .. })));
        assert!(matches!(SimplexGrid::new(1, 1 << 32), Err(Error::InvalidParameter { .. })));
        assert!(matches!(SimplexGrid::new(1000, 2), Err(Error::BudgetExceeded { .. })));
        assert!(matches!(SimplexGrid::new(usize::MAX, 1), Err(Error::BudgetExceeded { .. })));
        // The largest resolution is fine where the grid is small: one objective, one point.
        let g = SimplexGrid::new(1, u32::MAX as usize).unwrap();
        assert_eq!(g.points(), &[vec![1.0]]);
    }

    #[test]
    fn compositions_come_in_lexicographically_decreasing_order() {
        let g = SimplexGrid::new(3, 2).unwrap();
        let want =
            [[1.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 1.0, 0.0], [0.0, 0.5, 0.5], [0.0, 0.0, 1.0]];
        assert_eq!(g.points().len(), want.len());
        for (p, w) in g.points().iter().zip(want) {
            assert_eq!(p.as_slice(), &w);
        }
        for (n, k) in [(2, 7), (4, 5), (5, 3)] {
            assert_eq!(SimplexGrid::new(n, k).unwrap().len() as f64, SimplexGrid::count(n, k));
        }
    }
}
