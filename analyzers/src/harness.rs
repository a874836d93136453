//! The harness: feeds analyzers from a message stream and collects their outputs. The same
//! [`Harness::feed`] serves the live bus (`grains-analyze NAME --run ID`) and recorded files
//! (`--from FILE.mcap`), so a replayed run gives the same tables as the live one.
//!
//! Per run it keeps the analyzers' state, holds a frame back until the contact events of its
//! interval have arrived (topics are not ordered against each other on iceoryx2), counts the
//! frames it skipped (sequence gaps of a lossy subscription) and ends the run once `run/end` and
//! every frame it announces have been seen. With `--out DIR` each output is also written as an
//! Arrow IPC file `DIR/<run_id>/analysis_<name>.arrow` (batch bodies only, no wall clock).

use crate::analyzer::{Analyzer, FrameCtx, Output, RunInfo};
use crate::registry::{self, Options};
use anyhow::Context;
use arrow::ipc::writer::FileWriter;
use grains_stream::codec::Message;
use grains_stream::header::Header;
use grains_stream::schema::particles::Frame;
use grains_stream::schema::run_end::RunEnd;
use grains_stream::schema::{contacts, particles, run_end, run_start};
use grains_stream::topic::streams;
use std::collections::{BTreeMap, HashMap, VecDeque};
use std::fs::File;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Frames held back (live, lossy) waiting for their contact events before they are analysed
/// without them.
pub const HOLD_FRAMES: usize = 8;
/// Frames kept while `run/start` has not arrived (a late joiner gets it from history).
const EARLY_FRAMES: usize = 16;

/// An output ready to publish: run, source frame header, table.
pub struct Emitted {
    /// Run id.
    pub run_id: String,
    /// Header of the frame it came from.
    pub source: Header,
    /// The table.
    pub output: Output,
}

/// What the harness knows about one run when it ends.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunReport {
    /// Run id.
    pub run_id: String,
    /// Frames analysed.
    pub frames: u64,
    /// Frames missed (sequence gaps).
    pub skipped: u64,
    /// Frames analysed without (some of) their contact events.
    pub without_contacts: u64,
    /// Contact-event messages missed.
    pub contacts_missed: u64,
    /// How the run ended (None: not seen).
    pub status: Option<String>,
    /// Analyzer summaries.
    pub summaries: Vec<(String, String)>,
    /// Seconds spent in the analyzers.
    pub compute_seconds: f64,
}

struct RunState {
    analyzers: Vec<Box<dyn Analyzer>>,
    needs_contacts: bool,
    info: Option<RunInfo>,
    start_step: u64,
    early: VecDeque<(Header, Frame)>,
    early_contacts: Vec<(Header, Vec<contacts::Event>)>,
    pending: VecDeque<(Header, Frame)>,
    contacts_step: Option<u64>,
    frames_seen: u64,
    contacts_seen: u64,
    end: Option<RunEnd>,
    /// When the last message of this run arrived.
    last_msg: Instant,
    report: RunReport,
    writers: HashMap<String, FileWriter<File>>,
}

/// Feeds analyzers and collects their outputs.
pub struct Harness {
    names: String,
    options: Options,
    out_dir: Option<PathBuf>,
    runs: BTreeMap<String, RunState>,
    /// Print each analyzer's summary line at every frame.
    pub print: bool,
    /// Frames held back waiting for their contact events ([`HOLD_FRAMES`] live; unbounded over
    /// a file, where every event is there to be read).
    pub hold_frames: usize,
}

impl Harness {
    /// Analyzers `names` (comma-separated registry names) with `options`; they are built per run.
    pub fn new(names: &str, options: Options, out_dir: Option<PathBuf>) -> anyhow::Result<Self> {
        registry::build(names, &options)?;
        Ok(Self {
            names: names.to_string(),
            options,
            out_dir,
            runs: BTreeMap::new(),
            print: false,
            hold_frames: HOLD_FRAMES,
        })
    }

    fn run(&mut self, run_id: &str) -> anyhow::Result<&mut RunState> {
        if !self.runs.contains_key(run_id) {
            let analyzers = registry::build(&self.names, &self.options)?;
            let needs_contacts = analyzers.iter().any(|a| a.needs().contacts);
            self.runs.insert(
                run_id.to_string(),
                RunState {
                    analyzers,
                    needs_contacts,
                    info: None,
                    start_step: 0,
                    early: VecDeque::new(),
                    early_contacts: Vec::new(),
                    pending: VecDeque::new(),
                    contacts_step: None,
                    frames_seen: 0,
                    contacts_seen: 0,
                    end: None,
                    last_msg: Instant::now(),
                    report: RunReport {
                        run_id: run_id.to_string(),
                        ..Default::default()
                    },
                    writers: HashMap::new(),
                },
            );
        }
        Ok(self.runs.get_mut(run_id).expect("inserted above"))
    }

