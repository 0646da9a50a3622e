"""Fault injection with real processes: the `tailhook` command and the external reference flight
controller (tools/reference_fc.py) as subprocesses, each fault done to them as it would happen in
the field, and the outcome read back from the summary JSON (`--json`) and the files written.

    FAULTS                       name -> function(work: Path, say) -> {"survived", "data_lost", "detail"}
    run_faults(out_dir, names)   each fault in its own directory under out_dir; the figure

The faults:
- fc_killed_restarted: `tailhook hil --link zenoh` in real time with the ROM backend; the controller
  is SIGKILLed mid-approach and a new one started about 1 s later. The loop holds the last controls
  (the stale failsafe), takes the new controller's, and flies on to the trap.
- link_stalled_1s: the controller stopped (SIGSTOP) for 1 s, then continued (SIGCONT).
- udp_loss_reorder: the ArduPilot JSON link (UDP) through a proxy that drops 10 % of the datagrams
  each way and holds back 10 % (sent after the next one), in lockstep, against a loss-free run of
  the same client: the run must reach its end with the same trajectory.
- sweep_worker_killed: one of `tailhook datagen --workers 2`'s worker processes SIGKILLed mid-sweep.
- dask_worker_killed: the same with a Dask cluster (`dask scheduler`, `dask worker`, real processes).
- disk_full: a small tmpfs (or, where mounting is refused, RLIMIT_FSIZE): an .rrd of `tailhook fly`
  and a sweep's dataset written there must fail cleanly, and the sweep, run again with space,
  completes.
- disk_full_hil_rrd: the .rrd of a `tailhook hil` run (written by the view's logger process) on the
  full disk: the command must say that the recording was not written.
- sigterm: SIGTERM to `tailhook hil` mid-run: its summary, and its .rrd whole and readable.
- sigterm_group: SIGTERM to the whole process group of `tailhook hil` (what a service manager's stop
  does; a terminal's Ctrl-C sends SIGINT to the group alike): the same.

Every process is started in a session of its own and, when its fault ends, whatever happened, its
whole process group is stopped (SIGTERM, then SIGKILL): no orphans.
"""

from __future__ import annotations

import json
import os
import random
import resource
import selectors
import shutil
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from ..config import ConfigError

ROOT = Path(__file__).resolve().parents[2]
TAILHOOK = [sys.executable, "-m", "hil.cli"]
FC = [sys.executable, str(ROOT / "tools" / "reference_fc.py")]
DASK = [str(Path(sys.executable).with_name("dask"))]
START_S = 180.0          # a process's start (numba's cache loaded, the loop warmed up), at most
SMALL_DISK = "512k"      # the full disk: smaller than a `tailhook fly` .rrd (1.5 MB) and the small sweep (0.9 MB)
FSIZE_LIMIT = {"rrd": 512 * 1024, "dataset": 150 * 1024}  # the fallback: a landing's run file is 176-196 kB


# -- processes -----------------------------------------------------------------------------------

def free_port(kind=socket.SOCK_STREAM) -> int:
    """A port nothing listens on now, on 127.0.0.1 (TCP, or kind)."""
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _settings_file(work: Path, zenoh_port: int | None = None, ap_port: int | None = None) -> Path:
    """The shipped hil.toml on ports of this fault's own (so that faults and tests may run side by side)."""
    from ..config import DATA_DIR

    text = (DATA_DIR / "hil.toml").read_text()
    for old, new in (("tcp/127.0.0.1:7447", f"tcp/127.0.0.1:{zenoh_port or free_port()}"),
                     ("port = 4560", f"port = {free_port()}"), ("port = 9002", f"port = {ap_port or free_port()}"),
                     ("startup_timeout_s = 60.0", f"startup_timeout_s = {START_S}")):
        if old not in text:
            raise RuntimeError(f"hil.toml has no {old!r} to replace")
        text = text.replace(old, new)
    path = work / "hil.toml"
    path.write_text(text)
    return path


class _Procs:
    """The processes of one fault, each in a session of its own (its stdout and stderr in files
    under work); on exit every one still there is stopped with its whole process group: SIGTERM
    (so that multiprocessing's resource trackers remove their semaphores and shared memory), then,
    after TERM_WAIT_S, SIGKILL."""

    def __init__(self, work: Path):
        self.work, self.procs = work, []

    def start(self, name: str, cmd: list, **kw) -> subprocess.Popen:
        out, err = open(self.work / f"{name}.out", "wb"), open(self.work / f"{name}.err", "wb")
        proc = subprocess.Popen([str(c) for c in cmd], cwd=ROOT, stdout=out, stderr=err, start_new_session=True, **kw)
        proc.out_path, proc.err_path = self.work / f"{name}.out", self.work / f"{name}.err"
        self.procs.append((proc, out, err))
        return proc

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        for proc, out, err in reversed(self.procs):
            if _group_alive(proc.pid):
                for sig in (signal.SIGCONT, signal.SIGTERM):  # a stopped group is woken first
                    _killpg(proc.pid, sig)
                t_end = time.monotonic() + TERM_WAIT_S
                while _group_alive(proc.pid) and time.monotonic() < t_end:
                    proc.poll()
                    time.sleep(0.05)
                _killpg(proc.pid, signal.SIGKILL)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                pass
            out.close()
            err.close()
        return False


TERM_WAIT_S = 5.0


def _killpg(pgid: int, sig) -> None:
    try:
        os.killpg(pgid, sig)
    except (ProcessLookupError, PermissionError):
        pass


def _group_alive(pgid: int) -> bool:
    """Whether a process of the group is left (a zombie leader not yet reaped counts)."""
    try:
        os.killpg(pgid, 0)
    except (ProcessLookupError, PermissionError):
        return False
    return True


