"""`tailhook fly --web`: rerun's web viewer, served on localhost by the CLI, loads in headless Chromium
and draws the recording (the 3D deck scene and the time-series panels), and listens only on 127.0.0.1.

Chromium is driven over the DevTools protocol on a pipe (--remote-debugging-pipe: fd 3 in, fd 4 out,
NUL-separated JSON), so the test needs nothing beyond the standard library, Pillow and numpy. The
one-shot `chromium --screenshot` does not do: it shoots at the page's load event, before the viewer's
wasm has started (an all-dark "Loading Application Bundle" page). WebGL2 comes from SwiftShader
(software), which rerun's wgpu GL backend accepts."""

from __future__ import annotations

import base64
import fcntl
import io
import json
import os
import select
import shutil
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

CLI_START_S = 600.0   # until the CLI serves: a cold numba cache compiles for minutes
RENDER_S = 90.0       # from navigation until the viewer has drawn the recording
WIDTH, HEIGHT = 1600, 900

CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox",  # root in a container: no user-namespace sandbox
    # a closed network: no calls home to Google's hosts
    "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run",
    "--disable-quic",
    # WebGL2 on the CPU (no GPU, no display)
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
    f"--window-size={WIDTH},{HEIGHT}", "--remote-debugging-pipe",
]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _listen_addresses(port: int) -> list[str]:
    """The local addresses of the sockets listening on TCP port (from /proc/net/tcp and tcp6)."""
    found = []
    for name in ("tcp", "tcp6"):
        path = Path("/proc/net") / name
        if not path.exists():
            continue
        for line in path.read_text().splitlines()[1:]:
            f = line.split()
            addr, hex_port = f[1].rsplit(":", 1)
            if f[3] == "0A" and int(hex_port, 16) == port:  # 0A: LISTEN
                if name == "tcp":
                    found.append(socket.inet_ntop(socket.AF_INET, bytes.fromhex(addr)[::-1]))
                else:  # four little-endian 32-bit words
                    raw = b"".join(bytes.fromhex(addr[i:i + 8])[::-1] for i in range(0, 32, 8))
                    found.append(socket.inet_ntop(socket.AF_INET6, raw))
    return found


def _non_loopback_ipv4() -> list[str]:
    """This machine's IPv4 addresses other than loopback (SIOCGIFADDR on each interface)."""
    out = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        for _, name in socket.if_nameindex():
            try:
                req = struct.pack("256s", name.encode()[:15])
                addr = socket.inet_ntoa(fcntl.ioctl(s.fileno(), 0x8915, req)[20:24])  # SIOCGIFADDR
            except OSError:
                continue
            if not addr.startswith("127."):
                out.append(addr)
    return out


class _Chromium:
    """Headless Chromium driven over the DevTools protocol on a pipe."""

    def __init__(self, exe: str, profile: Path):
        to_chrome_r, self._w = os.pipe()
        self._r, from_chrome_w = os.pipe()

        def fds_3_4():
            a, b = os.dup(to_chrome_r), os.dup(from_chrome_w)
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.proc = subprocess.Popen([exe, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", "about:blank"],
                                     pass_fds=(3, 4), preexec_fn=fds_3_4, start_new_session=True,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._buf, self._id, self.session = b"", 0, None

    def _recv(self, t_end: float) -> dict | None:
        while b"\0" not in self._buf:
            ready, _, _ = select.select([self._r], [], [], max(t_end - time.monotonic(), 0.0))
            if not ready:
                return None
            data = os.read(self._r, 1 << 20)
            if not data:
                raise RuntimeError(f"chromium closed its DevTools pipe (exit code {self.proc.poll()})")
            self._buf += data
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method: str, params: dict | None = None, timeout_s: float = 60.0, page: bool = True) -> dict:
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params or {}}
        if page and self.session:
            msg["sessionId"] = self.session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        t_end = time.monotonic() + timeout_s
        while True:
            m = self._recv(t_end)
            if m is None:
                raise TimeoutError(f"chromium did not answer {method} within {timeout_s:g} s")
            if m.get("id") == self._id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m["result"]
            # events: not needed

    def open_page(self) -> None:
        target = self.send("Target.createTarget", {"url": "about:blank"}, page=False)["targetId"]
        self.session = self.send("Target.attachToTarget", {"targetId": target, "flatten": True}, page=False)["sessionId"]
        self.send("Page.enable")
        self.send("Emulation.setDeviceMetricsOverride",
                  {"width": WIDTH, "height": HEIGHT, "deviceScaleFactor": 1, "mobile": False})
        # rerun follows the system theme; the dark one shows the deck's light-grey lines
        self.send("Emulation.setEmulatedMedia", {"features": [{"name": "prefers-color-scheme", "value": "dark"}]})

    def screenshot(self) -> bytes:
        return base64.b64decode(self.send("Page.captureScreenshot", {"format": "png"})["data"])

    def close(self) -> None:
        try:
            if self.proc.poll() is None:
                self.send("Browser.close", timeout_s=5.0, page=False)
                self.proc.wait(timeout=10)
        except (OSError, RuntimeError, TimeoutError, subprocess.TimeoutExpired):
            pass
        finally:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)  # its renderer and GPU processes with it
            except ProcessLookupError:
                pass
            self.proc.wait()
            os.close(self._w)
            os.close(self._r)


