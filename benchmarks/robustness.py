"""How the ATSG survives a detector's faults: drop a share of the true detections, add false ones, build,
and count the manuals whose ATSG is exactly the true one.

    .venv/bin/python benchmarks/robustness.py                    # 240 manuals, 4 families, ~1-2 min
    .venv/bin/python benchmarks/robustness.py --quick            # 60 manuals, a smoke run
    .venv/bin/python benchmarks/robustness.py --manuals 400 --repeats 2 --png docs/robustness.png

The manuals come from four families, in equal shares: the three bundled ``atsg synth`` products
(office-chair, stool, bookshelf; one manual per seed, its truth detections and true units read from the
generator, drawn at a low ``--dpi`` because visibility needs the renderer; cached in the temp folder
under a key of the generator's sources) and ``modules``, the larger detection manuals of
``benchmarks/synth_manuals.py`` (10 to 26 images; their planted false detections are taken out, their
true units are the build of the manual as planted, which the method corrects exactly).

A perturbation of one manual, seeded by (``--seed``, manual, cell, repeat):
- **drop** ``round(d * n)`` of its ``n`` true detections, chosen at random: parts the detector missed;
- **add** ``round(f * n)`` false ones: a random catalog type at a random place in a random step image
  (the size of a true box of that type, if the manual has one), inserted at a random position in the
  image's list, as an inset repeating a part makes a detector report;
- **scores**: the true detections score U(0.5, 1.0), the false ones U(0.25, 0.75) (``--false-score``):
  lower on average, but not always, so the count check (which removes the weakest excess instance) can err.
``--false-types image`` draws a false label from the types the image truly shows, as an inset repeating
one of its parts would, instead of from the whole catalog.

**The paper's condition** ("the method succeeds whenever each image shows at least one unassembled part")
is read as C1: every step image in which the truth shows a new, not yet assembled part (what the method
reads as a new part instance, ``Fate.NEW`` in the truth build) keeps at least one of them after the drop.
Images that only join built assemblies (the chair's last step) show none, and need none. Where C1 holds
but the ATSG is still wrong, three stronger conditions, each on top of the one before, say why:
C2, every such image keeps a new part of *each type* it shows new; C3, every image keeps a detection of
each assembly it shows (its main part, or a body part it holds), so that the image still sees it;
C4, no dropped new part is of a type that a later image joins or shows (the count check re-adds a
missing part after the last unit of its type, and a later image that shows the type reads it as new
there). False detections do not enter the conditions.

Printed per (drop, false) cell: the share of exact unit sequences ``(image, motion, main, part)``, the
mean number of differing units (missing + extra, by sequence alignment; a refused build misses every true
unit), the share of consistent builds and of builds refused (an error such as a pair with no action rule);
the exact share on each side of C1 and where C2-C4 hold; the exact share per family; and a short
interpretation, which also reruns the false-only cells with the other ``--false-types``. The heat map
(``--png``) shows the exact share of all trials, on both sides of C1, and where C4 holds.
"""

from __future__ import annotations

import argparse
import random
import sys
import tempfile
import textwrap
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run as a script: make `benchmarks.` importable

from atsg import build  # noqa: E402
from atsg.errors import AtsgError  # noqa: E402
from atsg.eval.units import compare_units  # noqa: E402
from benchmarks.robustness_cases import (  # noqa: E402
    DROPS,
    FALSES,
    FAMILIES,
    LEVELS,
    Case,
    Faults,
    modules_case,
    perturb,
    synth_case,
)


