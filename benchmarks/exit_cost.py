"""What ending the process costs a command, and what ``os._exit`` would save of it, as ratios.

    .venv/bin/python benchmarks/exit_cost.py                       # build of 1,000 and 10,000 images, plan of 1,000
    .venv/bin/python benchmarks/exit_cost.py --sizes 10000 --runs 9 --no-plan

Each command runs in a fresh interpreter, started three ways, in turn (run after run, so that the load of
the shared machine falls on all three alike):

    sys.exit        typer's app as it is: the interpreter frees everything and tears down as usual
    os._exit        the same app, then ``os._exit`` once the streams are flushed (what the command made is
                    still freed when the command returns; only the interpreter's teardown is skipped)
    console script  ``atsg.cli:main``, the installed entry point, as it ends now

A command prints its summary line last (click flushes every line) and returns: from that line to the end
of the process is the freeing of what it made and the teardown, the most any way of ending early could
save ("after last line", of the wall time). Printed: the median wall time and processor time (user +
system, which the neighbours' load on a shared machine changes far less) of each way, their ratio to
``sys.exit``, and the share after the last line. Issue 10 keeps ``os._exit`` only if it saves more than
5% of a command's time; the verdict is drawn on the processor time.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run as a script: make `benchmarks.` importable

from benchmarks.plan import synth_cell_data  # noqa: E402
from benchmarks.synth_manuals import synthesize  # noqa: E402

THRESHOLD = 0.05  # issue 10: ending by os._exit is worth its trap only if it saves more than this share
LAUNCHERS = {
    "sys.exit": "from atsg.cli import app; app()",
    "os._exit": ("import os, sys\nfrom atsg.cli import app\ntry:\n    app()\nexcept SystemExit as exc:\n"
                 "    code = exc.code\nsys.stdout.flush(); sys.stderr.flush()\n"
                 "os._exit(code if isinstance(code, int) else 0 if code is None else 1)"),
    "console script": "from atsg.cli import main; main()",
}


@dataclass(frozen=True, slots=True)
class Timing:
    total_s: float  # from start to the end of the process
    last_line_s: float  # from start to the arrival of the last line on stdout
    cpu_s: float  # the process's user + system time: what the neighbours' load changes least


def timed(code: str, args: list[str]) -> Timing:
    """Run ``code`` with ``args`` in a fresh interpreter; return when its last stdout line came and when it ended.

    Raises SystemExit naming the command when it does not exit 0 (a benchmark of a failing run means nothing).
    """
    arrived: list[float] = []
    start = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-c", code, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    stdout, stderr = proc.stdout, proc.stderr
    assert stdout is not None and stderr is not None
    err: list[bytes] = []
    drain = threading.Thread(target=lambda: err.append(stderr.read()))
    drain.start()
    for _ in iter(stdout.readline, b""):
        arrived.append(time.perf_counter())
    _, raw, usage = os.wait4(proc.pid, 0)
    end = time.perf_counter()
    proc.returncode = status = os.waitstatus_to_exitcode(raw)
    drain.join()
    if status != 0 or not arrived:
        raise SystemExit(f"{args[0]}: exit {status}: {b''.join(err).decode(errors='replace')[-300:]}")
    return Timing(end - start, arrived[-1] - start, usage.ru_utime + usage.ru_stime)


def commands(sizes: list[int], plan: bool, tmp: Path) -> list[tuple[str, list[str]]]:
    """Return (label, arguments) of each command to time, writing its inputs under ``tmp``."""
    cell = tmp / "cell.yaml"
    cell.write_text(yaml.safe_dump(synth_cell_data()), encoding="utf-8")  # the generated manuals' tools
    out: list[tuple[str, list[str]]] = []
    for images in sizes:
        cat, det = synthesize(images, 0).write(tmp / f"in-{images}")
        built = tmp / f"built-{images}"
        out.append((f"build, {images:,} images", ["build", "--catalog", str(cat), "--detections", str(det),
                                                  "--out", str(built), "--no-render"]))
        if plan and images <= 1_000:  # the plan of 10,000 images takes ~16 s and over 1 GB on its own
            out.append((f"plan, {images:,} images", ["plan", str(built / "atsg.json"), "--cell", str(cell),
                                                     "--scheduler", "list", "--out", str(tmp / f"plan-{images}")]))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1_000, 10_000])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--no-plan", dest="plan", action="store_false")
    args = ap.parse_args(argv)
    ways = list(LAUNCHERS)
    print(f"median of {args.runs} runs, the three ways in turn; seconds, and the ratio to sys.exit\n")
    print(f"{'command':<26}" + "".join(f"{w:>20}" for w in ways) + f"{'after last line':>17}")
    best = 0.0
    with tempfile.TemporaryDirectory(prefix="atsg-exit-") as tmp:
        for label, cmd in commands(args.sizes, args.plan, Path(tmp)):
            timed(LAUNCHERS["sys.exit"], cmd)  # warm the page cache and the outputs' folder once
            runs: dict[str, list[Timing]] = {w: [] for w in ways}
            for _ in range(args.runs):
                for w in ways:
                    runs[w].append(timed(LAUNCHERS[w], cmd))
            tail = statistics.median(1 - t.last_line_s / t.total_s for t in runs["sys.exit"])
            for measure in ("wall", "cpu"):
                total = {w: statistics.median(t.total_s if measure == "wall" else t.cpu_s for t in runs[w])
                         for w in ways}
                base = total["sys.exit"]
                if measure == "cpu":
                    best = max(best, *(1 - total[w] / base for w in ways))
                print(f"{label + ', ' + measure:<26}" + "".join(f"{total[w]:>12.3f} ({total[w] / base:.3f})"
                                                              for w in ways)
                      + (f"{tail:>17.1%}" if measure == "wall" else ""), flush=True)
    verdict = "over" if best > THRESHOLD else "under"
    print(f"\nthe most a way of ending saved: {best:.1%} of a command's processor time ({verdict} the "
          f"{THRESHOLD:.0%} that would justify os._exit)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
