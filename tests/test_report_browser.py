"""The HTML report in a real browser: Debian's Chromium, headless, driven by Playwright.

The pages open from disk (file://) with the network unused. In CI (``CI=true``) a missing Chromium or
Playwright fails these tests instead of skipping them. Screenshots go to the session's tmp dir
(``screenshots/``), each checked to show the page; the folder is printed at the end of the module with ``-s``.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from atsg.io import atsg_json
from atsg.model import Atsg, NodeKind
from atsg.report import render
from tests.corpus import CORPUS
from tests.test_report_fixtures import fixture_plan, pictures, plan_fixture, synthetic_graph

pytestmark = pytest.mark.slow  # Chromium's start-up, and a 1,000-image report opened three times

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
VIEWPORT = {"width": 1600, "height": 1000}


def _unavailable(why: str) -> None:
    if os.environ.get("CI") == "true":
        pytest.fail(f"{why}: the browser tests must run in CI (.ci/run installs Chromium)")
    pytest.skip(why)


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("playwright is not installed (pip install -e '.[dev]')")
    if not Path(CHROMIUM).exists():
        _unavailable(f"{CHROMIUM} is missing (apt-get install -y chromium)")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def shots(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    folder = tmp_path_factory.mktemp("screenshots")
    yield folder
    print(f"\nscreenshots: {folder} ({', '.join(sorted(p.name for p in folder.iterdir()))})")


def shoot(page: Any, shots: Path, name: str) -> None:
    """Save a screenshot of ``page`` as ``shots/name``, and check that it is one: a PNG of the viewport's
    size showing more than a blank page does."""
    from PIL import Image

    page.screenshot(path=shots / name)
    with Image.open(shots / name) as picture:
        assert (picture.format, picture.size) == ("PNG", (VIEWPORT["width"], VIEWPORT["height"]))
        colours = picture.convert("RGB").getcolors(maxcolors=256)  # None: more than 256
    found = 257 if colours is None else len(colours)
    assert found > 16, f"{name}: only {found} colours, a blank page"


class Page:
    """A report page, with every console error and uncaught exception it produced."""

    def __init__(self, browser: Any, path: Path) -> None:
        self.page = browser.new_page(viewport=VIEWPORT)
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.goto(path.as_uri())
        self.page.wait_for_selector("body[data-ready='1']", timeout=30000)

    def js(self, expr: str, arg: Any = None) -> Any:
        return self.page.evaluate(expr, arg)

    def text(self, selector: str) -> str:
        value: str = self.page.locator(selector).first.inner_text()
        return value

    def count(self, selector: str) -> int:
        value: int = self.page.locator(selector).count()
        return value

    def close(self) -> None:
        assert self.errors == [], self.errors
        assert all(u.startswith(("file:", "data:", "about:")) for u in self.requests), self.requests
        self.page.close()


@pytest.fixture(scope="module")
def chair_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The chair's run folder: atsg.json from ``atsg build``, a plan.json, and its report."""
    from typer.testing import CliRunner

    from atsg.cli import app

    run = tmp_path_factory.mktemp("chair")
    ex = CORPUS["office-chair"]
    runner = CliRunner()
    res = runner.invoke(app, ["build", "--catalog", str(ex.catalog), "--detections", str(ex.detections),
                              "--out", str(run), "--no-render"])
    assert res.exit_code == 0, res.output
    graph = atsg_json.read(run / "atsg.json")
    (run / "plan.json").write_text(json.dumps(plan_fixture(graph)))
    res = runner.invoke(app, ["report", str(run)])
    assert res.exit_code == 0, res.output
    return run


@pytest.fixture()
def chair(browser: Any, chair_run: Path) -> Iterator[Page]:
    page = Page(browser, chair_run / "report.html")
    yield page
    page.close()


