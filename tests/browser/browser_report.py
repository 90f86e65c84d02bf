#!/usr/bin/env python3
"""Opens asbench's report.html in headless Chromium and checks what a person would see.

    browser_report.py report|self-check ASBENCH SOURCE_DIR OUTPUT_DIR

report: runs a handful of cases on the default device (lavapipe in CI) twice, takes the one-run
page of the first run and, from `asbench report`, a page comparing both runs. Each page is loaded
in headless Chromium (--dump-dom after its scripts ran, with a network log; then a screenshot); the
checks: every plot canvas was drawn (the page's rendered count equals the number of canvases, at
least 3, one per plot of the page's data block, and one for each metric family the results hold),
the page caught no script error and wrote nothing to the console (uncaught exceptions included),
Chart.js loaded, every section is there, the verdict table shows every case with the verdict
results.json holds, and nothing refers to or fetched anything over http(s). Screenshots, DOM dumps,
network and Chromium logs are left in OUTPUT_DIR.

self-check: the same checks pass an unchanged page and fail broken copies of it (MUTATIONS), each
with the expected message.

Exits 77 (ctest SKIP) when Chromium is not installed; ASBENCH_CHROMIUM may name its executable.
"""

import html.parser
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

SKIP = 77
VOID_ELEMENTS = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source",
                 "track", "wbr"}
# Cases of the runs (under cases/). smoke and builtins_aabbs give every table; api_blas_update gives
# the update plot, the stress case a stress curve, and a cut of perf/small_blases_64 (written by
# small_perf_case) the plots of timed builds and traces and of compaction.
FIRST_RUN_CASES = ["quick/smoke.json", "quick/builtins_aabbs.json", "quick/api_blas_update.json",
                   "stress/stress.ci.watertight.fan_4.json"]
SECOND_RUN_CASES = ["quick/smoke.json", "quick/builtins_aabbs.json"]
PERF_CASE = "perf/small_blases_64.json"
PERF_CASE_BLASES = 4
PERF_CASE_RAYS = 128  # rays per side of the camera batch
# Metric families of results.json and the plot (data-plot) that draws each.
METRIC_PLOTS = {"trace_rays_per_second:": "trace-rate", "compaction_ratio:": "compaction",
                "update_over_rebuild:": "update-rebuild", "stress:": "stress"}
URL_ATTRIBUTES = {"src", "href", "srcset", "poster", "data", "action", "formaction", "background",
                  "manifest", "ping", "xlink:href"}
CHROMIUM_TIMEOUT_S = 25
# Tall enough for the tables and every plot of the one-run page.
SCREENSHOT_WIDTH, SCREENSHOT_HEIGHT = 1400, 5000


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


class Element:
    def __init__(self, tag, attributes, parent):
        self.tag = tag
        self.attributes = attributes
        self.parent = parent
        self.children = []
        self.text_parts = []

    def text(self):
        return "".join(self.text_parts + [child.text() for child in self.children]).strip()

    def walk(self):
        yield self
        for child in self.children:
            yield from child.walk()

    def classes(self):
        return (self.attributes.get("class") or "").split()


