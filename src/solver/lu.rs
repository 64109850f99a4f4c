//! LU factorisations of the small iteration matrices of the stiff solver (no allocation).
//!
//! * [`Lu`]: dense, partial pivoting (Golub & Van Loan, Matrix Computations, 4th ed., Alg. 3.4.1).
//! * [`Factor`]: the one the solver uses. With a [`Structure`] (the sparsity pattern of ∂f/∂y and
//!   an elimination order, both fixed by the system's code) it factorises `d·I − J` without
//!   pivoting in that static order, touching only the structural non-zeros and the fill-in that
//!   the symbolic elimination predicted: the split into an analyse phase (here at compile time)
//!   and a numeric factorise phase on the fixed structure of Duff, Erisman & Reid, Direct Methods
//!   for Sparse Matrices (2nd ed., 2017). The triangular solves skip the structural zeros too.
//!   Without pivoting, the factorisation is checked a posteriori: the computed factors satisfy
//!   L·U = A + ΔA with |ΔA| ≤ γ_n |L||U| (Higham, Accuracy and Stability of Numerical Algorithms,
//!   2nd ed., Thm 9.3), so it is accepted only when every row of |L||U| is within
//!   [`GROWTH_LIMIT`] of the largest entry of the same row of A (a row-wise backward error below
//!   ≈ GROWTH_LIMIT · n · 2⁻⁵³, invariant under row scaling) and every pivot is finite and
//!   non-zero; otherwise the dense partial-pivoting [`Lu`] of the same matrix is used. Both are
//!   deterministic functions of the matrix. For a Rosenbrock-W method a factorisation error acts
//!   as an error in the Jacobian approximation, which the method tolerates (its order does not
//!   depend on J). On the clutch hydraulics (13 states, ≤ 7 non-zeros per row, 22 updates and
//!   17 divisions per factorisation instead of ≈ 650 and 78) the sparse factorisation was
//!   accepted in every one of the ≈ 1e4–1.6e4 factorisations of a 3 s run of every case
//!   (largest row growth 5e2), so the fallback is a safety net.
//!
//! Why not a crate: nalgebra's `lu()` needs type-level dimensions that a const-generic N cannot
//! give and is dense; the sparse crates (faer, sprs) build their structures at run time on the
//! heap, and the FMU's step must not allocate.

use nalgebra::{SMatrix, SVector};

/// Dense LU factorisation with partial pivoting of a small fixed-size matrix (no allocation;
/// nalgebra's own `lu()` needs type-level dimension bounds that a const-generic N cannot give).
/// Row-major plain arrays so that the inner loops are bounds-check free slice operations.
#[derive(Debug, Clone)]
pub struct Lu<const N: usize> {
    lu: [[f64; N]; N],
    perm: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// Factorise `a`; `None` if a pivot is zero or not finite.
    pub fn new(a: SMatrix<f64, N, N>) -> Option<Self> {
        let mut m = [[0.0f64; N]; N];
        for (r, row) in m.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = a[(r, c)];
            }
        }
        Self::factorise(m)
    }

    /// Factorise the iteration matrix `d·I − jac`, built directly in the factor's row-major
    /// storage (the same values as `SMatrix::identity() * d - jac`, without the two temporaries).
    pub fn iteration(d: f64, jac: &SMatrix<f64, N, N>) -> Option<Self> {
        let mut m = [[0.0f64; N]; N];
        // Column-major slice, not nalgebra's generic iterators (≈ 40 instructions per element).
        for (c, column) in jac.as_slice().chunks_exact(N).enumerate() {
            for (r, j) in column.iter().enumerate() {
                m[r][c] = if r == c { d } else { 0.0 } - j;
            }
        }
        Self::factorise(m)
    }

    /// In-place LU with partial pivoting of the row-major `m`.
    fn factorise(mut m: [[f64; N]; N]) -> Option<Self> {
        let mut perm = [0usize; N];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..N {
            let mut piv = k;
            let mut best = m[k][k].abs();
            for (r, row) in m.iter().enumerate().skip(k + 1) {
                let v = row[k].abs();
                if v > best {
                    best = v;
                    piv = r;
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return None;
            }
            if piv != k {
                m.swap(piv, k);
                perm.swap(piv, k);
            }
            let (upper, lower) = m.split_at_mut(k + 1);
            let pivot_row = &upper[k];
            let d = pivot_row[k];
            for row in lower.iter_mut() {
                let f = row[k] / d;
                row[k] = f;
                if f != 0.0 {
                    for (x, p) in row[k + 1..].iter_mut().zip(&pivot_row[k + 1..]) {
                        *x -= f * p;
                    }
                }
            }
        }
        Some(Lu { lu: m, perm })
    }

    /// Solve A x = b.
    pub fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        let mut x = SVector::zeros();
        self.solve_into(b, &mut x);
        x
    }

    /// Solve A x = b into `x` (no temporary).
    pub fn solve_into(&self, b: &SVector<f64, N>, x: &mut SVector<f64, N>) {
        let x = x.as_mut_slice();
        for i in 0..N {
            let row = &self.lu[i];
            let s: f64 = row[..i].iter().zip(&x[..i]).map(|(l, v)| l * v).sum();
            x[i] = b[self.perm[i]] - s;
        }
        for i in (0..N).rev() {
            let row = &self.lu[i];
            let s: f64 = row[i + 1..].iter().zip(&x[i + 1..]).map(|(u, v)| u * v).sum();
            x[i] = (x[i] - s) / row[i];
        }
    }
}

