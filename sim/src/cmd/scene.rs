//! `grains scene [FILE] [--explain]`: resolve a scene and print its table, or explain the keys.

use crate::cli::SceneArgs;
use std::process::ExitCode;

const EXPLAIN: &str = "\
name                      free-form name (default: file stem)
kind                      collision | cooling | shear | gas-solid (default cooling)
description               what the scene is and changes against its reference (printed at start)
seed                      random seed (default 1)
[domain] box              [Lx, Ly, Lz] in m, each > 0            (or)
[domain] solid_fraction   φ in (0, 0.74): cube sized for the particles
[particles] count         N >= 1
[particles] diameter      D > 0 m, with density ρ > 0 kg/m³ or mass > 0 kg
[[particles.species]]     diameter, density | mass, fraction in (0, 1] (polydisperse)
[initial] placement       random (φ <= 0.35) | lattice (simple cubic, φ <= 0.52) | fcc (φ <= 0.74)
[initial] temperature     T0 >= 0 m²/s² (per-component velocity variance)
[initial] equilibrate_collisions  elastic collisions per particle before t = 0 (default 0)
[reference] speed         v_f the groups refer to (default sqrt(T0))
[reference] max_speed     largest expected v_f for the time step (default 2 max|v0|)
[effects.contact] model   lsd | hertz | kk; stiffness | k_star | bond; restitution [0,1] | damping
[effects.cohesion] model  vdw_well; well = offset | saturated | none; hamaker | ha0; d0 | d0_ratio; cutoff > 1 (d0, default 100)
[effects.friction] model  tangential_spring; mu >= 0; kt_ratio (0,1] (default 2/7); bt >= 0; cap = contact | total | jkr
[effects.gravity]         g = [gx, gy, gz] m/s²
[time] dt                 explicit Δt (default policy min(t_c/50, t_a d0/(100 v_max)), ch2 §5.8); >= 10 steps per contact
[time] steps | duration   run length
[time] steps_per_contact  >= 10 (default 50);  steps_per_well >= 10 (default 100)
[time] skin               Verlet skin in largest diameters, > 0 (default 0.1)
[time] dashpot_velocity   predicted (default: full-step velocity) | half_step (as LAMMPS)
[guard] max_overlap       δ/l_ref in (0, 1) before the run stops as unstable (default 0.1)
[guard] energy_growth     energy rise above its minimum, in units of the kinetic energy there, > 0 (default 0.05; no gravity)
[output] every            steps between frames >= 1 (default 100)
";

/// Prints the resolved table of a scene, or the key reference.
pub fn exec(args: SceneArgs) -> anyhow::Result<ExitCode> {
    if args.explain {
        print!("{EXPLAIN}");
        return Ok(ExitCode::SUCCESS);
    }
    let scene = match super::load_scene(args.scene.as_deref()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    // The table needs no initial state: no elastic pre-run.
    match scene.resolve() {
        Ok(b) => {
            println!("scene {} ({}), {} steps", b.name, b.kind, b.steps);
            if let Some(d) = &b.description {
                println!("{d}");
            }
            print!("{}", b.table);
            Ok(ExitCode::SUCCESS)
        }
        Err(e) => {
            eprintln!("error: {e}");
            Ok(ExitCode::from(2))
        }
    }
}