@dataclass(slots=True)
class Cell:
    """What the trials of one (drop, false) cell gave; ``levels[k]`` = [trials, exact] of the trials whose
    drops meet C1..Ck and not C(k+1) (k = 0: C1 breaks)."""

    trials: int = 0
    exact: int = 0
    consistent: int = 0
    diffs: int = 0
    errors: int = 0
    levels: list[list[int]] = field(default_factory=lambda: [[0, 0] for _ in LEVELS])
    family: dict[str, list[int]] = field(default_factory=dict)

    def add(self, family: str, level: int, exact: bool, consistent: bool, diffs: int, error: bool) -> None:
        self.trials += 1
        self.exact += exact
        self.consistent += consistent
        self.diffs += diffs
        self.errors += error
        for tally in (self.levels[level], self.family.setdefault(family, [0, 0])):
            tally[0] += 1
            tally[1] += exact

    def at_least(self, level: int) -> tuple[int, int]:
        """Return [trials, exact] of the trials meeting C1..C``level`` (0: C1 breaks)."""
        rows = self.levels[level:] if level else self.levels[:1]
        return sum(r[0] for r in rows), sum(r[1] for r in rows)


def run(cases: list[Case], repeats: int, seed: int, faults: Faults,
        grid: Iterable[tuple[float, float]] | None = None) -> dict[tuple[float, float], Cell]:
    """Return the tally of each (drop, false) cell of ``grid`` (all of them by default) over ``cases`` x
    ``repeats`` trials."""
    cells = {key: Cell() for key in (grid or ((d, f) for d in DROPS for f in FALSES))}
    for case in cases:
        step_map = {i: i for i in range(1, len(case.images) + 1)}
        for (d, f), cell in cells.items():
            for rep in range(repeats):
                manual, level = perturb(case, d, f, faults, random.Random(f"{seed}:{case.name}:{d}:{f}:{rep}"))
                try:
                    score = compare_units(build(case.catalog, manual), case.truth, step_map)
                except AtsgError:  # a pair the faults made with no action rule (a lost main, a false type)
                    cell.add(case.family, level, False, False, len(case.truth), True)
                    continue
                cell.add(case.family, level, score.exact, score.consistent, len(score.diffs), False)
    return cells


def _pct(num: int, den: int) -> str:
    return f"{100 * num / den:5.1f}%" if den else "     -"


def table(cells: dict[tuple[float, float], Cell]) -> str:
    """Return the per-cell table, the exact share by condition, and the exact share per family."""
    head = f"{'drop':>5} {'false':>5} | {'trials':>6} {'exact':>6} {'diff':>6} {'consistent':>10} {'refused':>7}"
    lines = [head, "-" * len(head)]
    for (d, f), c in cells.items():
        lines.append(f"{d:5.0%} {f:5.0%} | {c.trials:6d} {_pct(c.exact, c.trials)} {c.diffs / max(1, c.trials):6.2f} "
                     f"{_pct(c.consistent, c.trials):>10} {_pct(c.errors, c.trials):>7}")
    lines += ["", "exact share (trials) by the drops' condition; C2-C4 each on top of the one before",
              f"{'drop':>5} {'false':>5} | " + " | ".join(f"{name:>15}" for name in LEVELS)]
    for (d, f), c in cells.items():
        row = " | ".join(f"{_pct(e, n)} ({n:5d})" for n, e in (c.at_least(k) for k in range(len(LEVELS))))
        lines.append(f"{d:5.0%} {f:5.0%} | {row}")
    fams = [fam for fam in FAMILIES if any(fam in c.family for c in cells.values())]
    lines += ["", "exact share per family", f"{'drop':>5} {'false':>5} | " + " ".join(f"{fam:>12}" for fam in fams)]
    for (d, f), c in cells.items():
        row = " ".join(f"{_pct(c.family[fam][1], c.family[fam][0]):>12}" if fam in c.family else f"{'-':>12}"
                       for fam in fams)
        lines.append(f"{d:5.0%} {f:5.0%} | {row}")
    return "\n".join(lines)