/// Largest accepted ratio of a row of |L||U| to the largest entry of the same row of the
/// factorised matrix (the row-wise growth of the static-order factorisation).
pub const GROWTH_LIMIT: f64 = 1e3;

/// Capacity of each operation list of a [`Structure`] (checked when the structure is built).
const MAX_OPS: usize = 256;

/// One entry (row, column) of a factor, in the permuted numbering.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Entry {
    row: u8,
    col: u8,
}

/// One elimination operation: with `col == pivot` the multiplier L(row, pivot) = A(row, pivot) /
/// A(pivot, pivot), else the update A(row, col) −= L(row, pivot) · U(pivot, col).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Elimination {
    row: u8,
    pivot: u8,
    col: u8,
}

/// Fixed-capacity list of operations (a const fn cannot build a `Vec`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Ops<T: Copy> {
    ops: [T; MAX_OPS],
    len: usize,
}

impl<T: Copy> Ops<T> {
    const fn push(mut self, op: T) -> Self {
        assert!(self.len < MAX_OPS, "sparsity structure too large for MAX_OPS");
        self.ops[self.len] = op;
        self.len += 1;
        self
    }

    #[inline(always)]
    fn as_slice(&self) -> &[T] {
        &self.ops[..self.len]
    }
}

/// The symbolic analysis of a fixed sparsity pattern for a static elimination order: every
/// operation of the numeric factorisation and of the two triangular solves, in order, as flat
/// lists (in the permuted numbering, row i = state `order[i]`). With the structure a `static`
/// the lists are constants where the solver is compiled, so that the loops over them unroll into
/// straight-line code that touches the structural non-zeros and the predicted fill-in only.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Structure<const N: usize> {
    /// order[i]: the state eliminated i-th (a symmetric permutation: the diagonal stays diagonal).
    order: [usize; N],
    /// Off-diagonal non-zeros of the permuted A = d·I − J: (index into the factor's row-major
    /// storage, index into J's column-major storage, row).
    a: Ops<(u16, u16, u8)>,
    /// The fill-in positions (zero before the elimination), as indices into the storage.
    fill_in: Ops<u16>,
    /// The factorisation, pivot by pivot.
    elimination: Ops<Elimination>,
    /// The strictly lower non-zeros of L, row by row ascending (forward substitution).
    lower: Ops<Entry>,
    /// The strictly upper non-zeros of U, row by row descending (back substitution).
    upper: Ops<Entry>,
}

