"""A headless Chromium page driven through the Chrome DevTools Protocol (websocket-client), for looking at a
meshcat scene the way a user's browser does: evaluate JavaScript in the page and take screenshots.

Chromium runs with a fresh profile and no network services; its own log goes to a file whose tail is quoted
when it fails to start. WebGL runs on SwiftShader (``--enable-unsafe-swiftshader``), which is acceptable for
the trusted local pages this opens.
"""

from __future__ import annotations

import base64
import itertools
import json
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any, Self

import websocket

from fg_drake.errors import FgDrakeError

CHROMIUM = Path("/usr/bin/chromium")
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--remote-debugging-port=0",
)


def _poll(check, timeout: float, what: str, interval: float = 0.05):
    """``check()`` until it returns something truthy; FgDrakeError naming ``what`` after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while True:
        value = check()
        if value:
            return value
        if time.monotonic() > deadline:
            raise FgDrakeError(f"timed out after {timeout:.0f} s waiting for {what}")
        time.sleep(interval)


class ChromiumPage:
    """One page of a headless Chromium showing ``url`` in a ``width`` x ``height`` viewport; use as a context
    manager so that the browser and its temporary profile go away.
    """

    def __init__(
        self,
        url: str,
        width: int = 1024,
        height: int = 768,
        executable: Path = CHROMIUM,
        timeout: float = 20.0,
    ) -> None:
        if not Path(executable).exists():
            raise FgDrakeError(
                f"headless browser checks need Chromium at {executable} (apt-get install chromium)"
            )
        self._profile = tempfile.TemporaryDirectory(prefix="fg_drake_chromium_", ignore_cleanup_errors=True)
        profile = Path(self._profile.name)
        self._port_file, self._log = profile / "DevToolsActivePort", profile / "chromium.log"
        with self._log.open("wb") as log:
            command = [
                str(executable),
                *FLAGS,
                f"--user-data-dir={profile}",
                f"--window-size={width},{height}",
                url,
            ]
            self._process = subprocess.Popen(command, stdout=log, stderr=log)
        self._ids = itertools.count(1)
        self._socket: websocket.WebSocket | None = None
        try:
            port = _poll(self._devtools_port, timeout, f"Chromium's DevTools port ({self._log})")
            ws_url = _poll(lambda: self._page_target(port), timeout, f"a page target for {url}")
            self._socket = websocket.create_connection(ws_url, timeout=timeout, suppress_origin=True)
            viewport = {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False}
            self.call("Emulation.setDeviceMetricsOverride", **viewport)
        except BaseException:
            self.close()
            raise

    def _devtools_port(self) -> int | None:
        """The port Chromium picked, once it has written it to the profile (quoting its log if it died)."""
        if self._process.poll() is not None:
            tail = self._log.read_text(errors="replace")[-1500:]
            raise FgDrakeError(f"Chromium exited with code {self._process.returncode}:\n{tail}")
        lines = self._port_file.read_text().split() if self._port_file.exists() else []
        return int(lines[0]) if lines else None

    @staticmethod
    def _page_target(port: int) -> str | None:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=5) as response:
                targets = json.load(response)
        except OSError:  # DevTools not serving yet
            return None
        return next((t["webSocketDebuggerUrl"] for t in targets if t["type"] == "page"), None)

    def call(self, method: str, **params: Any) -> dict:
        """Send one DevTools command and return its result (events that arrive meanwhile are dropped)."""
        message_id = next(self._ids)
        self._socket.send(json.dumps({"id": message_id, "method": method, "params": params}))
        while True:
            reply = json.loads(self._socket.recv())
            if reply.get("id") != message_id:
                continue
            if "error" in reply:
                raise RuntimeError(f"DevTools {method} failed: {reply['error']}")
            return reply["result"]

    def evaluate(self, expression: str) -> Any:
        """The JSON value of a JavaScript expression in the page; promises are awaited."""
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in result:
            raise RuntimeError(
                f"JavaScript failed: {result['exceptionDetails'].get('text')} in {expression[:200]}"
            )
        return result["result"].get("value")

    def wait_for(self, expression: str, timeout: float, what: str) -> Any:
        """Poll ``expression`` until it is truthy and return its value."""
        return _poll(lambda: self.evaluate(expression), timeout, what, interval=0.1)

    def screenshot(self) -> bytes:
        """The viewport as PNG bytes."""
        return base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])

    def close(self) -> None:
        """Close the connection, stop Chromium (politely first, so that its helper processes are gone before
        the profile is deleted) and delete its profile.
        """
        if self._socket is not None:
            try:
                self.call("Browser.close")
            except websocket.WebSocketException:
                pass  # Chromium dropped the connection while closing
            self._socket.close()
            self._socket = None
            self._wait_or(self._process.terminate)
        elif self._process.poll() is None:
            self._process.terminate()
            self._wait_or(self._process.kill)
        self._profile.cleanup()

    def _wait_or(self, stop, timeout: float = 5.0) -> None:
        """Wait for Chromium to exit; ``stop`` it and reap it if it has not within ``timeout`` s."""
        try:
            self._process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            stop()
            self._process.wait(timeout=timeout)

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
