"""Configuration errors name the file, the key and what is allowed; one test per kind."""

import shutil

import pytest

from hil.cli import main
from hil.config import DATA_DIR, ConfigError, load_config, load_hil_settings


@pytest.fixture
def cfg_dir(tmp_path):
    for f in DATA_DIR.glob("*.toml"):
        shutil.copy(f, tmp_path / f.name)
    return tmp_path


def _edit(path, old, new):
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def test_shipped_configuration_loads():
    cfg = load_config()
    assert cfg.aircraft["mass"]["mass_kg"] == 14000.0
    assert cfg.control["outer_loop"]["alpha"] == {"kp": 3.0, "ki": 1.0, "kd": 0.0}


def test_unknown_key(cfg_dir):
    _edit(cfg_dir / "aircraft.toml", "mass_kg = 14000.0", "mass_kg = 14000.0\nmas_kg = 1.0")
    with pytest.raises(ConfigError, match=r"aircraft.toml: unknown key mass\.'mas_kg'; allowed keys here: .*mass_kg"):
        load_config(cfg_dir)


def test_missing_key(cfg_dir):
    _edit(cfg_dir / "carrier.toml", "steaming_speed_mps = 6.3", "")
    with pytest.raises(ConfigError, match=r"carrier.toml: missing key 'ship.steaming_speed_mps'; expected a number in \[0, 25\]"):
        load_config(cfg_dir)


def test_an_optional_key_left_out_takes_its_default_and_keeps_the_digest(cfg_dir):
    shipped = load_config()
    line = next(x for x in (cfg_dir / "aircraft.toml").read_text().splitlines() if x.startswith("moment_reference_m"))
    _edit(cfg_dir / "aircraft.toml", line, "")  # an aircraft file from before the key came in
    older = load_config(cfg_dir)
    assert older.aircraft["aero"]["moment_reference_m"] == [0.0, 0.0, 0.0]
    assert older.digest() == shipped.digest()  # the ROM's and the datasets' model hashes still match
    moved = shipped.with_value("aircraft", "aero.moment_reference_m", [0.1, 0.0, 0.0])
    assert moved.digest() != shipped.digest()  # away from its default it is part of the model


def test_wrong_type(cfg_dir):
    _edit(cfg_dir / "environment.toml", "seed = 1", 'seed = "one"')
    with pytest.raises(ConfigError, match=r"environment.toml: key 'seed': expected an integer"):
        load_config(cfg_dir)


def test_out_of_range(cfg_dir):
    _edit(cfg_dir / "control.toml", "throttle = [0.0, 1.2]", "throttle = [0.0, 3.0]")
    with pytest.raises(ConfigError, match=r"control.toml: key 'surfaces.throttle\[1\]': value 3.0 out of range; expected a number in \[0, 2\]"):
        load_config(cfg_dir)


def test_bad_gain_table(cfg_dir):
    _edit(cfg_dir / "control.toml", "alpha = { kp = 3.0, ki = 1.0, kd = 0.0 }", "alpha = { kp = 3.0, ki = 1.0 }")
    with pytest.raises(ConfigError, match=r"control.toml: key 'outer_loop.alpha': expected a table \{kp, ki, kd\}"):
        load_config(cfg_dir)


def test_not_toml(cfg_dir):
    (cfg_dir / "scenario.toml").write_text("this is = = not toml")
    with pytest.raises(ConfigError, match=r"scenario.toml: not valid TOML"):
        load_config(cfg_dir)


def test_aero_table_shape(cfg_dir):
    _edit(cfg_dir / "flying_wing_aero.toml", "alpha_deg = [-10.00000, ", "alpha_deg = [-15.00000, -10.00000, ")
    with pytest.raises(ConfigError, match=r"flying_wing_aero.toml: key 'base.CD.values': table is 12 x 7, expected 13 x 7"):
        load_config(cfg_dir)


def test_aero_path_cannot_escape(cfg_dir):
    _edit(cfg_dir / "aircraft.toml", 'tables = "flying_wing_aero.toml"', 'tables = "../../etc/passwd"')
    with pytest.raises(ConfigError, match=r"aero.tables.*leaves the directory"):
        load_config(cfg_dir)


def test_cross_key_rule(cfg_dir):
    _edit(cfg_dir / "environment.toml", "random_tau_s = [5.0, 2.0, 1.0, 0.5]", "random_tau_s = [5.0, 2.0, 1.0]")
    with pytest.raises(ConfigError, match=r"air_wake.random_tau_s': 3 values, expected 4"):
        load_config(cfg_dir)


def test_cli_reports_configuration_errors(cfg_dir, capsys):
    _edit(cfg_dir / "environment.toml", "seed = 1", "seed = -4")
    assert main(["trim", "--config", str(cfg_dir)]) == 2
    err = capsys.readouterr().err
    assert "environment.toml: key 'seed': value -4 out of range" in err


def test_cli_rejects_bad_arguments(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["fly", "--seed", "x"])
    assert exc.value.code == 2
    assert main(["fly", "--seeds", "0"]) == 2


def test_hil_settings_are_validated_with_clear_errors(tmp_path):
    assert load_hil_settings()["zenoh"]["listen"] == ["tcp/127.0.0.1:7447"]
    base = (DATA_DIR / "hil.toml").read_text()
    for old, new, message in (('vehicle = "f1"', 'vehicle = "f1/x"', "Zenoh key chunk"),
                              ('signing_key_hex = ""', 'signing_key_hex = "abc"', "64 hex digits"),
                              ('on_stale = "hold"', 'on_stale = "crash"', "failsafe.on_stale"),
                              ("link_divisor = 4", "link_divisor = 0", "rates.link_divisor"),
                              ('config_file = ""', 'config_file = "nope.json5"', "file not found")):
        p = tmp_path / "hil.toml"
        p.write_text(base.replace(old, new))
        with pytest.raises(ConfigError, match=message):
            load_hil_settings(p)


def test_a_relative_zenoh_config_file_is_found_beside_its_hil_toml_from_any_directory(tmp_path, monkeypatch):
    (tmp_path / "conf").mkdir()
    (tmp_path / "conf" / "zenoh.json5").write_text("{}")
    p = tmp_path / "conf" / "hil.toml"
    p.write_text((DATA_DIR / "hil.toml").read_text().replace('config_file = ""', 'config_file = "zenoh.json5"'))
    monkeypatch.chdir(tmp_path)  # not the hil.toml's directory
    assert load_hil_settings(p)["zenoh"]["config_file"] == str((tmp_path / "conf" / "zenoh.json5").resolve())