impl<const N: usize> Structure<N> {
    /// `pattern[r]` has bit c set when ∂f_r/∂y_c may be non-zero (in any mode of the system);
    /// `order` is a permutation of 0..N, the elimination order. Evaluated at compile time.
    ///
    /// Long because a const fn (compile time, while loops only) whose passes share the permuted pattern.
    pub const fn new(order: [usize; N], pattern: [u64; N]) -> Self {
        assert!(N <= 64, "row masks are u64");
        let mut position = [N; N];
        let mut i = 0;
        while i < N {
            assert!(order[i] < N && position[order[i]] == N, "order must be a permutation");
            position[order[i]] = i;
            i += 1;
        }
        let entry = Entry { row: 0, col: 0 };
        let mut a_ops = Ops { ops: [(0u16, 0u16, 0u8); MAX_OPS], len: 0 };
        let mut full = [0u64; N];
        let mut i = 0;
        while i < N {
            let mut c = 0;
            while c < N {
                if pattern[order[i]] & (1 << c) != 0 {
                    full[i] |= 1 << position[c];
                }
                c += 1;
            }
            full[i] &= !(1 << i);
            let mut j = 0;
            while j < N {
                if full[i] & (1 << j) != 0 {
                    a_ops = a_ops.push(((i * N + j) as u16, (order[j] * N + order[i]) as u16, i as u8));
                }
                j += 1;
            }
            i += 1;
        }
        let original = full;
        // Symbolic and numeric elimination order at once: row r takes on the upper pattern of
        // every pivot row k it meets (the fill-in).
        let mut elimination = Ops { ops: [Elimination { row: 0, pivot: 0, col: 0 }; MAX_OPS], len: 0 };
        let mut k = 0;
        while k < N {
            let above_k = !((2u64 << k) - 1);
            let mut r = k + 1;
            while r < N {
                if full[r] & (1 << k) != 0 {
                    elimination = elimination.push(Elimination { row: r as u8, pivot: k as u8, col: k as u8 });
                    let mut c = k + 1;
                    while c < N {
                        if full[k] & (1 << c) != 0 {
                            elimination = elimination.push(Elimination { row: r as u8, pivot: k as u8, col: c as u8 });
                        }
                        c += 1;
                    }
                    full[r] |= full[k] & above_k;
                }
                r += 1;
            }
            k += 1;
        }
        let mut fill_in = Ops { ops: [0u16; MAX_OPS], len: 0 };
        let mut i = 0;
        while i < N {
            let mut c = 0;
            while c < N {
                // (the diagonal, set from J, is never fill-in)
                if c != i && (full[i] & !original[i]) & (1 << c) != 0 {
                    fill_in = fill_in.push((i * N + c) as u16);
                }
                c += 1;
            }
            i += 1;
        }
        let (mut lower, mut upper) = (Ops { ops: [entry; MAX_OPS], len: 0 }, Ops { ops: [entry; MAX_OPS], len: 0 });
        let mut i = 0;
        while i < N {
            let mut c = 0;
            while c < i {
                if full[i] & (1 << c) != 0 {
                    lower = lower.push(Entry { row: i as u8, col: c as u8 });
                }
                c += 1;
            }
            let r = N - 1 - i;
            let mut c = r + 1;
            while c < N {
                if full[r] & (1 << c) != 0 {
                    upper = upper.push(Entry { row: r as u8, col: c as u8 });
                }
                c += 1;
            }
            i += 1;
        }
        Structure { order, a: a_ops, fill_in, elimination, lower, upper }
    }

    /// Multiply–adds of one numeric factorisation.
    pub fn factorisation_updates(&self) -> usize {
        self.elimination.as_slice().iter().filter(|e| e.col != e.pivot).count()
    }

    /// True when `jac` has no non-zero outside the pattern.
    pub fn covers(&self, jac: &SMatrix<f64, N, N>) -> bool {
        (0..N).all(|i| {
            (0..N).all(|j| {
                i == j
                    || self.a.as_slice().iter().any(|&(m, _, _)| m as usize == i * N + j)
                    || jac[(self.order[i], self.order[j])] == 0.0
            })
        })
    }
}

/// A factorised iteration matrix: static-order sparse when that is accurate, else dense.
///
/// The sparse factor does not hold its [`Structure`]: the caller passes the same one to
/// [`Factor::solve_into`], so that, with the structure a `static` known where the solver is
/// compiled, the index lists are constants and the loops unroll into straight-line code.
#[derive(Debug, Clone)]
pub enum Factor<const N: usize> {
    Sparse([[f64; N]; N]),
    Dense(Lu<N>),
}