def _wait(proc: subprocess.Popen, timeout_s: float) -> int | None:
    try:
        return proc.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return None


def _summary(proc: subprocess.Popen) -> dict | None:
    """The last line of the process's stdout as JSON (its --json summary), or None."""
    lines = proc.out_path.read_bytes().decode(errors="replace").strip().splitlines()
    try:
        return json.loads(lines[-1]) if lines else None
    except json.JSONDecodeError:
        return None


def _stderr(proc: subprocess.Popen) -> str:
    return proc.err_path.read_bytes().decode(errors="replace")


def _wait_for_text(proc: subprocess.Popen, text: str, timeout_s: float) -> bool:
    t_end = time.monotonic() + timeout_s
    while time.monotonic() < t_end:
        if text in _stderr(proc):
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.05)
    return False


class _Checks:
    """Named checks of one fault: survived when every one holds."""

    def __init__(self):
        self.items: list[tuple[str, bool]] = []

    def __call__(self, what: str, ok) -> bool:
        self.items.append((what, bool(ok)))
        return bool(ok)

    @property
    def ok(self) -> bool:
        return bool(self.items) and all(ok for _, ok in self.items)

    def failed(self) -> list[str]:
        return [what for what, ok in self.items if not ok]


def _result(checks: _Checks, data_lost, facts: str) -> dict:
    bad = checks.failed()
    return {"survived": checks.ok, "data_lost": data_lost,
            "detail": facts + (f"; FAILED: {'; '.join(bad)}" if bad else f"; {len(checks.items)} checks hold")}


# -- Zenoh: the controller killed, the link stalled ----------------------------------------------

class _ZenohWatch:
    """A Zenoh peer beside the controller: the newest state's time and every event."""

    def __init__(self, port: int, vehicle: str = "f1"):
        import zenoh

        self._zenoh = zenoh
        conf = zenoh.Config()
        conf.insert_json5("mode", '"peer"')
        conf.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
        conf.insert_json5("scouting/multicast/enabled", "false")
        self.session = zenoh.open(conf)
        self._state = self.session.declare_subscriber(f"tailhook/{vehicle}/state", zenoh.handlers.RingChannel(1))
        self._events = self.session.declare_subscriber(f"tailhook/{vehicle}/events", zenoh.handlers.RingChannel(512))
        self.t_s = None
        self.events: list[dict] = []

    def poll(self) -> float | None:
        sample = self._state.try_recv()
        if sample is not None:
            self.t_s = json.loads(sample.payload.to_bytes())["t_s"]
        while (ev := self._events.try_recv()) is not None:
            self.events.append(json.loads(ev.payload.to_bytes()))
        return self.t_s

    def wait_until(self, t_s: float, sim: subprocess.Popen, timeout_s: float) -> bool:
        """Until the simulator's state passes t_s (False if it ended or the time ran out first)."""
        t_end = time.monotonic() + timeout_s
        while time.monotonic() < t_end and sim.poll() is None:
            t = self.poll()
            if t is not None and t >= t_s:
                return True
            time.sleep(0.01)
        return False

    def close(self) -> None:
        for sub in (self._state, self._events):
            try:
                sub.undeclare()
            except self._zenoh.ZError:
                pass
        try:
            self.session.close()
        except self._zenoh.ZError:  # a peer killed without closing can make the close time out
            pass


def _stale_story(events: list[dict], after_s: float) -> tuple[float | None, float | None]:
    """(t of the first 'controls stale' at or after after_s, t of the first 'controls restored' after it)."""
    stale = next((e["t_s"] for e in events if e["event"] == "controls stale" and e["t_s"] >= after_s - 0.2), None)
    if stale is None:
        return None, None
    restored = next((e["t_s"] for e in events if e["event"] == "controls restored" and e["t_s"] > stale), None)
    return stale, restored


def _zenoh_fault(work: Path, say, backend: str, duration_s: float | None, at_s: float, act) -> tuple:
    """tailhook hil over Zenoh in real time with the reference controller; at simulated time at_s,
    act(procs, fc, fc_cmd) does the fault. Returns (summary, events, t at the fault, stderr, exit code)."""
    port = free_port()
    hil_file = _settings_file(work, zenoh_port=port)
    args = ["hil", "--link", "zenoh", "--backend", backend, "--json", "--hil-file", hil_file, "--dump",
            work / "dump.npz"]
    if duration_s is not None:
        args += ["--duration", str(duration_s)]
    fc_cmd = [*FC, "--link", "zenoh", "--connect", f"tcp/127.0.0.1:{port}", "--hil-file", hil_file, "--max-s", "600"]
    with _Procs(work) as procs:
        sim = procs.start("sim", [*TAILHOOK, *args])
        fc = procs.start("fc1", fc_cmd)
        watch = _ZenohWatch(port)
        try:
            if not watch.wait_until(at_s, sim, START_S + at_s * 3):
                raise RuntimeError(f"the run did not reach t = {at_s:g} s (simulator exit code {sim.poll()}): "
                                   f"{_stderr(sim)[-600:]}")
            t_fault = watch.t_s
            say(f"  at t = {t_fault:.2f} s: the fault")
            act(procs, fc, fc_cmd)
            t_end = time.monotonic() + 120.0
            while sim.poll() is None and time.monotonic() < t_end:
                watch.poll()
                time.sleep(0.02)
            rc = _wait(sim, 1.0)
            time.sleep(0.2)
            watch.poll()
        finally:
            watch.close()
        return _summary(sim), watch.events, t_fault, _stderr(sim), rc


def _t(t_s) -> str:
    return "-" if t_s is None else f"{t_s:.3f}"


