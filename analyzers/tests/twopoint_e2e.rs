//! End-to-end: `grains run --analyze twopoint` asks the analyzer what it needs and publishes the
//! per-kind forces and the contact list in every frame; the recorded run, analysed offline by
//! `grains-analyze twopoint --from`, closes its weak-form budgets and separates the direct pair
//! interaction (the contact list is there, the direct contact channel is nonzero).

mod common;

use common::{column, run_recorded};

use std::process::Command;

const SCENE: &str = "name = \"tp\"\nseed = 4\n[domain]\nsolid_fraction = 0.2\n[particles]\ncount = 400\ndiameter = 1.0\ndensity = 1.0\n\
[initial]\ntemperature = 1.0\n[effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.7\n\
[effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 0.5\nd0_ratio = 100.0\n[time]\nsteps = 600\nsteps_per_contact = 100\nsteps_per_well = 100\n[output]\nevery = 1\n";

#[test]
fn launched_twopoint_gets_forces_and_closes_its_budgets_offline() {
    let d = std::env::temp_dir().join(format!("grains-tp-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let needs = Command::new(env!("CARGO_BIN_EXE_grains-analyze"))
        .args(["cooling,twopoint", "--needs"])
        .output()
        .unwrap();
    assert_eq!(String::from_utf8_lossy(&needs.stdout), "contacts\nforces\n");

    let scene = d.join("tp.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let run = format!("tp-{}", std::process::id());
    run_recorded(&scene, &run, &["--analyze", "twopoint"], &d);

    let out = d.join("tables");
    let o = Command::new(env!("CARGO_BIN_EXE_grains-analyze"))
        .args([
            "twopoint",
            "--r-max",
            "3",
            "--dr",
            "0.1",
            "--infer",
            "contact_direct",
            "--from",
        ])
        .arg(d.join(&run).join("run.mcap"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = out.join(&run).join("analysis_twopoint_summary.arrow");
    let frames = column(&summary, "frames_in_window");
    assert_eq!(
        frames.last().copied(),
        Some(601.0),
        "one window over every frame"
    );
    assert!(column(&summary, "contact_list").iter().all(|&f| f == 1.0));
    for q in ["1", "w_r", "w_r2", "w_perp2", "w2"] {
        let r = column(&summary, &format!("rel_residual_{q}"));
        let last = *r.last().unwrap();
        let sharp = *column(&summary, &format!("rel_residual_sharp_{q}"))
            .last()
            .unwrap();
        println!("{q}: relative residual {last:e} (sharp bins: {sharp:e})");
        assert!(last < 1e-4, "moment {q}: {last:e}");
    }
    // dT/dt = ΣA·w/(3N²) = (2/3N)Σu′·a (twopoint, at each frame) against the cooling analyzer's
    // (T_n − T_{n−1})/Δt over the same recorded frames: the trapezoid of the first over a step
    // equals the second to O(Δt²) under velocity Verlet.
    let cool = d.join("cool");
    let o = Command::new(env!("CARGO_BIN_EXE_grains-analyze"))
        .args(["cooling", "--from"])
        .arg(d.join(&run).join("run.mcap"))
        .arg("--out")
        .arg(&cool)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fd = column(&cool.join(&run).join("analysis_cooling.arrow"), "dT_dt");
    let tp = column(&summary, "dT_dt");
    assert_eq!(fd.len(), tp.len());
    let (mut num, mut den) = (0.0, 0.0);
    for n in 1..tp.len() {
        let trap = 0.5 * (tp[n] + tp[n - 1]);
        num += (fd[n] - trap).powi(2);
        den += trap * trap;
    }
    let rel = (num / den).sqrt();
    println!("dT/dt from the pair sums vs the cooling analyzer: rms relative difference {rel:e}");
    assert!(rel < 2e-3, "dT/dt differs by {rel:e}");
    let budget = out.join(&run).join("analysis_twopoint_budget.arrow");
    let direct = column(&budget, "contact_direct_integral");
    assert!(
        direct.iter().any(|v| v.abs() > 0.0),
        "direct contact channel is empty"
    );
    // The inferred direct-contact term (integral + residual) matches the measured one to the
    // residual: what ch8 does when the collisional term is not measured.
    let inferred = column(&budget, "contact_direct_inferred_integral");
    let scale = direct.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let worst = direct
        .iter()
        .zip(&inferred)
        .fold(0.0f64, |a, (m, i)| a.max((i - m).abs()));
    println!(
        "inferred vs measured direct contact term: {:e} of its largest value",
        worst / scale
    );
    assert!(
        worst <= 1e-3 * scale,
        "inferred direct term off by {worst:e} (scale {scale:e})"
    );
}