impl<const N: usize> Default for Factor<N> {
    /// Storage for a sparse factor (not yet a factorisation).
    fn default() -> Self {
        Factor::Sparse([[0.0; N]; N])
    }
}

impl<const N: usize> Factor<N> {
    /// Factorise `d·I − jac`; `None` if it is singular or not finite.
    pub fn iteration(d: f64, jac: &SMatrix<f64, N, N>, structure: Option<&Structure<N>>) -> Option<Self> {
        let mut f = Factor::default();
        f.refactor(d, jac, structure).then_some(f)
    }

    /// Factorise `d·I − jac` into this factor's storage (reused when it is sparse already);
    /// false if the matrix is singular or not finite (the factor is then unusable).
    #[inline(always)]
    pub fn refactor(&mut self, d: f64, jac: &SMatrix<f64, N, N>, structure: Option<&Structure<N>>) -> bool {
        if let Some(s) = structure {
            if !matches!(self, Factor::Sparse(_)) {
                *self = Factor::default();
            }
            if let Factor::Sparse(m) = self {
                if sparse_iteration(d, jac, s, m) {
                    return true;
                }
            }
        }
        match Lu::iteration(d, jac) {
            Some(lu) => {
                *self = Factor::Dense(lu);
                true
            }
            None => false,
        }
    }

    /// True if the static-order sparse factorisation was accepted.
    pub fn is_sparse(&self) -> bool {
        matches!(self, Factor::Sparse(_))
    }

    /// Solve A x = b into `x`; `structure` must be the one given to [`Factor::iteration`] (a
    /// sparse factor without it gives NaN, which the solver rejects as a failed step).
    #[inline(always)]
    pub fn solve_into(&self, structure: Option<&Structure<N>>, b: &SVector<f64, N>, x: &mut SVector<f64, N>) {
        match (self, structure) {
            (Factor::Dense(lu), _) => lu.solve_into(b, x),
            (Factor::Sparse(lu), Some(s)) => sparse_solve(lu, s, b, x),
            (Factor::Sparse(_), None) => {
                debug_assert!(false, "a sparse factor needs its structure");
                x.fill(f64::NAN);
            }
        }
    }
}

/// Forward and back substitution with the static-order factors, then the inverse permutation.
#[inline(always)]
fn sparse_solve<const N: usize>(lu: &[[f64; N]; N], s: &Structure<N>, b: &SVector<f64, N>, x: &mut SVector<f64, N>) {
    let mut z = [0.0f64; N];
    for (zi, &o) in z.iter_mut().zip(&s.order) {
        *zi = b[o];
    }
    for &Entry { row, col } in s.lower.as_slice() {
        let (i, c) = (row as usize, col as usize);
        z[i] -= lu[i][c] * z[c];
    }
    // U is stored as D·Ũ with unit upper triangular Ũ and the reciprocal of D on the diagonal.
    for (i, zi) in z.iter_mut().enumerate() {
        *zi *= lu[i][i];
    }
    for &Entry { row, col } in s.upper.as_slice() {
        let (i, c) = (row as usize, col as usize);
        z[i] -= lu[i][c] * z[c];
    }
    let x = x.as_mut_slice();
    for (&o, zi) in s.order.iter().zip(z) {
        x[o] = zi;
    }
}

