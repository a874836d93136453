//! Scene files: TOML (serde, unknown keys rejected) with domain, particles, initial condition,
//! reference speeds, effects, time step, run length, guard and outputs.
//!
//! Inputs may be dimensional or the dimensionless groups of ch2 §3 (ε, Ha0, Bo*, k*, l_ref/d0);
//! [`Scene::build`] resolves both ways once and returns the world, the stepper and the resolved
//! table (Π, µ_T, Bo*, k*, t_c, Δt, steps per contact, steps per well crossing) that `grains run`
//! prints and publishes in `run/start`. Errors name the file, line, key and allowed range.

pub mod bench;
mod build;
mod error;
mod file;
mod fluid;
mod groups;
mod shear_rows;

pub use build::{Built, ResolvedTable};
pub use error::SceneError;
pub use file::{
    DomainSpec, GuardSpec, InitialSpec, OutputSpec, ParticlesSpec, ReferenceSpec, SceneFile,
    ShearSpec, SpeciesSpec, TimeSpec,
};
pub use groups::Groups;

/// A parsed scene with its source text, ready to build.
#[derive(Debug, Clone)]
pub struct Scene {
    /// File the scene came from (for error messages).
    pub path: String,
    /// The TOML text, verbatim (published in `run/start`).
    pub text: String,
    /// The parsed contents.
    pub file: SceneFile,
}

impl Scene {
    /// Parses scene text; `path` names it in errors.
    pub fn parse(path: &str, text: &str) -> Result<Self, SceneError> {
        let file: SceneFile =
            toml::from_str(text).map_err(|e| SceneError::from_toml(path, text, &e))?;
        Ok(Self {
            path: path.to_string(),
            text: text.to_string(),
            file,
        })
    }

    /// Reads and parses a scene file.
    pub fn load(path: &std::path::Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Io {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::parse(&path.display().to_string(), &text)
    }
}
