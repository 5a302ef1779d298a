//! §III.1 (eqs. 9–13): the n via points become m = 3n knots.
//!
//! Every original interval is cut into equal parts, positions and times alike (eqs. 10–13): the
//! first and the last interval into four, the others into three, which gives 8 + 3(n − 3) = 3n − 1
//! sub-intervals. (For n = 2 the single interval is both first and last; we cut it into five, the
//! count the pattern needs.) The sub-intervals then follow the pattern C C Q C C Q … C C: n
//! two-cubic segments and n − 1 quadratics.
//!
//! Indices here are 0-based: segment k spans knots 3k … 3k+2, quadratic k spans knots 3k+2 … 3k+3,
//! via point 0 sits at knot 0, via point i (0 < i < n−1) at knot 3i+1 (the middle of segment i) and
//! via point n−1 at knot 3n−1. Knots 1 and 3n−2 are the extra knots of Lin et al. whose positions
//! the clamped spline of Appendix A derives.

/// Number of equal parts of each original interval (eqs. 10–13 and the four-part exception).
pub fn parts(n_via: usize) -> Vec<usize> {
    match n_via {
        0 | 1 => Vec::new(),
        2 => vec![5],
        n => (0..n - 1)
            .map(|i| if i == 0 || i == n - 2 { 4 } else { 3 })
            .collect(),
    }
}

/// Knot times (eqs. 12–13) from the original intervals h_i, starting at 0.
pub fn knot_times(intervals: &[f64]) -> Vec<f64> {
    let p = parts(intervals.len() + 1);
    let mut t = vec![0.0];
    let mut start = 0.0;
    for (&h, &k) in intervals.iter().zip(&p) {
        for w in 1..k {
            t.push(start + h * w as f64 / k as f64);
        }
        start += h;
        t.push(start);
    }
    t
}

/// Knot positions (eqs. 10–11) of one joint from its via values.
pub fn knot_positions(via: &[f64]) -> Vec<f64> {
    let p = parts(via.len());
    let mut out = vec![via[0]];
    for (i, &k) in p.iter().enumerate() {
        let (a, b) = (via[i], via[i + 1]);
        for w in 1..k {
            out.push(a + (b - a) * w as f64 / k as f64);
        }
        out.push(b);
    }
    out
}

/// The knot (0-based) where via point `i` of `n_via` sits.
#[cfg(test)]
pub fn via_knot(i: usize, n_via: usize) -> usize {
    if i == 0 {
        0
    } else if i == n_via - 1 {
        3 * n_via - 1
    } else {
        3 * i + 1
    }
}

/// The end points of the two-cubic segments that are not via points, ascending: the knots the
/// §III.6 search moves. End point b belongs to segment (b + 1) / 2.
pub fn movable_knots(n_via: usize) -> Vec<usize> {
    let mut v = Vec::with_capacity(2 * n_via - 2);
    for k in 0..n_via {
        if k > 0 {
            v.push(3 * k);
        }
        if k + 1 < n_via {
            v.push(3 * k + 2);
        }
    }
    v
}

/// The two-cubic segment that owns movable end point `b` (index into [`movable_knots`]).
pub fn segment_of_end_point(b: usize) -> usize {
    b.div_ceil(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_places() {
        for n in 2..12 {
            let h: Vec<f64> = (0..n - 1).map(|i| 1.0 + i as f64).collect();
            let t = knot_times(&h);
            assert_eq!(t.len(), 3 * n, "m = 3n (eq. 9)");
            let via: Vec<f64> = (0..n).map(|i| (i * i) as f64).collect();
            let p = knot_positions(&via);
            assert_eq!(p.len(), 3 * n);
            let mut cum = 0.0;
            for i in 0..n {
                let k = via_knot(i, n);
                assert_eq!(p[k], via[i]);
                assert!((t[k] - cum).abs() < 1e-12);
                if i + 1 < n {
                    cum += h[i];
                }
            }
            // pattern: via points in the middle of segments 1..n−2
            for i in 1..n - 1 {
                assert_eq!(via_knot(i, n) % 3, 1);
            }
            let mv = movable_knots(n);
            assert_eq!(mv.len(), 2 * n - 2);
            for (b, &k) in mv.iter().enumerate() {
                let seg = segment_of_end_point(b);
                assert!(k == 3 * seg || k == 3 * seg + 2);
                assert!((0..n).all(|i| via_knot(i, n) != k));
                assert!(k != 1 && k != 3 * n - 2, "derived knots are not moved");
            }
        }
    }
}
