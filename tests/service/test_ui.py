"""The service's page (GET /ui) in a real headless browser (Debian's chromium and
chromium-driver, driven by selenium): with a token set the page asks for it; a short case
pasted on the submit page validates, shows a refused field where it is refused, runs, and
its job page shows progress reaching 100%, a probe plot with points and a download; the job
list shows it. FLEXSPH_SCREENSHOTS=DIR writes the three pages' screenshots there (docs/)."""

from __future__ import annotations

import json
import os
import shutil
import time
from pathlib import Path

import pytest

from .service_util import WAIT_S, running, small_dambreak

TOKEN = "ui-test-token"


def _driver(download_dir: Path):  # noqa: ANN202
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_exe = shutil.which("chromedriver")
    if not chromium or not driver_exe:
        if os.environ.get("CI"):
            pytest.fail("chromium and chromium-driver are missing; .ci/run installs them")
        pytest.skip(
            "chromium / chromium-driver not installed (apt-get install chromium chromium-driver)"
        )
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1200,1000"):
        opts.add_argument(a)
    opts.add_experimental_option(
        "prefs",
        {"download.default_directory": str(download_dir), "download.prompt_for_download": False},
    )
    return webdriver.Chrome(service=Service(driver_exe), options=opts)


def _until(cond, what: str, timeout: float = WAIT_S):  # noqa: ANN001, ANN202
    t0 = time.time()
    while time.time() - t0 < timeout:
        try:
            v = cond()
            if v:
                return v
        except Exception:  # noqa: BLE001  (an element not there yet)
            pass
        time.sleep(0.2)
    raise AssertionError(f"not seen within {timeout} s: {what}")


def test_page_submits_watches_plots_and_downloads(tmp_path) -> None:
    from selenium.webdriver.common.by import By

    shots = os.environ.get("FLEXSPH_SCREENSHOTS")
    downloads = tmp_path / "downloads"
    downloads.mkdir()
    drv = _driver(downloads)
    try:
        with running(tmp_path / "data", FLEXSPH_TOKEN=TOKEN) as srv:
            el = lambda i: drv.find_element(By.ID, i)  # noqa: E731
            drv.get(f"{srv.url}/ui")
            # the API refuses without the token: the page asks for it
            _until(lambda: el("token-form").is_displayed(), "the token form")
            el("token-input").send_keys(TOKEN)
            el("token-save").click()
            _until(lambda: el("jobs-table"), "the job list")
            # a refused case shows its field
            drv.get(f"{srv.url}/ui#/submit")
            _until(lambda: el("case-text"), "the submit page")
            bad = {**small_dambreak(), "dp": 0}
            drv.execute_script(
                "document.getElementById('case-text').value = arguments[0]", json.dumps(bad)
            )
            el("validate").click()
            _until(lambda: "dp" in el("errors").text, "the refused field 'dp'")
            case = small_dambreak(end=0.6, name="ui_case")
            drv.execute_script(
                "document.getElementById('case-text').value = arguments[0]", json.dumps(case)
            )
            el("validate").click()
            _until(lambda: el("valid").text.startswith("valid:"), "the validation")
            if shots:
                drv.save_screenshot(str(Path(shots) / "ui_submit.png"))
            el("submit").click()
            _until(lambda: "#/job/" in drv.current_url, "the job page")
            job_id = drv.current_url.split("#/job/")[1]
            _until(lambda: el("job-state").text == "succeeded", "the job succeeding")
            _until(lambda: float(el("job-progress").get_attribute("value")) == 1.0, "100%")
            plots = drv.find_elements(By.CSS_SELECTOR, "#probes .plot")
            assert plots
            _until(lambda: int(plots[0].get_attribute("data-points")) > 10, "a probe plot's points")
            _until(lambda: el("report").text.startswith("{"), "the check report")
            assert json.loads(el("case").text)["name"] == "ui_case"
            if shots:
                drv.save_screenshot(str(Path(shots) / "ui_job.png"))
            el("download").click()
            _until(lambda: list(downloads.glob("ui_case*.h5")), "the downloaded results")
            got = next(downloads.glob("ui_case*.h5"))
            _until(lambda: got.stat().st_size > 0, "the download's bytes")
            drv.get(f"{srv.url}/ui#/")
            _until(lambda: el(f"state-{job_id}").text == "succeeded", "the job in the list")
            assert el(f"progress-{job_id}").get_attribute("value") == "1"
            if shots:
                drv.save_screenshot(str(Path(shots) / "ui_jobs.png"))
    finally:
        drv.quit()
