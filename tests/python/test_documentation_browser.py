"""Every shipped FMU's documentation page (documentation/index.html) in a real browser: headless
Chromium (Debian's `chromium`) driven through Selenium and Debian's `chromedriver`, in a 1280 x 900
window. The page renders (its title, every section), has no horizontal overflow, logs no browser
error, and its links resolve: an in-page anchor names an element of the page, a relative link a
file of the FMU; a page that travels inside an FMU links nowhere else.

scripts/test installs chromium and chromium-driver (scripts/interop-tools); elsewhere set
DCT_CHROMIUM and DCT_CHROMEDRIVER. A screenshot of each page goes to results/documentation/.
"""

import os
import shutil
import zipfile
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

from conftest import REPO

SECTIONS = ["overview", "interface", "structure", "types", "logging", "files"]


def tool(variable, *names):
    found = os.environ.get(variable) or next((shutil.which(n) for n in names if shutil.which(n)), None)
    if not found:
        if os.environ.get("DCT_REQUIRE_CROSS_TOOLS"):
            pytest.fail(f"{names[0]} not found (scripts/interop-tools installs it; or set {variable})")
        pytest.skip(f"{names[0]} not found (set {variable})")
    return found


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    webdriver = pytest.importorskip("selenium.webdriver")
    options = webdriver.ChromeOptions()
    options.binary_location = tool("DCT_CHROMIUM", "chromium", "chromium-browser")
    for flag in (
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--window-size=1280,900",
        f"--user-data-dir={tmp_path_factory.mktemp('chromium')}",
    ):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    service = webdriver.ChromeService(executable_path=tool("DCT_CHROMEDRIVER", "chromedriver"))
    driver = webdriver.Chrome(options=options, service=service)
    yield driver
    driver.quit()


@pytest.fixture
def page(model, fmu_path, tmp_path, browser):
    """The unpacked FMU's page, loaded; returns (the page's folder, the driver)."""
    with zipfile.ZipFile(fmu_path) as z:
        z.extractall(tmp_path)
    index = tmp_path / "documentation" / "index.html"
    browser.get(index.as_uri())
    return index.parent, browser


def test_page_renders_without_overflow_or_errors(model, page):
    _, driver = page
    assert driver.execute_script("return document.readyState") == "complete"
    assert driver.title.startswith(model)
    for section in SECTIONS:
        assert driver.execute_script(f"return document.getElementById('{section}') !== null"), section
    width = driver.execute_script("return [document.documentElement.scrollWidth, document.documentElement.clientWidth]")
    assert width[0] <= width[1], f"horizontal overflow at 1280 px: the page is {width[0]} px wide in {width[1]} px"
    errors = [entry for entry in driver.get_log("browser") if entry["level"] == "SEVERE"]
    assert not errors, errors
    shots = REPO / "results" / "documentation"
    shots.mkdir(parents=True, exist_ok=True)
    driver.save_screenshot(str(shots / f"{model}.png"))


def test_links_resolve(model, page):
    folder, driver = page
    links = driver.execute_script(
        "return Array.from(document.querySelectorAll('a[href]'), a => a.getAttribute('href'))"
    )
    assert links, "the page links its sections"
    for href in links:
        parsed = urlparse(href)
        assert not parsed.scheme and not parsed.netloc, f"{href}: the page inside an FMU links outside it"
        if parsed.path:
            target = (folder / unquote(parsed.path)).resolve()
            assert target.is_file(), f"{href}: no such file in the FMU"
            assert Path(target).is_relative_to(folder.parent.resolve()), f"{href} leaves the FMU"
        if parsed.fragment and not parsed.path:
            exists = driver.execute_script("return document.getElementById(arguments[0]) !== null", parsed.fragment)
            assert exists, f"{href}: no element with that id"