    /// Messages of `stream` skipped by the transport (a sequence gap of `missed`).
    pub fn gap(&mut self, run_id: &str, stream: &str, missed: u64) -> anyhow::Result<()> {
        let r = self.run(run_id)?;
        match stream {
            streams::PARTICLES => {
                r.report.skipped += missed;
                r.frames_seen += missed;
                tracing::warn!(
                    run = run_id,
                    missed,
                    "frames skipped (analyzer behind the run)"
                );
            }
            streams::CONTACTS => {
                r.report.contacts_missed += missed;
                r.contacts_seen += missed;
                tracing::warn!(run = run_id, missed, "contact-event messages skipped");
            }
            _ => {}
        }
        Ok(())
    }

    /// Feeds one message; returns the outputs it produced.
    pub fn feed(&mut self, msg: &Message) -> anyhow::Result<Vec<Emitted>> {
        let run_id = msg.header.run_id.clone();
        let print = self.print;
        let hold = self.hold_frames;
        let out_dir = self.out_dir.clone();
        let r = self.run(&run_id)?;
        r.last_msg = Instant::now();
        let mut out = Vec::new();
        match msg.header.stream.as_str() {
            streams::RUN_START => {
                if r.info.is_some() {
                    return Ok(out);
                }
                let start = run_start::decode(&run_id, &msg.batch)?;
                let info = RunInfo::new(start)?;
                for a in r.analyzers.iter_mut() {
                    a.start(&info).with_context(|| {
                        format!("starting analyzer {} on run {run_id}", a.name())
                    })?;
                }
                r.start_step = msg.header.step;
                // Contact events that came before run/start (topics are not ordered against
                // each other), in the order they came.
                for (h, ev) in r.early_contacts.drain(..) {
                    for a in r.analyzers.iter_mut().filter(|a| a.needs().contacts) {
                        a.contacts(&info, &h, &ev)?;
                    }
                    r.contacts_step = r.contacts_step.max(Some(h.step));
                }
                r.info = Some(info);
                let early: Vec<_> = r.early.drain(..).collect();
                for (h, f) in early {
                    r.pending.push_back((h, f));
                }
            }
            streams::PARTICLES => {
                r.frames_seen += 1;
                let f = particles::decode(&msg.batch)?;
                if r.info.is_none() {
                    r.early.push_back((msg.header.clone(), f));
                    if r.early.len() > EARLY_FRAMES {
                        r.early.pop_front();
                        r.report.skipped += 1;
                    }
                    return Ok(out);
                }
                r.pending.push_back((msg.header.clone(), f));
            }
            streams::CONTACTS => {
                if r.contacts_seen == 0 && msg.header.seq > 0 {
                    // Joined late: the events before this message are not ours to count.
                    r.report.contacts_missed += msg.header.seq;
                    r.contacts_seen += msg.header.seq;
                    tracing::warn!(run = %run_id, missed = msg.header.seq, "joined after the first contact events");
                }
                r.contacts_seen += 1;
                if r.needs_contacts {
                    let ev = contacts::decode(&msg.batch)?;
                    if let Some(info) = &r.info {
                        for a in r.analyzers.iter_mut().filter(|a| a.needs().contacts) {
                            a.contacts(info, &msg.header, &ev)?;
                        }
                        r.contacts_step = r.contacts_step.max(Some(msg.header.step));
                    } else {
                        r.early_contacts.push((msg.header.clone(), ev));
                    }
                }
            }
            streams::RUN_END => {
                let end = run_end::decode(&msg.batch)?;
                r.report.status = Some(end.status.name().to_string());
                r.end = Some(end);
            }
            _ => return Ok(out),
        }
        drain(r, false, hold, print, &out_dir, &mut out)?;
        Ok(out)
    }

