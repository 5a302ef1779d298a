//! A soak (issue 17, item 7): many random small tasks at any scale through every method and
//! both path modes, in release, counting outcomes. A benchmark script, not CI.
//!
//! ```text
//! cargo run --release -p ocqs-core --example soak -- [--from 0] --tasks 100000 --seed 1
//!     [--threads 1] [--time-limit 10] [--hang 60] [--max-seconds S] [--out soak.md]
//!     [--log soak.tsv] [--only I[,J...] [--combo K]]
//! ```
//!
//! `--from F` runs tasks `F..tasks`: a run split over processes (task i depends on the seed and
//! i alone); `benches/soak_summary.py` sums their logs.
//!
//! Task i is `hostile::small_task` (the harnesses' definition: 1–3 joints, 2–5 via points,
//! limits log-uniform over 12 decades around a base scale spanning 12, moving boundaries in
//! 30 % of cases) drawn from a stream seeded by (seed, i) alone, planned with combination
//! i mod 6 of (strict, paper, lin1983) × (constrained, unconstrained), under `catch_unwind`.
//! `--only I` re-runs task I alone and prints its task file and everything about its outcome;
//! `--combo K` plans it with combination K (0–5, the table's row order) instead.
//!
//! Outcomes: verified; flagged (the verification reports violations: honest for paper and
//! lin1983); a typed error (`TaskError`, `Infeasible`, `Memory`). Defects: a strict plan that
//! is not verified, an error whose message starts with "internal", any other error, a panic, a
//! reported verification that differs from `verify` re-run on the returned trajectory (an
//! unflagged violation), a plan running past `--hang` seconds (its `time_limit` is
//! `--time-limit`). Outcomes of plans cut short by the time limit depend on the machine's speed;
//! the tasks do not.

#[path = "../tests/support/hostile.rs"]
mod hostile;

use hostile::PlanOutcome;
use ocqs_core::{Error, Method, PathMode, PlanOptions, Task};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::panic::{self, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The six combinations, task i taking `COMBOS[i % 6]`.
const COMBOS: [(Method, PathMode); 6] = [
    (Method::Strict, PathMode::Constrained),
    (Method::Strict, PathMode::Unconstrained),
    (Method::Paper, PathMode::Constrained),
    (Method::Paper, PathMode::Unconstrained),
    (Method::Lin1983, PathMode::Constrained),
    (Method::Lin1983, PathMode::Unconstrained),
];

/// The outcome classes, in the table's column order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Class {
    Verified,
    Flagged,
    TaskError,
    Infeasible,
    Memory,
    /// A strict plan refused by its check by less than double precision resolves at its scale
    /// (`strict/representable.rs`): an `Infeasible`, counted apart so that it is seen.
    Unrepresentable,
    // defects from here on
    StrictUnverified,
    Internal,
    OtherError,
    Unflagged,
    Panic,
    Overrun,
}

const CLASSES: [(Class, &str); 12] = [
    (Class::Verified, "verified"),
    (Class::Flagged, "flagged"),
    (Class::TaskError, "TaskError"),
    (Class::Infeasible, "Infeasible"),
    (Class::Memory, "Memory"),
    (Class::Unrepresentable, "not representable"),
    (Class::StrictUnverified, "strict unverified"),
    (Class::Internal, "internal error"),
    (Class::OtherError, "other error"),
    (Class::Unflagged, "verdict mismatch"),
    (Class::Panic, "panic"),
    (Class::Overrun, "overrun"),
];

impl Class {
    fn is_defect(self) -> bool {
        self >= Class::StrictUnverified
    }
}

/// One task's record.
struct Record {
    index: usize,
    combo: usize,
    class: Class,
    seconds: f64,
    /// The time limit stopped a search (the plan's note says so).
    cut_short: bool,
    /// One line: the error, the defect, or the plan's duration.
    detail: String,
}

