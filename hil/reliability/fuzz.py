"""Fuzzing every decoder that takes outside bytes: the Zenoh controls payload, MAVLink frames on the
PX4 link and the pilot's MANUAL_CONTROL input, ArduPilot servo packets, the configuration TOML files
(hil.toml and the model's), sweep files, HDF5 run files and ROM artifacts (as bytes, and as
well-formed files whose checksum is made right for a hostile layout, so that the checks behind the
checksum are reached too).

Each target is set up once (a socket bound on 127.0.0.1, a scratch directory) and then fed inputs:
it must either accept one (and what it returns must hold its invariants: commands finite and within
their limits) or refuse it with its own clear error (`clean`); anything else, an exception of another
type or a broken invariant, is a crash. Two engines: `mutate`, seeded byte mutations of valid seeds
(bit flips, byte sets to interesting values, cuts, repeats, splices; no dependency), and `atheris`,
coverage-guided (libFuzzer), run per target in a subprocess (hil/reliability/atheris_main.py).
"""

from __future__ import annotations

import json
import os
import random
import shutil
import signal
import socket
import struct
import tempfile
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..config import DATA_DIR, ConfigError
from .faults import free_port

ENGINES = ("mutate", "atheris")
INTERESTING = (0, 1, 0x7F, 0x80, 0xFF, 0x00, 0x20, 0x22, 0x2C, 0x3D, 0x5B, 0x7B, 0xFD, 0xFE)


@dataclass(frozen=True)
class Target:
    """One decoder: what it reads, the errors with which it may refuse an input, its valid seeds,
    and `make(scratch) -> (feed(data), close())`, the decoder set up once."""
    name: str
    what: str
    clean: tuple
    seeds: Callable[[Path], list[bytes]]
    make: Callable[[Path], tuple[Callable[[bytes], None], Callable[[], None]]]


class InvariantError(AssertionError):
    """An accepted input that broke what the decoder promises."""


class HangError(RuntimeError):
    """An input the decoder took more than HANG_S over."""


class Refused(Exception):
    """A link's decoder refused the input (it counts refusals instead of raising)."""


HANG_S = 10
PROBE_S = 3.0  # the HDF5 probe's deadline while fuzzing (rom/hdf5_probe.py; 20 s otherwise): below HANG_S


def _on_alarm(signum, frame):
    raise HangError(f"no answer in {HANG_S} s")


def _limits():
    from ..config import load_config
    from ..runtime.session import command_limits

    return command_limits(load_config())


def _check_cmd(cmd: np.ndarray, lo: np.ndarray, hi: np.ndarray, slack: float = 1e-6) -> None:
    if cmd.shape != lo.shape or not np.all(np.isfinite(cmd)):
        raise InvariantError(f"accepted commands {cmd!r} are not {lo.shape[0]} finite numbers")
    if np.any(cmd < lo - slack * (hi - lo)) or np.any(cmd > hi + slack * (hi - lo)):
        raise InvariantError(f"accepted commands {cmd.tolist()} outside [{lo.tolist()}, {hi.tolist()}]")


# -- the link decoders -------------------------------------------------------------------------

def _zenoh_seeds(_scratch: Path) -> list[bytes]:
    from ..links.payloads import SCHEMA

    msg = {"schema": SCHEMA, "frame": 12, "elevator_rad": -0.05, "aileron_rad": 0.01, "rudder_rad": 0.0,
           "flap_rad": 0.2, "throttle": 0.6}
    return [json.dumps(msg).encode(), json.dumps(dict(msg, frame=0, throttle=1)).encode()]


def _zenoh_make(_scratch: Path):
    from ..links.payloads import decode_controls

    lo, hi = _limits()

    def feed(data: bytes) -> None:
        frame, cmd = decode_controls(data, lo, hi)
        if not isinstance(frame, int) or frame < 0:
            raise InvariantError(f"accepted frame {frame!r}")
        _check_cmd(cmd, lo, hi)
    return feed, lambda: None


