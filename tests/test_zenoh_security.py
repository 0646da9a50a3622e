"""Zenoh TLS and access control from a configuration file (hil.toml [zenoh] config_file): the shipped
examples hil/config/data/zenoh/tls.json5 and access_control.json5, with this test's certificates and
ports filled in, opened by the simulator's own link (ZenohLink, through zenoh_config). A controller is
a separate Zenoh session in this process, a peer as tools/reference_fc.py is."""

from __future__ import annotations

import json
import shutil
import socket
import subprocess
import time

import numpy as np
import pytest
import zenoh

from hil.config import DATA_DIR, load_hil_settings
from hil.control.interface import N_CMD
from hil.links.payloads import CONTROL_FIELDS, SCHEMA
from hil.links.zenoh_link import ZenohLink, zenoh_config

EXAMPLES = DATA_DIR / "zenoh"
PLACEHOLDERS = {"ca": "/path/to/ca.pem", "cert": "/path/to/simulator.pem", "key": "/path/to/simulator.key"}
DELIVERY_S = 5.0  # an allowed message gets through within this (it takes ~20 ms here)
REFUSAL_S = 2.0   # a refused one has had this long to get through


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _example(name: str, tmp_path, replace: dict) -> str:
    """The shipped example `name` with each `old` replaced by `new` (every `old` must be in it),
    written to tmp_path; its path."""
    text = (EXAMPLES / name).read_text()
    for old, new in replace.items():
        assert old in text, f"{name}: {old!r} not found"
        text = text.replace(old, new)
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _link(config_file: str) -> ZenohLink:
    settings = load_hil_settings()
    settings["zenoh"]["config_file"] = config_file
    return ZenohLink(settings, np.full(N_CMD, -1.0), np.full(N_CMD, 1.0))


def _controller(endpoint: str, tls: dict | None = None) -> zenoh.Config:
    """A controller's peer configuration: connect to `endpoint` only, failing at open if it cannot."""
    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps("peer"))
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    conf.insert_json5("connect/timeout_ms", "0")
    conf.insert_json5("connect/exit_on_failure", "true")
    conf.insert_json5("listen/endpoints", "[]")
    conf.insert_json5("scouting/multicast/enabled", "false")
    if tls is not None:
        conf.insert_json5("transport/link/tls", json.dumps(tls))
    return conf


def _controls(frame: int) -> bytes:
    msg = {"schema": SCHEMA, "frame": frame, **{name: 0.0 for name in CONTROL_FIELDS}}
    msg["throttle"] = 0.5
    return json.dumps(msg).encode()


def _until(got, act, timeout_s: float) -> bool:
    """act() again and again until got() is true, for at most timeout_s."""
    deadline = time.monotonic() + timeout_s
    while True:
        act()
        time.sleep(0.02)
        if got():
            return True
        if time.monotonic() >= deadline:
            return False


def _close(session) -> None:
    try:
        session.close()
    except zenoh.ZError:
        pass


def _took_controls(link: ZenohLink, before: int):
    """Has the simulator's controls inbox taken a valid message since it had taken `before`?"""
    def took():
        link.controls.latest()  # drains what came
        return link.controls.accepted > before
    return took


def _controls_get_through(link: ZenohLink, conf: zenoh.Config, timeout_s: float) -> bool:
    """Does a controller opened from `conf` get controls into the simulator's inbox? False also when
    the controller's session cannot be set up at all (the link refused)."""
    try:
        ctl = zenoh.open(conf)
    except zenoh.ZError:
        return False
    try:
        before = link.controls.accepted
        return _until(_took_controls(link, before), lambda: ctl.put(f"{link.prefix}/controls", _controls(7)), timeout_s)
    finally:
        _close(ctl)


# --- TLS --------------------------------------------------------------------------------------------

def _openssl(*args: str) -> None:
    subprocess.run(["openssl", *args], check=True, capture_output=True)


