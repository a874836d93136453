//! The benchmark scenes, as scene text: `grains bench` runs them beside LAMMPS and LIGGGHTS
//! (which it also writes them for), and the criterion benches of this crate time their steps.
//! One definition, so that a bench of the step and the peer comparison time the same scene.
//!
//! Both are LSD with d = 1, m = 1, k_n = 1e5, Δt = 1e-4 (t_c/70 at γ_n = 88), skin 0.2 d and the
//! LAMMPS half-step dashpot velocity, so every code integrates the same scheme.

/// Normal stiffness k_n [N/m].
pub const K_N: f64 = 1e5;
/// LAMMPS' γ_n [1/s] of the peers' standard granular gas (ε = 0.733).
pub const GAMMA_N: f64 = 88.0;
/// Time step Δt [s].
pub const DT: f64 = 1e-4;
/// Verlet skin [m] (0.2 d).
pub const SKIN: f64 = 0.2;
/// Reduced mass of two unit spheres [kg]: LAMMPS' damping force is m_r γ_n v_n, grains' b_n v_n.
pub const M_R: f64 = 0.5;
/// Solid fraction of the dense shear scene.
pub const SHEAR_PHI: f64 = 0.55;
/// Simple-cubic spacing of the dilute scene [m] (φ = 0.0827).
pub const DILUTE_SPACING: f64 = 1.85;

/// The van der Waals well of the cohesive dilute scene (added to [`dilute`]): Ha0 = 0.24 at the
/// reference speed of T0 = 1, below capture at the start (Ha_crit = 1.16 at ε = 0.733, ch2
/// §5.2), D/d0 = 1e4; pairs stick as the gas cools.
pub const DILUTE_WELL: &str =
    "[effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 0.24\nd0_ratio = 1e4\n";

/// What the benchmark scenes share beyond the constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchRun {
    /// Spheres per box side (N = n_side³).
    pub n_side: usize,
    /// Steps of the window.
    pub steps: u64,
    /// LAMMPS' γ_n [1/s] ([`GAMMA_N`] unless another restitution is asked for).
    pub gamma_n: f64,
    /// Steps between spatial sorts (the scene's default when `None`).
    pub sort_every: Option<u64>,
}

impl BenchRun {
    /// Spheres in the box.
    pub fn count(&self) -> usize {
        self.n_side.pow(3)
    }

    /// The contact law and the time keys, shared by both scenes.
    fn common(&self) -> String {
        let sort = self
            .sort_every
            .map_or(String::new(), |k| format!("sort_every = {k}\n"));
        format!(
            "[effects.contact]\nmodel = \"lsd\"\nstiffness = {K_N:?}\ndamping = {b:?}\n\
             [time]\ndt = {DT:?}\nsteps = {steps}\nskin = {SKIN:?}\ndashpot_velocity = \"half_step\"\n{sort}",
            steps = self.steps,
            b = M_R * self.gamma_n,
        )
    }
}

/// Box side of the dilute scene [m].
pub fn dilute_box(n_side: usize) -> f64 {
    n_side as f64 * DILUTE_SPACING
}

/// The peers' standard granular gas: frictionless, simple-cubic start at spacing 1.85 d, T0 = 1;
/// integration-dominated (0.3 neighbours per sphere). `extra` is added verbatim (a cohesion
/// table, for instance).
pub fn dilute(r: &BenchRun, extra: &str) -> String {
    let l = dilute_box(r.n_side);
    format!(
        "name = \"bench-dilute\"\nkind = \"cooling\"\nseed = 11\n[domain]\nbox = [{l:?}, {l:?}, {l:?}]\n\
         [particles]\ncount = {n}\ndiameter = 1.0\nmass = 1.0\n\
         [initial]\nplacement = \"lattice\"\ntemperature = 1.0\n{c}{extra}",
        n = r.count(),
        c = r.common(),
    )
}

/// Box side of the dense shear scene [m].
pub fn shear_box(n_side: usize) -> f64 {
    (n_side.pow(3) as f64 * std::f64::consts::PI / 6.0 / SHEAR_PHI).cbrt()
}

/// Dense simple shear at φ = 0.55 and rate `rate` [1/s], frictional with k_t = 2/7 k_n when
/// `mu` > 0 (smooth spheres, no tangential law, at 0); contact-dominated.
pub fn shear(r: &BenchRun, mu: f64, rate: f64) -> String {
    let friction = if mu > 0.0 {
        format!("[effects.friction]\nmodel = \"tangential_spring\"\nmu = {mu:?}\n")
    } else {
        String::new()
    };
    format!(
        "name = \"bench-shear\"\nkind = \"shear\"\nseed = 11\n[domain]\nsolid_fraction = {SHEAR_PHI:?}\n\
         [particles]\ncount = {n}\ndiameter = 1.0\nmass = 1.0\n\
         [initial]\nplacement = \"fcc\"\ntemperature = {t0:?}\n\
         {friction}[shear]\nrate = {rate:?}\n[output]\nstress = false\n{c}",
        n = r.count(),
        // Hot, 25 (γ̇ d)², so that collisions melt the lattice before the shear locks its planes
        // (a start at (γ̇ d)² deforms the lattice affinely to 10 % overlaps by strain 0.25 at
        // N = 2e4); the flow cools to its steady ≈ 0.35 (γ̇ d)² within a strain of 2.
        t0 = 25.0 * rate * rate,
        c = r.common(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    /// The scenes build, at the asked size, box and time step, with friction and the well only
    /// when asked.
    #[test]
    fn the_bench_scenes_build_as_asked() {
        let r = BenchRun {
            n_side: 6,
            steps: 10,
            gamma_n: GAMMA_N,
            sort_every: Some(50),
        };
        for (text, l, torques) in [
            (dilute(&r, ""), dilute_box(6), false),
            (dilute(&r, DILUTE_WELL), dilute_box(6), false),
            (shear(&r, 0.5, 1.0), shear_box(6), true),
            (shear(&r, 0.0, 1.0), shear_box(6), false),
        ] {
            let b = Scene::parse("bench.toml", &text).unwrap().build().unwrap();
            assert_eq!(b.world.particles.len(), 216);
            assert!((b.world.domain.lengths().x - l).abs() < 1e-12 * l);
            assert_eq!(b.stepper.dt, DT);
            assert_eq!(b.stepper.kernel().torques(), torques);
            let well = text.contains("vdw_well");
            assert_eq!(b.stepper.kernel().name().contains("vdw_well"), well);
        }
    }
}
