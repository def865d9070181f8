#!/usr/bin/env python3
"""Load one HTML page in headless Chromium and report what a reader would see.

    check_page.py PAGE.html --screenshot OUT.png [--chromium PATH] [--in-place]
                  [--ready-timeout S]

Speaks the Chrome DevTools Protocol over --remote-debugging-pipe (fd 3: our
commands, fd 4: the browser's replies and events, each message JSON ended by
a NUL byte), so only the standard library is needed. The page is copied alone
into an empty temporary directory first (unless --in-place), so a reference
to a sibling file fails as it would for a reader who got only the page, and
every host name resolves to nothing, so the page sees no network.

Prints one JSON object on stdout: console, exceptions, requests, images,
webgl, title, settle, timings. Exits 0 when the page was loaded and measured
(whatever it contained), 2 when the browser could not do that; judging the
page is the caller's job (tests/common/browser.rs).
"""

import argparse
import base64
import fcntl
import json
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TOTAL_TIMEOUT_S = 90.0  # a hung browser fails within this
QUIET_S = 0.5  # no events for this long after load: the page has settled
VIEWPORT = (1280, 800)
MAX_SCREENSHOT_HEIGHT = 16384  # a runaway page still gives a bounded PNG
LOCAL_SCHEMES = ("file:", "data:", "blob:", "about:")

# SwiftShader (bundled with Debian's chromium) gives headless WebGL 2 without
# a GPU or display. Chromium 156 falls back to it without these flags too,
# but logs a deprecation warning; with them WebGL is asked for, not a fallback.
GL_FLAGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"]


EXEC_ON_FDS = (
    "import os, sys; r, w = int(sys.argv[1]), int(sys.argv[2]); "
    "os.dup2(r, 3); os.dup2(w, 4); os.close(r); os.close(w); "
    "os.execv(sys.argv[3], sys.argv[3:])"
)


class Failure(Exception):
    """The browser could not load or measure the page."""


