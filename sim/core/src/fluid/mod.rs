//! The fluid of gas-solid scenes (ch8-9 §3: the Euler-Lagrange route ch9 proposes): an
//! incompressible Navier-Stokes solver on a triply periodic grid, pseudo-spectral. Built so far:
//! the FFT and the solver; the two-way coupling to the particles is the next piece.

pub mod coupled;
pub mod coupling;
pub mod drag;
pub mod fft;
pub mod spectral;
