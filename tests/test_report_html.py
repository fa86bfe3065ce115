"""report.html: the page's content (no browser), and the page in headless Chromium driven by
Selenium: no console error, no network request, sliders / noise selector / buttons give the
Python explorer's numbers, a front point's tooltip shows its settings.

The results folder holds planted responses (tests/explore_data.py): the surfaces are the
study's own fit; study.json is synthetic (decision summary and front).  The browser tests
skip, with the reason, where Chromium, ChromeDriver or Selenium are missing.
"""

from __future__ import annotations

import json
import os
import shutil
import time
from pathlib import Path

import pytest

import explore_data as planted
from rh_exudyn.report import html as page
from rh_exudyn.study import explore

# the browser and its driver: Debian's chromium and chromium-driver, or the paths in these variables
CHROMIUM = os.environ.get("RH_EXUDYN_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
CHROMEDRIVER = os.environ.get("RH_EXUDYN_CHROMEDRIVER") or shutil.which("chromedriver") or "/usr/bin/chromedriver"
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--window-size=1280,2200")
TOL = 1e-6  # the page shows 6 decimals: rounding is at most 5e-7

REC_CODED = {"x2": 0.5, "x4": -0.25, "x7": 0.75}


def _natural(ex, coded):
    return {f.name: f.display(coded[f.name]) for f in ex.factors}


def _summary(ex) -> dict:
    """A study.json with the keys the page renders (values made up, not simulated)."""
    rec_nat = _natural(ex, REC_CODED)
    front = []
    for i, c in enumerate(({"x2": -1.0, "x4": 1.0, "x7": 0.0}, {"x2": 0.5, "x4": -0.25, "x7": 0.75},
                           {"x2": 1.0, "x4": -1.0, "x7": -1.0})):
        p = ex.predict(_natural(ex, c))
        point = {"weight_ride": 0.2 + 0.3 * i, "coded": c, "natural": _natural(ex, c),
                 "f_ride": p.combined["f_ride"], "f_handling": p.combined["f_handling"]}
        if i == 1:
            point["confirmed"] = {"f_ride": p.combined["f_ride"] - 0.05, "f_handling": p.combined["f_handling"] + 0.02}
        front.append(point)
    return {
        "study": "mini_study",
        "recommendation": {
            "stage": "refinement", "why": "the best simulated design", "coded": REC_CODED, "natural": rec_nat,
            "settings": [{"factor": f.name, "label": f.label, "unit": f.unit, "value": rec_nat[f.name],
                          "baseline": planted.CAR[f.name], "change": rec_nat[f.name] - planted.CAR[f.name],
                          "change_percent": None, "at_bound": False} for f in ex.factors],
            "objective": {"response": "f_optimisation", "criterion": "mean",
                          "baseline": {"kerb_2front": 5.1, "gvm": 4.7, "value": 4.9},
                          "recommendation": {"kerb_2front": 5.6, "gvm": 5.0, "value": 5.3},
                          "gain": 0.4, "gain_percent": 8.2, "predicted_gain": 0.5,
                          "interval": {"low": 0.3, "high": 0.5, "level": 0.95, "method": "surface"},
                          "sentence": "Planted sentence: raise the front spring for +0.4 f_optimisation."},
            "metrics": [{"name": "grade_harshness", "label": "harshness", "unit": "", "better": "higher",
                         "per_noise": {"gvm": {"baseline": 6.0, "recommendation": 6.2, "change": 0.2,
                                               "change_percent": 3.3, "verdict": "better"}}}],
            "gives_up": ["a little absorption at gvm"],
            "candidates": [{"stage": "surface", "coded": REC_CODED, "natural": rec_nat, "simulated": 5.2,
                            "predicted": 5.3, "chosen": True, "why_not": None}]},
        "flags": [{"kind": "outside_box", "factors": ["x2"], "metrics": [],
                   "sentence": "Planted flag: the car's x2 lies below the box.", "figures": {"coded": -1.5}}],
        "pareto": {"front": front, "anchors": {}},
    }


def _png(path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(2, 1.5))
    ax.plot([0, 1], [0, 1])
    fig.savefig(path, dpi=40)
    plt.close(fig)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """(folder with report.html, explorer): planted results, synthetic study.json, a report.md with a plot."""
    root = tmp_path_factory.mktemp("html")
    folder = planted.results_folder(root)
    ex = explore.from_folder(folder)
    (folder / "study.json").write_text(json.dumps(_summary(ex)))
    _png(folder / "plot.png")
    (folder / "report.md").write_text("# Study report\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n![the plot](plot.png)\n\n"
                                      "![remote](https://example.org/x.png)\n\n<script>alert(1)</script>\n")
    page.write_report(folder)
    return folder, ex


# ------------------------------------------------------------------------------ no browser


def test_page_is_self_contained(site):
    folder, _ = site
    text = (folder / "report.html").read_text()
    assert "Content-Security-Policy" in text and "default-src 'none'" in text
    assert 'src="data:image/png;base64,' in text  # report.md's plot inlined
    assert "[image not inlined: remote]" in text and "example.org" not in text  # a remote image is not fetched
    assert "<script>alert(1)</script>" not in text  # raw HTML of the markdown is escaped
    assert "<table>" in text and "Study report" in text
    # order: decision summary, front, explorer, report
    ids = [text.index(f'<section id="{s}">') for s in ("decision", "front", "explorer", "report")]
    assert ids == sorted(ids)


def test_decision_summary_renders_recommendation_and_flags(site):
    folder, _ = site
    text = (folder / "report.html").read_text()
    assert "Planted sentence: raise the front spring" in text
    assert "Planted flag: the car&#x27;s x2 lies below the box." in text
    assert "a little absorption at gvm" in text


def test_page_without_study_json_says_so(tmp_path):
    folder = planted.results_folder(tmp_path)
    target = page.write_report(folder)
    text = target.read_text()
    assert 'data-decision="absent"' in text and "there is no study.json" in text
    assert 'data-factor="x2"' in text and '<section id="front">' not in text
    assert len(text) < 500_000  # no front, no Plotly (its script alone is 4.8 MB)


def test_page_of_a_folder_without_surfaces_names_the_reason(tmp_path):
    (tmp_path / "report.md").write_text("# only text\n")
    text = page.write_report(tmp_path).read_text()
    assert "No explorer:" in text and "results.csv" in text and "only text" in text


# --------------------------------------------------------------------------------- browser


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    if not (os.access(CHROMIUM, os.X_OK) and os.access(CHROMEDRIVER, os.X_OK)):
        pytest.skip(f"report.html browser tests: no Chromium/ChromeDriver at {CHROMIUM} / {CHROMEDRIVER} "
                    "(apt-get install chromium chromium-driver)")
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.skip("report.html browser tests: selenium is not installed (pip install '.[test]')")
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in FLAGS:
        opts.add_argument(flag)
    opts.add_argument(f"--user-data-dir={tmp_path_factory.mktemp('chromium-profile')}")
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    old = os.environ.get("SE_OFFLINE")
    os.environ["SE_OFFLINE"] = "true"  # Selenium Manager: never download a driver
    try:
        driver = webdriver.Chrome(options=opts, service=Service(executable_path=CHROMEDRIVER))
    finally:
        if old is None:
            os.environ.pop("SE_OFFLINE", None)
        else:
            os.environ["SE_OFFLINE"] = old
    yield driver
    driver.quit()


def _open(browser, folder):
    browser.get((folder / "report.html").resolve().as_uri())
    for _ in range(200):
        if browser.execute_script('var c = document.querySelector("[data-response=f_ride]");'
                                  "return c && c.textContent.length > 0;"):
            return
        time.sleep(0.05)
    raise AssertionError("the explorer did not fill its predictions")


@pytest.fixture(scope="module")
def opened(browser, site):
    """The page, loaded once (each test sets the sliders and the noise level it needs);
    the console and network logs of that load."""
    folder, ex = site
    browser.get("about:blank")
    browser.get_log("browser"), browser.get_log("performance")  # drop what the start page left
    _open(browser, folder)
    logs = browser.get_log("browser"), browser.get_log("performance")
    return browser, ex, logs


def _reset_noise(browser):
    browser.execute_script('var s = document.querySelector("select[data-noise]"); s.value = "";'
                           's.dispatchEvent(new Event("change"));')


def _sliders(browser, ex) -> dict[str, float]:
    return {k: float(v) for k, v in browser.execute_script(
        "var out = {}; document.querySelectorAll('input[type=\"range\"][data-factor]').forEach("
        "function (el) { out[el.getAttribute('data-factor')] = el.value; }); return out;").items()}


def _shown(browser, ex) -> dict[str, float]:
    got = browser.execute_script(
        "var out = {}; document.querySelectorAll('[data-response]').forEach("
        "function (el) { out[el.getAttribute('data-response')] = el.textContent; }); return out;")
    assert set(got) == set(ex.surfaces)
    return {r: float(v) for r, v in got.items()}


def _set_slider(browser, name, value):
    browser.execute_script(
        'var el = document.querySelector(\'input[type="range"][data-factor="\' + arguments[0] + \'"]\');'
        'el.value = String(arguments[1]); el.dispatchEvent(new Event("input", {bubbles: true}));', name, value)


def _check(browser, ex, noise=None):
    values = _sliders(browser, ex)
    want = ex.predict(values, noise)
    got = _shown(browser, ex)
    ref = want.combined if noise is None else want.per_noise[noise]
    for r, v in ref.items():
        assert got[r] == pytest.approx(v, abs=TOL), r
    return values


def test_loads_without_console_error_or_network_request(opened):
    _, _, (console, network) = opened
    errors = [e for e in console if e["level"] in ("SEVERE", "WARNING")]
    assert errors == []
    urls = []
    for entry in network:
        msg = json.loads(entry["message"])["message"]
        if msg.get("method") == "Network.requestWillBeSent":
            urls.append(msg["params"]["request"]["url"])
    assert any(u.startswith("file://") and u.endswith("report.html") for u in urls)  # the log does see requests
    assert [u for u in urls if not u.startswith(("file://", "data:"))] == []


def test_sliders_give_the_python_surfaces(opened):
    from selenium.webdriver.common.action_chains import ActionChains

    browser, ex, _ = opened
    _reset_noise(browser)
    # a real drag of each slider, then the predictions against the Python explorer at the values it landed on
    start = _sliders(browser, ex)
    for i, f in enumerate(ex.factors):
        el = browser.find_element("css selector", f'input[type="range"][data-factor="{f.name}"]')
        ActionChains(browser).click_and_hold(el).move_by_offset(40 + 30 * i, 0).release().perform()
        _check(browser, ex)
    assert all(_sliders(browser, ex)[n] != start[n] for n in start)
    # and set precisely, at corners and inside the range
    for point in ({"x2": 21.0, "x4": 22.0, "x7": -20.0}, {"x2": 24.3, "x4": 18.7, "x7": 13.0}):
        for name, v in point.items():
            _set_slider(browser, name, v)
        assert _check(browser, ex) == pytest.approx(point, abs=1e-12)


def test_noise_selector_gives_each_level(opened):
    from selenium.webdriver.support.ui import Select

    browser, ex, _ = opened
    for name, v in {"x2": 23.5, "x4": 21.0, "x7": -5.0}.items():
        _set_slider(browser, name, v)
    select = Select(browser.find_element("css selector", "select[data-noise]"))
    seen = {}
    for lv in planted.LEVELS:
        select.select_by_value(lv)
        _check(browser, ex, lv)
        seen[lv] = _shown(browser, ex)["f_ride"]
    assert seen["gvm"] != pytest.approx(seen["kerb_2front"], abs=1e-3)  # the level matters on these surfaces
    select.select_by_value(page.COMBINED)
    _check(browser, ex)


def test_buttons_set_the_recommendation_and_the_clamped_car(opened):
    browser, ex, _ = opened
    _reset_noise(browser)
    browser.find_element("css selector", 'button[data-set="recommendation"]').click()
    want = _natural(ex, REC_CODED)
    assert _check(browser, ex) == pytest.approx(want, rel=1e-12)
    note = browser.find_element("id", "clamp-note")
    assert not note.is_displayed()
    browser.find_element("css selector", 'button[data-set="baseline"]').click()
    values = _check(browser, ex)
    # the car's front spring, 20 N/mm, lies below the fitted 21 .. 25 N/mm: clamped to 21, and said so
    assert values == pytest.approx({"x2": 21.0, "x4": planted.CAR["x4"], "x7": planted.CAR["x7"]}, abs=1e-9)
    assert note.is_displayed() and "x2" in note.text and "20 N/mm" in note.text and "clamped" in note.text


def test_front_tooltip_shows_settings_and_both_figures(opened, site):
    from selenium.webdriver.common.action_chains import ActionChains

    browser, ex, _ = opened
    folder = site[0]
    summary = json.loads((folder / "study.json").read_text())
    point = summary["pareto"]["front"][1]  # the simulated one
    traces = browser.find_elements("css selector", "#front-plot .scatterlayer .trace")
    marker = traces[0].find_elements("css selector", ".points path")[1]
    browser.execute_script("arguments[0].scrollIntoView({block: 'center'});", marker)
    ActionChains(browser).move_to_element(marker).perform()
    text = ""
    for _ in range(60):
        tips = browser.find_elements("css selector", "#front-plot .hoverlayer .hovertext")
        text = " ".join(t.text for t in tips)
        if text:
            break
        time.sleep(0.05)
    for f in ex.factors:
        assert f"{f.name} {f.label}: {point['natural'][f.name]:.4g} {f.unit}".strip() in text, text
    assert f"predicted f_ride {point['f_ride']:.4g}, f_handling {point['f_handling']:.4g}" in text
    assert f"simulated f_ride {point['confirmed']['f_ride']:.4g}" in text


def test_sensitivity_out_writes_the_page_beside_its_markdown(tmp_path, cli):
    folder = planted.results_folder(tmp_path)
    code, _, err = cli("sensitivity", folder, "--out", tmp_path / "sens", "--samples", "64", "--no-plots")
    assert code == 0, err
    text = (tmp_path / "sens" / "report.html").read_text()
    assert "Sobol" in text and 'data-factor="x4"' in text and 'data-decision="absent"' in text


@pytest.mark.slow
def test_study_writes_the_page_beside_report_md(tmp_path, cli):
    # the mini study end to end (simulated): report.html beside report.md, with the study's front
    out = tmp_path / "study"
    code, _, err = cli("study", planted.DATA / "study.yaml", "--out", out, "--executor", "serial", "--quiet")
    assert code == 0, err
    text = (out / "report.html").read_text()
    summary = json.loads((out / "study.json").read_text())
    assert '<section id="front">' in text and 'data-factor="x7"' in text
    assert text.count('src="data:image/png;base64,') >= 4  # report.md's plots, inlined
    ex = explore.from_folder(out)
    # the page's explorer refits the study's own surface: study.json's terms and coefficients
    exported = {}
    for factors, powers, coef in ex.surfaces["f_optimisation"].terms:
        name = "Intercept" if not factors else factors[0] + "^2" if powers == (2,) else ":".join(factors)
        exported[name] = coef
    assert exported == pytest.approx(summary["surface"]["terms"], rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("mode, k", [("worst", 1.0), ("mean-kstd", 1.5)])
def test_page_combines_the_levels_as_the_study_says(opened, mode, k):
    # the page's combination for the other robust modes of a study file, against explore.combine
    browser, ex, _ = opened
    _reset_noise(browser)
    for name, v in {"x2": 22.0, "x4": 19.0, "x7": 8.0}.items():
        _set_slider(browser, name, v)
    try:
        browser.execute_script("window.rhExplorer.model.robust = {mode: arguments[0], k: arguments[1]};"
                               "window.rhExplorer.update();", mode, k)
        got = _shown(browser, ex)
        per = ex.predict(_sliders(browser, ex)).per_noise
        for r in ex.surfaces:
            want = explore.combine([per[lv][r] for lv in planted.LEVELS], mode, k)
            assert got[r] == pytest.approx(want, abs=TOL), r
    finally:
        browser.execute_script("window.rhExplorer.model.robust = {mode: 'mean', k: 1.0};"
                               "window.rhExplorer.update();")
