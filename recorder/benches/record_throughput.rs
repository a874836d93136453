//! Recording throughput: `record_throughput/recording` stores frames of 1e5 particles (10 MB
//! each) into `run.mcap` + `particles.parquet` exactly as `grains-record` does, and
//! `record_throughput/raw_write` writes the same bytes to a plain file, in the same run, so the
//! ratio is the cost of the recording formats over the disk. Both end with the files synced.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use grains_core::{Particles, Vec3};
use grains_recorder::recording::RunRecording;
use grains_stream::codec::{decode, Message};
use grains_stream::header::Header;
use grains_stream::schema::particles;
use grains_stream::schema::run_end::{RunEnd, Status};
use std::io::Write;

const N: usize = 100_000;
const FRAMES: u64 = 4;

fn frame(seq: u64) -> (Message, Vec<u8>) {
    let mut p = Particles::with_capacity(N);
    for k in 0..N {
        let x = k as f64 * 0.618;
        p.push(
            k as u64,
            0,
            Vec3::new(x % 50.0, (x * 1.3) % 50.0, (x * 1.7) % 50.0),
            0.5,
            1.0,
        );
        p.vel[k] = Vec3::new((x * 7.1).sin(), (x * 3.3).cos(), (x * 1.1).sin());
    }
    let h = Header {
        run_id: "bench".into(),
        stream: "frame/particles".into(),
        seq,
        step: seq * 10,
        time: seq as f64 * 0.1,
        wall_time: 0.0,
    };
    let raw =
        grains_stream::bus::encode_message(&h, &particles::encode(&p, None).unwrap()).unwrap();
    (decode(&raw).unwrap(), raw)
}

fn bench(c: &mut Criterion) {
    let frames: Vec<(Message, Vec<u8>)> = (0..FRAMES).map(frame).collect();
    let bytes: u64 = frames.iter().map(|f| f.1.len() as u64).sum();
    let dir = std::env::temp_dir().join(format!("grains-bench-rec-{}", std::process::id()));
    let mut g = c.benchmark_group("record_throughput");
    g.sample_size(10).throughput(Throughput::Bytes(bytes));
    g.bench_function("recording", |b| {
        b.iter(|| {
            let _ = std::fs::remove_dir_all(&dir);
            let mut r = RunRecording::create(&dir, "bench").unwrap();
            for (m, raw) in &frames {
                r.store("grains/bench/frame/particles", m, raw).unwrap();
            }
            let end = RunEnd {
                status: Status::Completed,
                message: String::new(),
                steps: 0,
                wall_seconds: 0.0,
                counts: vec![("frame/particles".into(), FRAMES)],
            };
            r.close(&end).unwrap();
            for f in ["run.mcap", "particles.parquet"] {
                std::fs::File::open(dir.join("bench").join(f))
                    .unwrap()
                    .sync_all()
                    .unwrap();
            }
        })
    });
    g.bench_function("raw_write", |b| {
        b.iter(|| {
            std::fs::create_dir_all(&dir).unwrap();
            let mut f = std::fs::File::create(dir.join("raw.bin")).unwrap();
            for (_, raw) in &frames {
                f.write_all(raw).unwrap();
            }
            f.sync_all().unwrap();
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
