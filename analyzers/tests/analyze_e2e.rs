//! End-to-end: `grains-analyze` as real processes beside `grains run` on iceoryx2. Killing one
//! analyzer leaves the run and the other analyzers unaffected; analysing the recorded MCAP file
//! offline, or replaying it on the bus, gives the same tables byte for byte as the live run.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::Instant;

fn sibling(name: &str) -> PathBuf {
    Path::new(env!("CARGO_BIN_EXE_grains-analyze")).with_file_name(name)
}

const SCENE: &str = "name = \"an\"\nseed = 4\n[domain]\nsolid_fraction = 0.0844\n[particles]\ncount = 1500\ndiameter = 1.0\ndensity = 1.0\n\
[initial]\ntemperature = 1.0\n[effects.contact]\nmodel = \"lsd\"\nstiffness = 3e5\nrestitution = 0.7\n\
[effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 2.4\nd0_ratio = 100.0\ncutoff = 10.0\n[time]\nsteps = 3000\n[output]\nevery = 30\n";

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("grains-an-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn analyze(names: &str, run: &str, extra: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_grains-analyze"))
        .args([names, "--run", run])
        .args(extra)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap()
}

fn run_scene(dir: &Path, run: &str, subscribers: usize, scene: &str) -> Child {
    let p = dir.join("scene.toml");
    std::fs::write(&p, scene).unwrap();
    Command::new(sibling("grains"))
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

fn finish(c: Child, what: &str) -> Output {
    let o = c.wait_with_output().unwrap();
    assert!(o.status.success(), "{what} failed: {o:?}");
    o
}

/// "run X: N frames analysed, K skipped, ..." of a harness report.
fn frames_and_skipped(out: &Output) -> (u64, u64) {
    let s = String::from_utf8_lossy(&out.stdout);
    let line = s
        .lines()
        .find(|l| l.contains("frames analysed"))
        .unwrap_or_else(|| panic!("no report in {s}"));
    let nums: Vec<u64> = line
        .split(|c: char| !c.is_ascii_digit())
        .filter(|w| !w.is_empty())
        .map(|w| w.parse().unwrap())
        .collect();
    // The run id has no digits here ("an-..." is avoided): the first numbers are the counts.
    assert_eq!(
        nums[2], 0,
        "frames analysed without their contact events: {line}"
    );
    (nums[0], nums[1])
}

fn files_of(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn killing_one_analyzer_leaves_the_run_and_the_others_alone() {
    let dir = tmp("kill");
    let run = "kill";
    let mut a = analyze("cooling", run, &["--print"]);
    let b = analyze("clusters", run, &[]);
    let t0 = Instant::now();
    // A long run (60000 steps, a frame every 600); the kill comes once the cooling analyzer has
    // printed its tenth frame, so it lands mid-run however fast the machine is.
    let scene = SCENE
        .replace("steps = 3000", "steps = 60000")
        .replace("every = 30", "every = 600");
    let mut sim = run_scene(&dir, run, 2, &scene);
    let mut lines = std::io::BufRead::lines(std::io::BufReader::new(a.stdout.take().unwrap()));
    let mut seen = 0;
    while seen < 10 {
        match lines.next() {
            Some(Ok(l)) if l.contains("cooling:") => seen += 1,
            Some(_) => {}
            None => panic!("the cooling analyzer ended before its tenth frame"),
        }
    }
    assert!(
        sim.try_wait().unwrap().is_none(),
        "the run ended before the kill; lengthen it"
    );
    a.kill().unwrap();
    a.wait().unwrap();
    let o = finish(sim, "grains run");
    let wall = t0.elapsed();
    let ob = finish(b, "clusters analyzer");
    let (frames, skipped) = frames_and_skipped(&ob);
    println!("run finished in {wall:?}; clusters analysed {frames} frames, skipped {skipped}");
    assert!(o.status.success());
    // 60000 steps / 600 + the frame at t = 0: every frame was analysed or reported as skipped.
    assert_eq!(frames + skipped, 101);
    assert!(frames > 0);
    assert!(String::from_utf8_lossy(&ob.stdout).contains("status completed"));
}

#[test]
fn offline_and_replayed_analysis_equal_the_live_tables() {
    let dir = tmp("replay");
    let run = "replay";
    let (live, offline, replayed, rec) = (
        dir.join("live"),
        dir.join("offline"),
        dir.join("replayed"),
        dir.join("rec"),
    );
    let recorder = Command::new(sibling("grains-record"))
        .args(["--run", run, "--dir"])
        .arg(&rec)
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let an = analyze(
        "cooling,clusters,pairs",
        run,
        &[
            "--lossless",
            "--no-publish",
            "--out",
            live.to_str().unwrap(),
        ],
    );
    let sim = run_scene(&dir, run, 2, SCENE);
    finish(sim, "grains run");
    let o_live = finish(an, "live analyzer");
    finish(recorder, "grains-record");
    assert_eq!(frames_and_skipped(&o_live), (101, 0));

    let mcap = rec.join(run).join("run.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_grains-analyze"))
        .args(["cooling,clusters,pairs", "--from"])
        .arg(&mcap)
        .args(["--out", offline.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{o:?}");
    assert_eq!(frames_and_skipped(&o), (101, 0));
    let (a, b) = (files_of(&live.join(run)), files_of(&offline.join(run)));
    assert_eq!(
        a.len(),
        5,
        "cooling, clusters, clusters/sizes, pairs, pairs/pdf"
    );
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.0, y.0);
        assert!(
            x.1 == y.1,
            "{} differs between the live and the offline analysis",
            x.0
        );
    }

    // Replay on the bus into a live analyzer.
    let an = analyze(
        "cooling,clusters,pairs",
        run,
        &[
            "--lossless",
            "--no-publish",
            "--out",
            replayed.to_str().unwrap(),
        ],
    );
    let mut replay = Command::new(sibling("grains-replay"));
    replay
        .arg(&mcap)
        .arg("--max")
        .args(["--wait-subscribers", "1"]);
    for s in ["run/start", "frame/particles", "events/contacts", "run/end"] {
        replay.args(["--topics", &format!("grains/*/{s}")]);
    }
    let o = replay.output().unwrap();
    assert!(o.status.success(), "{o:?}");
    let o_rep = finish(an, "replayed analyzer");
    assert_eq!(frames_and_skipped(&o_rep), (101, 0));
    let c = files_of(&replayed.join(run));
    for (x, y) in a.iter().zip(&c) {
        assert!(
            x.1 == y.1,
            "{} differs between the live and the replayed analysis",
            x.0
        );
    }
    println!(
        "live, offline and replayed analyses: {} tables, byte-identical",
        a.len()
    );
}