class Browser:
    def __init__(self, chromium, profile, log_path, deadline):
        self.deadline = deadline
        self.buf = b""
        self.next_id = 0
        self.events = []  # (method, params, sessionId), in arrival order
        self.last_event = time.monotonic()
        cmd_r, self.cmd_w = os.pipe()
        self.resp_r, resp_w = os.pipe()
        # The child's ends above 9, so that moving them onto 3 and 4 never
        # overwrites one with the other.
        cmd_r, resp_w = (high_fd(fd) for fd in (cmd_r, resp_w))
        flags = [
            "--headless=new",
            "--no-sandbox",  # CI runs as root, where the sandbox refuses to start
            f"--user-data-dir={profile}",
            "--remote-debugging-pipe",
            "--host-resolver-rules=MAP * ~NOTFOUND",
            "--no-proxy-server",
            "--no-first-run",
            "--no-default-browser-check",
            "--disable-extensions",
            "--disable-component-update",
            "--disable-background-networking",
            "--disable-sync",
            "--disable-default-apps",
            "--disable-dev-shm-usage",  # containers' /dev/shm is often 64 MB
            "--mute-audio",
            "--hide-scrollbars",
            f"--window-size={VIEWPORT[0]},{VIEWPORT[1]}",
            *GL_FLAGS,
            "about:blank",
        ]
        self.log = open(log_path, "wb")
        # A small python puts the pipe ends on fds 3 and 4, then execs
        # chromium in its own process group (killed as a whole at the end).
        self.proc = subprocess.Popen(
            [sys.executable, "-c", EXEC_ON_FDS, str(cmd_r), str(resp_w), chromium, *flags],
            stdin=subprocess.DEVNULL,
            stdout=self.log,
            stderr=subprocess.STDOUT,
            pass_fds=(cmd_r, resp_w),
            start_new_session=True,
        )
        os.close(cmd_r)
        os.close(resp_w)

    def kill(self):
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass
        for fd in (self.cmd_w, self.resp_r):
            try:
                os.close(fd)
            except OSError:
                pass
        self.log.close()

    def _read_one(self, until):
        """One message, or None if none came before `until`."""
        while b"\0" not in self.buf:
            left = min(until, self.deadline) - time.monotonic()
            if left <= 0:
                if time.monotonic() >= self.deadline:
                    raise Failure(f"the browser did not finish within {TOTAL_TIMEOUT_S:.0f} s")
                return None
            ready, _, _ = select.select([self.resp_r], [], [], left)
            if not ready:
                continue
            chunk = os.read(self.resp_r, 1 << 20)
            if not chunk:
                raise Failure(f"the browser closed the pipe (exit status {self.proc.poll()})")
            self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def _dispatch(self, msg):
        if "method" in msg:
            self.events.append((msg["method"], msg.get("params", {}), msg.get("sessionId")))
            self.last_event = time.monotonic()
        return msg

    def send(self, method, params=None, session=None, timeout=30.0):
        self.next_id += 1
        mid = self.next_id
        msg = {"id": mid, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        data = json.dumps(msg).encode() + b"\0"
        while data:
            _, writable, _ = select.select([], [self.cmd_w], [], max(0.0, self.deadline - time.monotonic()))
            if not writable:
                raise Failure(f"the browser stopped reading commands ({method})")
            data = data[os.write(self.cmd_w, data):]
        until = time.monotonic() + timeout
        while True:
            reply = self._read_one(until)
            if reply is None:
                raise Failure(f"no reply to {method} within {timeout:.0f} s")
            self._dispatch(reply)
            if reply.get("id") == mid:
                if "error" in reply:
                    raise Failure(f"{method}: {reply['error']}")
                return reply.get("result", {})

    def pump(self, seconds):
        """Collect events for up to `seconds`."""
        until = time.monotonic() + seconds
        while time.monotonic() < until:
            msg = self._read_one(until)
            if msg is None:
                return
            self._dispatch(msg)

    def wait_event(self, method, session, timeout, since=0):
        start = since
        until = time.monotonic() + timeout
        while True:
            for ev in self.events[start:]:
                if ev[0] == method and ev[2] == session:
                    return ev[1]
            start = len(self.events)
            msg = self._read_one(until)
            if msg is None:
                raise Failure(f"no {method} within {timeout:.0f} s")
            self._dispatch(msg)

    def evaluate(self, session, expression, timeout=30.0):
        r = self.send(
            "Runtime.evaluate",
            {"expression": expression, "returnByValue": True, "awaitPromise": True},
            session,
            timeout,
        )
        if "exceptionDetails" in r:
            raise Failure(f"evaluating a probe failed: {r['exceptionDetails']}")
        return r["result"].get("value")


def high_fd(fd):
    high = fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10)
    os.close(fd)
    return high


def remote_text(args):
    parts = []
    for a in args:
        if "value" in a:
            v = a["value"]
            parts.append(v if isinstance(v, str) else json.dumps(v))
        else:
            parts.append(a.get("description") or a.get("type", "?"))
    return " ".join(parts)


def exception_text(d):
    e = d.get("exception") or {}
    text = e.get("description") or d.get("text", "")
    return f"{text} ({d.get('url', '')}:{d.get('lineNumber', 0) + 1})"


