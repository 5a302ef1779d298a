//! §III.3: interval contraction. In each cubic of a scaled two-cubic segment the speed |θ̇| peaks
//! somewhere; the part of the cubic between the via point and that peak is kept, the rest vanishes
//! (peak at the via end) or is cut off (peak inside). The quadratics of §III.4 then run between
//! these velocity peaks at full acceleration, which is the point of the construction (§IV: "linear
//! variation [of velocity] between these maximum values").
//!
//! Which side is kept. The paper says a peak at t_i makes [t_i, t_{i+1}] vanish and a peak at
//! t_{i+1} keeps it whole, i.e. it keeps [t_i, peak]. Read literally for both cubics, the first
//! cubic of an interior segment would lose its via point (its right end). We keep the side
//! adjacent to the via point: [peak, t_via] for the cubic before it and [t_via, peak] for the one
//! after it (for the second cubic this is the paper's wording). Segment 0 starts at via point 0:
//! its first cubic keeps [0, peak]; only if that peak is the cubic's end does the second cubic
//! follow, kept up to its own peak, otherwise it vanishes (the window must stay connected). The
//! last segment is the mirror image. See `docs/paper-notes.md`.

use super::scaling::CubicPiece;

/// Where the segment's via point sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViaPlace {
    /// Segment 0: via point 0 is its first knot.
    Start,
    /// Interior segments: the via point is the middle knot.
    Middle,
    /// Last segment: via point n−1 is its last knot.
    End,
}

/// A two-cubic segment after scaling (§III.2) and contraction (§III.3): the *window* that the
/// final trajectory uses, with its end states for the neighbouring quadratics.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoCubicSegment {
    /// 0-based segment index k (segment k spans knots 3k … 3k+2).
    pub index: usize,
    pub via: ViaPlace,
    /// The two cubics after scaling, before contraction.
    pub cubics: [CubicPiece; 2],
    /// Product of every factor applied to this segment: K of eq. 17, times any K* of §III.7.
    pub scaling_factor: f64,
    /// Per cubic, the kept local sub-interval [s0, s1] (equal ends: vanished).
    pub kept: [[f64; 2]; 2],
    /// Cubics of this segment that vanished in the contraction (Table 3's last column).
    pub vanished: usize,
    /// The kept pieces in time order, re-based to start at 0 (zero-length ones dropped).
    pub window: Vec<CubicPiece>,
    /// Time from the window's start to the via point.
    pub via_time: f64,
    pub start_position: f64,
    pub start_velocity: f64,
    pub end_position: f64,
    pub end_velocity: f64,
}

impl TwoCubicSegment {
    /// Duration of the window (the segment's contribution to the joint's time).
    pub fn duration(&self) -> f64 {
        self.window.iter().map(|p| p.h).sum()
    }

    /// Position of the via point inside the window.
    #[cfg(test)]
    pub fn via_position(&self) -> f64 {
        match self.via {
            ViaPlace::Start => self.cubics[0].eval(0.0, 0),
            ViaPlace::Middle => self.cubics[1].eval(0.0, 0),
            ViaPlace::End => self.cubics[1].eval(self.cubics[1].h, 0),
        }
    }

    /// §III.7.1: the same window in time stretched by K* (eqs. 18–27 applied to the kept parts:
    /// durations × K*, velocity ÷ K*, acceleration ÷ K*², jerk ÷ K*³). Positions are unchanged, so
    /// the via point is still passed exactly.
    pub fn time_scaled(&self, k: f64) -> TwoCubicSegment {
        let mut s = self.clone();
        s.cubics = [self.cubics[0].time_scaled(k), self.cubics[1].time_scaled(k)];
        s.kept = self.kept.map(|r| [r[0] * k, r[1] * k]);
        s.window = self.window.iter().map(|p| p.time_scaled(k)).collect();
        s.via_time = self.via_time * k;
        s.start_velocity = self.start_velocity / k;
        s.end_velocity = self.end_velocity / k;
        s.scaling_factor = self.scaling_factor * k;
        s
    }
}

