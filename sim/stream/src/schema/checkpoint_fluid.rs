//! The fluid's part of a `checkpoint` (gas-solid runs): the grid cells are `row = 2` rows
//! carrying the spectral velocity (`fluid_re_*`, `fluid_im_*`) and the local solid fraction of
//! the last fluid step (`fluid_phi`); the particle rows carry the drag impulse owed to the fluid
//! since that step (`fluid_impulse_*`); the metadata hold the sub-step clock, the drive's
//! integrated acceleration and the energy counters, as exact decimal (shortest round-trip)
//! text. With the unsteady undisturbed-velocity correction the particle rows also carry each
//! particle's own disturbance of the fluid as a list (`fluid_self`: re, im of x, y, z per mode,
//! then the velocity it sees). Everything is stored bit for bit, so a resumed run continues
//! exactly.

use super::{arr_f64, f64_field, f64s, meta, SchemaError};
use arrow::array::{Array, ArrayRef, Float64Array, LargeListArray, RecordBatch};
use arrow::buffer::OffsetBuffer;
use arrow::datatypes::{DataType, Field};
use grains_core::fluid::effect::{FluidCounters, FluidState};
use grains_core::fluid::fft::C64;
use grains_core::Vec3;
use std::collections::HashMap;
use std::sync::Arc;

const T: &str = "checkpoint";
const AXES: [&str; 3] = ["x", "y", "z"];

/// Appends the fluid's columns (rows: `n` particles, `h` contacts, then the cells) and metadata.
pub(crate) fn encode(
    f: FluidState,
    n: usize,
    h: usize,
    cols: &mut Vec<(Field, ArrayRef)>,
    m: &mut HashMap<String, String>,
) {
    let cells = f.spectrum[0].len();
    let on_cells = |v: &mut dyn Iterator<Item = f64>| -> ArrayRef {
        arr_f64(std::iter::repeat_n(0.0, n + h).chain(v).collect())
    };
    for (a, ax) in AXES.into_iter().enumerate() {
        let imp: Vec<f64> = f
            .impulse
            .iter()
            .map(|j| j[a])
            .chain(std::iter::repeat_n(0.0, h + cells))
            .collect();
        cols.push((f64_field(&format!("fluid_impulse_{ax}")), arr_f64(imp)));
        let spec = &f.spectrum[a];
        cols.push((
            f64_field(&format!("fluid_re_{ax}")),
            on_cells(&mut spec.iter().map(|c| c.re)),
        ));
        cols.push((
            f64_field(&format!("fluid_im_{ax}")),
            on_cells(&mut spec.iter().map(|c| c.im)),
        ));
    }
    if !f.own.is_empty() {
        // One list per row: the particle rows hold their share, the others none.
        let stride = f.own.len() / n.max(1);
        let lens = (0..n + h + cells).map(|r| if r < n { stride } else { 0 });
        let item = Arc::new(Field::new("item", DataType::Float64, false));
        let list = LargeListArray::new(
            item.clone(),
            OffsetBuffer::from_lengths(lens),
            Arc::new(Float64Array::from(f.own)),
            None,
        );
        cols.push((
            Field::new("fluid_self", DataType::LargeList(item), false),
            Arc::new(list),
        ));
    }
    let local = !f.phi.is_empty();
    cols.push((
        f64_field("fluid_phi"),
        on_cells(&mut (0..cells).map(|k| if local { f.phi[k] } else { 0.0 })),
    ));
    let c = &f.counters;
    let put = |m: &mut HashMap<String, String>, k: &str, v: String| {
        m.insert(format!("grains.fluid.{k}"), v);
    };
    put(m, "local_fraction", local.to_string());
    put(m, "since", f.since.to_string());
    put(m, "elapsed", format!("{:?}", f.elapsed));
    for (a, ax) in AXES.into_iter().enumerate() {
        put(
            m,
            &format!("drive_impulse_{ax}"),
            format!("{:?}", f.drive_impulse[a]),
        );
    }
    for (k, v) in [
        ("drag_on_particles", c.drag_on_particles),
        ("drag_on_fluid", c.drag_on_fluid),
        ("viscous", c.viscous),
        ("drive_on_particles", c.drive_on_particles),
        ("drive_on_fluid", c.drive_on_fluid),
    ] {
        put(m, k, format!("{v:?}"));
    }
    put(m, "fluid_steps", c.fluid_steps.to_string());
}

