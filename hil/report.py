"""The validation report (`tailhook report --out DIR`): the paper's cases run here, its figures'
equivalents as PNGs, a ROM against full-order overlay, and one Markdown page (report.md) with the
paper's numbers (Table 5, section 3.2) beside ours and the difference, each row with its command.

Runs, in order: the trim case, the calm approach, the Table 5 case with the ROM backend and with the
full-order backend, and the default scenario's approach and full-order trap (two full-order runs in
all). Every number on the page comes from these runs; only the paper's values are written here.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .config import Config

# The commands whose JSON (or, for the rows marked derived, whose trap log) gives each case's numbers.
COMMANDS = {
    "trim": "tailhook trim --json",
    "calm": "tailhook fly --backend none --json --no-wake --no-deck-motion",
    "table5": "tailhook fly --scenario arrest --backend fullorder --json",
    "table5_rom": "tailhook fly --scenario arrest --backend rom --json",
    "landing": "tailhook fly --backend fullorder --json",
}

CASE_TITLES = {
    "trim": "Trim case (paper §3.2.1, Fig. 8)",
    "calm": "Approach, stabilised descent (paper §3.2.2; calm air, no deck motion)",
    "table5": "Table 5 case: centred arrestment, 14 t at 63.7 m/s (paper §3.2.1, Table 5, Fig. 10)",
    "landing": "Default scenario: approach in the air wake with deck motion, and its trap (paper §3.2.2-3.2.3)",
}


@dataclass(frozen=True)
class PaperValue:
    key: str
    case: str           # which run gives ours: a key of COMMANDS
    quantity: str       # with its unit, e.g. "peak arresting load [kN]"
    value: float        # the paper's value
    source: str         # where in the paper
    digits: int = 1     # decimals of ours and of the difference
    derived: bool = False  # ours is derived by this report from the run's trap log (not in its JSON)


# The paper's numbers (000_e91829e74874b66a: Table 5 and section 3.2). Level flight (trim) is 0 by definition.
PAPER = (
    PaperValue("trim_roll_deg", "trim", "trim: final roll [deg]", 0.0, "§3.2.1: steady level flight", 4),
    PaperValue("trim_rate_dps", "trim", "trim: final largest body rate (p, q, r) magnitude [deg/s]", 0.0,
               "§3.2.1: steady level flight", 4),
    PaperValue("trim_climb_mps", "trim", "trim: final climb rate [m/s]", 0.0, "§3.2.1: steady level flight", 4),
    PaperValue("approach_airspeed_mps", "calm", "approach: airspeed [m/s]", 70.0, "§3.2.2, Fig. 12", 2),
    PaperValue("approach_sink_mps", "calm", "approach: sink rate [m/s]", 3.1, "§3.2.2, Fig. 12a", 2),
    PaperValue("approach_glide_deg", "calm", "approach: glide angle (air mass) [deg]", 2.5,
               "§3.1: desired glide angle", 2),
    PaperValue("approach_aoa_deg", "calm", "approach: angle of attack [deg]", 11.5, "§3.2.2, Fig. 13a", 2),
    PaperValue("approach_pitch_deg", "calm", "approach: pitch [deg]", 9.0, "§3.2.2, Fig. 13a", 2),
    PaperValue("t5_peak_paper_kN", "table5", "peak arresting load [kN] against the paper's model", 569.0,
               "Table 5, simulation", 0),
    PaperValue("t5_peak_mil_kN", "table5", "peak arresting load [kN] against MIL-STD-2066", 563.0,
               "Table 5, MIL-STD-2066", 0),
    PaperValue("t5_peak10_mil_kN", "table5", "peak arresting load, 10 Hz low-pass [kN] against MIL-STD-2066",
               563.0, "Table 5, MIL-STD-2066", 0),
    PaperValue("t5_stop_paper_m", "table5", "stopping distance [m] against the paper's model", 64.0,
               "Table 5, simulation", 1),
    PaperValue("t5_stop_mil_m", "table5", "stopping distance [m] against MIL-STD-2066", 69.0,
               "Table 5, MIL-STD-2066", 1),
    PaperValue("t5_ln_paper", "table5", "peak non-dimensional load L_N against the paper's model", 0.79,
               "§3.2.1, Fig. 10", 3, True),
    PaperValue("t5_ln_mil", "table5", "peak non-dimensional load L_N against MIL-STD-2066", 0.76,
               "§3.2.1, Fig. 10", 3, True),
    PaperValue("t5_dn_at_peak", "table5", "D_N = x / R at the peak L_N, against MIL-STD-2066", 0.75,
               "§3.2.1, Fig. 10", 3, True),
    PaperValue("landing_t_engage_s", "landing", "hook engagement time [s]", 24.35, "§3.2.3", 2),
    PaperValue("landing_pitch_engage_deg", "landing", "pitch at engagement [deg]", 9.0, "§3.2.3", 2, True),
    PaperValue("landing_roll_engage_deg", "landing", "roll magnitude at engagement [deg]", 0.3, "§3.2.3", 2, True),
    PaperValue("landing_mlg_touchdown_s", "landing", "main gear touchdown time [s]", 24.3, "§3.2.3", 2, True),
    PaperValue("landing_nlg_touchdown_s", "landing", "nose gear touchdown time [s]", 24.8, "§3.2.3", 2, True),
    PaperValue("landing_t_peak_hook_s", "landing", "time of the peak arresting load [s]", 25.5,
               "§3.2.3, Fig. 15c", 2, True),
    PaperValue("landing_t_stop_s", "landing", "stop time [s]", 27.0, "§3.2.3", 2),
    PaperValue("landing_engage_to_stop_s", "landing", "engagement to stop [s]", 2.7, "§3.2.3", 2),
    PaperValue("landing_decel_mps2", "landing", "peak deceleration, 10 Hz low-pass [m/s²]", 27.6,
               "§3.2.2, Fig. 12d", 1),
    PaperValue("landing_vert_accel_mps2", "landing", "peak vertical acceleration magnitude, 10 Hz low-pass [m/s²]",
               14.0, "§3.2.2, Fig. 12c", 1),
    PaperValue("landing_mlg_kN", "landing", "peak main-gear vertical tire load [kN]", 400.0, "§3.2.3, Fig. 15b", 0),
    PaperValue("landing_nlg_kN", "landing", "peak nose-gear vertical tire load [kN]", 200.0, "§3.2.3, Fig. 15b", 0),
)


def _get(d: dict | None, *keys):
    for k in keys:
        if d is None:
            return None
        d = d.get(k)
    return d


def _absmax(v):
    return None if v is None else max(abs(x) for x in v)


def _max(*vals):
    vals = [v for v in vals if v is not None]
    return max(vals) if vals else None


# Ours for each PAPER key, from runs = {"trim": summary, "calm": summary, "table5": summary,
# "landing": summary}, each trap summary with the report's "derived" dict (trap_derived).
OURS: dict[str, Callable[[dict], float | None]] = {
    "trim_roll_deg": lambda r: _get(r, "trim", "final", "roll_deg"),
    "trim_rate_dps": lambda r: _absmax([_get(r, "trim", "final", k) for k in ("p_dps", "q_dps", "r_dps")])
    if _get(r, "trim", "final") else None,
    "trim_climb_mps": lambda r: _get(r, "trim", "final", "climb_rate_mps"),
    "approach_airspeed_mps": lambda r: _get(r, "calm", "approach", "airspeed_mps"),
    "approach_sink_mps": lambda r: _get(r, "calm", "approach", "sink_rate_mps"),
    "approach_glide_deg": lambda r: _get(r, "calm", "approach", "glide_deg"),
    "approach_aoa_deg": lambda r: _get(r, "calm", "approach", "aoa_deg"),
    "approach_pitch_deg": lambda r: _get(r, "calm", "approach", "pitch_deg"),
    "t5_peak_paper_kN": lambda r: _get(r, "table5", "peak_hook_load_kN"),
    "t5_peak_mil_kN": lambda r: _get(r, "table5", "peak_hook_load_kN"),
    "t5_peak10_mil_kN": lambda r: _get(r, "table5", "peak_hook_load_10hz_kN"),
    "t5_stop_paper_m": lambda r: _get(r, "table5", "stopping_distance_m"),
    "t5_stop_mil_m": lambda r: _get(r, "table5", "stopping_distance_m"),
    "t5_ln_paper": lambda r: _get(r, "table5", "derived", "ln_peak"),
    "t5_ln_mil": lambda r: _get(r, "table5", "derived", "ln_peak"),
    "t5_dn_at_peak": lambda r: _get(r, "table5", "derived", "dn_at_ln_peak"),
    "landing_t_engage_s": lambda r: _get(r, "landing", "t_engage_s"),
    "landing_pitch_engage_deg": lambda r: _get(r, "landing", "derived", "pitch_at_engage_deg"),
    "landing_roll_engage_deg": lambda r: None if _get(r, "landing", "derived", "roll_at_engage_deg") is None
    else abs(_get(r, "landing", "derived", "roll_at_engage_deg")),
    "landing_mlg_touchdown_s": lambda r: _get(r, "landing", "derived", "mlg_touchdown_s"),
    "landing_nlg_touchdown_s": lambda r: _get(r, "landing", "derived", "nlg_touchdown_s"),
    "landing_t_peak_hook_s": lambda r: _get(r, "landing", "derived", "t_peak_hook_s"),
    "landing_t_stop_s": lambda r: _get(r, "landing", "t_stop_s"),
    "landing_engage_to_stop_s": lambda r: _get(r, "landing", "engage_to_stop_s"),
    "landing_decel_mps2": lambda r: _get(r, "landing", "peak_decel_mps2"),
    "landing_vert_accel_mps2": lambda r: _absmax(_get(r, "landing", "vertical_accel_range_mps2")),
    "landing_mlg_kN": lambda r: _max(_get(r, "landing", "peak_mlg_left_kN"), _get(r, "landing", "peak_mlg_right_kN")),
    "landing_nlg_kN": lambda r: _get(r, "landing", "peak_nlg_kN"),
}

# ROM against full-order, the Table 5 case: (quantity, summary key or callable, decimals).
ROM_ROWS = (
    ("peak arresting load [kN]", "peak_hook_load_kN", 0),
    ("peak arresting load, 10 Hz low-pass [kN]", "peak_hook_load_10hz_kN", 0),
    ("stopping distance [m]", "stopping_distance_m", 2),
    ("engagement to stop [s]", "engage_to_stop_s", 3),
    ("peak deceleration, 10 Hz low-pass [m/s²]", "peak_decel_mps2", 1),
    ("peak main left tire load [kN]", "peak_mlg_left_kN", 0),
    ("peak main right tire load [kN]", "peak_mlg_right_kN", 0),
    ("peak nose tire load [kN]", "peak_nlg_kN", 0),
    ("trap wall time [s] (full-order: engagement to stop; ROM: threshold to stop)", "wall_s", 2),
)


def _with_args(command: str, cli_args: str) -> str:
    return f"{command} {cli_args}".strip() if cli_args else command


def _difference(ours, ref):
    if ours is None or ref is None:
        return None, None
    diff = float(ours) - float(ref)
    return diff, (None if ref == 0 else 100.0 * diff / abs(ref))


def comparison_rows(runs: dict, cli_args: str = "") -> list[dict]:
    """One row per PAPER value: the paper's, ours from runs (None where that run is missing or gave
    none), the difference ours - paper (absolute and % of the paper's; % None where the paper's is 0)."""
    rows = []
    for p in PAPER:
        ours = OURS[p.key](runs)
        ours = None if ours is None else float(ours)
        diff, pct = _difference(ours, p.value)
        rows.append({"key": p.key, "case": p.case, "quantity": p.quantity, "paper": p.value, "source": p.source,
                     "ours": ours, "difference": diff, "difference_pct": pct, "digits": p.digits,
                     "derived": p.derived, "command": _with_args(COMMANDS[p.case], cli_args)})
    return rows


def rom_rows(fom: dict, rom: dict, cli_args: str = "") -> list[dict]:
    """The ROM's Table 5 case against the full-order model's (difference ROM - full-order)."""
    rows = []
    for quantity, key, digits in ROM_ROWS:
        f, r = fom.get(key), rom.get(key)
        diff, pct = _difference(r, f)
        rows.append({"quantity": quantity, "key": key, "fullorder": f, "rom": r, "difference": diff,
                     "difference_pct": pct, "digits": digits,
                     "command": f"`{_with_args(COMMANDS['table5'], cli_args)}` against "
                                f"`{_with_args(COMMANDS['table5_rom'], cli_args)}`"})
    return rows


def _num(v, digits: int) -> str:
    if v is None:
        return "—"
    s = f"{v:.{digits}f}"
    return s[1:] if s.startswith("-") and float(s) == 0 else s  # no "-0.00"


def _signed(v, digits: int) -> str:
    s = f"{v:+.{digits}f}"
    return s[1:] if float(s) == 0 else s  # "0.00", not "+0.00"


def _diff_cell(diff, pct, digits: int) -> str:
    if diff is None:
        return "—"
    if pct is None:
        return _signed(diff, digits)
    return _signed(diff, digits) + (f" ({pct:+.1f} %)" if abs(pct) >= 0.05 or pct == 0 else f" ({pct:+.2g} %)")


def _paper_cell(value: float, source: str) -> str:
    return f"{value:g} ({source})"


FIGURES = (
    ("trim_fig8.png", "Fig. 8 equivalent: the trim case from 67 m/s, pitch 5.5°, roll 7° to level flight."),
    ("approach_fig11.png", "Fig. 11 equivalent: the default scenario's approach, side and top views."),
    ("approach_fig13.png", "Fig. 13 equivalent: the default scenario's attitude and controls on the approach."),
    ("trap_fig12.png", "Fig. 12 equivalent: velocity and acceleration, approach then the full-order trap "
                       "(default scenario)."),
    ("trap_fig15.png", "Fig. 15 equivalent: tire, hook, buffer and pendant loads of the full-order trap "
                       "(default scenario)."),
    ("trap_fig10.png", "Fig. 10 equivalent: the Table 5 case's non-dimensional arresting load against the "
                       "MIL-STD-2066 trend (an assumed shape, see hil/config/data/mil_std_2066_trend.toml)."),
    ("rom_vs_fullorder.png", "The Table 5 case with both backends: hook load and the three tire loads, "
                             "ROM against the full-order model."),
)

NOTES = (
    "**Approach.** Ours is the calm-air approach (no wake, no deck motion), the case the paper's steady "
    "numbers describe; the glide angle is the air-mass glide angle, while the deck-frame beam is set "
    "steeper for the wind over deck (README, Modelling choices: Approach geometry).",
    "**Trim.** The paper gives no final numbers for Fig. 8, only steady level flight, so the reference is "
    "0 roll, 0 rates and 0 climb rate; the percentage is not defined.",
    "**Table 5.** The arresting engine's cam is designed for MIL-STD-2066's runout of this case, so the "
    "stopping distance lands near 69 m by design; the peak load and its shape come out of the dynamics. "
    "MIL-STD-2066's forcing functions are rigid-body load shapes, so the 10 Hz low-passed peak is the fairer "
    "comparison with its 563 kN.",
    "**Fig. 10.** L_N = F R / (M v²) with the correction factor c = 1 and D_N = x / R (the paper's Eqs. 7-8 "
    "lost their text). The MIL-STD-2066 curve drawn is an assumed shape with its peak where the paper puts "
    "it (0.76 at D_N = 0.75).",
    "**Deceleration and time to stop.** The paper's 27.6 m/s² peak and 2.7 s from engagement to stop do not "
    "fit its own Table 5 (a constant 27.6 m/s² already needs 73.5 m from 63.7 m/s). This model matches "
    "Table 5, so it decelerates harder and stops sooner than §3.2 says.",
    "**Gear loads.** The mains see less and the nose gear more than the paper's 400 kN and 200 kN: the hook "
    "pulls 2.5 m below the centre of gravity and pitches the nose down onto the nose gear, and the gears "
    "keep physics.md's parameters for a 14 t, 0.5 m stroke class (README, What the paper says).",
    "**Times.** The engagement, touchdown, peak and stop times are on the scenario's clock and follow from "
    "where the approach reaches the threshold (seeded wake and deck motion); the durations between them "
    "are the comparable part.",
)


def render_markdown(rows: list[dict], rom_table: list[dict], figures: list[str], rom_info: dict | None = None,
                    wall_s: dict | None = None, cli_args: str = "", seed: int | None = None,
                    environment: str | None = None) -> str:
    """report.md: the comparison tables by case, the ROM table, the figures (linked by file name,
    relative to the page) and the notes; seed: the default scenario's environment seed, environment:
    its air wake and deck motion in words (default: both on)."""
    out = ["# tailhook validation report", "",
           "The paper's cases run by `" + _with_args("tailhook report --out DIR", cli_args) + "`: its numbers "
           "(Table 5 and §3.2) beside ours, the difference (ours − paper, and % of the paper's), and the command "
           "that gives ours. Rows marked † are derived by the report from that command's trap log (they are not "
           "in its JSON).", ""]
    for case, title in CASE_TITLES.items():
        if case == "landing":
            if environment is not None:
                title = title.replace("in the air wake with deck motion", environment)
            if seed is not None:
                title = title.replace(", and its trap", f" (seed {seed}), and its trap")
        case_rows = [r for r in rows if r["case"] == case]
        if not case_rows:
            continue
        out += [f"## {title}", "", "| quantity | paper | ours | difference | command |", "|---|---|---|---|---|"]
        for r in case_rows:
            d = r["digits"]
            out.append(f"| {r['quantity']}{' †' if r['derived'] else ''} | {_paper_cell(r['paper'], r['source'])} | "
                       f"{_num(r['ours'], d)} | {_diff_cell(r['difference'], r['difference_pct'], d)} | "
                       f"`{r['command']}` |")
        out.append("")
    if rom_table:
        out += ["## ROM against the full-order model (Table 5 case)", ""]
        if rom_info:
            comps = ", ".join(f"{k}: {v}" for k, v in rom_info.get("components", {}).items())
            out += [f"ROM artifact `{Path(str(rom_info.get('artifact', '?'))).name}` ({rom_info.get('kind', '?')}; "
                    f"{comps}).", ""]
            if rom_info.get("model_hash_match") is False:
                out += ["**Warning:** the ROM was trained on another full-order model configuration.", ""]
            if rom_info.get("conditions_outside"):
                out += ["**Outside the training range:** " + "; ".join(rom_info["conditions_outside"]), ""]
        out += ["| quantity | full-order | ROM | difference | command |", "|---|---|---|---|---|"]
        for r in rom_table:
            d = r["digits"]
            out.append(f"| {r['quantity']} | {_num(r['fullorder'], d)} | {_num(r['rom'], d)} | "
                       f"{_diff_cell(r['difference'], r['difference_pct'], d)} | {r['command']} |")
        walls = {r["key"]: r for r in rom_table}.get("wall_s")
        if walls and walls["fullorder"] and walls["rom"]:
            out += ["", f"The ROM's trap took {walls['fullorder'] / walls['rom']:.0f} times less wall time than the "
                        "full-order trap, as the two commands report it (the full-order count starts at the "
                        "engagement, the ROM's at the threshold: the ratio understates the ROM's speed-up a little)."]
        out.append("")
    if figures:
        out += ["## Figures", ""]
        captions = dict(FIGURES)
        for name in figures:
            cap = captions.get(name, name)
            out += [f"![{cap}]({name})", "", f"*{cap}*", ""]
    out += ["## What differs, and why", ""] + [f"- {n}" for n in NOTES] + [""]
    if wall_s:
        out += ["Wall time of each run as the report made it (numba compilation included where its cache was "
                "cold): " + ", ".join(f"{k} {v:.1f} s" for k, v in wall_s.items()) + ".", ""]
    return "\n".join(out)


def trap_derived(log: np.ndarray, t0: float, summary: dict) -> dict:
    """What the report reads off a trap log (columns fullorder.arrest.COL; t0: scenario time of the
    log's zero) beyond the run's summary: attitude at engagement, gear touchdown times, time of the
    peak hook load, and the peak of the non-dimensional load (paper Fig. 10) with its D_N."""
    from fullorder.arrest import COL

    from .plots import nondimensional_load

    t = log[:, COL["t_s"]] + t0
    out = {"pitch_at_engage_deg": None, "roll_at_engage_deg": None, "t_peak_hook_s": None,
           "ln_peak": None, "dn_at_ln_peak": None}

    def first(mask):
        i = np.flatnonzero(mask)
        return float(t[i[0]]) if i.size else None

    out["mlg_touchdown_s"] = first((log[:, COL["main_left_tire_N"]] > 1.0) | (log[:, COL["main_right_tire_N"]] > 1.0))
    out["nlg_touchdown_s"] = first(log[:, COL["nose_tire_N"]] > 1.0)
    if summary.get("engaged") and summary.get("t_engage_s") is not None:
        i = min(int(np.searchsorted(t, summary["t_engage_s"])), len(t) - 1)
        out["pitch_at_engage_deg"] = math.degrees(log[i, COL["pitch_rad"]])
        out["roll_at_engage_deg"] = math.degrees(log[i, COL["roll_rad"]])
        after = t >= summary["t_engage_s"]
        out["t_peak_hook_s"] = float(t[after][np.argmax(log[after, COL["hook_load_N"]])])
        if summary.get("stopping_distance_m") and summary.get("mass_kg"):
            d_n, l_n = nondimensional_load(log, t0, summary)
            if l_n.size:
                k = int(np.argmax(l_n))
                out["ln_peak"], out["dn_at_ln_peak"] = float(l_n[k]), float(d_n[k])
    return out


def overlay_figure(fom_log: np.ndarray, rom_log: np.ndarray, out_dir: Path,
                   name: str = "rom_vs_fullorder.png", title: str | None = None) -> Path:
    """Hook load and the three tire loads, full-order against ROM, against the time since the
    threshold (both logs: columns fullorder.arrest.COL, t_s from the threshold)."""
    import matplotlib.pyplot as plt

    from fullorder.arrest import COL

    from .plots import _save

    panels = (("hook_load_N", "hook (arresting) load [kN]"), ("nose_tire_N", "nose tire vertical load [kN]"),
              ("main_left_tire_N", "main left tire vertical load [kN]"),
              ("main_right_tire_N", "main right tire vertical load [kN]"))
    fig, axs = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for ax, (col, ylabel) in zip(axs.flat, panels):
        ax.plot(fom_log[:, COL["t_s"]], fom_log[:, COL[col]] / 1e3, "k", lw=1.2, label="full-order")
        ax.plot(rom_log[:, COL["t_s"]], rom_log[:, COL[col]] / 1e3, "C3", lw=1.0, ls="--", label="ROM")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    for ax in axs[1]:
        ax.set_xlabel("time since the threshold [s]")
    fig.suptitle(title or "Table 5 case: ROM against the full-order model")
    return _save(fig, Path(out_dir) / name)


def _write_text(path: Path, text: str) -> Path:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)  # atomic: a reader never sees half a file
    return path


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _trap_progress(progress, label: str):
    """run_arrest's (t, limit) callback as a line through progress every 0.5 s of trap time."""
    state = {"next": 0.0}

    def cb(t: float, limit: float) -> None:
        if t >= state["next"]:
            progress(f"  {label}: t = {t:.2f} s of at most {limit:.1f} s")
            state["next"] = math.floor(t / 0.5) * 0.5 + 0.5
    return cb


def write_report(cfg: Config, out_dir: Path, progress=print, cli_args: str = "") -> dict:
    """Run the paper's cases, write the figures and report.md into out_dir (each file atomically)
    and return a JSON-able summary: files (the paths written), rows (paper against ours), rom_rows,
    runs (each run's summary), wall_s (per run and total). cli_args: configuration options the
    report was run with (e.g. "--seed 3"), appended to the commands on the page."""
    from .plots import approach_figures, trap_figures, trim_figure
    from .roms import load_rom
    from .scenario.runs import run_approach, run_arrest, run_trim

    t_all = time.perf_counter()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    progress = progress or (lambda _m: None)
    walls: dict[str, float] = {}
    files: list[Path] = []

    def timed(name, fn):
        t = time.perf_counter()
        res = fn()
        walls[name] = time.perf_counter() - t
        return res

    progress("report: trim case")
    trim = timed("trim", lambda: run_trim(cfg))
    files += trim_figure(trim.log, out_dir)

    progress("report: calm approach (no wake, no deck motion)")
    calm_cfg = cfg.with_value("environment", "air_wake.enabled", False).with_value(
        "environment", "deck_motion.enabled", False)
    calm = timed("calm approach", lambda: run_approach(calm_cfg))

    progress("report: Table 5 case, ROM backend")
    rom = load_rom(None, cfg)
    t5_rom, _, t5_rom_trap, _ = timed("Table 5 ROM", lambda: run_arrest(
        cfg, "arrest", rom=rom, progress=_trap_progress(progress, "ROM trap")))

    progress("report: Table 5 case, full-order backend (about a minute)")
    t5, _, t5_trap, t5_handover = timed("Table 5 full-order", lambda: run_arrest(
        cfg, "arrest", progress=_trap_progress(progress, "full-order trap")))
    if t5_trap is None or t5_rom_trap is None:
        raise RuntimeError("the Table 5 case did not reach its trap")
    t5["derived"] = trap_derived(t5_trap.log, t5_handover.t_s, t5)

    progress("report: default scenario, approach and full-order trap (about a minute)")
    landing, approach, trap, handover = timed("default scenario full-order", lambda: run_arrest(
        cfg, "default", progress=_trap_progress(progress, "full-order trap")))

    progress("report: figures")
    files += approach_figures(approach.log, approach.beam_tan, out_dir)
    if trap is not None:
        landing["derived"] = trap_derived(trap.log, handover.t_s, landing)
        # Figs. 12 and 15 from the default scenario's landing, as the paper's; its Fig. 10 below is
        # the Table 5 case's (the centred arrestment), which replaces this run's.
        files += [p for p in trap_figures(trap.log, handover.t_s, landing, approach.log, out_dir)
                  if p.name != "trap_fig10.png"]
    with tempfile.TemporaryDirectory(dir=out_dir, prefix=".report-") as tmp:
        for p in trap_figures(t5_trap.log, t5_handover.t_s, t5, None, Path(tmp)):
            if p.name == "trap_fig10.png":
                os.replace(p, out_dir / p.name)
                files.append(out_dir / p.name)
    files.append(overlay_figure(
        t5_trap.log, t5_rom_trap.log, out_dir,
        title=f"Table 5 case: ROM against the full-order model (peak hook load "
              f"{t5_rom['peak_hook_load_kN']:.0f} vs {t5['peak_hook_load_kN']:.0f} kN)"))

    runs = {"trim": trim.summary, "calm": calm.summary, "table5": t5, "table5_rom": t5_rom, "landing": landing}
    rows = comparison_rows(runs, cli_args)
    rtable = rom_rows(t5, t5_rom, cli_args)
    names = [p.name for p in files]
    figures = [n for n, _ in FIGURES if n in names]
    env = cfg.environment
    wake, deck = env["air_wake"]["enabled"], env["deck_motion"]["enabled"]
    environment = ("in the air wake with deck motion" if wake and deck else "in the air wake, no deck motion" if wake
                   else "in calm air with deck motion" if deck else "in calm air, no deck motion")
    md = render_markdown(rows, rtable, figures, t5_rom.get("rom"), walls, cli_args, env.get("seed"), environment)
    files.append(_write_text(out_dir / "report.md", md))
    walls["total"] = time.perf_counter() - t_all
    progress(f"report: {len(files)} files in {out_dir} ({walls['total']:.0f} s)")
    summary = {"out_dir": str(out_dir), "files": [str(p) for p in files], "rows": rows, "rom_rows": rtable,
               "runs": runs, "wall_s": walls}
    summary = _jsonable(summary)
    json.dumps(summary)  # JSON-able, or fail here rather than in the caller
    return summary
