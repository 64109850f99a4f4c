//! Free-vibration analysis (W2011 §2.1.1, docs/MODEL.md §1.9).
//!
//! Mass, damping and stiffness matrices of the linear part of the model with the external
//! torques removed (T_E = T_V = 0, slipping clutches carry no torque):
//! * open: coordinates (θ_E, θ_D, θ_T, θ_V);
//! * gear k engaged: (θ_E, θ_T, θ_V) with θ_D = γ_k θ_T (W2011 Eqs. 5–7).
//!
//! Undamped natural frequencies solve K v = ω² M v (symmetric-definite; M is diagonal, so it is
//! reduced to the symmetric M^{-1/2} K M^{-1/2}). Damped frequencies and damping ratios come
//! from the eigenvalues λ of the state-space matrix A = [0 I; −M⁻¹K −M⁻¹C] (W2011 Eq. 9, which
//! prints the lower blocks without their minus signs): |λ| = ω_n, ζ = −Re λ / |λ|.

use nalgebra::{DMatrix, SymmetricEigen};

use super::params::PowertrainParams;

/// Which clutch configuration to analyse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Configuration {
    /// Both clutches open (4 DOF).
    Open,
    /// 3rd gear: clutch 1 locked (3 DOF).
    Gear3,
    /// 4th gear: clutch 2 locked (3 DOF).
    Gear4,
}

impl Configuration {
    pub const ALL: [Configuration; 3] = [Configuration::Open, Configuration::Gear3, Configuration::Gear4];

    pub fn name(self) -> &'static str {
        match self {
            Configuration::Open => "clutches open",
            Configuration::Gear3 => "3rd engaged",
            Configuration::Gear4 => "4th engaged",
        }
    }
}

/// M, C, K of a configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrices {
    pub mass: DMatrix<f64>,
    pub damping: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
}

/// One mode of the damped analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// |λ| / 2π (Hz); 0 for a rigid-body mode.
    pub natural_frequency_hz: f64,
    /// Im λ / 2π (Hz).
    pub damped_frequency_hz: f64,
    /// −Re λ / |λ| (fraction; NaN for a rigid-body mode).
    pub damping_ratio: f64,
}

impl Mode {
    pub fn is_rigid(&self) -> bool {
        self.natural_frequency_hz == 0.0
    }
}

/// Matrices of configuration `c`.
pub fn matrices(p: &PowertrainParams, c: Configuration) -> Matrices {
    // A spring/damper of rate s between coordinates with displacement a·q: adds s a aᵀ.
    let add = |m: &mut DMatrix<f64>, s: f64, a: &[(usize, f64)]| {
        for &(i, ai) in a {
            for &(j, aj) in a {
                m[(i, j)] += s * ai * aj;
            }
        }
    };
    match c {
        Configuration::Open => {
            let mass = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
                p.engine_inertia,
                p.drum_inertia,
                p.transmission_inertia,
                p.vehicle_inertia,
            ]));
            let (mut damping, mut stiffness) = (DMatrix::zeros(4, 4), DMatrix::zeros(4, 4));
            let d = [(0, 1.0), (1, -1.0)];
            let t = [(2, 1.0), (3, -1.0)];
            add(&mut stiffness, p.damper_stiffness, &d);
            add(&mut stiffness, p.driveshaft_stiffness, &t);
            add(&mut damping, p.damper_damping, &d);
            add(&mut damping, p.driveshaft_damping, &t);
            Matrices { mass, damping, stiffness }
        }
        Configuration::Gear3 | Configuration::Gear4 => {
            let g = if c == Configuration::Gear3 { p.clutch1_gear_ratio } else { p.clutch2_gear_ratio };
            let mass = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
                p.engine_inertia,
                g * g * p.drum_inertia + p.transmission_inertia,
                p.vehicle_inertia,
            ]));
            let (mut damping, mut stiffness) = (DMatrix::zeros(3, 3), DMatrix::zeros(3, 3));
            let d = [(0, 1.0), (1, -g)]; // θ_E − θ_D = θ_E − γ θ_T
            let t = [(1, 1.0), (2, -1.0)];
            add(&mut stiffness, p.damper_stiffness, &d);
            add(&mut stiffness, p.driveshaft_stiffness, &t);
            add(&mut damping, p.damper_damping, &d);
            add(&mut damping, p.driveshaft_damping, &t);
            Matrices { mass, damping, stiffness }
        }
    }
}

/// Undamped natural frequencies (Hz), ascending; rigid-body modes are exactly 0.
pub fn natural_frequencies(p: &PowertrainParams, c: Configuration) -> Vec<f64> {
    let m = matrices(p, c);
    let n = m.mass.nrows();
    let s = DMatrix::from_fn(n, n, |i, j| m.stiffness[(i, j)] / (m.mass[(i, i)] * m.mass[(j, j)]).sqrt());
    let scale = s.amax();
    let mut f: Vec<f64> = SymmetricEigen::new(s)
        .eigenvalues
        .iter()
        .map(|&w2| if w2 < 1e-9 * scale { 0.0 } else { w2.sqrt() / (2.0 * std::f64::consts::PI) })
        .collect();
    f.sort_by(f64::total_cmp);
    f
}

