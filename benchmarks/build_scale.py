"""How ``atsg.build`` and the ``atsg build`` command scale with the size of the manual.

    .venv/bin/python benchmarks/build_scale.py                    # 10, 100, 1,000, 10,000 images
    .venv/bin/python benchmarks/build_scale.py --sizes 10 1000 --no-cli
    .venv/bin/python benchmarks/build_scale.py --profile 10000    # cProfile of one build, top 25

For each size it generates a consistent synthetic manual (benchmarks/synth_manuals.py), checks that the
build is consistent and reports exactly the corrections the generator planted (it stops with exit code 1
if not), then times the in-process build (best of a few runs) and the whole CLI process. Because the
machine is shared and noisy, it also times a baseline in the same run, ``json.loads`` of the detections
file (with the cyclic collector paused, as the build pauses it), and prints the build time as a multiple
of it. For the largest size it then splits one CLI run into its stages (and times reading its atsg.json
back, as the commands after ``atsg build`` do). Targets (issue 2): 10,000 images
/ ~100,000 parts built in under 2 s, the whole CLI under 4 s, at most 12x the time for 10x the input.
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import itertools
import json
import pstats
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run as a script: make `benchmarks.` importable

import atsg  # noqa: E402
from atsg.io import atsg_json  # noqa: E402
from atsg.model import Atsg  # noqa: E402
from atsg.outputs import EXPORTERS, RENDER_LIMIT, RENDERERS, should_render  # noqa: E402
from benchmarks.synth_manuals import Synthetic, synthesize  # noqa: E402

ATSG = ROOT / ".venv" / "bin" / "atsg"
SIZES = (10, 100, 1_000, 10_000)
TARGET_BUILD_S = 2.0
TARGET_CLI_S = 4.0
TARGET_GROWTH = 12.0
CLI_TIMEOUT_S = 120.0  # Graphviz layout of a few thousand nodes can take minutes


@dataclass(frozen=True, slots=True)
class Row:
    images: int
    parts: int
    units: int
    nodes: int
    build_s: float
    baseline_s: float
    cli_s: float | None
    cli_render_s: float | None
    cli_note: str


def best_of(runs: int, fn: Callable[[], object]) -> float:
    """Return the fastest of ``runs`` timings of ``fn()``, each after a full garbage collection."""
    best = float("inf")
    for _ in range(runs):
        gc.collect()
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def runs_for(images: int) -> int:
    return 7 if images <= 100 else 5 if images <= 1_000 else 3  # small builds are the noisiest


def check(s: Synthetic, g: Atsg) -> None:
    """Stop loudly unless the build of a generated manual is what the generator planned."""
    faults: list[str] = []
    e = g.stats.entire
    if not g.consistent:
        faults.append(f"not consistent: {'; '.join(g.warnings[:3])}")
    if len(g.units) != s.parts - 1:
        faults.append(f"{len(g.units)} units for {s.parts} parts (want {s.parts - 1})")
    if e.object_nodes != 2 * s.parts - 1:
        faults.append(f"{e.object_nodes} object nodes (want {2 * s.parts - 1})")
    if e.count_removed != s.false_detections:
        faults.append(f"count check removed {e.count_removed} (planted {s.false_detections} false detections)")
    if e.count_added != s.undetected:
        faults.append(f"count check added {e.count_added} (left {s.undetected} parts undetected)")
    if g.final is None or g.final.main != s.main:
        faults.append(f"final product {g.final.main if g.final else None!r} (want {s.main!r})")
    if g.warnings:
        faults.append(f"unexpected warnings: {'; '.join(g.warnings[:3])}")
    if faults:
        raise SystemExit(f"synthetic manual of {len(s.manual.steps)} images: " + "; ".join(faults))


def run_cli(cat: Path, det: Path, out: Path, *extra: str, timeout: float = CLI_TIMEOUT_S) -> tuple[float, str]:
    """Return the wall time of one ``atsg build`` process and '' or what went wrong."""
    t = time.perf_counter()
    try:
        proc = subprocess.run([str(ATSG), "build", "--catalog", str(cat), "--detections", str(det),
                               "--out", str(out), *extra], capture_output=True, text=True, check=False,
                              timeout=timeout)
    except subprocess.TimeoutExpired:
        return time.perf_counter() - t, f"stopped after {timeout:g} s"
    elapsed = time.perf_counter() - t
    if proc.returncode != 0:
        last = (proc.stderr.strip().splitlines() or ["(no message)"])[-1]
        return elapsed, f"exit {proc.returncode}: {last[:100]}"
    return elapsed, ""


def baseline(text: str, runs: int) -> float:
    """Time ``json.loads`` of the detections text with the cyclic collector paused, as the build pauses it:
    otherwise the collector's passes over whatever else is alive make the baseline itself grow faster
    than its input."""
    gc.disable()
    try:
        return best_of(runs, lambda: json.loads(text))
    finally:
        gc.enable()


def measure(images: int, seed: int, cli: bool, tmp: Path) -> Row:
    s = synthesize(images, seed)
    cat, det = s.write(tmp / f"in-{images}")
    baseline_s = baseline(det.read_text(encoding="utf-8"), runs_for(images))
    g = atsg.build(s.catalog, s.manual)
    check(s, g)
    build_s = best_of(runs_for(images), lambda: atsg.build(s.catalog, s.manual))
    cli_s = cli_render_s = None
    notes: list[str] = []
    if cli:
        cli_s, note = run_cli(cat, det, tmp / f"out-{images}", "--no-render")
        notes += [note] if note else []
        if len(g.nodes) <= RENDER_LIMIT:  # the CLI renders by default up to this size
            cli_render_s, note = run_cli(cat, det, tmp / f"out-{images}-render")
            notes += [f"render: {note}"] if note else []
    return Row(len(s.manual.steps), s.parts, len(g.units), len(g.nodes), build_s, baseline_s, cli_s, cli_render_s,
               "; ".join(notes))


def phases(images: int, seed: int, tmp: Path) -> list[tuple[str, float]]:
    """Time the stages of one ``atsg build`` in this process (the CLI's start-up is timed apart), then the
    reading of its atsg.json, which ``atsg tables``, ``plan`` and ``report`` start with."""
    s = synthesize(images, seed)
    cat, det = s.write(tmp / f"phases-{images}")
    out: list[tuple[str, float]] = []
    t = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", "import atsg.cli"], check=False)
    out.append(("python start-up + import atsg.cli" + ("" if proc.returncode == 0 else " (failed)"),
                time.perf_counter() - t))
    t = time.perf_counter()
    catalog = atsg.load_catalog(cat)
    out.append(("read catalog.yaml", time.perf_counter() - t))
    t = time.perf_counter()
    manual = atsg.load_detections(det, catalog)
    out.append(("read detections.json", time.perf_counter() - t))
    t = time.perf_counter()
    graph = atsg.build(catalog, manual)
    out.append(("build", time.perf_counter() - t))
    text: str | bytes = ""
    for name, fn in EXPORTERS.items():
        t = time.perf_counter()
        try:
            data = fn(graph)
            if not isinstance(data, str | bytes):  # content in pieces (atsg.json): made here, joined
                data = b"".join(data)
            text = data if name == "atsg.json" else text
            label = name
        except Exception as exc:  # another helper's exporter may be unfinished: say so, go on
            label = f"{name} (failed: {type(exc).__name__})"
        out.append((f"export {label}", time.perf_counter() - t))
    if should_render(graph, None):
        for name, renderer in RENDERERS.items():
            t = time.perf_counter()
            renderer(graph)
            out.append((f"render {name}", time.perf_counter() - t))
    else:
        out.append((f"render {', '.join(RENDERERS)}: skipped by default, over {RENDER_LIMIT} nodes", 0.0))
    t = time.perf_counter()
    written = tmp / f"phases-{images}-atsg.json"
    if isinstance(text, bytes):
        written.write_bytes(text)
    else:
        written.write_text(text, encoding="utf-8")
    out.append((f"write atsg.json ({len(text) / 1e6:.0f} MB)", time.perf_counter() - t))
    del graph, text, manual  # a command that reads atsg.json starts with none of these in memory
    gc.collect()
    t = time.perf_counter()
    atsg_json.read(written)
    out.append(("(afterwards) read atsg.json back, as atsg tables/plan/report do", time.perf_counter() - t))
    return out


def profile(images: int, seed: int) -> None:
    s = synthesize(images, seed)
    prof = cProfile.Profile()
    prof.enable()
    graph = atsg.build(s.catalog, s.manual)
    atsg_json.dumps(graph)
    prof.disable()
    pstats.Stats(prof).sort_stats("cumulative").print_stats(25)
    pstats.Stats(prof).sort_stats("tottime").print_stats(20)


def fmt(x: float | None) -> str:
    return "-" if x is None else f"{x:.3f}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    ap.add_argument("--sizes", type=int, nargs="+", default=list(SIZES), help="numbers of step images")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-cli", action="store_true", help="skip the atsg build processes")
    ap.add_argument("--profile", type=int, metavar="IMAGES", help="profile one build (and its JSON) and stop")
    args = ap.parse_args(argv)
    if args.profile:
        profile(args.profile, args.seed)
        return 0

    rows: list[Row] = []
    with tempfile.TemporaryDirectory(prefix="atsg-bench-") as d:
        tmp = Path(d)
        print(f"{'images':>7} {'parts':>7} {'units':>7} {'build s':>8} {'growth':>14} {'json.loads s':>12} "
              f"{'build/json':>10} {'CLI s':>7} {'CLI+draw s':>10}")
        for n in args.sizes:
            r = measure(n, args.seed, not args.no_cli, tmp)
            growth = ""
            if rows:
                p = rows[-1]
                growth = f"x{r.build_s / p.build_s:.1f} for x{r.parts / p.parts:.1f}"
            print(f"{r.images:>7} {r.parts:>7} {r.units:>7} {r.build_s:>8.3f} {growth:>14} {r.baseline_s:>12.4f} "
                  f"{r.build_s / r.baseline_s:>10.1f} {fmt(r.cli_s):>7} {fmt(r.cli_render_s):>10}"
                  + (f"  ({r.cli_note})" if r.cli_note else ""), flush=True)
            rows.append(r)
        big = max(rows, key=lambda r: r.images)
        if not args.no_cli:
            print(f"\nwhere the time of one atsg build of {big.images} images goes:")
            for name, sec in phases(big.images, args.seed, tmp):
                print(f"  {sec:7.3f} s  {name}")

    verdicts: list[tuple[str, bool]] = []
    if big.images >= 10_000:
        verdicts.append((f"build of {big.images} images under {TARGET_BUILD_S} s", big.build_s < TARGET_BUILD_S))
        if big.cli_s is not None:
            verdicts.append((f"whole CLI under {TARGET_CLI_S} s", big.cli_s < TARGET_CLI_S and not big.cli_note))
    for p, r in itertools.pairwise(rows):
        # Scale the allowance by the input ratio: the generated sizes are not exactly 10x apart.
        allowed = TARGET_GROWTH * (r.parts / p.parts) / 10
        if p.build_s > 0.01:  # below ~10 ms the ratio is noise
            verdicts.append((f"growth {p.images} -> {r.images} at most x{allowed:.1f}",
                             r.build_s / p.build_s <= allowed))
    print()
    for what, ok in verdicts:
        print(f"{'ok  ' if ok else 'MISS'} {what}")
    return 0 if all(ok for _, ok in verdicts) else 1


if __name__ == "__main__":
    sys.exit(main())