def fc_killed_restarted(work: Path, say=print, at_s: float = 12.0, gap_s: float = 1.0) -> dict:
    """The controller SIGKILLed at t = at_s of a real-time run to the trap; a new one started gap_s
    later. The run goes on with the last controls held, the new controller's are taken (controls
    restored), and the run ends with the trap. at_s = 12 s is mid-descent (the glide path is captured
    at 4.5 s, the threshold reached at 23 s). A new controller answers about 2 s after its start, so
    the controls are held about 3 s: mid-descent the aircraft flies on from that (a hold of up to
    4 s at 12 s still ends in a trap, flown in-process), but not right after the capture (held 3.2 s
    from 8 s it flies into the sea short of the ramp)."""
    def act(procs, fc, fc_cmd):
        os.killpg(fc.pid, signal.SIGKILL)
        fc.wait(10)
        time.sleep(gap_s)
        procs.start("fc2", fc_cmd)

    res, events, t_kill, err, rc = _zenoh_fault(work, say, "rom", None, at_s, act)
    c = _Checks()
    if not c("the run printed its summary", res is not None):
        return _result(c, True, f"no summary (exit code {rc}): {err[-400:]}")
    stale, restored = _stale_story(events, t_kill)
    st = res["stale_controls"]
    c("the run finished with a trap (outcome stopped)", res["outcome"] == "stopped" and res.get("engaged"))
    c("a stale-controls episode in the JSON", st["episodes"] >= 1 and st["frames"] >= 0.8 * gap_s * 1000)
    c("the 'controls stale' event after the kill", stale is not None)
    c("the 'controls restored' event once the new controller answered", restored is not None)
    c("no traceback", "Traceback" not in err)
    facts = (f"killed at t = {t_kill:.2f} s, stale from {_t(stale)} s, restored at {_t(restored)} s; outcome "
             f"{res['outcome']}, wire {res.get('wire')}, stopping distance {_t(res.get('stopping_distance_m'))} m; "
             f"stale episodes {st['episodes']}, {st['frames']} frames; controls accepted "
             f"{res['link_counters']['controls']['accepted']}; lateness max {res['timing']['lateness_us_max']:.0f} us, "
             f"overruns {res['timing']['overruns']}")
    return _result(c, False, facts)


def link_stalled_1s(work: Path, say=print, at_s: float = 3.0, stall_s: float = 1.0) -> dict:
    """The controller stopped (SIGSTOP) for stall_s at t = at_s, then continued: a stale episode,
    then the controls restored, and the loop kept its pace meanwhile (nothing blocks on the stalled
    peer)."""
    def act(procs, fc, fc_cmd):
        os.killpg(fc.pid, signal.SIGSTOP)
        time.sleep(stall_s)
        os.killpg(fc.pid, signal.SIGCONT)

    res, events, t_stop, err, rc = _zenoh_fault(work, say, "none", at_s + 5.0, at_s, act)
    c = _Checks()
    if not c("the run printed its summary", res is not None):
        return _result(c, True, f"no summary (exit code {rc}): {err[-400:]}")
    stale, restored = _stale_story(events, t_stop)
    st, tm = res["stale_controls"], res["timing"]
    c("the run reached its duration", res["outcome"] == "duration reached")
    c("a stale-controls episode in the JSON", st["episodes"] >= 1 and st["frames"] >= 0.5 * stall_s * 1000)
    c("the 'controls stale' event during the stall", stale is not None)
    c("the 'controls restored' event after it", restored is not None)
    c("the episode about as long as the stall (0.5-4 x)",
      stale is not None and restored is not None and 0.5 * stall_s <= restored - stale <= 4 * stall_s)
    c("the loop kept its pace (lateness under 250 ms)", tm["lateness_us_max"] < 250_000)
    c("no traceback", "Traceback" not in err)
    facts = (f"stopped at t = {t_stop:.2f} s for {stall_s:g} s; stale from {_t(stale)} s, restored at "
             f"{_t(restored)} s; "
             f"outcome {res['outcome']}; stale episodes {st['episodes']}, {st['frames']} frames; lateness max "
             f"{tm['lateness_us_max']:.0f} us, overruns {tm['overruns']}")
    return _result(c, False, facts)


# -- UDP: loss and reordering on the ArduPilot link ----------------------------------------------

