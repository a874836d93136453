//! LAMMPS (Debian `lammps`, binary `lmp`), `fix nve/sphere`, the same box, particles, k_n, γ_n,
//! Δt and skin, from a data file holding grains' initial state. At rest: `pair_style gran/hooke`
//! with friction off (xmu = 0). Sheared: `gran/hooke/history` (k_t, γ_t = 0, µ_f) in a box that
//! `fix deform xy erate γ̇ remap v` tilts from grains' image offset, temperature by `temp/deform`
//! and the pressure tensor (kinetic part from the peculiar velocities) by `compute pressure`
//! with that temperature.

use super::{PeerCode, PeerScene};

/// The input script.
pub fn input(s: &PeerScene) -> String {
    let (pair, deform, computes) = match s.shear {
        None => (
            format!("gran/hooke {:?} NULL {:?} NULL 0.0 0", s.k_n, s.gamma_n),
            String::new(),
            "compute t all temp\nthermo_style custom step c_t\n",
        ),
        Some(sh) => (
            format!(
                "gran/hooke/history {:?} {:?} {:?} 0.0 {:?} 1",
                s.k_n, sh.k_t, s.gamma_n, sh.mu
            ),
            format!("fix 2 all deform 1 xy erate {:?} remap v\n", sh.rate),
            "compute t all temp/deform\ncompute p all pressure t\n\
             thermo_style custom step c_t c_p[1] c_p[2] c_p[3] c_p[4]\n",
        ),
    };
    format!(
        "# grains bench: LSD, same state as grains\n\
         units lj\natom_style sphere\nboundary p p p\ncomm_modify vel yes\n\
         read_data grains.data\n\
         pair_style {pair}\npair_coeff * *\n\
         neighbor {skin:?} bin\nneigh_modify delay 0 every 1 check yes\n\
         fix 1 all nve/sphere\n{deform}timestep {dt:?}\n\
         {computes}thermo {every}\nthermo_modify norm no\n\
         run {steps}\n",
        skin = s.skin,
        dt = s.dt,
        every = s.sample_every.max(1),
        steps = s.steps
    )
}

/// How `grains bench` runs it.
pub const CODE: PeerCode = PeerCode {
    exe: "lmp",
    log: "log.lammps",
    label: "lammps gran/hooke",
    input,
};
