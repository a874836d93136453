//! The Python example (`analyzers/python/temperature.py`, eclipse-zenoh + pyarrow only) receives
//! and decodes the frames of a real `grains run` over zenoh. It needs a Python with those
//! packages: `GRAINS_PYTHON` names it (CI sets it to its virtualenv). Under CI the test fails when
//! it is missing; elsewhere it says so and passes.

use grains_core::scene::Scene;
use std::process::{Command, Stdio};

const SCENE: &str = "name = \"py\"\nseed = 9\n[domain]\nsolid_fraction = 0.1\n[particles]\ncount = 500\ndiameter = 1.0\ndensity = 1.0\n\
[initial]\ntemperature = 1.0\n[effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.7\n[time]\nsteps = 300\n[output]\nevery = 100\n";

#[test]
fn python_zenoh_client_decodes_frames() {
    let Some(python) = std::env::var_os("GRAINS_PYTHON") else {
        assert!(
            std::env::var_os("CI").is_none(),
            "GRAINS_PYTHON must name a Python with eclipse-zenoh and pyarrow under CI"
        );
        println!("GRAINS_PYTHON not set: the Python client test needs eclipse-zenoh and pyarrow (see .ci/run)");
        return;
    };
    let dir = std::env::temp_dir().join(format!("grains-py-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let port = 19000 + (std::process::id() % 1000) as u16;
    let ep = format!("tcp/127.0.0.1:{port}");
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../analyzers/python/temperature.py"
    );
    let py = Command::new(&python)
        .args([
            script,
            "--connect",
            &ep,
            "--run",
            "pytest1",
            "--timeout",
            "60",
        ])
        .stdout(Stdio::piped())
        .spawn()
        .expect("python starts");
    let run = Command::new(env!("CARGO_BIN_EXE_grains"))
        .args([
            "run",
            scene.to_str().unwrap(),
            "--run-id",
            "pytest1",
            "--bus",
            "zenoh",
            "--zenoh-listen",
            &ep,
            "--wait-subscribers",
            "1",
        ])
        .env("CI", "true")
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let out = py.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    println!("{text}");
    assert!(out.status.success());
    // Reference temperatures of the same scene stepped in-process.
    let mut b = Scene::parse("py.toml", SCENE).unwrap().build().unwrap();
    let mut want = vec![b.world.particles.temperature()];
    for k in 1..=b.steps {
        b.stepper.step(&mut b.world, &mut ()).unwrap();
        if k % 100 == 0 {
            want.push(b.world.particles.temperature());
        }
    }
    let got: Vec<f64> = text
        .lines()
        .filter_map(|l| l.split(" T ").nth(1))
        .map(|t| t.trim().parse().unwrap())
        .collect();
    assert_eq!(got.len(), want.len(), "every frame decoded in Python");
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() <= 1e-8 * w, "Python T {g} vs {w}");
    }
    assert!(text.contains("run/end completed"));
}
