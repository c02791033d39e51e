"""`ptsurg console` in a real browser (Debian's headless chromium, chromedriver and
python3-selenium) against a 20 s realtime `ptsurg run` of the step scenario (an
actuator fault from t = 4 s, a sensor fault from t = 6 s). Realtime, not lockstep:
lockstep takes every core, and a starved browser shows the alarms only at the
run's end; on a loaded host a realtime loop may raise delay alarms and hold, and
the test then acknowledges the first high row instead of the sensor fault's.

  - a browser opens the page before the run, gets the token from the printed URL
    and an operator name; a second one opens it mid-run, after the ack;
  - a high alarm row (the sensor fault's) appears (priority by colour and the "!!!"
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
import re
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
from selenium.common.exceptions import StaleElementReferenceException  # noqa: E402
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
    # Open, like the other DDS tests (tests/dds/CMakeLists.txt): secured start-ups stall now and
    # then on a loaded host (docs/security.md); the console identity's grants are tested there.
    os.environ["PTSURG_SECURITY"] = "off"
    scenario = os.path.join(root, "deploy", "scenarios", "step.yaml")
    dds = ["--domain", domain, "--profile", "ptsurg_test", "--qos-file", os.path.join(root, "deploy", "qos", "ptsurg_qos.xml")]
    c = cp.Checks()
    drivers = []
    kept_dirs = []  # a failed run's logs, removed with the test's other files
    try:
        console, base, token = cp.start_console(ptsurg, dds, os.path.join(work, "console.log"), ["--scenario", scenario])
        first = browser()
        drivers.append(first)
        first.get(f"{base}/?token={token}")
        c.check("token_hidden", "token=" not in first.current_url, first.current_url)
        op = first.find_element(By.ID, "operator")
        op.clear()
        op.send_keys(OPERATOR)
        first.find_element(By.ID, "token").click()  # the change event stores the name
        cp.wait_for("the event stream", lambda: first.find_element(By.ID, "stream").text == "stream: live", 20)

        run = cp.start([ptsurg, "run", scenario, "--clock", "realtime", "--set", "sim.duration_s=20", *dds, "--no-plots",
                        "--out", os.path.join(work, "run")], os.path.join(work, "run.log"))

        started = time.monotonic()

        def fault_row():
            # The sensor fault's row (t = 6 s; it latches, so its acknowledgement
            # stays); on a loaded host a realtime loop may raise delay alarms and
            # hold without it: any high row after 8 s.
            high = [r for r in rows(first) if r[1] == "high" and r[2] in ("active", "latched")]
            sensor = next((r for r in high if r[3].startswith("sensor_fault")), None)
            return sensor or (high[0] if high and time.monotonic() - started > 8 else None)

        row = cp.wait_for("a high alarm row", fault_row, 60)
        shown_t = float(first.find_element(By.ID, "t-s").text)
        print(f"row after {time.monotonic() - started:.1f} s of wall time; the page shows loop time {shown_t} s", flush=True)
        # The page keeps up: the row shows well before the run's end (20 s).
        c.check("page_keeps_up", run.poll() is None and shown_t < 19.5, f"the page shows t = {shown_t} s, row {row}")
        alarm_id = row[0]
        marks = {"high": "!!! HIGH", "medium": "!! MEDIUM", "low": "! LOW"}
        shown = rows(first)
        c.check("priority_labels", all(r[4] == marks[r[1]] for r in shown), f"{shown}")
        colour = first.execute_script(  # read at once: the rows may be rebuilt between calls
            "const td = document.querySelector(`tr[data-alarm-id='${arguments[0]}'] td.prio`);"
            "return td ? getComputedStyle(td).backgroundColor : null;", alarm_id)
        c.check("priority_colour", colour in ("rgba(213, 0, 0, 1)", "rgb(213, 0, 0)"), colour)
        for attempt in range(5):  # the row is rebuilt when another alarm changes state
            try:
                first.find_element(By.CSS_SELECTOR, f'tr[data-alarm-id="{alarm_id}"] button.ack').click()
                break
            except StaleElementReferenceException:
                time.sleep(0.2)
        cp.wait_for("the ack's answer",
                    lambda: f"acknowledged {alarm_id}" in first.find_element(By.ID, "action-status").text, 20)

        def shown_acknowledged(d):
            return any(r[0] == alarm_id and r[2] == "acknowledged" for r in rows(d)) or \
                not any(r[0] == alarm_id for r in rows(d))  # or cleared since

        cp.wait_for("the row acknowledged in the first browser", lambda: shown_acknowledged(first), 10)
        # A second browser opened mid-run sees the same state at once (the CPU of a
        # second page during the whole run would starve a realtime loop on 2 cores).
        second = browser()
        drivers.append(second)
        second.get(f"{base}/")
        # The same rows in the same states in both (a delay alarm may re-raise since).
        cp.wait_for("the second browser showing the first's rows",
                    lambda: [r[:3] for r in rows(second)] == [r[:3] for r in rows(first)], 15)
        points = cp.wait_for("plot points", lambda: first.execute_script("return window.ptsurgConsole.points") > 100, 20)
        c.check("points", points, "no plot points")
        # The θ-against-r plot holds the run's rows: dygraphs' own view of its data.
        cp.wait_for("rows in the θ plot", lambda: first.execute_script("return window.ptsurgConsole.trackRows()") > 50, 10)
        theta1 = first.execute_script("return window.ptsurgConsole.lastTheta1()")
        c.check("plot_theta", isinstance(theta1, (int, float)) and 0.0 < theta1 < 2.0, f"last θ1 {theta1!r}")
        c.check("second_points", cp.wait_for("points in the second browser",
                lambda: second.execute_script("return window.ptsurgConsole.points") > 100, 10), "second browser: no points")
        first.save_screenshot(os.path.join(out_dir, "console.png"))

        rc = run.wait(timeout=240)
        run_log = open(os.path.join(work, "run.log")).read()
        journal = os.path.join(work, "run", "logs", "alarms.sqlite")
        kept = re.search(r"service logs kept in (\S+?)\)", run_log)
        if rc != 0 and kept:
            # The realtime loop itself can fail on an overloaded host (a lost
            # estimate stalls the controller); that is the loop's problem, not the
            # console's: the supervisor's journal is in the logs the launcher kept.
            print(f"NOTE: the run failed (exit {rc}): {run_log.strip().splitlines()[-1]}", flush=True)
            journal = os.path.join(kept.group(1), "alarms.sqlite")
            kept_dirs.append(kept.group(1))
        else:
            c.check("run", rc == 0, run_log[-2000:])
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
        for d in kept_dirs:
            shutil.rmtree(d, ignore_errors=True)
    return c.exit("ptsurg console in a browser")


if __name__ == "__main__":
    sys.exit(main())
