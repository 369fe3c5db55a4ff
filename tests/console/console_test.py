#!/usr/bin/env python3
"""The web console (docs/console.md) in a real headless Chromium against a
real sightlined that this test prepares with the bundled examples: every
page renders the prepared data (names and figures in the DOM, compared with
the API's own answers), the 3-D views are not blank (screenshot pixels),
the search view follows a sightline-sim episode while it runs, the console
obeys tokens and roles, and its files carry their security headers. Any
JavaScript error, console error or failed request fails the test.

Usage: console_test.py --sightlined BIN --cli BIN --sim BIN --examples DIR
                       [--chromium BIN] [--screenshots DIR]
With --screenshots the pages' pictures are written there (docs/console/
holds the committed ones)."""

import argparse
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cdp import Chromium, pixel_spread  # noqa: E402


def fail(message):
    raise AssertionError(message)


def expect(condition, message):
    if not condition:
        fail(message)


class Server:
    """One sightlined on free loopback ports with its own SQLite store."""

    def __init__(self, binary, store, object_db, *extra):
        self.process = subprocess.Popen(
            [binary, "--listen", "127.0.0.1:0", "--http-listen", "127.0.0.1:0", "--store", store,
             "--object-db", object_db, *extra],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.lines = []
        serving = threading.Event()

        def read():
            for line in self.process.stdout:
                self.lines.append(line)
                if '"startup.serving"' in line:
                    entry = json.loads(line)
                    self.port, self.http_port = entry["port"], entry["http_port"]
                    serving.set()
        threading.Thread(target=read, daemon=True).start()
        if not serving.wait(60):
            self.stop()
            fail("sightlined did not start: " + "".join(self.lines[-20:]))
        self.url = f"http://127.0.0.1:{self.http_port}"

    def stop(self):
        """Ends the server as an operator would; it must exit cleanly (under
        ASan that includes its leak check)."""
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(60)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
                fail("sightlined did not end within 60 s of SIGTERM")
        expect(self.process.returncode == 0,
               f"sightlined exited {self.process.returncode}: " + "".join(self.lines[-20:]))

    def call(self, method, body, token=None):
        """The API's own answer, for comparing with what the page shows."""
        headers = {"Content-Type": "application/json"}
        if token:
            headers["Authorization"] = "Bearer " + token
        request = urllib.request.Request(f"{self.url}/v1/{method}", json.dumps(body).encode(), headers)
        with urllib.request.urlopen(request, timeout=60) as answer:
            return json.load(answer)


def http_get(url, headers=None):
    """(status, headers, body) of a GET, errors included."""
    request = urllib.request.Request(url, headers=headers or {})
    try:
        with urllib.request.urlopen(request, timeout=30) as answer:
            return answer.status, answer.headers, answer.read()
    except urllib.error.HTTPError as error:
        return error.code, error.headers, error.read()


class SlowRelay:
    """Forwards TCP connections to a port, holding every chunk the client
    sends for `delay` seconds: a robot on a slow link, so that a simulated
    episode lasts long enough to be watched."""

    def __init__(self, target_port, delay):
        self.target_port = target_port
        self.delay = delay
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.port = self.listener.getsockname()[1]
        threading.Thread(target=self._accept, daemon=True).start()

    def close(self):
        self.listener.close()

    def _accept(self):
        while True:
            try:
                client, _ = self.listener.accept()
            except OSError:
                return
            server = socket.create_connection(("127.0.0.1", self.target_port))
            threading.Thread(target=self._pump, args=(client, server, self.delay), daemon=True).start()
            threading.Thread(target=self._pump, args=(server, client, 0), daemon=True).start()

    @staticmethod
    def _pump(source, sink, delay):
        try:
            while True:
                data = source.recv(65536)
                if not data:
                    break
                if delay:
                    time.sleep(delay)
                sink.sendall(data)
        except OSError:
            pass
        finally:
            for s in (source, sink):
                try:
                    s.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass


class Test:
    def __init__(self, args):
        self.args = args
        self.work = tempfile.mkdtemp(prefix="sightline-console-")
        self.store = f"sqlite://{self.work}/console.db"
        self.object_db = os.path.join(args.examples, "env", "object_database.json")
        self.server = None
        self.browser = None
        self.figures = {}

    def cli(self, *command, token=None):
        args = [self.args.cli, "--server", f"127.0.0.1:{self.server.port}"]
        if token:
            args += ["--token", token]
        done = subprocess.run(args + list(command), capture_output=True, text=True, timeout=600)
        expect(done.returncode == 0, f"sightline {' '.join(command)}: {done.stdout}{done.stderr}")
        return done.stdout

    def start_server(self, *extra):
        if self.server:
            server, self.server = self.server, None
            server.stop()
        self.server = Server(self.args.sightlined, self.store, self.object_db, *extra)

    def prepare(self):
        examples = self.args.examples
        self.cli("upload", os.path.join(examples, "breakfast.json"))
        self.cli("learn", "breakfast_setting", "--topology", "star")
        self.cli("learn", "breakfast_setting", "--topology", "heuristic")
        self.cli("learn", "coffee_corner", "--topology", "complete")
        self.cli("put-env", os.path.join(examples, "env", "lab_map.json"))

    def screenshot(self, name, selector=None):
        png = self.browser.screenshot(selector)
        if self.args.screenshots and not selector:
            os.makedirs(self.args.screenshots, exist_ok=True)
            with open(os.path.join(self.args.screenshots, name + ".png"), "wb") as f:
                f.write(png)
        return png

    def expect_drawn(self, selector, what):
        """The 3-D view `selector` shows something: a blank canvas is one
        colour; this needs several and a share of pixels unlike the
        background."""
        self.browser.pump(0.3)  # a frame after the last change
        png = self.screenshot(None, selector)
        colours, share = pixel_spread(png)
        expect(colours >= 3 and share >= 0.005,
               f"{what}: the 3-D view looks blank ({colours} colours, {100 * share:.2f} % drawn)")
        return png

    def show(self, hash_, page, timeout=60):
        """Goes to a page of the console and waits until it has drawn."""
        self.browser.evaluate(f"document.body.dataset.ready = ''; location.hash = {json.dumps(hash_)}")
        self.browser.wait_for(f"document.body.dataset.ready === {json.dumps(page)}", timeout, f"page {hash_}")

    def dom(self, expression):
        return self.browser.evaluate(expression)

    def problems_so_far(self, step):
        self.browser.pump(0.2)
        expect(not self.browser.problems, f"{step}: the page met problems: {self.browser.problems}")
        print(f"ok  {step}", flush=True)

    # --- the checks --------------------------------------------------------

    def check_headers(self):
        url = self.server.url
        status, headers, body = http_get(url + "/")
        expect(status == 200 and b"/console/app.js" in body, f"GET /: {status}")
        csp = headers.get("Content-Security-Policy", "")
        expect("default-src 'self'" in csp and "frame-ancestors 'none'" in csp, f"CSP: {csp!r}")
        expect(headers.get("X-Content-Type-Options") == "nosniff", "nosniff missing")
        expect(headers.get("Content-Type", "").startswith("text/html"), headers.get("Content-Type"))
        expect(headers.get("Cache-Control") == "no-cache", headers.get("Cache-Control"))
        status, _, _ = http_get(url + "/", {"If-None-Match": headers["ETag"]})
        expect(status == 304, f"GET / with its ETag: {status}, not 304")
        status, headers, _ = http_get(url + "/console/three.module.js")
        expect(status == 200 and headers.get("Content-Type", "").startswith("text/javascript"),
               f"three.js: {status} {headers.get('Content-Type')}")
        status, _, body = http_get(url + "/console/no_such_file.js")
        expect(status == 404 and b"NOT_FOUND" in body, f"a missing file: {status} {body[:200]}")
        # The HTTP API's cross-site protections hold for the console too.
        for name, value in (("Sec-Fetch-Site", "cross-site"), ("Origin", "http://evil.example"),
                            ("Host", "evil.example")):
            status, _, _ = http_get(url + "/", {name: value})
            expect(status == 403, f"GET / with {name}: {value} answered {status}, not 403")
        print("ok  headers and cross-site refusals", flush=True)

    def check_load(self):
        """How long the console takes to show its first page on loopback:
        in a fresh browser, then again with the browser warm but its cache
        off (what a reload costs)."""
        for attempt in ("fresh browser", "warm browser, no cache"):
            if attempt != "fresh browser":
                self.browser.send("Network.setCacheDisabled", {"cacheDisabled": True})
                self.browser.navigate("about:blank")
                self.browser.wait_for("document.readyState === 'complete'", 30, "about:blank")
            start = time.monotonic()
            self.browser.navigate(self.server.url + "/")
            self.browser.wait_for("document.body && document.body.dataset.ready === 'models'", 60, "first load")
            seconds = time.monotonic() - start
            timing = self.dom("(() => { const n = performance.getEntriesByType('navigation')[0];"
                              " const slow = performance.getEntriesByType('resource').sort((a, b) => b.duration - a.duration)"
                              ".slice(0, 3).map(r => `${r.name.replace(location.origin, '')} ${Math.round(r.duration)} ms`);"
                              " return [n.domContentLoadedEventEnd, slow.join(', ')]; })()")
            self.figures[attempt] = seconds
            print(f"    {attempt}: models shown {seconds:.3f} s after navigating to / (DOMContentLoaded "
                  f"{timing[0]:.0f} ms; slowest requests {timing[1]})", flush=True)
            expect(seconds < 10, f"the console took {seconds:.1f} s to show its first page")
        self.browser.send("Network.setCacheDisabled", {"cacheDisabled": False})
        self.problems_so_far("first load")

    def check_models(self):
        api = self.server.call("ModelService/ListModels", {})
        names = sorted(m["name"] for m in api["models"])
        shown = sorted(self.dom("[...document.querySelectorAll('tr[data-key]')].map(r => r.dataset.key)"))
        expect(shown == names, f"models listed {shown}, the API has {names}")
        self.show("#/models/breakfast_setting/2/1", "models")
        v2 = self.server.call("ModelService/GetModel", {"name": "breakfast_setting", "version": 2})
        v1 = self.server.call("ModelService/GetModel", {"name": "breakfast_setting", "version": 1})

        def edges(model):
            return {" — ".join(sorted(f"{r[e]['type']}#{r[e]['id']}" for e in "ab")) for r in model["topology"]}
        drawn = self.dom("Object.fromEntries(['both', 'added', 'removed'].map(d => [d, "
                         "[...document.querySelectorAll(`svg.graph line[data-diff=${d}]`)].map(l => l.dataset.edge).sort()]))")
        expected = {"both": sorted(edges(v2) & edges(v1)), "added": sorted(edges(v2) - edges(v1)),
                    "removed": sorted(edges(v1) - edges(v2))}
        expect(drawn == expected, f"topology drawn {drawn}, expected {expected}")
        isms = self.dom("[...document.querySelectorAll('ul.tree li[data-ism]')].map(l => l.dataset.ism)")
        expect(sorted(isms) == sorted(i["name"] for i in v2["isms"]), f"ISM tree {isms}")
        summary = self.dom("Object.fromEntries([...document.querySelectorAll('dl.kv dt')]"
                           ".map(dt => [dt.textContent, dt.nextElementSibling.textContent]))")
        s = v2["summary"]
        for label, value in (("stored relation poses", s["storedRelationPoses"]),
                             ("relations", s["relationCount"]), ("ISMs", s["ismCount"]),
                             ("strategy", "heuristic"), ("snapshots", s["snapshotCount"])):
            expect(summary.get(label) == str(value), f"summary {label}: shown {summary.get(label)!r}, API {value!r}")
        text = self.dom("document.querySelector('main').innerText")
        expect("version 2" in text and "version 1" in text and "relations only here" in text,
               "the comparison of versions 2 and 1 is not shown")
        self.screenshot("models")
        self.problems_so_far("models: list, topology graph, ISM tree, summary, comparison")

    def check_demonstrations(self):
        self.show("#/demonstrations", "demonstrations")
        api = self.server.call("DemonstrationService/ListDemonstrations", {})
        ids = sorted(d["id"] for d in api["demonstrations"])
        shown = sorted(self.dom("[...document.querySelectorAll('tr[data-key]')].map(r => r.dataset.key)"))
        expect(shown == ids, f"demonstrations listed {shown}, the API has {ids}")
        first = api["demonstrations"][0]
        legend = self.dom("[...document.querySelectorAll('.legend [data-object]')].map(s => s.innerText)")
        expect(len(legend) == first["objectCount"], f"legend {legend}, {first['objectCount']} objects")
        axial = sorted(t["type"] for t in first["objectTypes"] if t["symmetry"] == "SYMMETRY_AXIAL")
        marked = sorted(entry.split(" ")[0] for entry in legend if "axial" in entry)
        expect(marked == axial, f"axial objects marked {marked}, the demonstration says {axial}")
        before = self.expect_drawn("#demo-view", "demonstrations")
        self.dom("(() => { const s = document.querySelector('input[type=range]'); s.value = 30;"
                 " s.dispatchEvent(new Event('input')); })()")
        after = self.expect_drawn("#demo-view", "demonstrations, snapshot 31")
        expect(before != after, "choosing another snapshot did not change the 3-D view")
        self.screenshot("demonstrations")
        # A whole category: its demonstrations' snapshots together.
        category = first["category"]
        snapshots = sum(d["snapshotCount"] for d in api["demonstrations"] if d["category"] == category)
        self.show(f"#/demonstrations/category/{category}", "demonstrations")
        summary = self.dom("document.getElementById('demo-summary').innerText")
        expect(summary.startswith(f"{snapshots} snapshots of {first['objectCount']} objects"),
               f"category {category}: {summary!r}, the API has {snapshots} snapshots")
        self.expect_drawn("#demo-view", f"all demonstrations of {category}")
        self.problems_so_far("demonstrations: list, symmetries, 3-D view, snapshot slider, whole category")

    def check_recognize(self):
        self.show("#/recognize", "recognize")
        with open(os.path.join(self.args.examples, "queries", "breakfast_partial.json")) as f:
            query = f.read()
        self.dom(f"document.getElementById('query').value = {json.dumps(query)};"
                 " document.body.dataset.result = ''; document.getElementById('recognize').click()")
        self.browser.wait_for("document.body.dataset.result === 'recognize'", 60, "recognition")
        objects = [{"type": o["type"], "id": str(o["id"]),
                    "pose": {"position": dict(zip("xyz", o["position"])),
                             "orientation": dict(zip("wxyz", o["orientation"]))}}
                   for o in json.loads(query)["objects"]]
        body = {"objects": objects, "categories": ["breakfast_setting", "coffee_corner"],
                "maxInstancesPerCategory": 1}
        api = self.server.call("RecognitionService/Recognize", body)
        expect(api["instances"], "the example query recognizes nothing through the API")
        rows = self.dom("[...document.querySelectorAll('#results tbody tr')].map(r => [...r.cells].map(c => c.innerText))")

        def flatten(instances, out):
            for inst in instances:
                out.append(inst)
                flatten(inst.get("subInstances", []), out)
            return out
        flat = flatten(api["instances"], [])
        expect(len(rows) == len(flat), f"{len(rows)} instance rows shown, the API has {len(flat)}")
        best = api["instances"][0]
        expect(rows[0][0].strip() == best["category"] and rows[0][2].startswith(f"{best['confidence']:.3f}"),
               f"first instance shown {rows[0]}, API {best['category']} {best['confidence']:.3f}")
        missing = ", ".join(f"{m['type']} {m['id']}" if m["id"] else m["type"] for m in best["missingObjects"]) or "none"
        expect(rows[0][5] == missing, f"missing objects shown {rows[0][5]!r}, API {missing!r}")
        recognized = self.expect_drawn("#recognize-view", "recognition")
        self.dom("document.body.dataset.result = ''; document.getElementById('predict').click()")
        self.browser.wait_for("document.body.dataset.result === 'predict'", 120, "pose prediction")
        predicted = self.server.call("RecognitionService/PredictPoses", {**body, "poseBudget": 1000})
        message = self.dom("document.getElementById('recognize-message').innerText")
        expect(message.startswith(f"{len(predicted['poses'])} predicted poses from {len(predicted['instances'])} instance"),
               f"prediction message {message!r}, the API predicts {len(predicted['poses'])} poses")
        cloud = self.expect_drawn("#recognize-view", "pose prediction")
        expect(cloud != recognized, "the predicted poses did not change the 3-D view")
        self.screenshot("recognize")
        # A malformed query is refused in the page, naming the entry.
        self.dom("document.getElementById('query').value = '{\"objects\": [{\"type\": \"Cup\"}]}';"
                 " document.getElementById('recognize').click()")
        message = self.dom("document.getElementById('recognize-message').innerText")
        expect(message.startswith("objects[0].position"), f"malformed query: {message!r}")
        # A query chosen as a file (what dropping one does too) lands in the box.
        chosen = os.path.abspath(os.path.join(self.args.examples, "queries", "breakfast_complete.json"))
        root = self.browser.send("DOM.getDocument")["root"]["nodeId"]
        node = self.browser.send("DOM.querySelector", {"nodeId": root, "selector": "input[type=file]"})["nodeId"]
        self.browser.send("DOM.setFileInputFiles", {"nodeId": node, "files": [chosen]})
        with open(chosen) as f:
            expected = f.read()
        self.browser.wait_for(f"document.getElementById('query').value === {json.dumps(expected)}", 30,
                              "the chosen query file in the box")
        self.problems_so_far("recognize: instances, confidence, missing objects, prediction cloud, a chosen file")

    def check_environments(self):
        self.show("#/search", "search")
        api = self.server.call("EnvironmentService/ListEnvironments", {})
        names = sorted(e["name"] for e in api["environments"])
        shown = sorted(self.dom("[...document.querySelectorAll('tr[data-key]')].map(r => r.dataset.key)"))
        expect(shown == names, f"environments listed {shown}, the API has {names}")
        m = api["environments"][0]["map"]
        text = self.dom("document.querySelector('main').innerText")
        expect(f"{m['width']} × {m['height']}" in text, f"map size {m['width']} × {m['height']} not shown")
        self.expect_drawn("#map-view", "occupancy map")
        self.problems_so_far("environments: list and occupancy map")

    def check_live_search(self):
        relay = SlowRelay(self.server.port, 0.08)
        summary_file = os.path.join(self.work, "summary.json")
        sim = subprocess.Popen(
            [self.args.sim, "--server", f"127.0.0.1:{relay.port}",
             "--world", os.path.join(self.args.examples, "worlds", "breakfast_kitchen.json"),
             "--environment", "lab_map", "--completion", "all", "--seed", "2",
             "--summary-json", summary_file],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        lines = []
        announced = threading.Event()

        def read():
            for line in sim.stdout:
                lines.append(line)
                if line.startswith("session "):
                    announced.set()
        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        try:
            # The session id as sightline-sim announces it to its operator.
            expect(announced.wait(120), "sightline-sim announced no session: " + "".join(lines))
            session = next(line.split()[1] for line in lines if line.startswith("session "))
            self.show(f"#/search/session/{session}", "search")
            revisions = []
            while sim.poll() is None:
                revision = self.dom("document.body.dataset.searchRevision")
                if revision and (not revisions or revisions[-1] != revision):
                    revisions.append(revision)
                self.browser.pump(0.1)
            reader.join(30)
            expect(sim.returncode == 0, "sightline-sim failed: " + "".join(lines))
        finally:
            if sim.poll() is None:
                sim.kill()
                sim.wait()
            relay.close()
        with open(summary_file) as f:
            views = json.load(f)["views"]
        print(f"    the session view showed revisions {revisions} while sightline-sim ran", flush=True)
        expect(len(revisions) >= 2, f"the session view did not advance while the robot searched: {revisions}")
        final = self.server.call("SearchService/GetSearch", {"sessionId": session})
        self.browser.wait_for(f"document.body.dataset.searchRevision === {json.dumps(str(final['revision']))}",
                              30, "the session's last revision")
        shown = int(self.dom("document.body.dataset.searchViews"))
        expect(shown == len(final["searchedViews"]) and shown > 0,
               f"{shown} views shown, the session has {len(final['searchedViews'])} (sim: {views})")
        found = self.dom("document.querySelectorAll('#session-found tbody tr').length")
        expect(found == len(final["foundObjects"]), f"{found} found objects shown, the session has {len(final['foundObjects'])}")
        self.expect_drawn("#search-view", "search session")
        self.screenshot("search")
        self.problems_so_far(f"live search session: {len(revisions)} revisions followed, {shown} views")

    def check_tablet(self):
        self.browser.send("Emulation.setDeviceMetricsOverride",
                          {"width": 820, "height": 1180, "deviceScaleFactor": 1, "mobile": True})
        self.browser.send("Emulation.setTouchEmulationEnabled", {"enabled": True})
        for hash_, page in (("#/models", "models"), ("#/recognize", "recognize"), ("#/demonstrations", "demonstrations")):
            self.show(hash_, page)
            width = self.dom("[document.documentElement.scrollWidth, window.innerWidth]")
            expect(width[0] <= width[1], f"{hash_} on a tablet is wider than the screen: {width}")
        self.screenshot("tablet")
        self.browser.send("Emulation.clearDeviceMetricsOverride")
        self.browser.send("Emulation.setTouchEmulationEnabled", {"enabled": False})
        self.problems_so_far("tablet layout (820 × 1180): no page wider than the screen")

    def check_tokens(self):
        self.start_server("--auth", "on")
        token = subprocess.run(
            [self.args.cli, "admin", "token", "create", "--role", "robot", "--namespace", "default",
             "--store", self.store], capture_output=True, text=True, timeout=60)
        expect(token.returncode == 0, f"token create: {token.stderr}")
        secret = token.stdout.strip().split()[-1]
        # Without a token the console's first call is refused: expected here.
        self.browser.allowed = [r"HTTP 401: .*/v1/ModelService/ListModels",
                                r"log: Failed to load resource: .* 401", r"log: Failed to load resource: .* 403",
                                r"HTTP 403: .*/v1/DemonstrationService/ListDemonstrations"]
        self.browser.navigate(self.server.url + "/")
        self.browser.wait_for("document.getElementById('token-panel') && !document.getElementById('token-panel').hidden",
                              60, "the token panel")
        self.dom(f"document.getElementById('token-input').value = {json.dumps(secret)};"
                 " document.getElementById('token-save').click()")
        self.browser.wait_for("document.body.dataset.ready === 'models'", 60, "models with a token")
        shown = self.dom("[...document.querySelectorAll('tr[data-key]')].map(r => r.dataset.key)")
        expect("breakfast_setting" in shown, f"with a robot token the models page shows {shown}")
        kept = self.dom("[sessionStorage.getItem('sightline.token') !== null, localStorage.length, document.cookie]")
        expect(kept == [True, 0, ""], f"the token must live in sessionStorage only: {kept}")
        # A robot may not list demonstrations (trainer): the page says so.
        self.dom("location.hash = '#/demonstrations'")
        self.browser.wait_for("document.getElementById('status').innerText.includes('trainer')", 30,
                              "the refusal of a robot token")
        self.browser.allowed = []
        self.problems_so_far("tokens: asked for, kept in sessionStorage only, roles obeyed")

    def run(self):
        self.start_server()
        self.prepare()
        self.check_headers()
        self.browser = Chromium(self.args.chromium, 1366, 900)
        self.check_load()
        self.check_models()
        self.check_demonstrations()
        self.check_recognize()
        self.check_environments()
        self.check_live_search()
        self.check_tablet()
        self.check_tokens()

    def close(self):
        if self.browser:
            self.browser.close()
        try:
            if self.server:
                self.server.stop()
        finally:
            shutil.rmtree(self.work, ignore_errors=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sightlined", required=True)
    parser.add_argument("--cli", required=True)
    parser.add_argument("--sim", required=True)
    parser.add_argument("--examples", required=True)
    parser.add_argument("--chromium", default=shutil.which("chromium") or "chromium")
    parser.add_argument("--screenshots")
    args = parser.parse_args()
    test = Test(args)
    failure = None
    try:
        test.run()
    except (AssertionError, TimeoutError) as error:
        failure = error
        if test.server:
            print("server log (last lines):\n" + "".join(test.server.lines[-15:]), flush=True)
    finally:
        try:
            test.close()
        except AssertionError as error:
            failure = failure or error
    if failure:
        print(f"FAILED: {failure}", flush=True)
        return 1
    print("all console checks passed", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