class TreeBuilder(html.parser.HTMLParser):
    """The element tree of a serialized DOM (Chromium writes every non-void end tag)."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.root = Element("#document", {}, None)
        self.current = self.root

    def handle_starttag(self, tag, attrs):
        element = Element(tag, {name: (value or "") for name, value in attrs}, self.current)
        self.current.children.append(element)
        if tag not in VOID_ELEMENTS:
            self.current = element

    def handle_startendtag(self, tag, attrs):
        attributes = {name: (value or "") for name, value in attrs}
        self.current.children.append(Element(tag, attributes, self.current))

    def handle_endtag(self, tag):
        element = self.current
        while element is not self.root and element.tag != tag:
            element = element.parent
        if element is not self.root:
            self.current = element.parent

    def handle_data(self, data):
        self.current.text_parts.append(data)


def parse_dom(text):
    builder = TreeBuilder()
    builder.feed(text)
    builder.close()
    return builder.root


def find_chromium():
    override = os.environ.get("ASBENCH_CHROMIUM")
    if override:
        return override if os.access(override, os.X_OK) else None
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


def run_process(command, timeout, label, env=None):
    """Runs command in its own process group (Chromium forks helpers); kills the group on timeout."""
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               errors="replace", start_new_session=True, env=env)
    try:
        stdout, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        raise Failure(f"{label} did not finish in {timeout} s")
    return process.returncode, stdout, stderr


class Browser:
    def __init__(self, executable, work):
        self.executable = executable
        self.work = work
        self.profiles = 0

    def _command(self, page, extra):
        self.profiles += 1
        profile = os.path.join(self.work, f"chromium-profile-{self.profiles}")
        return [self.executable, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                "--no-first-run", "--disable-background-networking", "--disable-component-update",
                "--disable-sync", "--disable-extensions", "--hide-scrollbars", f"--user-data-dir={profile}",
                "--virtual-time-budget=5000", "--enable-logging=stderr", "--log-level=0",
                *extra, "file://" + os.path.abspath(page)]

    def dump_dom(self, page, net_log):
        rc, stdout, stderr = run_process(self._command(page, [f"--log-net-log={net_log}", "--dump-dom"]),
                                         CHROMIUM_TIMEOUT_S, f"chromium --dump-dom {page}")
        check(rc == 0, f"chromium --dump-dom exited {rc}:\n{stderr[-3000:]}")
        check("<html" in stdout, f"chromium printed no DOM for {page}:\n{stderr[-3000:]}")
        return stdout, stderr

    def screenshot(self, page, png, width, height):
        rc, _, stderr = run_process(
            self._command(page, [f"--screenshot={png}", f"--window-size={width},{height}"]),
            CHROMIUM_TIMEOUT_S, f"chromium --screenshot {page}")
        check(rc == 0 and os.path.isfile(png), f"chromium --screenshot exited {rc}:\n{stderr[-3000:]}")
        with open(png, "rb") as file:
            header = file.read(24)
        check(header[:8] == b"\x89PNG\r\n\x1a\n" and header[12:16] == b"IHDR", f"{png} is not a PNG")
        size = (int.from_bytes(header[16:20], "big"), int.from_bytes(header[20:24], "big"))
        check(size == (width, height), f"{png} is {size[0]} x {size[1]}, asked for {width} x {height}")
        return stderr


# Chromium's --enable-logging line for a console message:
#   [pid:tid:time:INFO:CONSOLE:12] "Uncaught TypeError: ...", source: file:///.../report.html (12)
CONSOLE_LINE = re.compile(r':CONSOLE(?::\d+)?\] "(?P<message>.*)", source: (?P<source>\S*)')


def page_console_messages(stderr):
    """Console messages (uncaught exceptions included) that came from a file:// page."""
    found = (CONSOLE_LINE.search(line) for line in stderr.splitlines())
    return [m.group("message") for m in found if m and m.group("source").startswith("file://")]


def page_requests(net_log):
    """URLs the page (not the browser itself) asked the network for: requests whose network
    isolation key is the page's file:// origin."""
    check(os.path.isfile(net_log), f"Chromium wrote no network log {net_log}")
    with open(net_log, encoding="utf-8", errors="replace") as file:
        text = file.read()
    # Chromium may be killed before it closes the JSON; the events array is still readable.
    try:
        log = json.loads(text)
    except json.JSONDecodeError:
        log = json.loads(text.rstrip().rstrip(",") + "]}")
    urls = []
    for event in log.get("events", []):
        params = event.get("params") or {}
        if "url" in params and "file://" in str(params.get("network_isolation_key", "")):
            urls.append(params["url"])
    return sorted(set(urls))


def load_results(run_folder):
    with open(os.path.join(run_folder, "results.json"), encoding="utf-8") as file:
        return json.load(file)


def expected_plot_kinds(runs):
    kinds = set()
    for run in runs:
        for case in run["cases"]:
            for key in case.get("metrics", {}):
                for prefix, kind in METRIC_PLOTS.items():
                    if key.startswith(prefix) and len(key) > len(prefix):
                        kinds.add(kind)
            if case.get("batches"):
                kinds.add("watertight")
    return kinds


