//! `grains sweep`: each point runs on the bus with the stress, temperature, clusters and
//! anisotropy analyzers, the swept key reaches the resolved parameters (Ha_γ̇ equals the ha0 of the point),
//! one non-cohesive reference run serves every point's ⟨ξ_y*⟩, and the table and figure are
//! written; a key whose table the scene lacks is refused before anything runs.

use std::path::Path;
use std::process::Command;

/// `grains sweep SCENE --param PARAM`, the start of every command here.
fn sweep(scene: &Path, param: &str) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_grains"));
    c.arg("sweep").arg(scene).args(["--param", param]);
    c
}

const SCENE: &str = r#"name = "sweep-test"
kind = "shear"
seed = 3
[domain]
solid_fraction = 0.5
[particles]
count = 500
diameter = 1.0
density = 1.0
[initial]
placement = "fcc"
temperature = 0.01
[effects.contact]
model = "lsd"
stiffness = 1.0e5
restitution = 0.7
[effects.cohesion]
model = "vdw_well"
well = "offset"
ha0 = 1.0
d0_ratio = 100.0
cutoff = 10.0
[shear]
rate = 1.0
strain = 2.0
[output]
every = 500
"#;

#[test]
fn sweep_runs_every_point_and_collects_its_table() {
    let d = std::env::temp_dir().join(format!("grains-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let scene = d.join("s.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let bad = sweep(&scene, "effects.friction.mu=0.1..0.5:2")
        .arg("--out")
        .arg(d.join("bad"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        !bad.status.success() && err.contains("[effects.friction]") && err.contains("s.toml"),
        "{err}"
    );

    let o = sweep(&scene, "effects.cohesion.ha0=0.1..10:2")
        .arg("--out")
        .arg(d.join("out"))
        .env("CI", "true")
        .output()
        .unwrap();
    println!("{}", String::from_utf8_lossy(&o.stdout));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(d.join("out/sweep.png").exists());
    let csv = std::fs::read_to_string(d.join("out/sweep.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let at = |c: &str| {
        head.iter()
            .position(|h| *h == c)
            .unwrap_or_else(|| panic!("{c}"))
    };
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 2);
    for (r, ha) in rows.iter().zip([0.1, 10.0]) {
        assert!((r[at("effects.cohesion.ha0")] / ha - 1.0).abs() < 1e-9);
        assert!(
            (r[at("Ha_gamma")] / ha - 1.0).abs() < 1e-9,
            "Ha_gamma {} vs {ha}",
            r[at("Ha_gamma")]
        );
        assert!(
            r[at("mu")].is_finite() && r[at("sigma_star")] > 0.0,
            "{r:?}"
        );
        // Every pair counted in <Z> is within the tolerance d0, where the offset well is at
        // least half its contact value: <Phi_loc>/Phi_vdW >= <Z>/2.
        assert!(
            r[at("z_mean")] > 0.0 && r[at("phi_loc")] >= 0.5 * r[at("z_mean")],
            "Z {} Phi_loc {}",
            r[at("z_mean")],
            r[at("phi_loc")]
        );
        assert!(
            r[at("xi_y0")] > 0.0 && r[at("xi_star_y")].is_finite(),
            "{r:?}"
        );
        // The fabric projection is bounded: |u_2^1/u_0^0| = √15 |F_xy| ≤ √15/2.
        assert!(r[at("u21_over_u00")].abs() <= 0.5 * 15f64.sqrt(), "{r:?}");
    }
    // One reference for both points (cohesion is the only difference between them).
    assert_eq!(rows[0][at("xi_y0")], rows[1][at("xi_y0")]);
    let runs = std::fs::read_dir(d.join("out/tables")).unwrap().count();
    assert_eq!(runs, 3, "two points and one reference");

    // The same tables averaged again without running (runs.csv names each point's run).
    let o = sweep(&scene, "effects.cohesion.ha0=0.1..10:2")
        .args(["--recollect", "--out"])
        .arg(d.join("out"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let again = std::fs::read_to_string(d.join("out/sweep.csv")).unwrap();
    assert_eq!(again, csv, "--recollect against the sweep that ran");
    assert_eq!(
        std::fs::read_dir(d.join("out/tables")).unwrap().count(),
        3,
        "nothing ran"
    );

    // An earlier sweep drawn beside this one: its table is read back (the figure is redrawn,
    // the table unchanged); a directory without a table is refused before any point runs.
    let png = std::fs::read(d.join("out/sweep.png")).unwrap();
    let o = sweep(&scene, "effects.cohesion.ha0=0.1..10:2")
        .arg("--recollect")
        .arg("--compare")
        .arg(d.join("out"))
        .arg("--out")
        .arg(d.join("out"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read_to_string(d.join("out/sweep.csv")).unwrap(),
        csv
    );
    assert_ne!(
        std::fs::read(d.join("out/sweep.png")).unwrap(),
        png,
        "open circles drawn"
    );
    let o = sweep(&scene, "effects.cohesion.ha0=0.1..10:2")
        .arg("--compare")
        .arg(d.join("none"))
        .arg("--out")
        .arg(d.join("never"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("none/sweep.csv"),
        "{err}"
    );
    assert!(!d.join("never").exists(), "nothing ran");

    // Two points at once, with a key set for every run (the integer 2 goes into the float
    // strain), give the same table to the last digit: each run is deterministic whatever runs
    // beside it, and the reference is paired after all have ended.
    let o = sweep(&scene, "effects.cohesion.ha0=0.1..10:2")
        .args(["--jobs", "2"])
        .args(["--set", "shear.strain=2", "--out"])
        .arg(d.join("jobs"))
        .env("CI", "true")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let jobs = std::fs::read_to_string(d.join("jobs/sweep.csv")).unwrap();
    assert_eq!(jobs, csv, "--jobs 2 against one at a time");
    assert_eq!(std::fs::read_dir(d.join("jobs/tables")).unwrap().count(), 3);
}
