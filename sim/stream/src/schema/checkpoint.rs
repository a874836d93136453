//! `checkpoint`: the full state, enough to resume bit-identically: every particle (id, species,
//! radius, mass, position, velocity, angular velocity, and the force and torque of the last
//! evaluation, which velocity Verlet carries into the next step) and every contact's history.
//! One table: `row = 0` rows are particles, `row = 1` rows are contacts (`id`, `id_j`,
//! `hist_*`), and in a gas-solid run `row = 2` rows are the fluid's grid cells (the fluid's
//! columns and metadata are in `checkpoint_fluid.rs`). The scene text, step and time are in the
//! metadata.

use super::checkpoint_fluid;
use super::{arr_f64, batch, f64_field, f64s, meta, u32s, u64s, u8s, SchemaError};
use arrow::array::{ArrayRef, RecordBatch, UInt32Array, UInt64Array, UInt8Array};
use arrow::datatypes::{DataType, Field};
use grains_core::fluid::effect::FluidState;
use grains_core::step::PairHistory;
use grains_core::{Particles, Vec3};
use std::collections::HashMap;
use std::sync::Arc;

const T: &str = "checkpoint";

/// A full state.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// Scene TOML of the run.
    pub scene: String,
    /// Run id of the run that wrote it.
    pub run_id: String,
    /// Step.
    pub step: u64,
    /// Simulation time [s].
    pub time: f64,
    /// Particles.
    pub particles: Particles,
    /// Forces of the last evaluation [N].
    pub force: Vec<Vec3>,
    /// Torques of the last evaluation [N m].
    pub torque: Vec<Vec3>,
    /// Contact histories.
    pub history: Vec<PairHistory>,
    /// The fluid effect's state (gas-solid runs).
    pub fluid: Option<FluidState>,
}

/// Encodes a checkpoint. It takes the checkpoint so that, with the unsteady correction, every
/// particle's own disturbance of the fluid (the largest array, 329 MB in hcgsf) moves into its
/// column without a copy; the particle arrays are reused as the start of theirs.
pub fn encode(mut c: Checkpoint) -> Result<RecordBatch, SchemaError> {
    let p = &mut c.particles;
    let (n, h) = (p.len(), c.history.len());
    let cells = c.fluid.as_ref().map_or(0, |f| f.spectrum[0].len());
    let tail = h + cells;
    let pad = |v: Vec<f64>| -> Vec<f64> {
        v.into_iter()
            .chain(std::iter::repeat_n(0.0, tail))
            .collect()
    };
    let vcols = |name: &str, v: &[Vec3], out: &mut Vec<(Field, ArrayRef)>| {
        for (k, ax) in ["x", "y", "z"].into_iter().enumerate() {
            out.push((
                f64_field(&format!("{name}_{ax}")),
                arr_f64(pad(v.iter().map(|x| x[k]).collect())),
            ));
        }
    };
    let mut rows = vec![0u8; n];
    rows.extend(std::iter::repeat_n(1u8, h));
    rows.extend(std::iter::repeat_n(2u8, cells));
    let mut id = std::mem::take(&mut p.id);
    id.extend(c.history.iter().map(|e| e.id_i));
    id.extend(std::iter::repeat_n(0, cells));
    let mut id_j = vec![0u64; n];
    id_j.extend(c.history.iter().map(|e| e.id_j));
    id_j.extend(std::iter::repeat_n(0, cells));
    let mut species = std::mem::take(&mut p.species);
    species.extend(std::iter::repeat_n(0, tail));
    let mut touching = vec![0u8; n];
    touching.extend(c.history.iter().map(|e| e.touching as u8));
    touching.extend(std::iter::repeat_n(0, cells));
    let mut cols: Vec<(Field, ArrayRef)> = vec![
        (
            Field::new("row", DataType::UInt8, false),
            Arc::new(UInt8Array::from(rows)),
        ),
        (
            Field::new("id", DataType::UInt64, false),
            Arc::new(UInt64Array::from(id)),
        ),
        (
            Field::new("id_j", DataType::UInt64, false),
            Arc::new(UInt64Array::from(id_j)),
        ),
        (
            Field::new("species", DataType::UInt32, false),
            Arc::new(UInt32Array::from(species)),
        ),
        (
            Field::new("touching", DataType::UInt8, false),
            Arc::new(UInt8Array::from(touching)),
        ),
        (
            f64_field("radius"),
            arr_f64(pad(std::mem::take(&mut p.radius))),
        ),
        (f64_field("mass"), arr_f64(pad(std::mem::take(&mut p.mass)))),
    ];
    vcols("pos", &p.pos, &mut cols);
    vcols("vel", &p.vel, &mut cols);
    vcols("omega", &p.omega, &mut cols);
    vcols("force", &c.force, &mut cols);
    vcols("torque", &c.torque, &mut cols);
    for (k, ax) in ["x", "y", "z"].into_iter().enumerate() {
        let v: Vec<f64> = std::iter::repeat_n(0.0, n)
            .chain(c.history.iter().map(|e| e.history[k]))
            .chain(std::iter::repeat_n(0.0, cells))
            .collect();
        cols.push((f64_field(&format!("hist_{ax}")), arr_f64(v)));
    }
    let mut m = HashMap::new();
    if let Some(f) = c.fluid.take() {
        checkpoint_fluid::encode(f, n, h, &mut cols, &mut m);
    }
    m.insert("grains.scene".into(), c.scene.clone());
    m.insert("grains.source_run".into(), c.run_id.clone());
    m.insert("grains.step".into(), c.step.to_string());
    m.insert("grains.time".into(), format!("{:?}", c.time));
    batch(T, cols, m)
}