class UdpProxy(threading.Thread):
    """A UDP relay between clients (who send to `port`) and a server port on 127.0.0.1. Each way,
    of the datagrams that come: a fraction `loss` is dropped; a fraction `reorder` is held back and
    sent right after the next one that goes that way (or after hold_s, if none comes). Seeded.
    counters: per way ("up": to the server, "down": to the client) in, dropped, held, reordered
    (sent after a later one), delayed (sent after hold_s), out."""

    def __init__(self, server_port: int, loss: float = 0.1, reorder: float = 0.1, hold_s: float = 0.02,
                 seed: int = 1):
        super().__init__(name="udp-proxy", daemon=True)
        self.server = ("127.0.0.1", server_port)
        self.loss, self.reorder, self.hold_s = loss, reorder, hold_s
        self.rng = random.Random(seed)
        self.front = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.front.bind(("127.0.0.1", 0))
        self.port = self.front.getsockname()[1]
        self.back = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.back.bind(("127.0.0.1", 0))
        self.client = None
        self.counters = {way: dict.fromkeys(("in", "dropped", "held", "reordered", "delayed", "out"), 0)
                         for way in ("up", "down")}
        self._held = {"up": None, "down": None}  # (data, time held)
        self._halt = threading.Event()

    def _send(self, way: str, data: bytes) -> None:
        try:
            if way == "up":
                self.back.sendto(data, self.server)
            elif self.client is not None:
                self.front.sendto(data, self.client)
            self.counters[way]["out"] += 1
        except OSError:  # the server not (or no longer) there: as good as lost
            pass

    def _pass(self, way: str, data: bytes) -> None:
        c = self.counters[way]
        c["in"] += 1
        r = self.rng.random()
        if r < self.loss:
            c["dropped"] += 1
            return
        if r < self.loss + self.reorder and self._held[way] is None:
            c["held"] += 1
            self._held[way] = (data, time.monotonic())
            return
        self._send(way, data)
        if self._held[way] is not None:
            c["reordered"] += 1
            self._send(way, self._held[way][0])
            self._held[way] = None

    def run(self) -> None:
        sel = selectors.DefaultSelector()
        sel.register(self.front, selectors.EVENT_READ, "up")
        sel.register(self.back, selectors.EVENT_READ, "down")
        while not self._halt.is_set():
            for key, _ in sel.select(timeout=self.hold_s / 2):
                try:
                    data, addr = key.fileobj.recvfrom(65536)
                except OSError:  # an ICMP error of an earlier send (the server not listening yet)
                    continue
                if key.data == "up":
                    self.client = addr
                self._pass(key.data, data)
            now = time.monotonic()
            for way, held in self._held.items():
                if held is not None and now - held[1] >= self.hold_s:
                    self.counters[way]["delayed"] += 1
                    self._send(way, held[0])
                    self._held[way] = None
        sel.close()

    def stop(self) -> None:
        self._halt.set()
        self.join(5.0)
        self.front.close()
        self.back.close()


class ArduPilotClient(threading.Thread):
    """An ArduPilot-style client of the JSON link, after tools/reference_fc.py --link ardupilot: the
    reference law at the link's period flies the approach from each new state's observation, and
    each new state is answered with one 16-channel servo packet (the commands mapped to whole-µs
    PWM, the frame counter one up). What a lossy link needs: with no answer within resend_s the
    same packet goes again (the same counter: the simulator ignores it as a duplicate if it had
    it); a state that comes again (the simulator sent it again: our answer was lost) is answered
    with the same packet; an older state (held back on the way) is ignored. `last`: the newest
    state received."""

    def __init__(self, port: int, hil_file: Path, resend_s: float = 0.02, max_s: float = 300.0):
        super().__init__(name="ardupilot-client", daemon=True)
        self.port, self.hil_file, self.resend_s, self.max_s = port, hil_file, resend_s, max_s
        self.answered = self.resent = self.repeats = self.older = 0
        self.last: dict | None = None
        self.error: str | None = None
        self._halt = threading.Event()

    def run(self) -> None:
        try:
            self._fly()
        except Exception as exc:  # reported by the fault
            self.error = f"{type(exc).__name__}: {exc}"

    def _fly(self) -> None:
        from ..config import load_config, load_hil_settings
        from ..control.interface import N_CMD
        from ..control.reference_law import law_step
        from ..links.ardupilot_link import MAGIC_16, MAPPED
        from ..scenario.build import build_approach

        cfg, settings = load_config(), load_hil_settings(self.hil_file)
        period = settings["rates"]["link_divisor"] * cfg.scenario["approach"]["dt_s"]
        sim = build_approach(cfg)
        law, state, cmd = sim.law, sim.law_state, sim.state.cmd.copy()
        maps = [settings["ardupilot"][name] for name in MAPPED]
        pwm, count = [1500] * 16, 0

        def packet() -> bytes:
            for (ch, p_lo, p_hi, c_lo, c_hi), value in zip(maps, cmd[:N_CMD]):
                pwm[int(ch) - 1] = int(round(p_lo + (value - c_lo) / (c_hi - c_lo) * (p_hi - p_lo)))
            return struct.pack("<HHI16H", MAGIC_16, int(round(1.0 / period)), count, *pwm)

        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        sock.settimeout(self.resend_s)
        target = ("127.0.0.1", self.port)
        count += 1
        out = packet()
        sock.sendto(out, target)
        last_t, heard = -1.0, time.monotonic()
        t_end = time.monotonic() + self.max_s
        try:
            while not self._halt.is_set() and time.monotonic() < t_end:
                try:
                    msg = json.loads(sock.recv(65536))
                except (socket.timeout, ConnectionRefusedError):
                    if self.answered and time.monotonic() - heard > 3.0:
                        break  # the simulator has ended
                    self.resent += 1
                    sock.sendto(out, target)
                    continue
                heard = time.monotonic()
                t = msg["timestamp"]
                if t < last_t:
                    self.older += 1
                    continue
                if t == last_t:
                    self.repeats += 1
                    sock.sendto(out, target)
                    continue
                last_t, self.last = t, msg
                self.answered += 1
                th = msg["tailhook"]
                if th["phase"] == "airborne":
                    law_step(law, state, np.asarray(th["obs"], float), period, cmd)
                count += 1
                out = packet()
                sock.sendto(out, target)
        finally:
            sock.close()

    def stop(self) -> None:
        self._halt.set()
        self.join(10.0)


def _ardupilot_run(work: Path, name: str, loss: float, reorder: float, duration_s: float) -> dict:
    """One lockstep run over the ArduPilot link through the proxy: the summary, the proxy's and
    the client's counters, the client's last state."""
    sub = work / name
    sub.mkdir(parents=True, exist_ok=True)
    port = free_port(socket.SOCK_DGRAM)
    hil_file = _settings_file(sub, ap_port=port)
    proxy = UdpProxy(port, loss=loss, reorder=reorder, seed=2026)
    proxy.start()
    client = ArduPilotClient(proxy.port, hil_file)
    try:
        with _Procs(sub) as procs:
            sim = procs.start("sim", [*TAILHOOK, "hil", "--link", "ardupilot", "--lockstep", "--backend", "none",
                                      "--duration", str(duration_s), "--json", "--hil-file", hil_file,
                                      "--dump", sub / "dump.npz"])
            client.start()
            rc = _wait(sim, START_S + 120.0)
            summary, err = _summary(sim), _stderr(sim)
    finally:
        client.stop()
        proxy.stop()
    return {"summary": summary, "rc": rc, "stderr": err, "proxy": proxy.counters, "client": client}


