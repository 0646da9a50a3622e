"""ROM validation against the full-order model: every landing of a held-out dataset flown again
with the ROM backend from the same threshold conditions, compared with the stored full-order result.

Errors per case (fractions): peak hook load (raw, and the 10 Hz low-passed peak loads reports
quote), stopping distance, the hook-load history's RMS difference over the full-order run from
engagement to stop (normalised by its peak), the worst of the three gears' peak tire loads, and the
peak hook stress: raw; low-passed at 10 Hz (the full-order hook rings at hundreds of hertz and its
raw peaks are one-sample spikes of that ringing); and quasi-static, the stress of the hook's beams'
end forces low-passed at 10 Hz (fullorder.arrest.quasi_static_stress_MPa: the full-order model's
from its snapshots, the ROM's from its hook's stress inputs), since the stress law rectifies the
ringing, whose mean then stays in the low-passed stress. A case diverges when the ROM run goes
non-finite or does not stop where the full-order one did. The speed-up is measured in the same run:
the full-order trap (partitioned, as the ROM flies; warmed up first, as `tailhook bench rom` does,
so that compiling its kernels is not counted) and the ROM trap of the same case, wall clock on this
machine.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import numpy as np

from fullorder.arrest import COL, peak_stress_10hz_MPa, quasi_static_stress_MPa
from rom.dataset import SUSPECT_ENERGY_ERROR, DatasetError, is_suspect, load_manifest, read_run, run_file
from rom.lumped.hook_stress import hook_end_forces_history, new_hook_stress_work

from .config import Config
from .datagen.cases import landing_config
from .roms import warm_up_fullorder
from .scenario.arrest import handover_at_threshold, run_trap
from .scenario.rom_trap import run_trap_rom

METRICS = ("peak_hook_load_err", "peak_hook_load_10hz_err", "stopping_distance_err", "hook_load_nrmse",
           "gear_peak_err", "hook_stress_err", "hook_stress_10hz_err", "hook_stress_quasi_static_err")
ROM_REPEATS = 3  # timed ROM runs of a case for the speed-up
SLOW_ROM_S = 10.0  # s: a ROM trap this slow is timed once
GEAR_PEAKS = ("peak_nlg_kN", "peak_mlg_left_kN", "peak_mlg_right_kN")
STRESS_PEAKS = ("max_hook_stress_MPa", "max_hook_stress_10hz_MPa", "max_hook_stress_quasi_static_MPa")


def fullorder_quasi_static_stress_MPa(arr: dict, beams) -> float | None:
    """The full-order run's quasi-static hook stress [MPa] (quasi_static_stress_MPa) from its stored
    snapshots' beam end forces (arr: rom.dataset.read_run's arrays; beams: the hook's BeamSet), the
    segments' samples put on one uniform grid; None for a run stored without them. For datasets made
    before the summary kept the stress of every step: their 10 ms samples alias the hook's ringing."""
    groups = sorted({k.split("/")[1] for k in arr if k.startswith("snapshots/") and k.endswith("/beam_force")}, key=int)
    if not groups:
        return None
    t = np.concatenate([arr[f"snapshots/{g}/t_s"] for g in groups])
    forces = np.concatenate([arr[f"snapshots/{g}/beam_force"] for g in groups])
    if forces.shape[1:] != (beams.length.size, 7):
        raise DatasetError(f"snapshots hold {forces.shape[1]} beams' end forces, and the hook has {beams.length.size}: "
                           "not this hook's run")
    t, first = np.unique(t, return_index=True)
    if t.size < 2:
        return None
    dt = float(np.median(np.diff(t)))
    grid = np.arange(t[0], t[-1] + 0.5 * dt, dt)
    flat = forces[first].reshape(t.size, -1)
    uniform = np.stack([np.interp(grid, t, flat[:, c]) for c in range(flat.shape[1])], axis=1)
    return quasi_static_stress_MPa(beams, uniform.reshape(grid.size, *forces.shape[1:]), dt)


def rom_quasi_static_stress_MPa(rom, res) -> float:
    """The ROM trap's quasi-static hook stress [MPa]: its lumped hook's beam end forces recomputed from
    the stress inputs it logged (res: run_trap_rom's result)."""
    ms, inputs = rom.hook.stress, res.hook_stress_inputs
    ends = np.zeros((inputs.shape[0], ms.beams.length.size, 7))
    hook_end_forces_history(ms, new_hook_stress_work(ms), np.ascontiguousarray(inputs), ends)
    return quasi_static_stress_MPa(ms.beams, ends, float(np.median(np.diff(res.log[:, COL["t_s"]]))))


