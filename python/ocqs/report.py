"""The paper's published figures (§V, Table 3), for display beside ours. Never a target: they sit
below physical floors of their own task (see docs/results.md)."""

from __future__ import annotations

from typing import Dict, List

#: Table 3 of the paper, per joint (1-based as printed).
PAPER_TABLE3: List[Dict[str, float]] = [
    dict(joint=1, assumed_time=32.481, initial_time=8.864, search_phases=4, searched_paths=40, minimized_time=5.532, compensated_time=7.167, vanished_intervals=4),
    dict(joint=2, assumed_time=32.481, initial_time=7.417, search_phases=3, searched_paths=12, minimized_time=6.126, compensated_time=7.167, vanished_intervals=2),
    dict(joint=3, assumed_time=32.481, initial_time=12.734, search_phases=4, searched_paths=60, minimized_time=5.691, compensated_time=7.167, vanished_intervals=3),
    dict(joint=4, assumed_time=32.481, initial_time=12.350, search_phases=2, searched_paths=12, minimized_time=4.886, compensated_time=7.167, vanished_intervals=3),
    dict(joint=5, assumed_time=32.481, initial_time=10.164, search_phases=2, searched_paths=10, minimized_time=5.125, compensated_time=7.167, vanished_intervals=3),
    dict(joint=6, assumed_time=32.481, initial_time=7.710, search_phases=2, searched_paths=8, minimized_time=5.154, compensated_time=7.167, vanished_intervals=3),
]
#: Total after scaling, contraction and compensation, before the search (§V).
PAPER_TIME_BEFORE_SEARCH = 14.215
#: Total after the search (§V, Table 3).
PAPER_TIME_AFTER_SEARCH = 7.167

COLUMNS = [
    ("joint", "joint", "{}"),
    ("assumed_time", "assumed", "{:.3f}"),
    ("initial_time", "initial", "{:.3f}"),
    ("search_phases", "phases", "{}"),
    ("searched_paths", "paths", "{}"),
    ("minimized_time", "minimized", "{:.3f}"),
    ("compensated_time", "compensated", "{:.3f}"),
    ("vanished_intervals", "vanished", "{}"),
]


def _cell(fmt: str, v) -> str:
    return "—" if v is None else fmt.format(v)


def format_table(rows: List[Dict], one_based: bool = False, markdown: bool = False) -> str:
    """Table 3's columns, one row per joint."""
    heads = [h for _, h, _ in COLUMNS]
    body = []
    for r in rows:
        cells = []
        for key, _, fmt in COLUMNS:
            v = r.get(key)
            if key == "joint" and v is not None and not one_based:
                v = v + 1
            cells.append(_cell(fmt, v))
        body.append(cells)
    if markdown:
        out = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
        out += ["| " + " | ".join(c) + " |" for c in body]
        return "\n".join(out)
    widths = [max(len(h), *(len(c[i]) for c in body)) for i, h in enumerate(heads)]
    line = lambda cells: "  ".join(c.rjust(w) for c, w in zip(cells, widths))  # noqa: E731
    return "\n".join([line(heads)] + [line(c) for c in body])
