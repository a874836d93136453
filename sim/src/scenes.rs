//! The canonical scene files of `sim/scenes/`, embedded so every command can name them
//! (`grains run cooling-md-eps0.7-small`) without a checkout.

/// (name, TOML text) of every embedded scene.
pub const SCENES: &[(&str, &str)] = &[
    ("hcgsf-small", include_str!("../scenes/hcgsf-small.toml")),
    ("hcgsf", include_str!("../scenes/hcgsf.toml")),
    (
        "hcgsf-eps0.8-small",
        include_str!("../scenes/hcgsf-eps0.8-small.toml"),
    ),
    ("hcgsf-eps0.8", include_str!("../scenes/hcgsf-eps0.8.toml")),
    ("sgsf-small", include_str!("../scenes/sgsf-small.toml")),
    ("sgsf", include_str!("../scenes/sgsf.toml")),
    (
        "sgsf-ratio100",
        include_str!("../scenes/sgsf-ratio100.toml"),
    ),
    (
        "shear-smooth-small",
        include_str!("../scenes/shear-smooth-small.toml"),
    ),
    ("shear-smooth", include_str!("../scenes/shear-smooth.toml")),
    (
        "shear-smooth-stiff",
        include_str!("../scenes/shear-smooth-stiff.toml"),
    ),
    (
        "shear-smooth-stiff-rate",
        include_str!("../scenes/shear-smooth-stiff-rate.toml"),
    ),
    (
        "shear-frictional-stiff",
        include_str!("../scenes/shear-frictional-stiff.toml"),
    ),
    (
        "shear-bagnold",
        include_str!("../scenes/shear-bagnold.toml"),
    ),
    (
        "shear-frictional-small",
        include_str!("../scenes/shear-frictional-small.toml"),
    ),
    (
        "shear-frictional",
        include_str!("../scenes/shear-frictional.toml"),
    ),
    (
        "cooling-small",
        include_str!("../scenes/cooling-small.toml"),
    ),
    (
        "cooling-md-eps0.7-ha2.4-small",
        include_str!("../scenes/cooling-md-eps0.7-ha2.4-small.toml"),
    ),
    (
        "cooling-md-eps0.7-ha2.4",
        include_str!("../scenes/cooling-md-eps0.7-ha2.4.toml"),
    ),
    (
        "cooling-md-eps0.7-ha0.24-small",
        include_str!("../scenes/cooling-md-eps0.7-ha0.24-small.toml"),
    ),
    (
        "cooling-md-eps0.7-ha0.24",
        include_str!("../scenes/cooling-md-eps0.7-ha0.24.toml"),
    ),
    (
        "cooling-md-eps0.7-small",
        include_str!("../scenes/cooling-md-eps0.7-small.toml"),
    ),
    (
        "cooling-md-eps0.7",
        include_str!("../scenes/cooling-md-eps0.7.toml"),
    ),
    (
        "cooling-md-eps0-small",
        include_str!("../scenes/cooling-md-eps0-small.toml"),
    ),
    (
        "cooling-md-eps0",
        include_str!("../scenes/cooling-md-eps0.toml"),
    ),
    (
        "cooling-dilute-eps0.97-ha0.049-small",
        include_str!("../scenes/cooling-dilute-eps0.97-ha0.049-small.toml"),
    ),
    (
        "cooling-dilute-eps0.97-ha0.049",
        include_str!("../scenes/cooling-dilute-eps0.97-ha0.049.toml"),
    ),
    (
        "cooling-dilute-eps0.97-ha0.398-small",
        include_str!("../scenes/cooling-dilute-eps0.97-ha0.398-small.toml"),
    ),
    (
        "cooling-dilute-eps0.97-ha0.398",
        include_str!("../scenes/cooling-dilute-eps0.97-ha0.398.toml"),
    ),
];

/// The embedded scene called `name` (with or without `.toml`).
pub fn embedded(name: &str) -> Option<&'static str> {
    let name = name.trim_end_matches(".toml");
    SCENES.iter().find(|s| s.0 == name).map(|s| s.1)
}

/// Names of the embedded scenes, comma-separated.
pub fn names() -> String {
    SCENES.iter().map(|s| s.0).collect::<Vec<_>>().join(", ")
}
