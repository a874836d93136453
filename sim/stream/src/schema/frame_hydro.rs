//! The fluid's state and energy exchanges of a gas-solid step, carried in the metadata of the
//! `frame/particles` message of the same step (as [`super::frame_stress`] carries the stress),
//! so analyzers of the particles read them without pairing topics; the grid itself travels on
//! `frame/fluid`. Keys `fluid.<name>`, floats in the shortest round-trip form.

use super::SchemaError;
use std::collections::HashMap;

const T: &str = "frame/particles";

/// The fluid of one frame (ch8-9 §3).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrameHydro {
    /// Mean fluid velocity ⟨u⟩ [m/s].
    pub mean_u: [f64; 3],
    /// Fluid kinetic energy ½ρ_f∫|u|² [J].
    pub energy: f64,
    /// Fluid momentum plus the drag impulses it is still owed [kg m/s].
    pub momentum: [f64; 3],
    /// Total drag on the particles ΣF_d [N].
    pub drag: [f64; 3],
    /// The drive's uniform acceleration of the particles [m/s²].
    pub drive: [f64; 3],
    /// Work of the drag on the particles since the start [J].
    pub drag_on_particles: f64,
    /// Work of the drag reaction on the fluid since the start [J].
    pub drag_on_fluid: f64,
    /// Viscous dissipation since the start [J].
    pub viscous: f64,
    /// Work of the drive on the particles since the start [J].
    pub drive_on_particles: f64,
    /// Work of the mean pressure gradient on the fluid since the start [J].
    pub drive_on_fluid: f64,
    /// Fluid steps taken.
    pub fluid_steps: f64,
    /// Potential energy of the particles' pair laws (springs, cohesion) at this state [J], so
    /// the phases' energy budget holds while contacts store energy.
    pub pair_energy: f64,
}

fn scalars(h: &FrameHydro) -> [(&'static str, f64); 8] {
    [
        ("energy", h.energy),
        ("drag_on_particles", h.drag_on_particles),
        ("drag_on_fluid", h.drag_on_fluid),
        ("viscous", h.viscous),
        ("drive_on_particles", h.drive_on_particles),
        ("drive_on_fluid", h.drive_on_fluid),
        ("fluid_steps", h.fluid_steps),
        ("pair_energy", h.pair_energy),
    ]
}

fn vectors(h: &FrameHydro) -> [(&'static str, [f64; 3]); 4] {
    [
        ("mean_u", h.mean_u),
        ("momentum", h.momentum),
        ("drag", h.drag),
        ("drive", h.drive),
    ]
}

impl FrameHydro {
    /// Writes the keys into a batch's metadata.
    pub fn to_metadata(&self, m: &mut HashMap<String, String>) {
        for (k, v) in scalars(self) {
            m.insert(format!("fluid.{k}"), format!("{v:?}"));
        }
        for (k, v) in vectors(self) {
            m.insert(
                format!("fluid.{k}"),
                format!("{:?},{:?},{:?}", v[0], v[1], v[2]),
            );
        }
    }

    /// Reads the keys back; None when the frame carries no fluid.
    pub fn from_metadata(m: &HashMap<String, String>) -> Result<Option<Self>, SchemaError> {
        if !m.contains_key("fluid.energy") {
            return Ok(None);
        }
        let bad = |k: &str| SchemaError {
            topic: T,
            message: format!("metadata 'fluid.{k}' is malformed"),
        };
        let get = |k: &str| -> Result<f64, SchemaError> {
            m.get(&format!("fluid.{k}"))
                .and_then(|x| x.parse().ok())
                .ok_or_else(|| bad(k))
        };
        let vec = |k: &str| -> Result<[f64; 3], SchemaError> {
            let v: Vec<f64> = m
                .get(&format!("fluid.{k}"))
                .ok_or_else(|| bad(k))?
                .split(',')
                .map(|x| x.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| bad(k))?;
            v.try_into().map_err(|_| bad(k))
        };
        Ok(Some(Self {
            mean_u: vec("mean_u")?,
            energy: get("energy")?,
            momentum: vec("momentum")?,
            drag: vec("drag")?,
            drive: vec("drive")?,
            drag_on_particles: get("drag_on_particles")?,
            drag_on_fluid: get("drag_on_fluid")?,
            viscous: get("viscous")?,
            drive_on_particles: get("drive_on_particles")?,
            drive_on_fluid: get("drive_on_fluid")?,
            fluid_steps: get("fluid_steps")?,
            pair_energy: get("pair_energy")?,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fluid_keys_round_trip_bit_for_bit() {
        let h = FrameHydro {
            mean_u: [0.1, -2.0 / 3.0, 1e-300],
            energy: std::f64::consts::PI,
            momentum: [1.0 / 7.0, 0.0, -3.5],
            drag: [2.0, 1e-17, -1.0 / 3.0],
            drive: [9.81, 0.0, 0.0],
            drag_on_particles: -0.123456789012345,
            drag_on_fluid: 0.1,
            viscous: 0.2,
            drive_on_particles: 0.3,
            drive_on_fluid: -0.4,
            fluid_steps: 17.0,
            pair_energy: 1.0 / 3.0,
        };
        let mut m = HashMap::new();
        h.to_metadata(&mut m);
        assert_eq!(FrameHydro::from_metadata(&m).unwrap(), Some(h));
        m.insert("fluid.drag".into(), "1,2".into());
        assert!(FrameHydro::from_metadata(&m).is_err());
        assert_eq!(FrameHydro::from_metadata(&HashMap::new()).unwrap(), None);
    }
}
