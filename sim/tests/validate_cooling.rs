//! ch3 acceptance on the small cooling scenes, through the real pipeline: `grains validate
//! cooling` runs the scene on iceoryx2 with `grains-analyze cooling,clusters` attached as its
//! own process, and the tables it wrote are checked here.

use arrow::array::{Array, Float64Array};
use arrow::ipc::reader::FileReader;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn columns(path: &Path) -> HashMap<String, Vec<f64>> {
    let r = FileReader::try_new(std::fs::File::open(path).unwrap(), None).unwrap();
    let mut cols: HashMap<String, Vec<f64>> = HashMap::new();
    for b in r {
        let b = b.unwrap();
        for (k, f) in b.schema().fields().iter().enumerate() {
            if let Some(a) = b.column(k).as_any().downcast_ref::<Float64Array>() {
                cols.entry(f.name().clone())
                    .or_default()
                    .extend(a.values().iter());
            }
        }
    }
    cols
}

/// Runs `grains validate cooling --scene NAME` and returns the cooling and clusters tables.
fn validate(scene: &str) -> (HashMap<String, Vec<f64>>, HashMap<String, Vec<f64>>) {
    let out = std::env::temp_dir().join(format!("grains-val-{}-{scene}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_grains"))
        .args(["validate", "cooling", "--scene", scene, "--out"])
        .arg(&out)
        .env("CI", "true")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    println!("{text}");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join(format!("{scene}.png")).exists(), "figure written");
    let tables: PathBuf = std::fs::read_dir(out.join("tables"))
        .unwrap()
        .next()
        .expect("one run")
        .unwrap()
        .path();
    (
        columns(&tables.join("analysis_cooling.arrow")),
        columns(&tables.join("analysis_clusters.arrow")),
    )
}

fn crossing(s: &[f64], y: &[f64], level: f64) -> f64 {
    (1..s.len())
        .find_map(|k| {
            (y[k - 1] < level && y[k] >= level)
                .then(|| s[k - 1] + (level - y[k - 1]) / (y[k] - y[k - 1]) * (s[k] - s[k - 1]))
        })
        .expect("reaches the level")
}

/// ch3 §5.1: Haff's law against DEM for ε = 0.7 without cohesion. One run of N = 4000 has a
/// sampling noise of √(2/(3N)) = 1.3 % in T (ch3 §6 item 11); a correct soft-sphere DEM cools a
/// few per cent slower than Haff (a trusted code stays 3–4 % above at t/τ = 1), so 5 % holds
/// the physics and the noise with room, and fails for a wrong collision rate or dissipation.
#[test]
fn v4_noncohesive_eps07_small_follows_haff_within_5_percent_to_one_haff_time() {
    let (c, _) = validate("cooling-md-eps0.7-small");
    let (s, th, haff) = (&c["s"], &c["theta"], &c["theta_haff"]);
    assert!(*s.last().unwrap() >= 0.999, "runs to t/tau_Haff = 1");
    let worst = s
        .iter()
        .zip(th.iter().zip(haff))
        .filter(|(x, _)| **x <= 1.0 + 1e-9)
        .map(|(_, (a, b))| a / b - 1.0)
        .fold(0.0f64, |m, d| if d.abs() > m.abs() { d } else { m });
    let (om, oe, t) = (&c["omega"], &c["omega_enskog"], &c["time"]);
    let (mut num, mut den) = (0.0, 0.0);
    for k in 1..t.len() {
        num += om[k] * (t[k] - t[k - 1]);
        den += oe[k] * (t[k] - t[k - 1]);
    }
    println!(
        "largest T/T_Haff - 1 up to t/tau = 1: {:+.2} %; collision frequency / Enskog {:.4}",
        100.0 * worst,
        num / den
    );
    assert!(worst.abs() < 0.05);
}

/// ch3 V3/V4 on the small strong-cohesion scene (ε = 0.7, |Ha0| = 2.4, well shifted at 10 d0 so
/// the theory is evaluated at |Ha(T0)| = 2.16): T within 15 % of eq. 3.6 through the first
/// three collisions per particle, and ⟨Z⟩ crossing 1 within 50 % of the eq. 3.8 time.
#[test]
fn v3_v4_strong_cohesion_small_follows_eq_3_6_and_the_z_ode() {
    let (c, k) = validate("cooling-md-eps0.7-ha2.4-small");
    let (s, th, pres, coll) = (
        &c["s"],
        &c["theta"],
        &c["theta_present"],
        &c["collisions_new"],
    );
    let worst = (0..s.len())
        .filter(|&i| coll[i] <= 3.0)
        .map(|i| th[i] / pres[i] - 1.0)
        .fold(0.0f64, |m, d| if d.abs() > m.abs() { d } else { m });
    let s_dem = crossing(s, &k["z_mean"], 1.0);
    let s_ode = crossing(s, &c["z_present"], 1.0);
    println!(
        "largest T/T_3.6 - 1 through 3 collisions per particle: {:+.2} %; <Z> = 1 at t/tau {s_dem:.4} (DEM) vs {s_ode:.4} (eq. 3.8)",
        100.0 * worst
    );
    assert!(worst.abs() < 0.15);
    assert!((s_dem / s_ode - 1.0).abs() < 0.5);
}
