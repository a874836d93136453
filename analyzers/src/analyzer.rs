//! The `Analyzer` trait: what an analyzer consumes (`run/start`, particle frames, contact
//! events) and what it emits (`analysis/<name>` record batches, one per evaluated frame, each
//! row carrying the source frame's `seq` and `step`). Analyzers hold no stream code: the harness
//! feeds them, live or from an MCAP file, with the same calls.

use arrow::array::RecordBatch;
use grains_core::domain::PeriodicBox;
use grains_core::Vec3;
use grains_stream::header::Header;
use grains_stream::schema::contacts::Event;
use grains_stream::schema::particles::Frame;
use grains_stream::schema::run_start::RunStart;
use grains_stream::schema::SchemaError;

/// Why an analyzer could not go on.
#[derive(Debug, thiserror::Error)]
pub enum AnalyzerError {
    /// A run/start row the analyzer needs is missing.
    #[error("run/start of run {run} has no parameter '{name}', which analyzer {analyzer} needs")]
    MissingParam {
        /// Run id.
        run: String,
        /// Parameter name.
        name: String,
        /// Analyzer.
        analyzer: &'static str,
    },
    /// An option outside its range.
    #[error("analyzer {analyzer}: option {option} = {value} is out of range; allowed: {allowed}")]
    Option {
        /// Analyzer.
        analyzer: &'static str,
        /// Option (flag name).
        option: &'static str,
        /// Value given.
        value: f64,
        /// Allowed range.
        allowed: String,
    },
    /// A frame that does not fit the run (particle count changed, box unknown).
    #[error("analyzer {analyzer}: {message}")]
    Frame {
        /// Analyzer.
        analyzer: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A batch the analyzer built does not match its schema.
    #[error(transparent)]
    Schema(#[from] SchemaError),
    /// Arrow failed.
    #[error("arrow: {0}")]
    Arrow(#[from] arrow::error::ArrowError),
}

/// The run an analyzer works on: its `run/start` and the periodic box (sheared when the run
/// resolved a `gamma_dot`; [`FrameCtx::domain`] gives its images at a frame's time).
#[derive(Debug, Clone)]
pub struct RunInfo {
    /// The run description.
    pub start: RunStart,
    /// The periodic box.
    pub domain: PeriodicBox,
}

impl RunInfo {
    /// From a decoded `run/start`.
    pub fn new(start: RunStart) -> Result<Self, AnalyzerError> {
        let domain = start.domain().map_err(|e| AnalyzerError::Frame {
            analyzer: "harness",
            message: format!("run/start box: {e}"),
        })?;
        Ok(Self { start, domain })
    }

    /// A resolved parameter by name.
    pub fn param(&self, name: &str) -> Option<f64> {
        self.start
            .params
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.value)
    }

    /// Particle diameter D [m]: the `D` row of cooling scenes, else l_ref, else 1.
    pub fn diameter(&self) -> f64 {
        self.param("D").or(self.param("l_ref")).unwrap_or(1.0)
    }

    /// A parameter the analyzer cannot do without.
    pub fn require(&self, analyzer: &'static str, name: &str) -> Result<f64, AnalyzerError> {
        self.param(name).ok_or_else(|| AnalyzerError::MissingParam {
            run: self.start.run_id.clone(),
            name: name.to_string(),
            analyzer,
        })
    }
}

/// What an analyzer wants delivered besides frames.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Needs {
    /// Contact events (`events/contacts`), delivered before the frame that closes their interval.
    pub contacts: bool,
    /// Per-kind forces and the contact list with pair forces in every frame (the run publishes
    /// them with `grains run --forces`, `[output] forces`, or when it launches the analyzer).
    pub forces: bool,
}

/// One frame as the analyzer sees it.
pub struct FrameCtx<'a> {
    /// The frame's header (seq, step, time).
    pub header: &'a Header,
    /// The decoded particles.
    pub frame: &'a Frame,
    /// The run.
    pub run: &'a RunInfo,
}

/// One output table: `name` is the part after `analysis/` (e.g. `cooling`, `pairs/pdf`).
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// Output name.
    pub name: String,
    /// Rows, with `source_seq` and `source_step` first.
    pub batch: RecordBatch,
}

impl FrameCtx<'_> {
    /// The box at the frame's time (Lees-Edwards images where the step had them, ch4 §1.5).
    pub fn domain(&self) -> PeriodicBox {
        let mut d = self.run.domain;
        d.set_time(self.header.time);
        d
    }

    /// The velocities pair statistics use: the peculiar v' = v − γ̇(y − L_y/2)x̂ in sheared runs
    /// (ch4 §1.5; relative velocities across the sliding boundary then need no jump), the
    /// published ones otherwise.
    pub fn velocities(&self) -> std::borrow::Cow<'_, [Vec3]> {
        let d = self.domain();
        if d.is_sheared() {
            let f = self.frame;
            std::borrow::Cow::Owned(
                f.pos
                    .iter()
                    .zip(&f.vel)
                    .map(|(x, v)| d.peculiar(x, v))
                    .collect(),
            )
        } else {
            std::borrow::Cow::Borrowed(&self.frame.vel)
        }
    }
}

/// An analysis that runs over a stream of frames.
///
/// ```
/// use grains_analyzers::analyzer::{Analyzer, AnalyzerError, FrameCtx, Output, RunInfo};
/// use grains_stream::schema::analysis::with_source;
/// use arrow::array::{ArrayRef, Float64Array};
/// use arrow::datatypes::{DataType, Field};
/// use std::sync::Arc;
///
/// /// Mean speed of the particles.
/// struct MeanSpeed;
/// impl Analyzer for MeanSpeed {
///     fn name(&self) -> &'static str { "mean_speed" }
///     fn start(&mut self, _run: &RunInfo) -> Result<(), AnalyzerError> { Ok(()) }
///     fn compute(&mut self, ctx: &FrameCtx<'_>) -> Result<Vec<Output>, AnalyzerError> {
///         let v = &ctx.frame.vel;
///         let mean = v.iter().map(|u| u.norm()).sum::<f64>() / v.len().max(1) as f64;
///         let col: ArrayRef = Arc::new(Float64Array::from(vec![mean]));
///         let batch = with_source(ctx.header.seq, ctx.header.step,
///             vec![(Field::new("mean_speed", DataType::Float64, false), col)])?;
///         Ok(vec![Output { name: "mean_speed".into(), batch }])
///     }
/// }
/// ```
pub trait Analyzer: Send {
    /// Registry name (also the default output name).
    fn name(&self) -> &'static str;

    /// Inputs besides frames.
    fn needs(&self) -> Needs {
        Needs::default()
    }

    /// Called once with the run description, before any frame.
    fn start(&mut self, run: &RunInfo) -> Result<(), AnalyzerError>;

    /// Contact events of one `events/contacts` message (only when [`Needs::contacts`]). The
    /// message's header step is the step of the frame that closes the interval.
    fn contacts(
        &mut self,
        _run: &RunInfo,
        _header: &Header,
        _events: &[Event],
    ) -> Result<(), AnalyzerError> {
        Ok(())
    }

    /// Evaluates one frame.
    fn compute(&mut self, ctx: &FrameCtx<'_>) -> Result<Vec<Output>, AnalyzerError>;

    /// A short text the harness prints when the run ends.
    fn summary(&self) -> Option<String> {
        None
    }
}
