//! End-to-end: `grains run` as a real process publishing over iceoryx2 and zenoh; this test
//! process subscribes, checks gapless sequence numbers and compares the decoded positions with
//! the same scene stepped in-process, bit for bit. Also: resume, late joiners, killed
//! subscribers, malformed payloads.

use grains_core::scene::Scene;
use grains_stream::bus::{Bus, Delivery, Inlet, Received};
use grains_stream::schema::{checkpoint, particles, run_end, run_start};
use grains_stream::topic::TopicPattern;
use grains_stream::transport::iox2::Iox2Bus;
use grains_stream::transport::zenoh::{ZenohBus, ZenohEndpoints};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const SCENE: &str = "name = \"e2e\"\nseed = 4\n[domain]\nsolid_fraction = 0.15\n[particles]\ncount = 400\ndiameter = 1.0\ndensity = 1.0\n\
[initial]\ntemperature = 1.0\n[effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.8\n\
[effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 0.5\nd0_ratio = 100.0\n[effects.friction]\nmodel = \"tangential_spring\"\nmu = 0.3\n\
[time]\nsteps = 600\n[output]\nevery = 50\n";

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("grains-e2e-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn scene_file(name: &str, text: &str) -> PathBuf {
    let p = tmp(name).join("scene.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_grains"))
        .args(args)
        .env("CI", "true")
        .stdout(Stdio::null())
        .spawn()
        .expect("grains starts")
}

/// Positions of the in-process run at every frame step.
fn reference_frames(text: &str) -> Vec<(u64, Vec<grains_core::Vec3>)> {
    let mut b = Scene::parse("ref.toml", text).unwrap().build().unwrap();
    let mut out = vec![(0, b.world.particles.pos.clone())];
    for k in 1..=b.steps {
        b.stepper.step(&mut b.world, &mut ()).unwrap();
        if k % b.output_every == 0 {
            out.push((k, b.world.particles.pos.clone()));
        }
    }
    out
}

/// Frames (seq, step, positions), the run description and the end record of one run.
type Collected = (
    Vec<(u64, u64, Vec<grains_core::Vec3>)>,
    Option<run_start::RunStart>,
    Option<run_end::RunEnd>,
);

/// Receives a whole run.
fn collect(inlet: &mut Inlet, limit: Duration) -> Collected {
    let t0 = Instant::now();
    let (mut frames, mut start, mut end) = (Vec::new(), None, None);
    // Topics are independent streams: run/end may overtake the last frames, so after it keep
    // reading until every frame it counts has arrived.
    let done = |f: &Vec<(u64, u64, Vec<grains_core::Vec3>)>, e: &Option<run_end::RunEnd>| {
        e.as_ref().is_some_and(|e| {
            e.counts
                .iter()
                .any(|(s, n)| s == "frame/particles" && f.len() as u64 >= *n)
        })
    };
    while t0.elapsed() < limit && !done(&frames, &end) {
        match inlet.recv_timeout(Duration::from_millis(20)).unwrap() {
            Some(Received::Message(m, _)) => match m.header.stream.as_str() {
                "frame/particles" => frames.push((
                    m.header.seq,
                    m.header.step,
                    particles::decode(&m.batch).unwrap().pos,
                )),
                "run/start" => start = Some(run_start::decode(&m.header.run_id, &m.batch).unwrap()),
                "run/end" => end = Some(run_end::decode(&m.batch).unwrap()),
                _ => {}
            },
            Some(Received::Gap { topic, missed }) => panic!("gap of {missed} on {topic}"),
            Some(Received::Malformed { topic, error }) => panic!("malformed on {topic}: {error}"),
            None => {}
        }
    }
    (frames, start, end)
}