def _rendered(png: bytes) -> dict:
    """Measures of what the viewer drew, on the blueprint's layout: the 3D view on the left (above the
    event log), the time series on the right. A page still loading is one flat colour (0 everywhere)."""
    from PIL import Image

    a = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(np.int16)
    h, w, _ = a.shape
    sat = a.max(axis=2) - a.min(axis=2)          # coloured: the plot lines, the scene's green/yellow/orange
    view3d = (slice(int(0.06 * h), int(0.70 * h)), slice(0, int(0.55 * w)))
    plots = (slice(int(0.06 * h), int(0.95 * h)), slice(int(0.62 * w), w))
    r3 = a[view3d].reshape(-1, 3)
    off_bg = np.abs(r3 - np.median(r3, axis=0)).max(axis=1) > 20   # the grid, the deck, the aircraft
    return {
        "scene_coloured_px": int((sat[view3d] > 60).sum()),
        "scene_drawn_px": int(off_bg.sum()),
        "plots_coloured_px": int((sat[plots] > 60).sum()),
        "colours": int(len(np.unique((a // 8).reshape(-1, 3), axis=0))),
    }


# Calibrated on Chromium 156 + SwiftShader, 1600x900, dark theme, `fly --scenario arrest`: the loading page
# gives 0 / 0 / 0 / 2 (light-theme loading page: 0 / 1210 / 0 / 94); the drawn viewer ~450-470 / ~27000-29000 / ~4000-5900 / ~850-1050.
MINIMA = {"scene_coloured_px": 150, "scene_drawn_px": 5000, "plots_coloured_px": 2000, "colours": 300}


def _ok(m: dict) -> bool:
    return all(m[k] >= v for k, v in MINIMA.items())


def _settled(a: dict, b: dict) -> bool:
    """Two screenshots' measures within 3 % of each other."""
    return all(abs(a[k] - b[k]) <= 0.03 * max(a[k], b[k]) for k in MINIMA)


def _stop(proc: subprocess.Popen) -> None:
    """SIGINT (the CLI stops its rerun server), then SIGKILL to the whole group if it hangs."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            pass
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # the group: the CLI and the rerun server it started
    except ProcessLookupError:
        pass
    proc.wait()


def test_web_viewer_renders_in_headless_chromium(tmp_path):
    exe = shutil.which("chromium")
    if exe is None:
        pytest.skip("chromium is not installed (Debian: apt-get install -y chromium)")
    web_port, grpc_port = _free_port(), _free_port()
    while grpc_port == web_port:
        grpc_port = _free_port()
    out, err = tmp_path / "fly.out", tmp_path / "fly.err"
    with open(out, "wb") as fo, open(err, "wb") as fe:
        cli = subprocess.Popen([sys.executable, "-m", "hil.cli", "fly", "--scenario", "arrest", "--web",
                                "--web-port", str(web_port), "--view-port", str(grpc_port)],
                               cwd=tmp_path, stdin=subprocess.DEVNULL, stdout=fo, stderr=fe, start_new_session=True)
    browser = None

    def log_tail() -> str:
        return f"CLI stderr:\n{err.read_text(errors='replace')[-2000:]}\nCLI stdout:\n{out.read_text(errors='replace')[-1000:]}"

    try:
        t_end = time.monotonic() + CLI_START_S
        while "serving the recording at " not in err.read_text(errors="replace"):
            assert cli.poll() is None, f"the CLI exited ({cli.returncode}) before serving\n{log_tail()}"
            assert time.monotonic() < t_end, f"the CLI did not serve within {CLI_START_S:g} s\n{log_tail()}"
            time.sleep(0.2)
        url = f"http://127.0.0.1:{web_port}/?url=rerun+http://127.0.0.1:{grpc_port}/proxy"
        assert f"rerun web viewer: {url}" in err.read_text(errors="replace"), log_tail()

        # localhost only: every listener on both ports is bound to 127.0.0.1 ...
        for port in (web_port, grpc_port):
            assert _listen_addresses(port) == ["127.0.0.1"], f"port {port}: {_listen_addresses(port)}"
        # ... and the machine's other addresses refuse the connection
        for addr in _non_loopback_ipv4():
            for port in (web_port, grpc_port):
                with socket.socket() as s:
                    s.settimeout(2.0)
                    assert s.connect_ex((addr, port)) != 0, f"the viewer answers on {addr}:{port}"

        browser = _Chromium(exe, tmp_path / "chromium-profile")
        browser.open_page()
        browser.send("Page.navigate", {"url": url})
        shot = tmp_path / "web_viewer.png"
        t_end, last = time.monotonic() + RENDER_S, None
        while True:  # until drawn and settled (the recording streams in for a few seconds: plots rescale)
            time.sleep(1.0)
            png = browser.screenshot()
            shot.write_bytes(png)
            m = _rendered(png)
            if (_ok(m) and last is not None and _ok(last) and _settled(last, m)) or time.monotonic() > t_end:
                break
            assert cli.poll() is None, f"the CLI exited ({cli.returncode}) while serving\n{log_tail()}"
            last = m
        assert _ok(m), f"the viewer did not draw the recording within {RENDER_S:g} s: {m} (minima {MINIMA}); see {shot}"
        assert cli.poll() is None, f"the CLI stopped serving ({cli.returncode})\n{log_tail()}"
    finally:
        if browser is not None:
            browser.close()
        _stop(cli)