def _make_pki(d) -> dict:
    """Two authorities ("ca" and "other") and, signed by them, the simulator's server certificate
    (names 127.0.0.1 and localhost: rustls checks the name), a controller's client certificate and a
    rogue client certificate from the other authority. ECDSA P-256: quick to make."""
    ec = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]
    out = {}
    for ca in ("ca", "other"):
        _openssl("req", "-x509", *ec, "-sha256", "-days", "2", "-subj", f"/CN=tailhook test {ca}",
                 "-keyout", str(d / f"{ca}.key"), "-out", str(d / f"{ca}.pem"),
                 "-addext", "basicConstraints=critical,CA:TRUE", "-addext", "keyUsage=critical,keyCertSign,cRLSign")
        out[ca] = str(d / f"{ca}.pem")
    leaves = {"simulator": ("ca", "serverAuth,clientAuth", "subjectAltName=IP:127.0.0.1,DNS:localhost\n"),
              "controller": ("ca", "clientAuth", ""), "rogue": ("other", "clientAuth", "")}
    for serial, (name, (ca, usage, san)) in enumerate(leaves.items(), start=1):
        ext = d / f"{name}.ext"
        ext.write_text(f"basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature\n"
                       f"extendedKeyUsage={usage}\n{san}")
        _openssl("req", *ec, "-subj", f"/CN={name}", "-keyout", str(d / f"{name}.key"), "-out", str(d / f"{name}.csr"))
        _openssl("x509", "-req", "-sha256", "-days", "2", "-in", str(d / f"{name}.csr"), "-CA", out[ca],
                 "-CAkey", str(d / f"{ca}.key"), "-set_serial", str(serial), "-extfile", str(ext),
                 "-out", str(d / f"{name}.pem"))
        out[name], out[f"{name}_key"] = str(d / f"{name}.pem"), str(d / f"{name}.key")
    return out


needs_openssl = pytest.mark.skipif(shutil.which("openssl") is None, reason="openssl makes the test certificates")


def _tls_link(tmp_path, pki: dict, port: int, extra: dict | None = None) -> ZenohLink:
    return _link(_example("tls.json5", tmp_path, {
        PLACEHOLDERS["ca"]: pki["ca"], PLACEHOLDERS["cert"]: pki["simulator"],
        PLACEHOLDERS["key"]: pki["simulator_key"],
        "tls/127.0.0.1:7447": f"tls/127.0.0.1:{port}", **(extra or {})}))


@needs_openssl
def test_mutual_tls_lets_in_only_a_controller_with_a_certificate_of_the_authority(tmp_path):
    pki = _make_pki(tmp_path)
    port = _free_port()
    tls = f"tls/127.0.0.1:{port}"
    good = {"root_ca_certificate": pki["ca"], "enable_mtls": True,
            "connect_certificate": pki["controller"], "connect_private_key": pki["controller_key"]}
    link = _tls_link(tmp_path, pki, port)
    try:
        assert _controls_get_through(link, _controller(tls, good), DELIVERY_S), \
            "a controller trusting the authority and showing its certificate got no controls through"
        refused = {
            "plain tcp to the TLS port": _controller(f"tcp/127.0.0.1:{port}"),
            "trusting another authority": _controller(tls, dict(good, root_ca_certificate=pki["other"])),
            "without a client certificate": _controller(tls, {"root_ca_certificate": pki["ca"]}),
            "with a certificate of another authority": _controller(
                tls, dict(good, connect_certificate=pki["rogue"], connect_private_key=pki["rogue_key"])),
        }
        through = {name: _controls_get_through(link, conf, REFUSAL_S) for name, conf in refused.items()}
        assert not any(through.values()), through
        assert link.controls.accepted == 1 and not link.controls.rejected, link.counters()
    finally:
        link.close()


@needs_openssl
def test_server_only_tls_lets_in_a_controller_without_a_certificate(tmp_path):
    """The control of the mutual case: with enable_mtls false the same controller without a client
    certificate gets through, so there it was refused for want of one; plain tcp is still refused."""
    pki = _make_pki(tmp_path)
    port = _free_port()
    link = _tls_link(tmp_path, pki, port, {"enable_mtls: true": "enable_mtls: false"})
    try:
        assert _controls_get_through(link, _controller(f"tls/127.0.0.1:{port}", {"root_ca_certificate": pki["ca"]}),
                                     DELIVERY_S)
        assert not _controls_get_through(link, _controller(f"tcp/127.0.0.1:{port}"), REFUSAL_S)
    finally:
        link.close()


def test_the_tls_example_as_shipped_refuses_to_open_rather_than_fall_back():
    """Its placeholders name no files: the session does not open (no silent plain-TCP link)."""
    settings = load_hil_settings()
    settings["zenoh"]["config_file"] = str(EXAMPLES / "tls.json5")
    with pytest.raises(zenoh.ZError, match="No such file"):
        zenoh.open(zenoh_config(settings))