struct Args {
    /// the first task index: a run split over processes covers `from..tasks` each
    from: usize,
    tasks: usize,
    seed: u64,
    threads: usize,
    time_limit: f64,
    hang: f64,
    max_seconds: f64,
    out: Option<String>,
    log: Option<String>,
    only: Option<Vec<usize>>,
    /// With `--only`: plan with this combination instead of i mod 6.
    combo: Option<usize>,
}

fn parse_args() -> Args {
    let mut a = Args {
        from: 0,
        tasks: 1000,
        seed: 1,
        threads: 1,
        time_limit: 10.0,
        hang: 60.0,
        max_seconds: f64::INFINITY,
        out: None,
        log: None,
        only: None,
        combo: None,
    };
    let mut it = std::env::args().skip(1);
    let usage =
        "usage: soak [--from F] [--tasks N] [--seed S] [--threads T] [--time-limit SECONDS] \
                 [--hang SECONDS] [--max-seconds S] [--out FILE.md] [--log FILE.tsv] \
                 [--only I[,J...] [--combo 0-5]]";
    while let Some(flag) = it.next() {
        let mut value = || {
            it.next().unwrap_or_else(|| {
                eprintln!("{flag} needs a value\n{usage}");
                std::process::exit(2)
            })
        };
        fn num<T: std::str::FromStr>(flag: &str, s: String) -> T {
            s.parse().unwrap_or_else(|_| {
                eprintln!("{flag}: not a number: {s:?}");
                std::process::exit(2)
            })
        }
        match flag.as_str() {
            "--from" => a.from = num(&flag, value()),
            "--tasks" => a.tasks = num(&flag, value()),
            "--seed" => a.seed = num(&flag, value()),
            "--threads" => a.threads = num::<usize>(&flag, value()).max(1),
            "--time-limit" => a.time_limit = num(&flag, value()),
            "--hang" => a.hang = num(&flag, value()),
            "--max-seconds" => a.max_seconds = num(&flag, value()),
            "--out" => a.out = Some(value()),
            "--log" => a.log = Some(value()),
            "--only" => a.only = Some(value().split(',').map(|s| num(&flag, s.into())).collect()),
            "--combo" => a.combo = Some(num::<usize>(&flag, value()) % COMBOS.len()),
            "-h" | "--help" => {
                println!("{usage}");
                std::process::exit(0)
            }
            other => {
                eprintln!("unknown argument {other:?}\n{usage}");
                std::process::exit(2)
            }
        }
    }
    a
}

fn combo_name(c: usize) -> String {
    let (m, p) = COMBOS[c];
    format!("{} {}", m.as_str(), path_name(p))
}

fn path_name(p: PathMode) -> &'static str {
    match p {
        PathMode::Constrained => "constrained",
        PathMode::Unconstrained => "unconstrained",
    }
}

thread_local! {
    /// Where the last panic on this thread happened (set by the hook, read after catch_unwind).
    static PANIC_AT: RefCell<String> = const { RefCell::new(String::new()) };
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    let msg = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(non-string payload)".into());
    let at = PANIC_AT.with(|p| p.borrow().clone());
    format!("panic at {at}: {}", msg.lines().next().unwrap_or(""))
}

fn error_class(e: &Error) -> (Class, String) {
    let msg = match e {
        Error::Task { message, .. }
        | Error::Infeasible { message, .. }
        | Error::Memory { message, .. } => message.as_str(),
        Error::Interrupted => "",
    };
    let class = if msg.starts_with("internal") {
        Class::Internal
    } else if msg.starts_with("not representable") {
        Class::Unrepresentable
    } else {
        match e {
            Error::Task { .. } => Class::TaskError,
            Error::Infeasible { .. } => Class::Infeasible,
            Error::Memory { .. } => Class::Memory,
            Error::Interrupted => Class::OtherError,
        }
    };
    (class, one_line(&e.to_string()))
}

/// Set by `--only`: a task shown alone keeps its whole message.
static FULL_DETAIL: AtomicBool = AtomicBool::new(false);

fn one_line(s: &str) -> String {
    let s = s.split_whitespace().collect::<Vec<_>>().join(" ");
    if s.chars().count() > 200 && !FULL_DETAIL.load(Ordering::Relaxed) {
        s.chars().take(200).collect::<String>() + "…"
    } else {
        s
    }
}