def udp_loss_reorder(work: Path, say=print, loss: float = 0.1, reorder: float = 0.1, duration_s: float = 4.0) -> dict:
    """Lockstep over the ArduPilot JSON link (UDP) through UdpProxy, loss and reorder each way:
    the run reaches its end, with the same final state as a loss-free run of the same client (the
    same commands at the same frames: nothing lost, nothing doubled), and the counters show the
    loss (the proxy's drops, the simulator's duplicates)."""
    say("  loss-free run")
    ref = _ardupilot_run(work, "loss_free", 0.0, 0.0, duration_s)
    say(f"  {loss:.0%} loss, {reorder:.0%} held back, each way")
    run = _ardupilot_run(work, "lossy", loss, reorder, duration_s)
    c = _Checks()
    res, base = run["summary"], ref["summary"]
    c("the loss-free run reached its end", base is not None and base["outcome"] == "duration reached")
    if not c("the lossy run printed its summary", res is not None):
        return _result(c, True, f"no summary (exit code {run['rc']}): {run['stderr'][-400:]}")
    lc, px, cl = res["link_counters"], run["proxy"], run["client"]
    c("the lossy run reached its end", res["outcome"] == "duration reached"
      and abs(res["sim_s"] - duration_s) < 1e-6)
    c("the client flew without error", cl.error is None and ref["client"].error is None)
    same = (cl.last is not None and ref["client"].last is not None
            and all(cl.last[k] == ref["client"].last[k] for k in ("timestamp", "position", "velocity", "quaternion")))
    c("the final state equals the loss-free run's", same)
    c("the proxy dropped and reordered datagrams each way",
      all(px[w]["dropped"] > 0 and px[w]["reordered"] + px[w]["delayed"] > 0 for w in ("up", "down")))
    c("the simulator counted the client's repeats as duplicates", lc["duplicates"] > 0)
    c("no late or repeated packet taken for a restart, none rejected",
      lc["resets"] == 0 and lc["controls"]["rejected"] == {})
    c("no traceback", "Traceback" not in run["stderr"])
    facts = (f"outcome {res['outcome']} at {res['sim_s']:.3f} s, {res['wall_s']:.1f} s wall (loss-free "
             f"{base['wall_s'] if base else float('nan'):.1f} s); proxy up {px['up']}, down {px['down']}; simulator "
             f"accepted {lc['controls']['accepted']}, late {lc['controls'].get('late')}, duplicates "
             f"{lc['duplicates']}, resets {lc['resets']}; client "
             f"answered {cl.answered}, resent {cl.resent}, repeats {cl.repeats}, older {cl.older}; final state "
             f"{'identical to' if same else 'DIFFERENT from'} the loss-free run's")
    return _result(c, not same, facts)


# -- sweeps: a worker killed -----------------------------------------------------------------------

