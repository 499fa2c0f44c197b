"""The report in a real browser: headless Chromium (Debian's `chromium`, installed by
scripts/test.sh when missing) opens `samplekit demo`'s page from a loopback server through the
DevTools protocol and checks that every image loaded (naturalWidth > 0), every image-valued
figure (an `<img>` or an SVG `<image>`) is shown at a whole multiple of its pixels, every plot
has a title and both axis labels, nothing was logged as an error, nothing was requested from
outside the page's directory, and the page's script sorts a table and zooms a scatter plot.
It saves a screenshot of the first screen (target/test-artifacts/report.png) and one per
section (report-SECTION.png) as test artefacts, and the page's weight and load time
(report-load.txt). A copy of the page with one broken image must fail the same check. The
study page (`samplekit study --report`) gets the same checks.

The README's picture, docs/report.png, is that screenshot; docs/report-sections.txt lists the
report's sections when it was taken, and the test fails when the report's sections differ
(`scripts/screenshot.sh` regenerates both)."""

import base64
import functools
import http.server
import json
import os
import pathlib
import re
import shutil
import subprocess
import tempfile
import threading
import time
import urllib.request

import pytest

import websocket  # websocket-client, installed by scripts/test.sh  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "target" / "test-artifacts"
DOCS_PNG = ROOT / "docs" / "report.png"
DOCS_SECTIONS = ROOT / "docs" / "report-sections.txt"


def _sections(html: str) -> list[str]:
    """The report's headings, "h2 Patterns", "h3 sobol", ... in order."""
    return [f"h{level} {text.strip()}" for level, text in re.findall(r"<h([23])[^>]*>([^<]*)", html)]


def _png_size(data: bytes) -> tuple[int, int]:
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    pytest.fail("headless Chromium is needed: scripts/test.sh installs Debian's chromium package")


