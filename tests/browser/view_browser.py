#!/usr/bin/python3
"""efgsim view in a real browser: Debian's chromium, headless, driven through the DevTools
protocol (python3-websocket). Opens the page efgsim view prints, waits for a live frame, clicks
the panel's Step button, drags the torque slider, types `until contact` into the page's command
line, and checks each through GET /state and GET /view. Saves a screenshot into the build tree
(looked at by people, never compared by pixels).

Usage: tests/browser/view_browser.py BUILD_DIR   (exit 0: every check passed)
"""
import base64
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request

import websocket  # python3-websocket

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
NO_PROXY = urllib.request.build_opener(urllib.request.ProxyHandler({}))


CHILDREN = []  # efgsim view and chromium: killed on any failure, never left running


def fail(msg):
    print(f"view-browser: FAILED: {msg}", file=sys.stderr)
    for p in CHILDREN:
        if p.poll() is None:
            p.kill()
            p.wait()
    sys.exit(1)


def wait_for(what, pred, timeout=20.0, explain=None):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        v = pred()
        if v:
            return v
        time.sleep(0.05)
    fail(f"timed out after {timeout:.0f} s waiting for {what}" +
         (f" ({explain()})" if explain else ""))


class View:
    """efgsim view on a free port; its address and token from its first lines."""

    def __init__(self, efgsim):
        self.proc = subprocess.Popen(
            [efgsim, "view", os.path.join(SOURCE, "scenes/translational_joint.toml")],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        CHILDREN.append(self.proc)
        self.proc.stdout.readline()
        self.url = self.proc.stdout.readline().strip()
        m = re.match(r"http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]{64})$", self.url)
        if not m:
            fail(f"efgsim view printed {self.url!r}, not an address with a token")
        self.base = f"http://127.0.0.1:{m.group(1)}"
        self.token = m.group(2)

    def get(self, path):
        req = urllib.request.Request(self.base + path, headers={"x-efgsim-token": self.token})
        with NO_PROXY.open(req, timeout=10) as r:
            return json.loads(r.read())

    def stop(self):
        self.proc.send_signal(signal.SIGINT)
        try:
            _, err = self.proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            fail("efgsim view did not end within 20 s of Ctrl-C")
        if self.proc.returncode != 0:
            fail(f"efgsim view exited {self.proc.returncode} after Ctrl-C: {err}")
        if "stopped at t =" not in err:
            fail(f"efgsim view did not say where it stopped: {err}")
        return err


class Browser:
    """Headless chromium and one page, over the DevTools protocol (flattened sessions)."""

    def __init__(self):
        chromium = shutil.which("chromium") or fail("no chromium (apt-get install chromium)")
        self.profile = tempfile.mkdtemp(prefix="efgsim-chromium-")
        self.proc = subprocess.Popen(
            [chromium, "--headless=new", "--no-sandbox", "--disable-gpu",
             "--no-first-run", "--no-default-browser-check", "--no-proxy-server",
             "--remote-debugging-port=0", f"--user-data-dir={self.profile}",
             "--window-size=1400,1100", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        CHILDREN.append(self.proc)
        endpoint = None
        t0 = time.monotonic()
        while endpoint is None and time.monotonic() - t0 < 30:
            line = self.proc.stderr.readline()
            if not line and self.proc.poll() is not None:
                fail("chromium exited at start")
            m = re.search(r"DevTools listening on (ws://\S+)", line)
            if m:
                endpoint = m.group(1)
        if endpoint is None:
            fail("chromium did not open its DevTools endpoint")
        # Its later messages are drained, so that a full pipe never stalls it.
        threading.Thread(target=lambda: self.proc.stderr.read(), daemon=True).start()
        self.ws = websocket.create_connection(endpoint, timeout=30, suppress_origin=True)
        self.next_id = 0
        target = self.call("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.call("Target.attachToTarget", targetId=target,
                                 flatten=True)["sessionId"]
        self.call("Page.enable", session=True)
        self.call("Runtime.enable", session=True)

    def call(self, method, session=False, **params):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params}
        if session:
            msg["sessionId"] = self.session
        self.ws.send(json.dumps(msg))
        while True:
            reply = json.loads(self.ws.recv())
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    fail(f"{method}: {reply['error']}")
                return reply.get("result", {})

    def eval(self, expression):
        r = self.call("Runtime.evaluate", session=True, expression=expression,
                      returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            fail(f"page script failed: {expression}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def mouse(self, kind, x, y, buttons=0):
        self.call("Input.dispatchMouseEvent", session=True, type=kind, x=x, y=y,
                  button="left", buttons=buttons, clickCount=1)

    def close(self):
        try:
            self.call("Browser.close")
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        shutil.rmtree(self.profile, ignore_errors=True)


def page_point(browser, fx, fy):
    """A point of the frame (pixels of the JPEG) in the page's CSS pixels."""
    r = browser.eval("(() => { const i = document.getElementById('live'); "
                     "const r = i.getBoundingClientRect(); "
                     "return [r.left, r.top, r.width, r.height, i.naturalWidth, i.naturalHeight]; })()")
    left, top, w, h, nw, nh = r
    return left + fx * w / nw, top + fy * h / nh


def widget(view, name):
    """A panel control's rectangle, from a frame drawn after the last action (the frame that
    handled an action may have laid the panel out before the action changed it)."""
    now = view.get("/view")["frames"]
    return wait_for(f"the panel's {name}", lambda: (lambda v: v["frames"] >= now + 2 and
                                                    v["widgets"].get(name))(view.get("/view")))


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    efgsim = os.path.join(build, "tools", "efgsim")
    t0 = time.monotonic()
    view = View(efgsim)
    browser = Browser()
    try:
        browser.call("Page.navigate", session=True, url=view.url)
        wait_for("a live frame in the page",
                 lambda: browser.eval("document.body && document.body.dataset.live === '1'"),
                 explain=lambda: "page status: " + str(browser.eval(
                     "document.getElementById('status') && "
                     "document.getElementById('status').textContent")))
        # Step: a click on the panel's button advances one step.
        x0, y0, x1, y1 = widget(view, "step")
        x, y = page_point(browser, (x0 + x1) / 2, (y0 + y1) / 2)
        browser.mouse("mouseMoved", x, y)
        browser.mouse("mousePressed", x, y, 1)
        browser.mouse("mouseReleased", x, y)
        wait_for("step 1 after the click on Step", lambda: view.get("/state")["step"] == 1)
        # The torque slider: dragged from its middle to the right, it sets the moment.
        x0, y0, x1, y1 = widget(view, "slider:load.torque.moment")
        ya = (y0 + y1) / 2
        xa, y = page_point(browser, x0 + 0.5 * (x1 - x0), ya)
        xb, _ = page_point(browser, x0 + 0.8 * (x1 - x0), ya)
        browser.mouse("mouseMoved", xa, y)
        browser.mouse("mousePressed", xa, y, 1)
        for k in range(1, 11):
            browser.mouse("mouseMoved", xa + (xb - xa) * k / 10, y, 1)
            time.sleep(0.02)
        browser.mouse("mouseReleased", xb, y)
        sets = wait_for("the torque to be set by the slider", lambda: view.get("/view")["sets"])
        if not sets[0].startswith("load.torque.moment="):
            fail(f"the slider set {sets}, not load.torque.moment")
        moment = float(sets[0].split("=", 1)[1])
        if not 62.935 < moment <= 2 * 62.935:
            fail(f"dragged right, the moment is {moment} (was 62.935)")
        # The command line: until contact runs to the first engagement of the end stop.
        browser.eval("document.getElementById('line').focus()")
        browser.call("Input.insertText", session=True, text="until contact")
        for kind in ("keyDown", "keyUp"):
            browser.call("Input.dispatchKeyEvent", session=True, type=kind, key="Enter",
                         code="Enter", windowsVirtualKeyCode=13, text="\r" if kind == "keyDown" else "")
        state = wait_for("the contact after `until contact`",
                         lambda: (lambda s: s if s["joints"][0]["contact"] != "free" else None)(
                             view.get("/state")), timeout=60)
        wait_for("the reply in the page's log",
                 lambda: "until contact" in browser.eval("document.getElementById('log').textContent"))
        time.sleep(0.5)  # a frame of the contact
        shot = browser.call("Page.captureScreenshot", session=True, format="png")["data"]
        out = os.path.join(build, "view-browser.png")
        with open(out, "wb") as f:
            f.write(base64.b64decode(shot))
    finally:
        browser.close()
    err = view.stop()
    print(f"view-browser: ok (live frame, Step click -> step 1, torque slider -> {moment:.4g}, "
          f"until contact -> t = {state['t']:.4f} {state['joints'][0]['contact']}; screenshot "
          f"{out}; {time.monotonic() - t0:.0f} s)")


if __name__ == "__main__":
    try:
        main()
    except SystemExit:
        raise
    except BaseException as e:  # a protocol error, a timeout of the socket, Ctrl-C
        fail(f"{type(e).__name__}: {e}")