/// Damped modes from the state-space eigenvalues, ascending in natural frequency; a rigid-body
/// mode (a double zero eigenvalue) appears once with frequency 0.
pub fn damped_modes(p: &PowertrainParams, c: Configuration) -> Vec<Mode> {
    let m = matrices(p, c);
    let n = m.mass.nrows();
    let minv = DMatrix::from_diagonal(&m.mass.diagonal().map(|v| 1.0 / v));
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (n, n)).copy_from(&(-&minv * &m.stiffness));
    a.view_mut((n, n), (n, n)).copy_from(&(-&minv * &m.damping));
    let scale = (a.amax()).max(1.0);
    let eig = a.complex_eigenvalues();
    let mut modes = Vec::new();
    let mut n_zero = 0;
    for l in eig.iter() {
        let r = l.norm();
        if r < 1e-6 * scale.sqrt() {
            n_zero += 1;
        } else if l.im > 0.0 {
            modes.push(Mode {
                natural_frequency_hz: r / (2.0 * std::f64::consts::PI),
                damped_frequency_hz: l.im / (2.0 * std::f64::consts::PI),
                damping_ratio: -l.re / r,
            });
        }
    }
    for _ in 0..n_zero / 2 {
        modes.push(Mode { natural_frequency_hz: 0.0, damped_frequency_hz: 0.0, damping_ratio: f64::NAN });
    }
    modes.sort_by(|a, b| a.natural_frequency_hz.total_cmp(&b.natural_frequency_hz));
    modes
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(f: &[f64], want: &[f64], tol: f64) {
        assert_eq!(f.len(), want.len(), "{f:?}");
        for (a, b) in f.iter().zip(want) {
            assert!((a - b).abs() <= tol, "got {f:?}, want {want:?} ± {tol}");
        }
    }

    #[test]
    fn table1_frequencies() {
        let p = PowertrainParams::table1();
        check(&natural_frequencies(&p, Configuration::Open), &[0.0, 0.0, 38.1, 114.0], 0.1);
        check(&natural_frequencies(&p, Configuration::Gear3), &[0.0, 5.6, 111.5], 0.1);
        check(&natural_frequencies(&p, Configuration::Gear4), &[0.0, 6.9, 109.8], 0.1);
    }

    #[test]
    fn table2_fit_frequencies() {
        let p = PowertrainParams::table2_fit();
        check(&natural_frequencies(&p, Configuration::Gear3), &[0.0, 14.1, 97.8], 0.5);
        check(&natural_frequencies(&p, Configuration::Gear4), &[0.0, 16.8, 91.3], 0.5);
        let open = natural_frequencies(&p, Configuration::Open);
        assert!((open[2] - 35.3).abs() < 0.5, "{open:?}");
        assert_eq!(&open[..2], &[0.0, 0.0]);
    }

    #[test]
    fn closed_forms_of_the_open_modes() {
        // Two uncoupled two-mass oscillators: ω² = K (1/I_a + 1/I_b).
        let p = PowertrainParams::table1();
        let f = natural_frequencies(&p, Configuration::Open);
        let two_pi = 2.0 * std::f64::consts::PI;
        let ed = (p.damper_stiffness * (1.0 / p.engine_inertia + 1.0 / p.drum_inertia)).sqrt() / two_pi;
        let tv = (p.driveshaft_stiffness * (1.0 / p.transmission_inertia + 1.0 / p.vehicle_inertia)).sqrt() / two_pi;
        assert!((f[3] - ed).abs() < 1e-9 && (f[2] - tv).abs() < 1e-9);
        // Damped: ζ = C ω_n / (2 K) for each two-mass oscillator.
        let m = damped_modes(&p, Configuration::Open);
        assert_eq!(m.len(), 4);
        assert!(m[0].is_rigid() && m[1].is_rigid());
        assert!((m[2].natural_frequency_hz - tv).abs() < 1e-6);
        assert!((m[3].damping_ratio - p.damper_damping * ed * two_pi / (2.0 * p.damper_stiffness)).abs() < 1e-9);
        assert!(
            (m[2].damping_ratio - p.driveshaft_damping * tv * two_pi / (2.0 * p.driveshaft_stiffness)).abs() < 1e-9
        );
    }

    #[test]
    fn damped_agree_with_undamped_for_light_damping() {
        for p in [PowertrainParams::table1(), PowertrainParams::table2_fit()] {
            for c in Configuration::ALL {
                let f = natural_frequencies(&p, c);
                let m = damped_modes(&p, c);
                assert_eq!(m.len(), f.len(), "{c:?}");
                let rigid = if c == Configuration::Open { 2 } else { 1 };
                assert_eq!(m.iter().filter(|m| m.is_rigid()).count(), rigid);
                for (mi, fi) in m.iter().zip(&f) {
                    assert!((mi.natural_frequency_hz - fi).abs() < 0.01, "{c:?}: {m:?} vs {f:?}");
                    assert!(mi.is_rigid() || (mi.damping_ratio > 0.0 && mi.damping_ratio < 0.02));
                }
            }
        }
    }
}
