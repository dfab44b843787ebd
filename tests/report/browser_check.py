#!/usr/bin/env python3
"""Opens an sdslam report in headless Chromium (Debian's chromium, chromium-driver and
python3-selenium) and checks what a user would see (docs/report.md):

- the page loads with the network disabled and logs no console error;
- the 3D canvas draws (enough pixels differ from the background);
- moving the slider changes the drawn frame, and the frame number and error the page shows
  equal those of the run's frames_eval.csv (written by `sdslam evaluate`);
- how long the page takes to be ready (printed; --max-load-s fails above it).

Exit 0 when every check passes, 1 when one fails, 77 when the browser cannot be had (ctest
reports the test as skipped and prints why).

usage: browser_check.py REPORT.html [--frames-eval RUN/frames_eval.csv] [--screenshot PNG]
       [--max-load-s S] [--sweep]
"""
import argparse
import base64
import csv
import os
import shutil
import sys
import tempfile
import time

SKIP = 77


def skip(why):
    print("SKIPPED: " + why)
    sys.exit(SKIP)


def fail(why):
    print("FAILED: " + why)
    sys.exit(1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("report")
    ap.add_argument("--frames-eval")
    ap.add_argument("--screenshot")
    ap.add_argument("--max-load-s", type=float, default=0)
    ap.add_argument("--sweep", action="store_true", help="the page is a sweep's")
    a = ap.parse_args()
    chromium = shutil.which("chromium")
    driver_bin = shutil.which("chromedriver")
    if not chromium or not driver_bin:
        skip("chromium / chromedriver not installed (Debian: chromium chromium-driver; "
             "scripts/install_deps.sh installs them)")
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        skip("python3-selenium not installed (scripts/install_deps.sh installs it)")
    import numpy as np
    import cv2

    profile = tempfile.mkdtemp(prefix="sdslam_chromium_")
    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for flag in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--use-angle=swiftshader",
                 "--enable-unsafe-swiftshader", "--window-size=1280,1400",
                 "--user-data-dir=" + profile]:
        opts.add_argument(flag)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    try:
        drv = webdriver.Chrome(service=Service(driver_bin), options=opts)
    except Exception as e:  # the browser is installed but cannot start here
        shutil.rmtree(profile, ignore_errors=True)
        fail("chromium did not start: %s" % e)
    try:
        # No network: the page must need none.
        drv.set_network_conditions(offline=True, latency=0, download_throughput=0,
                                   upload_throughput=0)
        url = "file://" + os.path.abspath(a.report)
        t0 = time.time()
        drv.get(url)
        ready = None
        while time.time() - t0 < 60:
            ready = drv.execute_script(
                "return window.sdslamReport && window.sdslamReport.ready ? performance.now() : null")
            if ready is not None:
                break
            time.sleep(0.05)
        wall = time.time() - t0
        logs = drv.get_log("browser")
        errors = [l for l in logs if l.get("level") == "SEVERE"]
        if errors:
            fail("console errors: " + "; ".join(l["message"] for l in errors[:5]))
        if ready is None:
            fail("the page never became ready (window.sdslamReport.ready) in 60 s")
        print("loaded in %.2f s (wall, drv.get to ready; %.0f ms by the page's clock)"
              % (wall, ready))
        if a.max_load_s and wall > a.max_load_s:
            fail("the page took %.2f s to be ready (limit %.1f s)" % (wall, a.max_load_s))
        if a.sweep:
            links = drv.execute_script(
                "return Array.from(document.querySelectorAll('#cells a')).map(a => a.getAttribute('href'))")
            rows = drv.execute_script("return document.querySelectorAll('#cells tr').length - 1")
            print("sweep page: %d cells, %d cell reports linked" % (rows, len(links)))
            if rows < 1:
                fail("the sweep page lists no cells")
            base = os.path.dirname(os.path.abspath(a.report))
            for href in links:
                if not os.path.isfile(os.path.join(base, href)):
                    fail("the sweep page links %s, which does not exist" % href)
            if a.screenshot:
                drv.save_screenshot(a.screenshot)
            print("OK")
            return

        def canvas():
            data = drv.execute_script(
                "return document.getElementById('view3d').toDataURL('image/png')")
            png = base64.b64decode(data.split(",", 1)[1])
            return cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)

        def shown():
            return (drv.execute_script("return document.getElementById('frame-number').textContent"),
                    drv.execute_script("return document.getElementById('frame-error').textContent"))

        first = canvas()
        background = np.array([0x18, 0x14, 0x10])  # BGR of the clear colour #101418
        drawn = np.mean(np.any(np.abs(first.astype(int) - background) > 12, axis=2))
        print("3D canvas: %.1f %% of its pixels drawn" % (100 * drawn))
        if drawn < 0.02:
            fail("the 3D canvas is (nearly) empty: %.2f %% drawn" % (100 * drawn))
        n = drv.execute_script("return parseInt(document.getElementById('slider').max) + 1")
        target = max(1, (2 * n) // 3)
        drv.execute_script(
            "var s = document.getElementById('slider'); s.value = arguments[0];"
            "s.dispatchEvent(new Event('input'));", target)
        second = canvas()
        changed = np.mean(np.any(np.abs(first.astype(int) - second.astype(int)) > 12, axis=2))
        print("slider to row %d: %.1f %% of the canvas changed" % (target, 100 * changed))
        if changed < 0.001:
            fail("moving the slider did not change the 3D view")
        number, error = shown()
        print("shown: frame %s, error %s mm" % (number, error))
        if a.frames_eval:
            rows = {}
            with open(a.frames_eval) as f:
                for r in csv.DictReader(f):
                    rows[int(r["frame"])] = r
            frame = int(number)
            r = rows.get(frame)
            if r is None or r["evaluated"] != "1":
                if error != "n/a":
                    fail("frame %d is not evaluated in frames_eval.csv but the page shows %s"
                         % (frame, error))
            else:
                expected = 1000 * float(r["error_rmse_m"])
                if error == "n/a" or abs(float(error) - expected) > 0.0015 + 1e-4 * expected:
                    fail("frame %d: the page shows error %s mm, frames_eval.csv says %.4f mm"
                         % (frame, error, expected))
                print("matches frames_eval.csv: frame %d, %.4f mm" % (frame, expected))
        errors = [l for l in drv.get_log("browser") if l.get("level") == "SEVERE"]
        if errors:
            fail("console errors after moving the slider: " + errors[0]["message"])
        if a.screenshot:
            drv.save_screenshot(a.screenshot)
        print("OK")
    finally:
        drv.quit()
        shutil.rmtree(profile, ignore_errors=True)


if __name__ == "__main__":
    main()
