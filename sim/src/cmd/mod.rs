//! One file per subcommand; each exposes `exec(args) -> anyhow::Result<ExitCode>`.

pub mod analyzed;
pub mod bench;
pub mod children;
pub mod collide;
pub mod echo;
pub mod effects;
pub mod resume;
pub mod run;
pub mod scene;
pub mod study;
pub mod sweep;
pub mod sweep_table;
pub mod topics;
pub mod validate;
pub mod validate_gas_solid;

use grains_core::scene::Scene;
use std::path::Path;

/// The scene `grains run` uses without arguments.
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/cooling-small.toml");
/// Its name in messages.
pub const DEFAULT_SCENE_PATH: &str = "sim/scenes/cooling-small.toml (embedded)";

/// Loads the given scene, or the embedded default.
pub fn load_scene(path: Option<&Path>) -> Result<Scene, grains_core::scene::SceneError> {
    match path {
        // A name that is not a file but an embedded scene (`grains run cooling-md-eps0.7-small`).
        Some(p) if !p.exists() => match crate::scenes::embedded(&p.to_string_lossy()) {
            Some(text) => {
                Scene::parse(&format!("sim/scenes/{}.toml (embedded)", p.display()), text)
            }
            None => Err(grains_core::scene::SceneError::Io {
                file: p.display().to_string(),
                message: format!(
                    "no such file, and no embedded scene of that name (embedded: {})",
                    crate::scenes::names()
                ),
            }),
        },
        Some(p) => Scene::load(p),
        None => Scene::parse(DEFAULT_SCENE_PATH, DEFAULT_SCENE),
    }
}

/// True when progress bars may be drawn (a terminal, and not under CI).
pub fn interactive() -> bool {
    use std::io::IsTerminal;
    std::env::var_os("CI").is_none() && std::io::stderr().is_terminal()
}
