//! Command-line interface of `grains`. Field docs are the `--help` text.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// grains: soft-sphere DEM of cohesive granular and gas-solid flows.
#[derive(Debug, Parser)]
#[command(name = "grains", version, about, long_about = None)]
pub struct Cli {
    /// Worker threads for the pair loop (default: all cores). Results are bit-identical for
    /// every thread count.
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
    /// The tracing filter level these flags ask for.
    pub fn level(&self) -> &'static str {
        match (self.quiet, self.verbose) {
            (true, _) => "warn",
            (false, 0) => "info",
            (false, 1) => "debug",
            _ => "trace",
        }
    }
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scene (default: the embedded cooling-gas scene) and print its energy history.
    Run(RunArgs),
    /// Simulate head-on binary collisions and compare with the exact solutions (ch2 §5).
    Collide(CollideArgs),
    /// List the effects grains knows, with their keys and physics-note sections.
    Effects(EffectsArgs),
    /// Resolve a scene and print its parameter table, or explain the scene keys.
    Scene(SceneArgs),
}

/// `grains run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scene file (TOML). Without it, the embedded default scene `sim/scenes/cooling-small.toml`.
    pub scene: Option<PathBuf>,
    /// Override the number of steps of the scene.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Print the total energy every this many steps (default: the scene's output cadence).
    #[arg(long)]
    pub every: Option<u64>,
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