def _descendants(pid: int) -> list[tuple[int, str]]:
    """(pid, command line) of every descendant of pid (psutil where installed, else /proc)."""
    try:
        import psutil
    except ImportError:
        psutil = None
    if psutil is not None:
        out = []
        try:
            for p in psutil.Process(pid).children(recursive=True):
                try:
                    out.append((p.pid, " ".join(p.cmdline())))
                except psutil.Error:
                    pass
        except psutil.Error:  # gone
            pass
        return out
    kids: dict[int, list[int]] = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                ppid = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            kids.setdefault(ppid, []).append(int(d.name))
    out, todo = [], [pid]
    while todo:
        for k in kids.get(todo.pop(), []):
            try:
                cmd = (Path("/proc") / str(k) / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            except OSError:
                continue
            out.append((k, cmd))
            todo.append(k)
    return out


def _workers(pid: int, marker: str = "") -> list[int]:
    """The worker processes under pid: its descendants whose command line holds marker, but not
    multiprocessing's resource tracker."""
    return [k for k, cmd in _descendants(pid) if marker in cmd and "resource_tracker" not in cmd]


def _done_files(out: Path) -> list[Path]:
    """The run files under their final names (not the temporary .*.tmp)."""
    if not (out / "runs").is_dir():
        return []
    return sorted(p for p in (out / "runs").glob("*.h5") if not p.name.startswith("."))


def _check_dataset(out: Path, complete: bool) -> tuple[list[str], dict | None]:
    """What is wrong with a dataset directory: every file under a final name whole (run files
    verify, the manifest and the index read), no run recorded failed, and, with complete, every run
    of the sweep done (`tailhook datagen --info` and each run file's checksum). (problems, info)."""
    import h5py

    from rom.dataset import DatasetError, load_manifest, run_file, verify_run

    problems = []
    for path in _done_files(out):
        try:
            verify_run(path)
        except DatasetError as exc:
            problems.append(f"half-written {path.name}: {exc}")
    try:
        man = load_manifest(out)
    except DatasetError as exc:
        return problems + [str(exc)], None
    if (out / "dataset.h5").exists():
        try:
            with h5py.File(out / "dataset.h5", "r") as fh:
                list(fh["runs"])
        except (OSError, KeyError) as exc:
            problems.append(f"dataset.h5 unreadable: {exc}")
    if man is None:
        return problems + (["no manifest.json"] if complete else []), None
    for rid, r in man["runs"].items():
        if r["status"] == "failed":
            problems.append(f"{rid} recorded failed: {r['error']}")
        elif r["status"] == "done":
            try:
                if verify_run(run_file(out, rid), rid) != r["checksum"]:
                    problems.append(f"{rid}: its file's checksum is not the manifest's")
            except DatasetError as exc:
                problems.append(f"{rid} done in the manifest, but {exc}")
    info = None
    if complete:
        r = subprocess.run([*TAILHOOK, "datagen", "--info", str(out), "--json"], cwd=ROOT, capture_output=True,
                           text=True, timeout=120)
        try:
            info = json.loads(r.stdout)
        except json.JSONDecodeError:
            return problems + [f"datagen --info failed ({r.returncode}): {r.stderr[-300:]}"], None
        if not (info["runs_done"] == info["runs_total"] == len(man["runs"]) and info["runs_failed"] == 0
                and info["runs_pending"] == 0):
            problems.append(f"datagen --info: {info['runs_done']} of {info['runs_total']} done, {info['runs_failed']} "
                            f"failed, {info['runs_pending']} pending")
        names = sorted(p.name for p in (out / "runs").iterdir())
        if names != sorted(f"{rid}.h5" for rid in man["runs"]):
            problems.append(f"runs/ holds {names}")
    return problems, info


def _datagen(procs: _Procs, name: str, out: Path, extra=(), **kw) -> subprocess.Popen:
    return procs.start(name, [*TAILHOOK, "datagen", "small", "--out", out, "--json", *extra], **kw)


def _kill_a_worker_mid_sweep(sweep: subprocess.Popen, out: Path, workers_of, timeout_s: float = 180.0):
    """Once a run file is there and runs are left, SIGKILL one worker process (workers_of() -> pids).
    Returns (pid killed, run files there then) or (None, n) if the sweep ended first."""
    t_end = time.monotonic() + timeout_s
    while time.monotonic() < t_end and sweep.poll() is None:
        done = len(_done_files(out))
        pids = workers_of()
        if done >= 1 and pids:
            if done >= 7:
                break
            os.kill(pids[0], signal.SIGKILL)
            return pids[0], done
        time.sleep(0.02)
    return None, len(_done_files(out))


def _sweep_outcome(c: _Checks, procs: _Procs, out: Path, first: subprocess.Popen, rc, extra=()) -> tuple[dict, str]:
    """After a sweep a fault hit: it completed, or it said what it did not run and the same
    command completes it. Returns (the last summary, facts)."""
    res = _summary(first)
    err = _stderr(first)
    c("the sweep exited by itself (no hang)", rc is not None)
    c("no traceback", "Traceback" not in err)
    c("its summary JSON", res is not None)
    facts = f"first datagen: exit code {rc}, {res and res['runs_done']} of {res and res['runs_total']} done"
    if res is None or res["runs_done"] != res["runs_total"]:
        c("a sweep not complete says so (exit code not 0)", rc not in (0, None))
        again = _datagen(procs, "datagen2", out, extra)
        rc2 = _wait(again, 300.0)
        res = _summary(again)
        c("the same command again completes it", rc2 == 0 and res is not None and res["runs_done"] == res["runs_total"])
        facts += f"; again: exit code {rc2}, {res and res['runs_done']} of {res and res['runs_total']} done"
    return res, facts


def sweep_worker_killed(work: Path, say=print) -> dict:
    """`tailhook datagen small --workers 2`; one worker process SIGKILLed mid-sweep (after the first
    run file, with runs left). Every run done in the end (again with the same command if the sweep
    said it was not complete), every file valid."""
    out = work / "dataset"
    c = _Checks()
    with _Procs(work) as procs:
        first = _datagen(procs, "datagen", out, ["--workers", "2"])
        killed, before = _kill_a_worker_mid_sweep(first, out, lambda: _workers(first.pid))
        c("a worker was killed mid-sweep", killed is not None)
        rc = _wait(first, 300.0)
        res, facts = _sweep_outcome(c, procs, out, first, rc, ["--workers", "2"])
        note = next((line for line in _stderr(first).splitlines() if "worker process died" in line), None)
    problems, info = _check_dataset(out, complete=True)
    c("every run done and valid", not problems)
    facts = f"worker {killed} killed with {before} run files written; {facts}; {note or 'no note'}" + (
        f"; problems: {problems}" if problems else "")
    return _result(c, bool(problems), facts)


def dask_worker_killed(work: Path, say=print) -> dict:
    """The small sweep on a Dask cluster of real processes (`dask scheduler`, `dask worker --nworkers
    2`, each worker under its nanny); one worker process SIGKILLed mid-sweep. Dask runs its task
    again elsewhere: every run done, every file valid."""
    out = work / "dataset"
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    c = _Checks()
    with _Procs(work) as procs:
        sched = procs.start("scheduler", [*DASK, "scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard"])
        workers = procs.start("workers", [*DASK, "worker", address, "--nworkers", "2", "--nthreads", "1",
                                          "--no-dashboard", "--host", "127.0.0.1"])
        t_end = time.monotonic() + START_S
        while _stderr(workers).count("Registered to") < 2:
            if time.monotonic() > t_end or workers.poll() is not None or sched.poll() is not None:
                raise RuntimeError(f"the Dask workers did not register: {_stderr(workers)[-600:]}")
            time.sleep(0.1)
        first = _datagen(procs, "datagen", out, ["--scheduler", address])
        # The worker processes (spawned by the nannies that `dask worker` runs), not the nannies.
        killed, before = _kill_a_worker_mid_sweep(first, out, lambda: _workers(workers.pid, "spawn_main"))
        c("a worker was killed mid-sweep", killed is not None)
        rc = _wait(first, 300.0)
        res, facts = _sweep_outcome(c, procs, out, first, rc, ["--scheduler", address])
    problems, info = _check_dataset(out, complete=True)
    c("every run done and valid", not problems)
    facts = f"worker {killed} killed with {before} run files written; {facts}" + (
        f"; problems: {problems}" if problems else "")
    return _result(c, bool(problems), facts)


# -- the disk full -------------------------------------------------------------------------------

@contextmanager
def _small_disk(path: Path, size: str):
    """A tmpfs of `size` mounted at path (unmounted at the end), or None where mounting is refused."""
    path.mkdir(parents=True, exist_ok=True)
    try:
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)], capture_output=True,
                           text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as exc:
        r = subprocess.CompletedProcess([], 1, "", str(exc))
    if r.returncode != 0:
        yield None, (r.stderr or r.stdout).strip()
        return
    try:
        yield path, ""
    finally:
        if subprocess.run(["umount", str(path)], capture_output=True).returncode != 0:
            subprocess.run(["umount", "-l", str(path)], capture_output=True)


