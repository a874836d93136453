//! End-to-end tests of the `grains` binary: it is started as a process and its output parsed.

use std::process::Command;

fn grains(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_grains"))
        .args(args)
        .env("CI", "true")
        .output()
        .expect("grains runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Table rows (after the header line starting with `param`), split on whitespace.
fn table(stdout: &str) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let mut on = false;
    for l in stdout.lines() {
        if l.trim_start().starts_with("param") {
            on = true;
            continue;
        }
        if on && !l.starts_with("wrote") {
            rows.push(l.split_whitespace().map(String::from).collect());
        }
    }
    rows
}

#[test]
fn collide_lsd_noncohesive_matches_exact() {
    let (code, out, err) = grains(&["collide", "--model", "lsd", "--restitution", "0.9"]);
    assert_eq!(code, 0, "{err}");
    let rows = table(&out);
    assert_eq!(rows.len(), 1);
    let eps_c: f64 = rows[0][4].parse().unwrap();
    println!("{out}");
    assert!((eps_c - 0.9).abs() / 0.9 < 0.015);
}

#[test]
fn collide_kk_sweep_writes_csv() {
    let dir = std::env::temp_dir().join(format!("grains-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("sweep.csv");
    let (code, out, err) = grains(&[
        "collide",
        "--model",
        "kk",
        "--restitution",
        "0.9",
        "--ha0",
        "2",
        "--bond",
        "1e-6",
        "--d0-ratio",
        "1e4",
        "--sweep",
        "ha0=0.01..100:9",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    println!("{out}");
    let rows = table(&out);
    assert_eq!(rows.len(), 9);
    for r in &rows {
        // DEM ε_c beside the exact one, within 1 % wherever the contact ended.
        if let (Ok(dem), Ok(ex)) = (r[4].parse::<f64>(), r[5].parse::<f64>()) {
            assert!((dem - ex).abs() / ex < 0.01, "row {r:?}");
        }
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 10);
    assert!(text.starts_with("param,value,Pi"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn run_default_scene_briefly() {
    let (code, out, err) = grains(&["run", "--steps", "300", "--every", "100"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("Pi_crit"), "resolved table printed");
    assert!(out.contains("time step limited by"));
    assert!(out.contains("particle-steps/s"));
}

#[test]
fn bad_scene_exits_2_naming_file_line_key() {
    let dir = std::env::temp_dir().join(format!("grains-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("bad.toml");
    let text = include_str!("../scenes/cooling-small.toml")
        .replace("restitution = 0.7", "restitution = 1.7");
    std::fs::write(&p, text).unwrap();
    let (code, _out, err) = grains(&["run", p.to_str().unwrap()]);
    println!("{err}");
    assert_eq!(code, 2);
    assert!(err.contains("bad.toml:24:"), "{err}");
    assert!(err.contains("effects.contact.restitution"));
    assert!(err.contains("0 <= restitution <= 1"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn effects_list_names_every_law() {
    let (code, out, _) = grains(&["effects", "--list"]);
    assert_eq!(code, 0);
    for name in [
        "lsd",
        "hertz",
        "kk",
        "vdw_well",
        "tangential_spring",
        "gravity",
    ] {
        assert!(out.contains(name), "{name} missing");
    }
}
