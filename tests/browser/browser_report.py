#!/usr/bin/env python3
"""Opens asbench's report.html in headless Chromium and checks what a person would see.

    browser_report.py report ASBENCH SOURCE_DIR OUTPUT_DIR
    browser_report.py self-check ASBENCH SOURCE_DIR OUTPUT_DIR
    browser_report.py check-page PAGE OUTPUT_DIR RESULTS_JSON...

report: runs a handful of cases on the default device (lavapipe in CI) twice and checks four pages:
the one-run page of the first run, the page comparing both runs, a page of the first run with a
case made failed, one regressed and one warned (so that the first screen has something to show on
any device), and the side-by-side page of the committed 156-case reference runs
(reports/reference/*.results.json). self-check: the checks pass the reference page and fail broken
copies of it (MUTATIONS), each with the expected message. check-page: the checks of one page
against the results it was made from (to try them on any page, e.g. an old one).

Each page is loaded at 1400 x 900 through Chromium's DevTools protocol (over a pipe: no websocket
module needed). The checks:
  - the page's script finished, caught no error, nothing was thrown or written to the console,
    Chart.js loaded, every canvas was drawn (one per plot of the data block);
  - nothing refers to or was fetched from the network or another file;
  - every timing plot draws an error bar per point, and each bar (read back from its pixels)
    spans results.json's ci_low..ci_high (for rates, rate * median / ci_high .. / ci_low);
  - every stress series with two or more x and a non-zero statistic is a chart per statistic
    with one curve per run holding results.json's points; a series of at least 5 x is drawn;
  - the counts by verdict equal results.json's; the failed, regressed and warned cases are
    listed with their first mismatch, reproducer, regressions or rule counts; the counts and
    the first of those cases lie within the first screen (900 px);
  - the verdict table lists every case with its verdict, grouped by tier; the long tables are
    collapsed; a text filter leaves the matching rows; the opened size table is not cut off;
  - document.body.scrollHeight is at most MAX_HEIGHT_PX.
Screenshots of each page's first screen (1400 x 900) are left in OUTPUT_DIR.

Exits 77 (ctest SKIP) when Chromium is not installed, and fails instead where CI or
ASBENCH_REQUIRE_BROWSER is 1 (or true): CI must not silently stop rendering reports.
ASBENCH_CHROMIUM may name its executable.
Every check exits non-zero on failure (no assert, which python -O removes).
"""

import base64
import json
import math
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time

SKIP = 77
WIDTH, HEIGHT = 1400, 900
MAX_HEIGHT_PX = 25000
MIN_CURVE_POINTS = 5
# Cases of the runs (under cases/). smoke and builtins_aabbs give every table; api_blas_update
# gives update/rebuild ratios, the stress case a stress point, and a cut of perf/small_blases_64
# (written by small_perf_case) timed builds and traces with intervals, and compaction.
FIRST_RUN_CASES = ["quick/smoke.json", "quick/builtins_aabbs.json", "quick/api_blas_update.json",
                   "stress/stress.ci.watertight.fan_4.json"]
SECOND_RUN_CASES = ["quick/smoke.json", "quick/builtins_aabbs.json"]
PERF_CASE = "perf/small_blases_64.json"
PERF_CASE_BLASES = 4
PERF_CASE_RAYS = 128  # rays per side of the camera batch
REFERENCE_RESULTS = ["reports/reference/lavapipe-25.0.7.results.json",
                     "reports/reference/nvidia-h200-580.159.4.results.json"]
URL_ATTRIBUTES = ["src", "href", "srcset", "poster", "data", "action", "formaction", "background",
                  "manifest", "ping", "xlink:href"]
COLLAPSED_TABLES = ["verdicts-table-box", "coverage-table-box", "ledger-table-box", "sizes-table-box"]
LOAD_TIMEOUT_S = 60
RELATIVE_TOLERANCE = 1e-6


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


class Checks:
    """Collects every failed check of a page, so that one run names them all."""

    def __init__(self, label):
        self.label = label
        self.failures = []

    def expect(self, condition, message):
        if not condition:
            self.failures.append(f"{self.label}: {message}")
        return bool(condition)

    def done(self):
        if self.failures:
            raise Failure("\n".join(self.failures))


def browser_required():
    """CI (CI=1 or true, as CI services set it) or ASBENCH_REQUIRE_BROWSER=1: a missing Chromium fails."""
    def on(name):
        return os.environ.get(name, "").strip().lower() in ("1", "true", "yes")
    return on("CI") or on("ASBENCH_REQUIRE_BROWSER")


def find_chromium():
    override = os.environ.get("ASBENCH_CHROMIUM")
    if override:
        return override if os.access(override, os.X_OK) else None
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


def run_process(command, timeout, label):
    """Runs command in its own process group; kills the group on timeout."""
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               errors="replace", start_new_session=True)
    try:
        stdout, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        raise Failure(f"{label} did not finish in {timeout} s")
    return process.returncode, stdout, stderr