fn check_run(bus: &dyn Bus, run: &str, extra: &[&str]) {
    let scene = scene_file(run, SCENE);
    let mut inlet = Inlet::new(
        bus.subscriber(
            &TopicPattern::new(&format!("grains/{run}/**")),
            Delivery::Lossless,
        )
        .unwrap(),
    );
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--run-id",
        run,
        "--wait-subscribers",
        "1",
    ];
    args.extend_from_slice(extra);
    let mut child = spawn(&args);
    let (frames, start, end) = collect(&mut inlet, Duration::from_secs(60));
    // A lossless subscriber that stays keeps the run waiting for it: leave first.
    drop(inlet);
    let status = child.wait().unwrap();
    assert!(status.success(), "grains run exited with {status}");
    let start = start.expect("run/start received");
    assert_eq!(start.n_particles, 400);
    assert_eq!(start.scene, SCENE);
    let end = end.expect("run/end received");
    assert_eq!(end.status, run_end::Status::Completed);
    let reference = reference_frames(SCENE);
    assert_eq!(frames.len(), reference.len(), "every frame received");
    for (k, ((seq, step, pos), (rstep, rpos))) in frames.iter().zip(&reference).enumerate() {
        assert_eq!(*seq, k as u64, "gapless sequence");
        assert_eq!(step, rstep);
        assert!(
            pos == rpos,
            "frame {k}: positions differ from the in-process run"
        );
    }
    let sent = end
        .counts
        .iter()
        .find(|c| c.0 == "frame/particles")
        .map(|c| c.1);
    assert_eq!(
        sent,
        Some(frames.len() as u64),
        "run/end counts match what arrived"
    );
    println!(
        "{run}: {} frames, gapless, bit-identical to the in-process run",
        frames.len()
    );
}

#[test]
fn run_publishes_over_iox2_gapless_and_bit_identical() {
    let bus = Iox2Bus::open().unwrap();
    check_run(
        &bus,
        &format!("e2eiox{}", std::process::id()),
        &["--bus", "iox2"],
    );
}

#[test]
fn run_publishes_over_zenoh_gapless_and_bit_identical() {
    let port = 18000 + (std::process::id() % 1000) as u16;
    let ep = format!("tcp/127.0.0.1:{port}");
    let bus = ZenohBus::open(&ZenohEndpoints {
        connect: vec![ep.clone()],
        ..Default::default()
    })
    .unwrap();
    check_run(
        &bus,
        &format!("e2ezen{}", std::process::id()),
        &["--bus", "zenoh", "--zenoh-listen", &ep],
    );
}

fn final_checkpoint(path: &std::path::Path) -> checkpoint::Checkpoint {
    let m = grains_stream::codec::decode(&std::fs::read(path).unwrap()).unwrap();
    checkpoint::decode(&m.batch).unwrap()
}

/// Runs `text` 400 steps straight, and 200 steps with a checkpoint then resumed for 200 more;
/// returns the final checkpoints (half, straight, resumed).
fn straight_and_resumed(
    name: &str,
    text: &str,
) -> (
    checkpoint::Checkpoint,
    checkpoint::Checkpoint,
    checkpoint::Checkpoint,
) {
    let d = tmp(name);
    let scene = scene_file(name, text);
    let (straight, half, resumed) = (
        d.join("straight.arrow"),
        d.join("half.arrow"),
        d.join("resumed.arrow"),
    );
    let ok = |mut c: Child| assert!(c.wait().unwrap().success());
    let run = |steps: &str, out: &PathBuf| {
        ok(spawn(&[
            "run",
            scene.to_str().unwrap(),
            "--bus",
            "memory",
            "--steps",
            steps,
            "--checkpoint",
            out.to_str().unwrap(),
        ]))
    };
    run("400", &straight);
    run("200", &half);
    ok(spawn(&[
        "resume",
        half.to_str().unwrap(),
        "--bus",
        "memory",
        "--steps",
        "200",
        "--checkpoint",
        resumed.to_str().unwrap(),
    ]));
    let (h, a, b) = (
        final_checkpoint(&half),
        final_checkpoint(&straight),
        final_checkpoint(&resumed),
    );
    assert_eq!((h.step, a.step, b.step), (200, 400, 400));
    (h, a, b)
}

/// Run 200 steps, checkpoint, resume 200 more: the same state as 400 steps straight.
#[test]
fn resume_is_bit_identical() {
    let (h, a, b) = straight_and_resumed("resume", SCENE);
    assert!(
        !h.history.is_empty(),
        "the checkpoint holds contact histories mid-contact"
    );
    assert!(
        a.particles == b.particles,
        "resumed state differs from the straight run"
    );
    assert_eq!(a.force, b.force);
    println!(
        "resume: {} contact histories at the checkpoint; 200+200 steps bit-identical to 400",
        h.history.len()
    );
}