def interpret(cells: dict[tuple[float, float], Cell], cases: list[Case], other: dict[tuple[float, float], Cell],
              other_types: str) -> str:
    """Return a few sentences read off the figures (so that they stay true when the method changes);
    ``other`` holds the false-only cells rerun with false labels from ``other_types``."""
    def share(pair: tuple[int, int]) -> str:
        return f"{100 * pair[1] / pair[0]:.0f}% of {pair[0]}" if pair[0] else "none"

    def pooled(level: int) -> tuple[int, int]:
        pairs = [cells[(d, 0.0)].at_least(level) for d in DROPS[1:]]
        return sum(p[0] for p in pairs), sum(p[1] for p in pairs)

    base = cells[(0.0, 0.0)]
    worst = cells[(DROPS[-1], FALSES[-1])]
    lines = [
        f"- Baseline (nothing dropped or added): {share((base.trials, base.exact))} exact; "
        f"{sum(not c.baseline_exact for c in cases)} of {len(cases)} truth manuals do not rebuild their true units.",
        "- Drops only (10-50%, pooled), exact where: C1 breaks " + share(pooled(0)) + "; C1 (the paper's "
        "condition) holds " + share(pooled(1)) + "; C2 " + share(pooled(2)) + "; C3 " + share(pooled(3)) +
        "; C4 " + share(pooled(4)) + ".",
        "- Per drop rate, exact where C1 holds / breaks: " + ", ".join(
            f"{d:.0%}: {share(cells[(d, 0.0)].at_least(1))} / {share(cells[(d, 0.0)].at_least(0))}"
            for d in DROPS[1:]) + "; refused: " + ", ".join(
            f"{share((cells[(d, 0.0)].trials, cells[(d, 0.0)].errors))}" for d in DROPS[1:]) + ".",
        "- False detections only: " + ", ".join(
            f"{f:.0%} -> {share((cells[(0.0, f)].trials, cells[(0.0, f)].exact))} exact, "
            f"{share((cells[(0.0, f)].trials, cells[(0.0, f)].errors))} refused" for f in FALSES[1:]) +
        ". Every refusal is a pair the faults made with no action rule. With false labels from the " + other_types +
        " instead: " + ", ".join(f"{f:.0%} -> {share((c.trials, c.exact))} exact" for (_, f), c in other.items()) +
        ".",
        f"- Worst cell ({DROPS[-1]:.0%} dropped, {FALSES[-1]:.0%} false): {share((worst.trials, worst.exact))} exact, "
        f"{share((worst.trials, worst.consistent))} consistent, {worst.diffs / max(1, worst.trials):.1f} units off.",
    ]
    return "\n".join(textwrap.fill(line, 110, subsequent_indent="  ") for line in lines)


