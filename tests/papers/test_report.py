"""``mjfriction report``: one static page of the reproductions, checked in a real headless browser (the
system's Chromium, driven by selenium through the system's chromedriver; tools/setup.sh --test installs both)."""

import functools
import http.server
import json
import re
import shutil
import threading
import urllib.request

import pytest

from mjfriction.cli import main

pytestmark = pytest.mark.slow  # the whole module (see pyproject's markers)

CHROMIUM, CHROMEDRIVER = shutil.which("chromium"), shutil.which("chromedriver")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """The quick report of every reproduction (about 70 s on 2 cores)."""
    out = tmp_path_factory.mktemp("report")
    assert main(["report", "--quick", "--out", str(out)]) == 0
    return out


def test_report_page_holds_tables_figures_checks_and_resumes(report, capsys):
    """index.html and report.md: P2's tables beside the printed numbers, its figures titled (the PNG's Title as
    the image's alt text) with captions that say something else (captions.json; was: the title repeated), its
    shape criteria with P2's two claims failing as measured, the versions; a second call keeps the done
    reproduction (resume). Mutation caught: captions from titles or file names, done.json ignored."""
    page = (report / "index.html").read_text()
    html = page[page.index('<section id="p2-report">'):]
    html = html[:html.index("</section>")]
    md = (report / "report.md").read_text()
    import mujoco

    assert f"mujoco {mujoco.__version__}" in page
    assert "P2 printed" in html and 'alt="P2 Fig. 2:' in html
    assert "<figcaption>One seed of the 12-bit" in html and "<figcaption>P2 Fig" not in html
    assert html.count("<img ") == 4 and "FAIL" in html and "pass" in html
    checks = json.loads((report / "p2-report" / "checks.json").read_text())
    assert {c["criterion"].split(":")[0]: c["passed"] for c in checks}["dlqr of the model"] is True
    assert "![P2 Fig. 5:" in md and "| criterion | measured | target | result |" in md
    capsys.readouterr()
    assert main(["report", "--quick", "--only", "p2-report", "--out", str(report)]) == 0
    assert "done before, kept" in capsys.readouterr().err


def test_report_refuses_bad_input(tmp_path, capsys):
    assert main(["report", "--only", "p9-report", "--out", str(tmp_path / "r")]) == 2
    assert "--only" in capsys.readouterr().err and not (tmp_path / "r" / "index.html").exists()
    assert main(["report", "--quick", "--update-docs", "--out", str(tmp_path / "r")]) == 2
    assert "--update-docs" in capsys.readouterr().err and not (tmp_path / "r" / "index.html").exists()
    (tmp_path / "file").write_text("x")
    assert main(["report", "--quick", "--out", str(tmp_path / "file")]) == 2
    assert "--out" in capsys.readouterr().err


def test_report_loads_in_headless_chromium_every_figure_and_link(report):
    """Served over HTTP on localhost and opened in Chromium: every <img> has decoded (naturalWidth > 0),
    every relative link answers 200 and every #anchor exists on the page."""
    assert CHROMIUM and CHROMEDRIVER, ("the report test needs Debian's chromium and chromium-driver "
                                       "(bash tools/setup.sh --test installs them)")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By

    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(report))
    handler.log_message = lambda *a, **k: None
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    base = f"http://127.0.0.1:{server.server_address[1]}/"
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--disable-dev-shm-usage"):
        opts.add_argument(flag)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    try:
        driver.get(base + "index.html")
        imgs = driver.find_elements(By.TAG_NAME, "img")
        assert len(imgs) == len(list(report.glob("*/*.png"))) >= 15
        for img in imgs:
            ok = driver.execute_script("return arguments[0].complete && arguments[0].naturalWidth > 0;", img)
            assert ok, img.get_attribute("src")
        links = [a.get_attribute("href") for a in driver.find_elements(By.TAG_NAME, "a")]
        assert len(links) >= 6
        for href in links:
            if "#" in href:
                assert driver.find_elements(By.ID, href.split("#", 1)[1]), href
            else:
                with urllib.request.urlopen(href, timeout=10) as r:
                    assert r.status == 200, href
    finally:
        driver.quit()
        server.shutdown()


def test_p1_and_p4_reproductions_pass_their_shape_criteria(report):
    """P1 (stairs without compensation, none with the observer, the error in the tail under 1 mm, mu_hat to
    4 N within 0.1 %, the first slip within 0.1 % of eq. 10's t2) and P4 (the PID benchmark; the native
    dcmotor twin within one encoder count closed loop, 0.1 % open loop) all pass in the report's quick form."""
    # P1's one failing criterion is Fig. 5's dead-zone length under the printed law (a strict xfail in
    # test_p1_reproduction.py): it must be reported failed, with its number, not dropped.
    known = {"p1-report": {"Fig. 5: median dead zone after the first, P1's printed law (s; P1 about 5)"}}
    for name, n in (("p1-report", 6), ("p4-report", 5)):
        checks = json.loads((report / name / "checks.json").read_text())
        assert len(checks) == n, name
        assert {c["criterion"] for c in checks if not c["passed"]} == known.get(name, set()), (name, checks)


