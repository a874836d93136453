//! The bridge: one run's messages in, Rerun entities out (the table in the crate docs). Every
//! entity is logged at the message's `step` and `sim_time`, and nothing depends on when the
//! message arrived, so a run replayed from MCAP gives the same entities and values as the live
//! one (Rerun's own `log_time` aside).

use crate::colour::{colour_bar, continuous, qualitative, ColourBy};
use crate::decimate::{FrameBudget, Subset};
use crate::{analysis, blueprint, contacts, fluid};
use grains_core::domain::PeriodicBox;
use grains_core::Vec3;
use grains_stream::codec::Message;
use grains_stream::schema::particles::Frame;
use grains_stream::schema::run_start::RunStart;
use grains_stream::schema::{fluid as fluid_schema, log, particles, run_end, run_start};
use grains_stream::topic::streams;
use rerun::{
    Color, Image, LineStrips3D, Points3D, RecordingStream, Scalars, TextDocument, TextLog,
};

/// What the bridge shows and how much of it.
#[derive(Debug, Clone)]
pub struct ViewOptions {
    /// Field the particles are coloured by.
    pub colour_by: ColourBy,
    /// Fixed colour range for continuous fields (None: 0 to the frame's maximum).
    pub colour_range: Option<(f64, f64)>,
    /// Frames drawn per second of publication time (0: all).
    pub max_hz: f64,
    /// Which particles are drawn.
    pub subset: Subset,
    /// Draw touching pairs as segments.
    pub contacts: bool,
    /// Send the scene kind's blueprint.
    pub blueprint: bool,
}

/// Counts of what the bridge did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct BridgeCounts {
    /// Particle frames received.
    pub frames: u64,
    /// Particle frames drawn.
    pub frames_drawn: u64,
    /// Analysis messages logged.
    pub analysis: u64,
    /// Frames that came before run/start (kept and drawn once it arrives, up to
    /// [`EARLY_FRAMES`]).
    pub before_start: u64,
}

/// Frames kept while run/start has not arrived: topics are not ordered against each other, so
/// a recorder may store the first frame before run/start, and a live viewer may receive it so.
const EARLY_FRAMES: usize = 16;

/// Logs one run to a recording stream.
pub struct Bridge {
    rec: RecordingStream,
    opts: ViewOptions,
    budget: FrameBudget,
    run: Option<(RunStart, PeriodicBox)>,
    /// Frames that came before run/start, in arrival order.
    early: Vec<Message>,
    /// What was done so far.
    pub counts: BridgeCounts,
}

impl Bridge {
    /// A bridge logging to `rec`.
    pub fn new(rec: RecordingStream, opts: ViewOptions) -> Self {
        Self {
            budget: FrameBudget::new(opts.max_hz),
            rec,
            opts,
            run: None,
            early: Vec::new(),
            counts: BridgeCounts::default(),
        }
    }

    /// The run followed (once its run/start has been seen).
    pub fn run_id(&self) -> Option<&str> {
        self.run.as_ref().map(|(s, _)| s.run_id.as_str())
    }

    /// The recording stream.
    pub fn recording(&self) -> &RecordingStream {
        &self.rec
    }

    /// Logs one message. Messages of another run than the first one started are ignored.
    pub fn handle(&mut self, m: &Message) -> anyhow::Result<()> {
        if self.run_id().is_some_and(|id| id != m.header.run_id) {
            return Ok(());
        }
        if self.run.is_none() && m.header.stream == streams::PARTICLES {
            self.counts.before_start += 1;
            if self.early.len() < EARLY_FRAMES {
                self.early.push(m.clone());
            }
            return Ok(());
        }
        self.rec.set_time_sequence("step", m.header.step as i64);
        self.rec.set_duration_secs("sim_time", m.header.time);
        let stream = m.header.stream.as_str();
        match stream {
            streams::RUN_START => self.start(run_start::decode(&m.header.run_id, &m.batch)?)?,
            streams::PARTICLES => self.frame(&m.header, &particles::decode(&m.batch)?)?,
            streams::FLUID => self.fluid(&fluid_schema::decode(&m.batch)?)?,
            streams::LOG => {
                for (level, text) in log::decode(&m.batch)? {
                    self.rec
                        .log("log", &TextLog::new(text).with_level(level.as_str()))?;
                }
            }
            streams::RUN_END => {
                let e = run_end::decode(&m.batch)?;
                self.rec.log(
                    "log",
                    &TextLog::new(format!(
                        "run ended {} after {} steps ({:.1} s): {}",
                        e.status.name(),
                        e.steps,
                        e.wall_seconds,
                        e.message
                    ))
                    .with_level("INFO"),
                )?;
            }
            s if s.starts_with("analysis/") => {
                analysis::log_table(&self.rec, &s["analysis/".len()..], &m.batch)?;
                self.counts.analysis += 1;
            }
            _ => {}
        }
        Ok(())
    }