# Every <img> and SVG <image>: an incomplete <img> (a lazy one made eager)
# gets a few seconds to decode, an SVG <image> (no natural size of its own)
# is decoded through an Image() of its href.
IMAGES_JS = """
(async () => {
  const settle = (p) => Promise.race([p.catch(() => {}), new Promise(r => setTimeout(r, 5000))]);
  const out = [];
  for (const img of document.querySelectorAll('img')) {
    if (img.loading === 'lazy') img.loading = 'eager';  // below the fold is still part of the page
    if (!img.complete) await settle(img.decode());
    const src = img.currentSrc || img.getAttribute('src') || '';
    out.push({kind: 'img', src: src.slice(0, 80), complete: img.complete,
              naturalWidth: img.naturalWidth, naturalHeight: img.naturalHeight});
  }
  for (const el of document.querySelectorAll('image')) {
    if (!(el instanceof SVGImageElement)) continue;
    const href = el.href.animVal || el.href.baseVal || '';
    const probe = new Image();
    probe.src = href;
    await settle(probe.decode());
    out.push({kind: 'svg image', src: href.slice(0, 80), complete: probe.complete,
              naturalWidth: probe.naturalWidth, naturalHeight: probe.naturalHeight});
  }
  return out;
})()
"""

WEBGL_JS = """
(() => {
  const c = document.createElement('canvas');
  for (const kind of ['webgl2', 'webgl']) {
    const gl = c.getContext(kind);
    if (!gl) continue;
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    return {available: true, context: kind,
            renderer: gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER),
            version: gl.getParameter(gl.VERSION)};
  }
  return {available: false};
})()
"""

# Two animation frames: what the page drew last is on screen.
FRAMES_JS = "new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(true))))"


def check(page, screenshot, chromium, in_place, work, ready_timeout=30.0):
    t0 = time.monotonic()
    timings = {}
    if in_place:
        target = page
    else:
        isolated = work / "page"
        isolated.mkdir()
        target = isolated / page.name
        shutil.copyfile(page, target)
    url = target.resolve().as_uri()
    browser = Browser(chromium, work / "profile", work / "chromium.log", t0 + TOTAL_TIMEOUT_S)
    try:
        try:
            browser.send("Browser.getVersion", timeout=60.0)
        except Failure as e:
            raise Failure(f"{e}; chromium's output:\n{tail(work / 'chromium.log')}")
        timings["browser_start_s"] = time.monotonic() - t0
        target_id = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = browser.send("Target.attachToTarget", {"targetId": target_id, "flatten": True})["sessionId"]
        for domain in ("Runtime", "Log", "Network", "Page"):
            browser.send(f"{domain}.enable", session=session)
        browser.send(
            "Emulation.setDeviceMetricsOverride",
            {"width": VIEWPORT[0], "height": VIEWPORT[1], "deviceScaleFactor": 1, "mobile": False},
            session,
        )
        first = len(browser.events)
        t_nav = time.monotonic()
        nav = browser.send("Page.navigate", {"url": url}, session)
        if nav.get("errorText"):
            raise Failure(f"navigating to {url}: {nav['errorText']}")
        browser.wait_event("Page.loadEventFired", session, 60.0, first)
        timings["load_s"] = time.monotonic() - t_nav

        # Settle: window.cablespaceReady === true when the page declares it
        # (any value other than undefined), else a quiet period after load.
        ready_until = time.monotonic() + ready_timeout
        settle = "timeout"
        while time.monotonic() < ready_until:
            state = browser.evaluate(session, "typeof window.cablespaceReady === 'undefined' ? 'absent' : window.cablespaceReady === true")
            if state is True:
                settle = "cablespaceReady"
                break
            if state == "absent" and time.monotonic() - browser.last_event >= QUIET_S:
                settle = "quiet"
                break
            browser.pump(0.1)
        browser.evaluate(session, FRAMES_JS)
        timings["settle_s"] = time.monotonic() - t_nav - timings["load_s"]

        browser.pump(0.05)
        # The page's events end here: the probes' own messages and loads (an
        # SVG image's href fetched again) must not count against it.
        page_events = browser.events[first:]
        title = browser.evaluate(session, "document.title")
        images = browser.evaluate(session, IMAGES_JS, timeout=60.0)

        metrics = browser.send("Page.getLayoutMetrics", session=session)
        size = metrics.get("cssContentSize") or metrics["contentSize"]
        width = max(1, int(round(size["width"])))
        height = max(1, min(MAX_SCREENSHOT_HEIGHT, int(round(size["height"]))))
        shot = browser.send(
            "Page.captureScreenshot",
            {"format": "png", "captureBeyondViewport": True,
             "clip": {"x": 0, "y": 0, "width": width, "height": height, "scale": 1}},
            session,
            timeout=60.0,
        )
        Path(screenshot).write_bytes(base64.b64decode(shot["data"]))
        webgl = browser.evaluate(session, WEBGL_JS)
        timings["total_s"] = time.monotonic() - t0
    finally:
        browser.kill()

    console, warnings, exceptions, outside, failed = [], [], [], [], []
    urls = {}
    for method, p, sess in page_events:
        if sess != session:
            continue
        if method == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            console.append({"source": f"console.{p['type']}", "text": remote_text(p.get("args", []))})
        elif method == "Runtime.consoleAPICalled" and p.get("type") == "warning":
            warnings.append(f"console.warn: {remote_text(p.get('args', []))}")
        elif method == "Log.entryAdded" and p["entry"].get("level") == "error":
            e = p["entry"]
            console.append({"source": f"log.{e.get('source', '')}", "text": e.get("text", ""), "url": e.get("url", "")})
        elif method == "Log.entryAdded" and p["entry"].get("level") == "warning":
            warnings.append(f"log.{p['entry'].get('source', '')}: {p['entry'].get('text', '')}")
        elif method == "Runtime.exceptionThrown":
            exceptions.append(exception_text(p["exceptionDetails"]))
        elif method == "Network.requestWillBeSent":
            u = p["request"]["url"]
            urls[p["requestId"]] = u
            if not u.startswith(LOCAL_SCHEMES):
                outside.append(u)
        elif method == "Network.loadingFailed":
            failed.append({"url": urls.get(p["requestId"], "?")[:200], "error": p.get("errorText", ""),
                           "blocked": p.get("blockedReason", "")})
    return {
        "url": url,
        "title": title,
        "settle": settle,
        "console": console,
        "warnings": warnings,  # informational
        "exceptions": exceptions,
        "requests": {"outside": outside, "failed": failed},
        "images": images,
        "webgl": webgl,
        "screenshot": {"path": str(screenshot), "width": width, "height": height},
        "timings": {k: round(v, 3) for k, v in timings.items()},
    }