    /// Ends the runs whose `run/end` has arrived with every frame it counts, or that have sent
    /// nothing for `grace` since (messages lost; a lossless subscriber may still be draining its
    /// buffer long after the run ended, so the clock restarts with every message). Returns their
    /// reports.
    pub fn finish_ready(
        &mut self,
        grace: Duration,
    ) -> anyhow::Result<(Vec<Emitted>, Vec<RunReport>)> {
        let done: Vec<String> = self
            .runs
            .iter()
            .filter(|(_, r)| match &r.end {
                Some(end) => {
                    let want = |s: &str| end.counts.iter().find(|c| c.0 == s).map_or(0, |c| c.1);
                    (r.frames_seen >= want(streams::PARTICLES)
                        && r.contacts_seen >= want(streams::CONTACTS))
                        || r.last_msg.elapsed() >= grace
                }
                None => false,
            })
            .map(|(k, _)| k.clone())
            .collect();
        self.finish(&done)
    }

    /// Ends every run now (end of a file, Ctrl-C).
    pub fn finish_all(&mut self) -> anyhow::Result<(Vec<Emitted>, Vec<RunReport>)> {
        let all: Vec<String> = self.runs.keys().cloned().collect();
        self.finish(&all)
    }

    fn finish(&mut self, ids: &[String]) -> anyhow::Result<(Vec<Emitted>, Vec<RunReport>)> {
        let mut out = Vec::new();
        let mut reports = Vec::new();
        for id in ids {
            let Some(mut r) = self.runs.remove(id) else {
                continue;
            };
            drain(
                &mut r,
                true,
                self.hold_frames,
                self.print,
                &self.out_dir,
                &mut out,
            )?;
            for (name, mut w) in r.writers.drain() {
                w.finish()
                    .with_context(|| format!("closing the Arrow file of {name} for run {id}"))?;
            }
            r.report.summaries = r
                .analyzers
                .iter()
                .filter_map(|a| a.summary().map(|s| (a.name().to_string(), s)))
                .collect();
            reports.push(r.report);
        }
        Ok((out, reports))
    }

    /// Runs not yet ended.
    pub fn open_runs(&self) -> usize {
        self.runs.len()
    }
}

/// Analyses the pending frames that are ready (all of them with `force`).
fn drain(
    r: &mut RunState,
    force: bool,
    hold: usize,
    print: bool,
    out_dir: &Option<PathBuf>,
    out: &mut Vec<Emitted>,
) -> anyhow::Result<()> {
    let Some(info) = &r.info else {
        return Ok(());
    };
    while let Some((h, _)) = r.pending.front() {
        let have_contacts =
            !r.needs_contacts || h.step <= r.start_step || r.contacts_step >= Some(h.step);
        // run/end may overtake the last contact events (topics are not ordered against each
        // other): after it, frames still wait for their events until `finish_ready` sees every
        // message counted, or its grace runs out and forces them.
        if !(have_contacts || force || r.pending.len() > hold) {
            break;
        }
        let (h, f) = r.pending.pop_front().expect("front exists");
        if !have_contacts {
            r.report.without_contacts += 1;
        }
        let t0 = Instant::now();
        let ctx = FrameCtx {
            header: &h,
            frame: &f,
            run: info,
        };
        for a in r.analyzers.iter_mut() {
            let outputs = a
                .compute(&ctx)
                .with_context(|| format!("analyzer {} at step {}", a.name(), h.step))?;
            if print {
                if let Some(s) = a.summary() {
                    println!(
                        "{} step {:>10} {}: {s}",
                        info.start.run_id,
                        h.step,
                        a.name()
                    );
                }
            }
            for o in outputs {
                if let Some(dir) = out_dir {
                    write_arrow(&mut r.writers, dir, &info.start.run_id, &o)?;
                }
                out.push(Emitted {
                    run_id: info.start.run_id.clone(),
                    source: h.clone(),
                    output: o,
                });
            }
        }
        r.report.compute_seconds += t0.elapsed().as_secs_f64();
        r.report.frames += 1;
    }
    Ok(())
}

