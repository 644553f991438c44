"""Opens a report page in headless Chromium and waits for what the checks read.

Usage: report_browser.py PAGE.html [--screenshot SHOT.png --size WIDTHxHEIGHT] [--timeout S]

Prints the page's body[data-report-check] once the page has set it (its own check has
seen every image load and every video's first frame decoded). With --screenshot it then
waits for two painted frames and saves a PNG of the window. Nothing here waits a fixed
time: Chromium is driven over the DevTools protocol on a pipe (--remote-debugging-pipe,
messages ended by a NUL byte), and each step waits for the browser's answer. --timeout
only bounds a page that never finishes (default 120 s); exit 1 then, or on any error.
"""
import argparse
import base64
import fcntl
import json
import os
import pathlib
import select
import shutil
import subprocess
import sys
import tempfile
import time

# Resolves when the page's check has run and every video can show its current frame
# (readyState >= HAVE_CURRENT_DATA), then after two animation frames, so that a
# screenshot taken next shows what the DOM says is there.
READY = """
new Promise(resolve => {
  const settled = () => document.body && document.body.dataset.reportCheck &&
      document.body.dataset.reportCheck !== 'pending' &&
      Array.from(document.querySelectorAll('video')).every(v => v.readyState >= 2 || v.error);
  const paint = () => requestAnimationFrame(() => requestAnimationFrame(
      () => resolve(document.body.dataset.reportCheck)));
  if (settled()) { paint(); return; }
  const watcher = new MutationObserver(() => { if (settled()) { watcher.disconnect(); paint(); } });
  watcher.observe(document.documentElement, {attributes: true, subtree: true});
  for (const v of document.querySelectorAll('video'))
    for (const e of ['loadeddata', 'error'])
      v.addEventListener(e, () => { if (settled()) { watcher.disconnect(); paint(); } });
})
"""


class DevTools:
    """The DevTools protocol over Chromium's debugging pipe (fd 3 in, fd 4 out)."""

    def __init__(self, chromium_args, deadline):
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()
        # The child sees the two pipe ends as its fds 3 and 4. Both are first copied above
        # fd 10 so that neither dup2 overwrites the other's source; the copies and every
        # other descriptor of this process close on exec (Python opens them close-on-exec).
        def child_fds():
            read_end = fcntl.fcntl(to_browser_r, fcntl.F_DUPFD_CLOEXEC, 10)
            write_end = fcntl.fcntl(from_browser_w, fcntl.F_DUPFD_CLOEXEC, 10)
            os.dup2(read_end, 3, inheritable=True)
            os.dup2(write_end, 4, inheritable=True)
        self._process = subprocess.Popen(chromium_args, close_fds=False, preexec_fn=child_fds,
                                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                         stderr=subprocess.DEVNULL)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._deadline = deadline
        self._buffer = b""
        self._next_id = 0
        self._events = []

    def call(self, method, session=None, **params):
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params}
        if session:
            message["sessionId"] = session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        while True:
            reply = self._read_message()
            if "method" in reply:
                self._events.append(reply["method"])
            elif reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error'].get('message')}")
                return reply.get("result", {})

    def wait_event(self, method):
        """Returns once the browser has sent the event `method` (since the start)."""
        while method not in self._events:
            reply = self._read_message()
            if "method" in reply:
                self._events.append(reply["method"])

    def _read_message(self):
        while b"\0" not in self._buffer:
            left = self._deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("the page did not finish loading in time")
            ready, _, _ = select.select([self._from_browser], [], [], left)
            if ready:
                chunk = os.read(self._from_browser, 1 << 20)
                if not chunk:
                    raise RuntimeError("Chromium closed the debugging pipe")
                self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def close(self):
        try:
            os.write(self._to_browser, json.dumps({"id": 0, "method": "Browser.close"}).encode() + b"\0")
        except OSError:
            pass
        try:
            self._process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self._process.kill()
            self._process.wait()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("page")
    parser.add_argument("--screenshot")
    parser.add_argument("--size", default="1200x1800")
    parser.add_argument("--timeout", type=float, default=120.0)
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.split("x"))
    url = pathlib.Path(args.page).resolve().as_uri()
    profile = tempfile.mkdtemp(prefix="polydem-chromium-")
    chromium = shutil.which("chromium") or "/usr/bin/chromium"
    browser = DevTools([chromium, "--headless", "--remote-debugging-pipe", "--no-sandbox", "--disable-gpu",
                        "--hide-scrollbars", "--mute-audio", "--no-first-run", "--disable-background-networking",
                        "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}",
                        "about:blank"], time.monotonic() + args.timeout)
    try:
        target = browser.call("Target.createTarget", url="about:blank")["targetId"]
        session = browser.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        browser.call("Emulation.setDeviceMetricsOverride", session, width=width, height=height,
                     deviceScaleFactor=1, mobile=False)
        browser.call("Page.enable", session)
        browser.call("Page.navigate", session, url=url)
        browser.wait_event("Page.loadEventFired")
        check = browser.call("Runtime.evaluate", session, expression=READY, awaitPromise=True,
                             returnByValue=True)
        if "exceptionDetails" in check:
            raise RuntimeError(check["exceptionDetails"].get("text", "the page's check threw"))
        print(f'data-report-check="{check["result"]["value"]}"')
        if args.screenshot:
            shot = browser.call("Page.captureScreenshot", session, format="png")
            pathlib.Path(args.screenshot).write_bytes(base64.b64decode(shot["data"]))
        return 0
    except (RuntimeError, TimeoutError, OSError) as error:
        print(f"report_browser: {error}", file=sys.stderr)
        return 1
    finally:
        browser.close()
        shutil.rmtree(profile, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
