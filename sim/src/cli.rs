//! Command-line interface of `grains`. Field docs are the `--help` text.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// grains: soft-sphere DEM of cohesive granular and gas-solid flows.
#[derive(Debug, Parser)]
#[command(name = "grains", version, about, long_about = None)]
pub struct Cli {
    /// Worker threads of the pool the command runs on: the pair loop and, from 1,024
    /// particles, the kicks, the drift and the skin scan (default: all cores). Results are
    /// bit-identical for every thread count.
    #[arg(long, global = true)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub log: LogArgs,
    #[command(subcommand)]
    pub command: Command,
}

/// Logging flags shared by every grains binary.
#[derive(Debug, Args)]
pub struct LogArgs {
    /// More log output (-v debug, -vv trace); RUST_LOG overrides.
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    pub verbose: u8,
    /// Only warnings and errors.
    #[arg(short, long, global = true)]
    pub quiet: bool,
}

impl LogArgs {
    /// The tracing filter these flags ask for: grains at the chosen level, the transports'
    /// own logs at warn.
    pub fn level(&self) -> String {
        let l = match (self.quiet, self.verbose) {
            (true, _) => "warn",
            (false, 0) => "info",
            (false, 1) => "debug",
            _ => "trace",
        };
        format!("warn,grains={l},grains_core={l},grains_stream={l}")
    }
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scene (default: the embedded cooling-gas scene), publish it on the bus, print its
    /// energy history.
    Run(RunArgs),
    /// Simulate head-on binary collisions and compare with the exact solutions (ch2 §5).
    Collide(CollideArgs),
    /// List the effects grains knows, with their keys and physics-note sections.
    Effects(EffectsArgs),
    /// Resolve a scene and print its parameter table, or explain the scene keys.
    Scene(SceneArgs),
    /// Continue a run from a checkpoint file, bit-identically.
    Resume(ResumeArgs),
    /// Print the decoded messages of a topic as text (like `ros2 topic echo`).
    Echo(EchoArgs),
    /// List the topics being published, with message rates and sizes.
    Topics(TopicsArgs),
    /// Run validation scenes with the analyzers attached and compare with theory (table + PNG).
    Validate(ValidateArgs),
    /// Run a scene at several values of one key and collect the steady-state stress and
    /// temperature averages into one table and figure (σ*, μ against Ha_γ̇ and Ha_T, ch4).
    Sweep(SweepArgs),
    /// What accuracy costs in time: sweep the accuracy knobs, measure error and cost (table + PNG).
    Study(StudyArgs),
    /// grains beside LAMMPS and LIGGGHTS on the same initial state: particle-steps/s and `ratio:`.
    Bench(BenchArgs),
}

/// Peer codes for `grains bench`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Peer {
    /// LAMMPS (`lmp`, pair_style gran/hooke).
    Lammps,
    /// LIGGGHTS (`liggghts`, hooke/stiffness).
    Liggghts,
    /// Both peers.
    Both,
    /// grains alone.
    None,
}

/// Benchmark scenes of `grains bench`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchScene {
    /// Frictionless dilute gas, φ = 0.0827, simple-cubic start (integration-dominated).
    Dilute,
    /// Dense frictional simple shear, φ = 0.55, µ_f = 0.5, γ̇ = 1 (contact-dominated); also
    /// compares the stress ratio µ = τ/P and the pressure with the peer's.
    Shear,
    /// The dilute gas with a van der Waals well (Ha0 = 0.24, D/d0 = 1e4): grains with the well
    /// beside grains without it on the same state (what the effect costs) and beside the
    /// peers' gas without it (neither has a van der Waals well), whose decay is checked against
    /// grains' run without the well.
    Cohesive,
}