/// §III.3: contract a scaled segment (see the module doc for which side is kept).
pub fn contract(index: usize, via: ViaPlace, cubics: [CubicPiece; 2], k: f64) -> TwoCubicSegment {
    let [a, b] = cubics;
    // `speed_peak` is exact and breaks ties by the earliest maximiser, so the result is
    // deterministic; a peak at the via end makes that cubic vanish (the speed only falls towards it)
    let (_, pa) = a.speed_peak();
    let (_, pb) = b.speed_peak();
    let kept = match via {
        ViaPlace::Middle => [[pa, a.h], [0.0, pb]],
        ViaPlace::Start => {
            if pa >= a.h {
                [[0.0, a.h], [0.0, pb]]
            } else {
                [[0.0, pa], [0.0, 0.0]]
            }
        }
        ViaPlace::End => {
            if pb <= 0.0 {
                [[pa, a.h], [0.0, b.h]]
            } else {
                [[a.h, a.h], [pb, b.h]]
            }
        }
    };
    let mut window = Vec::with_capacity(2);
    let mut vanished = 0;
    for (p, r) in [a, b].iter().zip(kept.iter()) {
        if r[1] > r[0] {
            window.push(p.sub_piece(r[0], r[1]));
        } else {
            vanished += 1;
        }
    }
    // the window's end states; with both parts vanished the window is a single point
    let (start_position, start_velocity) = if kept[0][1] > kept[0][0] || via == ViaPlace::Start {
        (a.eval(kept[0][0], 0), a.eval(kept[0][0], 1))
    } else {
        (b.eval(kept[1][0], 0), b.eval(kept[1][0], 1))
    };
    let (end_position, end_velocity) = if kept[1][1] > kept[1][0] || via == ViaPlace::End {
        (b.eval(kept[1][1], 0), b.eval(kept[1][1], 1))
    } else {
        (a.eval(kept[0][1], 0), a.eval(kept[0][1], 1))
    };
    let via_time = match via {
        ViaPlace::Start => 0.0,
        ViaPlace::Middle => kept[0][1] - kept[0][0],
        ViaPlace::End => (kept[0][1] - kept[0][0]) + (kept[1][1] - kept[1][0]),
    };
    TwoCubicSegment {
        index,
        via,
        cubics,
        scaling_factor: k,
        kept,
        vanished,
        window,
        via_time,
        start_position,
        start_velocity,
        end_position,
        end_velocity,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn c1_pair(c: &[f64], h: &[f64]) -> [CubicPiece; 2] {
        let a = CubicPiece {
            h: h[0],
            c: [c[0], c[1], c[2], c[3]],
        };
        let b = CubicPiece {
            h: h[1],
            c: [
                a.eval(h[0], 0),
                a.eval(h[0], 1),
                0.5 * a.eval(h[0], 2),
                c[4],
            ],
        };
        [a, b]
    }

    proptest! {
        /// Invariants of the contraction: the window is connected and passes the via point at
        /// `via_time`; its ends sit at speed peaks of their cubics (no sampled speed in that cubic
        /// exceeds them); at most two cubics vanish; the end states match the window's pieces.
        #[test]
        fn window_runs_between_speed_peaks(
            c in prop::collection::vec(-2.0f64..2.0, 5),
            h in prop::collection::vec(0.1f64..3.0, 2),
            place in 0usize..3,
        ) {
            let via = [ViaPlace::Start, ViaPlace::Middle, ViaPlace::End][place];
            let cubics = c1_pair(&c, &h);
            let s = contract(0, via, cubics, 1.0);
            prop_assert_eq!(s.vanished + s.window.len(), 2);
            // connected window
            for w in s.window.windows(2) {
                prop_assert!((w[0].eval(w[0].h, 0) - w[1].eval(0.0, 0)).abs() < 1e-9);
                prop_assert!((w[0].eval(w[0].h, 1) - w[1].eval(0.0, 1)).abs() < 1e-9);
            }
            if let (Some(f), Some(l)) = (s.window.first(), s.window.last()) {
                prop_assert!((f.eval(0.0, 0) - s.start_position).abs() < 1e-9);
                prop_assert!((f.eval(0.0, 1) - s.start_velocity).abs() < 1e-9);
                prop_assert!((l.eval(l.h, 0) - s.end_position).abs() < 1e-9);
                prop_assert!((l.eval(l.h, 1) - s.end_velocity).abs() < 1e-9);
            }
            // the via point is passed inside the window at via_time
            let mut t = 0.0;
            let mut at_via = None;
            for p in &s.window {
                if s.via_time >= t - 1e-12 && s.via_time <= t + p.h + 1e-12 {
                    at_via = Some(p.eval((s.via_time - t).clamp(0.0, p.h), 0));
                }
                t += p.h;
            }
            let via_pos = s.via_position();
            match at_via {
                Some(x) => prop_assert!((x - via_pos).abs() < 1e-9),
                None => prop_assert!(s.window.is_empty() && (s.start_position - via_pos).abs() < 1e-9),
            }
            // window ends are speed peaks of the cubic they lie in
            let peak = |p: &CubicPiece| (0..=400).map(|i| p.eval(p.h * i as f64 / 400.0, 1).abs()).fold(0.0, f64::max);
            match via {
                ViaPlace::Middle => {
                    prop_assert!(s.start_velocity.abs() >= peak(&cubics[0]) - 1e-9);
                    prop_assert!(s.end_velocity.abs() >= peak(&cubics[1]) - 1e-9);
                }
                ViaPlace::Start => {
                    let last = if s.kept[1][1] > s.kept[1][0] { 1 } else { 0 };
                    prop_assert!(s.end_velocity.abs() >= peak(&cubics[last]) - 1e-9);
                }
                ViaPlace::End => {
                    let first = if s.kept[0][1] > s.kept[0][0] { 0 } else { 1 };
                    prop_assert!(s.start_velocity.abs() >= peak(&cubics[first]) - 1e-9);
                }
            }
        }
    }

    #[test]
    fn time_scaling_keeps_positions() {
        let cubics = c1_pair(&[0.0, 1.0, 0.5, -0.3, 0.1], &[1.0, 1.5]);
        let s = contract(1, ViaPlace::Middle, cubics, 1.0);
        let t = s.time_scaled(2.0);
        assert!((t.duration() - 2.0 * s.duration()).abs() < 1e-12);
        assert!((t.start_position - s.start_position).abs() < 1e-15);
        assert!((t.end_velocity * 2.0 - s.end_velocity).abs() < 1e-12);
        assert!((t.via_time - 2.0 * s.via_time).abs() < 1e-12);
    }
}
