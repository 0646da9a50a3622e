"""The rerun recording and its sinks: an .rrd file (written under a temporary name and renamed when
the recording closes, so a run that dies leaves any earlier file whole), the native viewer, and the
web viewer served on localhost. Both viewers are rerun's own, started as `python -m rerun` with
`--bind` (rerun's Python helpers listen on every interface).

Scalars go out as columns (one call per series group and batch); the 3D scene at the pose rate."""

from __future__ import annotations

import atexit
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import ConfigError
from .scene import PLOT_GROUPS, Scene, blueprint, log_static_scene, quat_to_view_xyzw, to_view
from .tracks import Tracks, lumped_cable_segments

TIMELINE = "sim_time"
TRAIL_S = 5.0      # the flight-path trail: the last this many seconds
TRAIL_HZ = 10.0    # how often the trail is redrawn
TRAIL_POINT_S = 0.05
LOCALHOST = "127.0.0.1"
LENS_OFFSET_M, LENS_HEIGHT_M = 8.0, 3.0   # the lens: this far outboard of the landing area's port edge, this high
METER_PER_DEG = 1.5                       # the meatball's travel on the lens per degree off the glide slope
RED_LOW_DEG = 0.75                        # a ball this far low shows red
AOA_ON_SPEED_DEG = 0.5                    # the AoA indexer's on-speed band, +-


class ViewError(ConfigError):
    """A view option that cannot be honoured (the message says which and why)."""


@dataclass(frozen=True)
class ViewOptions:
    rrd: str | None = None       # .rrd file to write
    view: bool = False           # start rerun's native viewer
    web: bool = False            # serve rerun's web viewer
    bind: str = LOCALHOST        # address the viewers listen on
    grpc_port: int = 9876        # the viewer's (or web server's) gRPC port
    web_port: int = 9090         # the web viewer's HTTP port
    pose_hz: float = 50.0        # the 3D scene's rate

    @property
    def enabled(self) -> bool:
        return self.rrd is not None or self.view or self.web

    def check(self) -> None:
        if self.view and self.web:
            raise ViewError("--view and --web: choose one viewer (the .rrd file can go with either)")
        if not (0.0 < self.pose_hz <= 1000.0):
            raise ViewError(f"--view-rate {self.pose_hz:g} Hz: the 3D scene's rate must be in (0, 1000] Hz")
        for name, port in (("--view-port", self.grpc_port), ("--web-port", self.web_port)):
            if not (0 < port < 65536):
                raise ViewError(f"{name} {port}: a TCP port is 1-65535")
        if self.rrd is not None and not Path(self.rrd).parent.resolve().is_dir():
            raise ViewError(f"--rrd {self.rrd}: its directory does not exist")


def _wait_port(proc: subprocess.Popen, errors, port: int, timeout_s: float = 20.0) -> None:
    import socket

    t_end = time.monotonic() + timeout_s
    while time.monotonic() < t_end:
        if proc.poll() is not None:
            errors.seek(0)
            raise ViewError(f"the rerun viewer exited at start (code {proc.returncode}): "
                            f"{errors.read().decode(errors='replace')[-400:]}")
        with socket.socket() as s:
            if s.connect_ex((LOCALHOST, port)) == 0:
                return
        time.sleep(0.05)
    raise ViewError(f"the rerun viewer did not listen on port {port} within {timeout_s:g} s")


