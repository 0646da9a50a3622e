"""The validation report (hil.report): the comparison rows, the Markdown page, the overlay figure and
the trap-log readings on fake summaries and synthetic logs; end to end (two full-order runs) marked slow."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from fullorder.arrest import CHANNELS, COL
from hil import report


def fake_runs() -> dict:
    trap = {"engaged": True, "peak_hook_load_kN": 593.0, "peak_hook_load_10hz_kN": 575.0,
            "stopping_distance_m": 71.2, "engage_to_stop_s": 2.19, "peak_decel_mps2": 37.5,
            "peak_mlg_left_kN": 171.0, "peak_mlg_right_kN": 162.0, "peak_nlg_kN": 358.0, "wall_s": 60.0,
            "derived": {"ln_peak": 0.76, "dn_at_ln_peak": 0.9}}
    return {
        "trim": {"converged": True, "final": {"roll_deg": -0.0002, "p_dps": 0.0001, "q_dps": -0.0008,
                                              "r_dps": 0.0, "climb_rate_mps": 0.001}},
        "calm": {"approach": {"airspeed_mps": 69.99, "sink_rate_mps": 3.0, "glide_deg": 2.46, "aoa_deg": 11.5,
                              "pitch_deg": 9.04}},
        "table5": trap,
        "table5_rom": {**trap, "peak_hook_load_kN": 561.0, "stopping_distance_m": 70.9, "wall_s": 0.5},
        "landing": {"engaged": True, "t_engage_s": 23.77, "t_stop_s": 25.96, "engage_to_stop_s": 2.19,
                    "peak_decel_mps2": 36.7, "vertical_accel_range_mps2": [-16.7, 11.6],
                    "peak_mlg_left_kN": 81.0, "peak_mlg_right_kN": 63.0, "peak_nlg_kN": 370.0,
                    "derived": {"pitch_at_engage_deg": 8.5, "roll_at_engage_deg": -0.4, "mlg_touchdown_s": 23.7,
                                "nlg_touchdown_s": 24.0, "t_peak_hook_s": 24.9}},
    }


def by_key(rows):
    return {r["key"]: r for r in rows}


def test_rows_carry_the_papers_numbers_and_the_differences():
    rows = by_key(report.comparison_rows(fake_runs()))
    assert set(rows) == {p.key for p in report.PAPER}
    r = rows["t5_peak_paper_kN"]
    assert (r["paper"], r["ours"]) == (569.0, 593.0)
    assert r["difference"] == pytest.approx(24.0)
    assert r["difference_pct"] == pytest.approx(100 * 24 / 569)
    assert rows["t5_peak_mil_kN"]["paper"] == 563.0
    assert rows["t5_peak10_mil_kN"]["ours"] == 575.0
    assert rows["t5_stop_paper_m"]["paper"] == 64.0 and rows["t5_stop_mil_m"]["paper"] == 69.0
    assert rows["t5_stop_mil_m"]["difference_pct"] == pytest.approx(100 * 2.2 / 69)
    assert rows["approach_sink_mps"]["paper"] == 3.1
    assert rows["approach_sink_mps"]["difference"] == pytest.approx(-0.1)
    assert rows["approach_airspeed_mps"]["paper"] == 70.0 and rows["approach_glide_deg"]["paper"] == 2.5
    assert rows["approach_aoa_deg"]["paper"] == 11.5 and rows["approach_pitch_deg"]["paper"] == 9.0
    # the larger main gear, the magnitudes of roll, vertical acceleration and trim rates
    assert rows["landing_mlg_kN"]["ours"] == 81.0
    assert rows["landing_roll_engage_deg"]["ours"] == pytest.approx(0.4)
    assert rows["landing_vert_accel_mps2"]["ours"] == 16.7
    assert rows["trim_rate_dps"]["ours"] == pytest.approx(0.0008)
    # a reference of 0 has no percentage
    assert rows["trim_roll_deg"]["difference"] == pytest.approx(-0.0002) and rows["trim_roll_deg"]["difference_pct"] is None
    assert rows["t5_peak_paper_kN"]["command"] == "tailhook fly --scenario arrest --backend fullorder --json"
    assert rows["approach_aoa_deg"]["command"] == "tailhook fly --backend none --json --no-wake --no-deck-motion"
    assert rows["trim_roll_deg"]["command"] == "tailhook trim --json"
    json.dumps(list(rows.values()))


def test_missing_runs_and_values_give_empty_cells():
    runs = fake_runs()
    del runs["landing"]
    runs["table5"] = dict(runs["table5"], stopping_distance_m=None)
    rows = by_key(report.comparison_rows(runs, cli_args="--seed 3"))
    assert rows["landing_t_engage_s"]["ours"] is None and rows["landing_t_engage_s"]["difference"] is None
    assert rows["t5_stop_mil_m"]["ours"] is None
    assert rows["trim_roll_deg"]["command"] == "tailhook trim --json --seed 3"
    md = report.render_markdown(list(rows.values()), [], [])
    assert "| — | — |" in md


def _table_lines(md: str) -> list[str]:
    return [ln for ln in md.splitlines() if ln.startswith("|")]


def test_markdown_page():
    runs = fake_runs()
    rows = report.comparison_rows(runs)
    rom = report.rom_rows(runs["table5"], runs["table5_rom"])
    figures = [name for name, _ in report.FIGURES]
    md = report.render_markdown(rows, rom, figures, {"artifact": "/x/ground_rom.h5", "kind": "neural",
                                                     "components": {"gears": "lumped"}, "model_hash_match": False,
                                                     "conditions_outside": []}, {"trim": 0.2})
    assert md.startswith("# ")
    assert "Table 5" in md and "§3.2" in md
    assert md.count("| quantity | paper | ours | difference | command |") == len(report.CASE_TITLES)
    assert ("| peak arresting load [kN] against the paper's model | 569 (Table 5, simulation) | 593 | +24 (+4.2 %) | "
            "`tailhook fly --scenario arrest --backend fullorder --json` |") in md
    assert "| stopping distance [m] against MIL-STD-2066 | 69 (Table 5, MIL-STD-2066) | 71.2 | +2.2 (+3.2 %) |" in md
    assert "| approach: sink rate [m/s] | 3.1 (§3.2.2, Fig. 12a) | 3.00 | -0.10 (-3.2 %) |" in md
    assert "| trim: final roll [deg] | 0 (§3.2.1: steady level flight) | -0.0002 | -0.0002 | `tailhook trim --json` |" in md
    assert "| peak arresting load [kN] | 593 | 561 | -32 (-5.4 %) |" in md
    assert "the ROM was trained on another" in md
    for name in figures:
        assert f"]({name})" in md  # relative links
    for ln in _table_lines(md):  # five cells a row: no stray pipes
        assert ln.replace("\\|", "").count("|") == 6, ln
    assert not any(ch.isdigit() for ch in md.splitlines()[0])  # date-free title
    calm = report.render_markdown(rows, [], [], seed=2, environment="in calm air, no deck motion")
    assert "## Default scenario: approach in calm air, no deck motion (seed 2), and its trap" in calm


def synthetic_trap(n: int = 400, dt: float = 0.01, peak_kN: float = 500.0, scale: float = 1.0) -> np.ndarray:
    log = np.zeros((n, len(CHANNELS)))
    t = np.arange(n) * dt
    log[:, COL["t_s"]] = t
    v = np.maximum(60.0 - 25.0 * t, 0.0)
    log[:, COL["vx_mps"]] = v
    log[:, COL["x_m"]] = np.cumsum(v) * dt
    load = peak_kN * 1e3 * scale * np.sin(np.pi * np.clip((t - 0.5) / 3.0, 0.0, 1.0))
    log[:, COL["hook_load_N"]] = load
    log[:, COL["main_left_tire_N"]] = np.where(t > 0.3, 1.5e5 * scale, 0.0)
    log[:, COL["main_right_tire_N"]] = np.where(t > 0.35, 1.4e5, 0.0)
    log[:, COL["nose_tire_N"]] = np.where(t > 0.8, 3e5, 0.0)
    log[:, COL["pitch_rad"]] = math.radians(9.0)
    log[:, COL["roll_rad"]] = math.radians(0.3)
    return log


def test_overlay_figure_writes_a_png(tmp_path):
    fom = synthetic_trap()
    rom = synthetic_trap(n=200, dt=0.02, scale=0.95)
    path = report.overlay_figure(fom, rom, tmp_path)
    assert path == tmp_path / "rom_vs_fullorder.png"
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.stat().st_size > 10_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rom_vs_fullorder.png"]  # no temporary left


def test_trap_derived_reads_the_log():
    log = synthetic_trap()
    t0 = 20.0
    x = log[:, COL["x_m"]]
    summary = {"engaged": True, "t_engage_s": t0 + 0.5, "stopping_distance_m": float(x[-1] - x[50]),
               "mass_kg": 14000.0, "engaging_speed_mps": 47.5}
    d = report.trap_derived(log, t0, summary)
    assert d["mlg_touchdown_s"] == pytest.approx(t0 + 0.31)
    assert d["nlg_touchdown_s"] == pytest.approx(t0 + 0.81)
    assert d["t_peak_hook_s"] == pytest.approx(t0 + 2.0, abs=0.011)
    assert d["pitch_at_engage_deg"] == pytest.approx(9.0) and d["roll_at_engage_deg"] == pytest.approx(0.3)
    r, m, v = summary["stopping_distance_m"], summary["mass_kg"], summary["engaging_speed_mps"]
    assert d["ln_peak"] == pytest.approx(log[:, COL["hook_load_N"]].max() * r / (m * v * v))
    assert 0.0 < d["dn_at_ln_peak"] < 1.0
    none = report.trap_derived(log, t0, {"engaged": False})
    assert none["ln_peak"] is None and none["pitch_at_engage_deg"] is None


def test_text_written_atomically(tmp_path):
    p = report._write_text(tmp_path / "report.md", "# x\n")
    assert p.read_text() == "# x\n"
    assert [q.name for q in tmp_path.iterdir()] == ["report.md"]


EXPECTED = ("trim_fig8.png", "approach_fig11.png", "approach_fig13.png", "trap_fig12.png", "trap_fig15.png",
            "trap_fig10.png", "rom_vs_fullorder.png", "report.md")


@pytest.mark.slow
def test_write_report_end_to_end(tmp_path):
    from hil.config import load_config

    lines = []
    out = report.write_report(load_config(), tmp_path, progress=lines.append)
    json.dumps(out)
    assert sorted(Path(f).name for f in out["files"]) == sorted(EXPECTED)
    for name in EXPECTED:
        assert (tmp_path / name).stat().st_size > 0, name
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(EXPECTED)  # no temporaries left
    md = (tmp_path / "report.md").read_text()
    assert "Table 5" in md and "569" in md and "563" in md
    rows = by_key(out["rows"])
    assert all(r["ours"] is not None for r in rows.values()), [k for k, r in rows.items() if r["ours"] is None]
    assert abs(rows["t5_peak_mil_kN"]["difference_pct"]) < 10 and abs(rows["t5_stop_mil_m"]["difference_pct"]) < 10
    assert any("full-order" in ln for ln in lines)