# --- access control --------------------------------------------------------------------------------

ACL_VARIANTS = {
    "as shipped": {},
    "access control off": {"access_control: {\n    enabled: true,": "access_control: {\n    enabled: false,"},
    "controller not a subject": {'interfaces: ["lo", "lo0"]': 'interfaces: ["tailhook-none"]'},
}


def _acl_scenario(tmp_path, variant: str, expect: dict) -> dict:
    """The simulator from the access-control example (ACL_VARIANTS[variant] applied); a controller
    on loopback. What gets through: its controls in; the simulator's state out to its subscription;
    its own put on tailhook/f1/state, which the simulator, for this test, subscribes to as well.
    `expect` (the same keys, True: gets through) sets how long each is waited for."""
    wait = {k: DELIVERY_S if v else REFUSAL_S for k, v in expect.items()}
    port = _free_port()
    link = _link(_example("access_control.json5", tmp_path,
                          {"tcp/127.0.0.1:7447": f"tcp/127.0.0.1:{port}", **ACL_VARIANTS[variant]}))
    key = f"{link.prefix}/state"
    ctl = None
    try:
        spy = link.session.declare_subscriber(key, zenoh.handlers.RingChannel(64))
        ctl = zenoh.open(_controller(f"tcp/127.0.0.1:{port}"))
        state = ctl.declare_subscriber(key, zenoh.handlers.RingChannel(64))

        def came(sub, payload):  # a subscriber also sees its own session's puts: look for `payload`
            return lambda: any(s.payload.to_bytes() == payload for s in iter(sub.try_recv, None))

        before = link.controls.accepted
        return {
            "controls in": _until(_took_controls(link, before), lambda: ctl.put(f"{link.prefix}/controls", _controls(3)),
                                  wait["controls in"]),
            "state out": _until(came(state, b"from the simulator"), lambda: link.pub_state.put(b"from the simulator"),
                                wait["state out"]),
            "spoofed state in": _until(came(spy, b"spoofed"), lambda: ctl.put(key, b"spoofed"), wait["spoofed state in"]),
        }
    finally:
        if ctl is not None:
            _close(ctl)
        link.close()


def test_access_control_lets_the_link_through_and_denies_a_controller_publishing_state(tmp_path):
    expect = {"controls in": True, "state out": True, "spoofed state in": False}
    assert _acl_scenario(tmp_path, "as shipped", expect) == expect


def test_without_access_control_the_spoofed_state_would_get_through(tmp_path):
    """The control of the test above: the same configuration with access_control.enabled false lets
    the spoofed state in, so above it was the rules that kept it out."""
    expect = {"controls in": True, "state out": True, "spoofed state in": True}
    assert _acl_scenario(tmp_path, "access control off", expect) == expect


def test_access_control_denies_everything_to_a_controller_no_subject_names(tmp_path):
    """Default deny: the same rules for a subject that does not match the loopback controller."""
    expect = {"controls in": False, "state out": False, "spoofed state in": False}
    assert _acl_scenario(tmp_path, "controller not a subject", expect) == expect


# --- the examples as configuration files ---------------------------------------------------------------

def test_the_examples_load_from_hil_toml_next_to_them(tmp_path):
    """`config_file` relative to the hil.toml that names it (load_hil_settings checks it there;
    zenoh_config resolves it against base_dir); the examples' documented defaults."""
    hil = (DATA_DIR / "hil.toml").read_text()
    assert 'config_file = ""' in hil
    for name in ("tls.json5", "access_control.json5"):
        shutil.copy(EXAMPLES / name, tmp_path / name)
        (tmp_path / "hil.toml").write_text(hil.replace('config_file = ""', f'config_file = "{name}"'))
        conf = zenoh_config(load_hil_settings(tmp_path / "hil.toml"), tmp_path)
        get = lambda key: json.loads(conf.get_json(key))  # noqa: E731
        assert get("mode") == "peer" and get("scouting/multicast/enabled") is False
        assert get("connect/endpoints") == []
        if name == "tls.json5":
            assert get("listen/endpoints") == ["tls/127.0.0.1:7447"]
            assert get("transport/link/protocols") == ["tls"]
            assert get("transport/link/tls/enable_mtls") is True
        else:
            assert get("listen/endpoints") == ["tcp/127.0.0.1:7447"]
            assert get("access_control/enabled") is True and get("access_control/default_permission") == "deny"
