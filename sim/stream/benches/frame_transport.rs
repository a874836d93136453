//! Publish-to-receive time of one encoded particle frame, `frame_transport/<case>/<N>`, with a
//! plain memcpy of the same bytes in the same group as the baseline: one run gives the ratios.
//! Publisher and subscriber live in this process (zenoh through two sessions over loopback TCP).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use grains_core::{Particles, Vec3};
use grains_stream::bus::{Bus, Delivery, Publisher, Subscriber};
use grains_stream::header::Header;
use grains_stream::schema::particles;
use grains_stream::topic::{Topic, TopicPattern};
use grains_stream::transport::iox2::Iox2Bus;
use grains_stream::transport::zenoh::{ZenohBus, ZenohEndpoints};
use std::time::Duration;

fn frame(n: usize) -> Vec<u8> {
    let mut p = Particles::with_capacity(n);
    for k in 0..n {
        p.push(k as u64, 0, Vec3::new(k as f64, 0.5, 0.25), 0.5, 1.0);
        p.vel[k] = Vec3::new(0.1 * k as f64, -1.0, 2.0);
    }
    let h = Header {
        run_id: "bench".into(),
        stream: "frame/particles".into(),
        seq: 0,
        step: 0,
        time: 0.0,
        wall_time: 0.0,
    };
    grains_stream::bus::encode_message(&h, &particles::encode(&p, None).expect("schema"))
        .expect("encode")
}

fn roundtrip(p: &mut dyn Publisher, s: &mut dyn Subscriber, bytes: &[u8]) -> usize {
    p.send(bytes).expect("send");
    let mut len = 0;
    while !s
        .recv_with(Duration::from_secs(10), &mut |_, b| {
            len = std::hint::black_box(b).len()
        })
        .expect("receive")
    {}
    len
}

fn connect(bus: &dyn Bus, key: &str) -> (Box<dyn Publisher>, Box<dyn Subscriber>) {
    let topic = Topic::parse(key).expect("topic");
    let mut p = bus.publisher(&topic).expect("publisher");
    let mut s = bus
        .subscriber(&TopicPattern::new(key), Delivery::Lossy)
        .expect("subscriber");
    while p.subscribers() == 0 {
        let _ = s.recv_timeout(Duration::from_millis(10));
        p.refresh();
    }
    (p, s)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("frame_transport");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    let iox = Iox2Bus::open().expect("iceoryx2");
    let ep = "tcp/127.0.0.1:17890".to_string();
    let zp = ZenohBus::open(&ZenohEndpoints {
        listen: vec![ep.clone()],
        ..Default::default()
    })
    .expect("zenoh");
    let zs = ZenohBus::open(&ZenohEndpoints {
        connect: vec![ep],
        ..Default::default()
    })
    .expect("zenoh");
    for n in [1_000usize, 10_000, 100_000, 1_000_000] {
        let bytes = frame(n);
        g.throughput(Throughput::Bytes(bytes.len() as u64));
        let mut dst = vec![0u8; bytes.len()];
        g.bench_with_input(BenchmarkId::new("memcpy", n), &n, |b, _| {
            b.iter(|| dst.copy_from_slice(std::hint::black_box(&bytes)))
        });
        let key = format!("grains/bench{}/frame/n{n}", std::process::id());
        let (mut p, mut s) = connect(&iox, &key);
        g.bench_with_input(BenchmarkId::new("iox2", n), &n, |b, _| {
            b.iter(|| roundtrip(&mut *p, &mut *s, &bytes))
        });
        let topic = Topic::parse(&key).expect("topic");
        let mut zpub = zp.publisher(&topic).expect("publisher");
        let mut zsub = zs
            .subscriber(&TopicPattern::new(&key), Delivery::Lossless)
            .expect("subscriber");
        while zpub.subscribers() == 0 {
            std::thread::sleep(Duration::from_millis(10));
        }
        g.bench_with_input(BenchmarkId::new("zenoh", n), &n, |b, _| {
            b.iter(|| roundtrip(&mut *zpub, &mut *zsub, &bytes))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
