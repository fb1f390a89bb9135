"""The page at `/` in headless Chromium (Debian's, driven by selenium through
/usr/bin/chromedriver): the form holds Table 1, Solve shows the numbers the API answers and the
figure, Verify checks the solved law, a bad value shows its path once and marks its field, a
failed solve clears what the previous one showed, enumerated fields are selects of the values
the schema lists. Run by
scripts/test-service.sh with TETHER_URL set to a running server."""

import io
import json
import os
import tempfile
import urllib.request

import pytest
from PIL import Image
from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import WebDriverWait

URL = os.environ["TETHER_URL"]
SHOTS = os.environ.get("TETHER_SHOTS", tempfile.gettempdir())


@pytest.fixture(scope="module")
def browser():
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for flag in [
        "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--window-size=1400,1100",
    ]:
        options.add_argument(flag)
    profile = tempfile.mkdtemp(prefix="tether-chromium-")
    options.add_argument(f"--user-data-dir={profile}")
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    driver.set_page_load_timeout(60)
    yield driver
    driver.quit()


def text(driver, id_):
    return driver.find_element(By.ID, id_).text


def field(driver, path):
    return driver.find_element(By.ID, "f-" + path.replace(".", "-"))


def api_solve(config):
    req = urllib.request.Request(
        URL + "/v1/solve", data=json.dumps(config).encode(),
        headers={"Content-Type": "application/json"}, method="POST")
    with urllib.request.urlopen(req, timeout=60) as r:
        return json.load(r)


def test_form_holds_table_1(browser):
    browser.get(URL + "/")
    assert browser.title == "tether-opt"
    assert float(field(browser, "system.tug_mass_kg").get_attribute("value")) == 756
    assert float(field(browser, "system.debris_mass_kg").get_attribute("value")) == 1720
    assert float(field(browser, "system.tether.stiffness_n").get_attribute("value")) == 6000
    assert int(field(browser, "optimise.terms").get_attribute("value")) == 12


def test_solve_shows_the_numbers_and_the_figure(browser):
    browser.get(URL + "/")
    terms = field(browser, "optimise.terms")
    terms.clear()
    terms.send_keys("10")
    browser.find_element(By.ID, "solve").click()
    WebDriverWait(browser, 60).until(lambda d: text(d, "r-status") == "optimal")
    WebDriverWait(browser, 60).until(lambda d: d.execute_script(
        "const i = document.getElementById('figure-img'); return i && i.complete && i.naturalWidth > 0;"))
    # The numbers are the API's answer for the same config, as the page rounds them.
    config = browser.execute_script("return config();")
    assert config["optimise"]["terms"] == 10
    want = api_solve(config)
    assert want["status"] == "optimal"
    assert text(browser, "r-thrust") == f"{want['thrust_n']:.3f}"
    assert text(browser, "r-peak") == f"{want['peak_tension_n']:.3f}"
    assert text(browser, "r-bound") == f"{want['lower_bound_peak_tension_n']:.3f}"
    assert text(browser, "r-gap") == f"{want['gap_to_bound_percent']:.3f}"
    assert text(browser, "r-certificate") == "certified"
    assert len(want["law"]["coefficients"]) == 10
    png = browser.get_screenshot_as_png()
    with open(os.path.join(SHOTS, "page-solved.png"), "wb") as f:
        f.write(png)
    image = Image.open(io.BytesIO(png)).convert("RGB")
    colours = image.getcolors(maxcolors=1 << 24)
    assert colours is not None and len(colours) > 50, "the screenshot looks blank"
    # The figure itself is drawn, not an empty box.
    size = browser.execute_script(
        "const i = document.getElementById('figure-img'); return [i.naturalWidth, i.naturalHeight];")
    assert size[0] > 300 and size[1] > 200

    # Verify the law the solve filled in.
    browser.find_element(By.ID, "verify").click()
    WebDriverWait(browser, 60).until(lambda d: text(d, "verdict").startswith(("verified", "FAILED")))
    assert text(browser, "verdict") == "verified: every requirement holds"


