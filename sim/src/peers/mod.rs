//! Peer codes that `grains bench` runs on the same initial state: the input each one needs, how
//! it is started, and how its own timing is read back. One file per peer.

pub mod lammps;
pub mod liggghts;

use grains_core::Particles;
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// Simple shear through a deforming (triclinic) box, the peers' Lees-Edwards: `fix deform xy
/// erate γ̇ remap v` with the tilt at grains' image offset, and a tangential spring with a
/// Coulomb cap (LAMMPS `gran/hooke/history`, LIGGGHTS `tangential history`).
#[derive(Debug, Clone, Copy)]
pub struct PeerShear {
    /// Shear rate γ̇ [1/s].
    pub rate: f64,
    /// Tilt xy at the start [m]: grains' image offset, wrapped into [−L/2, L/2).
    pub tilt: f64,
    /// Uniform x velocity added to grains' state [m/s]: grains streams u_x = γ̇ (y − L/2), the
    /// peers' `temp/deform` subtracts γ̇ y, so +γ̇ L/2 makes the two peculiar velocities equal
    /// (a Galilean boost, which the sliding images allow).
    pub boost: f64,
    /// Friction coefficient µ_f.
    pub mu: f64,
    /// Tangential stiffness k_t [N/m].
    pub k_t: f64,
}

/// The scene a peer must reproduce: LSD in a periodic cube, frictionless or sheared.
#[derive(Debug, Clone, Copy)]
pub struct PeerScene {
    /// Cube side [m].
    pub box_l: f64,
    /// Normal stiffness k_n [N/m].
    pub k_n: f64,
    /// Normal damping as LAMMPS' γ_n [1/s] (force m_eff γ_n v_n).
    pub gamma_n: f64,
    /// Time step [s].
    pub dt: f64,
    /// Neighbour skin [m].
    pub skin: f64,
    /// Steps to run.
    pub steps: u64,
    /// Thermo output (the temperature samples) every this many steps.
    pub sample_every: u64,
    /// Shear (None: the cube at rest).
    pub shear: Option<PeerShear>,
}

/// What a peer reported.
#[derive(Debug, Clone)]
pub struct PeerResult {
    /// Peer name and how it ran (`lammps, 2 MPI ranks`).
    pub label: String,
    /// Loop time it reported [s].
    pub loop_seconds: f64,
    /// Its own timing breakdown, verbatim.
    pub breakdown: String,
    /// Temperature samples of its thermo output from step 0 on, every
    /// [`PeerScene::sample_every`] steps (its own degrees of freedom, 3N − 3).
    pub t: Vec<f64>,
    /// Shear stress τ = −P_xy and pressure P = tr P/3 at the same samples (sheared scenes on a
    /// peer that reports its pressure tensor; empty otherwise).
    pub stress: Vec<(f64, f64)>,
}

/// A peer code: its executable, log file, label and input script.
pub struct PeerCode {
    /// Executable (`lmp`, `liggghts`).
    pub exe: &'static str,
    /// Log file it writes.
    pub log: &'static str,
    /// Name and model in the tables.
    pub label: &'static str,
    /// The input script for a scene.
    pub input: fn(&PeerScene) -> String,
}

impl PeerCode {
    /// Writes the data file of `p` and the input script into `dir` and runs the code on `ranks`
    /// MPI ranks.
    pub fn run(
        &self,
        dir: &Path,
        s: &PeerScene,
        p: &Particles,
        ranks: usize,
    ) -> anyhow::Result<PeerResult> {
        std::fs::create_dir_all(dir)?;
        std::fs::write(
            dir.join("grains.data"),
            data_file(p, s, "grains bench state"),
        )?;
        std::fs::write(dir.join("in.grains"), (self.input)(s))?;
        let (out, _) = run_peer(
            dir,
            self.exe,
            &["-in", "in.grains", "-log", self.log],
            ranks,
        )?;
        let (loop_seconds, breakdown, rows) = parse_log(&out)?;
        let t = rows.iter().map(|r| r[0]).collect();
        // LAMMPS' sheared thermo rows: T, then P_xx, P_yy, P_zz, P_xy.
        let stress = rows
            .iter()
            .filter(|r| r.len() >= 5)
            .map(|r| (-r[4], (r[1] + r[2] + r[3]) / 3.0))
            .collect();
        Ok(PeerResult {
            label: format!(
                "{}{}, {ranks} MPI rank(s)",
                self.label,
                if s.shear.is_some() { " (history)" } else { "" }
            ),
            loop_seconds,
            breakdown,
            t,
            stress,
        })
    }
}

