"""Helpers of the console tests: start `ptsurg console` and other processes, and
make sure every process a test started is gone when it ends."""

import json
import os
import re
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.request

_started = []


def start(args, log_path):
    """Starts a process in its own process group, output to log_path."""
    log = open(log_path, "wb")
    p = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    _started.append(p)
    return p


def stop(p, grace_s=5.0):
    """SIGTERM to the process group, SIGKILL after grace_s."""
    if p.poll() is not None:
        return p.returncode
    try:
        os.killpg(p.pid, signal.SIGTERM)
    except ProcessLookupError:
        return p.wait()
    try:
        return p.wait(timeout=grace_s)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        return p.wait()


def stop_all():
    for p in reversed(_started):
        stop(p)


def start_console(ptsurg, dds_args, log_path, extra=()):
    """Starts `ptsurg console` on a free loopback port; returns (process, base URL, token)."""
    p = start([ptsurg, "console", "--listen", "127.0.0.1:0", *dds_args, *extra], log_path)
    until = time.monotonic() + 20
    while time.monotonic() < until:
        text = open(log_path, encoding="utf-8", errors="replace").read()
        m = re.search(r"open (http://127\.0\.0\.1:\d+)/\?token=([0-9a-f]+)", text)
        if m:
            return p, m.group(1), m.group(2)
        if p.poll() is not None:
            raise RuntimeError(f"ptsurg console exited {p.returncode}: {text}")
        time.sleep(0.05)
    raise RuntimeError(f"ptsurg console printed no URL within 20 s: {open(log_path).read()}")


def http(method, url, body=None, headers=None, timeout=15):
    """(status, parsed JSON or text) of one request; HTTP errors are answers too."""
    data = json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(url, data=data, method=method, headers=headers or {})
    if data is not None:
        req.add_header("Content-Type", "application/json")
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            status, raw, ctype = r.status, r.read(), r.headers.get("Content-Type", "")
    except urllib.error.HTTPError as e:
        status, raw, ctype = e.code, e.read(), e.headers.get("Content-Type", "")
    text = raw.decode("utf-8", errors="replace")
    return status, (json.loads(text) if "json" in ctype else text)


def wait_for(what, predicate, timeout_s):
    until = time.monotonic() + timeout_s
    while time.monotonic() < until:
        v = predicate()
        if v:
            return v
        time.sleep(0.1)
    raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")


class Checks:
    def __init__(self):
        self.failures = 0

    def check(self, name, ok, detail=""):
        if not ok:
            self.failures += 1
            print(f"FAIL [{name}]: {detail}", file=sys.stderr, flush=True)
        return ok

    def exit(self, what):
        if self.failures:
            print(f"{self.failures} check(s) failed", file=sys.stderr)
            return 1
        print(f"{what}: all checks passed")
        return 0
