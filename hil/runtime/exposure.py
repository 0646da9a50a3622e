"""What the HIL run listens on, and the rule that keeps it on this machine unless asked.

Every socket of a run binds to 127.0.0.1 by default (hil.toml). An address that reaches beyond the
machine (any address but a loopback one, a host name other than localhost) is refused unless the
run is started with `--expose`; with it, each such socket is announced with a warning. The view's
own `--view-bind ADDRESS` is its explicit flag (hil/view/recording.py warns). A Zenoh configuration
file (`[zenoh] config_file`) is the user's explicit word on Zenoh and is used as is.
"""

from __future__ import annotations

import ipaddress

from ..config import ConfigError


def is_local(host: str) -> bool:
    """True for a loopback address or localhost."""
    host = host.strip("[]")
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _zenoh_host(endpoint: str) -> str:
    """The host of a Zenoh locator proto/host:port[#...] (IPv6 hosts in brackets)."""
    rest = endpoint.split("/", 1)[-1].split("#", 1)[0]
    return rest.rsplit(":", 1)[0] if ":" in rest else rest


def listening(settings: dict, link_kind: str) -> list[tuple[str, str]]:
    """(hil.toml key, address) of every socket the run binds for its link."""
    if link_kind == "zenoh" and not settings["zenoh"]["config_file"]:
        return [("zenoh.listen", _zenoh_host(e)) for e in settings["zenoh"]["listen"]]
    if link_kind == "px4":
        return [("px4.host", settings["px4"]["host"])]
    if link_kind == "ardupilot":
        return [("ardupilot.host", settings["ardupilot"]["host"])]
    if link_kind == "pilot" and settings["pilot"]["input"] == "mavlink":
        return [("pilot.mavlink_host", settings["pilot"]["mavlink_host"])]
    return []


def check_exposure(settings: dict, link_kind: str, expose: bool, say=print) -> None:
    """Refuse a socket beyond this machine unless expose; warn about each one allowed."""
    beyond = [(key, host) for key, host in listening(settings, link_kind) if not is_local(host)]
    if beyond and not expose:
        key, host = beyond[0]
        raise ConfigError(f"hil.toml: key {key!r}: {host} listens beyond this machine; start the run with --expose "
                          "to allow it, or keep 127.0.0.1")
    for key, host in beyond:
        say(f"WARNING: {key} = {host}: this run listens beyond this machine (--expose)")
