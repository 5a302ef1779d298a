//! The whole constrained problem in the full space: every segment's duration, every joint's via
//! states and every jerk, as blocks of [`super::transcription`] tied together by the shared
//! durations and via states.
//!
//! ```text
//! minimise   Σ_s h_s
//! subject to for every joint j and segment s (a block):
//!              p_K = q_{s+1}, v_K = v_{s+1}, a_K = a_{s+1}     (end conditions)
//!              lo ≤ row(h_s, v_s, a_s, u) ≤ hi                 (limit rows)
//!            |u| ≤ J, via states within the velocity and acceleration limits, h_s ≥ h_min
//! ```
//!
//! The via states at the first and last via point are the task's boundary values (fixed).
//! Within a segment the joints share only `h_s`; consecutive segments share each joint's
//! `(v, a)` at the via point between them. That is the structure the KKT solve of `kkt.rs`
//! eliminates block by block.

use super::transcription::{block_rows, BlockRows, Hulls, JointScale};
use crate::strict::constrained::TIGHTEN;
use crate::task::Task;

/// One joint over one segment.
#[derive(Clone, Debug)]
pub(super) struct Block {
    pub joint: usize,
    pub seg: usize,
    /// piece fractions of the segment's duration (sum one)
    pub frac: Vec<f64>,
    pub hulls: Hulls,
    pub rows: BlockRows,
    /// offset of this block's jerks in the problem's jerk vector
    pub u_off: usize,
    /// offset of this block's rows in the problem's row vector
    pub row_off: usize,
}

impl Block {
    fn new(joint: usize, seg: usize, frac: Vec<f64>, hulls: Hulls, rows: BlockRows) -> Block {
        Block {
            joint,
            seg,
            frac,
            hulls,
            rows,
            u_off: 0,
            row_off: 0,
        }
    }
    pub fn k(&self) -> usize {
        self.frac.len()
    }
}

/// The problem: its blocks (segment-major: block `s·N + j`), scales and boundary states.
#[derive(Clone, Debug)]
pub(super) struct Problem {
    pub nj: usize,
    pub nseg: usize,
    /// time scale `T` (seconds): `ĥ = h/T`
    pub time: f64,
    pub scales: Vec<JointScale>,
    pub blocks: Vec<Block>,
    pub n_u: usize,
    pub n_rows: usize,
    /// per joint the normalised boundary states `(v̂0, â0, v̂1, â1)`
    pub boundary: Vec<[f64; 4]>,
    /// lower bound of each `ĥ_s`: the segment's proven floor `max_j F_j(s, s+1)`
    /// (`bounds::constrained`), so the iterates never visit durations no motion can have (a
    /// collapsed segment makes the jerks' columns vanish and the Newton system singular)
    pub h_min: Vec<f64>,
    /// the via values (joint units), rows via points
    pub via: Vec<Vec<f64>>,
}

/// Per joint, per segment: the piece fractions.
pub(super) type Grids = Vec<Vec<Vec<f64>>>;
/// Per joint, per segment: the optional hull rows.
pub(super) type HullSets = Vec<Vec<Hulls>>;

/// A joint's units and normalised limits.
fn joint_scale(task: &Task, j: usize, time: f64) -> JointScale {
    let l = task.limits();
    let (v, a, jk) = (l.velocity[j], l.acceleration[j], l.jerk[j]);
    let inner = 1.0 - TIGHTEN;
    // position unit: the joint's largest move between via points (so that the tolerance on the
    // end conditions is relative to what the joint does), or what it covers in the time unit
    // at its velocity limit when it never moves
    let q = task.joint_via(j);
    let largest = q
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    let p = if largest > 0.0 { largest } else { v * time };
    let p_ref = q[0];
    JointScale {
        v,
        a,
        j: jk,
        p,
        p_ref,
        v_box: [-inner, inner],
        a_box: [-inner, inner],
        j_box: [-inner, inner],
        p_box: l
            .position
            .as_ref()
            .map(|r| [(r[j][0] - p_ref) / p, (r[j][1] - p_ref) / p]),
    }
}