/// Plan task `index` and classify it (never panics).
fn run_one(args: &Args, index: usize) -> Record {
    let combo = args.combo.unwrap_or(index % COMBOS.len());
    let (method, path) = COMBOS[combo];
    let start = Instant::now();
    let outcome = panic::catch_unwind(AssertUnwindSafe(|| {
        let task = match Task::new(hostile::soak_task(args.seed, index)) {
            Ok(t) => t,
            Err(e) => {
                let (class, d) = error_class(&e);
                return (class, format!("Task::new: {d}"), false);
            }
        };
        let opts = PlanOptions::new(method, path).time_limit(Some(args.time_limit));
        match hostile::check_plan(&task, &opts) {
            Err(defect) => {
                let class = if defect.starts_with("reported verification differs") {
                    Class::Unflagged
                } else {
                    Class::OtherError
                };
                (class, one_line(&defect), false)
            }
            Ok(c) => match (c.outcome, c.error, c.result) {
                (PlanOutcome::TypedError, Some(e), _) => {
                    let (class, d) = error_class(&e);
                    (class, d, false)
                }
                (outcome, _, Some(r)) => {
                    let cut = r.notes.iter().any(|n| n.contains("time_limit"));
                    let class = match outcome {
                        PlanOutcome::Verified => Class::Verified,
                        PlanOutcome::Flagged => Class::Flagged,
                        _ => Class::StrictUnverified,
                    };
                    let mut d = format!("{:.6e} s", r.duration);
                    if !r.verification.ok {
                        let v = &r.verification.violations;
                        let _ = write!(d, ", {} violations", v.len());
                        if let Some(v) = v.first() {
                            let _ = write!(
                                d,
                                " (first: {:?} of joint {} at t = {:.6e}: {:.6e} against {:.6e})",
                                v.quantity, v.joint, v.time, v.value, v.limit
                            );
                        }
                    }
                    (class, d, cut)
                }
                (o, _, None) => (
                    Class::OtherError,
                    format!("outcome {o:?} without a plan"),
                    false,
                ),
            },
        }
    }));
    let seconds = start.elapsed().as_secs_f64();
    let (mut class, mut detail, cut_short) = match outcome {
        Ok(x) => x,
        Err(payload) => (Class::Panic, panic_message(&*payload), false),
    };
    if seconds > args.hang && !class.is_defect() {
        detail = format!(
            "ran {seconds:.1} s (time_limit {} s, --hang {} s); outcome {detail}",
            args.time_limit, args.hang
        );
        class = Class::Overrun;
    }
    Record {
        index,
        combo,
        class,
        seconds,
        cut_short,
        detail,
    }
}

/// Print everything about task `index`: its task file, the combination, the outcome.
fn show_one(args: &Args, index: usize) {
    let spec = hostile::soak_task(args.seed, index);
    println!(
        "# task {index} of seed {}: {}",
        args.seed,
        combo_name(args.combo.unwrap_or(index % COMBOS.len()))
    );
    match Task::new(spec.clone()) {
        Ok(t) => match t.to_toml() {
            Ok(s) => println!("{s}"),
            Err(e) => println!("(to_toml: {e})\n{spec:?}"),
        },
        Err(e) => println!("(Task::new: {e})\n{spec:?}"),
    }
    let r = run_one(args, index);
    println!(
        "outcome: {} in {:.3} s{}\n{}",
        class_name(r.class),
        r.seconds,
        if r.cut_short {
            " (time_limit reached)"
        } else {
            ""
        },
        r.detail
    );
}

fn class_name(c: Class) -> &'static str {
    CLASSES
        .iter()
        .find(|(k, _)| *k == c)
        .map_or("?", |(_, n)| n)
}

