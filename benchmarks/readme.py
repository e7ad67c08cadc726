"""The README's generated tables, from the committed results (no env steps).

    python -m benchmarks.readme           # rewrite the generated blocks of README.md
    python -m benchmarks.readme --check   # exit 1 if README.md differs from the results

Each block sits between ``<!-- generated: NAME -->`` and ``<!-- end: NAME -->`` in README.md and
is rebuilt from the JSON its benchmark committed (:data:`SOURCES`). ``tests/test_readme.py``
checks that the README and the JSON agree.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
FIGURES = ROOT / "benchmarks" / "figures"

#: block name -> the committed result it is built from
SOURCES = {
    "convergence": FIGURES / "convergence" / "convergence.json",
    "speed": FIGURES / "speed" / "speed.json",
    "bench": FIGURES / "bench" / "results.json",
    "suite": FIGURES / "suite" / "results.json",
    "robustness": FIGURES / "robustness" / "robustness.json",
}


def _load(name: str) -> Any:
    return json.loads(SOURCES[name].read_text())


def _convergence() -> str:
    from benchmarks.convergence import tables

    return tables(_load("convergence"))


def _speed() -> str:
    from benchmarks.speed import print_table

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        print_table(_load("speed"))
    return buf.getvalue().strip()


def _bench() -> str:
    from agents.bench import summarize_run, table, upgrade

    res = upgrade(_load("bench"))
    target = res["meta"]["settings"]["target_mm"] * 1e-3
    return table(summarize_run(res)["default"], target)


def _suite() -> str:
    from agents.suite import suite_markdown

    return suite_markdown(_load("suite")).strip()


def _robustness() -> str:
    res = _load("robustness")
    table = res["rms_true_m"]
    methods = list(table)
    variants = list(res["variants"])
    trials = res["settings"]["trials"]
    lines = [
        f"RMS at trial {trials} [mm], tuned on the default plant:",
        "",
        "| variant (suite task) | " + " | ".join(methods) + " |",
        "|---|" + "---:|" * len(methods),
    ]
    for v in variants:
        lines.append(
            f"| {v} | " + " | ".join(f"{1e3 * table[m][v][-1]:.3f}" for m in methods) + " |"
        )
    return "\n".join(lines)


BLOCKS: dict[str, Callable[[], str]] = {
    "convergence": _convergence,
    "speed": _speed,
    "bench": _bench,
    "suite": _suite,
    "robustness": _robustness,
}


def _pattern(name: str) -> re.Pattern[str]:
    return re.compile(
        rf"(<!-- generated: {re.escape(name)} -->\n)(.*?)(<!-- end: {re.escape(name)} -->)",
        re.DOTALL,
    )


def blocks_in(text: str) -> dict[str, str]:
    """The generated blocks of a README text: {name: content}."""
    out = {}
    for name in BLOCKS:
        m = _pattern(name).search(text)
        if m is not None:
            out[name] = m.group(2)
    return out


def render(text: str) -> str:
    """``text`` with every generated block rebuilt; a missing marker is an error."""
    for name, build in BLOCKS.items():
        pat = _pattern(name)
        if not pat.search(text):
            raise ValueError(f"README.md has no block '<!-- generated: {name} -->'")
        text = pat.sub(lambda m, b=build: m.group(1) + b() + "\n" + m.group(3), text)
    return text


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only compare; exit 1 on a difference")
    args = ap.parse_args(argv)
    old = README.read_text()
    new = render(old)
    if args.check:
        differ = [n for n, c in blocks_in(new).items() if blocks_in(old).get(n) != c]
        if differ:
            print(f"README.md differs from the committed results in: {', '.join(differ)}")
            return 1
        print("README.md agrees with the committed results")
        return 0
    README.write_text(new)
    print(f"rewrote {len(BLOCKS)} blocks of {README}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
