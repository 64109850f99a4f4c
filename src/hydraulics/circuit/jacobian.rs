//! The analytic Jacobian ∂f/∂y of [`Circuit::rhs`], used by the stiff solver and the
//! steady-state Newton polish.

use super::*;

impl Circuit {
    /// Analytic ∂f/∂y in `mode`. The vapour clamp contributes zero slope at and below the
    /// limit (the slope from below: a cavitating volume stays clamped while it is drained; the
    /// slope from above there made the fill phase 3× more expensive, measured).
    ///
    /// Long because a table: every structural non-zero of ∂f/∂y, grouped by state equation.
    pub fn jacobian(&self, y: &State, inputs: &Inputs, mode: &Mode, j: &mut SMatrix<f64, N, N>) {
        let p = &self.params;
        let beta = p.bulk_modulus;
        let ptr = p.laminar_transition_pressure;
        // Not `j.fill(0.0)`: nalgebra's generic element iterator costs ~40 instructions per entry.
        *j = SMatrix::zeros();
        let s = |k: usize| if y[k] > p.vapour_pressure { 1.0 } else { 0.0 };
        let (ps, pc, pe) = (self.clamp_p(y[PS]), self.clamp_p(y[PC]), self.clamp_p(y[PE]));
        let (pf1, pf2, po, pk) = (self.clamp_p(y[PF1]), self.clamp_p(y[PF2]), self.clamp_p(y[PO]), self.clamp_p(y[PK]));
        let (s_ps, s_pc, s_pe, s_pf1, s_pf2, s_po, s_pk) = (s(PS), s(PC), s(PE), s(PF1), s(PF2), s(PO), s(PK));
        let x = y[X];
        let dq_in = orifice_flow(self.k_in, inputs.supply_pressure - ps, ptr).1;
        let (a_sup, da_sup) = edge_area(p.spool_diameter, x, p.radial_clearance);
        let (r_sup, dr_sup) = root_law(ps - pc, ptr);
        let (a_exh, da_exh) = edge_area(p.spool_diameter, -x, p.radial_clearance);
        let (r_exh, dr_exh) = root_law(pc - pe, ptr);
        let g_sup = self.kc * a_sup * dr_sup; // ∂q_sup/∂(ps − pc)
        let g_exh = self.kc * a_exh * dr_exh; // ∂q_exh/∂(pc − pe)
        let dsup_dx = self.kc * da_sup * r_sup;
        let dexh_dx = -self.kc * da_exh * r_exh;
        let dq_ex = orifice_flow(self.k_ex, pe, ptr).1;
        let (q_f1, dq_f1) = orifice_flow(self.k_f, pc - pf1, ptr);
        let (q_f2, dq_f2) = orifice_flow(self.k_f, pc - pf2, ptr);
        let dq_o = orifice_flow(self.k_o, pc - po, ptr).1;
        let (q_l, dq_l) = orifice_flow(self.k_l, po - pk, ptr);

        let c = beta / p.supply_gallery_volume;
        j[(PS, PS)] = c * (-dq_in - g_sup) * s_ps;
        j[(PS, PC)] = c * g_sup * s_pc;
        j[(PS, X)] = -c * dsup_dx;

        let c = beta / p.control_gallery_volume;
        j[(PC, PS)] = c * g_sup * s_ps;
        j[(PC, PC)] = c * (-g_sup - g_exh - dq_f1 - dq_f2 - dq_o) * s_pc;
        j[(PC, PE)] = c * g_exh * s_pe;
        j[(PC, PF1)] = c * dq_f1 * s_pf1;
        j[(PC, PF2)] = c * dq_f2 * s_pf2;
        j[(PC, PO)] = c * dq_o * s_po;
        j[(PC, X)] = c * (dsup_dx - dexh_dx);

        let c = beta / p.exhaust_gallery_volume;
        j[(PE, PC)] = c * g_exh * s_pc;
        j[(PE, PE)] = c * (-g_exh - dq_ex) * s_pe;
        j[(PE, X)] = c * dexh_dx;

        let v1 = p.feedback_chamber_volume - self.a1 * x;
        let g1 = beta / v1;
        let f1 = g1 * (q_f1 + self.a1 * y[V]);
        j[(PF1, PC)] = g1 * dq_f1 * s_pc;
        j[(PF1, PF1)] = -g1 * dq_f1 * s_pf1;
        j[(PF1, X)] = f1 * self.a1 / v1;
        j[(PF1, V)] = g1 * self.a1;

        let v2 = p.feedback_chamber_volume + self.a2 * x;
        let g2 = beta / v2;
        let f2 = g2 * (q_f2 - self.a2 * y[V]);
        j[(PF2, PC)] = g2 * dq_f2 * s_pc;
        j[(PF2, PF2)] = -g2 * dq_f2 * s_pf2;
        j[(PF2, X)] = -f2 * self.a2 / v2;
        j[(PF2, V)] = -g2 * self.a2;

        let c = beta / p.outlet_line_volume;
        j[(PO, PC)] = c * dq_o * s_pc;
        j[(PO, PO)] = c * (-dq_o - dq_l) * s_po;
        j[(PO, PK)] = c * dq_l * s_pk;

        let vk = p.clutch_dead_volume + p.piston_area * y[XP];
        let gk = beta / vk;
        let fk = gk * (q_l - p.piston_area * y[VP]);
        j[(PK, PO)] = gk * dq_l * s_po;
        j[(PK, PK)] = -gk * dq_l * s_pk;
        j[(PK, XP)] = -fk * p.piston_area / vk;
        j[(PK, VP)] = -gk * p.piston_area;

        if mode.spool == SpoolMode::Free {
            let m = p.spool_mass;
            j[(X, V)] = 1.0;
            j[(V, X)] = -p.spool_spring_stiffness / m;
            j[(V, V)] = -p.spool_damping / m;
            j[(V, PF1)] = -self.a1 * s_pf1 / m;
            j[(V, PF2)] = self.a2 * s_pf2 / m;
            if p.coil_time_constant > 0.0 {
                j[(V, I)] = p.solenoid_force_gain / m;
            }
        }
        if mode.piston == PistonMode::Free {
            let m = p.piston_mass;
            let pack_active = mode.contact
                && p.plate_pack_stiffness * (y[XP] - p.contact_travel) + p.plate_pack_damping * y[VP] > 0.0;
            let (kp, cp) = if pack_active { (p.plate_pack_stiffness, p.plate_pack_damping) } else { (0.0, 0.0) };
            j[(XP, VP)] = 1.0;
            j[(VP, PK)] = p.piston_area * s_pk / m;
            j[(VP, XP)] = -(p.return_spring_stiffness + kp) / m;
            j[(VP, VP)] = -(p.piston_damping + cp) / m;
        }
        if p.coil_time_constant > 0.0 {
            j[(I, I)] = -1.0 / p.coil_time_constant;
        }
        j[(VIN, PO)] = dq_l * s_po;
        j[(VIN, PK)] = -dq_l * s_pk;
    }
}
