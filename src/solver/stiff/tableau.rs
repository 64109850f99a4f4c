//! The ROS34PW2 coefficients (Rang & Angermann 2005) and the same method in the variables u_i,
//! computed at compile time.

// ROS34PW2 coefficients (Rang & Angermann 2005, Table "ROS34PW2").
pub(super) const GAMMA: f64 = 4.358_665_215_084_59e-1;
const ALPHA: [[f64; 4]; 4] = [
    [0.0, 0.0, 0.0, 0.0],
    [8.717_330_430_169_18e-1, 0.0, 0.0, 0.0],
    [8.445_706_001_536_942e-1, -1.129_906_423_648_418_5e-1, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
];
const GAMMAS: [[f64; 4]; 4] = [
    [0.0, 0.0, 0.0, 0.0],
    [-8.717_330_430_169_18e-1, 0.0, 0.0, 0.0],
    [-9.033_805_701_304_408e-1, 5.418_067_238_809_533e-2, 0.0, 0.0],
    [2.421_238_070_609_534_6e-1, -1.223_250_583_904_514_7, 5.452_602_553_351_021e-1, 0.0],
];
const B: [f64; 4] =
    [2.421_238_070_609_534_6e-1, -1.223_250_583_904_514_7, 1.545_260_255_335_102, 4.358_665_215_084_59e-1];
const B_HAT: [f64; 4] = [3.781_090_314_581_937e-1, -9.604_229_221_242_318e-2, 0.5, 2.179_332_607_542_295e-1];

// The same method in the variables u_i = Σ_{j≤i} γ_ij k_j (Hairer–Wanner II, IV.7, (7.25)), which
// needs no product of the Jacobian with a vector per stage:
//   (I/(hγ) − J) u_i = f(y + Σ_{j<i} a_ij u_j) + Σ_{j<i} (c_ij/h) u_j,   y₁ = y + Σ m_i u_i,
// with Γ = (γ_ij) (γ_ii = γ), A = (α_ij) Γ⁻¹, C = diag(1/γ) − Γ⁻¹, m = b Γ⁻¹, m̂ = b̂ Γ⁻¹.
const fn gamma_matrix() -> [[f64; 4]; 4] {
    let mut g = GAMMAS;
    let mut i = 0;
    while i < 4 {
        g[i][i] = GAMMA;
        i += 1;
    }
    g
}
/// Inverse of a lower triangular 4×4 matrix (forward substitution, column by column).
const fn inverse_lower(g: [[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut inv = [[0.0; 4]; 4];
    let mut c = 0;
    while c < 4 {
        let mut r = c;
        while r < 4 {
            let mut s = if r == c { 1.0 } else { 0.0 };
            let mut j = c;
            while j < r {
                s -= g[r][j] * inv[j][c];
                j += 1;
            }
            inv[r][c] = s / g[r][r];
            r += 1;
        }
        c += 1;
    }
    inv
}
const GAMMA_INV: [[f64; 4]; 4] = inverse_lower(gamma_matrix());
const fn stage_a() -> [[f64; 4]; 4] {
    let mut a = [[0.0; 4]; 4];
    let mut i = 0;
    while i < 4 {
        let mut j = 0;
        while j < 4 {
            let mut l = 0;
            while l < 4 {
                a[i][j] += ALPHA[i][l] * GAMMA_INV[l][j];
                l += 1;
            }
            j += 1;
        }
        i += 1;
    }
    a
}
const fn stage_c() -> [[f64; 4]; 4] {
    let mut c = [[0.0; 4]; 4];
    let mut i = 0;
    while i < 4 {
        let mut j = 0;
        while j < i {
            c[i][j] = -GAMMA_INV[i][j];
            j += 1;
        }
        i += 1;
    }
    c
}
const fn weights(b: [f64; 4]) -> [f64; 4] {
    let mut m = [0.0; 4];
    let mut j = 0;
    while j < 4 {
        let mut i = 0;
        while i < 4 {
            m[j] += b[i] * GAMMA_INV[i][j];
            i += 1;
        }
        j += 1;
    }
    m
}
pub(super) const A_U: [[f64; 4]; 4] = stage_a();
pub(super) const C_U: [[f64; 4]; 4] = stage_c();
pub(super) const M_U: [f64; 4] = weights(B);
const M_HAT_U: [f64; 4] = weights(B_HAT);
pub(super) const ERR_U: [f64; 4] = [M_U[0] - M_HAT_U[0], M_U[1] - M_HAT_U[1], M_U[2] - M_HAT_U[2], M_U[3] - M_HAT_U[3]];
