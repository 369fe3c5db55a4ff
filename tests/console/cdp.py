"""A small client of Chromium's DevTools protocol over a WebSocket
(python3-websocket), for tests/console/console_test.py: start a headless
Chromium, drive one page, and collect every JavaScript error, console error
and failed request the page meets."""

import base64
import json
import os
import re
import shutil
import subprocess
import tempfile
import time
import urllib.request
import zlib

import websocket


class Chromium:
    """One headless Chromium with one page. `problems` lists what went wrong
    in the page (exceptions, console errors, requests answered >= 400 or
    failed), except what matches a pattern of `allowed`."""

    def __init__(self, binary="chromium", width=1280, height=900):
        self.profile = tempfile.mkdtemp(prefix="sightline-chromium-")
        args = [
            binary, "--headless=new", "--remote-debugging-port=0",
            f"--user-data-dir={self.profile}", f"--window-size={width},{height}",
            # WebGL without a GPU: SwiftShader, Chromium's software renderer.
            "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
            "--no-first-run", "--no-default-browser-check", "--disable-extensions",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--disable-default-apps", "--mute-audio", "--hide-scrollbars",
            # Containers often have a small /dev/shm, which crashes Chromium's renderer.
            "--disable-dev-shm-usage",
            "about:blank",
        ]
        if os.geteuid() == 0:
            args.insert(1, "--no-sandbox")  # Chromium refuses to run as root with its sandbox
        # Its messages go to a file: a pipe nobody reads would fill and stall it.
        self.stderr_path = os.path.join(self.profile, "stderr.txt")
        with open(self.stderr_path, "wb") as stderr:
            self.process = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=stderr,
                                            start_new_session=True)
        port_file = os.path.join(self.profile, "DevToolsActivePort")
        deadline = time.monotonic() + 30
        while not os.path.exists(port_file) or os.path.getsize(port_file) == 0:
            if self.process.poll() is not None or time.monotonic() > deadline:
                with open(self.stderr_path, errors="replace") as f:
                    message = "chromium did not start: " + f.read()[-2000:]
                if self.process.poll() is None:
                    os.killpg(self.process.pid, 9)
                    self.process.wait()
                shutil.rmtree(self.profile, ignore_errors=True)
                raise RuntimeError(message)
            time.sleep(0.05)
        with open(port_file) as f:
            port = int(f.readline())
        targets = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10))
        page = next(t for t in targets if t["type"] == "page")
        self.ws = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=60,
                                              suppress_origin=True)
        self.next_id = 0
        self.problems = []
        self.allowed = []
        self.log = []
        for domain in ("Runtime", "Log", "Network", "Page"):
            self.send(f"{domain}.enable")

    def close(self):
        try:
            self.ws.close()
        except Exception:
            pass
        os.killpg(self.process.pid, 15)
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(self.process.pid, 9)
            self.process.wait()
        shutil.rmtree(self.profile, ignore_errors=True)

    def _problem(self, text):
        if any(re.search(pattern, text) for pattern in self.allowed):
            self.log.append("allowed: " + text)
        else:
            self.problems.append(text)

    def _event(self, message):
        method = message.get("method")
        params = message.get("params", {})
        if method == "Runtime.exceptionThrown":
            details = params["exceptionDetails"]
            text = details.get("exception", {}).get("description") or details.get("text")
            self._problem(f"exception: {text} at {details.get('url', '')}:{details.get('lineNumber')}")
        elif method == "Runtime.consoleAPICalled":
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in params.get("args", []))
            if params["type"] in ("error", "assert"):
                self._problem(f"console.{params['type']}: {text}")
            else:
                self.log.append(f"console.{params['type']}: {text}")
        elif method == "Log.entryAdded":
            entry = params["entry"]
            if entry["level"] == "error":
                self._problem(f"log: {entry.get('text')} {entry.get('url', '')}")
        elif method == "Network.responseReceived":
            response = params["response"]
            if response["status"] >= 400:
                self._problem(f"HTTP {response['status']}: {response['url']}")
        elif method == "Network.loadingFailed":
            self._problem(f"request failed: {params.get('errorText')} ({params.get('type')})")

    def send(self, method, params=None, timeout=60):
        self.next_id += 1
        mine = self.next_id
        self.ws.send(json.dumps({"id": mine, "method": method, "params": params or {}}))
        deadline = time.monotonic() + timeout
        while True:
            self.ws.settimeout(max(0.1, deadline - time.monotonic()))
            message = json.loads(self.ws.recv())
            if message.get("id") == mine:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message.get("result", {})
            self._event(message)
            if time.monotonic() > deadline:
                raise TimeoutError(method)

    def pump(self, seconds=0.0):
        """Reads the events that arrived (for `seconds` at least)."""
        deadline = time.monotonic() + seconds
        while True:
            self.ws.settimeout(max(0.01, deadline - time.monotonic()))
            try:
                self._event(json.loads(self.ws.recv()))
            except websocket.WebSocketTimeoutException:
                if time.monotonic() >= deadline:
                    return

    def evaluate(self, expression, await_promise=False):
        result = self.send("Runtime.evaluate", {
            "expression": expression, "returnByValue": True, "awaitPromise": await_promise})
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def wait_for(self, expression, timeout=30, what=None):
        deadline = time.monotonic() + timeout
        while True:
            value = self.evaluate(expression)
            if value:
                return value
            if time.monotonic() > deadline:
                raise TimeoutError(f"waited {timeout} s for {what or expression}; problems: {self.problems}")
            self.pump(0.05)

    def navigate(self, url):
        self.send("Page.navigate", {"url": url})

    def screenshot(self, selector=None):
        """A PNG of the viewport, or of the element `selector`."""
        params = {"format": "png"}
        if selector:
            box = self.evaluate(f"(() => {{ const r = document.querySelector({json.dumps(selector)})"
                                ".getBoundingClientRect(); return [r.x, r.y, r.width, r.height]; })()")
            params["clip"] = {"x": box[0], "y": box[1], "width": box[2], "height": box[3], "scale": 1}
        else:
            params["captureBeyondViewport"] = False
        return base64.b64decode(self.send("Page.captureScreenshot", params)["data"])


