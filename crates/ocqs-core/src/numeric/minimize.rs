//! One-dimensional search: Brent's method for a minimum, golden section for a maximum.

use std::convert::Infallible;

/// `(3 − √5)/2`: the golden-section fraction of the bracket that Brent's method steps into when a
/// parabolic step is refused.
const GOLDEN_FRACTION: f64 = 0.381_966_011_250_105_1;

/// Brent's method for a minimum of `f` on `[a, b]`: parabolic steps through the three best points
/// when they fall well inside the bracket and shrink the step, golden-section steps otherwise;
/// stops when the bracket around the best point is within `4·tol` (plus 2e-16 relative). Returns
/// the best point found and its value. For a unimodal `f` it brackets the same minimum as a
/// golden-section search, in fewer evaluations when `f` is smooth near it (the summed time of
/// two runs is, except at regime changes, where the golden steps take over: the turn
/// accelerations of `docs/strict.md` §3).
pub(crate) fn brent_min(f: &impl Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> (f64, f64) {
    const CG: f64 = GOLDEN_FRACTION;
    let (mut a, mut b) = (a, b);
    let mut x = a + CG * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x);
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        // 2e-16: about one rounding unit of x (a bracket cannot shrink below it); 1e-300 keeps
        // the tolerance positive at x = 0 with tol = 0
        let tol1 = tol + 2e-16 * x.abs() + 1e-300;
        let tol2 = 2.0 * tol1;
        if (x - m).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut parabolic = false;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = if m >= x { tol1 } else { -tol1 };
                }
                parabolic = true;
            }
        }
        if !parabolic {
            e = if x >= m { a - x } else { b - x };
            d = CG * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = f(u);
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, fx)
}

/// Golden-section search for a maximum of `g` on `[a, b]`, `steps` shrinks of the bracket by the
/// golden ratio after the two first interior points. Returns the best point evaluated and its
/// value (the first of equal ones); `None` for an empty bracket (`b ≤ a`, or NaN), where `g` is
/// not called. For a unimodal `g` the bracket keeps the maximum; for any `g` the result is at
/// least every value `g` was asked about, so a caller that records its own best point (the
/// torque peaks of `verify` and of the torque stage, `docs/strict.md` §5) loses nothing.
pub(crate) fn golden_max(
    a: f64,
    b: f64,
    steps: usize,
    mut g: impl FnMut(f64) -> f64,
) -> Option<(f64, f64)> {
    match try_golden_max(a, b, steps, |t| Ok::<f64, Infallible>(g(t))) {
        Ok(best) => best,
        Err(never) => match never {},
    }
}

/// [`golden_max`] with a fallible `g`: the first error ends the search and is returned.
pub(crate) fn try_golden_max<E>(
    a: f64,
    b: f64,
    steps: usize,
    mut g: impl FnMut(f64) -> Result<f64, E>,
) -> Result<Option<(f64, f64)>, E> {
    if !(b > a) {
        return Ok(None);
    }
    let mut best = (f64::NAN, f64::NEG_INFINITY);
    let mut eval = |t: f64| -> Result<f64, E> {
        let y = g(t)?;
        if y > best.1 || best.0.is_nan() {
            best = (t, y);
        }
        Ok(y)
    };
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (a, b);
    let mut c = b - phi * (b - a);
    let mut d = a + phi * (b - a);
    let (mut gc, mut gd) = (eval(c)?, eval(d)?);
    for _ in 0..steps {
        if gc > gd {
            b = d;
            d = c;
            gd = gc;
            c = b - phi * (b - a);
            gc = eval(c)?;
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + phi * (b - a);
            gd = eval(d)?;
        }
    }
    Ok(Some(best))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The zero of an increasing `df` on `[a, b]` by bisection to adjacent floats: the minimiser
    /// of a smooth unimodal function, computed independently of Brent's steps.
    fn bisect_derivative(df: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
        let (mut lo, mut hi) = (a, b);
        if df(lo) >= 0.0 {
            return lo;
        }
        if df(hi) <= 0.0 {
            return hi;
        }
        loop {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                return mid;
            }
            if df(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
    }

    proptest! {
        /// A smooth unimodal function `cosh(s(x − x0)) + λx` (its minimiser inside or at an end):
        /// Brent lands on bisection's minimiser to its tolerance (the curvature is at least s²
        /// near the minimum, so an error δ in x costs s²δ²/2 in f).
        #[test]
        fn brent_agrees_with_bisection(
            x0 in -3.0f64..3.0, s in 0.3f64..3.0, lam in -0.5f64..0.5,
            a in -4.0f64..-1.0, w in 2.0f64..8.0,
        ) {
            let b = a + w;
            let f = |x: f64| (s * (x - x0)).cosh() + lam * x;
            let df = |x: f64| s * (s * (x - x0)).sinh() + lam;
            let tol = 1e-10 * w;
            let (x, fx) = brent_min(&f, a, b, tol);
            let xb = bisect_derivative(df, a, b);
            prop_assert!((x - xb).abs() <= 1e-6 * w, "brent {x}, bisection {xb}");
            // (a minimiser at an end is met to the tolerance, where f still has slope df)
            let slack = 4.0 * tol * df(xb).abs() + 1e-12 * f(xb).abs();
            prop_assert!(fx <= f(xb) + slack, "{fx} vs {}", f(xb));
            prop_assert!((a..=b).contains(&x));
        }

        /// Golden section on a unimodal function finds the maximum of a fine grid (to the
        /// grid's resolution), and its reported best is a value it evaluated.
        #[test]
        fn golden_agrees_with_a_fine_grid(
            x0 in -2.0f64..2.0, s in 0.5f64..4.0, a in -3.0f64..-2.5, w in 4.0f64..6.0,
        ) {
            let b = a + w;
            let g = |x: f64| 1.0 / (1.0 + (s * (x - x0)).powi(2));
            let (xg, yg) = golden_max(a, b, 40, g).expect("a bracket");
            let n = 100_000;
            let (xs, ys) = (0..=n)
                .map(|i| a + w * i as f64 / n as f64)
                .map(|x| (x, g(x)))
                .fold((f64::NAN, f64::NEG_INFINITY), |m, p| if p.1 > m.1 { p } else { m });
            // the final bracket is w·φ⁴⁰ wide and |g'| ≤ s, so a maximum at an end (which the
            // grid holds and golden section never evaluates) is met to s·w·φ⁴⁰
            let bracket = w * (0.5 * (5f64.sqrt() - 1.0)).powi(40);
            prop_assert!(yg >= ys - s * bracket - 1e-12, "golden {yg} at {xg}, grid {ys} at {xs}");
            prop_assert!((xg - xs).abs() <= 2.0 * w / n as f64 + bracket, "{xg} vs {xs}");
            prop_assert_eq!(yg, g(xg));
        }
    }

    #[test]
    fn golden_counts_its_evaluations_and_stops_on_an_error() {
        let mut calls = 0;
        let best = golden_max(0.0, 1.0, 30, |x| {
            calls += 1;
            -(x - 0.3).powi(2)
        });
        assert_eq!(calls, 32);
        assert!((best.unwrap().0 - 0.3).abs() < 1e-5);
        assert!(golden_max(1.0, 1.0, 30, |_| unreachable!()).is_none());
        let mut calls = 0;
        let r: Result<_, &str> = try_golden_max(0.0, 1.0, 30, |_| {
            calls += 1;
            if calls == 3 {
                Err("stop")
            } else {
                Ok(0.0)
            }
        });
        assert_eq!((r, calls), (Err("stop"), 3));
    }
}
