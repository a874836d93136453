//! End-to-end: `grains run` with `grains-view --save` beside it and `grains-record`, then the
//! recorded MCAP through `grains-view --from`. Both .rrd files are read back by the Rerun SDK's
//! own Python reader (rerun-sdk 0.36.3, `GRAINS_PYTHON`): particle points per frame, one scalar
//! row per analyzer message, the blueprint, and the same values live and replayed. A viewer
//! killed mid-run leaves the run complete.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

fn bin(name: &str) -> PathBuf {
    Path::new(env!("CARGO_BIN_EXE_grains-view")).with_file_name(name)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("grains-view-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn python() -> Option<std::ffi::OsString> {
    let py = std::env::var_os("GRAINS_PYTHON");
    if py.is_none() {
        assert!(
            std::env::var("CI").is_err(),
            "GRAINS_PYTHON must name a Python with rerun-sdk 0.36.3 and mcap under CI"
        );
        println!("GRAINS_PYTHON not set: the .rrd files were not read back");
    }
    py
}

fn summary(py: &std::ffi::OsStr, rrd: &Path, mcap: Option<&Path>) -> Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("python/rrd_summary.py");
    let mut c = Command::new(py);
    c.arg(script).arg(rrd);
    if let Some(m) = mcap {
        c.arg("--mcap").arg(m);
    }
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "rrd_summary {}: {}",
        rrd.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

const N: u64 = 2000;

#[test]
fn live_and_replayed_recordings_hold_the_run() {
    let d = tmp("live");
    let run = format!("view-{}", std::process::id());
    let live = d.join("live.rrd");
    let st = Command::new(bin("grains"))
        .args([
            "run",
            "cooling-small",
            "--run-id",
            &run,
            "--analyze",
            "cooling",
        ])
        .arg("--record")
        .arg(&d)
        .arg("--view-save")
        .arg(&live)
        .env("CI", "true")
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(st.success(), "grains run: {st}");
    let mcap = d.join(&run).join("run.mcap");
    // Replayed with the live viewer's frame budget (10 Hz of the recorded publication clock),
    // and with every frame.
    let replay = d.join("replay.rrd");
    let every = d.join("every.rrd");
    let mut every_printed = String::new();
    for (file, hz) in [(&replay, "10"), (&every, "0")] {
        let out = Command::new(bin("grains-view"))
            .arg("--from")
            .arg(&mcap)
            .arg("--save")
            .arg(file)
            .args(["--max-hz", hz])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let printed = String::from_utf8_lossy(&out.stdout);
        // cooling-small: 20000 steps, a frame every 2000 steps.
        assert!(printed.contains("11 frames"), "{printed}");
        every_printed = printed.into_owned();
    }
    assert!(std::fs::metadata(&live).unwrap().len() > 0);

    let Some(py) = python() else { return };
    let l = summary(&py, &live, None);
    let r = summary(&py, &replay, Some(&mcap));
    let e = summary(&py, &every, None);
    let ent = |s: &Value, e: &str| s["entities"][e].as_object().cloned().unwrap_or_default();

    // Particles: with no budget every frame is drawn with all N points; the live viewer drew
    // the frames the budget admitted (all of them unless the lossy subscription dropped one),
    // with the same values as the replay under the same budget.
    let ep = ent(&e, "/particles");
    assert_eq!(
        ep.len(),
        11,
        "frames drawn without a budget (grains-view said: {every_printed})"
    );
    for (step, v) in &ep {
        assert_eq!(v[0].as_u64(), Some(N), "points at step {step}");
    }
    let (lp, rp) = (ent(&l, "/particles"), ent(&r, "/particles"));
    assert!(
        lp.len() >= 2 && rp.len() >= 2,
        "frames drawn: live {} replay {}",
        lp.len(),
        rp.len()
    );
    // The live viewer logs every frame it receives (frame/temperature) before the budget. A
    // frame its lossy subscription dropped moves its budget's clock, so after one the live and
    // the replayed viewer may draw different frames; without a drop they draw the same ones.
    let received = ent(&l, "/frame/temperature").len();
    let mut shared = 0;
    for (step, v) in &lp {
        assert_eq!(
            Some(v),
            ep.get(step),
            "particles at step {step}, live vs every frame"
        );
        if let Some(w) = rp.get(step) {
            assert_eq!(v, w, "particles at step {step}, live vs replay");
            shared += 1;
        }
    }
    if received == ep.len() {
        assert_eq!(
            lp.keys().collect::<Vec<_>>(),
            rp.keys().collect::<Vec<_>>(),
            "frames drawn live and replayed under the same budget, no frame lost live"
        );
    } else {
        assert!(shared >= 1, "no frame drawn both live and replayed");
    }
    println!(
        "frames drawn: live {}, replay {} (same budget), both {shared}, all {}; live received {received}",
        lp.len(),
        rp.len(),
        ep.len()
    );

    // One scalar row per analyzer message of the recording, equal live and replayed. The live
    // viewer and the recorder are separate subscribers: either may miss an analysis message at
    // the edges of the run (one that appears before it discovered the topic, or the last one,
    // published after run/end), so values are compared where both have the step, and at most
    // one step may be missing from either side.
    let n_msgs = r["analysis_messages"][format!("grains/{run}/analysis/cooling")]
        .as_u64()
        .unwrap();
    assert!(n_msgs >= 9, "analysis/cooling messages recorded: {n_msgs}");
    for col in ["theta", "theta_haff", "theta_present", "z_sticking"] {
        let e = format!("/analysis/cooling/{col}");
        let (rs, ls) = (ent(&r, &e), ent(&l, &e));
        assert_eq!(rs.len() as u64, n_msgs, "{e} rows");
        let mut shared = 0;
        for (step, v) in &ls {
            if let Some(w) = rs.get(step) {
                assert_eq!(v, w, "{e} at step {step}, live vs replay");
                shared += 1;
            }
        }
        assert!(
            shared + 1 >= ls.len().max(rs.len()),
            "{e}: live {} replay {} shared {shared}",
            ls.len(),
            rs.len()
        );
    }
    assert_eq!(ent(&r, "/frame/temperature").len(), 11);

    // The cooling blueprint travelled with both recordings.
    for s in [&l, &r] {
        let views: Vec<&str> = s["views"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(Value::as_str)
            .collect();
        for v in ["particles", "T/T0 against Haff, eq. 3.6 and Müller", "run"] {
            assert!(views.contains(&v), "view {v} missing: {views:?}");
        }
        let stat = s["static"].to_string();
        assert!(stat.contains("/box") && stat.contains("/run"), "{stat}");
    }
}

#[test]
fn a_viewer_killed_mid_run_leaves_the_run_complete() {
    let d = tmp("killed");
    let run = format!("view-kill-{}", std::process::id());
    let log = d.join("viewer.log");
    let mut viewer = Command::new(bin("grains-view"))
        .args(["--run", &run, "--save"])
        .arg(d.join("v.rrd"))
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&log).unwrap())
        .spawn()
        .unwrap();
    // Two subscribers: the viewer started above and the recorder the run launches, so the run
    // starts only when both follow it (with one, the viewer alone could let it start before the
    // recorder connected, and the recording would miss run/start).
    let mut sim = Command::new(bin("grains"))
        .args([
            "run",
            "cooling-small",
            "--run-id",
            &run,
            "--wait-subscribers",
            "2",
        ])
        .arg("--record")
        .arg(&d)
        .env("CI", "true")
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    // Kill the viewer once it draws the run (it logs "drawing run" at run/start), mid-run.
    let t0 = std::time::Instant::now();
    while !std::fs::read_to_string(&log)
        .unwrap_or_default()
        .contains("drawing run")
    {
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "the viewer never saw the run"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    viewer.kill().unwrap();
    viewer.wait().unwrap();
    let st = sim.wait().unwrap();
    assert!(st.success(), "run after the viewer was killed: {st}");
    let out = Command::new(bin("grains-view"))
        .arg("--from")
        .arg(d.join(&run).join("run.mcap"))
        .arg("--save")
        .arg(d.join("after.rrd"))
        .output()
        .unwrap();
    let printed = String::from_utf8_lossy(&out.stdout);
    assert!(printed.contains("11 frames"), "{printed}");
}

#[test]
fn blueprint_files_hold_one_blueprint_per_kind() {
    let d = tmp("blueprints");
    let st = Command::new(bin("grains-view"))
        .arg("--write-blueprints")
        .arg(&d)
        .status()
        .unwrap();
    assert!(st.success());
    let Some(py) = python() else { return };
    for (kind, view) in [
        ("cooling", "T/T0 against Haff, eq. 3.6 and Müller"),
        ("shear", "stress: σ*, μ"),
        ("gas-solid", "T/T0 against the mean-field ODE"),
        ("collision", "kinetic temperature"),
    ] {
        let s = summary(&py, &d.join(format!("{kind}.rbl")), None);
        let views = s["views"].to_string();
        assert!(
            views.contains(view) && views.contains("particles"),
            "{kind}: {views}"
        );
        assert_eq!(
            s["entities"].as_object().map(|m| m.len()),
            Some(0),
            "{kind}: no data"
        );
    }
}