/// `grains bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Peer to run beside grains (installed with `apt-get install lammps liggghts`).
    #[arg(long, default_value = "both")]
    pub peer: Peer,
    /// Scene to time.
    #[arg(long, default_value = "dilute")]
    pub scene: BenchScene,
    /// Spheres per box side, N = n³ (dilute: 27 gives the 19,683-sphere gas, 47 gives 103,823;
    /// shear: 15 gives 3,375, 27 gives 19,683).
    #[arg(long, default_value_t = 27)]
    pub n_side: usize,
    /// Shear only: strain grains shears the fcc start for, untimed, before every code starts
    /// from its end state (2.25 leaves the images offset by L/4, a tilted start for the peers).
    #[arg(long, default_value_t = 2.25)]
    pub warmup_strain: f64,
    /// Steps to time.
    #[arg(long, default_value_t = 2000)]
    pub steps: u64,
    /// Normal restitution coefficient ε of the LSD contact, in (0, 1); sets γ_n for every code
    /// (default: γ_n = 88, ε = 0.733).
    #[arg(long)]
    pub restitution: Option<f64>,
    /// Shear only: sliding friction coefficient µ_f, >= 0 (0: frictionless spheres, still
    /// through the peers' history pair styles).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub mu: f64,
    /// Shear only: shear rate γ̇ [1/s] in (0, 10]; the stiffness in shear units is
    /// k/(ρ d³ γ̇²) = 5.2e4/γ̇², the time step stays 1e-4 (smaller rates: more steps per strain).
    #[arg(long, default_value_t = 1.0)]
    pub rate: f64,
    /// Thread (grains) and MPI rank (peers) counts to measure, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads_list: Vec<usize>,
    /// Start every code from the particles in a random order (after the warm-up), as a long
    /// run leaves them: neighbours far apart in memory until a code sorts them.
    #[arg(long)]
    pub scramble: bool,
    /// grains' `[time] sort_every`: steps between reorders of the particles into cell order,
    /// 0 = never (default: the scene's, every 1000 steps from 4,096 particles, as LAMMPS sorts).
    #[arg(long)]
    pub sort_every: Option<u64>,
    /// Where the peers' inputs and logs go.
    #[arg(long, default_value = "bench")]
    pub work_dir: PathBuf,
}

/// What `grains study accuracy` sweeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StudyCase {
    /// Binary collisions: ε_c and ε_eff against the exact solutions (ch2 §5).
    Collision,
    /// The cohesive cooling gas: T(t) against the stiffest, finest run of the same seed.
    Cooling,
    /// Smooth simple shear: the steady shear stress against the stiffest run (ch4).
    Shear,
}

/// Which study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StudyKind {
    /// Error against cost over the accuracy knobs.
    Accuracy,
}

/// `grains study`.
#[derive(Debug, Args)]
pub struct StudyArgs {
    /// The study.
    pub kind: StudyKind,
    /// The case.
    #[arg(long, default_value = "collision")]
    pub case: StudyCase,
    /// Output directory for the CSV, Arrow and PNG files.
    #[arg(long, default_value = "study")]
    pub out: PathBuf,
}

/// What `grains validate` checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ValidateCase {
    /// The homogeneously cooling gas against Haff, eq. 3.6, eq. 3.7 and the Z ODE (ch3).
    Cooling,
    /// The homogeneously cooling gas-solid flow, elastic and ε = 0.8, over independent seeds,
    /// against the mean-field ODE of ch8 eq. 8.2.
    GasSolid,
}

/// `grains validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// What to validate.
    pub case: ValidateCase,
    /// Scenes (embedded names or files). Default: the four moderately dilute small scenes of
    /// ch3 Table 3.1 (`cooling-md-*-small`); the dilute ones run on request.
    #[arg(long = "scene")]
    pub scenes: Vec<PathBuf>,
    /// Use the full-size thesis scenes instead of the small variants (days of computing).
    #[arg(long)]
    pub full: bool,
    /// Independent seeds per scene (gas-solid), >= 1.
    #[arg(long, default_value_t = 5)]
    pub seeds: u64,
    /// Output directory for the analyzer tables (Arrow IPC) and the PNG figures (default
    /// validation/<case>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub run: AnalyzedArgs,
}

/// How `validate` and `sweep` run a scene with its analyzers attached.
#[derive(Debug, Args)]
pub struct AnalyzedArgs {
    /// Publish a frame every this many steps (default: the scene's).
    #[arg(long)]
    pub every: Option<u64>,
    /// Seconds to wait for the analyzers to subscribe.
    #[arg(long, default_value_t = 30.0)]
    pub wait_timeout: f64,
    #[command(flatten)]
    pub bus: grains_stream::args::BusArgs,
}

