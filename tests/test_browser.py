"""The report in a real browser: headless Chromium opens the page from disk, and it must
render without console errors, without a network request, without horizontal scrolling
at a laptop's width, and with every figure laid out. Screenshots (the first screen at
1366 x 900 and the full page) are saved under pytest's tmp dir for a person to look at.

Chromium is driven through its DevTools protocol. The test skips when Chromium is
missing, except under CI (CI=true), where that is a failure: .ci/run installs it.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import shutil
import signal
import subprocess
import time
import urllib.request
from collections.abc import Iterator
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pytest
from websockets.sync.client import ClientConnection, connect

from validate import crosscheck, outputs
from validate.crosscheck import erd, sweep
from validate.render import crosscheck_page, crosscheck_sweep, html

FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--no-first-run", "--hide-scrollbars",
)  # fmt: skip
LAPTOP = (1366, 900)
FIGURE_IDS = (
    "fig-path", "fig-motion", "fig-tracking", "fig-joints", "fig-torques", "fig-parts",
    "fig-convergence", "fig-energy",
)  # fmt: skip
# Generous: the machine is shared, and Chromium's first start builds its profile.
TIMEOUT_S = 60.0


def chromium() -> str:
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        if os.environ.get("CI") == "true":
            pytest.fail("chromium is not installed; .ci/run installs it with apt-get")
        pytest.skip("chromium is not installed (apt-get install chromium)")
    return found


class DevTools:
    """A page of a running Chromium, spoken to over the DevTools protocol."""

    def __init__(self, ws: ClientConnection) -> None:
        self.ws = ws
        self.events: list[dict[str, Any]] = []
        self._next_id = 0

    def call(self, method: str, **params: Any) -> dict[str, Any]:
        self._next_id += 1
        self.ws.send(json.dumps({"id": self._next_id, "method": method, "params": params}))
        while True:
            message = json.loads(self.ws.recv(timeout=TIMEOUT_S))
            if message.get("id") == self._next_id:
                assert "error" not in message, f"{method}: {message['error']}"
                return message["result"]
            self.events.append(message)

    def wait_for(self, event: str) -> None:
        deadline = time.monotonic() + TIMEOUT_S
        while not any(e.get("method") == event for e in self.events):
            self.events.append(json.loads(self.ws.recv(timeout=deadline - time.monotonic())))

    def evaluate(self, expression: str) -> Any:
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        assert "exceptionDetails" not in result, result["exceptionDetails"]
        return result["result"]["value"]

    def screenshot(self, path: Path, *, full_page: bool) -> None:
        params: dict[str, Any] = {"format": "png"}
        if full_page:
            size = self.call("Page.getLayoutMetrics")["cssContentSize"]
            params |= {
                "captureBeyondViewport": True,
                "clip": {"x": 0, "y": 0, "width": size["width"], "height": size["height"],
                         "scale": 1},
            }  # fmt: skip
        path.write_bytes(base64.b64decode(self.call("Page.captureScreenshot", **params)["data"]))


@contextlib.contextmanager
def browser(profile: Path, log: Path) -> Iterator[DevTools]:
    """Starts Chromium with a fresh profile and yields its first page; always stops it."""
    with log.open("wb") as stderr:
        proc = subprocess.Popen(
            [chromium(), *FLAGS, f"--user-data-dir={profile}", "--remote-debugging-port=0",
             f"--window-size={LAPTOP[0]},{LAPTOP[1]}", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=stderr, start_new_session=True,
        )  # fmt: skip
    try:
        port = _devtools_port(profile / "DevToolsActivePort", proc, log)
        # Local connections only: no proxy from the environment.
        opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))
        with opener.open(f"http://127.0.0.1:{port}/json/list", timeout=TIMEOUT_S) as r:
            targets = json.load(r)
        url = next(t["webSocketDebuggerUrl"] for t in targets if t["type"] == "page")
        with connect(url, max_size=None, proxy=None, open_timeout=TIMEOUT_S) as ws:
            yield DevTools(ws)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def _devtools_port(active_port: Path, proc: subprocess.Popen[bytes], log: Path) -> int:
    deadline = time.monotonic() + TIMEOUT_S
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            pytest.fail(f"chromium exited with {proc.returncode}: {log.read_text()[-2000:]}")
        text = active_port.read_text() if active_port.exists() else ""
        if "\n" in text:
            return int(text.split("\n")[0])
        time.sleep(0.05)
    pytest.fail(f"chromium did not open its DevTools port in {TIMEOUT_S} s")


def problems(events: list[dict[str, Any]]) -> list[str]:
    """Console errors and warnings, uncaught exceptions, and requests off the disk."""
    found = []
    for e in events:
        method, params = e.get("method"), e.get("params", {})
        if method == "Runtime.exceptionThrown":
            found.append(f"uncaught: {params['exceptionDetails']}")
        elif method == "Runtime.consoleAPICalled" and params["type"] in (
            "error",
            "warning",
            "assert",
        ):
            found.append(f"console.{params['type']}: {params['args']}")
        elif method == "Log.entryAdded" and params["entry"]["level"] in ("error", "warning"):
            found.append(f"log {params['entry']['level']}: {params['entry']['text']}")
        elif method == "Network.requestWillBeSent":
            url = params["request"]["url"]
            if not url.startswith(("file:", "data:", "about:")):
                found.append(f"network request: {url}")
        elif method == "Network.loadingFailed":
            found.append(f"failed to load: {params.get('errorText')}")
    return found


@pytest.fixture(scope="module")
def page(tmp_path_factory: pytest.TempPathFactory, example3a_results) -> Path:
    folder = tmp_path_factory.mktemp("browser")
    json_path = folder / "example3a.json"
    json_path.write_text(example3a_results.to_json(), "utf-8")
    path = outputs.page_path(json_path)
    page = html.run_page(example3a_results, path, command="python -m validate example3a",
                         date=datetime.now(UTC), json_path=json_path)  # fmt: skip
    outputs.write_atomic(path, page)
    return path


def open_page(tab: DevTools, page: Path) -> None:
    """Loads `page` at laptop size, recording console, log and network events."""
    for domain in ("Network", "Runtime", "Log", "Page"):
        tab.call(f"{domain}.enable")
    tab.call("Emulation.setDeviceMetricsOverride", width=LAPTOP[0], height=LAPTOP[1],
             deviceScaleFactor=1, mobile=False)  # fmt: skip
    tab.call("Page.navigate", url=page.as_uri())
    tab.wait_for("Page.loadEventFired")


def test_page_renders_in_chromium_without_errors(
    page: Path, tmp_path: Path, example3a_results
) -> None:
    with browser(tmp_path / "profile", tmp_path / "chromium.log") as tab:
        open_page(tab, page)
        layout = tab.evaluate(
            """({
              scrollWidth: document.documentElement.scrollWidth,
              innerWidth: window.innerWidth,
              verdict: document.getElementById('verdict-word').textContent.trim(),
              figures: Object.fromEntries([...document.querySelectorAll('figure')].map(
                f => [f.id, f.querySelector('svg').getBoundingClientRect().width])),
              checkRows: document.querySelectorAll('table.checks tbody tr').length,
              equations: [...document.querySelectorAll('table.equations .math')].map(box => {
                const m = box.querySelector('math'), r = m.getBoundingClientRect();
                return {id: box.closest('tr').dataset.id, width: r.width, height: r.height,
                        // past the page's column (the table scrolls inside it otherwise)
                        overflow: r.right - box.closest('.scroll').getBoundingClientRect().right,
                        source: [...m.querySelectorAll('annotation')].map(
                          a => a.getClientRects().length)};
              }),
              equationsScroll: (s => s.scrollWidth - s.clientWidth)(
                document.querySelector('table.equations').closest('.scroll')),
            })"""
        )
        tab.screenshot(tmp_path / "shot.png", full_page=False)
        tab.screenshot(tmp_path / "full.png", full_page=True)
        found = problems(tab.events)

    assert found == [], f"page {page} in Chromium: {found}"
    assert layout["verdict"] == "PASS"
    assert layout["checkRows"] == len(example3a_results.checks)
    assert layout["scrollWidth"] <= layout["innerWidth"], f"horizontal scrolling: {layout}"
    assert tuple(layout["figures"]) == FIGURE_IDS
    for fig_id, width in layout["figures"].items():
        assert width > 0.6 * LAPTOP[0], f"{fig_id} is drawn {width} px wide"
    # Every printed and corrected equation is laid out as math, within its column, and
    # its LaTeX annotation is not drawn.
    corrected = sum(e.corrected is not None for e in example3a_results.equations)
    assert len(layout["equations"]) == len(example3a_results.equations) + corrected == 14
    for eq in layout["equations"]:
        assert eq["width"] > 50 and eq["height"] > 10, eq
        assert eq["overflow"] <= 0.5, f"{eq['id']} runs {eq['overflow']} px out of its column"
        assert eq["source"] == [0], eq
    assert layout["equationsScroll"] <= 0, "the equations table scrolls sideways"
    png = (tmp_path / "shot.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert int.from_bytes(png[16:20], "big") == LAPTOP[0]  # IHDR width
    print(f"screenshots: {tmp_path / 'shot.png'}, {tmp_path / 'full.png'}")


# Computed styles that make the pages one family; {table} is the page's main table.
FAMILY = """(() => {
  const style = (selector, props) => {
    const s = getComputedStyle(document.querySelector(selector));
    return props.map(p => s.getPropertyValue(p));
  };
  return {
    body: style('body', ['font-family', 'font-size', 'background-color', 'color']),
    main: style('main', ['max-width', 'padding-left', 'background-color']),
    h1: style('h1', ['font-size', 'font-weight']), h2: style('h2', ['font-size', 'border-bottom']),
    banner: style('#verdict', ['border-top-color', 'background-color', 'border-radius']),
    word: style('#verdict-word', ['font-size', 'color']),
    head: style('{table} thead th', ['font-size', 'color']),
    badge: style('{table} .badge', ['color', 'background-color', 'border-radius']),
    provenance: style('.provenance dt', ['color']),
  };
})()"""


def test_crosscheck_page_renders_in_chromium_like_the_run_page(page: Path, tmp_path: Path) -> None:
    result = crosscheck.run(erd.find("double_pendulum_simple"), n=50)
    json_path = tmp_path / "crosscheck.json"
    json_path.write_text(result.to_json(), "utf-8")
    xc_page = outputs.page_path(json_path)
    outputs.write_atomic(xc_page, crosscheck_page.page(result, xc_page, json_path=json_path))
    with browser(tmp_path / "profile", tmp_path / "chromium.log") as tab:
        open_page(tab, page)
        run_family = tab.evaluate(FAMILY.replace("{table}", "table.checks"))
        tab.events.clear()
        open_page(tab, xc_page)
        layout = tab.evaluate(
            """({
              scrollWidth: document.documentElement.scrollWidth,
              innerWidth: window.innerWidth,
              verdict: document.getElementById('verdict-word').textContent.trim(),
              figure: document.querySelector('#fig-gap svg').getBoundingClientRect().width,
              checkRows: document.querySelectorAll('table.checks tbody tr').length,
            })"""
        )
        xc_family = tab.evaluate(FAMILY.replace("{table}", "table.checks"))
        tab.screenshot(tmp_path / "crosscheck-full.png", full_page=True)
        found = problems(tab.events)

    assert found == [], f"page {xc_page} in Chromium: {found}"
    assert layout["verdict"] == ("PASS" if result.passed else "FAIL")
    assert layout["checkRows"] == len(result.checks)
    assert layout["scrollWidth"] <= layout["innerWidth"], f"horizontal scrolling: {layout}"
    assert layout["figure"] > 0.6 * LAPTOP[0], layout
    # The badge of a passing check on both (the pendulum passes, as Example 3A does).
    assert result.passed
    assert xc_family == run_family
    print(f"screenshot: {tmp_path / 'crosscheck-full.png'}")


# A passing, a failing (a body the libraries read differently) and a refused robot (a
# long reason naming its file).
SWEEP_ROBOTS = ["double_pendulum_simple", "bolt", "alex_psyonic_hands"]


def test_sweep_page_renders_in_chromium_like_the_run_page(page: Path, tmp_path: Path) -> None:
    found_sweep = sweep.sweep(SWEEP_ROBOTS, n=50)
    assert [r.verdict for r in found_sweep.rows] == ["PASS", "FAIL", "REFUSED"]
    json_path = tmp_path / "crosscheck-erd-all.json"
    json_path.write_text(found_sweep.to_json(), "utf-8")
    sweep_page = outputs.page_path(json_path)
    text = crosscheck_sweep.page(found_sweep, sweep_page, json_path=json_path,
                                      command="python -m validate crosscheck --erd all",
                                      date=datetime.now(UTC))  # fmt: skip
    outputs.write_atomic(sweep_page, text)
    with browser(tmp_path / "profile", tmp_path / "chromium.log") as tab:
        open_page(tab, page)
        run_family = tab.evaluate(FAMILY.replace("{table}", "table.checks"))
        tab.events.clear()
        open_page(tab, sweep_page)
        layout = tab.evaluate(
            """({
              scrollWidth: document.documentElement.scrollWidth,
              innerWidth: window.innerWidth,
              verdict: document.getElementById('verdict-word').textContent.trim(),
              rows: [...document.querySelectorAll('table.robots tbody tr')].map(
                tr => tr.dataset.verdict),
              refused: [...document.querySelectorAll('details.refusals li')].map(
                li => li.dataset.robot),
              tableScroll: (s => s.scrollWidth - s.clientWidth)(
                document.querySelector('table.robots').closest('.scroll')),
              // every column on screen, the last (what explains it) included
              lastColumnRight: document.querySelector('table.robots thead th:last-child')
                .getBoundingClientRect().right,
              mainRight: document.querySelector('main').getBoundingClientRect().right,
              failingLink: document.querySelector('#verdict a').getAttribute('href'),
            })"""
        )
        sweep_family = tab.evaluate(FAMILY.replace("{table}", "table.robots"))
        tab.screenshot(tmp_path / "sweep-full.png", full_page=True)
        found = problems(tab.events)

    assert found == [], f"page {sweep_page} in Chromium: {found}"
    assert layout["verdict"] == "FAIL"
    assert layout["rows"] == ["FAIL", "PASS"]  # failing first; the refusals folded below
    assert layout["refused"] == ["alex_psyonic_hands"]
    assert layout["scrollWidth"] <= layout["innerWidth"], f"horizontal scrolling: {layout}"
    assert layout["tableScroll"] <= 0, f"the robots table scrolls sideways: {layout}"
    assert layout["lastColumnRight"] <= layout["mainRight"], layout
    assert layout["failingLink"] == "#robot-1"
    # The first badge of the robots table is bolt's FAIL (failures first), the run page's
    # first check's a PASS; the banner is the FAIL one (bolt fails, Example 3A passes):
    # same shapes, fail colours.
    badge = sweep_family.pop("badge")
    assert badge == ["rgb(255, 255, 255)", "rgb(179, 38, 30)", run_family.pop("badge")[2]]
    banner, word = sweep_family.pop("banner"), sweep_family.pop("word")
    assert banner[1:] == ["rgb(255, 235, 233)", run_family.pop("banner")[2]], banner
    assert word == [run_family.pop("word")[0], "rgb(179, 38, 30)"], word
    assert sweep_family == run_family
    print(f"screenshot: {tmp_path / 'sweep-full.png'}")


def test_the_browser_check_sees_errors_and_requests(tmp_path: Path) -> None:
    """The same check on a broken page must complain, or its silence means nothing."""
    bad = tmp_path / "bad.html"
    bad.write_text(
        "<!DOCTYPE html><title>bad</title><img src='http://127.0.0.1:9/missing.png'>"
        "<script>console.error('boom'); undefinedFunction();</script>",
        "utf-8",
    )
    with browser(tmp_path / "profile", tmp_path / "chromium.log") as tab:
        open_page(tab, bad)
        found = problems(tab.events)
    kinds = {f.split(":")[0] for f in found}
    assert {"console.error", "uncaught", "network request"} <= kinds, found
