//! The interior point's Newton systems solved two ways (issue 13, item 1): the planner's block
//! elimination (`strict/nlp/kkt.rs`: each block's jerks and end-condition multipliers
//! eliminated by small dense Cholesky factorisations, then a banded Cholesky of the reduced
//! system over the durations and via states) against faer's general sparse LDLᵀ of the whole
//! system (AMD ordering; symbolic analysis once, numeric factorisation and solve per
//! iteration). A measurement, not a test (the test that both solve the same system is
//! `assembled_kkt_matches_block_elimination` in `strict/nlp/ipm.rs`).
//!
//! For each task — the paper's PUMA case (kinematic limits, constrained path) and random 6-joint
//! tasks with 10, 100 and 1000 via points (seed 100, as `bench_nlp_probe`) — the full-space
//! design runs once to count its iterations and once more to capture the systems of the first,
//! a middle and the last. Each system is then solved by both methods `REPS` times (default 20):
//! the medians, the system's dimension and nonzeros (lower triangle), the entries of faer's
//! factor, and the relative difference of the two solutions. Both run single-threaded.
//!
//! `cargo run --release -p ocqs-core --example bench_kkt_faer [-- VIA...]` (`VIA`: via point
//! counts of the random tasks, default `10 100 1000`; `0` stands for the PUMA case).

#[path = "support/tasks.rs"]
mod tasks;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LdltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Par, Side};
use ocqs_core::examples::puma600_kinematic_spec;
use ocqs_core::internals::{capture_newton_systems, plan_nlp, KktSystem, NewtonSystem, NlpOptions};
use ocqs_core::Task;
use std::time::Instant;

/// Median of `reps` timings of `f`, in seconds.
fn median_time(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..reps.max(1))
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// `‖a − b‖ / ‖b‖` (Euclidean norms).
fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let d = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>();
    (d / b.iter().map(|y| y * y).sum::<f64>()).sqrt()
}

/// `b − A x` for the symmetric system given by its lower triangle.
fn residual_vec(k: &KktSystem, x: &[f64]) -> Vec<f64> {
    let mut r = k.rhs.clone();
    for &(i, j, v) in &k.entries {
        r[i] -= v * x[j];
        if i != j {
            r[j] -= v * x[i];
        }
    }
    r
}

/// `‖b − A x‖ / ‖b‖`.
fn residual(k: &KktSystem, x: &[f64]) -> f64 {
    let n2 = |v: &[f64]| v.iter().map(|y| y * y).sum::<f64>().sqrt();
    n2(&residual_vec(k, x)) / n2(&k.rhs)
}

/// Human-readable seconds (`zero pivot` for a failed factorisation's NaN).
fn fmt_time(t: f64) -> String {
    if t.is_nan() {
        "zero pivot".to_string()
    } else if t >= 1e-1 {
        format!("{:.3} s", t)
    } else if t >= 1e-4 {
        format!("{:.3} ms", t * 1e3)
    } else {
        format!("{:.1} µs", t * 1e6)
    }
}

/// faer on one system with one ordering: timings, factor size, solution.
struct FaerRun {
    symbolic: f64,
    numeric: f64,
    /// one solve
    solve: f64,
    /// refinement steps to reach the block elimination's residual (or 1e-14), and the time
    /// of the solve with them
    steps: usize,
    refined: f64,
    l_entries: usize,
    supernodal: bool,
    x: Vec<f64>,
}