/// `grains sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Scene (embedded name or file).
    pub scene: PathBuf,
    /// The key and its values: KEY=LO..HI:N, e.g. effects.cohesion.ha0=1e-2..1e2:9 (geometric
    /// spacing when LO and HI are positive), or a list, KEY=V1,V2,..., e.g. shear.rate=1,0.5.
    #[arg(long)]
    pub param: String,
    /// Space the values linearly even when both ends are positive.
    #[arg(long)]
    pub linear: bool,
    /// Set a scene key for every point and the reference, KEY=VALUE (repeatable), e.g.
    /// `--set shear.strain=6`; VALUE is read as TOML (a number, a quoted string, true/false).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Run nothing: average the tables of an earlier sweep into the same --out again (its
    /// runs.csv names the run of each point), e.g. after a change of the averaging.
    #[arg(long)]
    pub recollect: bool,
    /// Points run at once (each on its own pool of --threads / JOBS worker threads). Results are
    /// the same as one at a time; needs the iox2 bus (zenoh runs would share one endpoint).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Skip the non-cohesive reference run of a cohesive scene (ch4 eq. 4.4); ⟨ξ_y*⟩ is then
    /// left empty.
    #[arg(long)]
    pub no_reference: bool,
    /// Output directory: sweep.csv, sweep.png and the analyzer tables.
    #[arg(long, default_value = "sweep")]
    pub out: PathBuf,
    /// Draw the points of an earlier sweep (its directory, holding sweep.csv) beside this one's
    /// in sweep.png, as open circles labelled with the directory's name (repeatable), e.g. the
    /// same sweep in a smaller box. Read before any point runs.
    #[arg(long, value_name = "DIR")]
    pub compare: Vec<PathBuf>,
    /// This sweep's label in the figure's legend when --compare draws others beside it
    /// (default: the --out directory's name).
    #[arg(long)]
    pub label: Option<String>,
    #[command(flatten)]
    pub run: AnalyzedArgs,
}

/// `grains run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scene file (TOML). Without it, the embedded default scene `sim/scenes/cooling-small.toml`.
    pub scene: Option<PathBuf>,
    /// Override the number of steps of the scene.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Publish a frame (and print a row) every this many steps (default: the scene's `[output] every`).
    #[arg(long)]
    pub every: Option<u64>,
    #[command(flatten)]
    pub publish: PublishArgs,
}

/// Publishing flags shared by `grains run` and `grains resume`.
#[derive(Debug, Args)]
pub struct PublishArgs {
    #[command(flatten)]
    pub bus: grains_stream::args::BusArgs,
    /// Run id used in the topics grains/<run-id>/... (default: <scene name>-<unix time>-<pid>).
    #[arg(long)]
    pub run_id: Option<String>,
    /// Wait (up to --wait-timeout) until this many subscribers follow frame/particles before the
    /// first frame. Child processes started with --analyze/--record/--view are waited for anyway.
    #[arg(long, default_value_t = 0)]
    pub wait_subscribers: usize,
    /// Seconds to wait for subscribers.
    #[arg(long, default_value_t = 30.0)]
    pub wait_timeout: f64,
    /// Publish a checkpoint every this many steps (0: only the final one).
    #[arg(long, default_value_t = 0)]
    pub checkpoint_every: u64,
    /// Also write the final checkpoint to this file (Arrow IPC, readable by `grains resume`).
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// Start `grains-analyze` for these analyzers (comma-separated) on the same bus.
    #[arg(long, value_delimiter = ',')]
    pub analyze: Vec<String>,
    /// Start `grains-record` writing into this directory.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Frames carry each particle's force by kind and the contact list with pair forces (what
    /// the two-point analyzer needs; on by itself when `--analyze` names such an analyzer).
    #[arg(long)]
    pub forces: bool,
    /// Start `grains-view` next to the run, spawning a local Rerun viewer.
    #[arg(long)]
    pub view: bool,
    /// Start `grains-view` next to the run, writing the Rerun recording to this .rrd file.
    #[arg(long, value_name = "FILE.rrd", conflicts_with = "view_connect")]
    pub view_save: Option<PathBuf>,
    /// Start `grains-view` next to the run, streaming to the Rerun viewer at this URL.
    #[arg(long, value_name = "URL")]
    pub view_connect: Option<String>,
}