def _remount(path: Path, size: str) -> bool:
    return subprocess.run(["mount", "-o", f"remount,size={size}", str(path)], capture_output=True).returncode == 0


def _fsize_limit(nbytes: int):
    """preexec_fn: no file of the child (and its children) may grow past nbytes (EFBIG)."""
    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, nbytes))
    return limit


def disk_full(work: Path, say=print) -> dict:
    """(a) `tailhook fly --rrd DIR/x.rrd` on a full disk: a non-zero exit, a clear error naming the
    file, no traceback, nothing under x.rrd; (b) `tailhook datagen small --out DIR/ds` there: a
    non-zero exit, a clear error naming the file, no traceback, every file under a final name whole
    and no run recorded failed; the same command once there is space completes the dataset."""
    c = _Checks()
    disk = work / "disk"
    with _small_disk(disk, SMALL_DISK) as (mounted, why), _Procs(work) as procs:
        how = f"tmpfs of {SMALL_DISK}" if mounted else f"RLIMIT_FSIZE (mount refused: {why})"
        kw = lambda what: {} if mounted else {"preexec_fn": _fsize_limit(FSIZE_LIMIT[what])}  # noqa: E731
        full = "No space left on device" if mounted else "File too large"
        # (a) the .rrd of a fly run
        rrd = disk / "x.rrd"
        fly = procs.start("fly", [*TAILHOOK, "fly", "--rrd", rrd, "--json"], **kw("rrd"))
        rc = _wait(fly, START_S)
        err = _stderr(fly)
        c("rrd: the command failed (exit code not 0)", rc not in (0, None))
        c("rrd: a clear error naming the file", f"--rrd {rrd}: the recording could not be written" in err)
        c("rrd: no traceback", "Traceback" not in err)
        c("rrd: nothing under the final name", not rrd.exists())
        facts = f"{how}; rrd: exit code {rc}, '{(err.strip().splitlines() or [''])[-1][:160]}'"
        for p in disk.iterdir():
            p.unlink() if p.is_file() else shutil.rmtree(p)
        # (b) a sweep's dataset
        out = disk / "ds"
        first = _datagen(procs, "datagen", out, ["--workers", "1"], **kw("dataset"))
        rc = _wait(first, 300.0)
        err = _stderr(first)
        written = [p.name for p in _done_files(out)]
        problems, _ = _check_dataset(out, complete=False)
        c("dataset: the sweep failed (exit code not 0)", rc not in (0, None))
        c("dataset: a clear error naming the file", "could not be written" in err and str(out) in err and full in err)
        c("dataset: no traceback", "Traceback" not in err)
        c("dataset: every file under a final name whole, no run recorded failed", not problems)
        facts += (f"; dataset: exit code {rc}, {len(written)} run files written, "
                  f"'{(err.strip().splitlines() or [''])[-1][:200]}'" + (f", problems {problems}" if problems else ""))
        # space: the same command completes it
        if mounted:
            c("dataset: the disk made larger", _remount(disk, "64m"))
        again = _datagen(procs, "datagen2", out, ["--workers", "1"])
        rc2 = _wait(again, 300.0)
        res = _summary(again)
        problems, _ = _check_dataset(out, complete=True)
        c("dataset: with space the same command completes it",
          rc2 == 0 and res is not None and res["runs_done"] == res["runs_total"])
        c("dataset: every run done and valid", not problems)
        facts += f"; with space: exit code {rc2}, {res and res['runs_done']} of {res and res['runs_total']} done" + (
            f", problems {problems}" if problems else "")
    return _result(c, bool(problems), facts)


def disk_full_hil_rrd(work: Path, say=print) -> dict:
    """`tailhook hil --link builtin --lockstep --rrd DIR/h.rrd` on a full disk (the view's logger
    process writes the file): the command must say the recording was not written (a non-zero exit
    or a clear error), without a traceback, and leave nothing under h.rrd."""
    c = _Checks()
    disk = work / "disk"
    with _small_disk(disk, "256k") as (mounted, why), _Procs(work) as procs:
        if not mounted:  # RLIMIT_FSIZE would also refuse the view's shared-memory ring (a file in /dev/shm)
            raise RuntimeError(f"this fault needs a tmpfs, and mounting one was refused: {why}")
        rrd = disk / "h.rrd"
        sim = procs.start("hil", [*TAILHOOK, "hil", "--link", "builtin", "--lockstep", "--backend", "none",
                                  "--duration", "5", "--rrd", rrd, "--json", "--dump", work / "dump.npz"])
        rc = _wait(sim, START_S)
        err = _stderr(sim)
        res = _summary(sim)
        c("the run's summary", res is not None)
        c("nothing under the final name", not rrd.exists())
        c("the command says the recording was not written (exit code not 0, the error naming the file)",
          rc not in (0, None) and f"--rrd {rrd}: the recording could not be written" in err
          and f"recording: {rrd}" not in err)
        c("no traceback", "Traceback" not in err)
    facts = (f"tmpfs of 256k; exit code {rc}; stderr says "
             f"{'recording: ' + str(rrd) if f'recording: {rrd}' in err else 'no recording line'}"
             f"{', with a traceback' if 'Traceback' in err else ''}")
    return _result(c, res is None, facts)


