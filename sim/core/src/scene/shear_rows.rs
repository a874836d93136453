//! The scales of a sheared scene (ch4 §1.3, §1.7): γ̇, the strain per step, Ha_γ̇, the ch4 k*,
//! the image motion per step against the skin, and the validity warnings of ch4 §6.

use super::build::ResolvedTable;
use super::groups::Groups;
use crate::effects::Resolved;
use crate::step::World;
use std::f64::consts::PI;

/// Adds the shear rows and warnings to `table` for the built `world` with step `dt` and Verlet
/// skin `skin` [m].
pub(super) fn add(table: &mut ResolvedTable, world: &World, g: &Groups, dt: f64, skin: f64) {
    let d = world.domain;
    let rate = d.shear_rate();
    let p = &world.particles;
    let diameter = 2.0 * p.radius[0];
    let rho = p.mass[0] / (PI / 6.0 * diameter.powi(3));
    let l = d.lengths();
    let v_ref = rate.abs() * diameter;
    let mut rows = vec![
        Resolved::new("gamma_dot", rate, "1/s", "ch4 §1.5"),
        Resolved::new("strain_per_step", rate.abs() * dt, "-", "ch4 §1.7"),
        Resolved::new("L_y/D", l.y / diameter, "-", "ch4 §1.6"),
        Resolved::new("Ha_gamma", g.ha0, "-", "ch4 §1.3"),
        Resolved::new(
            "image_shift/skin",
            rate.abs() * l.y * dt / skin,
            "-",
            "ch4 §6",
        ),
    ];
    if let Some(k_n) = table.get("k_n") {
        // ch4 §1.3: k* = k/(ρ D v_ref²) with v_ref = γ̇ D (LSD springs).
        rows.push(Resolved::new(
            "k*_shear",
            k_n / (rho * diameter * v_ref * v_ref),
            "-",
            "ch4 §1.3",
        ));
    }
    table.rows.extend(rows);
    if g.bond > 1e-5 {
        table.warnings.push(format!(
            "Bo* = {:.3e} > 1e-5: ch4 §6 finds the sheared stress independent of the stiffness only below it (contact sticking); stiffen the contact or read the stresses as soft-particle results",
            g.bond
        ));
    }
}