fn summary(args: &Args, records: &[Record], wall: f64, commit: &str) -> String {
    let mut s = String::new();
    let n = records.len();
    let _ = writeln!(
        s,
        "Soak: {n} tasks, seed {}, {} thread(s), time_limit {} s per plan, commit {commit}\n",
        args.seed, args.threads, args.time_limit
    );
    if args.from + n < args.tasks {
        let _ = writeln!(
            s,
            "(--max-seconds {} reached: tasks {}..{} of {}..{} asked for, every one finished)\n",
            args.max_seconds,
            args.from,
            args.from + n,
            args.from,
            args.tasks
        );
    }
    let _ = writeln!(
        s,
        "Wall time {:.1} s ({:.2} tasks/s; plan time {:.1} s in all, mean {:.3} s, median {:.3} s)\n",
        wall,
        n as f64 / wall.max(1e-9),
        records.iter().map(|r| r.seconds).sum::<f64>(),
        records.iter().map(|r| r.seconds).sum::<f64>() / n.max(1) as f64,
        median(records.iter().map(|r| r.seconds).collect()),
    );
    // counts per combination × class
    let mut counts = vec![BTreeMap::<Class, usize>::new(); COMBOS.len()];
    let mut cut = vec![0usize; COMBOS.len()];
    for r in records {
        *counts[r.combo].entry(r.class).or_default() += 1;
        cut[r.combo] += r.cut_short as usize;
    }
    let shown: Vec<(Class, &str)> = CLASSES
        .iter()
        .copied()
        .filter(|(c, _)| !c.is_defect() || counts.iter().any(|m| m.contains_key(c)))
        .collect();
    let _ = write!(s, "| method, path | tasks |");
    for (_, name) in &shown {
        let _ = write!(s, " {name} |");
    }
    let _ = writeln!(s, " defects | cut short by time_limit |");
    let _ = writeln!(s, "|---|---:|{}---:|---:|", "---:|".repeat(shown.len()));
    let mut totals = BTreeMap::<Class, usize>::new();
    for c in 0..COMBOS.len() {
        let tasks: usize = counts[c].values().sum();
        let _ = write!(s, "| {} | {tasks} |", combo_name(c));
        for (k, _) in &shown {
            let v = counts[c].get(k).copied().unwrap_or(0);
            *totals.entry(*k).or_default() += v;
            let _ = write!(s, " {v} |");
        }
        let d: usize = counts[c]
            .iter()
            .filter(|(k, _)| k.is_defect())
            .map(|(_, v)| v)
            .sum();
        let _ = writeln!(s, " {d} | {} |", cut[c]);
    }
    let _ = write!(s, "| **all** | **{n}** |");
    for (k, _) in &shown {
        let _ = write!(s, " **{}** |", totals.get(k).copied().unwrap_or(0));
    }
    let defects: Vec<&Record> = records.iter().filter(|r| r.class.is_defect()).collect();
    let _ = writeln!(
        s,
        " **{}** | **{}** |\n",
        defects.len(),
        cut.iter().sum::<usize>()
    );
    if defects.is_empty() {
        let _ = writeln!(s, "Defects: none.\n");
    } else {
        let _ = writeln!(
            s,
            "Defects ({}; reproduce with `--seed {} --only I`), by kind (numbers in the message \
             replaced by #):\n",
            defects.len(),
            args.seed
        );
        groups(&mut s, &defects);
        if defects.len() <= FULL_LIST {
            let _ = writeln!(s, "Every defect:\n");
            for r in &defects {
                let _ = writeln!(
                    s,
                    "- task {} ({}): {}: {}",
                    r.index,
                    combo_name(r.combo),
                    class_name(r.class),
                    r.detail
                );
            }
            let _ = writeln!(s);
        } else {
            let _ = writeln!(
                s,
                "(more than {FULL_LIST} defects: the full list is in `--log`, one line per task)\n"
            );
        }
    }
    let errors: Vec<&Record> = records
        .iter()
        .filter(|r| {
            matches!(
                r.class,
                Class::TaskError | Class::Infeasible | Class::Memory | Class::Unrepresentable
            )
        })
        .collect();
    if !errors.is_empty() {
        let _ = writeln!(s, "Typed errors, by kind:\n");
        groups(&mut s, &errors);
    }
    let mut slow: Vec<&Record> = records.iter().collect();
    slow.sort_by(|a, b| b.seconds.total_cmp(&a.seconds));
    let _ = writeln!(s, "Slowest tasks:\n");
    for r in slow.iter().take(5) {
        let _ = writeln!(
            s,
            "- task {} ({}): {:.2} s, {}{}",
            r.index,
            combo_name(r.combo),
            r.seconds,
            class_name(r.class),
            if r.cut_short {
                ", cut short by time_limit"
            } else {
                ""
            }
        );
    }
    s
}

