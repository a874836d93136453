//! Complex FFTs for power-of-two sizes (iterative radix-2 Cooley-Tukey), and the 3-D transform
//! of an n³ grid stored x-fastest, done as 1-D transforms along x, y and z. Forward is
//! unnormalised (X_k = Σ x_j e^{−2πi jk/n}); the inverse divides by n per axis.

use crate::par::{each_block, Team};

/// A complex number.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct C64 {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl C64 {
    /// re + i im.
    pub const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    /// |z|².
    pub fn norm2(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
    /// z · s.
    pub fn scale(self, s: f64) -> Self {
        Self::new(self.re * s, self.im * s)
    }
    /// i z.
    pub fn times_i(self) -> Self {
        Self::new(-self.im, self.re)
    }
}

impl std::ops::Add for C64 {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
}

impl std::ops::Sub for C64 {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
}

/// Largest transform size: the scene's grid limit, and the length of the stack line the strided
/// passes of [`fft3_in`] transform through.
pub const MAX_N: usize = 256;

/// Precomputed twiddles and bit reversal for one size.
#[derive(Debug, Clone)]
pub struct Plan {
    n: usize,
    rev: Vec<usize>,
    tw: Vec<C64>,
}

impl Plan {
    /// A plan for size `n` (a power of two in [2, [`MAX_N`]]).
    pub fn new(n: usize) -> Self {
        assert!(
            (2..=MAX_N).contains(&n) && n.is_power_of_two(),
            "FFT size {n} is not a power of two in [2, {MAX_N}]"
        );
        let bits = n.trailing_zeros();
        let rev = (0..n)
            .map(|i| i.reverse_bits() >> (usize::BITS - bits))
            .collect();
        let tw = (0..n / 2)
            .map(|k| {
                let a = -2.0 * std::f64::consts::PI * k as f64 / n as f64;
                C64::new(a.cos(), a.sin())
            })
            .collect();
        Self { n, rev, tw }
    }

    /// Heap memory of the bit reversal and twiddles [bytes].
    pub fn heap_bytes(&self) -> usize {
        self.rev.capacity() * std::mem::size_of::<usize>() + self.tw.capacity() * 16
    }

    /// In-place transform of `x` (len n); `inverse` conjugates the twiddles (no 1/n).
    pub fn run(&self, x: &mut [C64], inverse: bool) {
        let n = self.n;
        for i in 0..n {
            let j = self.rev[i];
            if j > i {
                x.swap(i, j);
            }
        }
        let mut len = 2;
        while len <= n {
            let step = n / len;
            for start in (0..n).step_by(len) {
                for k in 0..len / 2 {
                    let mut w = self.tw[k * step];
                    if inverse {
                        w.im = -w.im;
                    }
                    let a = x[start + k];
                    let b = x[start + k + len / 2].mul(w);
                    x[start + k] = a + b;
                    x[start + k + len / 2] = a - b;
                }
            }
            len *= 2;
        }
    }
}

/// Grids below this many cells are transformed on one thread: the hand-off to the team costs
/// more than the transform.
const PARALLEL_CELLS: usize = 1 << 15;

/// 3-D transform of an n³ grid (x fastest), in place; the inverse includes 1/n³.
pub fn fft3(plan: &Plan, g: &mut [C64], inverse: bool) {
    fft3_in(plan, g, inverse, &mut Vec::new(), &Team::default());
}

/// [`fft3`] on the threads of `team` (grids from [`PARALLEL_CELLS`], plane by plane), with the
/// transposition grid of the z pass kept by the caller (`scratch`, resized to the grid on
/// first use), so that a transform in a time step allocates nothing.
pub fn fft3_in(plan: &Plan, g: &mut [C64], inverse: bool, scratch: &mut Vec<C64>, team: &Team) {
    let n = plan.n;
    let big = g.len() >= PARALLEL_CELLS;
    // x and y inside each z-plane (contiguous n² cells): rows, then the strided columns
    // through a line on the stack.
    each_block(team, g, n * n, big, |_, plane| {
        for row in plane.chunks_mut(n) {
            plan.run(row, inverse);
        }
        let mut buf = [C64::default(); MAX_N];
        let line = &mut buf[..n];
        for x in 0..n {
            for (y, v) in line.iter_mut().enumerate() {
                *v = plane[x + n * y];
            }
            plan.run(line, inverse);
            for (y, v) in line.iter().enumerate() {
                plane[x + n * y] = *v;
            }
        }
    });
    // z: transpose to z-fastest lines, transform, transpose back.
    scratch.resize(g.len(), C64::default());
    let t = &mut scratch[..];
    {
        let src: &[C64] = g;
        // Block y holds the z-lines of that y, t[(y n + x) n + z].
        each_block(team, t, n * n, big, |y, block| {
            for x in 0..n {
                let line = &mut block[x * n..(x + 1) * n];
                for (z, v) in line.iter_mut().enumerate() {
                    *v = src[x + n * y + n * n * z];
                }
                plan.run(line, inverse);
            }
        });
    }
    let src: &[C64] = t;
    each_block(team, g, n * n, big, |z, plane| {
        for y in 0..n {
            for x in 0..n {
                plane[x + n * y] = src[(y * n + x) * n + z];
            }
        }
    });
    if inverse {
        let s = 1.0 / (n * n * n) as f64;
        each_block(team, g, n * n, big, |_, plane| {
            for v in plane.iter_mut() {
                *v = v.scale(s);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_direct_dft_and_inverts() {
        let n = 16;
        let x: Vec<C64> = (0..n)
            .map(|j| C64::new((j as f64 * 0.7).sin() + 0.1 * j as f64, (j as f64).cos()))
            .collect();
        let mut y = x.clone();
        Plan::new(n).run(&mut y, false);
        for (k, yk) in y.iter().enumerate() {
            let mut d = C64::default();
            for (j, xj) in x.iter().enumerate() {
                let a = -2.0 * std::f64::consts::PI * (j * k) as f64 / n as f64;
                d = d + xj.mul(C64::new(a.cos(), a.sin()));
            }
            assert!((d - *yk).norm2().sqrt() < 1e-12, "k = {k}");
        }
        let p = Plan::new(8);
        let mut g: Vec<C64> = (0..512)
            .map(|i| C64::new((i as f64).sin(), 0.3 * i as f64))
            .collect();
        let orig = g.clone();
        fft3(&p, &mut g, false);
        fft3(&p, &mut g, true);
        for (a, b) in g.iter().zip(&orig) {
            assert!((*a - *b).norm2().sqrt() < 1e-12);
        }
    }

    #[test]
    fn a_plane_wave_lands_on_its_wavenumber() {
        let n = 8;
        let p = Plan::new(n);
        let (kx, ky, kz) = (1usize, 2usize, 3usize);
        let mut g: Vec<C64> = (0..n * n * n)
            .map(|i| {
                let (x, y, z) = (i % n, (i / n) % n, i / (n * n));
                let a = 2.0 * std::f64::consts::PI * (kx * x + ky * y + kz * z) as f64 / n as f64;
                C64::new(a.cos(), a.sin())
            })
            .collect();
        fft3(&p, &mut g, false);
        for (i, v) in g.iter().enumerate() {
            let want = if i == kx + n * (ky + n * kz) {
                (n * n * n) as f64
            } else {
                0.0
            };
            assert!(
                (v.re - want).abs() < 1e-9 && v.im.abs() < 1e-9,
                "i = {i}: {v:?}"
            );
        }
    }
}