class Browser:
    """Headless Chromium driven through --remote-debugging-pipe: JSON messages ending in NUL,
    commands on the child's fd 3, answers and events on its fd 4."""

    def __init__(self, executable, work):
        to_child_read, self.to_child = os.pipe()
        self.from_child, from_child_write = os.pipe()

        def child_fds():
            # dup first: a pipe end may already sit on 3 or 4, where dup2 would keep it close-on-exec.
            read_end, write_end = os.dup(to_child_read), os.dup(from_child_write)
            os.dup2(read_end, 3)
            os.dup2(write_end, 4)

        self.log_path = os.path.join(work, "chromium.log")
        self.log = open(self.log_path, "w", encoding="utf-8")
        command = [executable, "--headless", "--no-sandbox", "--disable-gpu", "--remote-debugging-pipe",
                   f"--user-data-dir={os.path.join(work, 'chromium-profile')}", "--no-first-run",
                   "--disable-background-networking", "--disable-component-update", "--disable-sync",
                   "--disable-extensions", "--hide-scrollbars", "--disable-quic", "about:blank"]
        self.process = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=self.log, stderr=self.log,
                                        preexec_fn=child_fds, close_fds=False, start_new_session=True)
        os.close(to_child_read)
        os.close(from_child_write)
        self.buffer = b""
        self.next_id = 1
        self.events = {}  # session id -> events

    def _read(self, deadline):
        while b"\0" not in self.buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise Failure("Chromium did not answer in time")
            ready, _, _ = select.select([self.from_child], [], [], left)
            if ready:
                chunk = os.read(self.from_child, 1 << 20)
                if not chunk:
                    raise Failure(f"Chromium closed its pipe (log: {self.log_path})")
                self.buffer += chunk
        message, _, self.buffer = self.buffer.partition(b"\0")
        return json.loads(message)

    def send(self, method, params=None, session=None, timeout=LOAD_TIMEOUT_S):
        ident = self.next_id
        self.next_id += 1
        message = {"id": ident, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.to_child, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            answer = self._read(deadline)
            if answer.get("id") == ident:
                check("error" not in answer, f"{method}: {answer.get('error')}")
                return answer.get("result", {})
            if "method" in answer:
                self.events.setdefault(answer.get("sessionId"), []).append(answer)

    def evaluate(self, session, expression):
        result = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True}, session)
        check("exceptionDetails" not in result, f"evaluating a probe threw: {result.get('exceptionDetails')}")
        return result["result"].get("value")

    def open(self, page):
        """A fresh tab at WIDTH x HEIGHT that loaded `page`; its state: "done" when the page's scripts
        finished, "timeout" or "no data-asbench-done" when not."""
        target = self.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Network", "Log"):
            self.send(domain + ".enable", {}, session)
        self.send("Emulation.setDeviceMetricsOverride",
                  {"width": WIDTH, "height": HEIGHT, "deviceScaleFactor": 1, "mobile": False}, session)
        self.events[session] = []
        url = "file://" + os.path.abspath(page)
        self.send("Page.navigate", {"url": url}, session)
        deadline = time.monotonic() + LOAD_TIMEOUT_S
        # The page's script sets data-asbench-rendered last (pages before data-asbench-done did too).
        while self.evaluate(session, "document.readyState === 'complete' && "
                                     "document.documentElement.hasAttribute('data-asbench-rendered')") is not True:
            if time.monotonic() > deadline:
                return target, session, url, "timeout"
            time.sleep(0.1)
        done = self.evaluate(session, "document.documentElement.getAttribute('data-asbench-done')")
        return target, session, url, "done" if done == "true" else "no data-asbench-done"

    def screenshot(self, session, png):
        shot = self.send("Page.captureScreenshot", {"format": "png", "clip": {
            "x": 0, "y": 0, "width": WIDTH, "height": HEIGHT, "scale": 1}}, session)
        with open(png, "wb") as file:
            file.write(base64.b64decode(shot["data"]))

    def close_tab(self, target):
        self.send("Target.closeTarget", {"targetId": target})

    def quit(self):
        try:
            self.send("Browser.close", timeout=10)
            self.process.wait(timeout=10)
        except (Failure, subprocess.TimeoutExpired, OSError):
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait()
        self.log.close()


