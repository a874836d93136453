//! The fluid of gas-solid scenes (ch8-9 §3: the Euler-Lagrange route ch9 proposes): an
//! incompressible Navier-Stokes solver on a triply periodic grid, pseudo-spectral. It holds:
//! the FFT, the solver, the drag closures, the coupling kernels, a stand-alone coupled box (the
//! point-particle checks) and [`effect::FluidEffect`], the fluid as an effect of the step.

pub mod coupled;
pub mod coupling;
pub mod drag;
pub mod effect;
pub mod fft;
pub mod self_field;
pub mod spectral;