def heatmap(cells: dict[tuple[float, float], Cell], path: Path, title: str) -> None:
    """Write the exact share of all trials, on both sides of C1 and where C4 holds, as a PNG heat map."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    def everything(c: Cell) -> tuple[int, int]:
        return c.trials, c.exact

    panels: list[tuple[str, Callable[[Cell], tuple[int, int]]]] = [
        ("all trials", everything), ("C1 holds (the paper's condition)", lambda c: c.at_least(1)),
        ("C1 breaks", lambda c: c.at_least(0)), ("C4 holds", lambda c: c.at_least(4))]
    fig, axes = plt.subplots(2, 2, figsize=(10, 8.4), constrained_layout=True)
    image = None
    for ax, (name, pick) in zip(axes.flat, panels, strict=True):
        grid = np.full((len(DROPS), len(FALSES)), np.nan)
        for i, d in enumerate(DROPS):
            for j, f in enumerate(FALSES):
                n, e = pick(cells[(d, f)])
                if n:
                    grid[i, j] = e / n
                ax.text(j, i, f"{100 * e / n:.0f}%\nn={n}" if n else "no trials", ha="center", va="center",
                        fontsize=8, color=("black" if e / n > 0.6 else "white") if n else "grey")
        image = ax.imshow(np.ma.masked_invalid(grid), cmap="viridis", vmin=0.0, vmax=1.0, aspect="auto")
        ax.set_xticks(range(len(FALSES)), [f"{f:.0%}" for f in FALSES])
        ax.set_yticks(range(len(DROPS)), [f"{d:.0%}" for d in DROPS])
        ax.set_xlabel("false detections added")
        ax.set_ylabel("true detections dropped")
        ax.set_title(name)
    assert image is not None
    fig.colorbar(image, ax=axes, shrink=0.6, label="share of manuals whose ATSG is exactly the true one")
    fig.suptitle(title)
    fig.supxlabel("C1: every image that shows unassembled parts keeps one (the paper's condition); on top of it, "
                  "C2: one of each type;\nC3: every assembly an image shows stays seen; C4: no missed part's type is "
                  "joined or shown in a later image", fontsize=8)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--manuals", type=int, default=240, help="manuals in all, shared out over the families")
    ap.add_argument("--quick", action="store_true", help="60 manuals, for a smoke run")
    ap.add_argument("--families", nargs="+", choices=FAMILIES, default=list(FAMILIES))
    ap.add_argument("--repeats", type=int, default=3, help="perturbations per manual and cell")
    ap.add_argument("--dpi", type=int, default=40, help="resolution the synth manuals are drawn at")
    ap.add_argument("--seed", type=int, default=0, help="seeds the perturbations")
    ap.add_argument("--false-score", nargs=2, type=float, default=[0.25, 0.75], metavar=("LO", "HI"))
    ap.add_argument("--false-types", choices=("catalog", "image"), default="catalog")
    ap.add_argument("--png", type=Path, default=ROOT / "docs" / "robustness.png", help="the heat map ('' for none)")
    ap.add_argument("--cache", type=Path, default=Path(tempfile.gettempdir()) / "atsg-robustness")
    args = ap.parse_args()
    total = 60 if args.quick else args.manuals
    repeats = 1 if args.quick else args.repeats
    per = [total // len(args.families) + (k < total % len(args.families)) for k in range(len(args.families))]
    faults = Faults(false_score=(args.false_score[0], args.false_score[1]), false_types=args.false_types)

    t0 = time.perf_counter()
    cases: list[Case] = []
    for fam, n in zip(args.families, per, strict=True):
        cases.extend(modules_case(s) if fam == "modules" else synth_case(fam, s, args.dpi, args.cache)
                     for s in range(n))
        print(f"{fam}: {n} manuals ready ({time.perf_counter() - t0:.0f} s)", file=sys.stderr, flush=True)
    t1 = time.perf_counter()
    cells = run(cases, repeats, args.seed, faults)

    units = sum(len(c.truth) for c in cases)
    dets = sum(len(im.detections) for c in cases for im in c.images)
    print(f"{len(cases)} manuals ({', '.join(f'{n} {f}' for f, n in zip(args.families, per, strict=True))}), "
          f"{units} true units, {dets} true detections; {repeats} perturbation(s) per manual and cell")
    print(f"scores: true U{faults.true_score}, false U{faults.false_score}; false labels from the "
          f"{faults.false_types}\n")
    other_types = "image" if faults.false_types == "catalog" else "catalog"
    other = run(cases, repeats, args.seed, replace(faults, false_types=other_types), ((0.0, f) for f in FALSES[1:]))
    t2 = time.perf_counter()
    print(table(cells))
    print("C1: every image that shows unassembled parts keeps one; C2: one of each type; C3: every assembly an\n"
          "image shows stays seen; C4: no missed part's type is joined or shown in a later image.")
    print("\ninterpretation")
    print(interpret(cells, cases, other, f"{other_types}'s types"))
    if str(args.png) not in ("", "."):
        heatmap(cells, args.png, f"Exact ATSG under detector faults ({len(cases)} manuals: {', '.join(args.families)})")
        print(f"\nheat map: {args.png}")
    builds = sum(c.trials for c in (*cells.values(), *other.values()))
    print(f"time: manuals {t1 - t0:.1f} s, {builds} builds {t2 - t1:.1f} s, "
          f"total {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
