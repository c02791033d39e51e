"""`ptsurg console` in a real browser (Debian's headless chromium, chromedriver and
python3-selenium) against a lockstep `ptsurg run` of the step scenario, 60 s of loop
time (10-30 s of wall time; lockstep, because a realtime loop on a loaded host
raises delay alarms and holds, which is the page working but not this test; an
actuator fault from t = 4 s, a sensor fault from t = 6 s):

  - two browsers open the page before the run; the first gets the token from the
    printed URL and an operator name;
  - the high sensor-fault alarm row appears (priority by colour and the "!!!"
    label; every row's label matches its priority), is acknowledged by a
    click on its button, and shows acknowledged in
    both browsers;
  - the plots receive points (every series of θ against r);
  - the run's journal records the acknowledgement with the operator's name;
  - the page is saved as a screenshot to <out-dir>/console.png.

Usage: test_console_browser.py <ptsurg> <repo-root> <domain> <out-dir>
Run inside /work/tools/isolated (it starts DDS participants). Every process it
starts (console, run, chromedriver, chromium) is stopped when it ends.
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import console_proc as cp  # noqa: E402

from selenium import webdriver  # noqa: E402
from selenium.webdriver.chrome.options import Options  # noqa: E402
from selenium.webdriver.chrome.service import Service  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402

OPERATOR = "selenium-nurse"


def browser():
    o = Options()
    o.binary_location = "/usr/bin/chromium"
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1400,1100",
              "--no-first-run", "--disable-extensions", "--disable-background-networking"):
        o.add_argument(a)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=o)


def rows(d):
    """The alarm rows the page shows: [(id, priority, state, code text, label)], read at once."""
    return [tuple(r) for r in d.execute_script("""
        return [...document.querySelectorAll('#alarm-rows tr[data-alarm-id]')].map((tr) => [
          tr.dataset.alarmId, tr.dataset.priority, tr.dataset.state,
          tr.querySelector('td.code').textContent, tr.querySelector('td.prio').textContent]);""")]


def main():
    ptsurg, root, domain, out_dir = sys.argv[1:5]
    os.makedirs(out_dir, exist_ok=True)
    work = tempfile.mkdtemp(prefix="console_browser_")
    scenario = os.path.join(root, "deploy", "scenarios", "step.yaml")
    dds = ["--domain", domain, "--profile", "ptsurg_test", "--qos-file", os.path.join(root, "deploy", "qos", "ptsurg_qos.xml")]
    c = cp.Checks()
    drivers = []
    try:
        console, base, token = cp.start_console(ptsurg, dds, os.path.join(work, "console.log"), ["--scenario", scenario])
        first, second = browser(), browser()
        drivers += [first, second]
        first.get(f"{base}/?token={token}")
        second.get(f"{base}/")
        c.check("token_hidden", "token=" not in first.current_url, first.current_url)
        op = first.find_element(By.ID, "operator")
        op.clear()
        op.send_keys(OPERATOR)
        first.find_element(By.ID, "token").click()  # the change event stores the name
        cp.wait_for("the event stream", lambda: first.find_element(By.ID, "stream").text == "stream: live", 20)

        run = cp.start([ptsurg, "run", scenario, "--clock", "lockstep", "--set", "sim.duration_s=60", *dds, "--no-plots",
                        "--out", os.path.join(work, "run")], os.path.join(work, "run.log"))

        def fault_row():
            return next((r for r in rows(first) if r[1] == "high" and r[2] in ("active", "latched")
                         and r[3].startswith("sensor_fault")), None)

        row = cp.wait_for("a high sensor_fault row", fault_row, 60)
        alarm_id = row[0]
        marks = {"high": "!!! HIGH", "medium": "!! MEDIUM", "low": "! LOW"}
        shown = rows(first)
        c.check("priority_labels", all(r[4] == marks[r[1]] for r in shown), f"{shown}")
        c.check("medium_actuator_fault", any(r[3].startswith("actuator_fault") for r in shown), f"{shown}")
        colour = first.find_element(By.CSS_SELECTOR, f'tr[data-alarm-id="{alarm_id}"] td.prio').value_of_css_property(
            "background-color")
        c.check("priority_colour", colour in ("rgba(213, 0, 0, 1)", "rgb(213, 0, 0)"), colour)
        first.find_element(By.CSS_SELECTOR, f'tr[data-alarm-id="{alarm_id}"] button.ack').click()
        cp.wait_for("the ack's answer",
                    lambda: f"acknowledged {alarm_id}" in first.find_element(By.ID, "action-status").text, 20)

        def shown_acknowledged(d):
            return any(r[0] == alarm_id and r[2] == "acknowledged" for r in rows(d)) or \
                not any(r[0] == alarm_id for r in rows(d))  # or cleared since

        cp.wait_for("the row acknowledged in the first browser", lambda: shown_acknowledged(first), 10)
        cp.wait_for("the row acknowledged in the second browser", lambda: shown_acknowledged(second), 10)
        points = cp.wait_for("plot points", lambda: first.execute_script("return window.ptsurgConsole.points") > 100, 20)
        c.check("points", points, "no plot points")
        # The θ-against-r plot holds the run's rows: dygraphs' own view of its data.
        cp.wait_for("rows in the θ plot", lambda: first.execute_script("return window.ptsurgConsole.trackRows()") > 50, 10)
        theta1 = first.execute_script("return window.ptsurgConsole.lastTheta1()")
        c.check("plot_theta", isinstance(theta1, (int, float)) and 0.0 < theta1 < 2.0, f"last θ1 {theta1!r}")
        c.check("second_points", second.execute_script("return window.ptsurgConsole.points") > 100, "second browser: no points")
        first.save_screenshot(os.path.join(out_dir, "console.png"))

        rc = run.wait(timeout=120)
        c.check("run", rc == 0, open(os.path.join(work, "run.log")).read()[-2000:])
        journal = os.path.join(work, "run", "logs", "alarms.sqlite")
        h = subprocess.run([ptsurg, "alarms", "--journal", journal, "--json"], capture_output=True, text=True, timeout=30)
        entries = json.loads(h.stdout)["entries"] if h.returncode == 0 else []
        acks = [e for e in entries if e["alarm_id"] == alarm_id and e.get("to_state") == "acknowledged"]
        c.check("journal_ack", any(e["operator"] == OPERATOR for e in acks),
                f"no acknowledgement of {alarm_id} by {OPERATOR} in the journal: {h.stderr} "
                f"{[e for e in entries if e['alarm_id'] == alarm_id]}")
    except Exception:
        if drivers:
            drivers[0].save_screenshot(os.path.join(out_dir, "console_failure.png"))
        raise
    finally:
        for d in drivers:
            try:
                d.quit()
            except Exception:  # noqa: BLE001 - a browser that died is gone anyway
                pass
        cp.stop_all()
        if c.failures:
            for name in ("console.log", "run.log"):
                p = os.path.join(work, name)
                if os.path.exists(p):
                    print(f"--- {name}\n" + open(p).read()[-3000:], file=sys.stderr)
        shutil.rmtree(work, ignore_errors=True)
    return c.exit("ptsurg console in a browser")


if __name__ == "__main__":
    sys.exit(main())
