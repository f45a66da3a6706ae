"""report.html and flight.html in a real browser: headless Chromium driven by Selenium (the e2e tier).

What a user opens, as a browser shows it: the page loads with no console error and makes no
network request (the Chrome DevTools performance log records every request the page makes; a
proxy that does not exist and a resolver that resolves nothing make sure none gets out); the
plotly view has its traces; moving the slider changes the frame; every image has loaded; the
legend covers neither the map nor the slider's "t = ... s"; a failed run shows its red banner.

Needs Debian's ``chromium`` and ``chromium-driver`` (``make deps`` installs them) and selenium
(the ``test`` extra); skipped, saying what is missing, without them. One passing run (paper case
2, as ``mccd run`` writes it) and one failing run are made once for the module, and one browser
serves every test. Screenshots go to ``$MCCD_E2E_ARTEFACTS`` (default: pytest's temporary
directory); their paths are printed.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

import mccd
from mccd import interactive
from mccd.cli import main
from mccd.run_dir import FIGURE_NAMES, FLIGHT_VIEW_FILE, REPORT_FILE
from mccd.style import FAIL_COLOUR, rgb
from scenario_helpers import SCENARIOS, tiny_failing_audit, write

CHROMIUM = next((p for p in map(shutil.which, ("chromium", "chromium-browser")) if p), None)
CHROMEDRIVER = shutil.which("chromedriver")
_MISSING = [
    what
    for what, present in (
        ("selenium (pip install the 'test' extra)", importlib.util.find_spec("selenium") is not None),
        ("chromium (apt-get install chromium)", CHROMIUM is not None),
        ("chromedriver (apt-get install chromium-driver)", CHROMEDRIVER is not None),
    )
    if not present
]
pytestmark = [
    pytest.mark.e2e,
    pytest.mark.skipif(bool(_MISSING), reason=f"the browser tests need {', '.join(_MISSING)}"),
    pytest.mark.xdist_group("browser"),  # one worker: the runs and the browser are made once
]

LOAD_TIMEOUT_S = 60  # a 9 MB report on a busy machine
_LOCAL_SCHEMES = ("file:", "data:", "blob:", "about:")
_VIEW = f"document.getElementById('{interactive.DIV_ID}')"


@pytest.fixture(scope="module")
def passing(tmp_path_factory) -> Path:
    """``mccd run scenarios/paper_case2.toml``: report, figures, animation and flight view."""
    out = tmp_path_factory.mktemp("e2e") / "paper_case2"
    assert main(["run", str(SCENARIOS / "paper_case2.toml"), "--out", str(out)]) == mccd.ExitCode.OK
    return out


@pytest.fixture(scope="module")
def failing(tmp_path_factory) -> Path:
    """A run whose audit fails (steps too short to follow), without an animation (not needed here)."""
    root = tmp_path_factory.mktemp("e2e-failing")
    code = main(["run", str(write(root, tiny_failing_audit())), "--out", str(root / "run"), "--no-animation"])
    assert code == mccd.ExitCode.NOT_VALID
    return root / "run"


@pytest.fixture(scope="module")
def artefacts(tmp_path_factory) -> Path:
    chosen = os.environ.get("MCCD_E2E_ARTEFACTS")
    if chosen:
        Path(chosen).mkdir(parents=True, exist_ok=True)
        return Path(chosen)
    return tmp_path_factory.mktemp("e2e-artefacts")


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    assert CHROMIUM is not None and CHROMEDRIVER is not None
    options.binary_location = CHROMIUM  # with the driver's path below: selenium looks for nothing to download
    for argument in (
        "--headless=new",
        "--no-sandbox",  # CI runs as root
        "--disable-dev-shm-usage",  # small /dev/shm in containers
        "--window-size=1280,1000",
        # Nothing may leave the machine: a proxy that does not exist, a resolver that finds nothing,
        # and no background traffic of Chromium's own (updates, metrics) in the log.
        "--proxy-server=http://127.0.0.1:9",
        "--host-resolver-rules=MAP * ~NOTFOUND",
        "--disable-background-networking",
        "--disable-component-update",
        "--no-first-run",
    ):
        options.add_argument(argument)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_page_load_timeout(LOAD_TIMEOUT_S)
    try:
        yield driver
    finally:
        driver.quit()


def _open(driver: Any, path: Path, *, view: bool = True) -> tuple[list[str], list[str]]:
    """Loads ``path`` (and, with ``view``, waits for its plotly view to be drawn); returns its
    console errors and the URLs of the network requests it made."""
    from selenium.webdriver.support.ui import WebDriverWait

    driver.get_log("browser")  # drain what earlier pages logged
    driver.get_log("performance")
    driver.get(path.resolve().as_uri())
    drawn = f" && !!{_VIEW} && !!{_VIEW}._fullLayout" if view else ""
    WebDriverWait(driver, LOAD_TIMEOUT_S).until(
        lambda d: d.execute_script(f"return document.readyState === 'complete'{drawn}")
    )
    errors = [entry["message"] for entry in driver.get_log("browser") if entry["level"] == "SEVERE"]
    requests = []
    for entry in driver.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        if message["method"] in ("Network.requestWillBeSent", "Network.webSocketCreated"):
            url = message["params"].get("request", {}).get("url") or message["params"].get("url", "")
            if not url.startswith(_LOCAL_SCHEMES):
                requests.append(url)
    return errors, requests


def _screenshot(driver: Any, artefacts: Path, name: str, capsys: pytest.CaptureFixture[str]) -> None:
    path = artefacts / f"{name}.png"
    assert driver.save_screenshot(str(path)), path
    with capsys.disabled():
        print(f"\nscreenshot: {path}")


def _box(driver: Any, selector: str) -> dict[str, float]:
    return dict(
        driver.execute_script("return document.querySelector(arguments[0]).getBoundingClientRect().toJSON()", selector)
    )


def _overlap(a: dict[str, float], b: dict[str, float]) -> bool:
    return a["left"] < b["right"] and b["left"] < a["right"] and a["top"] < b["bottom"] and b["top"] < a["bottom"]


def _uav_x(driver: Any, trace: int) -> list[float]:
    return list(driver.execute_script(f"return Array.from({_VIEW}.data[arguments[0]].x)", trace))


def test_the_browser_sees_console_errors_and_network_requests(browser, tmp_path):
    """The checks below could fail: a page that logs an error and fetches an image is caught."""
    page = tmp_path / "bad.html"
    page.write_text(
        '<!DOCTYPE html><html><body><img src="https://example.com/x.png">'
        '<script>console.error("broken")</script></body></html>',
        encoding="utf-8",
    )
    errors, requests = _open(browser, page, view=False)
    assert any("broken" in e for e in errors)
    assert requests == ["https://example.com/x.png"]


# The slider's "t = ... s": the slider group's own label (the tick labels are in label groups).
_TIME_LABEL = ".slider-group > text.slider-label"


def test_the_flight_view_loads_offline_with_its_traces_and_its_slider_moves_the_flight(
    browser, passing, artefacts, capsys
):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    errors, requests = _open(browser, passing / FLIGHT_VIEW_FILE)
    assert errors == [], errors
    assert requests == [], f"flight.html fetched {requests}"
    run = mccd.load_run(passing)
    view = interactive.flight_view(run)
    names = browser.execute_script(f"return {_VIEW}.data.map(t => t.name)")
    assert names == [t["name"] for t in view["data"]]
    uavs = names.index(run.sim.cluster_names[0])  # the first cluster's UAVs: a trace that frames move
    assert len(_uav_x(browser, uavs)) == run.scenario.clusters[0].num_uavs

    # The legend is beside the map: clear of the plotting area, the slider's time and the buttons.
    legend = _box(browser, "g.legend")
    for other in (".nsewdrag", _TIME_LABEL, ".slider-rail-touch-rect", "g.updatemenu-container"):
        assert not _overlap(legend, _box(browser, other)), f"the legend covers {other}"

    label = browser.find_element(By.CSS_SELECTOR, _TIME_LABEL)
    assert label.text == "t = 0.0 s"
    before = _uav_x(browser, uavs)
    rail = browser.find_element(By.CSS_SELECTOR, ".slider-rail-touch-rect")
    width = rail.size["width"]
    ActionChains(browser).move_to_element_with_offset(rail, int(0.7 * width - width / 2), 0).click().perform()
    WebDriverWait(browser, 10).until(lambda _: label.text != "t = 0.0 s")
    shown = label.text.removeprefix("t = ").removesuffix(" s")
    frame = next(f for f in view["frames"] if f"{float(f['name']):.1f}" == shown)  # the frame the label names
    assert 0.5 * run.sim.duration < float(frame["name"]) < 0.9 * run.sim.duration
    WebDriverWait(browser, 10).until(lambda _: _uav_x(browser, uavs) != before)
    assert _uav_x(browser, uavs) == pytest.approx(frame["data"][1]["x"])  # that frame's positions
    _screenshot(browser, artefacts, "flight_view_slider_moved", capsys)


def test_the_report_loads_offline_with_every_figure_and_the_flight_view(browser, passing, artefacts, capsys):
    errors, requests = _open(browser, passing / REPORT_FILE)
    assert errors == [], errors
    assert requests == [], f"report.html fetched {requests}"
    images = browser.execute_script(
        "return Array.from(document.images).map(i => [i.alt, i.complete, i.naturalWidth, i.naturalHeight])"
    )
    assert len(images) >= len(FIGURE_NAMES) + 1  # the figures and the animation
    not_loaded = [alt for alt, complete, width, height in images if not (complete and width > 0 and height > 0)]
    assert not_loaded == [], f"images that did not load: {not_loaded}"
    traces = browser.execute_script(f"return {_VIEW}.data.length")
    assert traces == len(interactive.flight_view(mccd.load_run(passing))["data"])
    assert browser.execute_script("return document.querySelectorAll('.alert').length") == 0
    _screenshot(browser, artefacts, "report_passing", capsys)


def test_a_failed_run_shows_its_red_banner(browser, failing, artefacts, capsys):
    from selenium.webdriver.common.by import By

    errors, requests = _open(browser, failing / REPORT_FILE)
    assert errors == [] and requests == [], (errors, requests)
    banner = browser.find_element(By.CSS_SELECTOR, ".alert")
    assert banner.is_displayed() and "FAILED" in banner.text
    assert banner.value_of_css_property("border-top-color") in (
        "rgb({}, {}, {})".format(*rgb(FAIL_COLOUR)),
        "rgba({}, {}, {}, 1)".format(*rgb(FAIL_COLOUR)),
    )
    # At the top: above the first section of the report, in the first screen.
    top = browser.execute_script("return arguments[0].getBoundingClientRect().top", banner)
    first_section = browser.execute_script("return document.querySelector('section').getBoundingClientRect().top")
    assert top < first_section and top < browser.execute_script("return window.innerHeight")
    _screenshot(browser, artefacts, "report_failed_banner", capsys)
