//! `grains bench` on small boxes, the dilute gas (with and without a van der Waals well) and the
//! dense frictional shear: grains alone always; beside LAMMPS when `lmp` is installed (then the
//! physics check must pass and a `ratio:` line must be printed).

use std::process::Command;

/// `grains bench ARGS --peer lammps|none --work-dir DIR`; panics unless it succeeds. Returns
/// its output and whether LAMMPS took part.
fn bench(args: &[&str], tag: &str) -> (String, bool) {
    let dir = std::env::temp_dir().join(format!("grains-bench-{tag}-{}", std::process::id()));
    let have_lmp = Command::new("lmp").arg("-h").output().is_ok();
    let peer = if have_lmp { "lammps" } else { "none" };
    let o = Command::new(env!("CARGO_BIN_EXE_grains"))
        .arg("bench")
        .args(args)
        .args(["--peer", peer, "--work-dir"])
        .arg(&dir)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    println!("{out}");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    if !have_lmp {
        println!("lmp is not installed: grains measured alone");
    }
    (out, have_lmp)
}

#[test]
fn bench_runs_and_compares_with_lammps_when_installed() {
    let (out, have_lmp) = bench(&["--n-side", "12", "--steps", "200"], "dilute");
    assert!(out.contains("grains, 1 thread(s)") && out.contains("grains, 2 thread(s)"));
    assert!(out.contains("physics agrees"));
    // Memory of the step state per particle, excluding published frames (target <= 300 B).
    let mem: f64 = out
        .lines()
        .find_map(|l| l.strip_prefix("grains memory: "))
        .and_then(|l| l.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .expect("memory line");
    assert!(mem <= 300.0, "{mem} bytes per particle");
    if have_lmp {
        assert!(out.contains("ratio: "));
        assert!(out.contains("Loop time of"));
    }
}

#[test]
fn shear_bench_warms_up_and_compares_with_lammps_when_installed() {
    let (out, have_lmp) = bench(
        &[
            "--scene",
            "shear",
            "--n-side",
            "9",
            "--steps",
            "1000",
            "--warmup-strain",
            "0.5",
            "--threads-list",
            "1",
        ],
        "shear",
    );
    assert!(out.contains("warm-up: 5000 steps (strain 0.50)"));
    // The warmed state is a sheared flow: its peculiar temperature is set by the shear.
    let t_rel: f64 = out
        .lines()
        .find_map(|l| l.split(" = ").nth(1))
        .and_then(|l| l.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .expect("warm-up temperature");
    assert!(t_rel > 1e-3 && t_rel < 10.0, "T/(gamma_dot d)^2 = {t_rel}");
    assert!(out.contains("window mean T") && out.contains("physics agrees"));
    // grains' stress ratio from its diagnostics run: a sheared dense flow has 0 < µ < 1.5.
    let mu: f64 = out
        .lines()
        .find(|l| l.starts_with("grains (untimed run with diagnostics)"))
        .and_then(|l| l.split("mu = tau/P ").nth(1))
        .and_then(|l| l.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .expect("grains' stress line");
    assert!(mu > 0.0 && mu < 1.5, "mu = {mu}");
    assert!(out.contains(if have_lmp {
        "stress agrees"
    } else {
        "stress: grains alone"
    }));
    if have_lmp {
        assert!(out.contains("ratio: "));
        // LAMMPS' own stress line, compared with grains'.
        assert!(out.lines().any(
            |l| l.starts_with("lammps gran/hooke (history), 1 MPI rank(s)")
                && l.contains("mu = tau/P")
        ));
    }
}

#[test]
fn cohesive_bench_times_the_gas_with_and_without_its_well() {
    let (out, have_lmp) = bench(
        &[
            "--scene",
            "cohesive",
            "--n-side",
            "10",
            "--steps",
            "400",
            "--threads-list",
            "1",
        ],
        "cohesive",
    );
    assert!(
        out.contains("grains, 1 thread(s): ") && out.contains("grains + vdw_well, 1 thread(s): ")
    );
    assert!(out.contains("grains + vdw_well memory: "));
    // The run without the well is the one the peers' decay is checked against.
    assert!(out.contains("physics agrees"));
    let cost: f64 = out
        .lines()
        .find_map(|l| l.split("cost of the well ").nth(1))
        .and_then(|l| l.split('x').next())
        .and_then(|v| v.parse().ok())
        .expect("the well's cost line");
    assert!(cost.is_finite() && cost > 0.0, "cost {cost}");
    if have_lmp {
        assert!(out.contains("ratio: ") && out.contains("without the well)"));
    }
}

#[test]
fn bench_refuses_flags_out_of_range() {
    for (args, want) in [
        (
            &["--restitution", "1.2"][..],
            "--restitution 1.2: allowed 0 < restitution < 1",
        ),
        (
            &["--scene", "shear", "--mu", "-0.1"][..],
            "--mu -0.1: allowed mu >= 0",
        ),
        (
            &["--scene", "shear", "--rate", "0"][..],
            "--rate 0: allowed 0 < rate <= 10",
        ),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_grains"))
            .arg("bench")
            .args(args)
            .args(["--peer", "none", "--steps", "1"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(want), "{args:?}: {err}");
    }
}