/// A gas-solid run (local solid fraction, the unsteady correction, 32 particle steps per fluid
/// step) checkpointed between two fluid steps resumes with its fluid: particles, fluid
/// spectrum, owed impulses, the particles' own disturbances and energy counters after 200 + 200
/// steps equal those of 400 steps straight, bit for bit.
#[test]
fn gas_solid_resume_is_bit_identical() {
    const GAS_SOLID: &str = "name = \"gs-resume\"\nkind = \"gas-solid\"\nseed = 5\n[domain]\nsolid_fraction = 0.2\n\
[particles]\ncount = 200\ndiameter = 1.0\ndensity = 1.0\n[initial]\nplacement = \"random\"\ntemperature = 1.0\n\
[effects.contact]\nmodel = \"lsd\"\nk_star = 1.0e4\nrestitution = 0.8\n\
[effects.fluid]\nmodel = \"spectral\"\ncells = 8\ndensity_ratio = 100.0\nre_t = 3.0\nclosure = \"tenneti\"\nfraction = \"local\"\ncorrection = \"unsteady\"\n\
[time]\nsteps = 600\n[output]\nevery = 100\n";
    let (h, a, b) = straight_and_resumed("resume-fluid", GAS_SOLID);
    let hf = h.fluid.as_ref().expect("the checkpoint holds the fluid");
    assert!(
        hf.since > 0 && hf.impulse.iter().any(|j| j.norm() > 0.0),
        "checkpointed between fluid steps, with impulses owed (since = {})",
        hf.since
    );
    assert_eq!(hf.phi.len(), 512);
    assert_eq!(
        hf.own.len(),
        200 * (6 * 62 + 3),
        "the particles' own disturbances"
    );
    let (fa, fb) = (a.fluid.as_ref().unwrap(), b.fluid.as_ref().unwrap());
    assert!(fa.counters.fluid_steps > hf.counters.fluid_steps);
    assert!(
        a.particles == b.particles,
        "resumed particles differ from the straight run"
    );
    assert_eq!(a.force, b.force);
    assert!(
        fa == fb,
        "resumed fluid state differs from the straight run"
    );
    println!(
        "gas-solid resume: checkpoint {} steps into a fluid step, {} fluid steps; 200+200 bit-identical to 400",
        hf.since, fa.counters.fluid_steps
    );
}

/// A subscriber that joins late gets run/start (kept as history) and frames from then on; killing
/// a lossy subscriber mid-run does not stop the run.
#[test]
fn late_joiner_and_killed_subscriber() {
    let run = format!("e2elate{}", std::process::id());
    let long = SCENE.replace("steps = 600", "steps = 6000");
    let scene = scene_file(&run, &long);
    let mut echo = Command::new(env!("CARGO_BIN_EXE_grains"))
        .args(["echo", &format!("grains/{run}/**")])
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut child = spawn(&[
        "run",
        scene.to_str().unwrap(),
        "--run-id",
        &run,
        "--wait-subscribers",
        "1",
    ]);
    let bus = Iox2Bus::open().unwrap();
    // Join once frames are flowing.
    let mut watcher = Inlet::new(
        bus.subscriber(
            &TopicPattern::new(&format!("grains/{run}/frame/particles")),
            Delivery::Lossy,
        )
        .unwrap(),
    );
    let t0 = Instant::now();
    let mut first_seq = None;
    while first_seq.is_none() && t0.elapsed() < Duration::from_secs(60) {
        if let Some(Received::Message(m, _)) =
            watcher.recv_timeout(Duration::from_millis(20)).unwrap()
        {
            first_seq = Some(m.header.seq);
        }
    }
    echo.kill().unwrap();
    echo.wait().unwrap();
    let mut late = Inlet::new(
        bus.subscriber(
            &TopicPattern::new(&format!("grains/{run}/**")),
            Delivery::Lossy,
        )
        .unwrap(),
    );
    let (mut got_start, mut first_late, mut end) = (false, None, None);
    while end.is_none() && t0.elapsed() < Duration::from_secs(120) {
        if let Some(Received::Message(m, _)) = late.recv_timeout(Duration::from_millis(20)).unwrap()
        {
            match m.header.stream.as_str() {
                "run/start" => got_start = true,
                "frame/particles" => {
                    first_late.get_or_insert(m.header.seq);
                }
                "run/end" => end = Some(run_end::decode(&m.batch).unwrap()),
                _ => {}
            }
        }
    }
    let status = child.wait().unwrap();
    println!("late joiner: first frame seen by the watcher {first_seq:?}, by the late joiner {first_late:?}, run/start {got_start}");
    assert!(status.success());
    assert!(got_start, "late joiner received run/start");
    assert!(first_late.unwrap() > 0, "late joiner starts mid-run");
    assert_eq!(end.unwrap().status, run_end::Status::Completed);
}