def check_page(label, dom_text, stderr, net_log, runs):
    """Every check of one loaded page; returns the number of canvases drawn."""
    root = parse_dom(dom_text)
    elements = list(root.walk())
    html_element = next((e for e in elements if e.tag == "html"), None)
    check(html_element is not None, f"{label}: no <html> element in the DOM")

    # Script errors: those the page caught, and uncaught ones Chromium logged.
    errors_attribute = html_element.attributes.get("data-asbench-errors")
    check(errors_attribute is not None, f"{label}: the page's script did not publish data-asbench-errors")
    errors = json.loads(errors_attribute)
    check(errors == [], f"{label}: the page caught script errors: {errors}")
    logged = page_console_messages(stderr)
    check(not logged, f"{label}: the page wrote to the console (its script never does): {logged}")
    check(html_element.attributes.get("data-asbench-chartjs") == "true",
          f"{label}: Chart.js did not load (data-asbench-chartjs="
          f"{html_element.attributes.get('data-asbench-chartjs')!r})")
    check(not any(e.attributes.get("id") == "chartjs-missing" for e in elements),
          f"{label}: the page says Chart.js is missing")

    # Plots: every canvas drawn, one per plot of the data block.
    rendered_attribute = html_element.attributes.get("data-asbench-rendered")
    check(rendered_attribute is not None and rendered_attribute.isdigit(),
          f"{label}: the page's script did not finish (data-asbench-rendered={rendered_attribute!r})")
    rendered = int(rendered_attribute)
    canvases = [e for e in elements if e.tag == "canvas"]
    check(rendered == len(canvases), f"{label}: {rendered} charts drawn but {len(canvases)} canvases")
    check(len(canvases) >= 3, f"{label}: only {len(canvases)} plots")
    for canvas in canvases:
        name = canvas.attributes.get("id", "?")
        check(name.startswith("plot-") and canvas.attributes.get("data-plot"), f"{label}: odd canvas {name}")
        check(canvas.attributes.get("data-rendered") == "true", f"{label}: canvas {name} was not drawn")
        width, height = canvas.attributes.get("width", ""), canvas.attributes.get("height", "")
        check(width.isdigit() and height.isdigit() and int(width) > 0 and int(height) > 0,
              f"{label}: canvas {name} has no drawing size ({width!r} x {height!r})")
    data_element = next(
        (e for e in elements if e.tag == "script" and e.attributes.get("id") == "asbench-data"), None)
    check(data_element is not None and data_element.attributes.get("type") == "application/json",
          f"{label}: no <script type=application/json id=asbench-data>")
    data = json.loads(data_element.text())
    plot_ids = sorted(plot["id"] for plot in data["plots"])
    check(plot_ids == sorted(c.attributes["id"] for c in canvases),
          f"{label}: canvases {sorted(c.attributes['id'] for c in canvases)} != data block plots {plot_ids}")
    drawn_kinds = {c.attributes["data-plot"] for c in canvases}
    missing_kinds = expected_plot_kinds(runs) - drawn_kinds
    check(not missing_kinds, f"{label}: the results hold data for plots {sorted(missing_kinds)}, not drawn")

    # Sections and tables.
    for section in ("runs", "verdicts", "sizes", "plots", "coverage", "changes", "problems"):
        check(any(e.tag == "section" and e.attributes.get("id") == section for e in elements),
              f"{label}: no section #{section}")
    verdict_table = next((e for e in elements if e.tag == "table" and "verdicts" in e.classes()), None)
    check(verdict_table is not None, f"{label}: no verdict table")
    rows = [e for e in verdict_table.walk() if e.tag == "tr"]
    header = [c.text() for c in rows[0].children if c.tag == "th"]
    check(header[:2] == ["Case", "Tier"] and len(header) == 2 + len(runs),
          f"{label}: verdict table header {header} for {len(runs)} run(s)")
    table = {}
    for row in rows[1:]:
        cells = [c for c in row.children if c.tag == "td"]
        check(len(cells) == 2 + len(runs), f"{label}: verdict table row {[c.text() for c in cells]}")
        table[cells[0].text()] = cells[2:]
    all_names = sorted({case["name"] for run in runs for case in run["cases"]})
    check(sorted(table) == all_names,
          f"{label}: verdict table lists {sorted(table)}, the runs hold {all_names}")
    for r, run in enumerate(runs):
        verdicts = {case["name"]: case["verdict"] for case in run["cases"]}
        for name, cells in table.items():
            shown = cells[r].text()
            expected = verdicts.get(name, "-")
            check(shown == expected, f"{label}: verdict of {name} in run {r + 1} shows {shown!r}, "
                                     f"results.json holds {expected!r}")
    sizes_table = next((e for e in elements if e.tag == "table" and "sizes" in e.classes()), None)
    check(sizes_table is not None, f"{label}: no structure size table")

    # Offline: no element refers to http(s), nothing but in-page anchors and data: URIs is
    # referenced at all, and the page fetched nothing from the network.
    for element in elements:
        for name, value in element.attributes.items():
            check(not re.search(r"https?://", value, re.I),
                  f"{label}: <{element.tag} {name}={value[:120]!r}> refers to the network")
            if name in URL_ATTRIBUTES:
                check(value.startswith("#") or value.startswith("data:"),
                      f"{label}: <{element.tag} {name}={value[:120]!r}> refers to another file")
        if element.tag == "style":
            check(not re.search(r"url\(|@import", element.text(), re.I), f"{label}: a style loads a resource")
    requests = page_requests(net_log)
    check(not requests, f"{label}: the page asked the network for {requests}")
    return len(canvases)


