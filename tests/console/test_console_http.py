"""`ptsurg console` over HTTP (no browser): what it serves, and that an action
without the credential, from a wrong Origin, or against a stopped supervisor is
refused with a clear message and changes nothing.

  - bad options: a non-loopback --listen without --insecure, a malformed --listen,
    a missing --web-dir, a missing dygraphs directory: exit 2 naming the thing;
  - the page, Debian's dygraph.min.js and /api/state are served without a token;
  - no supervisor: an action with the right credential is refused (503);
  - a live supervisor whose journal is corrupt raises a high journal alarm: an ack
    with no token, a wrong token, no Origin or a foreign Origin is refused (401/403)
    and the alarm stays active; the same ack with the token and this console's
    Origin acknowledges it (the supervisor's Alarm sample says so); a RESUME of a
    plant that is not held is refused with the supervisor's reason (409); the
    event stream starts with the state;
  - the supervisor stopped: the ack is refused (503) naming the domain.

Usage: test_console_http.py <ptsurg> <repo-root> <domain> <work-dir>
Run inside /work/tools/isolated (it starts DDS participants).
"""

import os
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import console_proc as cp  # noqa: E402


def main():
    ptsurg, root, domain = sys.argv[1], sys.argv[2], sys.argv[3]
    work = tempfile.mkdtemp(prefix="console_http_")
    # Open, like the other DDS tests (tests/dds/CMakeLists.txt): secured start-ups stall now and
    # then on a loaded host (docs/security.md); the console identity's grants are tested there.
    os.environ["PTSURG_SECURITY"] = "off"
    supervisor_bin = os.path.join(os.path.dirname(ptsurg), "..", "services", "bin", "ptsurg-supervisor")
    scenario = os.path.join(root, "deploy", "scenarios", "step.yaml")
    dds = ["--domain", domain, "--profile", "ptsurg_test", "--qos-file", os.path.join(root, "deploy", "qos", "ptsurg_qos.xml")]
    c = cp.Checks()
    try:
        # --- bad options ------------------------------------------------------
        for name, args, needle in [
            ("non_loopback", ["--listen", "0.0.0.0:8080"], "--insecure"),
            ("malformed_listen", ["--listen", "localhost"], "expected HOST:PORT"),
            ("bad_port", ["--listen", "127.0.0.1:99999"], "not in [0, 65535]"),
            ("no_web_dir", ["--web-dir", os.path.join(work, "nope")], "no index.html in"),
            ("no_dygraphs", ["--dygraphs-dir", work], "no dygraph.min.js"),
        ]:
            r = subprocess.run([ptsurg, "console", *args, *dds], capture_output=True, text=True, timeout=30)
            c.check(name, r.returncode == 2 and needle in r.stderr, f"exit {r.returncode}, stderr {r.stderr!r}")

        console, base, token = cp.start_console(ptsurg, dds, os.path.join(work, "console.log"),
                                                ["--scenario", scenario, "--timeout-s", "10"])
        good = {"X-Ptsurg-Token": token, "Origin": base}

        # --- what is served without a token -----------------------------------
        status, page = cp.http("GET", base + "/")
        c.check("page", status == 200 and "ptsurg console" in page and "/dygraphs/dygraph.min.js" in page, f"{status}")
        with urllib.request.urlopen(base + "/dygraphs/dygraph.min.js", timeout=10) as r:
            js = r.read()
        with open("/usr/share/javascript/dygraphs/dygraph.min.js", "rb") as f:
            c.check("dygraphs", js == f.read(), "dygraph.min.js served is not Debian's")
        status, st = cp.http("GET", base + "/api/state")
        c.check("state", status == 200 and st["supervisor"] == "not connected" and st["alarms"] == []
                and st["limits"]["actuator_threshold_nm"] == 0.004, f"{status} {st}")

        # --- no supervisor ------------------------------------------------------
        status, ans = cp.http("POST", base + "/api/ack", {"id": "00000001", "operator": "http-test"}, good)
        c.check("no_supervisor", status == 503 and f"no supervisor on domain {domain}" in ans["error"], f"{status} {ans}")

        # --- a supervisor with a high journal alarm ----------------------------
        corrupt = os.path.join(work, "corrupt.sqlite")
        with open(corrupt, "w") as f:
            f.write("torn write\n")
        sup = cp.start([supervisor_bin, "--config", scenario, *dds, "--journal", corrupt, "--startup-timeout-s", "120"],
                       os.path.join(work, "supervisor.log"))

        def journal_alarm():
            s = cp.http("GET", base + "/api/state")[1]
            if s["supervisor"] != "connected":
                return None
            return next((a for a in s["alarms"] if a["priority"] == "high" and "journal" in a["code_name"]), None)

        alarm = cp.wait_for("the supervisor's journal alarm on the page's state", journal_alarm, 30)
        c.check("alarm_active", alarm["state"] == "active", f"{alarm}")
        ack = {"id": alarm["id"], "operator": "http-test"}
        refusals = [
            ("no_token", {"Origin": base}, 401, "no operator token"),
            ("wrong_token", {"X-Ptsurg-Token": "0" * len(token), "Origin": base}, 401, "wrong operator token"),
            ("no_origin", {"X-Ptsurg-Token": token}, 403, "no Origin header"),
            ("foreign_origin", {"X-Ptsurg-Token": token, "Origin": "http://evil.example"}, 403,
             "Origin 'http://evil.example' is not this console"),
        ]
        for name, headers, code, needle in refusals:
            status, ans = cp.http("POST", base + "/api/ack", ack, headers)
            c.check(name, status == code and ans["ok"] is False and needle in ans["error"], f"{status} {ans}")
        status, ans = cp.http("POST", base + "/api/ack", {"id": alarm["id"]}, good)
        c.check("no_operator", status == 400 and "no operator" in ans["error"], f"{status} {ans}")
        status, ans = cp.http("POST", base + "/api/ack", {"id": "zz", "operator": "http-test"}, good)
        c.check("bad_id", status == 400 and "8 hex digits" in ans["error"], f"{status} {ans}")
        status, ans = cp.http("POST", base + "/api/ack", {"id": "0badf00d", "operator": "http-test"}, good)
        c.check("unknown_id", status == 404 and "0badf00d is not open" in ans["error"], f"{status} {ans}")
        time.sleep(1.0)  # a refused request that had reached the supervisor would show by now
        after = journal_alarm()
        c.check("refused_changed_nothing", after is not None and after["state"] == "active", f"{after}")

        status, ans = cp.http("POST", base + "/api/ack", ack, good)
        c.check("ack", status == 200 and ans["ok"] and f"acknowledged {alarm['id']}" in ans["message"], f"{status} {ans}")
        after = journal_alarm()
        c.check("acknowledged", after is not None and after["state"] == "acknowledged", f"{after}")

        status, ans = cp.http("POST", base + "/api/resume", {"operator": "http-test"}, good)
        c.check("resume_refused", status == 409 and "RESUME refused: the plant is not held" in ans["error"], f"{status} {ans}")

        with urllib.request.urlopen(base + "/api/events", timeout=10) as r:
            head = b""
            while b"\n\n" not in head.split(b"retry: 1000\n\n", 1)[-1]:
                head += r.read1(65536)
        c.check("events", b"event: state\ndata: {" in head, f"{head[:200]!r}")

        # --- the supervisor stopped ------------------------------------------------
        cp.stop(sup)
        cp.wait_for("the page to see the supervisor gone",
                    lambda: cp.http("GET", base + "/api/state")[1]["supervisor"] == "not connected", 20)
        status, ans = cp.http("POST", base + "/api/pause-audio", {"operator": "http-test"}, good)
        c.check("stopped_supervisor", status == 503 and f"no supervisor on domain {domain}" in ans["error"], f"{status} {ans}")

        rc = cp.stop(console)
        c.check("console_exit", rc == 0, f"ptsurg console exited {rc} on SIGTERM")
        log = open(os.path.join(work, "console.log")).read()
        c.check("journal_of_refusals", "ack refused (401" in log and "ack by 'http-test'" in log, log[-2000:])
    finally:
        cp.stop_all()
        if c.failures:
            for name in ("console.log", "supervisor.log"):
                p = os.path.join(work, name)
                if os.path.exists(p):
                    print(f"--- {name}\n" + open(p).read()[-3000:], file=sys.stderr)
        shutil.rmtree(work, ignore_errors=True)
    return c.exit("ptsurg console over HTTP")


if __name__ == "__main__":
    sys.exit(main())