class Browser:
    """One headless Chromium with a fresh profile, driven over the DevTools protocol."""

    def __init__(self):
        self.profile = tempfile.mkdtemp(prefix="samplekit-chromium-")
        self.proc = subprocess.Popen(
            [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--disable-extensions", "--hide-scrollbars", f"--user-data-dir={self.profile}",
             "--remote-debugging-port=0", "--window-size=1280,900", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = pathlib.Path(self.profile) / "DevToolsActivePort"
        deadline = time.time() + 60
        while not (port_file.exists() and port_file.read_text().strip()):
            if self.proc.poll() is not None or time.time() > deadline:
                self.close()
                raise RuntimeError("chromium did not start its DevTools server")
            time.sleep(0.1)
        self.port = int(port_file.read_text().split()[0])
        pages = json.load(urllib.request.urlopen(f"http://127.0.0.1:{self.port}/json/list", timeout=10))
        page = next(p for p in pages if p["type"] == "page")
        self.ws = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=60, suppress_origin=True)
        self.next_id = 0
        self.events = []

    def call(self, method, **params):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == self.next_id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def wait_for(self, event, timeout=60):
        deadline = time.time() + timeout
        while time.time() < deadline:
            if any(e.get("method") == event for e in self.events):
                return
            self.events.append(json.loads(self.ws.recv()))
        raise TimeoutError(event)

    def open(self, url):
        """Loads `url`; returns (images that did not load, error messages logged)."""
        self.events = []
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.call(f"{domain}.enable")
        self.call("Emulation.setDeviceMetricsOverride", width=1280, height=900, deviceScaleFactor=1, mobile=False)
        self.call("Page.navigate", url=url)
        self.wait_for("Page.loadEventFired")
        check = ("JSON.stringify([...document.images].filter(i => !(i.complete && i.naturalWidth > 0))"
                 ".map(i => i.getAttribute('src')))")
        broken = json.loads(self.call("Runtime.evaluate", expression=check, returnByValue=True)["result"]["value"])
        count = self.call("Runtime.evaluate", expression="document.images.length", returnByValue=True)
        self.call("Runtime.evaluate", expression="1")  # drain events logged during the checks
        errors = []
        for e in self.events:
            p = e.get("params", {})
            if e.get("method") == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                errors.append(" ".join(str(a.get("value", a.get("description"))) for a in p.get("args", [])))
            elif e.get("method") == "Runtime.exceptionThrown":
                errors.append(p["exceptionDetails"].get("text", "exception"))
            elif e.get("method") == "Log.entryAdded" and p["entry"]["level"] == "error":
                errors.append(f"{p['entry']['text']} {p['entry'].get('url', '')}")
        return broken, errors, count["result"]["value"]

    def evaluate(self, expression):
        """The value of a JavaScript expression (awaited when it is a promise)."""
        r = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            raise RuntimeError(r["exceptionDetails"])
        return r["result"].get("value")

    def requested(self):
        """URLs the page requested since it was opened."""
        return [e["params"]["request"]["url"] for e in self.events if e.get("method") == "Network.requestWillBeSent"]

    def screenshot(self, path):
        data = self.call("Page.captureScreenshot", format="png")["data"]
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_bytes(base64.b64decode(data))
        os.replace(tmp, path)

    def close(self):
        try:
            self.ws.close()
        except Exception:
            pass
        self.proc.kill()
        self.proc.wait()
        shutil.rmtree(self.profile, ignore_errors=True)


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def served(tmp_path_factory, report):
    """The report and a copy with one broken image, served on loopback."""
    site = tmp_path_factory.mktemp("site")
    shutil.copytree(report, site / "good")
    shutil.copytree(report, site / "bad")
    html = (site / "bad" / "index.html").read_text()
    first = html.index('<img class="px" src="') + len('<img class="px" src="')
    (site / "bad" / "index.html").write_text(html[:first] + "fig/missing-" + html[first:])
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(site)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()


@pytest.fixture(scope="module")
def browser():
    b = Browser()
    yield b
    b.close()


# Every image-valued figure at a whole multiple of its pixels; every SVG image loads; every plot
# has a title and both axis labels.
FIGURE_CHECK = """(async () => {
  const out = {scale: [], broken: [], labels: [], images: 0, plots: 0};
  const whole = (k, kh) => k >= 1 && Math.abs(k - Math.round(k)) < 1e-6 && Math.abs(kh - k) < 1e-6;
  const load = src => new Promise(done => {
    const i = new Image();
    i.onload = () => done([i.naturalWidth, i.naturalHeight]);
    i.onerror = () => done(null);
    i.src = src;
  });
  for (const img of document.images) {
    const r = img.getBoundingClientRect();
    out.images++;
    if (!whole(r.width / img.naturalWidth, r.height / img.naturalHeight))
      out.scale.push(img.getAttribute("src") + " at " + r.width + "/" + img.naturalWidth);
  }
  for (const im of document.querySelectorAll("svg image")) {
    const src = im.getAttribute("href");
    const size = await load(src);
    out.images++;
    if (!size) { out.broken.push(src); continue; }
    const r = im.getBoundingClientRect();
    if (!whole(r.width / size[0], r.height / size[1]))
      out.scale.push(src + " at " + r.width + "/" + size[0]);
  }
  for (const svg of document.querySelectorAll("svg.plot")) {
    out.plots++;
    for (const c of ["title", "xlabel", "ylabel"]) {
      const t = svg.querySelector("text." + c);
      if (!t || !t.textContent.trim()) out.labels.push(c + " missing in " + svg.outerHTML.slice(0, 120));
    }
  }
  return out;
})()"""


def check_figures(browser, base):
    out = browser.evaluate(FIGURE_CHECK)
    assert out["broken"] == [] and out["scale"] == [] and out["labels"] == [], out
    outside = [u for u in browser.requested() if not (u.startswith(base) or u.startswith("data:"))]
    assert outside == []
    return out


def test_report_loads_in_chromium(browser, served, report):
    broken, errors, count = browser.open(f"{served}/good/index.html")
    html = (report / "index.html").read_text()
    assert count == html.count("<img ") and count > 30
    assert broken == [] and errors == []
    out = check_figures(browser, f"{served}/good/")
    assert out["plots"] == html.count('<svg class="plot') and out["plots"] > 60
    assert out["images"] == count + html.count("<image ")
    load_ms = browser.evaluate("performance.getEntriesByType('navigation')[0].loadEventEnd")
    weight = sum(p.stat().st_size for p in report.rglob("*") if p.is_file())
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    (ARTIFACTS / "report-load.txt").write_text(f"page weight {weight / 1e6:.2f} MB, load {load_ms:.0f} ms\n")
    assert weight < 15e6, weight
    browser.screenshot(ARTIFACTS / "report.png")
    png = (ARTIFACTS / "report.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20000
    sections = _sections(html)
    if os.environ.get("SAMPLEKIT_UPDATE_DOCS") == "1":  # scripts/screenshot.sh
        shutil.copyfile(ARTIFACTS / "report.png", DOCS_PNG)
        DOCS_SECTIONS.write_text("\n".join(sections) + "\n")
    # the README's picture shows the report as it is: the same sections, the same screen
    assert DOCS_SECTIONS.read_text().splitlines() == sections, \
        "the report's sections changed since docs/report.png was taken: run scripts/screenshot.sh"
    assert _png_size(DOCS_PNG.read_bytes()) == _png_size(png) == (1280, 900)
    for section in re.findall(r'<h2 id="([^"]+)"', html):
        browser.evaluate(f"document.getElementById('{section}').scrollIntoView(); 1")
        browser.screenshot(ARTIFACTS / f"report-{section}.png")
        assert (ARTIFACTS / f"report-{section}.png").stat().st_size > 10000


SORT = """(() => {
  const table = document.querySelector("#gallery ~ table.sortable");
  const th = table.rows[0].cells[2];
  const column = () => Array.from(table.rows).slice(1).map(r => parseFloat(r.cells[2].textContent.replace(/^\\[/, "")));
  th.click();
  const up = column();
  th.click();
  return [th.textContent, up, column()];
})()"""

ZOOM = """(() => {
  const svg = document.querySelector("svg[data-zoom]");
  const data = svg.querySelector("svg.data");
  svg.scrollIntoView();
  const r = data.getBoundingClientRect();
  data.dispatchEvent(new WheelEvent("wheel", {deltaY: -100, clientX: r.left + r.width / 2,
    clientY: r.top + r.height / 2, bubbles: true, cancelable: true}));
  const zoomed = [data.getAttribute("viewBox"), svg.querySelector(".zoom-range").textContent];
  data.dispatchEvent(new MouseEvent("dblclick", {bubbles: true}));
  return [data.width.baseVal.value, zoomed, data.getAttribute("viewBox")];
})()"""


def test_tables_sort_and_scatter_plots_zoom(browser, served):
    browser.open(f"{served}/good/index.html")
    head, up, down = browser.evaluate(SORT)
    assert head.startswith("D*") and up == sorted(up) and down == sorted(up, reverse=True) and len(up) > 5
    width, (box, readout), reset = browser.evaluate(ZOOM)
    x, y, w, h = map(float, box.split())
    # about the pointer (the centre, to the layout's rounding)
    assert w == pytest.approx(0.8 * width) and x == pytest.approx(0.1 * width, abs=0.5)
    # the readout names the visible part of the unit square: 0.8 of each axis, 1.25×
    lo_x, hi_x, lo_y, hi_y = map(float, re.findall(r"[0-9.]+(?=[–,])|(?<=–)[0-9.]+", readout)[:4])
    assert hi_x - lo_x == pytest.approx(0.8, abs=1e-3) and hi_y - lo_y == pytest.approx(0.8, abs=1e-3)
    assert readout.endswith("(1.3×)")
    assert reset == f"0 0 {width:g} {width:g}"


def test_a_broken_image_is_caught(browser, served):
    broken, errors, _ = browser.open(f"{served}/bad/index.html")
    assert len(broken) == 1 and broken[0].startswith("fig/missing-")
    assert any("404" in e or "Failed to load" in e for e in errors), errors


def test_the_study_page_shows_its_charts(browser, cli, tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text('patterns = ["sobol", "random"]\ndims = [2]\nlog2_n = [4, 8]\nseeds = 4\n'
                   'integrands = ["gauss"]\nmetrics = ["l2star"]\n')
    r = subprocess.run([cli, "study", str(cfg), "-o", str(tmp_path / "s.csv"), "--report", str(tmp_path / "rep")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(tmp_path / "rep")))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        base = f"http://127.0.0.1:{server.server_address[1]}/"
        broken, errors, _ = browser.open(base + "index.html")
        assert broken == [] and errors == []
        # one chart per measure (the integrand's RMSE, the metric), each with both curves
        out = check_figures(browser, base)
        assert out["plots"] == 2
        legends = browser.evaluate("Array.from(document.querySelectorAll('svg.plot text.legend')).map(t => t.textContent)")
        assert sum(t.startswith(("sobol (", "random (")) for t in legends) == 4
        browser.screenshot(ARTIFACTS / "study.png")
    finally:
        server.shutdown()
