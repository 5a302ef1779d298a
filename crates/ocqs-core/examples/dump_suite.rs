//! Writes the first tasks of the `strict_stats` suite with at most 20 via points (the suite of
//! `bench_nlp_suite`) as TOML task files, for the benchmark-only reference NLP
//! (`benches/reference_nlp.py`). Each file is read back and checked against its spec.
//!
//! `cargo run --release -p ocqs-core --example dump_suite -- [tasks] [dir]`
//! (defaults 40 and `target/refnlp_tasks`): writes `DIR/task_000.toml` …

#[path = "support/tasks.rs"]
mod tasks;

use ocqs_core::Task;
use std::path::PathBuf;
use tasks::strict_suite;

fn main() -> ocqs_core::Result<()> {
    let n: usize = std::env::args()
        .nth(1)
        .map_or(40, |s| s.parse().expect("tasks: a count"));
    let dir = PathBuf::from(
        std::env::args()
            .nth(2)
            .unwrap_or_else(|| "target/refnlp_tasks".into()),
    );
    std::fs::create_dir_all(&dir).expect("create the output folder");
    let tasks: Vec<Task> = strict_suite(2000)
        .into_iter()
        .map(|(s, _)| Task::new(s).expect("valid suite task"))
        .filter(|t| t.n_via() <= 20)
        .take(n)
        .collect();
    for (i, task) in tasks.iter().enumerate() {
        let file = dir.join(format!("task_{i:03}.toml"));
        std::fs::write(&file, task.to_toml()?).expect("write the task file");
        let back = Task::from_toml_file(&file)?;
        assert_eq!(back.spec(), task.spec(), "{} reads back", file.display());
    }
    println!("{} tasks written to {}", tasks.len(), dir.display());
    Ok(())
}