def test_the_chair_opens_offline_and_shows_the_counts_of_its_atsg_json(chair: Page, chair_run: Path,
                                                                      shots: Path) -> None:
    graph = atsg_json.read(chair_run / "atsg.json")
    kinds = {k: sum(1 for n in graph.nodes if n.kind is k) for k in NodeKind}
    assert int(chair.text("#count-nodes")) == len(graph.nodes)
    assert int(chair.text("#count-units")) == len(graph.units)
    assert int(chair.text("#count-object")) == kinds[NodeKind.OBJECT]
    assert int(chair.text("#count-motion")) == kinds[NodeKind.MOTION]
    assert int(chair.text("#count-hand")) == kinds[NodeKind.HAND]
    # the whole chair fits the view, so every node is drawn, once for real
    assert chair.count("#graph .nd") == len(graph.nodes)
    assert chair.count("#graph .nd.ko") == kinds[NodeKind.OBJECT]
    assert chair.count("#graph .nd.km") == len(graph.units)
    assert chair.count("#graph path.e:not(.extra)") == len(graph.edges)
    assert chair.count("#graph .band") == len(graph.images)
    chair.page.locator("#tabb-tables").click()
    assert int(chair.text("#t2-object_nodes")) == graph.stats.entire.object_nodes
    assert int(chair.text("#t2-hand_nodes")) == graph.stats.entire.hand_nodes
    shoot(chair.page, shots, "chair-tables.png")


def test_clicking_a_node_shows_its_child_parts_provenance_and_image(chair: Page, chair_run: Path,
                                                                   shots: Path) -> None:
    graph = atsg_json.read(chair_run / "atsg.json")
    seat = next(u.output for u in reversed(graph.units) if u.image == 2)  # the seat with everything on it
    node = next(n for n in graph.nodes if n.id == seat)
    chair.page.locator(f"#n-{seat}").click()
    assert chair.text("#panel-title").startswith("seat")
    assert chair.count(f"#n-{seat}.sel") == 1
    parts = chair.text("#child-parts")
    assert "Main part" in parts and "seat" in parts
    total = sum(c for _, c in node.parts)
    assert f"{total} parts of {len(node.parts)} types" in parts
    rows = chair.js("() => [...document.querySelectorAll('#panel table.parts tr')].map(r => r.innerText)")
    for t, c in node.parts:
        assert any(r.split("\t")[0].strip() == t and r.split("\t")[-1].strip() == str(c) for r in rows), (t, rows)
    assert "image 2" in chair.text("#panel-body")
    assert chair.text("#panel-origin") == node.origin
    shoot(chair.page, shots, "chair-node.png")

    chair.page.locator("#n-o31").click()  # the fifth caster, regrouped from image 5 into image 4
    assert chair.text("#panel-origin") == "regrouped"
    assert "detected in image 5" in chair.text("#panel-note")
    assert "image 4" in chair.text("#panel-body")
    shoot(chair.page, shots, "chair-regrouped.png")


def test_a_proxy_selects_the_node_it_stands_for(chair: Page) -> None:
    chair.page.locator('.icard[data-image="6"] .cap').click()  # pans the graph to image 6
    assert chair.text("#panel-title").startswith("Image 6")
    proxy = chair.page.locator("#b-6 .px.ko").first  # the seat assembly, built in image 2, joined in image 6
    ref = proxy.get_attribute("data-ref")
    proxy.click()
    assert chair.count(f"#n-{ref}.sel") == 1
    assert chair.count(f'#b-6 .px[data-ref="{ref}"].sel') == 1


def test_pan_and_zoom(chair: Page) -> None:
    z0 = chair.js("atsgReport.zoom()")
    chair.page.locator("#zoom-in").click()
    assert chair.js("atsgReport.zoom()") > z0
    before = chair.page.locator("#viewport").get_attribute("transform")
    box = chair.page.locator("#graph").bounding_box()
    assert box is not None
    x, y = box["x"] + box["width"] / 2, box["y"] + 20
    chair.page.mouse.move(x, y)
    chair.page.mouse.down()
    chair.page.mouse.move(x - 200, y + 30, steps=5)
    chair.page.mouse.up()
    assert chair.page.locator("#viewport").get_attribute("transform") != before
    chair.page.locator("#fit").click()
    assert chair.count("#graph .nd") == int(chair.text("#count-nodes"))