/// faer's sparse LDLᵀ of `kkt` (ordering `order`, else AMD), `reps` times each part; the
/// solve refined until its residual is at most `target`; `None` when the factorisation meets a
/// zero pivot.
fn faer_run(kkt: &KktSystem, order: Option<&[usize]>, target: f64, reps: usize) -> Option<FaerRun> {
    let trip: Vec<Triplet<usize, usize, f64>> = kkt
        .entries
        .iter()
        .map(|&(i, j, v)| Triplet::new(i, j, v))
        .collect();
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(kkt.dim, kkt.dim, &trip)
        .expect("valid triplets");
    let mut inv = vec![0; kkt.dim];
    if let Some(o) = order {
        for (i, &q) in o.iter().enumerate() {
            inv[q] = i;
        }
    }
    let symbolic_of = || -> SymbolicCholesky<usize> {
        let ord = match order {
            Some(o) => SymmetricOrdering::Custom(PermRef::new_checked(o, &inv, kkt.dim)),
            None => SymmetricOrdering::Amd,
        };
        factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            ord,
            CholeskySymbolicParams::default(),
        )
        .expect("symbolic analysis")
    };
    let symbolic = median_time(reps.min(5), || drop(symbolic_of()));
    let sym = symbolic_of();
    let mut l = vec![0.0; sym.len_val()];
    let mut mem = MemBuffer::new(
        sym.factorize_numeric_ldlt_scratch::<f64>(Par::Seq, Default::default())
            .or(sym.solve_in_place_scratch::<f64>(1, Par::Seq)),
    );
    let factor = |l: &mut [f64], mem: &mut MemBuffer| {
        sym.factorize_numeric_ldlt(
            l,
            a.as_ref(),
            Side::Lower,
            LdltRegularization::default(),
            Par::Seq,
            MemStack::new(mem),
            Default::default(),
        )
        .is_ok()
    };
    if !factor(&mut l, &mut mem) {
        return None;
    }
    let numeric = median_time(reps, || {
        factor(&mut l, &mut mem);
    });
    factor(&mut l, &mut mem);
    let ldlt = LdltRef::new(&sym, &l);
    let solve_in_place = |v: &mut [f64], mem: &mut MemBuffer| {
        ldlt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(v, kkt.dim, 1),
            Par::Seq,
            MemStack::new(mem),
        )
    };
    let mut x = kkt.rhs.clone();
    let solve = median_time(reps, || {
        x.copy_from_slice(&kkt.rhs);
        solve_in_place(&mut x, &mut mem);
    });
    let mut steps = 0;
    let refine = |x: &mut Vec<f64>, mem: &mut MemBuffer| -> usize {
        x.copy_from_slice(&kkt.rhs);
        solve_in_place(x, mem);
        let mut steps = 0;
        while steps < 10 && residual(kkt, x) > target.max(1e-14) {
            let mut r = residual_vec(kkt, x);
            solve_in_place(&mut r, mem);
            x.iter_mut().zip(&r).for_each(|(xi, ri)| *xi += ri);
            steps += 1;
        }
        steps
    };
    let refined = median_time(reps, || steps = refine(&mut x, &mut mem));
    Some(FaerRun {
        symbolic,
        numeric,
        solve,
        steps,
        refined,
        l_entries: sym.len_val(),
        supernodal: matches!(sym.raw(), SymbolicCholeskyRaw::Supernodal(_)),
        x,
    })
}

/// One measured system: what the table prints.
struct Row {
    name: String,
    iteration: usize,
    iterations: usize,
    dim: usize,
    nnz: usize,
    block_factor: f64,
    block_solve: f64,
    res_block: f64,
    amd: FaerRun,
    ordered: FaerRun,
    /// relative differences from the block elimination's solution, and residuals
    rel_amd: f64,
    rel_ordered: f64,
    res_amd: f64,
    res_ordered: f64,
    delta_w: f64,
}

/// Both methods on one captured system.
fn measure(name: &str, iterations: usize, sys: &NewtonSystem, reps: usize) -> Row {
    let mut bs = sys.solver();
    assert!(bs.factor(), "the captured system factors");
    bs.solve();
    let x_block = bs.solution();
    assert_eq!(
        x_block,
        bs.recorded(),
        "the capture reproduces the iteration"
    );
    let kkt = bs.kkt();
    let block_factor = median_time(reps, || assert!(bs.factor()));
    let block_solve = median_time(reps, || bs.solve());
    let res_block = residual(&kkt, &x_block);
    // a zero pivot is reported as NaN timings
    let failed = || FaerRun {
        symbolic: f64::NAN,
        numeric: f64::NAN,
        solve: f64::NAN,
        steps: 0,
        refined: f64::NAN,
        l_entries: 0,
        supernodal: false,
        x: vec![f64::NAN; kkt.dim],
    };
    let amd = faer_run(&kkt, None, res_block, reps).unwrap_or_else(failed);
    let ordered = faer_run(&kkt, Some(&kkt.order), res_block, reps).unwrap_or_else(failed);
    Row {
        name: name.to_string(),
        iteration: sys.index(),
        iterations,
        dim: kkt.dim,
        nnz: kkt
            .entries
            .iter()
            .map(|&(i, j, _)| (i, j))
            .collect::<std::collections::HashSet<_>>()
            .len(),
        block_factor,
        block_solve,
        res_block,
        rel_amd: relative_difference(&amd.x, &x_block),
        rel_ordered: relative_difference(&ordered.x, &x_block),
        res_amd: residual(&kkt, &amd.x),
        res_ordered: residual(&kkt, &ordered.x),
        amd,
        ordered,
        delta_w: bs.delta_w().unwrap_or(f64::NAN),
    }
}