# What the page shows, gathered in the page in one go (the long tables as they are by default).
PROBE = r"""JSON.stringify((function () {
  function box(el) {
    if (!el) return null;
    var r = el.getBoundingClientRect();
    return { top: r.top + window.scrollY, bottom: r.bottom + window.scrollY, left: r.left, right: r.right };
  }
  function text(el) { return el ? el.textContent.replace(/\s+/g, ' ').trim() : null; }
  var root = document.documentElement, out = {};
  out.errors = window.asbenchErrors || null;
  out.chartjs = root.getAttribute('data-asbench-chartjs');
  out.rendered = window.asbenchRendered;
  out.height = document.body.scrollHeight;
  out.viewport = root.clientWidth;
  var data = document.getElementById('asbench-data');
  out.data = data ? JSON.parse(data.textContent) : null;
  out.canvases = Array.prototype.map.call(document.querySelectorAll('canvas'), function (c) {
    return { id: c.id, plot: c.getAttribute('data-plot'), rendered: c.getAttribute('data-rendered'),
             width: c.width, height: c.height, timing: c.hasAttribute('data-timing-plot'),
             series: c.getAttribute('data-series'), statistic: c.getAttribute('data-statistic') };
  });
  out.bars = window.asbenchErrorBars || {};
  out.charts = {};
  Object.keys(window.asbenchCharts || {}).forEach(function (id) {
    var chart = window.asbenchCharts[id];
    out.charts[id] = { x: chart.scales.x.type, area: chart.chartArea,
      datasets: chart.data.datasets.map(function (d, i) {
        var drawn = chart.getDatasetMeta(i).data.filter(function (e) { return isFinite(e.x) && isFinite(e.y); });
        return { label: d.label, line: !!d.showLine, drawn: drawn.length,
                 points: d.data.map(function (p) { return [p.x, p.y]; }) };
      }) };
  });
  var verdicts = document.getElementById('verdicts-table');
  out.verdicts = verdicts ? Array.prototype.map.call(verdicts.tBodies, function (body) {
    return { group: body.getAttribute('data-group'),
             rows: Array.prototype.filter.call(body.rows, function (r) { return !r.classList.contains('group'); })
               .map(function (r) {
                 return { name: text(r.cells[0]), tier: text(r.cells[1]),
                          verdicts: Array.prototype.slice.call(r.cells, 2).map(function (c) {
                            return c.getAttribute('data-verdict'); }) };
               }) };
  }) : null;
  out.counts = Array.prototype.map.call(document.querySelectorAll('#verdict-counts tr[data-run]'), function (r) {
    var counts = {};
    Array.prototype.forEach.call(r.querySelectorAll('td[data-verdict]'), function (c) {
      counts[c.getAttribute('data-verdict')] = Number(c.textContent);
    });
    return { run: r.getAttribute('data-run'), counts: counts };
  });
  out.problems = Array.prototype.map.call(document.querySelectorAll('#problems .problem'), function (p) {
    return { name: p.getAttribute('data-case'), run: p.getAttribute('data-run'), text: text(p), box: box(p) };
  });
  out.warned = Array.prototype.map.call(document.querySelectorAll('#warnings tr[data-case]'), function (r) {
    return { name: r.getAttribute('data-case'), text: text(r), box: box(r) };
  });
  out.screen = { counts: box(document.getElementById('verdict-counts')),
                 problems: box(document.querySelector('#problems h2')),
                 warnings: box(document.querySelector('#warnings h2')) };
  out.details = {};
  Array.prototype.forEach.call(document.querySelectorAll('details.long'), function (d) { out.details[d.id] = d.open; });
  out.references = [];
  Array.prototype.forEach.call(document.querySelectorAll('*'), function (el) {
    Array.prototype.forEach.call(el.attributes, function (a) {
      if (/https?:\/\//i.test(a.value) || URL_ATTRIBUTES.indexOf(a.name) >= 0)
        out.references.push([el.tagName.toLowerCase(), a.name, a.value.slice(0, 120)]);
    });
  });
  out.styles = Array.prototype.map.call(document.querySelectorAll('style'), function (s) { return s.textContent; });
  return out;
})())"""

# Opens the structure-size table and says whether it fits, or scrolls inside its own box.
SIZES_PROBE = r"""JSON.stringify((function () {
  var details = document.getElementById('sizes-table-box');
  if (!details) return null;
  details.open = true;
  var table = document.getElementById('sizes-table'), box = table.parentElement;
  var t = table.getBoundingClientRect(), b = box.getBoundingClientRect();
  var out = { table_right: t.right, box_right: b.right, box_scrolls: getComputedStyle(box).overflowX,
              table_width: table.scrollWidth, box_width: box.clientWidth, viewport: document.documentElement.clientWidth };
  details.open = false;
  return out;
})())"""

# Types a word into the verdict table's filter; returns the cases still shown, then clears it.
FILTER_PROBE = r"""JSON.stringify((function (word) {
  var input = document.querySelector('input.filter[data-table="verdicts-table"]');
  var details = document.getElementById('verdicts-table-box');
  if (!input) return null;
  details.open = true;
  input.value = word;
  input.dispatchEvent(new Event('input'));
  var shown = [];
  Array.prototype.forEach.call(document.getElementById('verdicts-table').tBodies, function (body) {
    Array.prototype.forEach.call(body.rows, function (r) {
      if (!r.classList.contains('group') && r.offsetParent !== null) shown.push(r.cells[0].textContent);
    });
  });
  input.value = '';
  input.dispatchEvent(new Event('input'));
  details.open = false;
  return shown;
})(%s))"""


def number(value):
    """results.json writes non-finite doubles as strings."""
    if isinstance(value, str):
        return float(value)
    return float(value)


def close(a, b):
    return math.isclose(a, b, rel_tol=RELATIVE_TOLERANCE, abs_tol=0.0)


def load_results(path):
    with open(path, encoding="utf-8") as file:
        return json.load(file)


