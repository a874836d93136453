//! Hard case (issue: accuracy and hard cases): the contact part of the stress a sheared run
//! publishes equals an independent recomputation from the contact list recorded in the same
//! frames, σ_ab = (1/V) Σ_pairs r_a F_b with r = x_i − x_j at the frame's Lees-Edwards images,
//! for the normal and the tangential parts; the per-particle virial of the `stress` analyzer
//! adds up to the same; and the per-kind particle forces are the sums of the pair forces
//! (Newton's third law pair by pair).

use grains_core::domain::PeriodicBox;
use grains_core::Vec3;
use grains_stream::recorded::read_mcap;
use grains_stream::schema::{particles, run_start};

mod common;

use common::run_recorded;

const SCENE: &str = "name = \"cl\"\nkind = \"shear\"\nseed = 2\n[domain]\nsolid_fraction = 0.55\n[particles]\ncount = 500\ndiameter = 1.0\ndensity = 1.0\n\
[initial]\nplacement = \"fcc\"\ntemperature = 0.01\n[effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.9\n\
[effects.cohesion]\nmodel = \"vdw_well\"\nwell = \"offset\"\nha0 = 1.0\nd0_ratio = 100.0\ncutoff = 10.0\n\
[effects.friction]\nmodel = \"tangential_spring\"\nmu = 0.5\n[shear]\nrate = 1.0\nstrain = 1.5\n[output]\nevery = 2000\nforces = true\n";

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

#[test]
fn contact_stress_equals_the_recomputation_from_the_recorded_contact_list() {
    let d = std::env::temp_dir().join(format!("grains-cl-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let scene = d.join("cl.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let run = format!("cl-{}", std::process::id());
    run_recorded(&scene, &run, &[], &d);
    let msgs = read_mcap(&d.join(&run).join("run.mcap")).unwrap();
    let start = msgs
        .iter()
        .find(|m| m.header.stream == "run/start")
        .map(|m| run_start::decode(&run, &m.batch).unwrap())
        .unwrap();
    let rate = start
        .params
        .iter()
        .find(|p| p.name == "gamma_dot")
        .unwrap()
        .value;
    let mut frames = 0;
    let mut worst = 0.0f64;
    for m in msgs.iter().filter(|m| m.header.stream == "frame/particles") {
        let f = particles::decode(&m.batch).unwrap();
        let (pairs, stress, kinds) = (
            f.pairs.as_ref().expect("contact list"),
            f.stress.as_ref().expect("stress"),
            f.forces.as_ref().expect("forces"),
        );
        let mut dom = PeriodicBox::sheared(Vec3::from(start.box_l), rate).unwrap();
        dom.set_time(m.header.time);
        let inv_v = 1.0 / dom.volume();
        let (mut sn, mut st) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
        let mut sum = vec![[Vec3::zeros(); 3]; f.pos.len()];
        for p in pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            let r = dom.min_image(f.pos[i] - f.pos[j]);
            for a in 0..3 {
                for b in 0..3 {
                    sn[a][b] += inv_v * r[a] * p.normal[b];
                    st[a][b] += inv_v * r[a] * p.tangential[b];
                }
            }
            for (k, fk) in [p.normal, p.cohesion, p.tangential].into_iter().enumerate() {
                sum[i][k] += fk;
                sum[j][k] -= fk;
            }
        }
        let scale = stress
            .stress
            .normal
            .iter()
            .flatten()
            .fold(0.0f64, |a, v| a.max(v.abs()));
        for a in 0..3 {
            for b in 0..3 {
                worst = worst.max(rel(sn[a][b], stress.stress.normal[a][b], scale));
                worst = worst.max(rel(st[a][b], stress.stress.tangential[a][b], scale));
            }
        }
        let fscale = kinds.contact.iter().fold(0.0f64, |a, v| a.max(v.norm()));
        for (i, s) in sum.iter().enumerate() {
            for (k, published) in [&kinds.contact, &kinds.cohesion, &kinds.friction]
                .into_iter()
                .enumerate()
            {
                assert!(
                    (s[k] - published[i]).norm() <= 1e-9 * fscale,
                    "particle {i} kind {k}"
                );
            }
        }
        // The per-particle virial (stress/atom) adds up to V × the published pair stress.
        let atoms = grains_analyzers::analyzers::stress::per_particle_virial(&f.pos, pairs, &dom);
        let vol = dom.volume();
        for (kind, published) in [&stress.stress.normal, &stress.stress.tangential]
            .into_iter()
            .enumerate()
        {
            for (c, (a, b)) in [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]
                .into_iter()
                .enumerate()
            {
                let sum: f64 = atoms[kind].iter().map(|v| v[c]).sum();
                worst = worst.max(rel(sum / vol, published[a][b], scale));
            }
        }
        frames += 1;
    }
    println!("{frames} frames: contact stress vs the recorded list, worst {worst:e} of its scale");
    assert!(frames >= 5);
    assert!(
        worst < 1e-12,
        "contact stress differs from the recomputation by {worst:e}"
    );
}
