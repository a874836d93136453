//! LIGGGHTS (Debian `liggghts` 3.8.0): `pair_style gran model hooke/stiffness tangential
//! no_history` with k_n and γ_n per type pair, `fix nve/sphere`, the same state and settings.
//! The Debian build still asks for a friction coefficient with `no_history` (it builds the
//! history model), so μ = 0 is given: the tangential force is capped at zero.

use super::{PeerCode, PeerScene};

/// The input script.
pub fn input(s: &PeerScene) -> String {
    format!(
        "# grains bench: frictionless LSD, same state as grains\n\
         atom_style granular\natom_modify map array\nboundary p p p\nnewton off\n\
         communicate single vel yes\nunits lj\n\
         read_data grains.data\n\
         neighbor {skin:?} bin\nneigh_modify delay 0\n\
         fix m1 all property/global kn peratomtypepair 1 {kn:?}\n\
         fix m2 all property/global kt peratomtypepair 1 0.0\n\
         fix m3 all property/global gamman peratomtypepair 1 {gn:?}\n\
         fix m4 all property/global gammat peratomtypepair 1 0.0\n\
         fix m5 all property/global coefficientFriction peratomtypepair 1 0.0\n\
         pair_style gran model hooke/stiffness tangential no_history\npair_coeff * *\n\
         fix integr all nve/sphere\ntimestep {dt:?}\n\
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
    exe: "liggghts",
    log: "log.liggghts",
    label: "liggghts hooke/stiffness",
    input,
};