def _rel(a, b) -> float | None:
    """|a - b| / |b|; None where the ROM does not model the quantity (a None)."""
    return None if a is None else abs(a - b) / max(abs(b), 1e-12)


def case_errors(rom: dict, rom_log: np.ndarray, fom: dict, fom_t: np.ndarray, fom_hook_N: np.ndarray) -> dict:
    """METRICS of one case, plus `diverged`; rom/fom: the trap summaries."""
    diverged = rom["outcome"] == "diverged" or (fom["outcome"] == "stopped" and rom["outcome"] != "stopped")
    out = {"diverged": bool(diverged)}
    if not (rom["engaged"] and fom["engaged"]):
        out.update({m: None for m in METRICS})
        out["diverged"] = out["diverged"] or rom["engaged"] != fom["engaged"]
        return out
    t0, t1 = fom["t_engage_s"], fom["t_stop_s"] if fom["t_stop_s"] is not None else fom_t[-1]
    t_rom = rom_log[:, COL["t_s"]]
    if rom["outcome"] == "stopped":  # the load history up to the earlier stop: the ROM's log ends at its
        t1 = min(t1, t_rom[-1])      # own (the cable still holds the aircraft; the stop is its own metric)
    window = (fom_t >= t0) & (fom_t <= t1)
    rom_hook = np.interp(fom_t[window], t_rom, rom_log[:, COL["hook_load_N"]], right=0.0)
    ref = fom_hook_N[window]
    out.update(
        peak_hook_load_err=_rel(rom["peak_hook_load_kN"], fom["peak_hook_load_kN"]),
        peak_hook_load_10hz_err=_rel(rom["peak_hook_load_10hz_kN"], fom["peak_hook_load_10hz_kN"]),
        stopping_distance_err=_rel(rom["stopping_distance_m"] or 0.0, fom["stopping_distance_m"] or 0.0),
        hook_load_nrmse=float(np.sqrt(np.mean((rom_hook - ref) ** 2)) / max(ref.max(), 1e-12)),
        gear_peak_err=max(_rel(rom[k], fom[k]) for k in GEAR_PEAKS),
        hook_stress_err=_rel(rom["max_hook_stress_MPa"], fom["max_hook_stress_MPa"]),
        hook_stress_10hz_err=_rel(rom["max_hook_stress_10hz_MPa"], fom["max_hook_stress_10hz_MPa"]),
        hook_stress_quasi_static_err=None if fom.get("max_hook_stress_quasi_static_MPa") is None else
        _rel(rom["max_hook_stress_quasi_static_MPa"], fom["max_hook_stress_quasi_static_MPa"]),
    )
    return out


def _aggregate(cases: list[dict]) -> tuple[dict, dict]:
    worst, median = {}, {}
    for m in METRICS:
        vals = [c["errors"][m] for c in cases if c["errors"][m] is not None]
        worst[m] = max(vals) if vals else None
        median[m] = statistics.median(vals) if vals else None
    n_div = sum(c["errors"]["diverged"] for c in cases)
    worst["diverged"] = median["diverged"] = n_div
    return worst, median


def validation_cases(manifest: dict) -> tuple[list[str], list[dict]]:
    """The landings of a dataset manifest to validate on (done), and those left out because their
    full-order result is suspect (energy balance off by more than SUSPECT_ENERGY_ERROR), with why."""
    landings = {r: e for r, e in manifest["runs"].items() if e["status"] == "done" and e["kind"] == "landing"}
    excluded = [{"run_id": r, "energy_balance_error": e["energy_balance_error"],
                 "reason": "the full-order run is suspect: its energy balance is off by more than "
                           f"{SUSPECT_ENERGY_ERROR:g} of the kinetic energy"}
                for r, e in sorted(landings.items()) if is_suspect(e)]
    return sorted(set(landings) - {x["run_id"] for x in excluded}), excluded