/// Foreign bytes on a topic are rejected with an error naming the topic; the subscriber goes on.
#[test]
fn malformed_message_is_rejected_and_echo_keeps_going() {
    use grains_stream::bus::Outlet;
    use grains_stream::schema::log;
    use grains_stream::topic::Topic;
    let run = format!("e2ebad{}", std::process::id());
    let echo = Command::new(env!("CARGO_BIN_EXE_grains"))
        .args([
            "echo",
            &format!("grains/{run}/**"),
            "--count",
            "1",
            "--timeout",
            "30",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let bus = Iox2Bus::open().unwrap();
    let mut raw = bus.publisher(&Topic::new(&run, "log").unwrap()).unwrap();
    let t0 = Instant::now();
    while raw.subscribers() == 0 {
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "echo never subscribed"
        );
        raw.refresh();
        std::thread::sleep(Duration::from_millis(10));
    }
    raw.send(b"definitely not arrow").unwrap();
    std::thread::sleep(Duration::from_millis(200));
    let mut out = Outlet::new(&bus, &run);
    out.declare("log").unwrap();
    let t1 = Instant::now();
    while out.subscribers("log") == 0 && t1.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(10));
    }
    out.send(
        "log",
        0,
        0.0,
        &log::encode(&[("info".into(), "after the bad one".into())]).unwrap(),
    )
    .unwrap();
    let o = echo.wait_with_output().unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    println!("{stdout}\n{stderr}");
    assert!(stdout.contains(&format!("grains/{run}/log: malformed message rejected")));
    assert!(
        stdout.contains("after the bad one"),
        "echo kept going after the malformed message"
    );
}

/// On zenoh a late joiner asks for run/start: the run's queryable answers with the description.
#[test]
fn zenoh_late_joiner_gets_run_start_on_request() {
    let run = format!("e2ezlate{}", std::process::id());
    let port = 18500 + (std::process::id() % 400) as u16;
    let ep = format!("tcp/127.0.0.1:{port}");
    let scene = scene_file(&run, &SCENE.replace("steps = 600", "steps = 6000"));
    let mut child = spawn(&[
        "run",
        scene.to_str().unwrap(),
        "--run-id",
        &run,
        "--bus",
        "zenoh",
        "--zenoh-listen",
        &ep,
        "--wait-subscribers",
        "1",
    ]);
    let bus = ZenohBus::open(&ZenohEndpoints {
        connect: vec![ep],
        ..Default::default()
    })
    .unwrap();
    // The run waits for a subscriber of frames and run/end; this one lets it start.
    let mut first = Inlet::new(
        bus.subscriber(
            &TopicPattern::new(&format!("grains/{run}/**")),
            Delivery::Lossy,
        )
        .unwrap(),
    );
    let t0 = Instant::now();
    let mut seen = None;
    while seen.is_none() && t0.elapsed() < Duration::from_secs(60) {
        if let Some(Received::Message(m, _)) =
            first.recv_timeout(Duration::from_millis(20)).unwrap()
        {
            if m.header.stream == "frame/particles" && m.header.seq > 0 {
                seen = Some(m.header.seq);
            }
        }
    }
    assert!(seen.is_some(), "frames flow");
    let mut late = Inlet::new(
        bus.subscriber(
            &TopicPattern::new(&format!("grains/{run}/**")),
            Delivery::Lossy,
        )
        .unwrap(),
    );
    let mut start = None;
    while start.is_none() && t0.elapsed() < Duration::from_secs(60) {
        if let Some(Received::Message(m, _)) = late.recv_timeout(Duration::from_millis(20)).unwrap()
        {
            if m.header.stream == "run/start" {
                start = Some(run_start::decode(&m.header.run_id, &m.batch).unwrap());
            }
        }
    }
    let status = child.wait().unwrap();
    assert!(status.success());
    let start = start.expect("late joiner received run/start on request");
    assert_eq!(start.n_particles, 400);
    println!(
        "zenoh late joiner: run/start of {} ({} params) received on request",
        start.run_id,
        start.params.len()
    );
}
