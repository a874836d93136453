//! `run/start`: the run description. One row per resolved parameter (name, value, unit, note
//! section); the scene text, seed, code version, box, time step and warnings in the metadata.

use super::{arr_f64, batch, f64s, meta, strings, SchemaError};
use arrow::array::{ArrayRef, RecordBatch, StringArray};
use arrow::datatypes::{DataType, Field};
use std::collections::HashMap;
use std::sync::Arc;

const T: &str = "run/start";

/// One resolved parameter row.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Symbol.
    pub name: String,
    /// Value.
    pub value: f64,
    /// Unit.
    pub unit: String,
    /// Note section.
    pub note: String,
}

impl From<&grains_core::effects::Resolved> for Param {
    fn from(r: &grains_core::effects::Resolved) -> Self {
        Self {
            name: r.name.clone(),
            value: r.value,
            unit: r.unit.into(),
            note: r.note.into(),
        }
    }
}

/// The run description.
#[derive(Debug, Clone, PartialEq)]
pub struct RunStart {
    /// Run id.
    pub run_id: String,
    /// Scene name.
    pub name: String,
    /// Scene kind (cooling, shear, collision, gas-solid).
    pub kind: String,
    /// Scene TOML, verbatim.
    pub scene: String,
    /// Seed.
    pub seed: u64,
    /// grains version.
    pub code_version: String,
    /// Particles.
    pub n_particles: u64,
    /// Box sides [m].
    pub box_l: [f64; 3],
    /// Time step [s].
    pub dt: f64,
    /// What limits the time step.
    pub dt_limited_by: String,
    /// Steps the run will take.
    pub steps: u64,
    /// Steps between frames.
    pub output_every: u64,
    /// Resolved parameters.
    pub params: Vec<Param>,
    /// Validity warnings.
    pub warnings: Vec<String>,
}

impl RunStart {
    /// The run's periodic box: Lees-Edwards at the resolved `gamma_dot` when the run shears, the
    /// plain box otherwise (images at t = 0; `set_time` moves them to a frame's time).
    pub fn domain(
        &self,
    ) -> Result<grains_core::domain::PeriodicBox, grains_core::domain::DomainError> {
        let rate = self
            .params
            .iter()
            .find(|p| p.name == "gamma_dot")
            .map_or(0.0, |p| p.value);
        grains_core::domain::PeriodicBox::sheared(grains_core::Vec3::from(self.box_l), rate)
    }
}

/// Encodes the description.
pub fn encode(r: &RunStart) -> Result<RecordBatch, SchemaError> {
    let mut m = HashMap::new();
    m.insert("grains.name".into(), r.name.clone());
    m.insert("grains.kind".into(), r.kind.clone());
    m.insert("grains.scene".into(), r.scene.clone());
    m.insert("grains.seed".into(), r.seed.to_string());
    m.insert("grains.code_version".into(), r.code_version.clone());
    m.insert("grains.n_particles".into(), r.n_particles.to_string());
    m.insert(
        "grains.box".into(),
        format!("{:?} {:?} {:?}", r.box_l[0], r.box_l[1], r.box_l[2]),
    );
    m.insert("grains.dt".into(), format!("{:?}", r.dt));
    m.insert("grains.dt_limited_by".into(), r.dt_limited_by.clone());
    m.insert("grains.steps".into(), r.steps.to_string());
    m.insert("grains.output_every".into(), r.output_every.to_string());
    m.insert("grains.warnings".into(), r.warnings.join("\n"));
    let s = |f: fn(&Param) -> &str| -> ArrayRef {
        Arc::new(StringArray::from_iter_values(r.params.iter().map(f)))
    };
    let cols: Vec<(Field, ArrayRef)> = vec![
        (Field::new("name", DataType::Utf8, false), s(|p| &p.name)),
        (
            Field::new("value", DataType::Float64, false),
            arr_f64(r.params.iter().map(|p| p.value).collect()),
        ),
        (Field::new("unit", DataType::Utf8, false), s(|p| &p.unit)),
        (Field::new("note", DataType::Utf8, false), s(|p| &p.note)),
    ];
    batch(T, cols, m)
}

/// Decodes the description (the run id comes from the header).
pub fn decode(run_id: &str, b: &RecordBatch) -> Result<RunStart, SchemaError> {
    let bad = |k: &str| SchemaError {
        topic: T,
        message: format!("metadata '{k}' malformed"),
    };
    let num = |k: &str| -> Result<u64, SchemaError> { meta(b, T, k)?.parse().map_err(|_| bad(k)) };
    let bx: Vec<f64> = meta(b, T, "grains.box")?
        .split_whitespace()
        .map(|v| v.parse().map_err(|_| bad("grains.box")))
        .collect::<Result<_, _>>()?;
    if bx.len() != 3 {
        return Err(bad("grains.box"));
    }
    let (names, values, units, notes) = (
        strings(b, T, "name")?,
        f64s(b, T, "value")?,
        strings(b, T, "unit")?,
        strings(b, T, "note")?,
    );
    let warnings = meta(b, T, "grains.warnings")?;
    Ok(RunStart {
        run_id: run_id.to_string(),
        name: meta(b, T, "grains.name")?.to_string(),
        kind: meta(b, T, "grains.kind")?.to_string(),
        scene: meta(b, T, "grains.scene")?.to_string(),
        seed: num("grains.seed")?,
        code_version: meta(b, T, "grains.code_version")?.to_string(),
        n_particles: num("grains.n_particles")?,
        box_l: [bx[0], bx[1], bx[2]],
        dt: meta(b, T, "grains.dt")?
            .parse()
            .map_err(|_| bad("grains.dt"))?,
        dt_limited_by: meta(b, T, "grains.dt_limited_by")?.to_string(),
        steps: num("grains.steps")?,
        output_every: num("grains.output_every")?,
        params: (0..names.len())
            .map(|k| Param {
                name: names[k].clone(),
                value: values[k],
                unit: units[k].clone(),
                note: notes[k].clone(),
            })
            .collect(),
        warnings: if warnings.is_empty() {
            Vec::new()
        } else {
            warnings.lines().map(String::from).collect()
        },
    })
}
