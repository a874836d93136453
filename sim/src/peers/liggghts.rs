//! LIGGGHTS (Debian `liggghts` 3.8.0): `pair_style gran model hooke/stiffness` with k_n and γ_n
//! per type pair, `fix nve/sphere`, the same state and settings. At rest: `tangential
//! no_history`; the Debian build still asks for a friction coefficient there (it builds the
//! history model), so µ = 0 is given and the tangential force is capped at zero. Sheared:
//! `tangential history` with k_t, γ_t = 0 and µ_f, `fix deform xy erate γ̇ remap v` from grains'
//! image offset, the peculiar temperature from an atom-style variable.

use super::{PeerCode, PeerScene};

/// The input script.
pub fn input(s: &PeerScene) -> String {
    // The Debian build has no `temp/deform`: sheared, the peculiar temperature is summed from
    // v_x − γ̇ y by an atom-style variable, over the same 3N − 3 degrees of freedom.
    let (kt, mu, tangential, deform, temp) = match s.shear {
        None => (
            0.0,
            0.0,
            "no_history",
            String::new(),
            "compute t all temp\nthermo_style custom step c_t\n".to_string(),
        ),
        Some(sh) => (
            sh.k_t,
            sh.mu,
            "history",
            format!("fix def all deform 1 xy erate {:?} remap v\n", sh.rate),
            format!(
                "variable ke atom mass*((vx-{r:?}*y)^2+vy^2+vz^2)\ncompute ks all reduce sum v_ke\n\
                 variable t equal c_ks/(3*count(all)-3)\nthermo_style custom step v_t\n",
                r = sh.rate
            ),
        ),
    };
    format!(
        "# grains bench: LSD, same state as grains\n\
         atom_style granular\natom_modify map array\nboundary p p p\nnewton off\n\
         communicate single vel yes\nunits lj\n\
         read_data grains.data\n\
         neighbor {skin:?} bin\nneigh_modify delay 0\n\
         fix m1 all property/global kn peratomtypepair 1 {kn:?}\n\
         fix m2 all property/global kt peratomtypepair 1 {kt:?}\n\
         fix m3 all property/global gamman peratomtypepair 1 {gn:?}\n\
         fix m4 all property/global gammat peratomtypepair 1 0.0\n\
         fix m5 all property/global coefficientFriction peratomtypepair 1 {mu:?}\n\
         pair_style gran model hooke/stiffness tangential {tangential}\npair_coeff * *\n\
         fix integr all nve/sphere\n{deform}timestep {dt:?}\n\
         {temp}thermo {every}\nthermo_modify norm no\n\
         run {steps}\n",
        kn = s.k_n,
        gn = s.gamma_n,
        skin = s.skin,
        dt = s.dt,
        every = s.sample_every.max(1),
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
