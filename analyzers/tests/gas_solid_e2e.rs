//! End-to-end gas-solid runs (ch8-9): `grains run` of a two-way coupled HCGSF with the unsteady
//! undisturbed-velocity correction, recorded, and the `gas_solid`, `fluid` and `twopoint`
//! analyzers over the recorded MCAP; the particle phase follows the mean-field ODE, the phases'
//! energy budget closes, the fluid grid is recorded on `frame/fluid` and agrees with the fluid
//! state the particle frames carry, the two-point analyzer sees the hydrodynamic channel, and
//! ε = 0.8 cools faster than ε = 1.

mod common;

use common::{column, run_recorded};

use grains_stream::recorded::read_mcap;
use grains_stream::schema::{fluid, particles};
use grains_stream::topic::streams;
use std::path::PathBuf;
use std::process::Command;

fn scene(eps: f64) -> String {
    format!(
        "name = \"gs\"\nseed = 2\n[domain]\nsolid_fraction = 0.2\n[particles]\ncount = 660\ndiameter = 1.0\ndensity = 1.0\n\
[initial]\ntemperature = 1.0\n[effects.contact]\nmodel = \"lsd\"\nk_star = 1e5\nrestitution = {eps}\n\
[effects.fluid]\nmodel = \"spectral\"\ncells = 8\ndensity_ratio = 1000.0\nre_t = 3.0\ncorrection = \"unsteady\"\n\
[time]\nduration = 6.0\n[output]\nevery = 1000\n"
    )
}

/// Runs the scene recorded (with per-kind forces), then the analyzers named over its MCAP;
/// returns the run's recording dir and the analyzers' table dir.
fn run(eps: f64, analyze: &str, tag: &str) -> (PathBuf, PathBuf) {
    let d = std::env::temp_dir().join(format!("grains-gs-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let path = d.join("gs.toml");
    std::fs::write(&path, scene(eps)).unwrap();
    let id = format!("gs-{tag}-{}", std::process::id());
    let tables = d.join("tables");
    run_recorded(&path, &id, &["--forces"], &d);
    let rec = d.join(&id);
    let o = Command::new(env!("CARGO_BIN_EXE_grains-analyze"))
        .args([analyze, "--r-max", "4", "--dr", "0.25", "--from"])
        .arg(rec.join("run.mcap"))
        .arg("--out")
        .arg(&tables)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (rec, tables.join(&id))
}

#[test]
fn a_coupled_cooling_gas_closes_its_budgets_and_records_its_fluid() {
    let (rec, tables) = run(1.0, "gas_solid,fluid,twopoint", "elastic");
    // T(t) against ch8 eq. 8.2 with the run's A*, B*.
    let t = column(&tables.join("analysis_gas_solid.arrow"), "T_over_T0");
    let ode = column(&tables.join("analysis_gas_solid.arrow"), "T_ode_over_T0");
    let (last, last_ode) = (t[t.len() - 1], ode[ode.len() - 1]);
    println!(
        "{} frames; t* = 6: T/T0 = {last:.4}, ODE {last_ode:.4}, ratio {:.4}",
        t.len(),
        last / last_ode
    );
    assert!(t.len() >= 30, "{} gas_solid rows", t.len());
    assert!(last < 0.9, "the gas did not cool: {last}");
    // The point-particle model (Tenneti drag, the unsteady correction) cools more slowly than
    // the ODE (the Tenneti fit, and the fluid following the particles' resolved collective
    // motion, README); at t* = 6 within 10 %.
    assert!((last / last_ode - 1.0).abs() < 0.1, "{last} vs {last_ode}");
    // Energy budget of the two phases, frame to frame (elastic: no collisional loss).
    let res = column(&tables.join("analysis_fluid.arrow"), "budget_residual");
    let slip = column(&tables.join("analysis_fluid.arrow"), "slip_dissipation");
    let worst = res.iter().skip(1).fold(0.0f64, |a, r| a.max(r.abs()));
    let scale = slip.iter().skip(1).fold(0.0f64, |a, r| a.max(r.abs()));
    println!("budget residual {worst:.3e} W against slip dissipation {scale:.3e} W");
    assert!(scale > 0.0 && worst < 0.01 * scale, "{worst} vs {scale}");
    // The two-point analyzer sees the drag as its own channel.
    let a_r = column(
        &tables.join("analysis_twopoint.arrow"),
        "A_perp_w_perp_hydro",
    );
    let finite: Vec<f64> = a_r.iter().copied().filter(|v| v.is_finite()).collect();
    let mean = finite.iter().sum::<f64>() / finite.len().max(1) as f64;
    println!("<A_perp.w_perp>_hydro averaged over shells and frames {mean:.4e}");
    // Drag on uncorrelated particles removes relative kinetic energy: a sink.
    assert!(mean < 0.0, "hydrodynamic sink {mean}");
    // The recording holds the fluid grid beside every particle frame, and its mean is the
    // mean the particle frame carries (f32 grid).
    let msgs = read_mcap(&rec.join("run.mcap")).unwrap();
    let grids: Vec<_> = msgs
        .iter()
        .filter(|m| m.header.stream == streams::FLUID)
        .collect();
    let frames: Vec<_> = msgs
        .iter()
        .filter(|m| m.header.stream == streams::PARTICLES)
        .collect();
    println!(
        "{} fluid frames, {} particle frames",
        grids.len(),
        frames.len()
    );
    assert_eq!(grids.len(), frames.len());
    let g = fluid::decode(&grids[grids.len() - 1].batch).unwrap();
    assert_eq!(g.n, [8, 8, 8]);
    let f = particles::decode(&frames[frames.len() - 1].batch).unwrap();
    let h = f.hydro.expect("fluid metadata");
    let mean_x = g.u[0].iter().map(|&v| f64::from(v)).sum::<f64>() / 512.0;
    let peak = g.u[0].iter().fold(0.0f32, |a, v| a.max(v.abs()));
    assert!(peak > 0.0, "the fluid moved");
    assert!(
        (mean_x - h.mean_u[0]).abs() < 1e-6 * f64::from(peak),
        "{mean_x} vs {}",
        h.mean_u[0]
    );
    // and the per-kind forces carry the drag.
    let k = f.forces.expect("forces published for twopoint");
    assert!(k.hydro.iter().any(|v| v.norm() > 0.0));
}

#[test]
fn an_inelastic_coupled_gas_cools_faster_than_an_elastic_one() {
    let (_, el) = run(1.0, "gas_solid", "eps1");
    let (_, inel) = run(0.8, "gas_solid", "eps08");
    let a = column(&el.join("analysis_gas_solid.arrow"), "T_over_T0");
    let b = column(&inel.join("analysis_gas_solid.arrow"), "T_over_T0");
    let ob = column(&inel.join("analysis_gas_solid.arrow"), "T_ode_over_T0");
    let (ta, tb, tob) = (a[a.len() - 1], b[b.len() - 1], ob[ob.len() - 1]);
    println!("t* = 6: T/T0 = {ta:.4} (eps = 1), {tb:.4} (eps = 0.8; ODE {tob:.4})");
    assert!(tb < 0.5 * ta, "{tb} vs {ta}");
}