def test_a_bad_value_shows_its_path(browser):
    browser.get(URL + "/")
    mass = field(browser, "system.tug_mass_kg")
    mass.clear()
    mass.send_keys("-5")
    browser.find_element(By.ID, "solve").click()
    WebDriverWait(browser, 30).until(lambda d: "422" in text(d, "error"))
    assert "system.tug_mass_kg" in text(browser, "error")
    browser.save_screenshot(os.path.join(SHOTS, "page-error.png"))


def test_enumerated_fields_are_selects_of_the_schemas_values(browser):
    browser.get(URL + "/")
    with urllib.request.urlopen(URL + "/openapi.json", timeout=60) as r:
        schemas = json.load(r)["components"]["schemas"]

    def consts(name):
        return sorted(v["const"] for v in schemas[name]["oneOf"])

    for path, name in [("system.tether.tension", "TensionForm"),
                       ("optimise.family", "Family"),
                       ("optimise.objective", "Objective")]:
        el = field(browser, path)
        assert el.tag_name == "select", path
        options = sorted(o.get_attribute("value") for o in el.find_elements(By.TAG_NAME, "option"))
        assert options == consts(name), path
    model = field(browser, "optimise.model")
    assert model.tag_name == "select"
    assert model.get_attribute("value") == "rigid"
    # A choice made in a select is what the request carries.
    browser.execute_script(
        "const s = document.getElementById('f-optimise-family'); s.value = 'odd_cosine';")
    assert browser.execute_script("return config();")["optimise"]["family"] == "odd_cosine"


def test_a_failed_solve_clears_the_previous_result_and_marks_the_field(browser):
    browser.get(URL + "/")
    terms = field(browser, "optimise.terms")
    terms.clear()
    terms.send_keys("8")
    browser.find_element(By.ID, "solve").click()
    WebDriverWait(browser, 60).until(lambda d: text(d, "r-status") == "optimal")
    WebDriverWait(browser, 60).until(lambda d: d.execute_script(
        "return !!document.getElementById('figure-img');"))
    assert text(browser, "r-thrust") != "–"
    assert browser.find_element(By.ID, "law").get_attribute("value") != ""

    mass = field(browser, "system.tug_mass_kg")
    mass.clear()
    mass.send_keys("-5")
    browser.find_element(By.ID, "solve").click()
    WebDriverWait(browser, 30).until(lambda d: "422" in text(d, "error"))
    # Nothing of the previous solve stays on screen under the error.
    for id_ in ["r-status", "r-thrust", "r-peak", "r-bound", "r-gap", "r-certificate"]:
        assert text(browser, id_) == "–", id_
    assert browser.find_elements(By.ID, "figure-img") == []
    assert browser.find_element(By.ID, "law").get_attribute("value") == ""
    # The error names the field once, and the field is marked.
    error = text(browser, "error")
    assert error.count("system.tug_mass_kg") == 1, error
    mass = field(browser, "system.tug_mass_kg")
    assert mass.get_attribute("aria-invalid") == "true"
    assert "invalid" in mass.get_attribute("class")
    assert [f.get_attribute("name") for f in browser.find_elements(By.CSS_SELECTOR, "#form .invalid")] \
        == ["system.tug_mass_kg"]
    browser.save_screenshot(os.path.join(SHOTS, "page-failed-solve.png"))

    # Fixed and solved again: the mark goes, the results come back.
    mass.clear()
    mass.send_keys("756")
    browser.find_element(By.ID, "solve").click()
    WebDriverWait(browser, 60).until(lambda d: text(d, "r-status") == "optimal")
    assert browser.find_elements(By.CSS_SELECTOR, "#form .invalid") == []
    assert text(browser, "error") == ""


def test_a_law_pasted_by_hand_is_kept_when_a_solve_fails(browser):
    browser.get(URL + "/")
    law = browser.find_element(By.ID, "law")
    law.send_keys('{"law": {"family": "odd_cosine", "coefficients": [1.0]}}')
    mass = field(browser, "system.tug_mass_kg")
    mass.clear()
    mass.send_keys("-5")
    browser.find_element(By.ID, "solve").click()
    WebDriverWait(browser, 30).until(lambda d: "422" in text(d, "error"))
    assert "odd_cosine" in browser.find_element(By.ID, "law").get_attribute("value")
