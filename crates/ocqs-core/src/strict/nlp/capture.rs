//! The interior point's Newton systems, captured for measurement (`examples/bench_kkt_faer.rs`:
//! the block elimination of `kkt.rs` against a general sparse factorisation of the same
//! systems; the tests check that both solve the same system).
//!
//! While [`capture`] runs its closure, `ipm::solve` hands every iteration's system to
//! [`record`] (the iterate, the regularisation the factorisation started from, the barrier
//! targets of the direction taken, and that direction); the selected ones are kept. Nothing is
//! kept, and nothing the iteration computes changes, when no capture is running.

use super::ipm::{Direction, Iterate, Solver};
use super::problem::Problem;
use std::cell::RefCell;

/// A running capture: which systems to keep (by their index in the order of the iterations),
/// how many were seen, and the kept ones.
struct Capture {
    select: Vec<usize>,
    seen: usize,
    systems: Vec<NewtonSystem>,
}

thread_local! {
    static CAPTURE: RefCell<Option<Capture>> = const { RefCell::new(None) };
}

/// Run `f` (a plan or a design, on this thread) and keep the Newton systems of the interior
/// point's iterations numbered `select` (counted from zero over every solve `f` makes, in
/// order). Returns `f`'s result, the number of iterations seen and the kept systems.
pub fn capture<R>(select: &[usize], f: impl FnOnce() -> R) -> (R, usize, Vec<NewtonSystem>) {
    CAPTURE.with(|c| {
        *c.borrow_mut() = Some(Capture {
            select: select.to_vec(),
            seen: 0,
            systems: Vec::new(),
        })
    });
    let r = f();
    let cap = CAPTURE
        .with(|c| c.borrow_mut().take())
        .expect("the capture is still there");
    (r, cap.seen, cap.systems)
}

/// Hand the system of an iteration to the running capture, if any: problem `p`, iterate `it`,
/// the regularisation `factorise` was given, the barrier targets and the direction solved.
pub(super) fn record(
    p: &Problem,
    it: &Iterate,
    delta_prev: f64,
    (ml, mu): (&[f64], &[f64]),
    dir: &Direction,
) {
    CAPTURE.with(|c| {
        let mut c = c.borrow_mut();
        let Some(cap) = c.as_mut() else { return };
        if cap.select.contains(&cap.seen) {
            cap.systems.push(NewtonSystem {
                p: p.clone(),
                it: it.clone(),
                delta_prev,
                ml: ml.to_vec(),
                mu: mu.to_vec(),
                dir: dir.clone(),
                index: cap.seen,
            });
        }
        cap.seen += 1;
    });
}

/// One iteration's Newton system: enough to factor and solve it again exactly as the interior
/// point did ([`NewtonSystem::solver`]), or to assemble it whole ([`BlockSolver::kkt`]).
#[derive(Clone, Debug)]
pub struct NewtonSystem {
    p: Problem,
    it: Iterate,
    delta_prev: f64,
    ml: Vec<f64>,
    mu: Vec<f64>,
    /// the direction the interior point took, in the unknowns of `x`
    dir: Direction,
    index: usize,
}

impl NewtonSystem {
    /// The iteration's number in the capture.
    pub fn index(&self) -> usize {
        self.index
    }
    /// Via points, joints and jerks (constant-jerk pieces over every block) of the problem.
    pub fn size(&self) -> (usize, usize, usize) {
        (self.p.nseg + 1, self.p.nj, self.p.n_u)
    }
    /// Dimension and half-bandwidth of the reduced (banded) system over the durations and via
    /// states.
    pub fn reduced(&self) -> (usize, usize) {
        (self.p.reduced_size(), self.p.reduced_bandwidth())
    }
    /// A solver of this system with the interior point's own linear algebra (the rows already
    /// evaluated at the iterate, as they are when the iteration factors).
    pub fn solver(&self) -> BlockSolver<'_> {
        let mut sv = Solver::new(&self.p);
        sv.evaluate(&self.it.x);
        BlockSolver {
            sv,
            sys: self,
            dir: Direction::default(),
            delta_w: None,
        }
    }
}

/// The block elimination of one captured system ([`NewtonSystem::solver`]).
pub struct BlockSolver<'a> {
    sv: Solver<'a>,
    sys: &'a NewtonSystem,
    dir: Direction,
    delta_w: Option<f64>,
}

impl BlockSolver<'_> {
    /// Factor as the iteration did: the block Hessians formed and their interiors eliminated,
    /// the banded reduced system factored (regularised until definite). `false` on failure.
    pub fn factor(&mut self) -> bool {
        self.delta_w = self.sv.factorise(&self.sys.it, self.sys.delta_prev);
        self.delta_w.is_some()
    }
    /// The direction from the factors of [`Self::factor`]: the reduced right-hand side, the
    /// banded solve, the back substitution into every block and the eliminated steps (slacks,
    /// row and bound multipliers).
    pub fn solve(&mut self) {
        let s = self.sys;
        self.sv.direction(&s.it, &s.ml, &s.mu, &mut self.dir);
    }
    /// The regularisation of the durations and via states [`Self::factor`] used.
    pub fn delta_w(&self) -> Option<f64> {
        self.delta_w
    }
    /// The solution of [`Self::solve`] in the unknowns of [`Self::kkt`].
    pub fn solution(&self) -> Vec<f64> {
        self.sv.kkt_solution(&self.dir)
    }
    /// The interior point's own direction of the captured iteration, in the same unknowns
    /// (equal to [`Self::solution`] bit for bit: the capture reproduces the iteration).
    pub fn recorded(&self) -> Vec<f64> {
        self.sv.kkt_solution(&self.sys.dir)
    }
    /// The whole system solved, assembled (after [`Self::factor`], which fixes the
    /// regularisations).
    pub fn kkt(&mut self) -> KktSystem {
        let s = self.sys;
        let dw = self.delta_w.expect("factor() succeeded before kkt()");
        self.sv.assemble(&s.it, (&s.ml, &s.mu), dw)
    }
}

/// A Newton system assembled whole: symmetric, of dimension `dim`, over the primal unknowns
/// (durations, free via states, jerks: the first `primal`) and the end-condition multipliers.
#[derive(Clone, Debug)]
pub struct KktSystem {
    /// the number of unknowns
    pub dim: usize,
    /// how many of them are primal (the rest are multipliers)
    pub primal: usize,
    /// `(row, column, value)` of the lower triangle, to be summed where repeated
    pub entries: Vec<(usize, usize, f64)>,
    /// the right-hand side
    pub rhs: Vec<f64>,
    /// the block elimination's pivot order (a permutation of the unknowns): block by block its
    /// jerks then its end-condition multipliers, then the durations and via states in the
    /// banded system's order
    pub order: Vec<usize>,
}