def expected_error_bars(runs, labels):
    """(plot, run label, point name) -> (low, high) of every timing plotted with an interval."""
    expected = {}
    for label, run in zip(labels, runs):
        for case in run["cases"]:
            builds = {(b["structure"], b["operation"]): b for b in case["builds"]}
            for key, timing in case["timings"].items():
                median, low, high = (number(timing[k]) for k in ("median", "ci_low", "ci_high"))
                if len(timing["samples"]) < 2 or not median > 0:
                    continue
                name = case["name"] + " / " + key
                structure = "tlas" if key == "tlas_build" else key[11:] if key.startswith("blas_build:") else None
                build = builds.get((structure, "build")) or builds.get((structure, "batched_build"))
                if structure and build and build["primitive_count"] > 0:
                    expected[("plot-build-time", label, name)] = (low, high)
                rate = case["metrics"].get("trace_rays_per_second:" + key[6:]) if key.startswith("trace:") else None
                if rate is not None and number(rate) > 0 and low > 0:
                    rays_seconds = number(rate) * median
                    expected[("plot-trace-rate", label, case["name"] + " / " + key[6:])] = (
                        rays_seconds / high, rays_seconds / low)
    return expected


def check_error_bars(checks, shown, runs, labels):
    expected = expected_error_bars(runs, labels)
    timing_canvases = [c for c in shown["canvases"] if c["timing"]]
    plots = {plot for plot, _, _ in expected}
    checks.expect({c["id"] for c in timing_canvases} == plots,
                  f"timing plots {sorted(c['id'] for c in timing_canvases)}, results have intervals for {sorted(plots)}")
    drawn = {}
    for canvas in timing_canvases:
        bars = shown["bars"].get(canvas["id"], [])
        chart = shown["charts"].get(canvas["id"], {})
        points = sum(len(d["points"]) for d in chart.get("datasets", []))
        checks.expect(len(bars) == points and points > 0,
                      f"{canvas['id']} draws {len(bars)} error bars for {points} points")
        for bar in bars:
            drawn[(canvas["id"], bar["run"], bar["name"])] = bar
    missing = sorted(set(expected) - set(drawn))
    checks.expect(not missing, f"{len(missing)} intervals of results.json have no error bar, e.g. {missing[:3]}")
    extra = sorted(set(drawn) - set(expected))
    checks.expect(not extra, f"{len(extra)} error bars match no interval of results.json, e.g. {extra[:3]}")
    wrong = []
    for key, bar in drawn.items():
        if key in expected:
            low, high = expected[key]
            if not (close(bar["low"], low) and close(bar["high"], high) and bar["bottom"] >= bar["top"]):
                wrong.append(f"{key}: drawn {bar['low']:.6g}..{bar['high']:.6g}, results {low:.6g}..{high:.6g}")
    checks.expect(not wrong, f"{len(wrong)} error bars do not span results.json's interval: {wrong[:3]}")
    return len(drawn)


def stress_points(runs):
    """(series, statistic) -> [per run: sorted [(x, y)]]"""
    curves = {}
    for r, run in enumerate(runs):
        for case in run["cases"]:
            for key, value in case["metrics"].items():
                if not key.startswith("stress:"):
                    continue
                name, _, x = key[7:].rpartition(":")
                series, slash, statistic = name.rpartition("/")
                if not slash:
                    series, statistic = name, "value"
                try:
                    x_value = float(x)
                except ValueError:
                    continue
                curves.setdefault((series, statistic), [[] for _ in runs])[r].append((x_value, number(value)))
    for per_run in curves.values():
        for points in per_run:
            points.sort()
    return curves


def check_stress(checks, shown, runs, labels, require_long_curve):
    curves = stress_points(runs)
    xs_of_series = {}
    for (series, _), per_run in curves.items():
        xs_of_series.setdefault(series, set()).update(x for points in per_run for x, _ in points)
    canvases = {(c["series"], c["statistic"]): c for c in shown["canvases"] if c["plot"] == "stress"}
    expected = {key for key, per_run in curves.items()
                if len(xs_of_series[key[0]]) > 1 and any(y != 0 for points in per_run for _, y in points)}
    checks.expect(set(canvases) == expected,
                  f"stress charts {sorted(canvases)[:6]}..., results hold curves {sorted(expected)[:6]}...")
    longest = 0
    for key in sorted(expected & set(canvases)):
        chart = shown["charts"].get(canvases[key]["id"])
        if not checks.expect(chart is not None, f"stress chart {key} has no Chart.js chart"):
            continue
        holding = [r for r, points in enumerate(curves[key]) if points]
        datasets = {d["label"]: d for d in chart["datasets"]}
        checks.expect(all(labels[r] in datasets for r in holding),
                      f"stress chart {key}: curves {sorted(datasets)}, runs holding the series "
                      f"{[labels[r] for r in holding]}")
        for r in holding:
            dataset = datasets.get(labels[r])
            if dataset is None:
                continue
            want = [(x, y) for x, y in curves[key][r] if math.isfinite(y) and (chart["x"] != "logarithmic" or x > 0)]
            got = [(p[0], p[1]) for p in dataset["points"]]
            checks.expect(got == want, f"stress chart {key}, {labels[r]}: points {got[:4]}..., results {want[:4]}...")
            checks.expect(dataset["line"] and dataset["drawn"] == len(got),
                          f"stress chart {key}, {labels[r]}: not drawn as a curve through its {len(got)} points")
            if len(holding) == len(runs):
                longest = max(longest, min(len(curves[key][q]) for q in holding))
    if require_long_curve:
        checks.expect(longest >= MIN_CURVE_POINTS,
                      f"no stress series is drawn as one curve per run with {MIN_CURVE_POINTS} or more x points "
                      f"(longest {longest})")
    return len(expected), longest