/// Defects listed one by one up to this many; above it, by kind only.
const FULL_LIST: usize = 40;

/// A message with its numbers replaced by `#`, to group messages that differ only in them.
fn signature(detail: &str) -> String {
    let mut out = String::new();
    let mut chars = detail.chars().peekable();
    let mut prev = ' ';
    while let Some(c) = chars.next() {
        if c.is_ascii_digit() && !(prev.is_alphanumeric() || prev == '_') {
            while chars
                .peek()
                .is_some_and(|&d| d.is_ascii_digit() || matches!(d, '.' | 'e' | 'E' | '-' | '+'))
            {
                chars.next();
            }
            if out.ends_with('-') {
                out.pop();
            }
            out.push('#');
            prev = '#';
        } else {
            out.push(c);
            prev = c;
        }
    }
    // a long message is cut at 200 characters: group on its beginning
    out.chars().take(100).collect()
}

/// A table of `records` grouped by (combination, class, signature): count, first indices, an
/// example message.
fn groups(s: &mut String, records: &[&Record]) {
    let mut by: BTreeMap<(usize, Class, String), Vec<&Record>> = BTreeMap::new();
    for r in records {
        by.entry((r.combo, r.class, signature(&r.detail)))
            .or_default()
            .push(r);
    }
    let mut rows: Vec<_> = by.into_iter().collect();
    rows.sort_by(|a, b| (a.0 .0, b.1.len()).cmp(&(b.0 .0, a.1.len())));
    let _ = writeln!(
        s,
        "| method, path | outcome | count | tasks | message (first task) |"
    );
    let _ = writeln!(s, "|---|---|---:|---|---|");
    for ((combo, class, _), rs) in rows {
        let idx: Vec<String> = rs.iter().take(5).map(|r| r.index.to_string()).collect();
        let more = if rs.len() > 5 { ", …" } else { "" };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {}{more} | {} |",
            combo_name(combo),
            class_name(class),
            rs.len(),
            idx.join(", "),
            rs[0].detail.replace('|', "\\|")
        );
    }
    let _ = writeln!(s);
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The commit the soak runs on (`+dirty` when the work tree has changes).
fn commit() -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let head = git(&["rev-parse", "--short=10", "HEAD"]).unwrap_or_else(|| "unknown".into());
    match git(&["status", "--porcelain", "--untracked-files=no"]) {
        Some(s) if !s.is_empty() => head + "+dirty",
        _ => head,
    }
}

