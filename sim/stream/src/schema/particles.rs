//! `frame/particles`: one row per particle: id, species, radius, position, velocity, angular
//! velocity, and (when asked for) the force on it split by effect kind and the contact list with
//! pair forces ([`super::frame_pairs`]); the step's stress and energy counters travel in the
//! metadata ([`super::frame_stress`]).

use super::frame_hydro::FrameHydro;
use super::frame_stress::FrameStress;
use super::{arr_f64, batch, f64_field, f64s, u32s, u64s, SchemaError};
use arrow::array::{ArrayRef, RecordBatch, UInt32Array, UInt64Array};
use arrow::datatypes::{DataType, Field};
use grains_core::step::{KindForces, PairForce};
use grains_core::{Particles, Vec3};
use std::collections::HashMap;
use std::sync::Arc;

const T: &str = "frame/particles";

/// Vector columns, as `<name>_x`, `<name>_y`, `<name>_z`.
fn vec_cols(name: &str, v: &[Vec3], out: &mut Vec<(Field, ArrayRef)>) {
    for (k, ax) in ["x", "y", "z"].into_iter().enumerate() {
        out.push((
            f64_field(&format!("{name}_{ax}")),
            arr_f64(v.iter().map(|p| p[k]).collect()),
        ));
    }
}

fn read_vec(b: &RecordBatch, name: &str) -> Result<Vec<Vec3>, SchemaError> {
    let (x, y, z) = (
        f64s(b, T, &format!("{name}_x"))?,
        f64s(b, T, &format!("{name}_y"))?,
        f64s(b, T, &format!("{name}_z"))?,
    );
    Ok((0..x.len()).map(|k| Vec3::new(x[k], y[k], z[k])).collect())
}

/// The frame of `p`; `forces` adds `f_contact_*`, `f_cohesion_*`, `f_friction_*`, `f_body_*`,
/// `f_hydro_*`.
pub fn encode(p: &Particles, forces: Option<&KindForces>) -> Result<RecordBatch, SchemaError> {
    encode_with(p, forces, None, None, None)
}

/// [`encode`] with the contact list, and the step's stress and energies and the fluid's state
/// in the metadata.
pub fn encode_with(
    p: &Particles,
    forces: Option<&KindForces>,
    pairs: Option<&[PairForce]>,
    stress: Option<&FrameStress>,
    hydro: Option<&FrameHydro>,
) -> Result<RecordBatch, SchemaError> {
    let mut cols: Vec<(Field, ArrayRef)> = vec![
        (
            Field::new("id", DataType::UInt64, false),
            Arc::new(UInt64Array::from(p.id.clone())),
        ),
        (
            Field::new("species", DataType::UInt32, false),
            Arc::new(UInt32Array::from(p.species.clone())),
        ),
        (f64_field("radius"), arr_f64(p.radius.clone())),
    ];
    vec_cols("pos", &p.pos, &mut cols);
    vec_cols("vel", &p.vel, &mut cols);
    vec_cols("omega", &p.omega, &mut cols);
    if let Some(f) = forces {
        vec_cols("f_contact", &f.contact, &mut cols);
        vec_cols("f_cohesion", &f.cohesion, &mut cols);
        vec_cols("f_friction", &f.friction, &mut cols);
        vec_cols("f_body", &f.body, &mut cols);
        vec_cols("f_hydro", &f.hydro, &mut cols);
    }
    if let Some(pairs) = pairs {
        super::frame_pairs::encode(p.len(), pairs, &mut cols);
    }
    let mut meta = HashMap::new();
    if let Some(s) = stress {
        s.to_metadata(&mut meta);
    }
    if let Some(h) = hydro {
        h.to_metadata(&mut meta);
    }
    batch(T, cols, meta)
}

/// A decoded particle frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Stable ids.
    pub id: Vec<u64>,
    /// Species.
    pub species: Vec<u32>,
    /// Radii [m].
    pub radius: Vec<f64>,
    /// Positions [m].
    pub pos: Vec<Vec3>,
    /// Velocities [m/s].
    pub vel: Vec<Vec3>,
    /// Angular velocities [rad/s].
    pub omega: Vec<Vec3>,
    /// Per-kind forces, when the frame carries them.
    pub forces: Option<KindForces>,
    /// The contact list with pair forces (sorted by i, then j), when the frame carries it.
    pub pairs: Option<Vec<PairForce>>,
    /// The step's stress and energies, when the scene publishes them.
    pub stress: Option<FrameStress>,
    /// The fluid's state and energy exchanges, in gas-solid runs.
    pub hydro: Option<FrameHydro>,
}

/// Reads a frame back.
pub fn decode(b: &RecordBatch) -> Result<Frame, SchemaError> {
    let forces = if b.column_by_name("f_contact_x").is_some() {
        Some(KindForces {
            contact: read_vec(b, "f_contact")?,
            cohesion: read_vec(b, "f_cohesion")?,
            friction: read_vec(b, "f_friction")?,
            body: read_vec(b, "f_body")?,
            // Recordings made before the fluid effect carry no hydrodynamic column.
            hydro: if b.column_by_name("f_hydro_x").is_some() {
                read_vec(b, "f_hydro")?
            } else {
                vec![Vec3::zeros(); b.num_rows()]
            },
        })
    } else {
        None
    };
    Ok(Frame {
        id: u64s(b, T, "id")?,
        species: u32s(b, T, "species")?,
        radius: f64s(b, T, "radius")?,
        pos: read_vec(b, "pos")?,
        vel: read_vec(b, "vel")?,
        omega: read_vec(b, "omega")?,
        forces,
        pairs: super::frame_pairs::decode(b)?,
        stress: FrameStress::from_metadata(b.schema().metadata())?,
        hydro: FrameHydro::from_metadata(b.schema().metadata())?,
    })
}

impl Frame {
    /// The frame a run would publish of `p`, with the optional per-kind forces and contact list
    /// (in-process analysis, benchmarks and tests).
    pub fn of(p: &Particles, forces: Option<KindForces>, pairs: Option<Vec<PairForce>>) -> Self {
        Self {
            id: p.id.clone(),
            species: p.species.clone(),
            radius: p.radius.clone(),
            pos: p.pos.clone(),
            vel: p.vel.clone(),
            omega: p.omega.clone(),
            forces,
            pairs,
            stress: None,
            hydro: None,
        }
    }

    /// Granular temperature of the frame, Σ|v − ū|²/(3N) (equal masses), for quick checks.
    pub fn temperature(&self) -> f64 {
        grains_core::state::equal_mass_temperature(&self.vel)
    }
}
