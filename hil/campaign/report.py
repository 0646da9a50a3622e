"""A campaign's figures (PNG) and its Markdown summary: outcomes, exceedance curves with their 95 %
bands, the load against the engaging conditions, the touchdown scatter, and the full-order checks."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rom.dataset import write_bytes_atomic  # noqa: E402

from ..plots import _save  # noqa: E402
from .landing import OUTCOMES  # noqa: E402
from .statistics import LOADS  # noqa: E402


def campaign_figures(table: dict, summary: dict, confirm: list, out: Path) -> list[Path]:
    """The PNGs into out; returns their paths."""
    res, cond = table["results"], table["conditions"]
    name = table["attrs"]["name"]
    paths = []
    keys = [k for k in LOADS if summary["loads"][k]["n"]]
    fig, axs = plt.subplots((len(keys) + 1) // 2, 2, figsize=(11, 3.1 * ((len(keys) + 1) // 2)))
    for ax, key in zip(axs.flat, keys):
        e = summary["loads"][key]["exceedance"]
        x, p = np.array(e["x"]), np.array(e["p"])
        ax.fill_between(x, np.maximum(e["low"], 1e-5), e["high"], step="post", alpha=0.25, label="95 % band")
        ax.step(x, np.where(p > 0, p, np.nan), where="post", lw=1.4, label="P(peak > x)")
        ax.set_yscale("log")
        ax.set_ylim(0.5 / summary["landings"], 1.0)
        ax.set_xlabel(LOADS[key])
        ax.set_ylabel("exceedance")
        ax.grid(alpha=0.3, which="both")
    axs.flat[0].legend(fontsize=8)
    for ax in list(axs.flat)[len(keys):]:
        ax.axis("off")
    fig.suptitle(f"campaign {name}: exceedance of the peak loads ({summary['landings']} landings)")
    paths.append(_save(fig, out / "campaign_exceedance.png"))

    fig, axs = plt.subplots(1, 3, figsize=(14, 4))
    counts = [summary["outcomes"][o] for o in OUTCOMES]
    axs[0].bar(range(len(OUTCOMES)), counts, color="tab:blue")
    axs[0].set_xticks(range(len(OUTCOMES)), [o.replace("_", " ") for o in OUTCOMES], rotation=30, fontsize=8)
    axs[0].set_ylabel("landings")
    for i, c in enumerate(counts):
        axs[0].text(i, c, str(c), ha="center", va="bottom", fontsize=8)
    axs[0].set_title(f"outcomes; wires {summary['wires']}", fontsize=9)
    trap = res["outcome"] == OUTCOMES.index("trap")
    sc = axs[1].scatter(res["engaging_speed_mps"][trap], res["peak_hook_load_10hz_kN"][trap], s=6,
                        c=cond["mass_kg"][trap] if np.isfinite(cond["mass_kg"]).all() else None, cmap="viridis")
    if np.isfinite(cond["mass_kg"]).all():
        fig.colorbar(sc, ax=axs[1], label="mass [kg]")
    for rec in confirm:
        axs[1].plot(res["engaging_speed_mps"][rec["index"]], rec["fullorder"]["peak_hook_load_10hz_kN"], "rx", ms=6)
    axs[1].set_xlabel("engaging speed relative to the deck [m/s]")
    axs[1].set_ylabel("peak hook load, 10 Hz [kN]")
    axs[1].set_title("traps (x: full-order re-runs)", fontsize=9)
    axs[1].grid(alpha=0.3)
    for i, o in enumerate(OUTCOMES):
        sel = res["outcome"] == i
        if sel.any():
            axs[2].scatter(res["touchdown_off_centre_m"][sel], res["touchdown_sink_rate_mps"][sel], s=6, label=o)
    axs[2].set_xlabel("hook off the centreline at touchdown [m]")
    axs[2].set_ylabel("sink rate at touchdown [m/s]")
    axs[2].legend(fontsize=7)
    axs[2].grid(alpha=0.3)
    paths.append(_save(fig, out / "campaign_outcomes.png"))

    if confirm:
        fig, ax = plt.subplots(figsize=(5.5, 5))
        fom = np.array([c["fullorder"]["peak_hook_load_10hz_kN"] for c in confirm])
        rom = np.array([c["rom"]["peak_hook_load_10hz_kN"] for c in confirm])
        lim = [0.95 * min(fom.min(), rom.min()), 1.05 * max(fom.max(), rom.max())]
        ax.plot(lim, lim, "k-", lw=0.8)
        tol = summary.get("confirm_tolerance", 0.0)
        ax.fill_between(lim, np.array(lim) * (1 - tol), np.array(lim) * (1 + tol), alpha=0.2,
                        label=f"±{100 * tol:.1f} % (the ROM's validated error)")
        ax.plot(fom, rom, "o")
        for c, f, r in zip(confirm, fom, rom):
            ax.annotate(str(c["index"]), (f, r), fontsize=7)
        ax.set_xlabel("full-order 10 Hz peak hook load [kN]")
        ax.set_ylabel("ROM 10 Hz peak hook load [kN]")
        ax.set_title(f"the {len(confirm)} worst landings again with the full-order model", fontsize=9)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        paths.append(_save(fig, out / "campaign_confirm.png"))
    return paths


def _fmt(v, f=".3g"):
    return "–" if v is None else format(v, f)


def summary_markdown(table: dict, summary: dict, confirm: list, command: str) -> str:
    a = table["attrs"]
    s = summary
    lines = [f"# Campaign `{a['name']}`: {s['landings']} landings", "",
             f"Made by `{command}`. Seed {a['seed']}, campaign digest `{a['digest'][:12]}`, code "
             f"`{a['code_version']}`, ROM `{Path(a['rom']).name}`, {', '.join(f'{k} {v}' for k, v in a['versions'].items())}.",
             "", "## Outcomes (rates with exact 95 % intervals)", "", "| outcome | landings | rate | 95 % interval |",
             "|---|---|---|---|"]
    for key, label in (("boarding_rate", "trap (boarded)"), ("bolter_rate", "bolter (incl. hook skip)"),
                       ("hook_skip_rate", "hook skip"), ("ramp_strike_rate", "ramp strike")):
        r = s[key]
        lines.append(f"| {label} | {r['count']} | {100 * r['rate']:.1f} % | {100 * r['ci95'][0]:.1f}–{100 * r['ci95'][1]:.1f} % |")
    other = {k: v for k, v in s["outcomes"].items() if k not in ("trap", "bolter", "hook_skip", "ramp_strike") and v}
    lines += ["", f"Wires caught: {', '.join(f'wire {w}: {n}' for w, n in s['wires'].items())}."
              + (f" Other outcomes: {other}." if other else "")
              + "".join(f" Landing {f['index']} failed: {f['error']}." for f in s["failures"]),
              f"Ramp clearance: least {_fmt(s['ramp_clearance_m']['min'], '.2f')} m, 1st percentile "
              f"{_fmt(s['ramp_clearance_m']['p1'], '.2f')} m. Touchdown sink rate "
              f"{_fmt(s['touchdown']['touchdown_sink_rate_mps']['mean'], '.2f')} ± "
              f"{_fmt(s['touchdown']['touchdown_sink_rate_mps']['std'], '.2f')} m/s; hook off the centreline "
              f"{_fmt(s['touchdown']['touchdown_off_centre_m']['mean'], '.2f')} ± "
              f"{_fmt(s['touchdown']['touchdown_off_centre_m']['std'], '.2f')} m.",
              "", "## Peak loads", "", "| load | landings | mean | median | 90 % | 99 % | max |", "|---|---|---|---|---|---|---|"]
    for key, d in s["loads"].items():
        if d["n"]:
            lines.append(f"| {d['label']} | {d['n']} | {d['mean']:.4g} | {d['p50']:.4g} | {d['p90']:.4g} | {d['p99']:.4g} | {d['max']:.4g} |")
    env = s["rom_envelope"]
    lines += ["", "Exceedance curves with their 95 % bands: `campaign_exceedance.png`; outcomes, load against "
              "engaging speed and the touchdown scatter: `campaign_outcomes.png`.", "",
              f"The ROM's envelope monitor fired on {env['traps_monitor_fired']['count']} of "
              f"{env['traps_monitor_fired']['of']} traps ({env['landings_monitor_fired']['count']} of all landings); "
              f"{env['landings_conditions_outside']['count']} landings had threshold conditions outside the ROM's "
              "training ranges.", "", "## The worst landings (by the 10 Hz peak hook load)", "",
              "| landing | hook load 10 Hz [kN] | wire | engaging speed [m/s] | mass [kg] | sink at touchdown [m/s] | "
              "off-centre [m] | controller |", "|---|---|---|---|---|---|---|---|"]
    for w in s["worst"]:
        r, c = w["results"], w["conditions"]
        lines.append(f"| {w['index']} | {r['peak_hook_load_10hz_kN']:.1f} | {r['wire']} | {_fmt(r['engaging_speed_mps'], '.1f')} | "
                     f"{_fmt(c.get('mass_kg'), '.0f')} | {_fmt(r['touchdown_sink_rate_mps'], '.2f')} | "
                     f"{_fmt(r['touchdown_off_centre_m'], '.2f')} | {c['controller']} |")
    if confirm:
        ok = sum(c["within_tolerance"] for c in confirm)
        tol = s["confirm_tolerance"]
        lines += ["", f"## Full-order re-runs of the {len(confirm)} worst", "",
                  f"{ok} of {len(confirm)} within ±{100 * tol:.1f} % (the ROM's validated worst error of the 10 Hz peak "
                  "hook load on the held-out landings). Figure: `campaign_confirm.png`.", "",
                  "| landing | ROM [kN] | full-order [kN] | error | wire ROM / full-order | stopping distance ROM / "
                  "full-order [m] | full-order energy balance | full-order wall [s] |", "|---|---|---|---|---|---|---|---|"]
        for c in confirm:
            r, f = c["rom"], c["fullorder"]
            lines.append(f"| {c['index']} | {r['peak_hook_load_10hz_kN']:.1f} | {f['peak_hook_load_10hz_kN']:.1f} | "
                         f"{100 * c['peak_hook_load_10hz_err']:.1f} %{'' if c['within_tolerance'] else ' (outside)'} | "
                         f"{r['wire']} / {f['wire']} | {_fmt(r['stopping_distance_m'], '.2f')} / "
                         f"{_fmt(f['stopping_distance_m'], '.2f')} | {_fmt(f['energy_balance_error'], '.1e')}"
                         f"{' (suspect)' if c['fullorder_suspect'] else ''} | {f['wall_s']:.0f} |")
    if "throughput" in s:
        t = s["throughput"]
        lines += ["", f"Throughput: {t['landings_per_min_one_process']:.0f} landings per minute of one process (the "
                  "landings' own wall times in the table)"
                  + (f"; this call flew {t['landings']} with {t['workers']} workers in {t['wall_s']:.0f} s "
                     f"({t['landings_per_min']:.0f} per minute)" if t["landings"] else "") + "."]
    return "\n".join(lines) + "\n"


def write_markdown(path: Path, text: str) -> None:
    write_bytes_atomic(path, text.encode())