def small_perf_case(source, folder):
    """perf/small_blases_64 cut to its first PERF_CASE_BLASES BLASes and a smaller camera batch, so
    that it runs in a second and its size table leaves the plots on the screenshot."""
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
    rc, stdout, stderr = run_process(command, 40, "asbench run")
    check(rc == 0, f"asbench run exited {rc}:\n{stdout[-3000:]}\n{stderr[-3000:]}")
    folder = os.path.realpath(os.path.join(reports, "latest"))
    check(os.path.isfile(os.path.join(folder, "report.html")), f"no report.html in {folder}")
    return folder


def prepare(argv):
    """The arguments, or None when Chromium is missing (the caller skips)."""
    if len(argv) != 5 or argv[1] not in ("report", "self-check"):
        raise Failure("usage: browser_report.py report|self-check ASBENCH SOURCE_DIR OUTPUT_DIR")
    chromium = find_chromium()
    if not chromium:
        return None
    mode, asbench, source, output = argv[1:]
    shutil.rmtree(output, ignore_errors=True)
    os.makedirs(output)
    return mode, chromium, asbench, source, output


def check_reports(chromium, asbench, source, output, work):
    """The one-run page of a run and the page comparing it with a second run."""
    cache = os.path.join(work, "cache")
    perf_case = small_perf_case(source, os.path.join(work, "cases"))
    first = asbench_run(asbench, source, FIRST_RUN_CASES + [perf_case], os.path.join(work, "run1"), cache)
    second = asbench_run(asbench, source, SECOND_RUN_CASES, os.path.join(work, "run2"), cache)
    two_runs_page = os.path.join(output, "report_two_runs.html")
    rc, stdout, stderr = run_process([asbench, "report", first, second, "-o", two_runs_page], 30,
                                     "asbench report")
    check(rc == 0 and os.path.isfile(two_runs_page), f"asbench report exited {rc}:\n{stdout}\n{stderr}")
    one_run_page = os.path.join(output, "report.html")
    shutil.copyfile(os.path.join(first, "report.html"), one_run_page)

    browser = Browser(chromium, work)
    pages = [("one run", one_run_page, [load_results(first)]),
             ("two runs", two_runs_page, [load_results(first), load_results(second)])]
    for label, page, runs in pages:
        stem = os.path.splitext(page)[0]
        dom, stderr = browser.dump_dom(page, stem + ".netlog.json")
        with open(stem + ".dom.html", "w", encoding="utf-8") as file:
            file.write(dom)
        canvases = check_page(label, dom, stderr, stem + ".netlog.json", runs)
        shot_stderr = browser.screenshot(page, stem + ".png", SCREENSHOT_WIDTH, SCREENSHOT_HEIGHT)
        with open(stem + ".chromium.log", "w", encoding="utf-8") as file:
            file.write(stderr + shot_stderr)
        logged = page_console_messages(shot_stderr)
        check(not logged, f"{label}: the page wrote to the console while its screenshot was taken: {logged}")
        print(f"{label}: {canvases} plots drawn, no script error, {len(runs)} run column(s), offline; "
              f"screenshot: {stem}.png")