/// `grains resume`.
#[derive(Debug, Args)]
pub struct ResumeArgs {
    /// Checkpoint file written by `grains run --checkpoint FILE`.
    #[arg(value_name = "CHECKPOINT")]
    pub from: PathBuf,
    /// Steps to run from the checkpoint (default: what remains of the scene's steps).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Publish a frame every this many steps (default: the scene's cadence).
    #[arg(long)]
    pub every: Option<u64>,
    #[command(flatten)]
    pub publish: PublishArgs,
}

/// `grains echo`.
#[derive(Debug, Args)]
pub struct EchoArgs {
    /// Topic or pattern, e.g. grains/*/run/start or grains/myrun/** (a bare stream such as
    /// frame/particles means grains/*/frame/particles).
    pub topic: String,
    #[command(flatten)]
    pub bus: grains_stream::args::BusArgs,
    /// Exit after this many messages (0: until Ctrl-C or --timeout).
    #[arg(long, default_value_t = 0)]
    pub count: u64,
    /// Exit after this many seconds without a message (0: never).
    #[arg(long, default_value_t = 0.0)]
    pub timeout: f64,
    /// Receive losslessly (the publisher waits for this process).
    #[arg(long)]
    pub lossless: bool,
}

/// `grains topics`.
#[derive(Debug, Args)]
pub struct TopicsArgs {
    #[command(flatten)]
    pub bus: grains_stream::args::BusArgs,
    /// Seconds to listen before printing the table.
    #[arg(long, default_value_t = 2.0)]
    pub seconds: f64,
}

/// `grains collide`.
#[derive(Debug, Args, Clone)]
pub struct CollideArgs {
    /// Normal contact law: lsd, hertz or kk.
    #[arg(long, default_value = "lsd")]
    pub model: String,
    /// Non-cohesive restitution ε (for kk: at the impact speed). Range [0, 1].
    #[arg(long, default_value_t = 0.9)]
    pub restitution: f64,
    /// Dimensionless stiffness k* at the impact speed (default 1e6 unless --bond is given).
    #[arg(long)]
    pub k_star: Option<f64>,
    /// Modified Bond number Bo* (sets the stiffness from the cohesion; needs --ha0).
    #[arg(long)]
    pub bond: Option<f64>,
    /// Well strength Ha0 at the free speed; 0 means no cohesion.
    #[arg(long, default_value_t = 0.0)]
    pub ha0: f64,
    /// Particle size over interatomic distance, l_ref/d0.
    #[arg(long, default_value_t = 1e4)]
    pub d0_ratio: f64,
    /// Well shape: offset (thesis), saturated, none (ch2 §2.2).
    #[arg(long, default_value = "offset")]
    pub well: String,
    /// Outer cutoff of the well, as effective distance in units of d0.
    #[arg(long, default_value_t = 100.0)]
    pub cutoff: f64,
    /// Explicit time step in units of l_ref/v_f (default: the policy, ch2 §5.8).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Policy steps per contact time.
    #[arg(long, default_value_t = 50.0)]
    pub steps_per_contact: f64,
    /// Policy steps per well crossing.
    #[arg(long, default_value_t = 100.0)]
    pub steps_per_well: f64,
    /// Sweep one parameter: NAME=LO..HI:N with NAME one of restitution, ha0, bond, k_star, dt,
    /// steps_per_contact (log-spaced when LO, HI > 0 and HI/LO > 10, else linear).
    #[arg(long)]
    pub sweep: Option<String>,
    /// Also write the table as CSV to this file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Let the dashpot see the half-step velocity, as LAMMPS does (default: predicted full step).
    #[arg(long)]
    pub half_step_dashpot: bool,
}

/// `grains effects`.
#[derive(Debug, Args)]
pub struct EffectsArgs {
    /// List every effect (the default action).
    #[arg(long)]
    pub list: bool,
}

/// `grains scene`.
#[derive(Debug, Args)]
pub struct SceneArgs {
    /// Scene file to resolve (default: the embedded default scene).
    pub scene: Option<PathBuf>,
    /// Explain every scene key with its default and range instead.
    #[arg(long)]
    pub explain: bool,
}