def test_p0_report_writes_its_tables_and_figures(report):
    """P0's quick reproduction (run by the report; was its own 36 s test) writes its tables as Markdown and
    CSV, its figures and its summary, with the retuned gains P0's rule gives on the 0.01 grid."""
    sub = report / "p0-report"
    for f in ("design1.md", "design1.csv", "fig4.png", "design2.md", "design2.csv", "figs6_8.png",
              "describing_function.md", "nyquist.png", "p0_report.json"):
        assert (sub / f).stat().st_size > 0, f
    summary = json.loads((sub / "p0_report.json").read_text())
    assert (summary["g_over"], summary["g_under"]) == (0.67, 1.27)


def test_quick_numbers_are_within_their_stated_tolerance_of_the_full_forms(report):
    """Every criterion the quick report measures lies within its stated quick tolerance (checks.json) of the
    full form's number as kept beside its reproduction (full_checks.json, written by report --update-docs):
    P0's retuned gains on the same 0.01 grid point (its quick scans start at 0.75 and 1.20 instead of 1),
    every other number equal but for rounding (P1-P4's quick forms are their full forms), and the page and
    the terminal say so. Mutation caught: a quick form that measures differently (P0's former 0.05 grid gave
    g = 0.60 against 0.67; P2's 10 s runs an error ratio of 0.69 against 0.36; P3's 120 s FRF 1.8 dB against
    0.35 dB), a criterion renamed in one form only (no full value), the kept numbers gone stale."""
    from mjfriction import registry
    from mjfriction.reporting.report import full_checks_file, quick_against_full, terminal_summary

    for name, (_title, module) in registry.reproduction_index().items():
        full = json.loads(full_checks_file(module).read_text())
        rows = quick_against_full(json.loads((report / name / "checks.json").read_text()), full)
        assert len(rows) == len(full) >= 4, name
        assert all(r["within"] for r in rows), (name, [r for r in rows if not r["within"]])
    n = len(registry.reproduction_index())
    assert n == 6  # P0-P4 and the identification's
    lines = terminal_summary(report, "quick").splitlines()
    assert len(lines) == n and all("within tolerance of the full form" in ln and "outside" not in ln
                                   for ln in lines), lines
    page = (report / "index.html").read_text()
    assert page.count("<h3>Quick form against the full form</h3>") == n and "OUTSIDE" not in page
    import re

    m = re.search(r"(\d+) of (\d+) quick numbers within their stated tolerance of the full form", page)
    assert m and m.group(1) == m.group(2) == str(sum(len(json.loads((report / n / "checks.json").read_text()))
                                                     for n in registry.reproduction_index())), m


def test_every_table_of_the_report_has_the_columns_it_declares(report):
    """Each table of index.html has as many cells in every row as in its header, and report.md's pipe tables
    split into as many cells as their header (a `|` inside a cell escaped). Was: "Every actuator of BAM's table"
    had 9 header cells over 7-cell rows (an unescaped `|` in "mean |q_ours - q_BAM|"). Mutation caught: the
    escape dropped from the table writer or from the criteria rows."""
    from html.parser import HTMLParser

    class Tables(HTMLParser):
        def __init__(self):
            super().__init__()
            self.tables, self.row = [], None

        def handle_starttag(self, tag, attrs):
            if tag == "table":
                self.tables.append([])
            elif tag == "tr":
                self.row = 0
            elif tag in ("td", "th") and self.row is not None:
                self.row += 1

        def handle_endtag(self, tag):
            if tag == "tr":
                self.tables[-1].append(self.row)
                self.row = None

    page = (report / "index.html").read_text(encoding="utf-8")
    assert "`" not in re.sub(r"<[^>]+>", "", page.split("</style>", 1)[1])  # code spans as <code> (were literal)
    assert ".table{overflow-x:auto" in page  # a table wider than the column scrolls in it (P4's was 1572 px)
    parser = Tables()
    parser.feed(page)
    assert len(parser.tables) > 20
    for i, rows in enumerate(parser.tables):
        assert len(set(rows)) == 1, (i, rows)
    block: list[int] = []
    for line in (report / "report.md").read_text(encoding="utf-8").splitlines() + [""]:
        if line.startswith("|"):
            block.append(len(re.split(r"(?<!\\)\|", line.strip())) - 2)
        elif block:
            assert len(set(block)) == 1, block
            block = []
