"""``mjfriction report``: one static page of the reproductions, checked in a real headless browser (the
system's Chromium, driven by selenium through the system's chromedriver; tools/setup.sh --test installs both)."""

import functools
import http.server
import json
import shutil
import threading
import urllib.request

import pytest

from mjfriction.cli import main

pytestmark = pytest.mark.slow  # the whole module (see pyproject's markers)

CHROMIUM, CHROMEDRIVER = shutil.which("chromium"), shutil.which("chromedriver")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    assert main(["report", "--quick", "--only", "p2-report", "--out", str(out)]) == 0
    return out


def test_report_page_holds_tables_figures_checks_and_resumes(report, capsys):
    """index.html and report.md: P2's tables beside the printed numbers, its figures titled (the PNG's Title as
    the image's alt text) with captions that say something else (captions.json; was: the title repeated), its
    shape criteria with P2's two claims failing as measured, the versions; a second call keeps the done
    reproduction (resume). Mutation caught: captions from titles or file names, done.json ignored."""
    html = (report / "index.html").read_text()
    md = (report / "report.md").read_text()
    import mujoco

    assert "P2 printed" in html and 'alt="P2 Fig. 2:' in html and f"mujoco {mujoco.__version__}" in html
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
        assert len(imgs) == 4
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


def test_p1_and_p4_reproductions_pass_their_shape_criteria(tmp_path):
    """P1 (stairs without compensation, none with the observer, the error in the tail under 1 mm, mu_hat to
    4 N within 0.1 %, the first slip within 0.1 % of eq. 10's t2) and P4 (the PID benchmark; the native
    dcmotor twin within one encoder count closed loop, 0.1 % open loop) all pass in the report's quick form."""
    from mjfriction.report import build_report

    build_report(tmp_path, quick=True, only=["p1-report", "p4-report"], progress=lambda m: None)
    # P1's one failing criterion is Fig. 5's dead-zone length under the printed law (a strict xfail in
    # test_p1_reproduction.py): it must be reported failed, with its number, not dropped.
    known = {"p1-report": {"Fig. 5: median dead zone after the first, P1's printed law (s; P1 about 5)"}}
    for name, n in (("p1-report", 6), ("p4-report", 5)):
        checks = json.loads((tmp_path / name / "checks.json").read_text())
        assert len(checks) == n, name
        assert {c["criterion"] for c in checks if not c["passed"]} == known.get(name, set()), (name, checks)