fn write_arrow(
    writers: &mut HashMap<String, FileWriter<File>>,
    dir: &std::path::Path,
    run_id: &str,
    o: &Output,
) -> anyhow::Result<()> {
    if !writers.contains_key(&o.name) {
        let d = dir.join(run_id);
        std::fs::create_dir_all(&d).with_context(|| format!("creating {}", d.display()))?;
        let path = d.join(format!("analysis_{}.arrow", o.name.replace('/', "_")));
        let f = File::create(&path).with_context(|| format!("creating {}", path.display()))?;
        let w = FileWriter::try_new(f, o.batch.schema_ref())
            .with_context(|| format!("writing {}", path.display()))?;
        writers.insert(o.name.clone(), w);
    }
    writers
        .get_mut(&o.name)
        .expect("inserted above")
        .write(&o.batch)
        .with_context(|| format!("writing analysis_{} of run {run_id}", o.name))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use grains_core::{Particles, Vec3};
    use grains_stream::schema::contacts::Event;
    use grains_stream::schema::run_end::Status;
    use grains_stream::schema::run_start::{Param, RunStart};

    fn msg(stream: &str, seq: u64, step: u64, batch: &arrow::array::RecordBatch) -> Message {
        Message::synthetic("h", stream, (seq, step), 1e-3, 0.0, batch).unwrap()
    }

    /// run/start, three frames, two contact messages and run/end of a small synthetic run.
    fn run() -> (Message, Vec<Message>, Vec<Message>, Message) {
        let param = |name: &str, value: f64| Param {
            name: name.into(),
            value,
            unit: "-".into(),
            note: String::new(),
        };
        let start = RunStart {
            run_id: "h".into(),
            name: "h".into(),
            kind: "cooling".into(),
            scene: String::new(),
            seed: 1,
            code_version: "test".into(),
            n_particles: 4,
            box_l: [10.0; 3],
            dt: 1e-3,
            dt_limited_by: "contact".into(),
            steps: 20,
            output_every: 10,
            params: vec![
                param("T0", 1.0),
                param("eps", 0.7),
                param("phi", 0.05),
                param("D", 1.0),
                param("t_c", 2e-3),
                param("Ha0", 1.0),
                param("cutoff_d0", 10.0),
                param("d0", 0.01),
            ],
            warnings: vec![],
        };
        let frames = (0..3u64)
            .map(|k| {
                let mut p = Particles::with_capacity(4);
                for i in 0..4u64 {
                    let x = i as f64 * 1.001 + 0.1 * k as f64;
                    p.push(i, 0, Vec3::new(x, 5.0, 5.0), 0.5, 1.0);
                    p.vel[i as usize] = Vec3::new(0.3 * i as f64 - k as f64 * 0.1, 0.2, -0.1);
                }
                msg(
                    "frame/particles",
                    k,
                    10 * k,
                    &particles::encode(&p, None).unwrap(),
                )
            })
            .collect();
        let ev = |step, began, i, j| Event {
            step,
            began,
            id_i: i,
            id_j: j,
            v_n: -0.5,
        };
        let contacts = vec![
            msg(
                "events/contacts",
                0,
                10,
                &contacts::encode(&[ev(3, true, 0, 1), ev(5, false, 0, 1), ev(6, true, 0, 1)])
                    .unwrap(),
            ),
            msg(
                "events/contacts",
                1,
                20,
                &contacts::encode(&[ev(12, true, 2, 3)]).unwrap(),
            ),
        ];
        let end = RunEnd {
            status: Status::Completed,
            message: String::new(),
            steps: 20,
            wall_seconds: 0.1,
            counts: vec![("frame/particles".into(), 3), ("events/contacts".into(), 2)],
        };
        (
            msg("run/start", 0, 0, &run_start::encode(&start).unwrap()),
            frames,
            contacts,
            msg("run/end", 0, 20, &run_end::encode(&end).unwrap()),
        )
    }

    fn outputs(order: &[&Message]) -> Vec<(String, u64, arrow::array::RecordBatch)> {
        let mut h = Harness::new("cooling,clusters,pairs", Options::default(), None).unwrap();
        let mut out = Vec::new();
        for m in order {
            out.extend(h.feed(m).unwrap());
        }
        let (rest, reports) = h.finish_all().unwrap();
        out.extend(rest);
        assert_eq!(reports.len(), 1);
        assert_eq!(reports[0].frames, 3);
        out.into_iter()
            .map(|e| (e.output.name, e.source.seq, e.output.batch))
            .collect()
    }

    /// Topics are not ordered against each other on iceoryx2 (and in a recording): contact
    /// events before run/start, or after the frame they close, give the same tables.
    #[test]
    fn outputs_do_not_depend_on_the_order_across_topics() {
        let (s, f, c, e) = run();
        let a = outputs(&[&s, &f[0], &c[0], &f[1], &c[1], &f[2], &e]);
        let b = outputs(&[&c[0], &f[0], &c[1], &s, &f[1], &f[2], &e]);
        let d = outputs(&[&s, &f[0], &f[1], &f[2], &c[0], &c[1], &e]);
        // run/end overtaking the last frame's contact events.
        let g = outputs(&[&s, &f[0], &c[0], &f[1], &f[2], &e, &c[1]]);
        assert_eq!(a, g);
        assert_eq!(a.len(), 15, "5 outputs for each of 3 frames");
        assert_eq!(a, b);
        assert_eq!(a, d);
    }
}