def _mavlink(signing_key: bytes | None = None):
    os.environ["MAVLINK20"] = "1"
    from pymavlink import mavutil

    mavutil.set_dialect("common")
    mav = mavutil.mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    if signing_key is not None:
        mav.signing.secret_key, mav.signing.sign_outgoing, mav.signing.link_id = signing_key, True, 0
    return mavutil.mavlink, mav


def _px4_seeds(_scratch: Path) -> list[bytes]:
    ml, mav = _mavlink()
    out = [mav.hil_actuator_controls_encode(1000, [0.1, -0.2, 0.0, 0.6] + [0.0] * 12, 129, 1).pack(mav),
           mav.heartbeat_encode(ml.MAV_TYPE_GCS, ml.MAV_AUTOPILOT_PX4, 0, 0, 0).pack(mav)]
    _, signed = _mavlink(bytes(range(32)))
    out.append(signed.hil_actuator_controls_encode(2000, [0.0] * 16, 129, 1).pack(signed))
    return out + [out[0] + out[1]]


def _settings_with(**ports) -> dict:
    from ..config import load_hil_settings

    s = load_hil_settings()
    for section, port in ports.items():
        s[section]["port" if section != "pilot" else "mavlink_port"] = port
    return s


def _px4_make(_scratch: Path):
    """The PX4 link's own receive path: its MAVLink parser (pymavlink, robust parsing, as the link's
    connection sets it) and its message check (Px4Link._take), with signing required."""
    from ..links.px4_link import Px4Link

    lo, hi = _limits()
    s = _settings_with(px4=free_port())
    s["px4"]["signing_key_hex"] = bytes(range(32)).hex()
    link = Px4Link(s, lo, hi)
    mav = link.conn.mav

    def feed(data: bytes) -> None:
        before = sum(link.rejected.values())
        for b in data:
            msg = mav.parse_char(bytes([b]))
            if msg is not None:
                link._take(msg)
        if link.last is not None:
            _check_cmd(link.last[0], lo, hi)
        if sum(link.rejected.values()) > before:
            raise Refused
    return feed, link.close


def _manual_seeds(_scratch: Path) -> list[bytes]:
    _, mav = _mavlink()
    return [mav.manual_control_encode(1, -500, 250, 700, -1000, 1).pack(mav),
            mav.manual_control_encode(1, 0, 0, 0, 0, 0).pack(mav)]


def _manual_make(_scratch: Path):
    """The pilot's MANUAL_CONTROL input: its parser and message check (ManualControlInput._take)."""
    from ..pilot.inputs import ManualControlInput

    s = _settings_with(pilot=free_port(socket.SOCK_DGRAM))["pilot"]
    src = ManualControlInput(s, say=lambda m: None)
    mav = src.conn.mav

    def feed(data: bytes) -> None:
        before = src.counters["rejected"]
        for b in data:
            try:
                msg = mav.parse_char(bytes([b]))
            except Exception:  # noqa: BLE001 -- the input's own rule: pymavlink's raise is a refused datagram
                src.counters["rejected"] += 1
                continue
            if msg is not None:
                src._take(msg)
        st = src.stick
        if not (np.all(np.isfinite(st)) and np.all(np.abs(st[:3]) <= 1.0) and 0.0 <= st[3] <= 1.0):
            raise InvariantError(f"stick {st.tolist()} outside its range")
        if src.counters["rejected"] > before:
            raise Refused
    return feed, src.close


def _servo_seeds(_scratch: Path) -> list[bytes]:
    from ..links.ardupilot_link import FORMATS, MAGIC_16, MAGIC_32

    return [FORMATS[MAGIC_16].pack(MAGIC_16, 400, 7, *([1500] * 16)),
            FORMATS[MAGIC_32].pack(MAGIC_32, 1000, 9, *([1000, 2000] * 16))]


