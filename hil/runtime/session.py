"""`tailhook hil` and `tailhook bench hil`: the link asked for, the ground backend, the loop."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..airframe.model import build_airframe
from ..config import Config, ConfigError
from .loop import HilOptions, run_hil

LINKS = ("zenoh", "px4", "ardupilot")


def command_limits(cfg: Config) -> tuple[np.ndarray, np.ndarray]:
    """The commands' allowed ranges (elevator, aileron, rudder, flap [rad], throttle): links reject
    anything outside."""
    af = build_airframe(cfg)
    return np.append(af.surface_lo, af.throttle_lo), np.append(af.surface_hi, af.throttle_hi)


def open_link(kind: str, cfg: Config, settings: dict, base_dir: Path | None = None):
    lo, hi = command_limits(cfg)
    if kind == "zenoh":
        from ..links.zenoh_link import ZenohLink

        return ZenohLink(settings, lo, hi, base_dir)
    if kind == "px4":
        from ..links.px4_link import Px4Link

        return Px4Link(settings, lo, hi)
    if kind == "ardupilot":
        from ..links.ardupilot_link import ArduPilotLink

        return ArduPilotLink(settings, lo, hi)
    raise ConfigError(f"--link {kind!r}: expected one of {', '.join(LINKS)}")


def run_session(cfg: Config, settings: dict, link_kind: str, backend: str, rom_path: str | None, opts: HilOptions,
                say=print, base_dir: Path | None = None) -> dict:
    rom = None
    if backend == "rom":
        from ..roms import load_rom

        rom = load_rom(rom_path, cfg)
    elif backend != "none":
        raise ConfigError(f"--backend {backend!r}: the HIL loop runs with rom (real time) or none (the run ends at "
                          "the engagement threshold); the full-order model is not real time")
    link = open_link(link_kind, cfg, settings, base_dir)
    try:
        return run_hil(cfg, settings, link, rom, opts, say=say)
    finally:
        link.close()