def png_pixels(png):
    """(width, height, rows of RGB(A) bytes) of an 8-bit, non-interlaced PNG,
    as Chromium writes them."""
    assert png[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos = 8
    data = b""
    width = height = channels = 0
    while pos < len(png):
        length = int.from_bytes(png[pos:pos + 4], "big")
        kind = png[pos + 4:pos + 8]
        body = png[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            width, height = int.from_bytes(body[0:4], "big"), int.from_bytes(body[4:8], "big")
            depth, colour, interlace = body[8], body[9], body[12]
            assert depth == 8 and interlace == 0 and colour in (2, 6), "unsupported PNG"
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            data += body
    raw = zlib.decompress(data)
    stride = width * channels
    rows = []
    previous = bytearray(stride)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if kind == 1:
            for i in range(channels, stride):
                line[i] = (line[i] + line[i - channels]) & 0xFF
        elif kind == 2:
            for i in range(stride):
                line[i] = (line[i] + previous[i]) & 0xFF
        elif kind == 3:
            for i in range(stride):
                left = line[i - channels] if i >= channels else 0
                line[i] = (line[i] + ((left + previous[i]) >> 1)) & 0xFF
        elif kind == 4:
            for i in range(stride):
                a = line[i - channels] if i >= channels else 0
                b = previous[i]
                c = previous[i - channels] if i >= channels else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 0xFF
        rows.append(line)
        previous = line
    return width, height, channels, rows


def pixel_spread(png):
    """(distinct colours, share of pixels unlike the most common one): a
    blank canvas has one colour and a share of 0."""
    width, height, channels, rows = png_pixels(png)
    counts = {}
    for line in rows:
        for x in range(0, width * channels, channels):
            key = bytes(line[x:x + 3])
            counts[key] = counts.get(key, 0) + 1
    background = max(counts.values())
    return len(counts), 1 - background / (width * height)