class Viewer:
    """A rerun viewer started for a run: the native one (left open for the user after the run) or
    the web one (served until serve_until_interrupted returns)."""

    def __init__(self, opts: ViewOptions, say=print):
        self.opts, self.say = opts, say
        if opts.bind != LOCALHOST:
            say(f"WARNING: the rerun viewer listens on {opts.bind}, not only on this machine")
        cmd = [sys.executable, "-m", "rerun", "--bind", opts.bind, "--port", str(opts.grpc_port)]
        if opts.web:
            cmd += ["--serve-web", "--web-viewer-port", str(opts.web_port), "--server-memory-limit", "1GiB"]
        # Its own session: the native viewer outlives the run; the web server (python -m rerun and the
        # viewer binary it starts) is stopped as one process group.
        # Its messages go to a temporary file (a pipe nobody reads would fill and stall it).
        errors = tempfile.TemporaryFile()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=errors, start_new_session=True)
        _wait_port(proc, errors, opts.grpc_port)
        self.grpc_url = f"rerun+http://{LOCALHOST}:{opts.grpc_port}/proxy"
        self.web_url = None
        self.proc = proc if opts.web else None  # the native viewer is the user's window
        if self.proc is not None:
            atexit.register(self.stop)
        if opts.web:
            _wait_port(proc, errors, opts.web_port)
            self.web_url = f"http://{LOCALHOST}:{opts.web_port}/?url={self.grpc_url}"
            say(f"rerun web viewer: {self.web_url}")

    def serve_until_interrupted(self) -> None:
        """The web viewer: keep serving the recording until Ctrl-C (or SIGTERM), then stop it."""
        if self.proc is None:
            return
        self.say(f"serving the recording at {self.web_url} until Ctrl-C")
        old = {s: signal.signal(s, signal.default_int_handler) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            while self.proc.poll() is None:
                time.sleep(0.2)
        except KeyboardInterrupt:
            pass
        finally:
            for s, h in old.items():
                signal.signal(s, h)
            self.stop()

    def stop(self) -> None:
        """Stop the web server (the native viewer is left to the user)."""
        if self.proc is not None and self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
            self.proc.wait(timeout=10)


def start_viewer(opts: ViewOptions, say=print) -> Viewer | None:
    """The viewer asked for (--view or --web), or None."""
    opts.check()
    return Viewer(opts, say) if (opts.view or opts.web) else None


class Recording:
    """One rerun recording of a run: the static scene and blueprint at open, then tracks, live
    batches and events on the sim_time timeline [s]. grpc_url: a started Viewer's."""

    def __init__(self, opts: ViewOptions, scene: Scene, grpc_url: str | None = None,
                 name: str = "tailhook"):
        import rerun as rr

        opts.check()
        self.rr, self.opts, self.scene = rr, opts, scene
        self.rec = rr.RecordingStream("tailhook", recording_id=f"{name}-{os.getpid()}-{time.time_ns()}")
        sinks = []
        self._tmp = None
        if opts.rrd is not None:
            self._tmp = Path(opts.rrd).with_name(Path(opts.rrd).name + ".partial")
            sinks.append(rr.FileSink(str(self._tmp)))
        if grpc_url is not None:
            sinks.append(rr.GrpcSink(grpc_url))
        self.rec.set_sinks(*sinks)
        self.rec.send_blueprint(blueprint())
        log_static_scene(self.rec, scene)
        for group, names in PLOT_GROUPS.items():
            self.rec.log(f"plots/{group}", rr.SeriesLines(names=list(names)), static=True)
        self.rec.log("world/aircraft/tires", rr.Points3D.from_fields(radii=0.35, colors=[[40, 40, 40]]), static=True)
        self.rec.log("world/arresting_gear/cables", rr.LineStrips3D.from_fields(radii=0.05, colors=[[230, 140, 40]]),
                     static=True)
        self._clock = {}            # (what, period) -> the last grid slot sent (the 3D rates run across batches)
        self._trail = np.zeros((0, 4))  # (t, cg) of the trail's points so far, the last TRAIL_S of them
        self._wires_drawn = False

    def event(self, t_s: float, text: str, level: str = "INFO") -> None:
        self.rec.set_time(TIMELINE, duration=t_s)
        self.rec.log("events", self.rr.TextLog(text, level=level))
        self.rec.reset_time()

    def send_series(self, t_s: np.ndarray, series: dict) -> None:
        """Each group's (n, k) values at times t_s [s], one call per group."""
        rr = self.rr
        idx = [rr.TimeColumn(TIMELINE, duration=t_s)]
        for group, values in series.items():
            self.rec.send_columns(f"plots/{group}", indexes=idx, columns=rr.Scalars.columns(scalars=values))

    def send_tracks(self, tr: Tracks) -> None:
        """A run's tracks: every series sample, the 3D scene at the pose rate, the trail."""
        self.send_series(tr.t_s, tr.series)
        pick = self._every(tr.t_s, 1.0 / self.opts.pose_hz, "poses")
        if pick.size:
            self._send_poses(tr, pick)
        self._send_trail(tr)

    def _send_poses(self, tr: Tracks, i: np.ndarray) -> None:
        rr, sc, m = self.rr, self.scene, len(i)
        idx = [rr.TimeColumn(TIMELINE, duration=tr.t_s[i])]
        self.rec.send_columns("world/aircraft", indexes=idx, columns=rr.Transform3D.columns(
            translation=to_view(tr.cg_m[i]), quaternion=quat_to_view_xyzw(tr.quat_wxyz[i])))
        hook = np.stack([np.broadcast_to(sc.hook_pivot_b_m, (m, 3)), sc.hook_tip_b(tr.hook_theta_rad[i])], axis=1)
        self.rec.send_columns("world/aircraft/hook", indexes=idx, columns=rr.LineStrips3D.columns(
            strips=to_view(hook)).partition(np.ones(m, dtype=np.int64)))
        axle = sc.gear_b_m[None, :, :] - np.stack([np.zeros((m, 3)), np.zeros((m, 3)), tr.stroke_m[i]], axis=2)
        top = sc.gear_b_m - np.column_stack([np.zeros((3, 2)), sc.gear_extended_m])
        struts = np.stack([np.broadcast_to(top, (m, 3, 3)), axle], axis=2).reshape(3 * m, 2, 3)
        self.rec.send_columns("world/aircraft/struts", indexes=idx, columns=rr.LineStrips3D.columns(
            strips=to_view(struts)).partition(np.full(m, 3, dtype=np.int64)))
        self.rec.send_columns("world/aircraft/tires", indexes=idx, columns=rr.Points3D.columns(
            positions=to_view(axle.reshape(3 * m, 3))).partition(np.full(m, 3, dtype=np.int64)))
        self._send_wires(tr, i)
        if "glide_slope_deviation_deg" in tr.series:
            self._send_cues(tr, i)

    def _send_cues(self, tr: Tracks, i: np.ndarray) -> None:
        """The optical landing system on the deck's port edge at the aim point: the meatball above or
        below its datum bar by the glide-slope deviation (METER_PER_DEG), amber, red when low by more
        than RED_LOW_DEG; beside it the AoA indexer: green on speed, amber slow, red fast."""
        rr, sc, m = self.rr, self.scene, len(i)
        idx = [rr.TimeColumn(TIMELINE, duration=tr.t_s[i])]
        dev = tr.series["glide_slope_deviation_deg"][i, 0]
        lens = np.array([sc.aim_x_m, -(0.5 * sc.landing_width_m + LENS_OFFSET_M), -LENS_HEIGHT_M])
        ball = np.tile(lens, (m, 1))
        ball[:, 2] -= np.clip(dev, -2.0, 2.0) * METER_PER_DEG
        colours = np.where((dev < -RED_LOW_DEG)[:, None], [[255, 40, 40]], [[255, 170, 0]]).astype(np.uint8)
        self.rec.send_columns("world/cues/meatball", indexes=idx, columns=rr.Points3D.columns(
            positions=to_view(ball), colors=colours).partition(np.ones(m, dtype=np.int64)))
        aoa = tr.series["aoa_indexer_deg"][i, 0]
        lamp = np.where((aoa > AOA_ON_SPEED_DEG)[:, None], [[255, 170, 0]],
                        np.where((aoa < -AOA_ON_SPEED_DEG)[:, None], [[255, 40, 40]], [[40, 220, 60]])).astype(np.uint8)
        self.rec.send_columns("world/cues/aoa_indexer", indexes=idx, columns=rr.Points3D.columns(
            positions=to_view(np.tile(lens + [0.0, 0.0, 2.0 * METER_PER_DEG + 1.0], (m, 1))), colors=lamp).partition(
                np.ones(m, dtype=np.int64)))

    def _send_wires(self, tr: Tracks, i: np.ndarray) -> None:
        """Each wire straight across the deck from the recording's start; the engaged one pulled out
        from its sheaves to the hook's point while engaged."""
        rr, sc = self.rr, self.scene
        tip_all = tr.hook_tip_m(sc, i) if np.any(tr.wire[i]) else None
        for w in range(len(sc.wires_x_m)):
            caught = i[tr.wire[i] == w + 1]
            if not self._wires_drawn:
                self.rec.set_time(TIMELINE, duration=tr.t_s[0])
                self.rec.log(f"world/deck/wires/{w + 1}", rr.LineStrips3D([to_view(sc.wire_line(w))],
                                                                          colors=[[230, 140, 40]], radii=0.06))
                self.rec.reset_time()
            if caught.size == 0:
                continue
            port, stbd = sc.sheaves(w)
            tip = tip_all[tr.wire[i] == w + 1]
            strips = np.stack([np.broadcast_to(port, tip.shape), tip, np.broadcast_to(stbd, tip.shape)], axis=1)
            self.rec.send_columns(f"world/deck/wires/{w + 1}", indexes=[rr.TimeColumn(TIMELINE, duration=tr.t_s[caught])],
                                  columns=rr.LineStrips3D.columns(strips=to_view(strips)).partition(
                                      np.ones(len(caught), dtype=np.int64)))
        self._wires_drawn = True

    def send_cable_lines(self, t_s: np.ndarray, lines: np.ndarray) -> None:
        """The ROM's lumped cables from rows of rom.runtime.arresting_gear_line at times t_s [s], at
        the 3D rate, once engaged."""
        pick = self._every(t_s, 1.0 / self.opts.pose_hz, "cables")
        pick = pick[np.isfinite(lines[pick, 0])]
        if pick.size:
            self.send_cables(t_s[pick], lumped_cable_segments(self.scene, lines[pick]))

    def send_cables(self, t_s: np.ndarray, segments: list[np.ndarray]) -> None:
        """The cables as line strips (one per segment) at times t_s [s]."""
        if not segments:
            return
        rr = self.rr
        strips = to_view(np.concatenate(segments))
        self.rec.send_columns("world/arresting_gear/cables", indexes=[rr.TimeColumn(TIMELINE, duration=t_s)],
                              columns=rr.LineStrips3D.columns(strips=strips).partition(
                                  np.array([len(s) for s in segments], dtype=np.int64)))

    def _send_trail(self, tr: Tracks) -> None:
        """The flight path over the last TRAIL_S, redrawn at TRAIL_HZ."""
        rr = self.rr
        pts = self._every(tr.t_s, TRAIL_POINT_S, "trail points")
        trail = np.vstack([self._trail, np.column_stack([tr.t_s[pts], tr.cg_m[pts]])])
        at = self._every(tr.t_s, 1.0 / TRAIL_HZ, "trail")
        if at.size:
            strips = []
            for k in at:
                t = tr.t_s[k]
                sel = trail[(trail[:, 0] <= t) & (trail[:, 0] >= t - TRAIL_S), 1:]
                strips.append(to_view(np.vstack([sel, tr.cg_m[k]])))
            self.rec.send_columns("world/trail", indexes=[rr.TimeColumn(TIMELINE, duration=tr.t_s[at])],
                                  columns=rr.LineStrips3D.columns(strips=strips).partition(
                                      np.ones(len(at), dtype=np.int64)))
        self._trail = trail[trail[:, 0] >= trail[-1, 0] - TRAIL_S] if len(trail) else trail

    def _every(self, t_s: np.ndarray, period_s: float, what: str) -> np.ndarray:
        """Indices of the samples that open a new slot of period_s on the recording's clock of `what`
        (slots already sent by an earlier batch are not sent again)."""
        if len(t_s) == 0:
            return np.zeros(0, dtype=np.int64)
        slot = np.floor(t_s / period_s + 1e-9)
        last = self._clock.get((what, period_s), -math.inf)
        new = np.flatnonzero((np.diff(slot, prepend=last) > 0))
        self._clock[(what, period_s)] = max(last, float(slot[-1]))
        return new

    def close(self) -> None:
        """Flush every sink; the .rrd file takes its name only now, and only whole (rerun's footer at
        its end). A file rerun could not write (a full disk) is removed: ViewError naming it."""
        error = None
        try:
            self.rec.flush()
        except RuntimeError as exc:  # a sink failed (rerun's writer thread logs why)
            error = exc
        try:
            self.rec.disconnect()  # closes the file, writing its footer
        except RuntimeError as exc:
            error = error or exc
        if self._tmp is not None:
            if not _rrd_whole(self._tmp):
                why, free = error or "the file ends before its footer", _free_bytes(self._tmp.parent)
                self._tmp.unlink(missing_ok=True)
                raise ViewError(f"--rrd {self.opts.rrd}: the recording could not be written ({why}; {free} bytes "
                                "were free on its filesystem); nothing was left under that name") from None
            os.replace(self._tmp, self.opts.rrd)
        if error is not None:
            raise error


RRD_FOOTER = b"RRF2FOOT"  # how rerun 0.41 ends a whole .rrd file (then a 4-byte version)


def _rrd_whole(path: Path) -> bool:
    try:
        with open(path, "rb") as fh:
            fh.seek(0, os.SEEK_END)
            fh.seek(max(0, fh.tell() - 16))
            return RRD_FOOTER in fh.read()
    except OSError:
        return False


def _free_bytes(directory: Path) -> int:
    try:
        st = os.statvfs(directory)
    except OSError:
        return -1
    return st.f_bavail * st.f_frsize

