//! LAMMPS (Debian `lammps`, binary `lmp`): `pair_style gran/hooke` with friction off (xmu = 0),
//! `fix nve/sphere`, the same box, particles, k_n, γ_n, Δt and skin, from a data file holding
//! grains' initial state.

use super::{PeerCode, PeerScene};

/// The input script.
pub fn input(s: &PeerScene) -> String {
    format!(
        "# grains bench: frictionless LSD, same state as grains\n\
         units lj\natom_style sphere\nboundary p p p\ncomm_modify vel yes\n\
         read_data grains.data\n\
         pair_style gran/hooke {kn:?} NULL {gn:?} NULL 0.0 0\npair_coeff * *\n\
         neighbor {skin:?} bin\nneigh_modify delay 0 every 1 check yes\n\
         fix 1 all nve/sphere\ntimestep {dt:?}\n\
         compute t all temp\nthermo_style custom step c_t\nthermo {every}\nthermo_modify norm no\n\
         run {steps}\n",
        kn = s.k_n,
        gn = s.gamma_n,
        skin = s.skin,
        dt = s.dt,
        every = s.steps.max(1),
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
