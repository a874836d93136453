//! LAMMPS (Debian `lammps`, binary `lmp`): `pair_style gran/hooke` with friction off (xmu = 0),
//! `fix nve/sphere`, the same box, particles, k_n, γ_n, Δt and skin, from a data file holding
//! grains' initial state.

use super::{data_file, parse_log, run_peer, PeerResult, PeerScene};
use grains_core::Particles;
use std::path::Path;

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

/// Writes the inputs into `dir` and runs `lmp` on `ranks` MPI ranks.
pub fn run(dir: &Path, s: &PeerScene, p: &Particles, ranks: usize) -> anyhow::Result<PeerResult> {
    std::fs::create_dir_all(dir)?;
    std::fs::write(
        dir.join("grains.data"),
        data_file(p, s.box_l, "grains bench state"),
    )?;
    std::fs::write(dir.join("in.grains"), input(s))?;
    let (out, _) = run_peer(
        dir,
        "lmp",
        &["-in", "in.grains", "-log", "log.lammps"],
        ranks,
    )?;
    let (loop_seconds, breakdown, t_end) = parse_log(&out)?;
    Ok(PeerResult {
        label: format!("lammps gran/hooke, {ranks} MPI rank(s)"),
        loop_seconds,
        breakdown,
        t_end,
    })
}