fn main() {
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let vias: Vec<usize> = {
        let a: Vec<usize> = std::env::args()
            .skip(1)
            .filter_map(|s| s.parse().ok())
            .collect();
        if a.is_empty() {
            vec![0, 10, 100, 1000]
        } else {
            a
        }
    };
    let opts = NlpOptions::default();
    let mut rows = Vec::new();
    for &nv in &vias {
        let (name, task) = if nv == 0 {
            ("PUMA".to_string(), Task::new(puma600_kinematic_spec()))
        } else {
            let spec = tasks::random_task(&mut tasks::Rng(100), 6, nv, false);
            (format!("random {nv} via"), Task::new(spec))
        };
        let task = task.expect("a valid task");
        let t0 = Instant::now();
        let (out, seen, _) = capture_newton_systems(&[], || plan_nlp(&task, None, &opts));
        let plan_time = t0.elapsed().as_secs_f64();
        let select = [0, seen / 2, seen.saturating_sub(1)];
        let (out2, seen2, systems) =
            capture_newton_systems(&select, || plan_nlp(&task, None, &opts));
        assert_eq!(seen, seen2, "the design is deterministic");
        assert_eq!(out.is_ok(), out2.is_ok());
        let (via, nj, jerks) = systems[0].size();
        eprintln!(
            "{name}: {via} via points, {nj} joints, {seen} iterations, plan {} ({}); jerks {jerks} at the first",
            fmt_time(plan_time),
            if out.is_ok() { "planned" } else { "no plan" },
        );
        for sys in &systems {
            let r = measure(&name, seen, sys, reps);
            let (m, bw) = sys.reduced();
            eprintln!(
                "  iteration {} (δ_w {:.0e}): dim {}, reduced {m} (half-bandwidth {bw}), block {} + {}, faer AMD {} + {} (+ symbolic {})",
                r.iteration,
                r.delta_w,
                r.dim,
                fmt_time(r.block_factor),
                fmt_time(r.block_solve),
                fmt_time(r.amd.numeric),
                fmt_time(r.amd.solve),
                fmt_time(r.amd.symbolic)
            );
            rows.push(r);
        }
    }
    println!("Block elimination (factor: block Hessians formed, interiors eliminated, banded Cholesky; solve: reduced right-hand side, banded solve, back substitution, eliminated steps) against faer's sparse LDLᵀ of the whole system (numeric factorisation; one solve; solve refined to the block elimination's residual). Medians of {reps}.");
    println!();
    println!("| task | iteration | dim | nnz (lower) | block: factor | block: solve | faer AMD: symbolic | numeric | solve | refined solve (steps) | factor entries (fill) | faer block order: numeric | solve | factor entries | faer AMD / block (numeric + refined solve) | rel. diff. AMD / block order | residual block / AMD / block order |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let (a, o) = (&r.amd, &r.ordered);
        println!(
            "| {} | {} of {} | {} | {} | {} | {} | {} | {} | {} | {} ({}) | {} ({:.1}×, {}) | {} | {} | {} | {:.2} | {:.0e} / {:.0e} | {:.0e} / {:.0e} / {:.0e} |",
            r.name,
            r.iteration,
            r.iterations,
            r.dim,
            r.nnz,
            fmt_time(r.block_factor),
            fmt_time(r.block_solve),
            fmt_time(a.symbolic),
            fmt_time(a.numeric),
            fmt_time(a.solve),
            fmt_time(a.refined),
            a.steps,
            a.l_entries,
            a.l_entries as f64 / r.nnz as f64,
            if a.supernodal { "supernodal" } else { "simplicial" },
            fmt_time(o.numeric),
            fmt_time(o.solve),
            o.l_entries,
            (a.numeric + a.refined) / (r.block_factor + r.block_solve),
            r.rel_amd,
            r.rel_ordered,
            r.res_block,
            r.res_amd,
            r.res_ordered,
        );
    }
}
