//! Bracketed root finding to machine precision (bisection; robust where ε_c → 0 steeply).

/// Root of `f` in [a, b] where f(a) and f(b) differ in sign.
pub(crate) fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let mut fa = f(a);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        let fm = f(m);
        if (fm < 0.0) == (fa < 0.0) {
            a = m;
            fa = fm;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Largest x in [lo, hi] (log-spaced bisection) where `pred` holds, given pred(lo) and !pred(hi).
pub(crate) fn bisect_log(
    pred: impl Fn(f64) -> bool,
    mut lo: f64,
    mut hi: f64,
    iters: usize,
) -> f64 {
    for _ in 0..iters {
        let m = (lo * hi).sqrt();
        if pred(m) {
            lo = m;
        } else {
            hi = m;
        }
    }
    (lo * hi).sqrt()
}
