//! The arithmetic of one attempted step: the stages, y₁ with its error norm, the dense output
//! and the event root on it.

use nalgebra::SVector;

use super::tableau::{A_U, C_U, ERR_U, M_U};
use super::{Factor, StiffSystem, Structure};
use crate::solver::SolverStats;

/// Cubic Hermite interpolation on [0, 1] (θ), given end values and h·derivatives.
#[inline]
pub(super) fn hermite<const N: usize>(
    theta: f64,
    h: f64,
    y0: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    y1: &SVector<f64, N>,
    f1: &SVector<f64, N>,
) -> SVector<f64, N> {
    let t2 = theta * theta;
    let t3 = t2 * theta;
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + theta;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    y0 * h00 + f0 * (h10 * h) + y1 * h01 + f1 * (h11 * h)
}

/// The four stages k_i (in the variables u_i) of one attempted step of size `hs` from `y`, with
/// `f0` = f(y); `fi` is scratch. Not checked for finiteness stage by stage (52 tests per attempt,
/// 2–4 % of a step): a NaN or ∞ in any stage reaches the error norm, which rejects the step.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn stages<S, const N: usize, const M: usize>(
    system: &S,
    lu: &Factor<N>,
    structure: Option<&Structure<N>>,
    hs: f64,
    y: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    k: &mut [SVector<f64, N>; 4],
    fi: &mut SVector<f64, N>,
    stats: &mut SolverStats,
) where
    S: StiffSystem<N, M>,
{
    let mut rhs = SVector::<f64, N>::zeros();
    for i in 0..4 {
        let fstage = if i == 0 {
            f0
        } else {
            // y_i = y + Σ_{j<i} a_ij u_j (the same operation order as the vector expression).
            let mut yi = *y;
            for j in 0..i {
                if A_U[i][j] != 0.0 {
                    axpy(&mut yi, A_U[i][j], &k[j]);
                }
            }
            system.rhs(&yi, fi);
            stats.rhs_evaluations += 1;
            &*fi
        };
        // f(y_i) + Σ_{j<i} (c_ij/h) u_j, the sum started from 0 as before (signed zeros alike).
        let mut coupling = SVector::<f64, N>::zeros();
        for j in 0..i {
            axpy(&mut coupling, C_U[i][j] / hs, &k[j]);
        }
        for ((r, f), c) in rhs.as_mut_slice().iter_mut().zip(fstage.as_slice()).zip(coupling.as_slice()) {
            *r = f + c;
        }
        lu.solve_into(structure, &rhs, &mut k[i]);
    }
}

/// y += a·x, element by element (what `y += x * a` computes, without the temporary).
#[inline(always)]
fn axpy<const N: usize>(y: &mut SVector<f64, N>, a: f64, x: &SVector<f64, N>) {
    // Slices, not nalgebra's generic element iterators (≈ 40 instructions per element).
    for (v, xv) in y.as_mut_slice().iter_mut().zip(x.as_slice()) {
        *v += xv * a;
    }
}

/// y₁ = y + Σ m_i u_i into `y1` and the weighted RMS norm of the error estimate Σ (m_i − m̂_i) u_i,
/// in one pass (the same operation order as the separate vector sums).
#[inline]
pub(super) fn advance_and_error<const N: usize>(
    y: &SVector<f64, N>,
    k: &[SVector<f64, N>; 4],
    atol: &SVector<f64, N>,
    rtol: f64,
    y1: &mut SVector<f64, N>,
) -> f64 {
    let (y, atol, y1) = (y.as_slice(), atol.as_slice(), y1.as_mut_slice());
    let k: [&[f64]; 4] = [k[0].as_slice(), k[1].as_slice(), k[2].as_slice(), k[3].as_slice()];
    let mut sum = 0.0;
    for n in 0..N {
        let mut yn = y[n];
        let mut en = 0.0;
        for i in 0..4 {
            yn += k[i][n] * M_U[i];
            en += k[i][n] * ERR_U[i];
        }
        y1[n] = yn;
        let sc = atol[n] + rtol * y[n].abs().max(yn.abs());
        let e = en / sc;
        sum += e * e;
    }
    (sum / N as f64).sqrt()
}

/// Locate the root of event `idx` on the Hermite interpolant between θ = 0 (g0 ≥ 0) and
/// θ = 1 (g1 < 0). Returns θ on the negative side of the root (Illinois method; the bracket
/// is narrowed until its width is below 1e-13 of the step or 1e-15 s).
#[allow(clippy::too_many_arguments)]
pub(super) fn locate<S, const N: usize, const M: usize>(
    system: &S,
    idx: usize,
    h: f64,
    y0: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    y1: &SVector<f64, N>,
    f1: &SVector<f64, N>,
    g0: f64,
    g1: f64,
) -> f64
where
    S: StiffSystem<N, M>,
{
    let eval = |theta: f64| {
        let y = hermite(theta, h, y0, f0, y1, f1);
        let mut g = SVector::<f64, M>::zeros();
        system.events(&y, &mut g);
        g[idx]
    };
    crate::solver::roots::illinois(0.0, g0, 1.0, g1, (1e-13f64).max(1e-15 / h), eval)
}
