//! Real roots of a quadratic, by the cancellation-free pair of formulas.

/// Real roots of `a s² + b s + c`, NaN where there is none; degrades to the linear case when
/// `a = 0` (one root, or none when `b = 0` too).
///
/// With `q = −(b + sign(b)·√(b² − 4ac))/2` the roots are `q/a` and `c/q`: neither subtracts
/// nearly equal numbers, so both keep full relative precision (the textbook `(−b ± √·)/2a` loses
/// the smaller root when `b² ≫ |4ac|`). A double root (`b² = 4ac`) is returned twice; `q = 0`
/// (then `b = c = 0`) gives the single root 0. The roots are not sorted.
///
/// Used for the stationary points of a cubic piece (`a = 3c₃, b = 2c₂, c = c₁`: the extrema of
/// `Piecewise`, the verifier's monotone sections) and the zero-velocity instants of a phase.
pub(crate) fn quadratic_roots(a: f64, b: f64, c: f64) -> [f64; 2] {
    if a == 0.0 {
        return [if b != 0.0 { -c / b } else { f64::NAN }, f64::NAN];
    }
    let d = b * b - 4.0 * a * c;
    if d < 0.0 {
        return [f64::NAN; 2];
    }
    let q = -0.5 * (b + b.signum() * d.sqrt());
    if q == 0.0 {
        return [0.0, f64::NAN];
    }
    [q / a, c / q]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix2;
    use proptest::prelude::*;

    /// The roots as the eigenvalues of the companion matrix of `s² + (b/a) s + c/a` (nalgebra's
    /// dense Schur solve): an independent computation, real parts of the real pairs only.
    fn companion_roots(a: f64, b: f64, c: f64) -> Option<[f64; 2]> {
        let m = Matrix2::new(0.0, -c / a, 1.0, -b / a);
        let ev = m.complex_eigenvalues();
        let scale = (b / a).abs() + (c / a).abs().sqrt() + 1e-300;
        (ev.iter().all(|z| z.im.abs() <= 1e-7 * scale)).then(|| {
            let mut r = [ev[0].re, ev[1].re];
            r.sort_by(f64::total_cmp);
            r
        })
    }

    fn sorted(r: [f64; 2]) -> [f64; 2] {
        let mut r = r;
        r.sort_by(f64::total_cmp);
        r
    }

    proptest! {
        #[test]
        fn agree_with_the_companion_matrix(
            a in prop_oneof![-10.0f64..-0.1, 0.1f64..10.0],
            r1 in -10.0f64..10.0,
            r2 in -10.0f64..10.0,
        ) {
            // a quadratic with known real roots, expanded
            let (b, c) = (-a * (r1 + r2), a * r1 * r2);
            let got = sorted(quadratic_roots(a, b, c));
            let eig = companion_roots(a, b, c).expect("real roots");
            let scale = 1.0 + r1.abs().max(r2.abs());
            for k in 0..2 {
                prop_assert!((got[k] - eig[k]).abs() <= 1e-7 * scale, "{got:?} vs {eig:?}");
            }
        }

        #[test]
        fn no_real_roots_when_the_companion_has_none(
            a in 0.1f64..10.0, re in -5.0f64..5.0, im in 0.1f64..5.0,
        ) {
            let (b, c) = (-2.0 * a * re, a * (re * re + im * im));
            prop_assert!(companion_roots(a, b, c).is_none());
            prop_assert!(quadratic_roots(a, b, c).iter().all(|r| r.is_nan()));
        }
    }

    #[test]
    fn small_root_keeps_its_precision() {
        // s² − 1e8 s + 1 = 0: roots 1e8 and 1e-8 (the textbook formula gives 7.45e-9 for the small one)
        let r = sorted(quadratic_roots(1.0, -1e8, 1.0));
        assert!((r[0] - 1e-8).abs() <= 1e-22, "{r:?}");
        assert!((r[1] - 1e8).abs() <= 1e-7, "{r:?}");
    }

    #[test]
    fn degenerate_cases() {
        let r = quadratic_roots(0.0, 2.0, -1.0);
        assert_eq!(r[0], 0.5);
        assert!(r[1].is_nan());
        assert!(quadratic_roots(0.0, 0.0, 1.0).iter().all(|r| r.is_nan()));
        assert_eq!(quadratic_roots(2.0, 0.0, 0.0)[0], 0.0);
        // a double root, twice
        assert_eq!(quadratic_roots(1.0, -2.0, 1.0), [1.0, 1.0]);
    }
}