/// A LAMMPS-style data file (atom_style sphere / granular: id type diameter density x y z, then
/// velocities and angular velocities) holding exactly `p`; sheared, the box is tilted by the
/// image offset and the velocities carry the boost of [`PeerShear`].
pub fn data_file(p: &Particles, scene: &PeerScene, title: &str) -> String {
    let box_l = scene.box_l;
    let mut s = format!(
        "{title}\n\n{} atoms\n1 atom types\n\n0 {box_l:?} xlo xhi\n0 {box_l:?} ylo yhi\n0 {box_l:?} zlo zhi\n",
        p.len()
    );
    if let Some(sh) = scene.shear {
        let _ = writeln!(s, "{:?} 0.0 0.0 xy xz yz", sh.tilt);
    }
    s.push_str("\nAtoms\n\n");
    let boost = scene.shear.map_or(0.0, |sh| sh.boost);
    for k in 0..p.len() {
        let d = 2.0 * p.radius[k];
        let rho = p.mass[k] / (std::f64::consts::PI / 6.0 * d * d * d);
        let mut x = p.pos[k];
        if let Some(sh) = scene.shear {
            // Inside the tilted cell: at height y its x range starts at tilt y / L (LIGGGHTS'
            // read_data does not remap atoms outside it).
            let lo = sh.tilt * x.y / box_l;
            x.x = lo + (x.x - lo).rem_euclid(box_l);
        }
        let _ = writeln!(s, "{} 1 {d:?} {rho:?} {:?} {:?} {:?}", k + 1, x.x, x.y, x.z);
    }
    s.push_str("\nVelocities\n\n");
    for k in 0..p.len() {
        let (v, w) = (p.vel[k], p.omega[k]);
        let _ = writeln!(
            s,
            "{} {:?} {:?} {:?} {:?} {:?} {:?}",
            k + 1,
            v.x + boost,
            v.y,
            v.z,
            w.x,
            w.y,
            w.z
        );
    }
    s
}

/// Runs `exe` with `args` in `dir` on `ranks` MPI ranks (1: no mpirun); returns its stdout and
/// the wall time.
pub fn run_peer(
    dir: &Path,
    exe: &str,
    args: &[&str],
    ranks: usize,
) -> anyhow::Result<(String, f64)> {
    let mut cmd = if ranks > 1 {
        let mut c = Command::new("mpirun");
        c.args([
            "--allow-run-as-root",
            "--oversubscribe",
            "-np",
            &ranks.to_string(),
            exe,
        ]);
        c
    } else {
        Command::new(exe)
    };
    cmd.args(args)
        .current_dir(dir)
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMP_NUM_THREADS", "1");
    let t0 = Instant::now();
    let o = cmd.output().map_err(|e| {
        anyhow::anyhow!(
            "cannot start {exe}: {e} (install it with `apt-get install lammps liggghts`)"
        )
    })?;
    let wall = t0.elapsed().as_secs_f64();
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    anyhow::ensure!(
        o.status.success(),
        "{exe} failed ({}): {}{}",
        o.status,
        out.lines().rev().take(15).collect::<Vec<_>>().join("\n"),
        String::from_utf8_lossy(&o.stderr)
    );
    Ok((out, wall))
}

/// The "Loop time of X on P procs for S steps" line and the timing table after it, as LAMMPS
/// and LIGGGHTS print them; also the thermo rows in order, each without its step column
/// (the temperature first).
pub fn parse_log(out: &str) -> anyhow::Result<(f64, String, Vec<Vec<f64>>)> {
    let line = out
        .lines()
        .find(|l| l.starts_with("Loop time of"))
        .ok_or_else(|| anyhow::anyhow!("no 'Loop time of' line in the peer's output"))?;
    let secs: f64 = line
        .split_whitespace()
        .nth(3)
        .and_then(|w| w.parse().ok())
        .ok_or_else(|| anyhow::anyhow!("cannot read '{line}'"))?;
    let mut table = String::new();
    let mut on = false;
    for l in out.lines() {
        if l.starts_with("Section |") || l.starts_with("MPI task timing breakdown") {
            on = true;
        }
        // LIGGGHTS prints its breakdown as "Pair  time (%) = t (p)" lines.
        if !on && l.contains(" time (%) = ") {
            table.push_str(l);
            table.push('\n');
            continue;
        }
        if on {
            if l.trim().is_empty() && table.lines().count() > 3 {
                break;
            }
            table.push_str(l);
            table.push('\n');
        }
    }
    // Thermo rows between the last "Step ..." header and the loop line, after the step column.
    let before = &out[..out.find("Loop time of").unwrap_or(out.len())];
    let lines: Vec<&str> = before.lines().collect();
    let header = lines
        .iter()
        .rposition(|l| l.split_whitespace().next() == Some("Step"))
        .map_or(0, |i| i + 1);
    let rows: Vec<Vec<f64>> = lines[header..]
        .iter()
        .filter_map(|l| {
            let w: Vec<f64> = l
                .split_whitespace()
                .filter_map(|x| x.parse().ok())
                .collect();
            (w.len() >= 2 && l.split_whitespace().count() == w.len()).then(|| w[1..].to_vec())
        })
        .collect();
    anyhow::ensure!(!rows.is_empty(), "no thermo rows in the peer's output");
    Ok((secs, format!("{line}\n{table}"), rows))
}
