"""Summarise the logs of a soak split over processes (`soak --from F --tasks N --log FILE.tsv`).

    python benches/soak_summary.py soak.tsv soak2.tsv [...] > soak.md

Each log line is one task (index, method, path, outcome, seconds, cut_short, detail), written as
the task finishes, so the logs of a run that was stopped count every task that finished. Prints
the tasks covered (as index ranges), the outcome table by method and path, the slowest plans, and
every defect grouped by kind (numbers in the message replaced by #), with the task indices.
"""

import re
import sys
from collections import Counter, defaultdict

OUTCOMES = [
    "verified", "flagged", "TaskError", "Infeasible", "Memory", "not representable",
    "strict unverified", "internal error", "other error", "verdict mismatch", "panic", "overrun",
]
DEFECTS = set(OUTCOMES[6:])
COMBOS = [(m, p) for m in ("strict", "paper", "lin1983") for p in ("constrained", "unconstrained")]


def ranges(indices):
    """Sorted indices as 'a..b' ranges (b exclusive)."""
    out, start, prev = [], None, None
    for i in sorted(indices):
        if start is None:
            start = prev = i
        elif i == prev + 1:
            prev = i
        else:
            out.append(f"{start}..{prev + 1}")
            start = prev = i
    if start is not None:
        out.append(f"{start}..{prev + 1}")
    return ", ".join(out)


def main(paths):
    rows = []
    for path in paths:
        with open(path, encoding="utf-8") as f:
            for line in f:
                parts = line.rstrip("\n").split("\t")
                if parts[0] == "index" or len(parts) < 7:
                    continue
                rows.append((int(parts[0]), parts[1], parts[2], parts[3], float(parts[4]),
                             parts[5] == "true", parts[6]))
    counts = defaultdict(Counter)
    cut = Counter()
    kinds = defaultdict(list)
    for i, m, p, outcome, _, cut_short, detail in rows:
        counts[(m, p)][outcome] += 1
        cut[(m, p)] += cut_short
        if outcome in DEFECTS:
            kinds[(m, p, outcome, re.sub(r"-?\d[\d.e+-]*", "#", detail)[:160])].append(i)
    total = sum(s for *_, s, _, _ in rows)
    print(f"Soak logs {', '.join(paths)}: {len(rows)} tasks ({ranges(r[0] for r in rows)}), "
          f"plan time {total:.0f} s in all\n")
    print("| method, path | tasks | " + " | ".join(OUTCOMES) + " | cut short by time_limit |")
    print("|---|" + "---:|" * (len(OUTCOMES) + 2))
    grand = Counter()
    for c in COMBOS:
        n = sum(counts[c].values())
        grand.update(counts[c])
        cells = " | ".join(str(counts[c][o]) for o in OUTCOMES)
        print(f"| {c[0]} {c[1]} | {n} | {cells} | {cut[c]} |")
    cells = " | ".join(f"**{grand[o]}**" for o in OUTCOMES)
    print(f"| **all** | **{len(rows)}** | {cells} | **{sum(cut.values())}** |\n")
    slow = sorted(rows, key=lambda r: -r[4])[:5]
    print("Slowest: " + "; ".join(f"task {r[0]} ({r[1]} {r[2]}) {r[4]:.2f} s, {r[3]}" for r in slow)
          + "\n")
    print(f"Defects: {sum(len(v) for v in kinds.values())}\n")
    for (m, p, outcome, msg), idx in sorted(kinds.items(), key=lambda kv: -len(kv[1])):
        shown = ", ".join(map(str, idx[:8])) + (", …" if len(idx) > 8 else "")
        print(f"- {m} {p}, {outcome}, {len(idx)}: tasks {shown}: {msg}")


if __name__ == "__main__":
    main(sys.argv[1:])