def check_first_screen(checks, shown, runs, labels):
    counted = {row["run"]: row["counts"] for row in shown["counts"]}
    checks.expect(sorted(counted) == sorted(labels), f"verdict counts for runs {sorted(counted)}, expected {labels}")
    for label, run in zip(labels, runs):
        actual = {}
        for case in run["cases"]:
            actual[case["verdict"]] = actual.get(case["verdict"], 0) + 1
        shown_counts = {v: n for v, n in counted.get(label, {}).items() if n > 0}
        checks.expect(shown_counts == actual, f"{label}: counts by verdict {shown_counts}, results.json {actual}")
    screen = shown["screen"]
    checks.expect(screen["counts"] is not None and screen["counts"]["bottom"] <= HEIGHT,
                  f"the counts by verdict are not within the first screen ({screen['counts']})")
    for part in ("problems", "warnings"):
        checks.expect(screen[part] is not None and screen[part]["bottom"] <= HEIGHT,
                      f"the #{part} heading is not within the first screen ({screen[part]})")
    problems = {(p["name"], p["run"]): p for p in shown["problems"]}
    warned = {w["name"]: w for w in shown["warned"]}
    for label, run in zip(labels, runs):
        for case in run["cases"]:
            if case["verdict"] in ("failed", "oracle_disagreement", "regressed", "error", "crashed", "timed_out", "unexpected_pass"):
                entry = problems.get((case["name"], label))
                if not checks.expect(entry is not None, f"{case['name']} ({case['verdict']}) is not listed"):
                    continue
                mismatches = [m for b in case["batches"] for m in b["first_mismatches"] if m["severity"] == "failure"]
                if mismatches:
                    checks.expect(mismatches[0]["reproduce"] in entry["text"],
                                  f"{case['name']}: the entry lacks the reproducer {mismatches[0]['reproduce'][:60]!r}")
                    checks.expect(mismatches[0]["observed"] in entry["text"],
                                  f"{case['name']}: the entry lacks the first mismatch")
                for change in case.get("changes", []):
                    if change["regression"]:
                        checks.expect(change["metric"] in entry["text"] and "p = " in entry["text"],
                                      f"{case['name']}: the entry lacks the regression of {change['metric']}")
            if case["verdict"] == "warned":
                row = warned.get(case["name"])
                if not checks.expect(row is not None, f"{case['name']} (warned) is not listed"):
                    continue
                for rule_counts in (b.get("warnings_by_rule", {}) for b in case["batches"]):
                    for rule in rule_counts:
                        checks.expect(rule in row["text"], f"{case['name']}: the warned row lacks rule {rule}")
    first = [e["box"] for e in shown["problems"][:1] + shown["warned"][:1]]
    checks.expect(all(b["bottom"] <= HEIGHT for b in first),
                  f"the first failed or warned case is not within the first screen ({first})")


