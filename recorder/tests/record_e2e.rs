//! End-to-end: `grains run` and `grains-record` as real processes. What is stored is read back by
//! the recorder's reader and by independent ones (Python mcap, pyarrow, duckdb, when
//! `GRAINS_PYTHON` names a Python with them); crash recovery after kill -9; unwritable
//! directories; replay sends the recorded bytes again.

use grains_recorder::mcap_file::read_all;
use grains_stream::bus::{Bus, Delivery, Inlet, Received};
use grains_stream::codec::decode;
use grains_stream::schema::{particles, run_end};
use grains_stream::topic::TopicPattern;
use grains_stream::transport::iox2::Iox2Bus;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn grains() -> PathBuf {
    Path::new(env!("CARGO_BIN_EXE_grains-record")).with_file_name("grains")
}

const SCENE: &str = "name = \"rec\"\nseed = 2\n[domain]\nsolid_fraction = 0.1\n[particles]\ncount = 800\ndiameter = 1.0\ndensity = 1.0\n\
[initial]\ntemperature = 1.0\n[effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.7\n\
[effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 0.5\nd0_ratio = 100.0\n[time]\nsteps = 400\n[output]\nevery = 20\n";

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("grains-rec-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn record(dir: &Path, run: &str) -> Child {
    Command::new(env!("CARGO_BIN_EXE_grains-record"))
        .args(["--run", run, "--dir"])
        .arg(dir)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap()
}

/// `grains run` of `scene`, waiting for `subscribers` subscribers before the first frame.
fn run_scene(scene: &str, dir: &Path, run: &str, subscribers: usize) -> Child {
    let p = dir.join("scene.toml");
    std::fs::write(&p, scene).unwrap();
    Command::new(grains())
        .arg("run")
        .arg(&p)
        .args([
            "--run-id",
            run,
            "--wait-subscribers",
            &subscribers.to_string(),
        ])
        .env("CI", "true")
        .stdout(Stdio::null())
        .spawn()
        .unwrap()
}

/// Per topic: the sequence numbers stored, in file order.
fn seqs(file: &Path, truncated: bool) -> BTreeMap<String, Vec<u64>> {
    let (msgs, _) = read_all(file, truncated).unwrap();
    let mut m: BTreeMap<String, Vec<u64>> = BTreeMap::new();
    for s in &msgs {
        m.entry(s.topic.clone())
            .or_default()
            .push(decode(&s.data).unwrap().header.seq);
    }
    m
}

fn gapless(v: &[u64]) -> bool {
    let mut s = v.to_vec();
    s.sort_unstable();
    s == (0..v.len() as u64).collect::<Vec<_>>()
}

#[test]
fn recording_is_complete_and_readable() {
    let d = tmp("complete");
    let run = format!("rec{}", std::process::id());
    let rec = record(&d, &run);
    let status = run_scene(SCENE, &d, &run, 1).wait().unwrap();
    assert!(status.success());
    let out = rec.wait_with_output().unwrap();
    assert!(out.status.success(), "recorder failed");
    let rd = d.join(&run);
    let s = seqs(&rd.join("run.mcap"), false);
    for (topic, v) in &s {
        assert!(gapless(v), "{topic} not gapless");
    }
    assert_eq!(s[&format!("grains/{run}/frame/particles")].len(), 21);
    // Frame 3 from MCAP equals its row group in particles.parquet.
    let (msgs, _) = read_all(&rd.join("run.mcap"), false).unwrap();
    let f3 = msgs
        .iter()
        .map(|m| decode(&m.data).unwrap())
        .find(|m| m.header.stream == "frame/particles" && m.header.seq == 3)
        .unwrap();
    let frame = particles::decode(&f3.batch).unwrap();
    let file = std::fs::File::open(rd.join("particles.parquet")).unwrap();
    let reader =
        parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file).unwrap();
    assert_eq!(reader.metadata().num_row_groups(), 21);
    let batch = reader
        .with_row_groups(vec![3])
        .build()
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    let x = batch
        .column_by_name("pos_x")
        .unwrap()
        .as_any()
        .downcast_ref::<arrow::array::Float64Array>()
        .unwrap();
    assert!(
        x.values().iter().zip(&frame.pos).all(|(a, p)| *a == p.x),
        "parquet frame 3 differs from the MCAP payload"
    );
    let toml_text = std::fs::read_to_string(rd.join("run.toml")).unwrap();
    let t: toml::Table = toml::from_str(&toml_text).unwrap();
    assert_eq!(t["scene"]["toml"].as_str().unwrap(), SCENE);
    assert!(t["resolved"].get("Pi").is_some());
    println!(
        "recorded {run}: {:?}",
        s.iter()
            .map(|(k, v)| (k.rsplit('/').next().unwrap().to_string(), v.len()))
            .collect::<Vec<_>>()
    );

    if let Some(py) = std::env::var_os("GRAINS_PYTHON") {
        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/python/check_recording.py");
        let o = Command::new(py).arg(script).arg(&rd).output().unwrap();
        let text = String::from_utf8_lossy(&o.stdout);
        println!("{text}{}", String::from_utf8_lossy(&o.stderr));
        assert!(o.status.success() && text.contains("recording ok"));
    } else {
        assert!(
            std::env::var_os("CI").is_none(),
            "GRAINS_PYTHON must be set under CI"
        );
        println!("GRAINS_PYTHON not set: the independent Python readers were not run");
    }
}

