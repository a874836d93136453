//! Every schema survives encode → bus → decode bit for bit, on the in-memory, iceoryx2 and zenoh
//! transports; gaps and malformed payloads are reported without stopping the subscriber.

use grains_core::fluid::effect::{FluidCounters, FluidState};
use grains_core::fluid::fft::C64;
use grains_core::scene::Scene;
use grains_core::step::PairHistory;
use grains_core::Vec3;
use grains_stream::bus::{Bus, Delivery, Inlet, Outlet, Received};
use grains_stream::schema::{checkpoint, contacts, log, particles, run_end};
use grains_stream::topic::{Topic, TopicPattern};
use grains_stream::transport::iox2::Iox2Bus;
use grains_stream::transport::memory::MemoryBus;
use grains_stream::transport::zenoh::{ZenohBus, ZenohEndpoints};
use std::time::Duration;

fn sample_particles() -> grains_core::Particles {
    let text = "[domain]\nsolid_fraction = 0.1\n[particles]\ncount = 300\ndiameter = 1.0\ndensity = 1.0\n[initial]\ntemperature = 1.0\n\
        [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.9\n[time]\nsteps = 1\n";
    Scene::parse("s.toml", text)
        .unwrap()
        .build()
        .unwrap()
        .world
        .particles
}

fn next_message(inlet: &mut Inlet) -> Box<grains_stream::codec::Message> {
    for _ in 0..200 {
        match inlet.recv_timeout(Duration::from_millis(50)).unwrap() {
            Some(Received::Message(m, _)) => return m,
            Some(other) => panic!("unexpected {other:?}"),
            None => {}
        }
    }
    panic!("no message within 10 s")
}

fn exercise(bus: &dyn Bus, run: &str) {
    let mut inlet = Inlet::new(
        bus.subscriber(
            &TopicPattern::new(&format!("grains/{run}/**")),
            Delivery::Lossless,
        )
        .unwrap(),
    );
    let mut out = Outlet::new(bus, run);
    for s in [
        "frame/particles",
        "events/contacts",
        "checkpoint",
        "run/end",
        "log",
    ] {
        out.declare(s).unwrap();
    }
    // The subscriber discovers services while it polls; poll until the publisher sees it.
    let t0 = std::time::Instant::now();
    while out.subscribers("frame/particles") == 0 || out.subscribers("run/end") == 0 {
        assert!(t0.elapsed() < Duration::from_secs(10), "no subscriber seen");
        assert!(inlet
            .recv_timeout(Duration::from_millis(10))
            .unwrap()
            .is_none());
    }
    let p = sample_particles();
    let f0 = particles::encode(&p, None).unwrap();
    out.send("frame/particles", 10, 0.5, &f0).unwrap();
    let m = next_message(&mut inlet);
    assert_eq!(
        (
            m.header.seq,
            m.header.step,
            m.header.time,
            m.header.run_id.as_str()
        ),
        (0, 10, 0.5, run)
    );
    let back = particles::decode(&m.batch).unwrap();
    assert_eq!(back.pos, p.pos);
    assert_eq!(back.vel, p.vel);

    let ev = vec![contacts::Event {
        step: 3,
        began: true,
        id_i: 1,
        id_j: 2,
        v_n: -0.25,
    }];
    out.send("events/contacts", 3, 0.1, &contacts::encode(&ev).unwrap())
        .unwrap();
    assert_eq!(
        contacts::decode(&next_message(&mut inlet).batch).unwrap(),
        ev
    );

    let cp = checkpoint::Checkpoint {
        scene: "x = 1".into(),
        run_id: run.into(),
        step: 7,
        time: 0.7,
        force: p.pos.clone(),
        torque: p.vel.clone(),
        history: vec![PairHistory {
            id_i: 0,
            id_j: 5,
            touching: true,
            history: [1e-3, -2e-3, 0.5],
        }],
        particles: p.clone(),
        fluid: None,
    };
    out.send(
        "checkpoint",
        7,
        0.7,
        &checkpoint::encode(cp.clone()).unwrap(),
    )
    .unwrap();
    assert_eq!(
        checkpoint::decode(&next_message(&mut inlet).batch).unwrap(),
        cp
    );
    // With a fluid (a 2³ grid, local fraction): every value comes back bit for bit.
    let wave = |k: usize, s: f64| C64::new((k as f64 * s).sin() / 3.0, (k as f64).cos() * 1e-17);
    let fl = FluidState {
        spectrum: [
            (0..8).map(|k| wave(k, 1.0)).collect(),
            (0..8).map(|k| wave(k, 0.7)).collect(),
            (0..8).map(|k| wave(k, 0.1)).collect(),
        ],
        phi: (0..8).map(|k| 0.2 + k as f64 / 7.0 * 1e-3).collect(),
        impulse: p.vel.iter().map(|v| v * (1.0 / 3.0)).collect(),
        drive_impulse: Vec3::new(0.1, -1.0 / 3.0, 2e-300),
        since: 3,
        elapsed: 3.0 * 0.1 / 7.0,
        counters: FluidCounters {
            drag_on_particles: -1.0 / 7.0,
            drag_on_fluid: 0.3,
            viscous: 1e-9 / 3.0,
            drive_on_particles: 0.0,
            drive_on_fluid: -0.0,
            fluid_steps: 12,
        },
        // The unsteady correction's disturbances: one mode (6 values) and the seen velocity
        // (3) per particle.
        own: (0..p.len() * 9)
            .map(|k| (k as f64).sqrt() / 7.0 - 1e-300)
            .collect(),
    };
    let cpf = checkpoint::Checkpoint {
        fluid: Some(fl),
        ..cp.clone()
    };
    out.send(
        "checkpoint",
        7,
        0.7,
        &checkpoint::encode(cpf.clone()).unwrap(),
    )
    .unwrap();
    let back = checkpoint::decode(&next_message(&mut inlet).batch).unwrap();
    assert_eq!(back, cpf);
    assert_eq!(back.history, cp.history, "contacts survive the fluid rows");

    out.send(
        "log",
        7,
        0.7,
        &log::encode(&[("warn".into(), "note".into())]).unwrap(),
    )
    .unwrap();
    assert_eq!(
        log::decode(&next_message(&mut inlet).batch).unwrap()[0].1,
        "note"
    );

    let end = run_end::RunEnd {
        status: run_end::Status::Completed,
        message: String::new(),
        steps: 7,
        wall_seconds: 1.5,
        counts: out.counts(),
    };
    out.send("run/end", 7, 0.7, &run_end::encode(&end).unwrap())
        .unwrap();
    assert_eq!(
        run_end::decode(&next_message(&mut inlet).batch).unwrap(),
        end
    );
}