def test_searching_a_part_highlights_its_nodes_and_units(chair: Page, chair_run: Path, shots: Path) -> None:
    graph = atsg_json.read(chair_run / "atsg.json")
    chair.page.locator("#search").fill("caster")
    chair.page.locator("#search").press("Enter")
    objects = sum(1 for n in graph.nodes if n.kind is NodeKind.OBJECT and n.name == "caster")
    joined = sum(1 for u in graph.units if u.part == "caster")
    count = chair.page.locator("#search-count")
    assert count.get_attribute("data-objects") == str(objects) == "5"
    assert count.get_attribute("data-units") == str(joined) == "5"
    assert chair.count("#graph .nd.match") == objects + joined
    assert chair.count("#graph .match.focus") >= 1
    shoot(chair.page, shots, "chair-search.png")
    chair.page.locator("#search").press("Escape")
    assert chair.count("#graph .match") == 0


def test_the_slider_steps_through_the_plan(chair: Page, chair_run: Path, shots: Path) -> None:
    plan = json.loads((chair_run / "plan.json").read_text())
    graph = atsg_json.read(chair_run / "atsg.json")
    chair.page.locator("#tabb-plan").click()
    assert chair.count("#gantt rect.g") == sum(len(a["timeline"]) for a in plan["arms"])
    t = 60.0
    chair.page.locator("#time").evaluate("(el, t) => { el.value = t; el.dispatchEvent(new Event('input')); }", t)
    want = {s["unit"] for a in plan["arms"] for s in a["timeline"] if s["start"] <= t < s["end"]}
    current = chair.page.locator("body").get_attribute("data-current") or ""
    assert set(current.split()) == want and want
    motions = {u.id: u.motion_node for u in graph.units}
    for uid in want:
        assert chair.count(f"#n-{motions[uid]}.cur") == 1
    done = {s["unit"] for a in plan["arms"] for s in a["timeline"]} - want
    done = {u for u in done if max(s["end"] for a in plan["arms"] for s in a["timeline"] if s["unit"] == u) <= t}
    assert chair.count("#graph .nd.km.done") == len(done)
    shoot(chair.page, shots, "chair-plan.png")

    chair.page.locator("#step-fwd").click()
    later = float(chair.page.locator("body").get_attribute("data-time") or 0)
    assert later > t
    chair.page.locator("#play").click()
    chair.page.wait_for_timeout(400)
    chair.page.locator("#play").click()
    assert float(chair.page.locator("body").get_attribute("data-time") or 0) > later


@pytest.fixture(scope="module")
def synth_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Atsg, Path]:
    graph = synthetic_graph(30)
    path = tmp_path_factory.mktemp("synth") / "report.html"
    path.write_text(render(graph, fixture_plan(graph), pictures(graph)), encoding="utf-8")
    return graph, path


def test_images_show_their_detections_and_light_up_their_units(browser: Any, synth_run: tuple[Atsg, Path],
                                                                shots: Path) -> None:
    graph, path = synth_run
    page = Page(browser, path)
    card = page.page.locator('.icard[data-image="2"]')
    card.hover()
    assert page.count("#b-2.hl") == 1
    assert page.count('.icard[data-image="2"] img') == 1
    box = page.page.locator('.icard[data-image="2"] svg.boxes rect[data-node]').nth(1)
    node = box.get_attribute("data-node")
    box.click()
    names = {n.id: n.name for n in graph.nodes}
    assert page.text("#panel-title").startswith(names[str(node)])
    assert page.count(f"#n-{node}.sel") == 1  # the graph panned to it and mounted its band
    shoot(page.page, shots, "synth-images.png")
    page.close()


def test_a_thousand_image_manual_opens_and_answers(browser: Any, tmp_path: Path, shots: Path) -> None:
    """A 1,000-image report opens, counts and searches. How fast is printed, not asserted (timings are no
    test's business on a shared or slow machine; it was about 1 s against a 2 s aim on 2 cores)."""
    graph = synthetic_graph(1000)
    assert len(graph.images) == 1000
    path = tmp_path / "report.html"
    path.write_text(render(graph, fixture_plan(graph), pictures(graph)), encoding="utf-8")
    # From navigation start to the first frame painted after the page's script finished, best of three
    # loads: the machine is shared, and what is measured is the page, not the neighbours.
    times: list[float] = []
    for _ in range(3):
        page = Page(browser, path)
        times.append(page.js("() => new Promise(r => requestAnimationFrame(() => setTimeout(() => "
                             "r(performance.now()), 0)))"))
        startup = {k: round(v) for k, v in page.js("window.atsgTiming").items()}
        if len(times) < 3:
            page.close()
    print(f"\n1,000-image report ({path.stat().st_size / 1e6:.1f} MB): interactive after "
          f"{', '.join(f'{t:.0f}' for t in times)} ms; start-up of the last {json.dumps(startup)}")
    assert int(page.text("#count-images").replace(",", "")) == 1000
    assert int(page.text("#count-nodes").replace(",", "")) == len(graph.nodes)
    t0 = time.perf_counter()
    page.page.locator("#graph .nd.km").first.click()
    assert page.text("#panel-title")
    page.page.locator("#search").fill("panel_501")
    page.page.locator("#search").press("Enter")
    page.page.wait_for_selector("#graph .match.focus")
    print(f"click + search across the manual: {1000 * (time.perf_counter() - t0):.0f} ms")
    shoot(page.page, shots, "synth-1000.png")
    page.close()