/// A slow lossy subscriber beside the recorder: the recording has zero gaps (20k particles,
/// frames every 5 steps), the slow one skips frames and the run completes.
#[test]
fn slow_analyzer_does_not_cost_the_recording() {
    let d = tmp("slow");
    let run = format!("recslow{}", std::process::id());
    let scene = SCENE
        .replace("count = 800", "count = 20000")
        .replace("steps = 400", "steps = 200")
        .replace("every = 20", "every = 5");
    let bus = Iox2Bus::open().unwrap();
    let mut slow = Inlet::new(
        bus.subscriber(
            &TopicPattern::new(&format!("grains/{run}/**")),
            Delivery::Lossy,
        )
        .unwrap(),
    );
    let rec = record(&d, &run);
    let mut child = run_scene(&scene, &d, &run, 2);
    let (mut got, mut skipped) = (0u64, 0u64);
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() && t0.elapsed() < Duration::from_secs(120) {
        match slow.recv_timeout(Duration::from_millis(20)).unwrap() {
            Some(Received::Message(m, _)) if m.header.stream == "frame/particles" => {
                got += 1;
                std::thread::sleep(Duration::from_millis(100));
            }
            Some(Received::Gap { missed, .. }) => skipped += missed,
            _ => {}
        }
    }
    assert!(child.wait().unwrap().success());
    assert!(
        rec.wait_with_output().unwrap().status.success(),
        "recorder reported an incomplete recording"
    );
    let s = seqs(&d.join(&run).join("run.mcap"), false);
    let frames = &s[&format!("grains/{run}/frame/particles")];
    println!("20k particles: recorder stored {} frames gapless; slow subscriber saw {got}, skipped {skipped}", frames.len());
    assert_eq!(frames.len(), 41);
    assert!(gapless(frames));
}

/// kill -9 of the recorder mid-run: the run stops as failed, `recover` gives a valid MCAP with
/// every message up to the last complete chunk and none missing before it.
#[test]
fn kill_9_then_recover() {
    let d = tmp("kill");
    let run = format!("reckill{}", std::process::id());
    let scene = SCENE
        .replace("steps = 400", "steps = 5000000")
        .replace("every = 20", "every = 10");
    let mut rec = record(&d, &run);
    let mut child = run_scene(&scene, &d, &run, 1);
    std::thread::sleep(Duration::from_millis(2500));
    rec.kill().unwrap(); // SIGKILL
    rec.wait().unwrap();
    let status = child.wait().unwrap();
    assert_eq!(
        status.code(),
        Some(1),
        "the run must end as failed once its recorder is gone"
    );
    let src = d.join(&run).join("run.mcap");
    let dst = d.join("recovered.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_grains-record"))
        .arg("recover")
        .arg(&src)
        .arg("--out")
        .arg(&dst)
        .output()
        .unwrap();
    println!("{}", String::from_utf8_lossy(&o.stdout));
    assert!(o.status.success());
    let s = seqs(&dst, false);
    let frames = &s[&format!("grains/{run}/frame/particles")];
    assert!(frames.len() > 5, "some chunks were complete");
    for (topic, v) in &s {
        assert!(gapless(v), "{topic}: a message before the cut is missing");
    }
    println!(
        "kill -9: recovered {} frames, every topic gapless from 0",
        frames.len()
    );
}

