//! The orifice law of docs/MODEL.md §2.1 (W2011 Eqs. 17–19, dimensionally corrected).
//!
//! Q = C_d A √(2/ρ) · r(ΔP) with r(ΔP) = sign(ΔP)√|ΔP| for |ΔP| ≥ p_tr and the C¹ laminar
//! blend r(ΔP) = √p_tr (5u − u³)/4, u = ΔP/p_tr, inside. The blend has the same value and
//! slope as the square-root law at ±p_tr and a finite slope 5/(4√p_tr) at ΔP = 0, which
//! removes the infinite conductance that stalls Newton iterations of implicit solvers.

/// r(ΔP) and dr/dΔP of the blended square-root law.
#[inline]
pub fn root_law(dp: f64, p_tr: f64) -> (f64, f64) {
    let a = dp.abs();
    if a >= p_tr {
        let s = a.sqrt();
        (dp.signum() * s, 0.5 / s)
    } else {
        let sq = p_tr.sqrt();
        let u = dp / p_tr;
        (sq * (5.0 * u - u * u * u) * 0.25, sq * (5.0 - 3.0 * u * u) * 0.25 / p_tr)
    }
}

/// Flow coefficient C_d A √(2/ρ) of an orifice of area `area` (m³/s per √Pa).
#[inline]
pub fn flow_coefficient(discharge_coefficient: f64, area: f64, density: f64) -> f64 {
    discharge_coefficient * area * (2.0 / density).sqrt()
}

/// Flow (m³/s) through an orifice with flow coefficient `k` (from [`flow_coefficient`]) for
/// the pressure drop `dp` (Pa, upstream minus downstream), and its derivative dQ/dΔP.
#[inline]
pub fn orifice_flow(k: f64, dp: f64, p_tr: f64) -> (f64, f64) {
    let (r, dr) = root_law(dp, p_tr);
    (k * r, k * dr)
}

/// Area of a circular orifice of diameter `d`.
#[inline]
pub fn circle_area(d: f64) -> f64 {
    std::f64::consts::PI * d * d / 4.0
}

/// Metering-edge area π D_s √(x_open² + c_r²) (W2011 Eq. 19: the c_r term is the clearance
/// leakage of a closed edge, W2011 Eq. 18) and its derivative with respect to the opening.
#[inline]
pub fn edge_area(spool_diameter: f64, opening: f64, clearance: f64) -> (f64, f64) {
    let x = opening.max(0.0);
    let root = (x * x + clearance * clearance).sqrt();
    let pd = std::f64::consts::PI * spool_diameter;
    (pd * root, if opening > 0.0 { pd * x / root } else { 0.0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turbulent_branch_is_the_sharp_edged_orifice() {
        // Independent truth: Bernoulli, Q = C_d A sqrt(2 ΔP / ρ).
        let (cd, d, rho) = (0.65, 3e-3, 850.0);
        let area = std::f64::consts::PI * 1.5e-3 * 1.5e-3;
        let k = flow_coefficient(cd, area, rho);
        for dp in [1e4, 2e4, 1e5, 2.5e6] {
            let expected = cd * area * (2.0 * dp / rho).sqrt();
            let (q, _) = orifice_flow(k, dp, 1e4);
            assert!((q - expected).abs() <= 1e-14 * expected, "dp={dp}: {q} vs {expected}");
            let (qn, _) = orifice_flow(k, -dp, 1e4);
            assert_eq!(qn, -q, "antisymmetric");
        }
        assert!((circle_area(d) - area).abs() < 1e-20);
    }

    #[test]
    fn blend_is_c1_at_the_transition_and_antisymmetric() {
        let p_tr = 1e4;
        for sign in [1.0, -1.0] {
            let edge = sign * p_tr;
            let eps = 1e-6 * p_tr;
            let (r_in, dr_in) = root_law(edge - sign * eps, p_tr);
            let (r_out, dr_out) = root_law(edge + sign * eps, p_tr);
            // continuous: the jump across the edge is only the slope times the 2ε gap
            let jump = r_out - r_in - dr_out * 2.0 * eps * sign;
            assert!(jump.abs() < 1e-9 * r_out.abs(), "value continuous: {jump:e}");
            assert!((r_out - sign * p_tr.sqrt()).abs() < 1e-3, "meets the square-root law");
            assert!((dr_in - dr_out).abs() < 1e-5 * dr_out, "slope continuous: {dr_in} {dr_out}");
            // the slope on the square-root side is 1/(2 sqrt p_tr)
            assert!((dr_out - 0.5 / p_tr.sqrt()).abs() < 1e-6 * dr_out);
        }
        for dp in [0.0, 1.0, 3e3, 9e3, 2e4] {
            let (a, da) = root_law(dp, p_tr);
            let (b, db) = root_law(-dp, p_tr);
            assert_eq!(a, -b);
            assert_eq!(da, db);
        }
        // finite slope 5/(4 sqrt p_tr) at zero; derivative matches a central difference
        assert!((root_law(0.0, p_tr).1 - 1.25 / p_tr.sqrt()).abs() < 1e-15);
        for dp in [-2e4, -5e3, 100.0, 7e3, 3e4] {
            let h = 1e-3;
            let fd = (root_law(dp + h, p_tr).0 - root_law(dp - h, p_tr).0) / (2.0 * h);
            assert!((fd - root_law(dp, p_tr).1).abs() < 1e-7 * fd.abs());
        }
    }

    #[test]
    fn edge_area_includes_clearance_leakage() {
        let (a_closed, _) = edge_area(7e-3, -1e-4, 5e-6);
        assert!((a_closed - std::f64::consts::PI * 7e-3 * 5e-6).abs() < 1e-18);
        let (a_open, da) = edge_area(7e-3, 4e-4, 5e-6);
        let exact = std::f64::consts::PI * 7e-3 * (4e-4f64.powi(2) + 25e-12).sqrt();
        assert!((a_open - exact).abs() < 1e-18);
        let h = 1e-9;
        let fd = (edge_area(7e-3, 4e-4 + h, 5e-6).0 - edge_area(7e-3, 4e-4 - h, 5e-6).0) / (2.0 * h);
        assert!((fd - da).abs() < 1e-6 * da);
    }
}