/// The fluid state of a checkpoint whose rows are `rows` (None when it has no fluid columns).
pub(crate) fn decode(b: &RecordBatch, rows: &[u8]) -> Result<Option<FluidState>, SchemaError> {
    if b.column_by_name("fluid_re_x").is_none() {
        return Ok(None);
    }
    let num = |k: &str| -> Result<f64, SchemaError> {
        let key = format!("grains.fluid.{k}");
        meta(b, T, &key)?.parse().map_err(|_| SchemaError {
            topic: T,
            message: format!("metadata '{key}' is not a number"),
        })
    };
    let pick = |name: &str, row: u8| -> Result<Vec<f64>, SchemaError> {
        let v = f64s(b, T, name)?;
        Ok(v.into_iter()
            .zip(rows)
            .filter(|(_, r)| **r == row)
            .map(|(x, _)| x)
            .collect())
    };
    let mut spectrum: [Vec<C64>; 3] = Default::default();
    let mut impulse_axes: [Vec<f64>; 3] = Default::default();
    for (a, ax) in AXES.into_iter().enumerate() {
        let (re, im) = (
            pick(&format!("fluid_re_{ax}"), 2)?,
            pick(&format!("fluid_im_{ax}"), 2)?,
        );
        spectrum[a] = re
            .into_iter()
            .zip(im)
            .map(|(r, i)| C64::new(r, i))
            .collect();
        impulse_axes[a] = pick(&format!("fluid_impulse_{ax}"), 0)?;
    }
    let impulse = (0..impulse_axes[0].len())
        .map(|k| Vec3::new(impulse_axes[0][k], impulse_axes[1][k], impulse_axes[2][k]))
        .collect();
    let own = match b.column_by_name("fluid_self") {
        None => Vec::new(),
        Some(c) => {
            let list = c
                .as_any()
                .downcast_ref::<LargeListArray>()
                .ok_or_else(|| SchemaError {
                    topic: T,
                    message: "column 'fluid_self' is not a list of f64".to_string(),
                })?;
            let values = list
                .values()
                .as_any()
                .downcast_ref::<Float64Array>()
                .ok_or_else(|| SchemaError {
                    topic: T,
                    message: "column 'fluid_self' does not hold f64".to_string(),
                })?;
            let offsets = list.value_offsets();
            let (start, end) = (offsets[0] as usize, offsets[list.len()] as usize);
            values.values()[start..end].to_vec()
        }
    };
    let local = meta(b, T, "grains.fluid.local_fraction")? == "true";
    let phi = if local {
        pick("fluid_phi", 2)?
    } else {
        Vec::new()
    };
    Ok(Some(FluidState {
        spectrum,
        phi,
        impulse,
        drive_impulse: Vec3::new(
            num("drive_impulse_x")?,
            num("drive_impulse_y")?,
            num("drive_impulse_z")?,
        ),
        since: num("since")? as u64,
        elapsed: num("elapsed")?,
        counters: FluidCounters {
            drag_on_particles: num("drag_on_particles")?,
            drag_on_fluid: num("drag_on_fluid")?,
            viscous: num("viscous")?,
            drive_on_particles: num("drive_on_particles")?,
            drive_on_fluid: num("drive_on_fluid")?,
            fluid_steps: num("fluid_steps")? as u64,
        },
        own,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn own_disturbances_move_into_the_column_without_a_copy() {
        // Two particles, a 1-cell grid, 9 values of own disturbance per particle.
        let own: Vec<f64> = (0..18).map(|k| k as f64 / 7.0).collect();
        let at = own.as_ptr();
        let f = FluidState {
            spectrum: [
                vec![C64::new(0.0, 0.0)],
                vec![C64::new(0.0, 0.0)],
                vec![C64::new(0.0, 0.0)],
            ],
            phi: Vec::new(),
            impulse: vec![Vec3::zeros(); 2],
            drive_impulse: Vec3::zeros(),
            since: 0,
            elapsed: 0.0,
            counters: FluidCounters::default(),
            own,
        };
        let (mut cols, mut m) = (Vec::new(), HashMap::new());
        encode(f, 2, 0, &mut cols, &mut m);
        let (_, col) = cols
            .iter()
            .find(|(field, _)| field.name() == "fluid_self")
            .expect("fluid_self column");
        let list = col.as_any().downcast_ref::<LargeListArray>().unwrap();
        let values = list
            .values()
            .as_any()
            .downcast_ref::<Float64Array>()
            .unwrap();
        assert_eq!(values.len(), 18);
        assert_eq!(values.value(17), 17.0 / 7.0);
        // The column holds the very buffer the state held (a checkpoint of hcgsf carries 329 MB
        // of them).
        assert_eq!(values.values().as_ptr(), at);
    }
}
