//! Kinetic theory of the homogeneously cooling granular gas, as pure functions: Enskog collision
//! frequency with the Carnahan-Starling contact value, Haff's law, the cohesive cooling law of
//! ch3 eq. 3.6, the Müller-Luding law (3.7), the coordination-number ODE (3.8) and the
//! monomer/dimer population balance of ch3 App. G. The analyzers evaluate these on the DEM time
//! axis; `grains validate cooling` draws them beside the measured curves.
//!
//! ```
//! use grains_core::theory::cooling::{CoolingTheory, Law};
//! // ch3 §5.2, eps = 0.7, Ha0 = -0.24 (stored as the magnitude 0.24): <Z> = 1 at s = 0.9630.
//! let th = CoolingTheory::new(0.7, 0.24).unwrap();
//! let s_b = th.breakdown_time(10.0).unwrap();
//! assert!((s_b - 0.9630).abs() < 1e-3);
//! let p = th.at(Law::Present, &[1.0])[0];
//! assert!((p.theta - 0.21869).abs() < 1e-4);
//! ```

pub mod cooling;
pub mod enskog;
pub mod entropy;
pub mod population;
