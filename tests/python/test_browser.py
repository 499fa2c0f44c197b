"""The report in a real browser: headless Chromium (Debian's `chromium`, installed by
scripts/test.sh when missing) opens `samplekit demo`'s page from a loopback server through the
DevTools protocol, checks that every image loaded (naturalWidth > 0) and that nothing was
logged as an error, and saves a screenshot of the first screen as a test artefact
(target/test-artifacts/report.png). A copy of the page with one broken image must fail the
same check.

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
        for domain in ("Page", "Runtime", "Log"):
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
    first = html.index('<img src="') + len('<img src="')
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


def test_report_loads_in_chromium(browser, served, report):
    broken, errors, count = browser.open(f"{served}/good/index.html")
    html = (report / "index.html").read_text()
    assert count == html.count("<img ") and count > 50
    assert broken == [] and errors == []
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


def test_a_broken_image_is_caught(browser, served):
    broken, errors, _ = browser.open(f"{served}/bad/index.html")
    assert len(broken) == 1 and broken[0].startswith("fig/missing-")
    assert any("404" in e or "Failed to load" in e for e in errors), errors