/// Smallest normalised duration of a segment whatever its floor (a repeated via point).
pub(super) const H_FLOOR_MIN: f64 = 1e-9;

/// Every segment's proven floor in normalised time, rounded down a little more.
fn segment_floors(task: &Task, time: f64) -> Vec<f64> {
    let floors = crate::bounds::constrained::BlockFloors::new(task);
    (0..task.n_via() - 1)
        .map(|s| (floors.block(s, s + 1) / time * (1.0 - 1e-9)).max(H_FLOOR_MIN))
        .collect()
}

impl Problem {
    /// The problem of `task` on `grids` with the optional rows `hulls` and time scale `time`
    /// (seconds).
    pub fn new(task: &Task, grids: &Grids, hulls: &HullSets, time: f64) -> Problem {
        let nj = task.n_joints();
        let nseg = task.n_via() - 1;
        let scales: Vec<JointScale> = (0..nj).map(|j| joint_scale(task, j, time)).collect();
        let q = task.via_points();
        let mut blocks = Vec::with_capacity(nj * nseg);
        let (mut n_u, mut n_rows) = (0, 0);
        for s in 0..nseg {
            for (j, sc) in scales.iter().enumerate() {
                let frac = grids[j][s].clone();
                let hl = hulls[j][s].clone();
                let rows = block_rows(&frac, sc, time, (q[s][j], q[s + 1][j]), &hl);
                let mut b = Block::new(j, s, frac, hl, rows);
                b.u_off = n_u;
                b.row_off = n_rows;
                n_u += b.k();
                n_rows += b.rows.rows.len();
                blocks.push(b);
            }
        }
        let boundary = (0..nj)
            .map(|j| {
                let sc = &scales[j];
                [
                    task.start_velocity()[j] / sc.v,
                    task.start_acceleration()[j] / sc.a,
                    task.end_velocity()[j] / sc.v,
                    task.end_acceleration()[j] / sc.a,
                ]
            })
            .collect();
        Problem {
            nj,
            nseg,
            time,
            scales,
            blocks,
            n_u,
            n_rows,
            boundary,
            h_min: segment_floors(task, time),
            via: q.to_vec(),
        }
    }

    /// Index of `(v̂, â)` of joint `j` at via point `i` in the via-state vector (length
    /// `(nseg + 1)·N·2`; the first and last via points hold the fixed boundary states).
    pub fn z_index(&self, i: usize, j: usize) -> usize {
        2 * (i * self.nj + j)
    }
    pub fn n_z(&self) -> usize {
        2 * (self.nseg + 1) * self.nj
    }
    /// Whether the via states at via point `i` are variables (interior via points).
    pub fn z_free(&self, i: usize) -> bool {
        i > 0 && i < self.nseg
    }
    /// Size of the reduced system over `(ĥ_0, z_1, ĥ_1, z_2, …, ĥ_{S−1})`.
    pub fn reduced_size(&self) -> usize {
        self.nseg * (2 * self.nj + 1) - 2 * self.nj
    }
    /// Half-bandwidth of the reduced system: a block couples `z_s(j)` with `z_{s+1}(j)`.
    pub fn reduced_bandwidth(&self) -> usize {
        2 * self.nj + 2
    }
    /// Position of `ĥ_s` in the reduced system.
    pub fn h_pos(&self, s: usize) -> usize {
        s * (2 * self.nj + 1)
    }
    /// Position of component `c` (0 velocity, 1 acceleration) of joint `j`'s state at interior
    /// via point `i` in the reduced system.
    pub fn z_pos(&self, i: usize, j: usize, c: usize) -> usize {
        debug_assert!(self.z_free(i));
        (i - 1) * (2 * self.nj + 1) + 1 + 2 * j + c
    }
    /// The normalised via-state bounds of joint `j`: `[v_box, a_box]`.
    pub fn z_box(&self, j: usize) -> [[f64; 2]; 2] {
        [self.scales[j].v_box, self.scales[j].a_box]
    }
}