/// Decodes a checkpoint.
pub fn decode(b: &RecordBatch) -> Result<Checkpoint, SchemaError> {
    let bad = |k: &str| SchemaError {
        topic: T,
        message: format!("metadata '{k}' malformed"),
    };
    let rows = u8s(b, T, "row")?;
    let (id, id_j, species, touching) = (
        u64s(b, T, "id")?,
        u64s(b, T, "id_j")?,
        u32s(b, T, "species")?,
        u8s(b, T, "touching")?,
    );
    let (radius, mass) = (f64s(b, T, "radius")?, f64s(b, T, "mass")?);
    let v = |name: &str| -> Result<Vec<Vec3>, SchemaError> {
        let (x, y, z) = (
            f64s(b, T, &format!("{name}_x"))?,
            f64s(b, T, &format!("{name}_y"))?,
            f64s(b, T, &format!("{name}_z"))?,
        );
        Ok((0..x.len()).map(|k| Vec3::new(x[k], y[k], z[k])).collect())
    };
    let (pos, vel, omega, force, torque, hist) = (
        v("pos")?,
        v("vel")?,
        v("omega")?,
        v("force")?,
        v("torque")?,
        v("hist")?,
    );
    let mut p = Particles::with_capacity(rows.len());
    let (mut f, mut t, mut history) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..rows.len() {
        if rows[k] == 2 {
            continue;
        } else if rows[k] == 0 {
            p.push(id[k], species[k], pos[k], radius[k], mass[k]);
            let last = p.len() - 1;
            p.vel[last] = vel[k];
            p.omega[last] = omega[k];
            f.push(force[k]);
            t.push(torque[k]);
        } else {
            history.push(PairHistory {
                id_i: id[k],
                id_j: id_j[k],
                touching: touching[k] == 1,
                history: [hist[k].x, hist[k].y, hist[k].z],
            });
        }
    }
    Ok(Checkpoint {
        scene: meta(b, T, "grains.scene")?.to_string(),
        run_id: meta(b, T, "grains.source_run")?.to_string(),
        step: meta(b, T, "grains.step")?
            .parse()
            .map_err(|_| bad("grains.step"))?,
        time: meta(b, T, "grains.time")?
            .parse()
            .map_err(|_| bad("grains.time"))?,
        fluid: checkpoint_fluid::decode(b, &rows)?,
        particles: p,
        force: f,
        torque: t,
        history,
    })
}