def _servo_make(_scratch: Path):
    """The ArduPilot link's servo-packet path (decode_servo, the PWM mapping: ArduPilotLink._take)."""
    from ..links.ardupilot_link import ArduPilotLink

    lo, hi = _limits()
    link = ArduPilotLink(_settings_with(ardupilot=free_port(socket.SOCK_DGRAM)), lo, hi)

    def feed(data: bytes) -> None:
        before = sum(link.rejected.values())
        link._take(data, ("127.0.0.1", 9))
        if link.last is not None:
            _check_cmd(link.last[0], lo, hi)
        if sum(link.rejected.values()) > before:
            raise Refused
    return feed, link.sock.close


# -- the file decoders -------------------------------------------------------------------------

def _file_feed(path: Path, read: Callable[[Path], object]):
    def feed(data: bytes) -> None:
        path.write_bytes(data)
        read(path)
    return feed


def _hil_toml_make(scratch: Path):
    from ..config import load_hil_settings

    return _file_feed(scratch / "hil.toml", load_hil_settings), lambda: None


def _model_toml_make(scratch: Path):
    """control.toml in a configuration directory (the others shipped), through load_config."""
    from ..config import load_config

    d = scratch / "config"
    d.mkdir(exist_ok=True)
    return _file_feed(d / "control.toml", lambda p: load_config(d)), lambda: None


def _sweep_make(scratch: Path):
    from ..datagen.sweep import load_sweep

    return _file_feed(scratch / "sweep.toml", lambda p: load_sweep(str(p))), lambda: None


def _tiny_run(path: Path) -> None:
    from rom.dataset import write_run

    write_run(path, "run0", {"kind": "landing", "summary": json.dumps({"outcome": "stopped"})},
              {"sink_rate_mps": 3.0}, {"t_s": np.linspace(0.0, 1.0, 11),
                                        "log": (np.arange(22.0).reshape(11, 2), ["a", "b"])}, {"time": "t_s"})


def _run_seeds(scratch: Path) -> list[bytes]:
    p = scratch / "seed_run.h5"
    _tiny_run(p)
    return [p.read_bytes()]


def _run_make(scratch: Path):
    from rom.dataset import read_run

    return _file_feed(scratch / "run0.h5", lambda p: read_run(p, "run0")), lambda: None


def _artifact_seeds(_scratch: Path) -> list[bytes]:
    return [(DATA_DIR / "ground_rom.h5").read_bytes()]


def _artifact_make(scratch: Path):
    """The shipped ROM's loader: load_artifact, then the runtime model built from it (hil.roms)."""
    from ..config import load_config
    from ..roms import load_rom

    cfg = load_config()
    return _file_feed(scratch / "rom.h5", lambda p: load_rom(p, cfg)), lambda: None


def _resign_artifact(path: Path) -> None:
    """Make a tampered artifact's checksum right again (what a hostile author would do)."""
    import h5py

    from rom.dataset import group_checksum

    with h5py.File(path, "r+") as fh:
        fh.attrs["checksum"] = group_checksum(fh)


def _artifact_structured_seeds(_scratch: Path) -> list[bytes]:
    """A description of hostile edits to the shipped artifact, as bytes: the mutation engine turns
    them into other edits (see _artifact_structured_make)."""
    return [bytes([0, 0, 0, 0]), bytes([1, 3, 2, 7]), bytes([2, 5, 1, 0, 3, 9])]


def _key_paths(node, prefix=()) -> list[tuple]:
    """Every key path into nested dicts and lists (lists by index)."""
    out = []
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for k, v in items:
        out.append((*prefix, k))
        out += _key_paths(v, (*prefix, k))
    return out