/// The static-order factorisation of `d·I − jac` into `m` (permuted, row-major: L strictly below
/// the diagonal with unit diagonal implied; U = D·Ũ as Ũ strictly above the diagonal, unit
/// diagonal implied, and 1/D on the diagonal; entries outside the structure are left as they
/// are and never read); false at a zero or non-finite pivot or a row-wise growth above
/// [`GROWTH_LIMIT`].
#[inline(always)]
fn sparse_iteration<const N: usize>(d: f64, jac: &SMatrix<f64, N, N>, s: &Structure<N>, m: &mut [[f64; N]; N]) -> bool {
    let jac = jac.as_slice(); // column-major
    let mut row_max = [0.0f64; N];
    for i in 0..N {
        let oi = s.order[i];
        m[i][i] = d - jac[oi * N + oi];
        row_max[i] = m[i][i].abs();
    }
    {
        let flat = m.as_flattened_mut();
        for &(at, from, row) in s.a.as_slice() {
            let v = 0.0 - jac[from as usize];
            flat[at as usize] = v;
            row_max[row as usize] = row_max[row as usize].max(v.abs());
        }
        for &at in s.fill_in.as_slice() {
            flat[at as usize] = 0.0;
        }
    }
    for &Elimination { row, pivot, col } in s.elimination.as_slice() {
        let (r, k, c) = (row as usize, pivot as usize, col as usize);
        if c == k {
            m[r][k] /= m[k][k];
        } else {
            let u = m[k][c];
            m[r][c] -= m[r][k] * u;
        }
    }
    // Row-wise growth: row i of |L||U| is at most Σ_k |l_ik| max_j |u_kj| (l_ii = 1); with it,
    // U's rows are scaled to unit diagonal (the solve multiplies by the stored reciprocals).
    let mut u_max = [0.0f64; N];
    let mut pivots_ok = true;
    for i in 0..N {
        let pivot = m[i][i];
        pivots_ok &= pivot != 0.0 && pivot.is_finite();
        u_max[i] = pivot.abs();
        m[i][i] = 1.0 / pivot;
    }
    for &Entry { row, col } in s.upper.as_slice() {
        let (i, c) = (row as usize, col as usize);
        u_max[i] = u_max[i].max(m[i][c].abs());
        m[i][c] *= m[i][i];
    }
    let mut bound = u_max;
    for &Entry { row, col } in s.lower.as_slice() {
        let (i, k) = (row as usize, col as usize);
        bound[i] += m[i][k].abs() * u_max[k];
    }
    let mut growth_ok = true;
    for i in 0..N {
        // (`!(a <= b)` is true for NaN as well)
        growth_ok &= bound[i] <= GROWTH_LIMIT * row_max[i];
    }
    pivots_ok && growth_ok
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic pseudo-random numbers in [−1, 1) (a 64-bit LCG; no dependency needed).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    const P: usize = 7;
    /// An arrow-and-band pattern with an elimination order that is not the identity.
    const PATTERN: [u64; P] = [0b1000011, 0b0000111, 0b0001110, 0b0011100, 0b0111000, 0b1110000, 0b1100001];
    static TEST_STRUCTURE: Structure<P> = Structure::new([3, 0, 6, 1, 5, 2, 4], PATTERN);

    fn random_jacobian(rng: &mut Lcg, pattern: &[u64; P], scale: f64) -> SMatrix<f64, P, P> {
        SMatrix::from_fn(|r, c| if pattern[r] & (1 << c) != 0 { scale * rng.next() } else { 0.0 })
    }

    /// Normwise backward error ‖A x − b‖∞ / (‖A‖∞ ‖x‖∞) of a solution of (d·I − J) x = b.
    fn residual(d: f64, jac: &SMatrix<f64, P, P>, x: &SVector<f64, P>, b: &SVector<f64, P>) -> f64 {
        let a = SMatrix::<f64, P, P>::identity() * d - jac;
        let norm_a = (0..P).map(|r| a.row(r).abs().sum()).fold(0.0, f64::max);
        (a * x - b).abs().max() / (norm_a * x.abs().max())
    }

    #[test]
    #[allow(clippy::needless_range_loop)] // rows r and k of one matrix: indices read clearest
    fn symbolic_fill_contains_every_non_zero_of_the_unpivoted_factors() {
        // Dense LU without pivoting of the permuted matrix, non-zeros compared with the lists.
        let mut rng = Lcg(7);
        let jac = random_jacobian(&mut rng, &PATTERN, 1.0);
        let s = &TEST_STRUCTURE;
        let mut m = [[0.0f64; P]; P];
        for i in 0..P {
            for j in 0..P {
                m[i][j] = if i == j { 5.0 } else { 0.0 } - jac[(s.order[i], s.order[j])];
            }
        }
        for k in 0..P {
            for r in k + 1..P {
                let f = m[r][k] / m[k][k];
                m[r][k] = f;
                for c in k + 1..P {
                    m[r][c] -= f * m[k][c];
                }
            }
        }
        let (lower, upper) = (s.lower.as_slice(), s.upper.as_slice());
        for (i, row) in m.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                let e = Entry { row: i as u8, col: j as u8 };
                let listed = i == j || if j < i { lower.contains(&e) } else { upper.contains(&e) };
                assert!(listed || *v == 0.0, "({i}, {j}) = {v} is not in the structure");
            }
        }
        assert!(s.covers(&jac));
        assert!(!s.covers(&SMatrix::from_fn(|r, c| if (r, c) == (0, 3) { 1.0 } else { 0.0 })));
    }

    #[test]
    fn sparse_factor_solves_like_the_dense_one() {
        let mut rng = Lcg(42);
        let mut worst = 0.0f64;
        for trial in 0..200 {
            let d = [1e-2, 1.0, 1e3][trial % 3];
            // Diagonally dominant enough for the static order: d·I − J with |J| ≤ 1, d ≥ 1 …
            // and for d = 0.01 a strongly negative diagonal in J (a stiff decay, as in the circuit).
            let mut jac = random_jacobian(&mut rng, &PATTERN, 1.0);
            if d < 1.0 {
                for i in 0..P {
                    jac[(i, i)] = -10.0 - rng.next().abs();
                }
            }
            let b = SVector::<f64, P>::from_fn(|_, _| rng.next());
            let sparse = Factor::iteration(d, &jac, Some(&TEST_STRUCTURE)).unwrap();
            assert!(sparse.is_sparse(), "trial {trial}");
            let dense = Lu::iteration(d, &jac).unwrap();
            let (mut xs, mut xd) = (SVector::zeros(), SVector::zeros());
            sparse.solve_into(Some(&TEST_STRUCTURE), &b, &mut xs);
            dense.solve_into(&b, &mut xd);
            assert!(residual(d, &jac, &xs, &b) < 1e-14, "trial {trial}: residual {}", residual(d, &jac, &xs, &b));
            worst = worst.max((xs - xd).abs().max() / xd.abs().max());
        }
        println!("largest relative difference sparse vs dense: {worst:e}");
        assert!(worst < 1e-12, "sparse and dense solutions differ by {worst:e}");
    }

    #[test]
    fn falls_back_to_partial_pivoting_when_the_static_order_is_unstable() {
        let s = &TEST_STRUCTURE;
        let b = SVector::<f64, P>::from_fn(|i, _| 1.0 + i as f64);
        // A zero pivot: d·I − J has a zero diagonal entry in the first pivot (state order[0]).
        let mut rng = Lcg(3);
        let mut jac = random_jacobian(&mut rng, &PATTERN, 1.0);
        let d = 2.0;
        jac[(s.order[0], s.order[0])] = d;
        // … and a tiny one (a multiplier of 1e12: row growth far above GROWTH_LIMIT).
        let mut tiny = jac;
        tiny[(s.order[0], s.order[0])] = d - 1e-12;
        for jac in [jac, tiny] {
            let f = Factor::iteration(d, &jac, Some(s)).unwrap();
            assert!(!f.is_sparse(), "must fall back");
            let mut x = SVector::zeros();
            f.solve_into(Some(s), &b, &mut x);
            assert!(residual(d, &jac, &x, &b) < 1e-12, "residual {}", residual(d, &jac, &x, &b));
        }
        // Singular: None, as the dense LU.
        let zero = SMatrix::<f64, P, P>::identity() * d;
        assert!(Factor::iteration(d, &zero, Some(s)).is_none());
        // Non-finite entries: never a factor that solves to finite garbage.
        let mut nan = jac;
        nan[(1, 1)] = f64::NAN;
        if let Some(f) = Factor::iteration(d, &nan, Some(s)) {
            let mut x = SVector::zeros();
            f.solve_into(Some(s), &b, &mut x);
            assert!(x.iter().any(|v| !v.is_finite()));
        }
    }
}