    fn start(&mut self, s: RunStart) -> anyhow::Result<()> {
        let domain = s.domain()?;
        if self.opts.blueprint {
            blueprint::send(&self.rec, &s.kind)?;
        }
        self.rec
            .log_static("run", &TextDocument::from_markdown(describe(&s)))?;
        self.rec.log_static("box", &box_lines(s.box_l))?;
        for w in &s.warnings {
            self.rec
                .log("log", &TextLog::new(w.as_str()).with_level("WARN"))?;
        }
        let (px, res) = colour_bar();
        self.rec
            .log_static("legend/colour_bar", &Image::from_rgb24(px, res))?;
        self.run = Some((s, domain));
        // The frames that came first, in their order (those of another run are passed over).
        for m in std::mem::take(&mut self.early) {
            self.handle(&m)?;
        }
        Ok(())
    }

    fn frame(&mut self, h: &grains_stream::header::Header, f: &Frame) -> anyhow::Result<()> {
        self.counts.frames += 1;
        // Frames before run/start are kept by `handle`, so this holds once it is reached.
        let Some((start, domain)) = self.run.as_mut() else {
            return Ok(());
        };
        domain.set_time(h.time);
        self.rec
            .log("frame/temperature", &Scalars::single(f.temperature()))?;
        if !self.budget.admit(h.wall_time) {
            return Ok(());
        }
        self.counts.frames_drawn += 1;
        let z: Vec<f64> = f.pos.iter().map(|p| p.z).collect();
        let (idx, how) = self.opts.subset.select(&z, start.box_l[2]);
        let needs_pairs = self.opts.contacts
            || matches!(
                self.opts.colour_by,
                ColourBy::Cluster | ColourBy::Coordination
            );
        let pairs = if needs_pairs {
            contacts::touching(&f.pos, &f.radius, domain)
        } else {
            Vec::new()
        };
        let n = f.pos.len();
        let (colours, legend) = match self.opts.colour_by {
            ColourBy::Speed => {
                let s: Vec<f64> = idx
                    .iter()
                    .map(|&i| domain.peculiar(&f.pos[i], &f.vel[i]).norm())
                    .collect();
                let (c, (lo, hi)) = continuous(&s, self.opts.colour_range);
                let what = if domain.is_sheared() {
                    "peculiar speed |v − γ̇(y − L_y/2) x̂|"
                } else {
                    "speed |v|"
                };
                (
                    c,
                    format!("{what}: {lo:.3e} m/s (dark) → {hi:.3e} m/s (yellow)"),
                )
            }
            ColourBy::Coordination => {
                let z = contacts::coordination(n, &pairs);
                let v: Vec<f64> = idx.iter().map(|&i| f64::from(z[i])).collect();
                let (c, (lo, hi)) = continuous(&v, self.opts.colour_range);
                (
                    c,
                    format!("touching neighbours: {lo} (dark) → {hi} (yellow)"),
                )
            }
            ColourBy::Cluster => {
                let id = contacts::cluster_ids(n, &pairs);
                let c = idx.iter().map(|&i| qualitative(id[i])).collect();
                (
                    c,
                    "cluster id, by size (blue = largest; 10 colours repeat)".into(),
                )
            }
            ColourBy::Species => {
                let c = idx
                    .iter()
                    .map(|&i| qualitative(f.species[i] as usize))
                    .collect();
                (c, "species (blue = 0, orange = 1, green = 2, ...)".into())
            }
        };
        let points = Points3D::new(idx.iter().map(|&i| to_f32(f.pos[i])))
            .with_radii(idx.iter().map(|&i| f.radius[i] as f32))
            .with_colors(
                colours
                    .into_iter()
                    .map(|[r, g, b]| Color::from_rgb(r, g, b)),
            );
        self.rec.log("particles", &points)?;
        if self.opts.contacts {
            let segs: Vec<[[f32; 3]; 2]> = pairs
                .iter()
                .map(|&(i, _, d)| [to_f32(f.pos[i]), to_f32(f.pos[i] - d)])
                .collect();
            self.rec.log(
                "contacts",
                &LineStrips3D::new(segs).with_radii([0.1 * f.radius[0] as f32]),
            )?;
        }
        let shown = format!(
            "colour: {legend}\n\nshown: {how}; frames at ≤ {} Hz of the run's publication clock \
             ({} of {} so far)",
            self.opts.max_hz, self.counts.frames_drawn, self.counts.frames
        );
        self.rec
            .log("legend", &TextDocument::from_markdown(shown))?;
        Ok(())
    }