def _artifact_structured_make(scratch: Path):
    """The shipped artifact with its arrays edited by the input's bytes (each pair: which array, what
    to do: NaN or inf in it, its shape cut, grown or made 0-d, its dtype changed, the array dropped,
    meta fields changed), the checksum made right, then loaded as a ROM."""
    import h5py

    from ..config import load_config
    from ..roms import load_rom

    cfg = load_config()
    base = scratch / "base.h5"
    shutil.copy(DATA_DIR / "ground_rom.h5", base)
    with h5py.File(base, "r") as fh:
        names = sorted(f"components/{c}/{a}" for c in fh["components"] for a in fh["components"][c])
    path = scratch / "rom_edit.h5"

    def feed(data: bytes) -> None:
        shutil.copy(base, path)
        with h5py.File(path, "r+") as fh:
            for i in range(0, len(data) - 1, 2):
                name, op = names[data[i] % len(names)], data[i + 1] % 9
                if name not in fh:
                    continue
                arr = np.array(fh[name][()])
                del fh[name]
                if op == 0 and arr.size and arr.dtype.kind == "f":
                    arr.flat[data[i] % arr.size] = np.nan
                elif op == 1 and arr.size and arr.dtype.kind == "f":
                    arr.flat[-1] = np.inf
                elif op == 2 and arr.ndim:
                    arr = arr[:-1] if arr.shape[0] else arr
                elif op == 3:
                    arr = np.concatenate([arr.reshape(-1), arr.reshape(-1)]) if arr.size else np.zeros(3)
                elif op == 4:
                    arr = np.asarray(arr.reshape(-1)[0] if arr.size else 0.0)
                elif op == 5:
                    arr = arr.astype(np.int8)
                elif op == 6:
                    continue  # dropped
                elif op == 7:  # a meta field, at any depth, set to a value of another kind
                    meta = json.loads(fh.attrs["meta"])
                    paths = _key_paths(meta)
                    *parents, last = paths[(data[i] * 31 + i) % len(paths)]
                    node = meta
                    for k in parents:
                        node = node[k]
                    node[last] = [None, "x", -1, {}, [], [1.0]][(data[i] + i) % 6]
                    fh.attrs["meta"] = json.dumps(meta)
                elif op == 8 and arr.size:
                    arr = arr * 1e300
                fh.create_dataset(name, data=arr)
        _resign_artifact(path)
        load_rom(path, cfg)
    return feed, lambda: None


def _campaign_make(scratch: Path):
    from ..campaign.spec import load_campaign
    from ..config import load_config

    cfg = load_config()
    return _file_feed(scratch / "campaign.toml", lambda p: load_campaign(str(p), cfg)), lambda: None


def _campaign_tiny(scratch: Path):
    """A two-landing campaign (one chunk) and a chunk of made-up rows for it."""
    from ..campaign.landing import RESULTS
    from ..campaign.spec import SHIPPED_DIR, load_campaign

    path = scratch / "tiny_campaign.toml"
    path.write_text((SHIPPED_DIR / "small.toml").read_text().replace("landings = 24", "landings = 2")
                    .replace("chunk_landings = 4", "chunk_landings = 2"))
    campaign = load_campaign(str(path))
    rows = [{**{k: 1.5 for k in RESULTS}, "outcome": i, "wire": 1, "envelope_frames_outside": 0,
             "conditions_outside": 0, "error": None if i == 0 else "RuntimeError: no trim"} for i in range(2)]
    return campaign, rows


def _chunk_seeds(scratch: Path) -> list[bytes]:
    campaign, rows = _campaign_tiny(scratch)
    return [json.dumps({"digest": campaign.digest, "start": 0, "rows": rows}).encode()]


def _chunk_make(scratch: Path):
    """A campaign's chunk file on resume (read_chunk), and the table made from what it accepts."""
    from ..campaign.execute import read_chunk, read_table, write_table

    campaign, _ = _campaign_tiny(scratch)
    head = {"campaign": campaign.to_dict(), "code_version": "fuzz", "model_hash": "fuzz", "rom": "fuzz",
            "versions": {}}

    def feed(data: bytes) -> None:
        path = scratch / "chunk-00000.json"
        path.write_bytes(data)
        rows = read_chunk(path, campaign, range(0, 2))
        if rows is None:
            raise Refused("not a whole chunk of this campaign")
        write_table(scratch / "table.h5", campaign, head, rows)
        read_table(scratch / "table.h5")
    return feed, lambda: None


