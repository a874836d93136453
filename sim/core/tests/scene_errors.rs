//! Bad scene input is refused before anything is simulated, with file, line, key and range.

use grains_core::scene::Scene;

const BASE: &str = "[domain]\nsolid_fraction = 0.1\n[particles]\ncount = 50\ndiameter = 1.0\ndensity = 1.0\n\
[initial]\ntemperature = 1.0\n[effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.9\n\
[effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 0.5\nd0_ratio = 100.0\n[time]\nsteps = 10\n";

fn err(text: &str) -> String {
    match Scene::parse("scene.toml", text).and_then(|s| s.build()) {
        Ok(_) => panic!("scene was accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn check(text: &str, wants: &[&str]) {
    let e = err(text);
    println!("{e}");
    for w in wants {
        assert!(e.contains(w), "error '{e}' lacks '{w}'");
    }
}

#[test]
fn the_base_scene_builds() {
    Scene::parse("scene.toml", BASE).unwrap().build().unwrap();
}

#[test]
fn negative_diameter() {
    check(
        &BASE.replace("diameter = 1.0", "diameter = -1.0"),
        &["scene.toml:5:", "particles.diameter", "allowed: > 0"],
    );
}

#[test]
fn fraction_above_random_placement() {
    check(
        &BASE.replace("solid_fraction = 0.1", "solid_fraction = 0.5"),
        &[
            "scene.toml:2:",
            "domain.solid_fraction",
            "allowed: <= 0.350",
        ],
    );
    check(
        &BASE.replace("solid_fraction = 0.1", "solid_fraction = 0.9"),
        &["domain.solid_fraction", "(0, 0.74)"],
    );
}

#[test]
fn restitution_out_of_range() {
    check(
        &BASE.replace("restitution = 0.9", "restitution = 1.2"),
        &[
            "scene.toml:12:",
            "effects.contact.restitution",
            "0 <= restitution <= 1",
        ],
    );
}

#[test]
fn well_cutoff_shorter_than_d0() {
    check(
        &BASE.replace("d0_ratio = 100.0", "d0_ratio = 100.0\ncutoff = 0.5"),
        &["scene.toml:17:", "effects.cohesion.cutoff", "cutoff > 1"],
    );
}

#[test]
fn time_step_with_fewer_than_ten_steps_per_contact() {
    check(
        &BASE.replace("steps = 10", "steps = 10\ndt = 1e-3"),
        &["time.dt", "at least 10 are needed"],
    );
}

#[test]
fn explicit_dt_above_policy_warns() {
    let b = Scene::parse(
        "scene.toml",
        &BASE.replace("steps = 10", "steps = 10\ndt = 1.4e-4"),
    )
    .unwrap()
    .build()
    .unwrap();
    println!("{:?}", b.table.warnings);
    assert!(b
        .table
        .warnings
        .iter()
        .any(|w| w.contains("exceeds the policy value")));
}

#[test]
fn unknown_effect_names() {
    check(
        &BASE.replace("model = \"lsd\"", "model = \"hertzz\""),
        &[
            "scene.toml:10:",
            "unknown normal law 'hertzz'",
            "known: lsd, hertz, kk",
        ],
    );
    check(
        &BASE.replace("[effects.cohesion]", "[effects.lubrication]"),
        &["unknown effect section 'lubrication'"],
    );
    check(
        &BASE.replace("restitution = 0.9", "restitution = 0.9\nstifness = 2"),
        &["effects.contact", "unknown field `stifness`"],
    );
}

#[test]
fn unknown_top_level_key_has_its_line() {
    check(
        &format!("{BASE}colour = 3\n"),
        &["scene.toml:", "unknown field `colour`"],
    );
}

/// BASE without cohesion, with a fluid (`extra` appended to its table).
fn fluid_scene(extra: &str) -> String {
    let i = BASE.find("[effects.cohesion]").expect("base has cohesion");
    let j = BASE.find("[time]").expect("base has time");
    format!(
        "{}[effects.fluid]\nmodel = \"spectral\"\n{extra}\n{}",
        &BASE[..i],
        &BASE[j..]
    )
}

#[test]
fn fluid_keys_out_of_range_are_named() {
    let ok = "cells = 8\ndensity_ratio = 1000.0\nre_t = 3.0\n";
    Scene::parse("scene.toml", &fluid_scene(ok))
        .unwrap()
        .build()
        .unwrap();
    check(
        &fluid_scene(&ok.replace("cells = 8", "cells = 12")),
        &["effects.fluid.cells", "a power of two in [8, 256]"],
    );
    check(
        &fluid_scene(&format!("{ok}density = 1.2\n")),
        &["effects.fluid", "exactly one of density or density_ratio"],
    );
    check(
        &fluid_scene(&ok.replace("re_t = 3.0", "re_t = 3.0\nviscosity = 0.1")),
        &["effects.fluid", "exactly one of viscosity, re_t"],
    );
    // Spheres as large as a cell cannot have the steady undisturbed-velocity correction; the
    // unsteady one is offered, and it builds.
    check(
        &fluid_scene(&format!("{ok}correction = true\n")),
        &["effects.fluid.correction", "c M < 0.5", "\"unsteady\""],
    );
    Scene::parse(
        "scene.toml",
        &fluid_scene(&format!("{ok}correction = \"unsteady\"\n")),
    )
    .unwrap()
    .build()
    .unwrap();
    check(
        &fluid_scene(&format!("{ok}correction = 3\n")),
        &[
            "effects.fluid.correction",
            "3 is out of range",
            "\"unsteady\"",
        ],
    );
    // 128³ keeps 85³/2 modes per particle (14.7 MB): 600 particles hold more than the
    // correction may.
    check(
        &fluid_scene(&format!(
            "{}correction = \"unsteady\"\n",
            ok.replace("cells = 8", "cells = 128")
        ))
        .replace("count = 50", "count = 600"),
        &["effects.fluid.correction", "GiB", "allowed: at most 8 GiB"],
    );
    check(
        &fluid_scene(&format!("{ok}correction = \"transient\"\n")),
        &[
            "effects.fluid.correction",
            "\"transient\" is out of range",
            "\"steady\", \"unsteady\", \"off\"",
        ],
    );
    check(
        &fluid_scene(ok).replace("model = \"spectral\"", "model = \"lbm\""),
        &["unknown fluid model 'lbm'"],
    );
    check(
        &fluid_scene(&format!("{ok}drive_axis = \"w\"\ndrive_re = 30.0\n")),
        &["effects.fluid.drive_axis", "allowed: x, y, z"],
    );
    // A drive holds the mean slip through the fluid's reaction; a one-way fluid has none.
    check(
        &fluid_scene(&format!("{ok}drive_re = 30.0\ntwo_way = false\n")),
        &[
            "effects.fluid.two_way",
            "allowed: two_way = true with drive_re",
        ],
    );
    for c in ["true", "\"unsteady\""] {
        check(
            &fluid_scene(&format!("{ok}two_way = false\ncorrection = {c}\n")),
            &["effects.fluid.correction", "with two_way = false"],
        );
    }
}