    fn fluid(&mut self, f: &fluid_schema::FluidFrame) -> anyhow::Result<()> {
        let (px, res, (lo, hi)) = fluid::mid_plane_speed(f);
        self.rec.log("fluid/slice", &Image::from_rgb24(px, res))?;
        self.rec.log(
            "fluid/range",
            &TextDocument::new(format!("|u| on z = L_z/2: {lo:.3e} → {hi:.3e} m/s")),
        )?;
        Ok(())
    }
}

fn to_f32(x: Vec3) -> [f32; 3] {
    [x.x as f32, x.y as f32, x.z as f32]
}

/// The 12 edges of the box [0, L].
fn box_lines(l: [f64; 3]) -> LineStrips3D {
    LineStrips3D::new(box_edges(l)).with_colors([Color::from_rgb(160, 160, 160)])
}

fn box_edges(l: [f64; 3]) -> Vec<[[f32; 3]; 2]> {
    let c = |i: u8| {
        [
            if i & 1 == 1 { l[0] as f32 } else { 0.0 },
            if i & 2 == 2 { l[1] as f32 } else { 0.0 },
            if i & 4 == 4 { l[2] as f32 } else { 0.0 },
        ]
    };
    let edges = (0u8..8).flat_map(|a| {
        [1u8, 2, 4]
            .into_iter()
            .filter(move |bit| a & bit == 0)
            .map(move |bit| [c(a), c(a | bit)])
    });
    edges.collect()
}

/// The run description as markdown: scene, box, step, the resolved parameters and warnings.
fn describe(s: &RunStart) -> String {
    let mut t = format!(
        "# {} ({})\n\nrun `{}`, seed {}, grains {}\n\n{} particles, box {:.4e} × {:.4e} × {:.4e} m, \
         Δt = {:.4e} s ({}), {} steps, a frame every {}\n\n| parameter | value | unit | note |\n|---|---|---|---|\n",
        s.name, s.kind, s.run_id, s.seed, s.code_version, s.n_particles, s.box_l[0], s.box_l[1],
        s.box_l[2], s.dt, s.dt_limited_by, s.steps, s.output_every
    );
    for p in &s.params {
        t += &format!(
            "| {} | {:.6e} | {} | {} |\n",
            p.name, p.value, p.unit, p.note
        );
    }
    if !s.warnings.is_empty() {
        t += "\n## warnings\n\n";
        for w in &s.warnings {
            t += &format!("- {w}\n");
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use grains_core::state::Particles;

    fn msg(stream: &str, seq: u64, step: u64, batch: &arrow::array::RecordBatch) -> Message {
        Message::synthetic("v", stream, (seq, step), 1e-3, step as f64, batch).unwrap()
    }

    #[test]
    fn frames_that_come_before_run_start_are_drawn_once_it_arrives() {
        // Topics are not ordered against each other: a recording may hold the first frames
        // before run/start.
        let start = RunStart {
            run_id: "v".into(),
            name: "v".into(),
            kind: "cooling".into(),
            scene: String::new(),
            seed: 1,
            code_version: "test".into(),
            n_particles: 2,
            box_l: [10.0; 3],
            dt: 1e-3,
            dt_limited_by: "contact".into(),
            steps: 20,
            output_every: 10,
            params: vec![],
            warnings: vec![],
        };
        let frame = |k: u64| {
            let mut p = Particles::with_capacity(2);
            p.push(0, 0, Vec3::new(1.0, 5.0, 5.0), 0.5, 1.0);
            p.push(1, 0, Vec3::new(3.0 + k as f64, 5.0, 5.0), 0.5, 1.0);
            msg(
                "frame/particles",
                k,
                10 * k,
                &particles::encode(&p, None).unwrap(),
            )
        };
        let opts = ViewOptions {
            colour_by: ColourBy::Speed,
            colour_range: None,
            max_hz: 0.0,
            subset: Subset::Stride { max_points: 100 },
            contacts: false,
            blueprint: false,
        };
        let mut b = Bridge::new(RecordingStream::disabled(), opts);
        b.handle(&frame(0)).unwrap();
        b.handle(&frame(1)).unwrap();
        assert_eq!(b.counts.frames_drawn, 0);
        b.handle(&msg("run/start", 0, 0, &run_start::encode(&start).unwrap()))
            .unwrap();
        b.handle(&frame(2)).unwrap();
        assert_eq!(b.counts.before_start, 2);
        assert_eq!((b.counts.frames, b.counts.frames_drawn), (3, 3));
    }

    #[test]
    fn box_has_twelve_edges_of_the_sides() {
        let e = box_edges([1.0, 2.0, 3.0]);
        assert_eq!(e.len(), 12);
        let mut lengths: Vec<f32> = e
            .iter()
            .map(|[a, b]| (0..3).map(|k| (a[k] - b[k]).abs()).sum())
            .collect();
        lengths.sort_by(f32::total_cmp);
        assert_eq!(
            lengths,
            [1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0, 3.0, 3.0, 3.0, 3.0]
        );
    }
}