def _table_seeds(scratch: Path) -> list[bytes]:
    from ..campaign.execute import write_table

    campaign, rows = _campaign_tiny(scratch)
    head = {"campaign": campaign.to_dict(), "code_version": "fuzz", "model_hash": "fuzz", "rom": "fuzz",
            "versions": {}}
    write_table(scratch / "seed_table.h5", campaign, head, rows)
    return [(scratch / "seed_table.h5").read_bytes()]


def _table_make(scratch: Path):
    from ..campaign.execute import read_table
    from ..campaign.statistics import campaign_statistics

    return _file_feed(scratch / "landings.h5", lambda p: campaign_statistics(read_table(p))), lambda: None


def _toml_seed(path: Path) -> list[bytes]:
    return [path.read_bytes()]


def targets() -> dict[str, Target]:
    """Every decoder of outside bytes, by name (and this process's HDF5 probe deadline set to PROBE_S,
    so that a file libhdf5 hangs on is refused before the HANG_S watchdog)."""
    from rom.artifact import ArtifactError
    from rom.dataset import DatasetError
    from rom.hdf5_probe import PROBE

    PROBE.timeout_s = PROBE_S

    from ..campaign.spec import SHIPPED_DIR as CAMPAIGN_DIR
    from ..datagen.sweep import SHIPPED_DIR
    from ..links.payloads import PayloadError

    toml = lambda name: (lambda _s: _toml_seed(DATA_DIR / name))  # noqa: E731
    return {t.name: t for t in (
        Target("zenoh_controls", "Zenoh controls payload (decode_controls)", (PayloadError,), _zenoh_seeds,
               _zenoh_make),
        Target("px4_mavlink", "MAVLink frames on the PX4 link (parser + Px4Link._take, signing on)", (), _px4_seeds,
               _px4_make),
        Target("pilot_manual_control", "MAVLink MANUAL_CONTROL of the pilot input (parser + _take)", (),
               _manual_seeds, _manual_make),
        Target("ardupilot_servo", "ArduPilot servo packets (decode_servo + ArduPilotLink._take)", (), _servo_seeds,
               _servo_make),
        Target("hil_toml", "hil.toml (load_hil_settings)", (ConfigError,), toml("hil.toml"), _hil_toml_make),
        Target("model_toml", "control.toml in a configuration directory (load_config)", (ConfigError,),
               toml("control.toml"), _model_toml_make),
        Target("sweep_toml", "sweep files (load_sweep)", (ConfigError,),
               lambda _s: _toml_seed(SHIPPED_DIR / "small.toml"), _sweep_make),
        Target("dataset_run", "HDF5 run files (read_run)", (DatasetError,), _run_seeds, _run_make),
        Target("campaign_toml", "campaign files (load_campaign)", (ConfigError,),
               lambda _s: _toml_seed(CAMPAIGN_DIR / "small.toml"), _campaign_make),
        Target("campaign_chunk", "a campaign's chunk files on resume (read_chunk, then the table made from them)",
               (Refused,), _chunk_seeds, _chunk_make),
        Target("campaign_table", "campaign tables (read_table, then their statistics)", (DatasetError,),
               _table_seeds, _table_make),
        Target("rom_artifact", "ROM artifact files (load_artifact + the runtime model: load_rom)",
               (ArtifactError, ConfigError), _artifact_seeds, _artifact_make),
        Target("rom_artifact_resigned", "ROM artifacts edited behind a made-right checksum (load_rom)",
               (ArtifactError, ConfigError), _artifact_structured_seeds, _artifact_structured_make),
    )}


# -- the mutation engine -----------------------------------------------------------------------

