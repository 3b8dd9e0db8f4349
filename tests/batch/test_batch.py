"""atsg batch: sources, isolation, timeouts, resuming, the summary, on the local engine and on a real Ray."""

from __future__ import annotations

import json
import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from typer.testing import CliRunner

from atsg.batch import Settings, Source, check_out, read_sources, run_batch
from atsg.batch.summary import BATCH_CSV, BATCH_JSON, INDEX_HTML
from atsg.cli import app
from atsg.errors import BatchError
from atsg.io.guard import MARKER
from tests.batch import runners

FAST = Settings(timeout=20.0)


def manuals(root: Path, *names: str) -> Path:
    """Return a folder of manual folders named ``names``, each with a one-page 'manual.pdf' of its own bytes."""
    src = root / "sources"
    for n in names:
        (src / n).mkdir(parents=True)
        (src / n / "manual.pdf").write_bytes(f"%PDF-1.4 {n}".encode())
    return src


def statuses(result: object) -> dict[str, str]:
    return {o.name: o.status for o in result.outcomes}  # type: ignore[attr-defined]


def folder_bytes(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


# --- sources --------------------------------------------------------------------------------------

def test_a_folder_of_manual_folders_names_each_by_its_folder(tmp_path: Path) -> None:
    src = manuals(tmp_path, "b", "a")
    (src / "a" / "catalog.yaml").write_text("x")
    (src / "empty").mkdir()
    got = read_sources(src)
    assert got == (Source("a", src / "a" / "manual.pdf", src / "a" / "catalog.yaml"),
                   Source("b", src / "b" / "manual.pdf", None))


def test_a_yaml_and_a_csv_list_give_the_same_sources(tmp_path: Path) -> None:
    src = manuals(tmp_path, "a", "b")
    (tmp_path / "list.yaml").write_text("- {name: one, manual: sources/a/manual.pdf, cell: single-arm}\n"
                                        "- {name: two, manual: sources/b}\n")
    (tmp_path / "list.csv").write_text("name,manual,catalog,cell\none,sources/a/manual.pdf,,single-arm\n"
                                       "two,sources/b,,\n")
    want = (Source("one", src / "a" / "manual.pdf", None, "single-arm"), Source("two", src / "b", None, None))
    assert read_sources(tmp_path / "list.yaml") == want
    assert read_sources(tmp_path / "list.csv") == want


@pytest.mark.parametrize(("text", "fault"), [
    ("- {name: x, manual: nowhere.pdf}\n", "entry 1 (x): no such manual 'nowhere.pdf'"),
    ("- {name: x, manual: m.pdf}\n- {name: x, manual: m.pdf}\n", "the name 'x' is given to two manuals"),
    ("- {name: ../up, manual: m.pdf}\n", "'../up' cannot name an output folder"),
    ("- {name: x, manual: m.pdf, colour: red}\n", "entry 1: unknown key 'colour'"),
    ("- {name: x}\n", "entry 1: 'manual' must be a non-empty string"),
    ("[]\n", "names no manual"),
])
def test_a_bad_list_is_refused_with_its_fault(tmp_path: Path, text: str, fault: str) -> None:
    (tmp_path / "m.pdf").write_bytes(b"%PDF")
    (tmp_path / "list.yaml").write_text(text)
    with pytest.raises(BatchError, match="^" + str(tmp_path / "list.yaml") + ": ") as got:
        read_sources(tmp_path / "list.yaml")
    assert fault in str(got.value)


def test_an_out_among_the_inputs_is_refused(tmp_path: Path) -> None:
    src = manuals(tmp_path, "a")
    found = read_sources(src)
    for bad in (src, src / "out", src / "a", tmp_path):
        with pytest.raises(BatchError, match="--out"):
            check_out(bad, found, src)
    check_out(tmp_path / "out", found, src)


# --- the local engine -----------------------------------------------------------------------------

def test_each_manual_ends_with_its_own_status_and_the_batch_goes_on(tmp_path: Path) -> None:
    src = manuals(tmp_path, "bad-1", "crash-1", "good-1", "odd-1", "segv-1", "slow-1")
    out = tmp_path / "out"
    result = run_batch(read_sources(src), out, Settings(timeout=10.0), jobs=2, runner=runners.behaving)
    assert statuses(result) == {"bad-1": "bad_input", "crash-1": "crashed", "good-1": "consistent",
                                "odd-1": "inconsistent", "segv-1": "crashed", "slow-1": "timeout"}
    why = {o.name: o.reason for o in result.outcomes}
    assert why["bad-1"] == f"{src / 'bad-1' / 'manual.pdf'}: a fault the manual has"
    assert why["crash-1"] == "RuntimeError: a bug"
    assert why["segv-1"] == "the worker was killed by SIGKILL"
    assert why["slow-1"] == "stopped after 10 s"
    # Finished runs are in place; the crashed and stopped ones left nothing, not even a staging folder.
    assert sorted(p.name for p in out.iterdir()) == [MARKER, ".lock", BATCH_CSV, BATCH_JSON, "good-1", INDEX_HTML,
                                                      "odd-1"]
    assert sorted(p.name for p in (out / "good-1").iterdir()) == ["atsg.json", "detections.json"]


def test_a_resumed_batch_skips_what_is_done_and_unchanged(tmp_path: Path) -> None:
    src = manuals(tmp_path, "a", "b", "c")
    out = tmp_path / "out"
    run_batch(read_sources(src), out, FAST, runner=runners.behaving)
    (src / "b" / "manual.pdf").write_bytes(b"%PDF-1.4 b, revised")
    shutil.rmtree(out / "c")
    calls = src / "calls.log"
    calls.unlink()
    again = run_batch(read_sources(src), out, FAST, runner=runners.behaving)
    assert statuses(again) == {"a": "skipped", "b": "consistent", "c": "consistent"}
    assert sorted(calls.read_text().split()) == ["b", "c"]
    # Other settings are other outputs: nothing is skipped; --force redoes everything too.
    calls.unlink()
    assert set(statuses(run_batch(read_sources(src), out, Settings(timeout=20.0, dpi=200.0),
                                  runner=runners.behaving)).values()) == {"consistent"}
    assert set(statuses(run_batch(read_sources(src), out, Settings(timeout=20.0, dpi=200.0), force=True,
                                  runner=runners.behaving)).values()) == {"consistent"}
    assert sorted(calls.read_text().split()) == ["a", "a", "b", "b", "c", "c"]
    # Skipped again and again: a skipped manual keeps the status its run ended with.
    calls.unlink()
    for _ in range(2):
        again = run_batch(read_sources(src), out, Settings(timeout=20.0, dpi=200.0), runner=runners.behaving)
        assert {(o.name, o.status, o.ended, o.exit_code) for o in again.outcomes} == {
            ("a", "skipped", "consistent", 0), ("b", "skipped", "consistent", 0), ("c", "skipped", "consistent", 0)}
    assert not calls.exists()


def test_bad_input_is_not_run_again_unchanged_but_a_crash_is(tmp_path: Path) -> None:
    src = manuals(tmp_path, "bad-1", "crash-1", "odd-1")
    out = tmp_path / "out"
    run_batch(read_sources(src), out, FAST, runner=runners.behaving)
    (src / "calls.log").unlink()
    again = run_batch(read_sources(src), out, FAST, runner=runners.behaving)
    assert {(o.name, o.status, o.ended) for o in again.outcomes} == {
        ("bad-1", "skipped", "bad_input"), ("crash-1", "crashed", None), ("odd-1", "skipped", "inconsistent")}
    assert not (src / "calls.log").exists()  # odd-1 did not run again (crash-1 did, and raised before logging)


def test_the_summary_lists_every_manual_with_its_figures(tmp_path: Path) -> None:
    src = manuals(tmp_path, "bad-1", "good-1")
    out = tmp_path / "out"
    run_batch(read_sources(src), out, FAST, runner=runners.behaving)
    doc = json.loads((out / BATCH_JSON).read_text())
    assert doc["schema"] == "atsg-batch/1"
    assert [(m["name"], m["status"], m["images"], m["detections"], m["units"]) for m in doc["manuals"]] == [
        ("bad-1", "bad_input", None, None, None), ("good-1", "consistent", 1, 3, 1)]
    lines = (out / BATCH_CSV).read_text().splitlines()
    assert lines[0] == "name,status,exit_code,images,detections,units,corrections,makespan,seconds,reason"
    assert lines[2].startswith("good-1,consistent,0,1,3,1,0,,")
    page = (out / INDEX_HTML).read_text()
    assert page.count('<tr data-name="') == 2 and 'data-status="bad_input"' in page


# --- a real Ray ------------------------------------------------------------------------------------

def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


# Ray binds to this machine's outward address even when told 127.0.0.1, unless it believes it is on a
# single-machine platform: the tests' cluster must stay on loopback. Ray 2.61 requires a token for
# every cluster; the tests make their own.
LOOPBACK_RAY = {"RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0", "RAY_AUTH_MODE": "token",
                "RAY_AUTH_TOKEN": secrets.token_hex(32), "RAY_USAGE_STATS_ENABLED": "0"}


@pytest.fixture(scope="session")
def ray_address() -> Iterator[str]:
    """A Ray head on loopback for the whole session (starting one takes seconds)."""
    saved = {k: os.environ.get(k) for k in LOOPBACK_RAY}
    os.environ.update(LOOPBACK_RAY)  # before Ray is imported: it reads them once
    pytest.importorskip("ray")
    ray_bin = Path(sys.executable).with_name("ray")
    port = _free_port()
    started = subprocess.run([str(ray_bin), "start", "--head", "--node-ip-address=127.0.0.1", f"--port={port}",
                              "--num-cpus=2", "--include-dashboard=false", "--disable-usage-stats"],
                             capture_output=True, text=True, timeout=120)
    assert started.returncode == 0, started.stderr[-2000:]
    try:
        yield f"127.0.0.1:{port}"
    finally:
        subprocess.run([str(ray_bin), "stop", "--force"], capture_output=True, timeout=120)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@pytest.fixture
def by_value() -> Iterator[None]:
    """Let Ray's workers, which cannot import the tests package, receive the stand-in runners by value."""
    from ray import cloudpickle

    cloudpickle.register_pickle_by_value(runners)  # type: ignore[no-untyped-call]
    yield
    cloudpickle.unregister_pickle_by_value(runners)  # type: ignore[no-untyped-call]


@pytest.mark.slow
def test_ray_gives_the_local_engine_s_folders_and_retries_a_killed_worker(tmp_path: Path, ray_address: str,
                                                                          by_value: None) -> None:
    names = ("bad-1", "crash-1", "flaky-1", "good-1", "good-2", "odd-1")
    local = run_batch(read_sources(manuals(tmp_path / "l", *names)), tmp_path / "l" / "out", FAST, jobs=2,
                      runner=runners.behaving)
    on_ray = run_batch(read_sources(manuals(tmp_path / "r", *names)), tmp_path / "r" / "out", FAST, engine="ray",
                       address=ray_address, runner=runners.behaving)
    # A killed worker is a crash locally; Ray runs the task again and it ends as it should.
    assert statuses(local)["flaky-1"] == "crashed" and statuses(on_ray)["flaky-1"] == "consistent"
    assert {**statuses(local), "flaky-1": "consistent"} == statuses(on_ray)
    assert (tmp_path / "r" / "sources" / "flaky-1" / "manual.pdf.tried").exists()
    for n in ("good-1", "good-2", "odd-1"):
        assert folder_bytes(tmp_path / "l" / "out" / n) == folder_bytes(tmp_path / "r" / "out" / n)


@pytest.mark.slow
def test_ray_stops_a_manual_past_its_timeout_and_resumes_like_local(tmp_path: Path, ray_address: str,
                                                                     by_value: None) -> None:
    src = manuals(tmp_path, "good-1", "slow-1")
    out = tmp_path / "out"
    first = run_batch(read_sources(src), out, Settings(timeout=20.0), engine="ray", address=ray_address,
                      runner=runners.behaving)
    assert statuses(first) == {"good-1": "consistent", "slow-1": "timeout"}
    again = run_batch(read_sources(src), out, Settings(timeout=20.0), engine="ray", address=ray_address,
                      runner=runners.behaving)
    assert statuses(again) == {"good-1": "skipped", "slow-1": "timeout"}


def test_a_ray_address_that_does_not_answer_is_one_line_and_exit_2(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    src = manuals(tmp_path, "a")
    atsg = str(Path(sys.executable).with_name("atsg"))
    got = subprocess.run([atsg, "batch", str(src), "--out", str(tmp_path / "out"),
                          "--engine", "ray", "--address", f"127.0.0.1:{_free_port()}"],
                         capture_output=True, text=True, timeout=180, env={**os.environ, **LOOPBACK_RAY})
    assert got.returncode == 2
    assert got.stderr.count("\n") == 1 and got.stderr.startswith("atsg: error: --address 127.0.0.1:")


def test_the_cli_refuses_an_unknown_engine_and_an_out_inside_the_sources(tmp_path: Path) -> None:
    src = manuals(tmp_path, "a")
    r = CliRunner().invoke(app, ["batch", str(src), "--out", str(tmp_path / "o"), "--engine", "spark"])
    assert (r.exit_code, r.output) == (2, "atsg: error: --engine: unknown engine 'spark'; choose from local, ray\n")
    r = CliRunner().invoke(app, ["batch", str(src), "--out", str(src / "out")])
    assert r.exit_code == 2
    assert r.output == (f"atsg: error: --out {src / 'out'} lies inside the input folder {src}: "
                        "choose a folder outside it\n")


# --- the real pipeline on both engines ----------------------------------------------------------------

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "office-chair-manual"


def without_timings(files: dict[str, bytes]) -> dict[str, bytes]:
    """The files with the one figure that is a measured time, CP-SAT's solve time (plan.json, and the
    report's plan figures), masked."""
    import re

    time = re.compile(rb'("solve_time": ?|<b>solve_time</b> )[0-9.e+-]+')
    return {k: time.sub(rb"\g<1>0", v) for k, v in files.items()}


@pytest.mark.slow
def test_both_engines_write_what_atsg_run_writes(tmp_path: Path, ray_address: str) -> None:
    """The bundled chair manual, twice, read by its true labels: detections, ATSG, plan and report alike
    from atsg run, the local engine and Ray (whose manual fans its images out as tasks, fan_out=2)."""
    src = tmp_path / "sources"
    for n in ("one", "two"):
        (src / n).mkdir(parents=True)
        shutil.copy(EXAMPLE / "manual.pdf", src / n / "manual.pdf")
    catalog = EXAMPLE / "catalog.yaml"
    (tmp_path / "list.yaml").write_text("".join(
        f"- {{name: {n}, manual: sources/{n}/manual.pdf, catalog: {catalog}}}\n" for n in ("one", "two")))
    settings = Settings(detector="labels", labels=EXAMPLE / "truth-detections.json")
    found = read_sources(tmp_path / "list.yaml")
    local = run_batch(found, tmp_path / "local", settings, jobs=2)
    on_ray = run_batch(found, tmp_path / "ray", settings, engine="ray", address=ray_address, fan_out=2)
    assert set(statuses(local).values()) == set(statuses(on_ray).values()) == {"consistent"}
    runner = CliRunner().invoke(app, ["run", str(src / "one" / "manual.pdf"), "--catalog", str(catalog),
                                      "--out", str(tmp_path / "run"), "--detector", "labels", "--labels",
                                      str(EXAMPLE / "truth-detections.json")])
    assert runner.exit_code == 0, runner.output
    by_run = without_timings(folder_bytes(tmp_path / "run"))
    assert "plan.json" in by_run and "report.html" in by_run
    assert without_timings(folder_bytes(tmp_path / "local" / "one")) == by_run
    assert without_timings(folder_bytes(tmp_path / "ray" / "one")) == by_run


def test_the_index_sorts_and_filters_in_a_browser(tmp_path: Path) -> None:
    from tests.test_report_browser import ARGS, CHROMIUM, _unavailable

    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("playwright is not installed (pip install -e '.[dev]')")
    if not Path(CHROMIUM).exists():
        _unavailable(f"{CHROMIUM} is missing (apt-get install -y chromium)")
    src = manuals(tmp_path, "bad-1", "good-2", "good-1", "odd-1")
    run_batch(read_sources(src), tmp_path / "out", FAST, runner=runners.behaving)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page()
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto((tmp_path / "out" / INDEX_HTML).as_uri())

        def names() -> list[str]:
            got: list[str] = page.evaluate(
                "[...document.querySelectorAll('tbody tr')].filter(r => !r.hidden).map(r => r.dataset.name)")
            return got

        assert names() == ["bad-1", "good-1", "good-2", "odd-1"]
        page.click("th:nth-child(2)")  # status, ascending
        assert names() == ["bad-1", "good-1", "good-2", "odd-1"]
        page.click("th:nth-child(2)")  # descending
        assert names()[0] == "odd-1"
        page.select_option("#status", "consistent")
        assert sorted(names()) == ["good-1", "good-2"] and page.inner_text("#shown") == "2"
        page.fill("#q", "2")
        assert names() == ["good-2"]
        assert errors == []
        browser.close()


@pytest.mark.slow
def test_a_killed_batch_leaves_no_half_written_manual_and_resumes(tmp_path: Path) -> None:
    """The batch process killed while a manual runs: its folder never appears, its worker dies with the
    batch, and the next batch cleans the staging folder up and runs it."""
    src = manuals(tmp_path, "good-1", "slow-1")
    out = tmp_path / "out"
    script = ("import sys; from pathlib import Path; from atsg.batch import Settings, read_sources, run_batch; "
              "from tests.batch import runners; "
              "run_batch(read_sources(Path(sys.argv[1])), Path(sys.argv[2]), Settings(timeout=300), jobs=2, "
              "runner=runners.behaving)")
    root = Path(__file__).resolve().parents[2]
    proc = subprocess.Popen([sys.executable, "-c", script, str(src), str(out)], cwd=root)
    deadline = time.monotonic() + 120
    # good-1 recorded (its folder appears just before the batch hears of it and rewrites batch.json), and
    # slow-1 running in its staging folder (on a loaded machine its process may start after good-1 ends)
    while not ((out / BATCH_JSON).exists() and list((out / ".staging").glob("slow-1.*"))) \
            and time.monotonic() < deadline:
        time.sleep(0.2)
    assert (out / "good-1").exists()
    staged = list((out / ".staging").glob("slow-1.*"))
    assert staged, "the slow manual should be running in its staging folder"
    proc.kill()
    proc.wait()
    time.sleep(3)  # the worker dies with its forkserver; it must not swap anything in later
    assert not (out / "slow-1").exists()
    assert json.loads((out / BATCH_JSON).read_text())["manuals"][0]["name"] == "good-1"
    (src / "slow-1").rename(src / "fast-1")
    again = run_batch(read_sources(src), out, FAST, runner=runners.behaving)
    assert statuses(again) == {"fast-1": "consistent", "good-1": "skipped"}
    assert not (out / ".staging").exists()


def test_the_forkserver_preloads_every_atsg_module_a_manual_imports(tmp_path: Path) -> None:
    """A module a manual's run imports and PRELOAD lacks is imported again in every manual's process."""
    script = f"""
import importlib, sys
from pathlib import Path
from atsg.batch.engines.local import PRELOAD
for name in PRELOAD:
    importlib.import_module(name)
before = set(sys.modules)
from atsg.batch import Settings, read_sources
from atsg.batch.job import run_pipeline
listing = Path({str(tmp_path / "list.yaml")!r})
listing.write_text("- {{name: chair, manual: {EXAMPLE / "manual.pdf"}, catalog: {EXAMPLE / "catalog.yaml"}}}\\n")
source = read_sources(listing)[0]
run_pipeline(source, Path({str(tmp_path / "out")!r}),
             Settings(detector="labels", labels=Path({str(EXAMPLE / "truth-detections.json")!r})))
print(sorted(m for m in set(sys.modules) - before if m.split(".")[0] in ("atsg", "pygraphviz", "rich")))
"""
    got = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert got.returncode == 0, got.stderr
    assert got.stdout.strip().splitlines()[-1] == "[]"


_CLUSTER_JOBS = ("import ray, sys; ray.init(address=sys.argv[1], include_dashboard=False, log_to_driver=False); "
                 "print(len(ray._private.state.jobs()))")
_PRIVATE_BATCH = ("import sys; from pathlib import Path; from atsg.batch import Settings, read_sources, run_batch; "
                  "run_batch(read_sources(Path(sys.argv[1])), Path(sys.argv[2]), "
                  "Settings(detector='labels', labels=Path(sys.argv[3]), cell='none'), engine='ray', address=None)")


@pytest.mark.slow
def test_no_address_starts_a_private_ray_even_beside_a_running_cluster(tmp_path: Path, ray_address: str) -> None:
    """With no --address, a batch runs on a Ray of its own: a bare ray.init() would join the cluster that
    RAY_ADDRESS (or a head on this machine) names, and run strangers' manuals on someone else's workers."""
    src = tmp_path / "sources"
    (src / "one").mkdir(parents=True)
    shutil.copy(EXAMPLE / "manual.pdf", src / "one" / "manual.pdf")
    shutil.copy(EXAMPLE / "catalog.yaml", src / "one" / "catalog.yaml")
    env = {**os.environ, "RAY_ADDRESS": ray_address}

    def cluster_jobs() -> int:
        got = subprocess.run([sys.executable, "-c", _CLUSTER_JOBS, ray_address], capture_output=True, text=True,
                             timeout=120, env=env)
        assert got.returncode == 0, got.stderr[-2000:]
        return int(got.stdout.split()[-1])

    before = cluster_jobs()
    ran = subprocess.run([sys.executable, "-c", _PRIVATE_BATCH, str(src), str(tmp_path / "out"),
                          str(EXAMPLE / "truth-detections.json")], capture_output=True, text=True, timeout=600, env=env)
    assert ran.returncode == 0, ran.stderr[-2000:]
    assert json.loads((tmp_path / "out" / BATCH_JSON).read_text())["manuals"][0]["status"] == "consistent"
    # The second count's own driver is the one new job: the batch's driver joined no cluster.
    assert cluster_jobs() == before + 1
