//! The step's stress split by kind and its energy counters, carried in the metadata of a
//! `frame/particles` message when the scene asks for them (`[output] stress`), so they belong to
//! exactly the state of that frame. Keys: `stress.<part>` = the 9 components xx xy xz yx .. zz
//! comma-separated [Pa], `stress.impulse` = ∫ P_ab dt since the start, the same 9 [Pa s],
//! `energy.<name>` = one value [J]. Floats use the shortest round-trip form, so a decoded frame
//! has the bits the step had.

use super::SchemaError;
use grains_core::step::{StressParts, Tensor};
use std::collections::HashMap;

const T: &str = "frame/particles";

/// Energies of the frame's state and the counters since the start of the run [J].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrameEnergy {
    /// Kinetic energy with the peculiar velocities (translation) plus rotation.
    pub kinetic_peculiar: f64,
    /// Elastic energy of the normal springs.
    pub elastic: f64,
    /// Cohesive potential energy (shifted to zero at the cutoff; negative when bound).
    pub cohesive: f64,
    /// Energy stored in the tangential springs.
    pub tangential: f64,
    /// Work done by the sliding boundary since the start.
    pub shear_work: f64,
    /// Energy dissipated by the normal dashpots since the start.
    pub dashpot: f64,
    /// Energy dissipated by friction since the start (tangential work minus stored energy).
    pub friction: f64,
    /// Viscous heating ∫ τ_yx γ̇ V dt since the start, the work of the mean shear on the
    /// peculiar motion (NaN in frames recorded before the step published it).
    pub heating: f64,
}

/// The step's diagnostics of one frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrameStress {
    /// Stress parts [Pa].
    pub stress: StressParts,
    /// Energies [J].
    pub energy: FrameEnergy,
    /// Stress impulse ∫ P_ab dt since the start [Pa s], the full stress of every step (NaN in
    /// frames recorded before the step published it).
    pub impulse: Tensor,
}

const PARTS: [&str; 5] = [
    "kinetic",
    "normal",
    "tangential",
    "cohesion_contact",
    "cohesion_gap",
];

fn parts(s: &StressParts) -> [&Tensor; 5] {
    [
        &s.kinetic,
        &s.normal,
        &s.tangential,
        &s.cohesion_contact,
        &s.cohesion_gap,
    ]
}

fn energies(e: &FrameEnergy) -> [(&'static str, f64); 8] {
    [
        ("kinetic_peculiar", e.kinetic_peculiar),
        ("elastic", e.elastic),
        ("cohesive", e.cohesive),
        ("tangential", e.tangential),
        ("shear_work", e.shear_work),
        ("dashpot", e.dashpot),
        ("friction", e.friction),
        ("heating", e.heating),
    ]
}

impl FrameStress {
    /// Writes the keys into a batch's metadata.
    pub fn to_metadata(&self, m: &mut HashMap<String, String>) {
        let all = PARTS.iter().zip(parts(&self.stress));
        for (name, t) in all.chain([(&"impulse", &self.impulse)]) {
            let v: Vec<String> = t.iter().flatten().map(|x| format!("{x:?}")).collect();
            m.insert(format!("stress.{name}"), v.join(","));
        }
        for (name, v) in energies(&self.energy) {
            m.insert(format!("energy.{name}"), format!("{v:?}"));
        }
    }

    /// Reads the keys back; None when the frame carries no stress.
    pub fn from_metadata(m: &HashMap<String, String>) -> Result<Option<Self>, SchemaError> {
        if !m.contains_key("stress.kinetic") {
            return Ok(None);
        }
        let bad = |k: &str| SchemaError {
            topic: T,
            message: format!("metadata '{k}' is malformed"),
        };
        let tensor = |key: &str, raw: &str| -> Result<Tensor, SchemaError> {
            let v: Vec<f64> = raw
                .split(',')
                .map(|x| x.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| bad(key))?;
            if v.len() != 9 {
                return Err(bad(key));
            }
            Ok(std::array::from_fn(|a| {
                std::array::from_fn(|b| v[3 * a + b])
            }))
        };
        let mut s = StressParts::default();
        let mut slots = [
            &mut s.kinetic,
            &mut s.normal,
            &mut s.tangential,
            &mut s.cohesion_contact,
            &mut s.cohesion_gap,
        ];
        for (name, t) in PARTS.iter().zip(slots.iter_mut()) {
            let key = format!("stress.{name}");
            **t = tensor(&key, m.get(&key).ok_or_else(|| bad(&key))?)?;
        }
        // Recordings made before the impulse existed replay without it.
        let impulse = match m.get("stress.impulse") {
            None => [[f64::NAN; 3]; 3],
            Some(raw) => tensor("stress.impulse", raw)?,
        };
        let get = |k: &str| -> Result<f64, SchemaError> {
            let key = format!("energy.{k}");
            m.get(&key)
                .and_then(|x| x.parse().ok())
                .ok_or_else(|| bad(&key))
        };
        let energy = FrameEnergy {
            kinetic_peculiar: get("kinetic_peculiar")?,
            elastic: get("elastic")?,
            cohesive: get("cohesive")?,
            tangential: get("tangential")?,
            shear_work: get("shear_work")?,
            dashpot: get("dashpot")?,
            friction: get("friction")?,
            // Recordings made before the heating counter existed replay without it.
            heating: match m.get("energy.heating") {
                None => f64::NAN,
                Some(_) => get("heating")?,
            },
        };
        Ok(Some(Self {
            stress: s,
            energy,
            impulse,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_bit_for_bit() {
        let mut f = FrameStress::default();
        f.stress.normal[0][1] = -0.1 / 3.0;
        f.stress.cohesion_gap[2][2] = 1e-300;
        f.energy.shear_work = std::f64::consts::PI;
        f.impulse[1][0] = -2.0 / 7.0;
        let mut m = HashMap::new();
        f.to_metadata(&mut m);
        assert_eq!(FrameStress::from_metadata(&m).unwrap(), Some(f));
        assert_eq!(FrameStress::from_metadata(&HashMap::new()).unwrap(), None);
        let mut old = m.clone();
        old.remove("energy.heating");
        old.remove("stress.impulse");
        let back = FrameStress::from_metadata(&old).unwrap().unwrap();
        assert!(back.energy.heating.is_nan());
        assert!(back.impulse.iter().flatten().all(|x| x.is_nan()));
        assert_eq!(back.energy.shear_work, f.energy.shear_work);
        assert_eq!(back.stress, f.stress);
        m.insert("stress.normal".into(), "1,2".into());
        assert!(FrameStress::from_metadata(&m).is_err());
    }
}
