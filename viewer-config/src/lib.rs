//! grains-viewer: the bridge that logs a run to Rerun and the blueprints for each scene kind.
//! It may depend on grains-stream and rerun.
//!
//! Not built yet: the viewer issue fills it.