def insert_before(text, marker, addition):
    check(marker in text, f"the page has no {marker!r} to insert before")
    at = text.index(marker)
    return text[:at] + addition + text[at:]


def without_chartjs(text):
    """The page without its inlined Chart.js: the <script> element that ends the <head>."""
    head_end = text.index("</head>")
    start = text.rfind("<script>\n", 0, head_end)
    check(start >= 0 and "asbenchErrors" not in text[start:head_end], "the page inlines no Chart.js")
    return text[:start] + text[head_end:]


# Broken copies of a good page, and what check_page must say about each.
MUTATIONS = [
    ("script_error",
     lambda page: insert_before(page, "</body>", "<script>window.asbenchNoSuchThing.call();</script>"),
     "caught script errors"),
    ("undrawn_canvas", lambda page: insert_before(page, "</section>\n<section id=\"coverage\"",
                                                 "<canvas id=\"plot-extra\" data-plot=\"extra\"></canvas>"),
     "charts drawn but"),
    ("no_chartjs", without_chartjs, "Chart.js did not load"),
    ("image_from_the_web",
     lambda page: insert_before(page, "</body>", "<img src=\"https://asbench.invalid/a.png\" alt=\"\">"),
     "refers to the network"),
    ("fetch_from_script",
     lambda page: insert_before(
         page, "</body>", "<script>fetch('https://asbench.invalid/d.json').catch(function () {});</script>"),
     "the page asked the network"),
]


def self_check(chromium, asbench, source, output, work):
    """check_page passes a good page and fails each broken copy of it with the expected message."""
    cache = os.path.join(work, "cache")
    run = asbench_run(asbench, source, FIRST_RUN_CASES, os.path.join(work, "run"), cache)
    runs = [load_results(run)]
    with open(os.path.join(run, "report.html"), encoding="utf-8") as file:
        good = file.read()
    browser = Browser(chromium, work)
    for name, mutate, expected in [("unchanged", lambda page: page, None)] + MUTATIONS:
        page = os.path.join(output, name + ".html")
        with open(page, "w", encoding="utf-8") as file:
            file.write(mutate(good))
        dom, stderr = browser.dump_dom(page, os.path.join(output, name + ".netlog.json"))
        try:
            check_page(name, dom, stderr, os.path.join(output, name + ".netlog.json"), runs)
            outcome = None
        except Failure as failure:
            outcome = str(failure)
        if expected is None:
            check(outcome is None, f"the unchanged page fails: {outcome}")
        else:
            check(outcome is not None and expected in outcome,
                  f"{name}: expected a failure saying {expected!r}, got {outcome!r}")
        print(f"{name}: {'passes' if expected is None else 'fails: ' + outcome.splitlines()[0][:160]}")


def main():
    prepared = prepare(sys.argv)
    if prepared is None:
        print("SKIP: Chromium is not installed (Debian package chromium; scripts/setup installs it), "
              "or ASBENCH_CHROMIUM does not name an executable")
        return SKIP
    mode, chromium, asbench, source, output = prepared
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="asbench-browser-") as work:
        (check_reports if mode == "report" else self_check)(chromium, asbench, source, output, work)
    print(f"browser {mode} test passed in {time.monotonic() - started:.1f} s")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Failure as failure:
        print(f"FAIL: {failure}")
        sys.exit(1)