def test_the_planners_own_plan_drives_the_slider(browser: Any, chair_run: Path, tmp_path: Path,
                                                 shots: Path) -> None:
    import yaml

    from atsg.plan import make_plan, parse_cell, plan_json

    graph = atsg_json.read(chair_run / "atsg.json")
    cell = Path(__file__).resolve().parents[1] / "src/atsg/plan/cells/dual-arm.yaml"
    plan = plan_json.load(plan_json.dump(make_plan(graph, parse_cell(yaml.safe_load(cell.read_text())), "list")))
    path = tmp_path / "report.html"
    path.write_text(render(graph, plan), encoding="utf-8")
    page = Page(browser, path)
    page.page.locator("#tabb-plan").click()
    half = plan.metrics.makespan / 1000 / 2
    page.page.locator("#time").evaluate("(el, t) => { el.value = t; el.dispatchEvent(new Event('input')); }", half)
    current = (page.page.locator("body").get_attribute("data-current") or "").split()
    assert current and all(c in {u.id for u in graph.units} for c in current)
    shoot(page.page, shots, "chair-real-plan.png")
    page.close()


def _renamed(value: Any, old: str, new: str) -> Any:
    """Return a loaded YAML/JSON value with every string ``old`` (key or value) replaced by ``new``."""
    if isinstance(value, dict):
        return {_renamed(k, old, new): _renamed(v, old, new) for k, v in value.items()}
    if isinstance(value, list):
        return [_renamed(v, old, new) for v in value]
    return new if value == old else value


@pytest.mark.parametrize("name", ["<!--<script>", "</script><script>document.title='pwned'</script>",
                                  "<img src=x onerror=alert(1)>"])
def test_a_part_named_like_markup_leaves_the_report_alive(browser: Any, tmp_path: Path, name: str) -> None:
    import yaml
    from typer.testing import CliRunner

    from atsg.cli import app

    ex = CORPUS["office-chair"]
    cat = _renamed(yaml.safe_load(ex.catalog.read_text()), "seat", name)
    det = _renamed(json.loads(ex.detections.read_text()), "seat", name)
    (tmp_path / "catalog.yaml").write_text(yaml.safe_dump(cat, allow_unicode=True))
    (tmp_path / "detections.json").write_text(json.dumps(det))
    res = CliRunner().invoke(app, ["build", "--catalog", str(tmp_path / "catalog.yaml"), "--detections",
                                   str(tmp_path / "detections.json"), "--out", str(tmp_path / "run"), "--no-render"])
    assert res.exit_code == 0, res.output
    assert CliRunner().invoke(app, ["report", str(tmp_path / "run")]).exit_code == 0
    html = (tmp_path / "run" / "report.html").read_text()
    page = Page(browser, tmp_path / "run" / "report.html")  # waits until the page's own scripts ran
    assert page.js("document.title") != "pwned" and page.count("img[src='x']") == 0
    scripts = page.js("document.scripts.length")
    assert scripts == html.count("<script")  # no element came out of a name
    assert name in page.js("JSON.parse(document.getElementById('atsg-data').textContent).nodes ? "
                           "JSON.stringify(JSON.parse(document.getElementById('atsg-data').textContent)) : ''")
    page.close()
    md = (tmp_path / "run" / "report.md").read_text()
    assert name not in md and "&lt;" in md  # report.md shows the name, as text