def check_tables(checks, shown, runs, labels, browser, session):
    groups = shown["verdicts"]
    if not checks.expect(groups is not None, "no verdict table"):
        return
    rows = [row for group in groups for row in group["rows"]]
    names = sorted({case["name"] for run in runs for case in run["cases"]})
    checks.expect(sorted(r["name"] for r in rows) == names, f"the verdict table lists {len(rows)} cases, not {len(names)}")
    tiers = {case["name"]: case["tier"] for run in reversed(runs) for case in run["cases"]}
    checks.expect(all(r["tier"] == g["group"] for g in groups for r in g["rows"]),
                  "the verdict table's rows are not grouped by their tier")
    checks.expect(sorted(g["group"] for g in groups) == sorted(set(tiers.values())),
                  f"verdict table groups {[g['group'] for g in groups]}, tiers {sorted(set(tiers.values()))}")
    for r, run in enumerate(runs):
        verdicts = {case["name"]: case["verdict"] for case in run["cases"]}
        wrong = [row["name"] for row in rows if row["verdicts"][r] != verdicts.get(row["name"], "-")]
        checks.expect(not wrong, f"{labels[r]}: the verdict table shows other verdicts for {wrong[:3]}")
    for box in COLLAPSED_TABLES:
        if box in shown["details"]:
            checks.expect(shown["details"][box] is False, f"the long table #{box} is open by default")
    checks.expect("verdicts-table-box" in shown["details"], "the verdict table is not in a <details>")
    word = names[len(names) // 2]
    filtered = json.loads(browser.evaluate(session, FILTER_PROBE % json.dumps(word)))
    checks.expect(filtered is not None and sorted(filtered) == [n for n in names if word in n],
                  f"filtering the verdicts by {word!r} leaves {filtered}")
    sizes = json.loads(browser.evaluate(session, SIZES_PROBE))
    if sizes is not None:
        fits = sizes["table_right"] <= sizes["viewport"] + 0.5
        scrolls = sizes["box_scrolls"] in ("auto", "scroll") and sizes["box_right"] <= sizes["viewport"] + 0.5
        checks.expect(fits or scrolls, f"the structure-size table is cut off at {WIDTH} px: {sizes}")


def check_offline(checks, shown, browser, session, url):
    for tag, name, value in shown["references"]:
        checks.expect(not ("http://" in value.lower() or "https://" in value.lower()),
                      f"<{tag} {name}={value!r}> refers to the network")
        if name in URL_ATTRIBUTES:
            checks.expect(value.startswith("#") or value.startswith("data:"), f"<{tag} {name}={value!r}> refers to another file")
    for style in shown["styles"]:
        checks.expect("url(" not in style and "@import" not in style, "a style loads a resource")
    requests, thrown, console = [], [], []
    for event in browser.events.get(session, []):
        method, params = event["method"], event.get("params", {})
        if method == "Network.requestWillBeSent":
            request_url = params["request"]["url"]
            if request_url != url and not request_url.startswith("data:"):
                requests.append(request_url)
        elif method == "Runtime.exceptionThrown":
            thrown.append(params["exceptionDetails"].get("exception", {}).get("description") or
                          params["exceptionDetails"].get("text"))
        elif method == "Runtime.consoleAPICalled":
            console.append(" ".join(str(a.get("value", a.get("description"))) for a in params.get("args", [])))
        elif method == "Log.entryAdded" and params["entry"]["level"] in ("error", "warning"):
            console.append(params["entry"]["text"])
    checks.expect(not requests, f"the page asked the network for {requests[:5]}")
    checks.expect(not thrown, f"the page threw {thrown[:3]}")
    checks.expect(not console, f"the page wrote to the console (its script never does): {console[:3]}")


def check_page(browser, page, runs, png, require_long_curve=False, label=None):
    """Every check of one page; returns a line saying what was checked."""
    label = label or os.path.basename(page)
    checks = Checks(label)
    target, session, url, state = browser.open(page)
    try:
        shown = json.loads(browser.evaluate(session, PROBE.replace("URL_ATTRIBUTES", json.dumps(URL_ATTRIBUTES))))
        browser.screenshot(session, png)
        checks.expect(state == "done", f"the page's scripts did not finish ({state}, waited up to {LOAD_TIMEOUT_S} s)")
        checks.expect(shown["errors"] == [], f"the page caught script errors: {shown['errors']}")
        checks.expect(shown["chartjs"] == "true", f"Chart.js did not load (data-asbench-chartjs={shown['chartjs']!r})")
        checks.expect(shown["height"] <= MAX_HEIGHT_PX,
                      f"the page is {shown['height']} px tall at {WIDTH} px width, more than {MAX_HEIGHT_PX}")
        canvases = shown["canvases"]
        checks.expect(shown["rendered"] == len(canvases), f"{shown['rendered']} charts drawn but {len(canvases)} canvases")
        undrawn = [c["id"] for c in canvases if c["rendered"] != "true" or not (c["width"] > 0 and c["height"] > 0)]
        checks.expect(not undrawn, f"canvases not drawn: {undrawn[:5]}")
        data = shown["data"]
        if checks.expect(data is not None, "no data block"):
            checks.expect(sorted(p["id"] for p in data["plots"]) == sorted(c["id"] for c in canvases),
                          "the canvases are not the data block's plots")
            labels = [run["label"] for run in data["runs"]]
        else:
            labels = [str(r) for r in range(len(runs))]
        checks.expect(len(labels) == len(runs), f"the page shows {len(labels)} runs, not {len(runs)}")
        bars = check_error_bars(checks, shown, runs, labels)
        curves, longest = check_stress(checks, shown, runs, labels, require_long_curve)
        check_first_screen(checks, shown, runs, labels)
        check_tables(checks, shown, runs, labels, browser, session)
        check_offline(checks, shown, browser, session, url)
    finally:
        browser.close_tab(target)
    checks.done()
    return (f"{label}: {shown['height']} px tall, {len(canvases)} plots drawn, {bars} error bars match results.json, "
            f"{curves} stress charts (longest curve {longest} points), no script error, offline; {png}")


def small_perf_case(source, folder):
    """perf/small_blases_64 cut to its first PERF_CASE_BLASES BLASes and a smaller camera batch, so
    that it runs in a second."""
    with open(os.path.join(source, "cases", PERF_CASE), encoding="utf-8") as file:
        case = json.load(file)
    kept = {blas["name"] for blas in case["blases"][:PERF_CASE_BLASES]}
    check(len(kept) == PERF_CASE_BLASES, f"{PERF_CASE} has fewer than {PERF_CASE_BLASES} BLASes")
    case["name"] = f"browser.small_blases_{PERF_CASE_BLASES}"
    case["description"] = f"The first {PERF_CASE_BLASES} BLASes of {PERF_CASE}, for the browser test."
    case["blases"] = case["blases"][:PERF_CASE_BLASES]
    used = {geometry for blas in case["blases"] for geometry in blas["geometries"]}
    case["geometries"] = [g for g in case["geometries"] if g["name"] in used]
    case["tlas"]["instances"] = [i for i in case["tlas"]["instances"] if i["blas"] in kept]
    for batch in case["ray_batches"]:
        batch["generator"]["width"] = batch["generator"]["height"] = PERF_CASE_RAYS
    case["check"].pop("reference_sample", None)
    path = os.path.join(folder, case["name"] + ".json")
    os.makedirs(folder, exist_ok=True)
    with open(path, "w", encoding="utf-8") as file:
        json.dump(case, file, indent=1)
    return path


def asbench_run(asbench, source, cases, reports, cache):
    case_files = [c if os.path.isabs(c) else os.path.join(source, "cases", c) for c in cases]
    command = [asbench, "run", *case_files, "--tier", "all", "--no-baseline", "--time-budget", "0.2",
               "--reports", reports, "--cache-dir", cache]
    rc, stdout, stderr = run_process(command, 120, "asbench run")
    check(rc == 0, f"asbench run exited {rc}:\n{stdout[-3000:]}\n{stderr[-3000:]}")
    folder = os.path.realpath(os.path.join(reports, "latest"))
    check(os.path.isfile(os.path.join(folder, "report.html")), f"no report.html in {folder}")
    return folder


def asbench_report(asbench, results, page):
    rc, stdout, stderr = run_process([asbench, "report", *results, "-o", page], 60, "asbench report")
    check(rc == 0 and os.path.isfile(page), f"asbench report exited {rc}:\n{stdout}\n{stderr}")


def with_problems(results):
    """The run with one case made failed (a mismatch with its reproducer), one regressed and one
    warned: what the first screen must show, whatever the device's own verdicts."""
    cases = [c for c in results["cases"] if c["batches"]]
    check(len(cases) >= 3, "the first run has fewer than three cases with ray batches")
    failed, regressed, warned = cases[0], cases[1], cases[2]
    failed["verdict"], failed["reason"] = "failed", "1 mismatch(es); first: made up by the browser test"
    failed["batches"][0]["failures"] = 1
    failed["batches"][0]["first_mismatches"].insert(0, {
        "ray": 7, "stage": "closest_hit", "field": "t", "rule": "R5.5 closest hit", "expected": "t 1 +- 1e-6",
        "observed": "t 1.5 (browser test)", "severity": "failure",
        "reproduce": "batch=browser ray=7 origin=(0, 0, 1) direction=(0, 0, -1) tmin=0 tmax=1e30"})
    regressed["verdict"] = "regressed"
    regressed["changes"] = [{"metric": "trace:browser_test", "regression": True, "against": "baseline browser (3 runs)",
                             "model": "run-to-run noise", "baseline": 0.01, "current": 0.0135, "relative_change": 0.35,
                             "ci_low": 0.2, "ci_high": 0.5, "confidence": 0.99, "p_value": 0.0012, "threshold": 0.05}]
    warned["verdict"] = "warned"
    warned["batches"][0]["warnings"] = 1126
    warned["batches"][0]["warnings_by_rule"] = {"R2.1 watertightness": 1126}
    return results


def check_reports(browser, asbench, source, output, work):
    cache = os.path.join(work, "cache")
    perf_case = small_perf_case(source, os.path.join(work, "cases"))
    first = asbench_run(asbench, source, FIRST_RUN_CASES + [perf_case], os.path.join(work, "run1"), cache)
    second = asbench_run(asbench, source, SECOND_RUN_CASES, os.path.join(work, "run2"), cache)
    first_json, second_json = (os.path.join(f, "results.json") for f in (first, second))
    two_runs = os.path.join(output, "two_runs.html")
    asbench_report(asbench, [first_json, second_json], two_runs)
    one_run = os.path.join(output, "one_run.html")
    shutil.copyfile(os.path.join(first, "report.html"), one_run)
    problems_json = os.path.join(work, "problems.results.json")
    with open(problems_json, "w", encoding="utf-8") as file:
        json.dump(with_problems(load_results(first_json)), file)
    problems = os.path.join(output, "problems.html")
    asbench_report(asbench, [problems_json], problems)
    reference_json = [os.path.join(source, path) for path in REFERENCE_RESULTS]
    reference = os.path.join(output, "reference_side_by_side.html")
    asbench_report(asbench, reference_json, reference)
    pages = [(one_run, [first_json], False), (two_runs, [first_json, second_json], False),
             (problems, [problems_json], False), (reference, reference_json, True)]
    for page, results, long_curve in pages:
        runs = [load_results(path) for path in results]
        print(check_page(browser, page, runs, os.path.splitext(page)[0] + ".png", long_curve))


def insert_before(text, marker, addition):
    check(marker in text, f"the page has no {marker!r} to insert before")
    at = text.index(marker)
    return text[:at] + addition + text[at:]


def replace_once(text, old, new):
    check(old in text, f"the page has no {old!r} to replace")
    return text.replace(old, new, 1)


def without_chartjs(text):
    """The page without its inlined Chart.js: the <script> element that ends the <head>."""
    head_end = text.index("</head>")
    start = text.rfind("<script>\n", 0, head_end)
    check(start >= 0 and "asbenchErrors" not in text[start:head_end], "the page inlines no Chart.js")
    return text[:start] + text[head_end:]


# Broken copies of a good page, and what check_page must say about each.
MUTATIONS = [
    ("script_error", lambda p: insert_before(p, "</body>", "<script>window.asbenchNoSuchThing.call();</script>"),
     "the page threw"),
    ("undrawn_canvas", lambda p: insert_before(p, "<section id=\"stress\"", "<canvas id=\"plot-extra\"></canvas>"),
     "charts drawn but"),
    ("no_chartjs", without_chartjs, "Chart.js did not load"),
    ("image_from_the_web", lambda p: insert_before(p, "</body>", "<img src=\"https://asbench.invalid/a.png\" alt=\"\">"),
     "refers to the network"),
    ("fetch_from_script", lambda p: insert_before(
        p, "</body>", "<script>fetch('https://asbench.invalid/d.json').catch(function () {});</script>"),
     "the page asked the network"),
    ("no_error_bars", lambda p: replace_once(p, "afterDatasetsDraw: function", "afterDatasetsDrawn: function"),
     "error bars for"),
    ("bars_from_the_median", lambda p: replace_once(p, "getPixelForValue(point.low)", "getPixelForValue(point.y)"),
     "do not span results.json's interval"),
    ("points_without_lines", lambda p: replace_once(p, "showLine: !!plot.line", "showLine: false"),
     "not drawn as a curve"),
    ("tall_page", lambda p: insert_before(p, "</body>", "<div style=\"height: 30000px\"></div>"),
     f"more than {MAX_HEIGHT_PX}"),
    ("open_long_table", lambda p: replace_once(p, "<details class=\"long\" id=\"verdicts-table-box\"",
                                               "<details class=\"long\" open id=\"verdicts-table-box\""),
     "is open by default"),
    ("broken_filter", lambda p: replace_once(p, "var keep = whole || holds(row.textContent);", "var keep = true;"),
     "filtering the verdicts"),
]


def self_check(browser, asbench, source, output, work):
    """check_page passes the reference page and fails each broken copy of it with the expected message."""
    reference_json = [os.path.join(source, path) for path in REFERENCE_RESULTS]
    runs = [load_results(path) for path in reference_json]
    good_page = os.path.join(work, "reference.html")
    asbench_report(asbench, reference_json, good_page)
    with open(good_page, encoding="utf-8") as file:
        good = file.read()
    for name, mutate, expected in [("unchanged", lambda p: p, None)] + MUTATIONS:
        page = os.path.join(output, name + ".html")
        with open(page, "w", encoding="utf-8") as file:
            file.write(mutate(good))
        try:
            check_page(browser, page, runs, os.path.join(output, name + ".png"), True, name)
            outcome = None
        except Failure as failure:
            outcome = str(failure)
        if expected is None:
            check(outcome is None, f"the unchanged page fails: {outcome}")
        else:
            check(outcome is not None and expected in outcome,
                  f"{name}: expected a failure saying {expected!r}, got {outcome!r}")
        print(f"{name}: {'passes' if expected is None else 'fails: ' + outcome.splitlines()[0][:150]}")


def main():
    argv = sys.argv
    modes = {"report": 5, "self-check": 5}
    if not ((argv[1:2] and argv[1] in modes and len(argv) == modes[argv[1]]) or
            (argv[1:2] == ["check-page"] and len(argv) >= 5)):
        raise Failure("usage: browser_report.py report|self-check ASBENCH SOURCE_DIR OUTPUT_DIR\n"
                      "       browser_report.py check-page PAGE OUTPUT_DIR RESULTS_JSON...")
    chromium = find_chromium()
    if not chromium:
        why = ("Chromium is not installed (Debian package chromium; scripts/setup installs it), "
               "or ASBENCH_CHROMIUM does not name an executable")
        if browser_required():
            raise Failure(why + "; required here (CI or ASBENCH_REQUIRE_BROWSER is set), so not skipped")
        print("SKIP: " + why)
        return SKIP
    started = time.monotonic()
    output = argv[3] if argv[1] == "check-page" else argv[4]
    shutil.rmtree(output, ignore_errors=True)
    os.makedirs(output)
    with tempfile.TemporaryDirectory(prefix="asbench-browser-") as work:
        browser = Browser(chromium, work)
        try:
            if argv[1] == "check-page":
                page = argv[2]
                runs = [load_results(path) for path in argv[4:]]
                png = os.path.join(output, os.path.splitext(os.path.basename(page))[0] + ".png")
                print(check_page(browser, page, runs, png))
            else:
                mode, asbench, source = argv[1:4]
                (check_reports if mode == "report" else self_check)(browser, asbench, source, output, work)
        finally:
            browser.quit()
            shutil.copyfile(browser.log_path, os.path.join(output, "chromium.log"))
    print(f"browser {argv[1]} test passed in {time.monotonic() - started:.1f} s")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Failure as failure:
        print(f"FAIL: {failure}")
        sys.exit(1)
