//! `grains echo TOPIC`: decoded messages as text, for people debugging a pipeline.

use crate::cli::EchoArgs;
use grains_stream::args::Role;
use grains_stream::bus::{Delivery, Inlet, Received};
use grains_stream::codec::Message;
use grains_stream::schema::{checkpoint, contacts, log, particles, run_end, run_start};
use grains_stream::topic::{streams, TopicPattern};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// Expands a bare stream name into a pattern over every run.
pub fn pattern_of(s: &str) -> TopicPattern {
    if s.starts_with("grains/") {
        TopicPattern::new(s)
    } else {
        TopicPattern::run_stream("*", s)
    }
}

/// One message as a few lines of text.
pub fn describe(m: &Message) -> String {
    let h = &m.header;
    let s = format!(
        "grains/{}/{} seq {} step {} t {:e} wall {:.3}: {} rows x {} columns",
        h.run_id,
        h.stream,
        h.seq,
        h.step,
        h.time,
        h.wall_time,
        m.batch.num_rows(),
        m.batch.num_columns()
    );
    let detail = match h.stream.as_str() {
        streams::PARTICLES => particles::decode(&m.batch)
            .map(|f| format!("N = {}, T = {:.6e}", f.id.len(), f.temperature()))
            .map_err(|e| e.to_string()),
        streams::RUN_START => run_start::decode(&h.run_id, &m.batch)
            .map(|r| {
                let mut t = format!(
                    "scene {} ({}), N = {}, dt = {:e} ({}), {} steps",
                    r.name, r.kind, r.n_particles, r.dt, r.dt_limited_by, r.steps
                );
                for p in &r.params {
                    t += &format!(
                        "\n    {:<18} {:>14.6e} {:<6} {}",
                        p.name, p.value, p.unit, p.note
                    );
                }
                t
            })
            .map_err(|e| e.to_string()),
        streams::RUN_END => run_end::decode(&m.batch)
            .map(|r| {
                format!(
                    "{} after {} steps, {:.3} s: {} {:?}",
                    r.status.name(),
                    r.steps,
                    r.wall_seconds,
                    r.message,
                    r.counts
                )
            })
            .map_err(|e| e.to_string()),
        streams::CONTACTS => contacts::decode(&m.batch)
            .map(|e| {
                format!(
                    "{} events, {} began",
                    e.len(),
                    e.iter().filter(|x| x.began).count()
                )
            })
            .map_err(|e| e.to_string()),
        streams::CHECKPOINT => checkpoint::decode(&m.batch)
            .map(|c| {
                format!(
                    "{} particles, {} contact histories",
                    c.particles.len(),
                    c.history.len()
                )
            })
            .map_err(|e| e.to_string()),
        streams::LOG => log::decode(&m.batch)
            .map(|l| {
                l.iter()
                    .map(|(a, b)| format!("[{a}] {b}"))
                    .collect::<Vec<_>>()
                    .join("\n    ")
            })
            .map_err(|e| e.to_string()),
        _ => Ok(m
            .batch
            .schema()
            .fields()
            .iter()
            .map(|f| f.name().clone())
            .collect::<Vec<_>>()
            .join(", ")),
    };
    match detail {
        Ok(d) => s + "\n    " + &d,
        Err(e) => s + &format!("\n    (schema mismatch: {e})"),
    }
}

/// Prints messages until `--count` or `--timeout`.
pub fn exec(a: EchoArgs) -> anyhow::Result<ExitCode> {
    let bus = a.bus.open(Role::Consumer)?;
    let delivery = if a.lossless {
        Delivery::Lossless
    } else {
        Delivery::Lossy
    };
    let mut inlet = Inlet::new(bus.subscriber(&pattern_of(&a.topic), delivery)?);
    let stop = crate::runner::stop_flag();
    let mut n = 0u64;
    let mut last = Instant::now();
    while !stop.load(std::sync::atomic::Ordering::Relaxed) {
        match inlet.recv_timeout(Duration::from_millis(100))? {
            Some(Received::Message(m, _)) => {
                println!("{}", describe(&m));
                n += 1;
                last = Instant::now();
                if a.count > 0 && n >= a.count {
                    break;
                }
            }
            Some(Received::Gap { topic, missed }) => println!("{topic}: {missed} messages skipped"),
            Some(Received::Malformed { topic, error }) => {
                println!("{topic}: malformed message rejected: {error}")
            }
            None => {
                if a.timeout > 0.0 && last.elapsed().as_secs_f64() > a.timeout {
                    break;
                }
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