#[test]
fn unwritable_directory_fails_at_start() {
    let o = Command::new(env!("CARGO_BIN_EXE_grains-record"))
        .args(["--run", "x", "--dir", "/proc/grains-no-such-dir"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    println!("{e}");
    assert!(!o.status.success());
    assert!(e.contains("/proc/grains-no-such-dir"));
    let d = tmp("unwritable");
    let p = d.join("scene.toml");
    std::fs::write(&p, SCENE).unwrap();
    let o = Command::new(grains())
        .arg("run")
        .arg(&p)
        .args(["--record", "/proc/grains-no-such-dir"])
        .env("CI", "true")
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    println!("{e}");
    assert!(!o.status.success());
    assert!(e.contains("grains-record exited"));
}

/// Replay sends exactly the recorded bytes, headers and sequence numbers included.
#[test]
fn replay_sends_the_recorded_bytes() {
    let d = tmp("replay");
    let run = format!("recrep{}", std::process::id());
    let rec = record(&d, &run);
    assert!(run_scene(SCENE, &d, &run, 1).wait().unwrap().success());
    assert!(rec.wait_with_output().unwrap().status.success());
    let file = d.join(&run).join("run.mcap");
    let (stored, _) = read_all(&file, false).unwrap();
    let bus = Iox2Bus::open().unwrap();
    let mut inlet = Inlet::new(
        bus.subscriber(
            &TopicPattern::new(&format!("grains/{run}/**")),
            Delivery::Lossless,
        )
        .unwrap(),
    );
    let mut rp = Command::new(env!("CARGO_BIN_EXE_grains-replay"))
        .arg(&file)
        .args(["--max", "--wait-subscribers", "1"])
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut got: BTreeMap<String, Vec<Vec<u8>>> = BTreeMap::new();
    let mut n = 0;
    let t0 = Instant::now();
    while n < stored.len() && t0.elapsed() < Duration::from_secs(60) {
        if let Some(Received::Message(m, raw)) =
            inlet.recv_timeout(Duration::from_millis(20)).unwrap()
        {
            got.entry(format!("grains/{}/{}", m.header.run_id, m.header.stream))
                .or_default()
                .push(raw);
            n += 1;
        }
    }
    assert!(rp.wait().unwrap().success());
    let mut want: BTreeMap<String, Vec<Vec<u8>>> = BTreeMap::new();
    for s in &stored {
        want.entry(s.topic.clone())
            .or_default()
            .push(s.data.clone());
    }
    assert_eq!(got, want, "replayed bytes differ from the recording");
    let end = stored
        .iter()
        .find(|s| s.topic.ends_with("run/end"))
        .unwrap();
    assert_eq!(
        run_end::decode(&decode(&end.data).unwrap().batch)
            .unwrap()
            .status,
        run_end::Status::Completed
    );
    println!("replay: {n} messages, byte-identical per topic");
}

/// A full disk mid-run (a file of the recording that is `/dev/full`, which fails every write
/// with ENOSPC): `grains-record` stops with an error naming the file and the cause, the run ends
/// as failed instead of running on unrecorded, and everything stored before is recoverable.
#[test]
fn disk_full_mid_run_fails_loudly_and_keeps_what_was_recorded() {
    let d = tmp("full");
    let run = format!("recfull{}", std::process::id());
    std::fs::create_dir_all(d.join(&run)).unwrap();
    // The analysis table arrives only after the analyzer has seen frames: the disk fills mid-run.
    std::os::unix::fs::symlink("/dev/full", d.join(&run).join("analysis_cooling.parquet")).unwrap();
    let rec = Command::new(env!("CARGO_BIN_EXE_grains-record"))
        .args(["--run", &run, "--dir"])
        .arg(&d)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let an = Command::new(grains().with_file_name("grains-analyze"))
        .args(["cooling", "--run", &run])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let scene = SCENE
        .replace("steps = 400", "steps = 200000")
        .replace("every = 20", "every = 10");
    let status = run_scene(&scene, &d, &run, 2).wait().unwrap();
    let o = rec.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    println!("grains-record: {err}");
    let mut an = an;
    let _ = an.kill();
    let _ = an.wait();
    assert_eq!(o.status.code(), Some(1), "the recorder fails");
    assert!(err.contains("analysis_cooling"), "names the file: {err}");
    assert!(
        err.to_lowercase().contains("no space left"),
        "names the cause: {err}"
    );
    assert_eq!(status.code(), Some(1), "the run ends as failed");
    let dst = d.join("recovered.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_grains-record"))
        .arg("recover")
        .arg(d.join(&run).join("run.mcap"))
        .arg("--out")
        .arg(&dst)
        .output()
        .unwrap();
    assert!(o.status.success(), "{o:?}");
    let s = seqs(&dst, false);
    let frames = &s[&format!("grains/{run}/frame/particles")];
    assert!(!frames.is_empty());
    for (topic, v) in &s {
        if topic.contains("/analysis/") {
            // The analyzer's topic appears after the recorder subscribed; discovery may miss its
            // first messages, but what was stored has no holes.
            let mut w = v.clone();
            w.sort_unstable();
            assert!(
                w.windows(2).all(|p| p[1] == p[0] + 1),
                "{topic}: hole in {w:?}"
            );
        } else {
            assert!(
                gapless(v),
                "{topic}: a message stored before the disk filled is missing"
            );
        }
    }
    println!(
        "disk full: recorder failed naming the file; run failed; {} frames recovered, gapless",
        frames.len()
    );
}
