"""Safe defaults: every socket a run opens binds to 127.0.0.1 unless asked; an address beyond the
machine needs --expose and is announced; no pickle where a file may come from someone else; names
from a dataset cannot reach outside its directory. (MAVLink 2 signing required: tests/test_hil.py
test_px4_signing_refuses_unsigned_controls; Zenoh TLS and access control: tests/test_zenoh_security.py.)"""

import ast
import json
import socket

import numpy as np
import psutil
import pytest

from hil.cli import main
from hil.config import DATA_DIR, ConfigError, load_hil_settings
from hil.runtime.exposure import check_exposure, is_local, listening
from hil.runtime.session import command_limits
from rom.dataset import DatasetError, run_file

ROOT = DATA_DIR.parents[2]


def _free_port(kind):
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _listening_here() -> set[tuple[str, int]]:
    """(address, port) of this process's listening TCP and bound UDP sockets."""
    return {(c.laddr.ip, c.laddr.port) for c in psutil.Process().net_connections(kind="inet")
            if c.status in (psutil.CONN_LISTEN, psutil.CONN_NONE) and c.laddr}


def test_every_link_binds_to_loopback_by_default():
    from hil.config import load_config
    from hil.links.ardupilot_link import ArduPilotLink
    from hil.links.px4_link import Px4Link
    from hil.links.zenoh_link import ZenohLink
    from hil.pilot.inputs import ManualControlInput

    s = load_hil_settings()
    s["px4"]["port"] = _free_port(socket.SOCK_STREAM)
    s["ardupilot"]["port"] = _free_port(socket.SOCK_DGRAM)
    s["pilot"]["mavlink_port"] = _free_port(socket.SOCK_DGRAM)
    zport = _free_port(socket.SOCK_STREAM)
    s["zenoh"]["listen"] = [f"tcp/127.0.0.1:{zport}"]
    lo, hi = command_limits(load_config())
    before = _listening_here()
    links = [Px4Link(s, lo, hi), ArduPilotLink(s, lo, hi), ManualControlInput(s["pilot"]), ZenohLink(s, lo, hi)]
    try:
        opened = _listening_here() - before
        ports = {p for _, p in opened}
        assert {s["px4"]["port"], s["ardupilot"]["port"], s["pilot"]["mavlink_port"], zport} <= ports, opened
        assert all(ip == "127.0.0.1" for ip, _ in opened), opened
    finally:
        links[0].close()
        links[1].sock.close()
        links[2].close()
        links[3].session.close()


def test_the_shipped_settings_listen_on_this_machine_only():
    s = load_hil_settings()
    for link in ("zenoh", "px4", "ardupilot", "pilot"):
        s["pilot"]["input"] = "mavlink"
        assert all(is_local(host) for _, host in listening(s, link)), link


@pytest.mark.parametrize("key, value", [("px4.host", "0.0.0.0"), ("ardupilot.host", "192.168.1.20"),
                                        ("zenoh.listen", ["tcp/0.0.0.0:7447"]), ("pilot.mavlink_host", "10.0.0.2")])
def test_an_address_beyond_the_machine_needs_expose_and_is_announced(key, value):
    s = load_hil_settings()
    section, name = key.split(".")
    s[section][name] = value
    s["pilot"]["input"] = "mavlink"
    link = {"px4": "px4", "ardupilot": "ardupilot", "zenoh": "zenoh", "pilot": "pilot"}[section]
    with pytest.raises(ConfigError, match=f"{key}.*--expose"):
        check_exposure(s, link, expose=False)
    said = []
    check_exposure(s, link, expose=True, say=said.append)
    assert len(said) == 1 and said[0].startswith(f"WARNING: {key}")


def test_the_cli_refuses_an_exposed_link_without_the_flag(tmp_path, capsys):
    hil = tmp_path / "hil.toml"
    hil.write_text((DATA_DIR / "hil.toml").read_text().replace('host = "127.0.0.1"             # the simulator is the TCP',
                                                               'host = "0.0.0.0"             # the simulator is the TCP'))
    assert load_hil_settings(hil)["px4"]["host"] == "0.0.0.0"
    assert main(["hil", "--link", "px4", "--backend", "none", "--hil-file", str(hil), "--duration", "0.1"]) == 2
    err = capsys.readouterr().err
    assert "px4.host" in err and "--expose" in err and "Traceback" not in err


def _calls(tree):
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""
            yield name, {k.arg: k.value for k in node.keywords}, node


def test_no_pickle_where_a_file_may_come_from_someone_else():
    """The project's sources: no pickle or marshal module, np.load only with allow_pickle=False,
    torch.load only with weights_only=True, no eval or exec."""
    problems = []
    files = [p for d in ("hil", "rom", "fullorder", "tools") for p in sorted((ROOT / d).rglob("*.py"))]
    assert len(files) > 50
    for path in files:
        tree = ast.parse(path.read_text(), str(path))
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                mods = [a.name for a in node.names] + ([node.module] if isinstance(node, ast.ImportFrom) else [])
                problems += [f"{path}: imports {m}" for m in mods if m and m.split(".")[0] in ("pickle", "marshal",
                                                                                                "dill", "cloudpickle")]
        for name, kw, node in _calls(tree):
            where = f"{path.relative_to(ROOT)}:{node.lineno}"
            if name == "load" and isinstance(node.func, ast.Attribute) and getattr(node.func.value, "id", "") == "np":
                if not (isinstance(kw.get("allow_pickle"), ast.Constant) and kw["allow_pickle"].value is False):
                    problems.append(f"{where}: np.load without allow_pickle=False")
            if name == "load" and getattr(getattr(node.func, "value", None), "id", "") == "torch":
                if not (isinstance(kw.get("weights_only"), ast.Constant) and kw["weights_only"].value is True):
                    problems.append(f"{where}: torch.load without weights_only=True")
            if name in ("eval", "exec") and isinstance(node.func, ast.Name):
                problems.append(f"{where}: {name}")
    assert not problems, problems


@pytest.mark.parametrize("run_id", ["../../etc/passwd", "/tmp/x", "landing-0001/../../x", "", 7, "landing-01"])
def test_a_dataset_names_no_file_outside_its_runs_directory(tmp_path, run_id):
    with pytest.raises(DatasetError, match="not a sweep's run name"):
        run_file(tmp_path, run_id)
    assert run_file(tmp_path, "landing-0001") == tmp_path / "runs" / "landing-0001.h5"


def test_a_manifest_naming_a_path_is_refused_by_the_dataset_tools(tmp_path, capsys):
    """A dataset directory someone handed over, its manifest naming a run '../outside'."""
    from rom.dataset import MANIFEST_SCHEMA

    (tmp_path / "runs").mkdir()
    (tmp_path / "manifest.json").write_text(json.dumps({
        "schema": MANIFEST_SCHEMA, "sweep": {"name": "x"}, "model_hash": "h", "code_version": "v", "ranges": {},
        "runs": {"../outside": {"run_id": "../outside", "kind": "landing", "status": "done", "conditions": {}}}}))
    code = main(["datagen", "--info", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and "not a sweep's run name" in err and "Traceback" not in err, err


def test_np_load_of_a_pickled_array_is_refused(tmp_path):
    """What allow_pickle=False buys: an object array in an .npz is refused, not unpickled."""
    p = tmp_path / "x.npz"
    np.savez(p, a=np.array([{"x": 1}], dtype=object))
    with pytest.raises(ValueError, match="allow_pickle"):
        with np.load(p, allow_pickle=False) as d:
            d["a"]