fn main() {
    let args = parse_args();
    // the planners' own parallel stages use rayon's global pool: no more threads than asked
    rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build_global()
        .expect("the global rayon pool is built once");
    // a panic is recorded where it happened and reported in the table, not printed as it unwinds
    panic::set_hook(Box::new(|info| {
        let at = info
            .location()
            .map(|l| format!("{}:{}", l.file(), l.line()))
            .unwrap_or_default();
        PANIC_AT.with(|p| *p.borrow_mut() = at);
    }));
    if let Some(only) = &args.only {
        FULL_DETAIL.store(true, Ordering::Relaxed);
        for &i in only {
            show_one(&args, i);
        }
        return;
    }

    let next = AtomicUsize::new(args.from);
    let done = AtomicUsize::new(0);
    let finished = AtomicBool::new(false);
    // per worker: the task it is planning and since when (the watchdog reads it)
    let running: Vec<Mutex<Option<(usize, Instant)>>> =
        (0..args.threads).map(|_| Mutex::new(None)).collect();
    let records = Mutex::new(Vec::with_capacity(args.tasks));
    let log = args.log.as_ref().map(|p| {
        let mut f = std::fs::File::create(p).unwrap_or_else(|e| {
            eprintln!("--log {p}: {e}");
            std::process::exit(2)
        });
        use std::io::Write;
        let _ = writeln!(
            f,
            "index\tmethod\tpath\toutcome\tseconds\tcut_short\tdetail"
        );
        Mutex::new(f)
    });
    // read before the run: a commit made while it runs is not the code that ran
    let commit = commit();
    let t0 = Instant::now();
    std::thread::scope(|scope| {
        let mut workers = Vec::new();
        for slot in &running {
            let (next, done, records, log, args) = (&next, &done, &records, &log, &args);
            workers.push(scope.spawn(move || loop {
                // past --max-seconds no task is started: the tasks run are 0..k, every one finished
                if t0.elapsed().as_secs_f64() >= args.max_seconds {
                    break;
                }
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= args.tasks {
                    break;
                }
                *slot.lock().unwrap() = Some((i, Instant::now()));
                let r = run_one(args, i);
                *slot.lock().unwrap() = None;
                if let Some(f) = log {
                    use std::io::Write;
                    let (m, p) = COMBOS[r.combo];
                    let _ = writeln!(
                        f.lock().unwrap(),
                        "{}\t{}\t{}\t{}\t{:.4}\t{}\t{}",
                        r.index,
                        m.as_str(),
                        path_name(p),
                        class_name(r.class),
                        r.seconds,
                        r.cut_short,
                        r.detail
                    );
                }
                if r.class.is_defect() {
                    eprintln!(
                        "DEFECT task {} ({}): {}: {}",
                        r.index,
                        combo_name(r.combo),
                        class_name(r.class),
                        r.detail
                    );
                }
                records.lock().unwrap().push(r);
                done.fetch_add(1, Ordering::SeqCst);
            }));
        }
        // the watchdog: a progress line every 30 s, and every task running past --hang named
        // (again at each further multiple of it) while it runs
        let (done, finished, running, args) = (&done, &finished, &running, &args);
        scope.spawn(move || {
            let mut last_progress = Instant::now();
            let mut warned: BTreeMap<usize, u64> = BTreeMap::new();
            while !finished.load(Ordering::SeqCst) {
                std::thread::sleep(Duration::from_millis(250));
                for slot in running {
                    if let Some((i, since)) = *slot.lock().unwrap() {
                        let s = since.elapsed().as_secs_f64();
                        let k = (s / args.hang) as u64;
                        if k >= 1 && warned.get(&i) != Some(&k) {
                            warned.insert(i, k);
                            eprintln!(
                                "WATCHDOG task {i} ({}) running for {s:.0} s",
                                combo_name(i % 6)
                            );
                        }
                    }
                }
                if last_progress.elapsed() >= Duration::from_secs(30) {
                    last_progress = Instant::now();
                    let d = done.load(Ordering::SeqCst);
                    let el = t0.elapsed().as_secs_f64();
                    eprintln!(
                        "progress: {d}/{} tasks in {el:.0} s ({:.2}/s)",
                        args.tasks.saturating_sub(args.from),
                        d as f64 / el
                    );
                }
            }
        });
        // wait for the workers, then stop the watchdog
        for w in workers {
            w.join().expect("a worker catches every panic of a plan");
        }
        finished.store(true, Ordering::SeqCst);
    });
    let wall = t0.elapsed().as_secs_f64();
    let mut records = records.into_inner().unwrap();
    records.sort_by_key(|r| r.index);
    let text = summary(&args, &records, wall, &commit);
    println!("{text}");
    if let Some(p) = &args.out {
        if let Err(e) = std::fs::write(p, &text) {
            eprintln!("--out {p}: {e}");
            std::process::exit(2)
        }
    }
    let defects = records.iter().filter(|r| r.class.is_defect()).count();
    std::process::exit(if defects == 0 { 0 } else { 1 });
}
