//! End-to-end: a sheared frictional cohesive scene (`shear-frictional-small`) run by `grains run`
//! with `stress`, `temperature` and `anisotropy` as a real analyzer process on iceoryx2. Checks
//! what the ch4 analyzers must show on any sheared run: the flow becomes steady, the shear work
//! equals the dissipation over the steady window (energy budget from the step's counters), the
//! viscous heating τ γ̇ V from the published stress equals the dissipation rate, the peculiar
//! energy's budget with the step's integrated heating closes to the integration error, and the
//! contacts gather along the compression axis.

use arrow::array::{Array, Float64Array, RecordBatch, UInt8Array};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn sibling(name: &str) -> PathBuf {
    Path::new(env!("CARGO_BIN_EXE_grains-analyze")).with_file_name(name)
}

fn read(path: &Path) -> Vec<RecordBatch> {
    let f = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    arrow::ipc::reader::FileReader::try_new(f, None)
        .unwrap()
        .map(|b| b.unwrap())
        .collect()
}

fn column(batches: &[RecordBatch], name: &str) -> Vec<f64> {
    batches
        .iter()
        .flat_map(|b| {
            b.column_by_name(name)
                .unwrap_or_else(|| panic!("column {name}"))
                .as_any()
                .downcast_ref::<Float64Array>()
                .unwrap()
                .values()
                .to_vec()
        })
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn sheared_run_is_steady_closes_its_energy_budget_and_is_anisotropic() {
    let dir = std::env::temp_dir().join(format!("grains-shear-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let run = "shear";
    let an = Command::new(env!("CARGO_BIN_EXE_grains-analyze"))
        .args(["stress,temperature,anisotropy", "--run", run, "--lossless"])
        .args(["--out", dir.to_str().unwrap()])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let sim = Command::new(sibling("grains"))
        .args(["run", "shear-frictional-small", "--run-id", run])
        .args(["--wait-subscribers", "1"])
        .env("CI", "true")
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(sim.success(), "grains run: {sim:?}");
    let out = an.wait_with_output().unwrap();
    let report = String::from_utf8_lossy(&out.stdout);
    println!("{report}");
    assert!(out.status.success());
    assert!(report.contains("0 skipped"), "{report}");

    let d = dir.join(run);
    let stress = read(&d.join("analysis_stress.arrow"));
    let temp = read(&d.join("analysis_temperature.arrow"));
    let aniso = read(&d.join("analysis_anisotropy.arrow"));
    let strain = column(&stress, "strain");
    assert!(strain.len() >= 100, "{} stress rows", strain.len());
    // Steady from the temperature analyzer's flag; averages over the steady frames only.
    let steady: Vec<bool> = temp
        .iter()
        .flat_map(|b| {
            b.column_by_name("steady")
                .unwrap()
                .as_any()
                .downcast_ref::<UInt8Array>()
                .unwrap()
                .values()
                .to_vec()
        })
        .map(|x| x == 1)
        .collect();
    let first = steady
        .iter()
        .position(|&s| s)
        .expect("the flow never became steady");
    assert!(
        strain[first] < 0.5 * strain[strain.len() - 1],
        "steady only from strain {}",
        strain[first]
    );
    let last = strain.len() - 1;
    let w = column(&stress, "shear_work");
    let dd = column(&stress, "dissipated_dashpot");
    let df = column(&stress, "dissipated_friction");
    let work = w[last] - w[first];
    let dissipated = (dd[last] - dd[first]) + (df[last] - df[first]);
    let budget = (work - dissipated) / work;
    let h = column(&stress, "viscous_heating");
    let res = column(&stress, "budget_residual");
    let mean_flow = column(&stress, "mean_flow_work");
    let peculiar = (res[last] - res[first]) / (h[last] - h[first]);
    let heating = mean(&column(&stress, "heating_rate")[first + 1..]);
    let diss_rate = mean(&column(&stress, "dissipation_rate")[first + 1..]);
    let mu = mean(&column(&stress, "mu")[first..]);
    let u21 = mean(&column(&aniso, "u21_over_u00")[first..]);
    let z = mean(&column(&aniso, "Z")[first..]);
    let t = mean(&column(&temp, "T_scaled")[first..]);
    println!(
        "steady from strain {:.2}: W {work:.4e}, D {dissipated:.4e} (budget {budget:+.4}), tau gamma V {heating:.4e} vs dD/dt {diss_rate:.4e}, mu {mu:.3}, T/(gD)^2 {t:.4}, u21/u00 {u21:.4}, <Z> {z:.3}",
        strain[first]
    );
    println!(
        "peculiar budget residual {peculiar:+.2e} of the heating; W - H over the window {:.3e} ({:+.4} of W)",
        mean_flow[last] - mean_flow[first],
        (mean_flow[last] - mean_flow[first]) / work
    );
    // ch4 §1.5: energy enters only by shear work and leaves by dissipation.
    assert!(budget.abs() < 0.02, "shear work vs dissipation {budget}");
    // d(K' + U) = H − D exactly but for the integration error (sim/core/tests/shear.rs).
    assert!(
        peculiar.abs() < 3e-3,
        "peculiar budget residual {peculiar:e} of the heating"
    );
    // The stress the step published, times γ̇ V, is the power the boundary puts in.
    assert!(
        (heating / diss_rate - 1.0).abs() < 0.03,
        "heating {heating} vs dissipation {diss_rate}"
    );
    assert!(
        u21 > 0.0,
        "contacts along the compression axis: u21/u00 = {u21}"
    );
    assert!(mu > 0.0 && t > 0.0 && z > 0.0);
}