def validate_rom(cfg: Config, rom, data_dir, fullorder_cases: int = 1, progress=None) -> dict:
    """Every done landing of the dataset at data_dir with the ROM `rom` (rom.runtime.GroundRom).
    Runs whose full-order result is suspect (rom.dataset.SUSPECT_ENERGY_ERROR) are left out and listed.
    Returns {"cases", "excluded", "worst", "median", "speed", "dataset", "model_hash"}; each case keeps its ROM
    and full-order logs under "_logs" (for the plots; not JSON)."""
    data_dir = Path(data_dir)
    man = load_manifest(data_dir)
    if man is None:
        raise DatasetError(f"{data_dir}: no manifest.json here: not a dataset directory")
    ids, excluded = validation_cases(man)
    if not ids:
        raise DatasetError(f"{data_dir}: no finished landing runs to validate on (suspect ones left out: "
                           f"{len(excluded)})")
    settings = man["sweep"]["settings"]
    cases, speed = [], []
    for k, rid in enumerate(ids):
        run = read_run(run_file(data_dir, rid), rid)
        arr, fom = run["arrays"], run["attrs"]["summary"]
        case_cfg = landing_config(cfg, run["conditions"], settings["touchdown_lead_m"])
        case_cfg = case_cfg.with_value("scenario", "arrest.time_limit_s", float(settings["time_limit_s"]))
        handover = handover_at_threshold(case_cfg)
        res = run_trap_rom(case_cfg, handover, rom)
        diag, cols = arr["diagnostics"], arr["diagnostics:columns"]
        # From the stored history, as the summary takes it (datasets made before the summary had it).
        # The quasi-static stress: the full-order run's own, from every step's end forces; datasets made
        # before 2026-12-25 have only their 10 ms snapshots, which alias the hook's ringing into it.
        qs_MPa = fom.get("max_hook_stress_quasi_static_MPa")
        qs_from = "steps" if qs_MPa is not None else "snapshots"
        if qs_MPa is None:
            qs_MPa = fullorder_quasi_static_stress_MPa(arr, rom.hook.stress.beams)
        fom = {**fom, "max_hook_stress_10hz_MPa": peak_stress_10hz_MPa(diag[:, cols.index("hook_stress_Pa")],
                                                                       float(np.median(np.diff(arr["t_s"])))),
               "max_hook_stress_quasi_static_MPa": qs_MPa}
        res.summary["max_hook_stress_quasi_static_MPa"] = rom_quasi_static_stress_MPa(rom, res)
        errors = case_errors(res.summary, res.log, fom, arr["t_s"], diag[:, cols.index("hook_load_N")])
        case = {"run_id": rid, "conditions": run["conditions"], "errors": errors,
                "rom": {k2: res.summary[k2] for k2 in ("outcome", "peak_hook_load_kN", "peak_hook_load_10hz_kN",
                                                        "stopping_distance_m", *STRESS_PEAKS, *GEAR_PEAKS)},
                "fullorder": {**{k2: fom[k2] for k2 in ("outcome", "peak_hook_load_kN", "peak_hook_load_10hz_kN",
                                                         "stopping_distance_m", *STRESS_PEAKS, *GEAR_PEAKS)},
                              "quasi_static_stress_from": qs_from},
                "envelope_frames_outside": res.summary["envelope"]["frames_outside_total"],
                "arrest_failed_frames": res.summary["envelope"]["arrest"].get("failed_frames", 0),
                "rom_wall_s": res.summary["wall_s"],
                "_logs": (res.log, arr["t_s"], arr["diagnostics"], arr["diagnostics:columns"], arr["airframe/state"])}
        if k < fullorder_cases:
            if k == 0:
                warm_up_fullorder(case_cfg, handover)
            t0 = time.perf_counter()
            run_trap(case_cfg, handover, partitioned=True)
            fom_wall = time.perf_counter() - t0
            rom_walls = []
            for _ in range(ROM_REPEATS):  # the median: the first also builds the configuration's mass share
                t0 = time.perf_counter()
                run_trap_rom(case_cfg, handover, rom)
                rom_walls.append(time.perf_counter() - t0)
                if rom_walls[0] > SLOW_ROM_S:  # a slow ROM (POD-ECSW): one run is the figure
                    break
            rom_wall = statistics.median(rom_walls)
            speed.append({"run_id": rid, "fullorder_wall_s": fom_wall, "rom_wall_s": rom_wall,
                          "speedup": fom_wall / rom_wall})
        cases.append(case)
        if progress is not None:
            progress(k + 1, len(ids))
    worst, median = _aggregate(cases)
    return {"dataset": str(data_dir), "model_hash": man["model_hash"], "cases": cases, "excluded": excluded,
            "worst": worst, "median": median, "speed": speed,
            "speedup_vs_fullorder": min(s["speedup"] for s in speed) if speed else None}


def worst_case(report: dict, metric: str = "hook_load_nrmse") -> dict:
    scored = [c for c in report["cases"] if c["errors"][metric] is not None]
    return max(scored, key=lambda c: c["errors"][metric]) if scored else report["cases"][0]


def public(report: dict) -> dict:
    """The report without the logs (JSON)."""
    return {**report, "cases": [{k: v for k, v in c.items() if k != "_logs"} for c in report["cases"]]}