# -- SIGTERM -----------------------------------------------------------------------------------------

def _rrd_readable(path: Path) -> tuple[bool, str]:
    import warnings

    from rerun.chunk import RrdReader

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a file without its footer is only warned about
            n = sum(1 for _ in RrdReader(str(path)).stream())
    except Exception as exc:
        return False, f"{type(exc).__name__}: {str(exc)[:200]}"
    return n > 0, f"{n} chunks"


def _sigterm(work: Path, say, group: bool, sig=signal.SIGTERM) -> dict:
    port = free_port()
    hil_file = _settings_file(work, zenoh_port=port)
    rrd = work / "hil.rrd"
    with _Procs(work) as procs:
        sim = procs.start("sim", [*TAILHOOK, "hil", "--link", "zenoh", "--backend", "none", "--rrd", rrd, "--json",
                                  "--hil-file", hil_file, "--dump", work / "dump.npz"])
        procs.start("fc", [*FC, "--link", "zenoh", "--connect", f"tcp/127.0.0.1:{port}", "--hil-file", hil_file,
                           "--max-s", "300"])
        if not _wait_for_text(sim, "glide path captured", START_S + 60):  # the loop runs, its handlers in place
            raise RuntimeError(f"the run did not get going: {_stderr(sim)[-600:]}")
        if group:
            os.killpg(sim.pid, sig)
        else:
            sim.send_signal(sig)
        rc = _wait(sim, 30.0)  # the run ends at once; the view's logger then sends what is left
        res, err = _summary(sim), _stderr(sim)
    c = _Checks()
    name = signal.Signals(sig).name
    c(f"the run ended on {name} (within 30 s)", rc is not None)
    c(f"its summary JSON (outcome interrupted ({name}))", res is not None and res["outcome"] == f"interrupted ({name})"
      and res["timing"]["frames"] > 0 and res["sim_s"] > 0)
    readable, what = _rrd_readable(rrd) if rrd.exists() else (False, "no file")
    c("the .rrd under its name, whole and readable", rrd.exists() and readable)
    c("no .rrd.partial left", not rrd.with_name(rrd.name + ".partial").exists())
    c("no traceback", "Traceback" not in err)
    facts = (f"{name} to the {'process group' if group else 'process'}; exit code {rc}; outcome "
             f"{res and res['outcome']} at {res and res['sim_s']} s; rrd: {what}"
             f"{'; .partial left' if rrd.with_name(rrd.name + '.partial').exists() else ''}")
    return _result(c, res is None or not readable, facts)


def sigterm(work: Path, say=print) -> dict:
    """SIGTERM to `tailhook hil` (Zenoh, the reference controller) mid-approach: the run ends with
    its summary JSON, and its --rrd recording is complete and readable under its name."""
    return _sigterm(work, say, group=False)


def sigterm_group(work: Path, say=print) -> dict:
    """SIGTERM to the process group of `tailhook hil` (the loop and the view's logger process alike,
    as a service manager's stop would): the same as sigterm."""
    return _sigterm(work, say, group=True)


FAULTS = {
    "fc_killed_restarted": fc_killed_restarted,
    "link_stalled_1s": link_stalled_1s,
    "udp_loss_reorder": udp_loss_reorder,
    "sweep_worker_killed": sweep_worker_killed,
    "dask_worker_killed": dask_worker_killed,
    "disk_full": disk_full,
    "disk_full_hil_rrd": disk_full_hil_rrd,
    "sigterm": sigterm,
    "sigterm_group": sigterm_group,
}


def run_faults(out_dir: Path, names=None, say=print) -> dict:
    """Each fault named (default: all of FAULTS) in out_dir/<name>; the figure: faults survived of
    those tried, and with data lost."""
    out_dir = Path(out_dir)
    unknown = [n for n in names or () if n not in FAULTS]
    if unknown:
        raise ConfigError(f"fault {unknown[0]!r}: expected one of {', '.join(FAULTS)}")
    rows = []
    for name in names or list(FAULTS):
        work = out_dir / name
        if work.exists():
            shutil.rmtree(work)
        work.mkdir(parents=True)
        say(f"fault {name}")
        t0 = time.perf_counter()
        try:
            row = FAULTS[name](work, say)
        except Exception as exc:  # the fault could not be done as planned: not survived, loss unknown
            row = {"survived": False, "data_lost": None, "detail": f"{type(exc).__name__}: {exc}"}
        row = {"name": name, **row, "wall_s": time.perf_counter() - t0}
        say(f"  {'survived' if row['survived'] else 'NOT SURVIVED'}{', DATA LOST' if row['data_lost'] else ''} "
            f"({row['wall_s']:.1f} s): {row['detail']}")
        rows.append(row)
    return {"faults": rows, "tried": len(rows), "survived": sum(r["survived"] for r in rows),
            "data_lost": sum(bool(r["data_lost"]) for r in rows)}
