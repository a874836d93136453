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
[effects.fluid] model     spectral (gas-solid scenes, cubic box); cells: a power of two in [8, 256]
[effects.fluid]           density > 0 kg/m³ | density_ratio ρ_s/ρ_f > 0; viscosity > 0 m²/s | re_t > 0 | drive_re with drive_slip
[effects.fluid] closure   stokes | wen_yu | beetstra | tenneti | koch_sangani (default tenneti); fraction = mean | local (default mean)
[effects.fluid]           correction = true | false | \"steady\" | \"unsteady\" (default steady where c M < 0.5); filter_width in (0, L/2] m
[effects.fluid]           two_way (default true; false holds the fluid at rest, a reference); cfl (0, 1] (default 0.2); coupling (0, 1] (default 0.1)
[effects.fluid]           drive_re > 0 (mean-slip Re_m target), drive_slip > 0 m/s, drive_axis x | y | z, drive_relax_steps >= 1 (default 20)
[effects.fluid]           publish_every >= 1 (fluid frames per particle frames, default 1)
[shear] rate              γ̇ in 1/s, finite and != 0 (Lees-Edwards, x flow, y gradient); strain > 0 as run length; profile (default true)
[time] dt                 explicit Δt (default policy min(t_c/50, t_a d0/(100 v_max)), ch2 §5.8); >= 10 steps per contact
[time] steps | duration   run length
[time] steps_per_contact  >= 10 (default 50);  steps_per_well >= 10 (default 100)
[time] skin               Verlet skin in largest diameters, > 0 (default 0.1)
[time] sort_every         steps between reorders into cell order, 0 = never (default 1000 from 4,096 particles, 0 with a fluid)
[time] dashpot_velocity   predicted (default: full-step velocity) | half_step (as LAMMPS)
[guard] max_overlap       δ/l_ref in (0, 1) before the run stops as unstable (default 0.1)
[guard] energy_growth     energy rise above its minimum, in units of the kinetic energy there, > 0 (default 0.05; no gravity)
[output] every            steps between frames >= 1 (default 100)
[output] stress | contacts | forces  publish the stress split, the contact list, the per-particle force split (default false; stress on in shear and gas-solid scenes)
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

#[cfg(test)]
mod tests {
    use super::EXPLAIN;

    /// Whether `key` is explained on a line of `section` (`""` for the top level): the line
    /// starts with the section's bracket and names the key as a whole word.
    fn explained(section: &str, key: &str) -> bool {
        EXPLAIN.lines().any(|line| {
            if section.is_empty() {
                return line.split_whitespace().next() == Some(key);
            }
            line.strip_prefix(section).is_some_and(|r| {
                r.split(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .any(|w| w == key)
            })
        })
    }

    fn walk(section: &str, table: &toml::Table, missing: &mut Vec<String>) {
        for (key, value) in table {
            match value {
                toml::Value::Table(t) => {
                    walk(&format!("[{}]", section_path(section, key)), t, missing);
                }
                toml::Value::Array(a) if !a.is_empty() && a.iter().all(|v| v.is_table()) => {
                    let inner = format!("[[{}]]", section_path(section, key));
                    for t in a.iter().filter_map(|v| v.as_table()) {
                        walk(&inner, t, missing);
                    }
                }
                _ if !explained(section, key) => missing.push(format!("{section} {key}")),
                _ => {}
            }
        }
    }

    fn section_path(section: &str, key: &str) -> String {
        let parent = section.trim_start_matches('[').trim_end_matches(']');
        if parent.is_empty() {
            key.to_string()
        } else {
            format!("{parent}.{key}")
        }
    }

    #[test]
    fn every_key_of_the_embedded_scenes_is_explained() {
        let mut missing = Vec::new();
        for (name, text) in crate::scenes::SCENES {
            let table: toml::Table = text.parse().unwrap_or_else(|e| panic!("{name}: {e}"));
            walk("", &table, &mut missing);
        }
        missing.sort();
        missing.dedup();
        assert!(
            missing.is_empty(),
            "keys without a line in --explain: {missing:?}"
        );
    }

    #[test]
    fn a_key_absent_from_the_text_is_reported() {
        let table: toml::Table = "[effects.fluid]\nno_such_key = 1\n".parse().expect("toml");
        let mut missing = Vec::new();
        walk("", &table, &mut missing);
        assert_eq!(missing, vec!["[effects.fluid] no_such_key".to_string()]);
    }
}