#[test]
fn memory_bus_roundtrip() {
    exercise(&MemoryBus::new(16), "mem1");
}

#[test]
fn iox2_roundtrip() {
    let bus = Iox2Bus::open().unwrap();
    exercise(&bus, &format!("iox{}", std::process::id()));
}

#[test]
fn zenoh_roundtrip_over_loopback() {
    let port = 17000 + (std::process::id() % 1000) as u16;
    let ep = format!("tcp/127.0.0.1:{port}");
    let publisher = ZenohBus::open(&ZenohEndpoints {
        listen: vec![ep.clone()],
        ..Default::default()
    })
    .unwrap();
    let consumer = ZenohBus::open(&ZenohEndpoints {
        connect: vec![ep],
        ..Default::default()
    })
    .unwrap();
    let run = "zen1";
    let mut inlet = Inlet::new(
        consumer
            .subscriber(&TopicPattern::new("grains/zen1/**"), Delivery::Lossless)
            .unwrap(),
    );
    let mut out = Outlet::new(&publisher, run);
    out.declare("frame/particles").unwrap();
    assert!(out
        .wait_for_subscribers(&["frame/particles"], 1, Duration::from_secs(10))
        .unwrap());
    let p = sample_particles();
    for k in 0..5u64 {
        out.send(
            "frame/particles",
            k,
            k as f64,
            &particles::encode(&p, None).unwrap(),
        )
        .unwrap();
    }
    for k in 0..5u64 {
        let m = next_message(&mut inlet);
        assert_eq!(m.header.seq, k);
        assert_eq!(particles::decode(&m.batch).unwrap().pos, p.pos);
    }
}

#[test]
fn gaps_and_malformed_payloads_are_reported() {
    let bus = MemoryBus::new(16);
    let mut inlet = Inlet::new(
        bus.subscriber(&TopicPattern::new("grains/g/**"), Delivery::Lossless)
            .unwrap(),
    );
    let topic = Topic::new("g", "log").unwrap();
    let mut raw = grains_stream::bus::Bus::publisher(&bus, &topic).unwrap();
    raw.send(b"not arrow").unwrap();
    match inlet.recv_timeout(Duration::from_millis(100)).unwrap() {
        Some(Received::Malformed { topic, .. }) => assert_eq!(topic, "grains/g/log"),
        other => panic!("{other:?}"),
    }
    let mut out = Outlet::new(&bus, "g");
    let b = log::encode(&[("info".into(), "a".into())]).unwrap();
    out.send("log", 0, 0.0, &b).unwrap();
    // Two messages the subscriber never sees (sent on a lossy path elsewhere, say).
    let h = |seq| grains_stream::header::Header {
        run_id: "g".into(),
        stream: "log".into(),
        seq,
        step: 0,
        time: 0.0,
        wall_time: 0.0,
    };
    raw.send(&grains_stream::bus::encode_message(&h(3), &b).unwrap())
        .unwrap();
    let mut seen = Vec::new();
    for _ in 0..3 {
        seen.push(
            inlet
                .recv_timeout(Duration::from_millis(100))
                .unwrap()
                .unwrap(),
        );
    }
    assert!(matches!(seen[0], Received::Message(ref m, _) if m.header.seq == 0));
    assert!(matches!(seen[1], Received::Gap { missed: 2, .. }));
    assert!(matches!(seen[2], Received::Message(ref m, _) if m.header.seq == 3));
}