def mutate(rng: random.Random, seeds: list[bytes]) -> bytes:
    """One input: a seed with 1-4 random edits."""
    b = bytearray(rng.choice(seeds))
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(7)
        n = len(b)
        if op == 0 and n:                              # flip a bit
            b[rng.randrange(n)] ^= 1 << rng.randrange(8)
        elif op == 1 and n:                            # an interesting byte
            b[rng.randrange(n)] = rng.choice(INTERESTING)
        elif op == 2 and n:                            # cut
            i = rng.randrange(n)
            del b[i:i + rng.randint(1, max(1, n // 8))]
        elif op == 3 and n:                            # truncate
            del b[rng.randrange(n):]
        elif op == 4 and n:                            # repeat a run
            i = rng.randrange(n)
            b[i:i] = b[i:i + rng.randint(1, 16)] * rng.randint(1, 4)
        elif op == 5:                                  # splice another seed
            other = rng.choice(seeds)
            i, j = rng.randrange(n + 1), rng.randrange(len(other) + 1)
            b[i:] = other[j:]
        elif op == 6 and n >= 4:                       # an interesting 32-bit integer
            i = rng.randrange(n - 3)
            b[i:i + 4] = struct.pack("<i", rng.choice((0, -1, 2**31 - 1, -(2**31), 65535, 10**9)))
    return bytes(b)


@dataclass
class Outcome:
    inputs: int = 0
    accepted: int = 0
    refused: int = 0
    crashes: int = 0
    first_crash: str | None = None
    crash_input: Path | None = None


def feed_one(target: Target, feed, data: bytes, out: Outcome, crash_dir: Path | None) -> None:
    """One input through the decoder under a HANG_S watchdog (SIGALRM: the main thread only)."""
    out.inputs += 1
    old = signal.signal(signal.SIGALRM, _on_alarm)
    signal.alarm(HANG_S)
    try:
        feed(data)
        signal.alarm(0)
        out.accepted += 1
    except (Refused, *target.clean):
        signal.alarm(0)
        out.refused += 1
    except Exception as exc:  # noqa: BLE001 -- the point: anything else is a crash
        signal.alarm(0)
        out.crashes += 1
        if out.first_crash is None:
            out.first_crash = "".join(traceback.format_exception_only(type(exc), exc)).strip()[:500]
            if crash_dir is not None:
                crash_dir.mkdir(parents=True, exist_ok=True)
                out.crash_input = crash_dir / f"crash-{target.name}.bin"
                out.crash_input.write_bytes(data)
    finally:
        signal.signal(signal.SIGALRM, old)


def fuzz_mutate(target: Target, seconds: float, max_inputs: int | None = None, seed: int = 0,
                crash_dir: Path | None = None) -> dict:
    """The mutation engine on one target for `seconds` (or max_inputs inputs): the seeds first."""
    with tempfile.TemporaryDirectory(prefix=f"fuzz-{target.name}-") as tmp:
        scratch = Path(tmp)
        seeds = target.seeds(scratch)
        feed, close = target.make(scratch)
        out = Outcome()
        rng = random.Random(seed)
        t0 = time.perf_counter()
        try:
            for s in seeds:
                feed_one(target, feed, s, out, crash_dir)
            while time.perf_counter() - t0 < seconds and (max_inputs is None or out.inputs < max_inputs):
                feed_one(target, feed, mutate(rng, seeds), out, crash_dir)
        finally:
            close()
        wall = time.perf_counter() - t0
    return {"target": target.name, "what": target.what, "engine": "mutate", "inputs": out.inputs,
            "accepted": out.accepted, "refused": out.refused, "crashes": out.crashes, "wall_s": wall,
            "inputs_per_s": out.inputs / wall if wall > 0 else None, "first_crash": out.first_crash,
            "crash_input": None if out.crash_input is None else str(out.crash_input)}


def fuzz_atheris(target: Target, seconds: float, crash_dir: Path, max_inputs: int | None = None) -> dict:
    """The coverage-guided engine on one target, in a subprocess (libFuzzer ends its process)."""
    import subprocess
    import sys

    crash_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"atheris-{target.name}-") as tmp:
        corpus = Path(tmp) / "corpus"
        corpus.mkdir()
        for i, s in enumerate(target.seeds(Path(tmp))):
            (corpus / f"seed{i}").write_bytes(s)
        args = [sys.executable, "-m", "hil.reliability.atheris_main", target.name, str(corpus),
                f"-max_total_time={max(1, int(round(seconds)))}", f"-artifact_prefix={crash_dir}/{target.name}-",
                "-print_final_stats=1", "-rss_limit_mb=4096", "-timeout=20"]
        if max_inputs is not None:
            args.append(f"-runs={max_inputs}")
        t0 = time.perf_counter()
        proc = subprocess.run(args, capture_output=True, text=True, timeout=seconds + 300,
                              cwd=Path(__file__).resolve().parents[2])
        wall = time.perf_counter() - t0
    stats = _libfuzzer_stats(proc.stderr)
    crashed = proc.returncode != 0
    first = None
    if crashed:
        lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
        first = "\n".join(lines[-12:])[:1500]
    return {"target": target.name, "what": target.what, "engine": "atheris", "inputs": stats.get("runs"),
            "coverage_features": stats.get("ft"), "coverage_edges": stats.get("cov"), "crashes": int(crashed),
            "wall_s": wall, "inputs_per_s": stats.get("runs", 0) / wall if wall > 0 else None,
            "first_crash": first, "exit_code": proc.returncode}


def _libfuzzer_stats(stderr: str) -> dict:
    """From libFuzzer's output: runs (stat::number_of_executed_units), and the last cov/ft."""
    out = {}
    for line in stderr.splitlines():
        if line.startswith("stat::number_of_executed_units:"):
            out["runs"] = int(line.split(":")[-1])
        parts = line.split()
        for key in ("cov:", "ft:"):
            if key in parts:
                try:
                    out[key[:-1]] = int(parts[parts.index(key) + 1])
                except (IndexError, ValueError):
                    pass
    return out


def run_fuzz(engine: str = "mutate", seconds: float = 10.0, names: list[str] | None = None,
             crash_dir: Path | None = None, say=print) -> dict:
    """Every target (or those named) for `seconds` each; the figure: inputs and crashes per target."""
    if engine not in ENGINES:
        raise ConfigError(f"--engine {engine!r}: expected one of {', '.join(ENGINES)}")
    if not seconds > 0:
        raise ConfigError(f"--seconds {seconds:g}: give a positive number of seconds per decoder")
    all_targets = targets()
    chosen = names or list(all_targets)
    unknown = [n for n in chosen if n not in all_targets]
    if unknown:
        raise ConfigError(f"--target {unknown[0]!r}: expected one of {', '.join(all_targets)}")
    if engine == "atheris":
        try:
            import atheris  # noqa: F401
        except ImportError:
            raise ConfigError("--engine atheris: atheris is not installed (pip install 'atheris>=3'); "
                              "--engine mutate needs nothing") from None
    crash_dir = crash_dir or Path(tempfile.gettempdir()) / "tailhook-fuzz-crashes"
    rows = []
    for n in chosen:
        t = all_targets[n]
        row = (fuzz_mutate(t, seconds, crash_dir=crash_dir) if engine == "mutate"
               else fuzz_atheris(t, seconds, crash_dir))
        rows.append(row)
        say(f"fuzz {engine}: {n}: {row['inputs']} inputs in {row['wall_s']:.1f} s, {row['crashes']} crashes"
            + (f" (first: {row['first_crash'].splitlines()[-1]})" if row["first_crash"] else ""))
    return {"engine": engine, "seconds_per_target": seconds, "targets": rows,
            "inputs": sum(r["inputs"] or 0 for r in rows), "crashes": sum(r["crashes"] for r in rows)}