def tail(path, n=30):
    try:
        return "\n".join(Path(path).read_text(errors="replace").splitlines()[-n:])
    except OSError:
        return "(no output)"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("page", type=Path)
    ap.add_argument("--screenshot", type=Path, required=True)
    ap.add_argument("--chromium", default=os.environ.get("CABLESPACE_CHROMIUM", "/usr/lib/chromium/chromium"))
    ap.add_argument("--in-place", action="store_true", help="open the page where it is, not a lone copy")
    ap.add_argument("--ready-timeout", type=float, default=30.0,
                    help="seconds after the load event for window.cablespaceReady (or the quiet period)")
    a = ap.parse_args()
    if not a.page.is_file():
        print(f"check_page: no page at {a.page}", file=sys.stderr)
        return 2
    if not (os.path.isfile(a.chromium) and os.access(a.chromium, os.X_OK)):
        print(f"check_page: no chromium at {a.chromium} (scripts/test.sh installs Debian's chromium as root; "
              "or set CABLESPACE_CHROMIUM)", file=sys.stderr)
        return 2
    # A SIGTERM (the caller's timeout) still runs the finally that kills the browser.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(3))
    with tempfile.TemporaryDirectory(prefix="cablespace-browser-") as work:
        try:
            report = check(a.page, a.screenshot, a.chromium, a.in_place, Path(work), a.ready_timeout)
        except Failure as e:
            print(f"check_page: {e}", file=sys.stderr)
            return 2
    json.dump(report, sys.stdout, indent=1)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
