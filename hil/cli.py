"""The `tailhook` command: one subcommand per job, a human summary by default, `--json` for scripts."""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

from fullorder.solver import FEMConvergenceError
from rom.artifact import ArtifactError
from rom.dataset import DatasetError

from .config import SECTIONS, Config, ConfigError, load_config
from .view.recording import ViewError


def _config_args(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("configuration")
    g.add_argument("--config", metavar="DIR", help="directory whose " + "/".join(SECTIONS)
                   + " .toml files replace the shipped ones")
    for name in SECTIONS:
        g.add_argument(f"--{name.replace('_', '-')}-file", dest=f"{name}_file", metavar="FILE",
                       help=f"{name} TOML file (wins over --config)")
    g.add_argument("--seed", type=int, help="random seed of the environment (deck motion, air wake)")
    g.add_argument("--no-wake", action="store_true", help="switch the carrier air wake off")
    g.add_argument("--no-deck-motion", action="store_true", help="switch the deck motion off")


def _view_args(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("rerun view")
    g.add_argument("--rrd", metavar="FILE", help="record the run into a rerun .rrd file")
    g.add_argument("--view", action="store_true", help="show the run in rerun's native viewer")
    g.add_argument("--web", action="store_true", help="serve rerun's web viewer on localhost (the address is printed)")
    g.add_argument("--view-bind", default="127.0.0.1", metavar="ADDRESS",
                   help="address the viewer listens on (default 127.0.0.1; another one is announced with a warning)")
    g.add_argument("--view-port", type=int, default=9876, metavar="PORT", help="the viewer's gRPC port (default 9876)")
    g.add_argument("--web-port", type=int, default=9090, metavar="PORT", help="the web viewer's HTTP port (default 9090)")
    g.add_argument("--view-rate", type=float, default=50.0, metavar="HZ",
                   help="the 3D scene's rate (default 50; scalars are recorded at every frame)")


def _view_options(args):
    from .view.recording import ViewOptions

    return ViewOptions(rrd=args.rrd, view=args.view, web=args.web, bind=args.view_bind, grpc_port=args.view_port,
                       web_port=args.web_port, pose_hz=args.view_rate)


def _start_viewer(args):
    """The viewer asked for (--view, --web), or None."""
    from .view.recording import start_viewer

    return start_viewer(_view_options(args), say=lambda m: print(m, file=sys.stderr))


def _load(args: argparse.Namespace) -> Config:
    cfg = load_config(args.config, **{n: getattr(args, f"{n}_file") for n in SECTIONS})
    if args.seed is not None:
        cfg = cfg.with_value("environment", "seed", args.seed)
    if args.no_wake:
        cfg = cfg.with_value("environment", "air_wake.enabled", False)
    if args.no_deck_motion:
        cfg = cfg.with_value("environment", "deck_motion.enabled", False)
    return cfg


def _plots_dir(value: str | None) -> Path | None:
    if value is None:
        return None
    d = Path(value)
    d.mkdir(parents=True, exist_ok=True)
    return d


def _emit(args, summary: dict, human: str) -> None:
    if args.json:
        print(json.dumps(summary))
    else:
        print(human)


def cmd_trim(args) -> int:
    from .scenario.runs import run_trim

    res = run_trim(_load(args))
    s, f = res.summary, res.summary["final"]
    plots = _plots_dir(args.plots)
    if plots:
        from .plots import trim_figure

        s["plots"] = [str(p) for p in trim_figure(res.log, plots)]
    conv = f"converged after {s['t_converge_s']:.2f} s" if s["converged"] else "did NOT converge"
    _emit(args, s, (
        f"trim: {conv}\n"
        f"  final: airspeed {f['airspeed_mps']:.2f} m/s, roll {f['roll_deg']:.3f} deg, pitch {f['pitch_deg']:.2f} deg,\n"
        f"         p/q/r {f['p_dps']:.3f}/{f['q_dps']:.3f}/{f['r_dps']:.3f} deg/s, climb {f['climb_rate_mps']:.3f} m/s\n"
        f"  {s['sim_s']:.1f} s simulated in {s['wall_s']:.2f} s"))
    return 0 if s["converged"] else 1


def _approach_text(s: dict) -> str:
    a = s["approach"]
    if not s["reached_threshold"]:
        return {"bolter": "approach: BOLTER -- the hook passed the end of the landing area above the threshold",
                "timeout": "approach: the engagement threshold was NOT reached within the scenario's duration",
                "diverged": "approach: the simulation DIVERGED (non-finite state)"}[s["outcome"]]
    return (
        f"approach (stabilised descent): airspeed {a['airspeed_mps']:.2f} m/s, sink rate {a['sink_rate_mps']:.2f} m/s,\n"
        f"  glide {a['glide_deg']:.2f} deg (air mass; deck-frame beam {s['deck_glide_slope_deg']:.2f} deg), "
        f"alpha {a['aoa_deg']:.2f} deg, pitch {a['pitch_deg']:.2f} deg\n"
        f"engagement threshold at t = {s['t_threshold_s']:.2f} s: hook {s['hook_to_ramp_m']:.3f} m above the deck, "
        f"{s['threshold_x_from_ramp_m']:.1f} m past the ramp, {s['threshold_lateral_m']:+.2f} m off the centreline;\n"
        f"  hook cleared the ramp by {s['ramp_clearance_m']:.2f} m\n"
        f"  {s['sim_s']:.2f} s simulated in {s.get('approach_wall_s', s['wall_s']):.2f} s")


def _trap_text(s: dict) -> str:
    if not s["engaged"]:
        return f"trap: NO engagement ({s.get('outcome')})"
    stop = (f"stopped at t = {s['t_stop_s']:.2f} s, {s['engage_to_stop_s']:.2f} s after engagement, "
            f"{s['stopping_distance_m']:.1f} m" if s["t_stop_s"] is not None else
            f"NOT stopped within the time limit ({s['stopping_distance_m']:.1f} m travelled)")
    lo, hi = s["vertical_accel_range_mps2"]
    rom = s.get("rom")
    model = (f"ROM {rom['artifact']}: " + ", ".join(f"{k} {v}" for k, v in rom["components"].items())
             if rom else f"{s['coupling']} full-order model, {s['dofs']} dofs")
    energy = ("" if s["energy_balance_error"] is None else
              f"; energy balance error {100 * s['energy_balance_error']:.3f} %")
    env = ""
    if rom:
        out = {c: e for c, e in s["envelope"].items() if isinstance(e, dict) and e["frames_outside"]}
        env = "\n  envelope: " + ("inside the training range throughout" if not out and not rom["conditions_outside"] else
                                "; ".join([f"{c}: {e['frames_outside']} frames outside, first {e['first_feature']} at "
                                           f"t = {e['first_t_s']:.3f} s" for c, e in out.items()]
                                          + rom["conditions_outside"]))
        failed = s["envelope"]["arrest"].get("failed_frames", 0)
        if failed:
            env += f"\n  WARNING: the reduced arresting gear's Newton failed in {failed} frames (held at their start)"
        if not rom["model_hash_match"]:
            env += "\n  WARNING: the ROM was trained on another full-order model configuration"
    return (
        f"trap ({model}): wire {s['wire']} engaged at t = "
        f"{s['t_engage_s']:.3f} s at {s['engaging_speed_mps']:.1f} m/s; {stop}\n"
        f"  peak hook load {s['peak_hook_load_kN']:.0f} kN ({s['peak_hook_load_10hz_kN']:.0f} kN at 10 Hz), peak deceleration {s['peak_decel_mps2']:.1f} m/s^2 "
        f"(vertical {lo:+.1f}..{hi:+.1f} m/s^2), max hook stress "
        f"{'not modelled' if s['max_hook_stress_MPa'] is None else format(s['max_hook_stress_MPa'], '.0f') + ' MPa'}\n"
        f"  tire peaks: main left {s['peak_mlg_left_kN']:.0f} kN, main right {s['peak_mlg_right_kN']:.0f} kN, "
        f"nose {s['peak_nlg_kN']:.0f} kN{energy}\n"
        f"  {'ROM trap (threshold to stop)' if rom else 'full-order arrest (engagement to stop)'}: {s['wall_s']:.2f} s "
        f"wall time{env}")


def _trap_progress(t: float, limit: float) -> None:
    print(f"\rtrap: t = {t:.2f} s (limit {limit:.1f} s)", end="", file=sys.stderr, flush=True)


def cmd_fly(args) -> int:
    from .scenario.runs import run_approach

    cfg = _load(args)
    if args.scenario == "arrest" and args.backend == "none":
        raise ConfigError("--scenario arrest needs a ground backend (rom or fullorder): the airborne phases end at "
                          "the threshold")
    if args.rom is not None and args.backend != "rom":
        raise ConfigError(f"--rom is for --backend rom (this run's backend is {args.backend})")
    view = _view_options(args)
    if view.enabled:
        if args.seeds:
            raise ConfigError("--rrd, --view and --web record one run: leave out --seeds")
        view.check()
    if args.seeds:
        return _fly_seeds(args, cfg)
    if args.backend in ("fullorder", "rom"):
        return _fly_trap(args, cfg)
    res = run_approach(cfg)
    s = res.summary
    _record_fly(args, cfg, s, res, None, None)
    plots = _plots_dir(args.plots)
    if plots:
        from .plots import approach_figures

        s["plots"] = [str(p) for p in approach_figures(res.log, res.beam_tan, plots)]
    _emit(args, s, _approach_text(s))
    return 0 if s["outcome"] in ("threshold", "bolter") else 1


def _fly_trap(args, cfg: Config) -> int:
    from .scenario.runs import run_arrest

    rom = None
    if args.backend == "rom":
        from .roms import load_rom

        rom = load_rom(args.rom, cfg)
    view = _view_options(args)
    # The full-order cables are drawn from the model's nodes: snapshots at the 3D scene's rate.
    snap = 1.0 / view.pose_hz if view.enabled and rom is None else None
    s, approach, trap, handover = run_arrest(cfg, args.scenario, args.coupling == "partitioned",
                                             progress=None if args.json else _trap_progress, rom=rom,
                                             snapshot_interval_s=snap)
    if not args.json:
        print(file=sys.stderr)
    plots = _plots_dir(args.plots)
    if plots and trap is not None:
        from .plots import approach_figures, trap_figures

        files = approach_figures(approach.log, approach.beam_tan, plots) if approach is not None else []
        s["plots"] = [str(p) for p in files + trap_figures(trap.log, handover.t_s, s, approach.log if approach else None,
                                                           plots)]
    text = (_approach_text(s) + "\n" if approach is not None else "") + (_trap_text(s) if trap is not None else "")
    _emit(args, s, text)
    _record_fly(args, cfg, s, approach, trap, handover)
    return 0 if s["engaged"] else 1


def _record_fly(args, cfg: Config, summary: dict, approach, trap, handover) -> None:
    """A finished fly run into the rerun sinks asked for (after the run: its timing is not touched)."""
    if not _view_options(args).enabled:
        return
    from .view.recording import Recording
    from .view.runs import record_fly
    from .view.scene import Scene

    viewer = _start_viewer(args)
    rec = Recording(_view_options(args), Scene.from_config(cfg), viewer.grpc_url if viewer else None)
    record_fly(rec, summary, approach, trap, handover)
    rec.close()
    if args.rrd:
        print(f"recording: {args.rrd}", file=sys.stderr)
    if viewer is not None:
        viewer.serve_until_interrupted()


def _spread(values: list[float]) -> dict:
    return {"mean": statistics.fmean(values), "std": statistics.pstdev(values),
            "min": min(values), "max": max(values)}


def _fly_seeds(args, cfg: Config) -> int:
    from .scenario.runs import run_approach

    base = cfg.environment["seed"]
    runs = []
    for i in range(args.seeds):
        runs.append(run_approach(cfg.with_value("environment", "seed", base + i)).summary)
        print(f"\rseed {i + 1}/{args.seeds}", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    ok = [r for r in runs if r["reached_threshold"]]
    keys = ("ramp_clearance_m", "threshold_x_from_ramp_m", "threshold_lateral_m", "t_threshold_s")
    outcomes = {o: sum(r["outcome"] == o for r in runs) for o in ("threshold", "bolter", "timeout", "diverged")}
    s = {"seeds": [base, base + args.seeds - 1], "reached": len(ok), "runs": len(runs), "outcomes": outcomes,
         **{k: _spread([r[k] for r in ok]) for k in keys if ok},
         "sink_rate_mps": _spread([r["approach"]["sink_rate_mps"] for r in ok]) if ok else None}
    lines = [f"{len(ok)}/{len(runs)} approaches reached the engagement threshold (seeds {base}..{base + args.seeds - 1}); "
             + ", ".join(f"{k} {v}" for k, v in outcomes.items())]
    for k in keys:
        if k in s:
            d = s[k]
            lines.append(f"  {k}: mean {d['mean']:.2f}, std {d['std']:.2f}, range [{d['min']:.2f}, {d['max']:.2f}]")
    _emit(args, s, "\n".join(lines))
    return 0 if outcomes["diverged"] == 0 and outcomes["timeout"] == 0 else 1


def _progress(done: int, total: int) -> None:
    print(f"\rcase {done}/{total}", end="\n" if done == total else "", file=sys.stderr, flush=True)


def _bench_fullorder(args) -> int:
    from fullorder.bench import bench_fullorder

    out = bench_fullorder(progress=_progress)
    lines = [f"full-order cable, dt {out['dt_s'] * 1e3:g} ms, {out['steps']} steps (OpenSees: BandGeneral, same model)"]
    for c in out["cases"]:
        lines.append(f"  {c['dofs']:5d} dofs: {c['step_ms']:.4f} ms/step ({c['newton_iters']:.2f} Newton iterations), "
                     f"OpenSees {c['opensees_step_ms']:.4f} ms/step ({c['opensees_newton_iters']:.2f}): "
                     f"{c['speedup_vs_opensees']:.1f}x faster; max difference {c['max_diff_rel']:.1e} of the span")
    lines.append(f"  time per step grows as dofs^{out['scaling_exponent']:.2f} (OpenSees: dofs^{out['opensees_scaling_exponent']:.2f})")
    _emit(args, out, "\n".join(lines))
    return 0


def cmd_bench(args) -> int:
    from .scenario.runs import run_approach

    if args.name == "fullorder":
        return _bench_fullorder(args)
    if args.name == "datagen":
        return _bench_datagen(args)
    if args.name == "rom":
        return _bench_rom(args)
    if args.name == "hil":
        return _bench_hil(args)
    if args.name == "view":
        return _bench_view(args)
    if args.name == "soak":
        return _bench_soak(args)
    if args.name == "campaign":
        return _bench_campaign(args)
    cfg = _load(args)
    run_approach(cfg)  # compile and warm up
    rtf, step_us = [], []
    for i in range(args.repeats):
        s = run_approach(cfg).summary
        rtf.append(s["sim_s"] / s["wall_s"])
        step_us.append(s["wall_s"] / s["sim_s"] * cfg.scenario["approach"]["dt_s"] * 1e6)
        print(f"\rrepeat {i + 1}/{args.repeats}", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    out = {"benchmark": "approach", "realtime_factor": statistics.median(rtf),
           "realtime_factor_min": min(rtf), "realtime_factor_max": max(rtf),
           "step_us_median": statistics.median(step_us), "sim_s": s["sim_s"],
           "dt_s": cfg.scenario["approach"]["dt_s"], "repeats": args.repeats}
    _emit(args, out, (
        f"approach, {out['sim_s']:.1f} s at dt {out['dt_s'] * 1e3:g} ms, {args.repeats} repeats: real-time factor "
        f"{out['realtime_factor']:.0f} (min {out['realtime_factor_min']:.0f}, max {out['realtime_factor_max']:.0f}), "
        f"{out['step_us_median']:.2f} us per physics step"))
    return 0


def cmd_datagen(args) -> int:
    from rom.dataset import dataset_info

    if args.info:
        info = dataset_info(Path(args.info))
        lines = [f"dataset {info['dataset']} (sweep {info['sweep']}): {info['runs_done']} of {info['runs_total']} runs "
                 f"done, {info['runs_failed']} failed, {info['runs_pending']} pending; {info['bytes'] / 1e6:.1f} MB"]
        for kind, cov in info["coverage"].items():
            lines.append(f"  {kind}: {cov['runs_done']} runs")
            for key, c in cov["conditions"].items():
                span = "-" if c["min"] is None else f"{c['min']:.4g}..{c['max']:.4g}"
                lines.append(f"    {key:28s} range {c['range'][0]:.4g}..{c['range'][1]:.4g}  runs {span:22s} "
                             f"{100 * c['filled_fraction']:.0f} % of the range's tenths")
        lines += [f"  failed {f['run_id']}: {f['error']}" for f in info["failures"]]
        lines += [f"  suspect {r['run_id']}: energy balance off by {r['energy_balance_error']:.3g} of the kinetic energy"
                  for r in info["suspect"]]
        plots = _plots_dir(args.plots)
        if plots:
            from .plots import dataset_figures

            info["plots"] = [str(p) for p in dataset_figures(Path(args.info), plots)]
        _emit(args, info, "\n".join(lines))
        return 0
    if args.sweep is None or args.out is None:
        raise ConfigError("datagen needs SWEEP and --out DIR (or --info DIR)")
    from .datagen.execute import run_sweep
    from .datagen.sweep import load_sweep

    sweep = load_sweep(args.sweep)
    t0 = time.perf_counter()
    man = run_sweep(sweep, _load(args), args.out, workers=args.workers, scheduler=args.scheduler,
                    retry_failed=args.retry_failed, progress=not args.json)
    runs = man["runs"].values()
    out = {"dataset": args.out, "sweep": sweep.name, "runs_total": len(man["runs"]),
           "runs_done": sum(r["status"] == "done" for r in runs), "runs_failed": sum(r["status"] == "failed" for r in runs),
           "wall_s": time.perf_counter() - t0}
    _emit(args, out, f"datagen {sweep.name}: {out['runs_done']} of {out['runs_total']} runs done, {out['runs_failed']} "
                     f"failed, in {out['wall_s']:.0f} s; `tailhook datagen --info {args.out}` for coverage")
    return 0 if out["runs_done"] + out["runs_failed"] == out["runs_total"] else 1


def cmd_campaign(args) -> int:
    from rom.dataset import write_json_atomic

    from .campaign.confirm import confirm_worst
    from .campaign.execute import landings_per_min, read_table, run_campaign
    from .campaign.report import campaign_figures, summary_markdown, write_markdown
    from .campaign.spec import load_campaign
    from .campaign.statistics import campaign_statistics

    if args.seed is not None:
        raise ConfigError("--seed has no effect on a campaign: each landing draws its environment seed from the "
                          "campaign's seed; change the campaign file's seed instead")
    cfg = _load(args)
    campaign = load_campaign(args.campaign, cfg)
    n_confirm = campaign.settings["confirm_worst"] if args.confirm is None else args.confirm
    if not 0 <= n_confirm <= 100:
        raise ConfigError(f"--confirm {n_confirm}: give 0 to 100 full-order re-runs")
    out = Path(args.out)
    t0 = time.perf_counter()
    table_path, flown = run_campaign(campaign, cfg, out, workers=args.workers, scheduler=args.scheduler, rom_path=args.rom,
                              progress=not args.json)
    wall = time.perf_counter() - t0
    table = read_table(table_path)
    summary = campaign_statistics(table, worst=max(10, n_confirm))
    tol = campaign.settings["confirm_tolerance"]
    confirm = confirm_worst(campaign, cfg, out, summary["worst"][:n_confirm], tol, workers=args.workers,
                            progress=not args.json)
    summary.update(campaign=campaign.name, table=str(table_path), confirm=confirm, confirm_tolerance=tol,
                   confirmed=sum(c["within_tolerance"] for c in confirm),
                   throughput={"landings": flown, "landings_per_min": 60.0 * flown / wall if flown else None,
                               "workers": args.workers, "wall_s": wall,
                               "landings_per_min_one_process": landings_per_min(table)})
    command = f"tailhook campaign {args.campaign} --out DIR --workers {args.workers}"
    summary["plots"] = [str(p) for p in campaign_figures(table, summary, confirm, out)]
    write_markdown(out / "summary.md", summary_markdown(table, summary, confirm, command))
    write_json_atomic(out / "summary.json", summary)
    compact = {**summary, "loads": {k: {a: b for a, b in v.items() if a != "exceedance"} for k, v in summary["loads"].items()}}
    b, hook = summary["boarding_rate"], summary["loads"]["peak_hook_load_10hz_kN"]
    rate = summary["throughput"]["landings_per_min"]
    lines = [f"campaign {campaign.name}: {campaign.landings} landings ({flown} flown now in {wall:.0f} s"
             + (f", {rate:.0f} per minute" if rate else "") + f"); boarded {100 * b['rate']:.1f} % (95 % {100 * b['ci95'][0]:.1f}-{100 * b['ci95'][1]:.1f} %), "
             f"bolters {summary['bolter_rate']['count']}, hook skips {summary['hook_skip_rate']['count']}, ramp strikes "
             f"{summary['ramp_strike_rate']['count']}"]
    if hook["n"]:
        lines.append(f"  10 Hz peak hook load: median {hook['p50']:.0f} kN, 99 % {hook['p99']:.0f} kN, max {hook['max']:.0f} kN")
    if confirm:
        lines.append(f"  full-order re-runs of the {len(confirm)} worst: {summary['confirmed']} within ±{100 * tol:.1f} % "
                     f"(errors {', '.join(_percent(c['peak_hook_load_10hz_err']) for c in confirm)})")
    lines.append(f"  {out / 'summary.md'}, {out / 'summary.json'}, {table_path}, and the figures in {out}")
    _emit(args, compact, "\n".join(lines))
    return 0 if summary["confirmed"] == len(confirm) else 1


def _percent(fraction) -> str:
    return "-" if fraction is None else f"{100 * fraction:.1f} %"


def _bench_campaign(args) -> int:
    from .campaign.bench import bench_campaign

    out = bench_campaign(_load(args), landings=args.landings, workers=args.workers)
    _emit(args, out, (
        f"campaign, {out['landings']} landings of the default campaign's distributions with {out['workers']} workers: "
        f"{out['landings_per_min']:.0f} landings per minute ({out['wall_s']:.1f} s; 1 000 landings in "
        f"{1000 / out['landings_per_min']:.1f} min); {out['simulated_s_per_wall_s']:.0f} simulated seconds per wall second "
        f"(gate to stop, all workers); one landing {1e3 * out['landing_wall_s_median']:.0f} ms (median, one process)"
        + ("" if out["fullorder_landing"] is None else
           f"\n  landing {out['fullorder_landing']} with the full-order trap: {out['fullorder_trap_wall_s']:.1f} s for the "
           f"trap alone, {out['speedup_vs_fullorder']:.0f}x the median ROM landing (gate to stop)")))
    return 0


def _bench_datagen(args) -> int:
    from .datagen.bench import bench_datagen

    out = bench_datagen(_load(args), run_s=args.run_s)
    lines = [f"datagen, the small sweep's {out['runs']} runs at {out['run_sim_s']:g} s each:"]
    for w in out["workers"]:
        lines.append(f"  {w['workers']} worker(s): {w['runs_per_hour']:.0f} runs/hour ({w['wall_s']:.1f} s)")
    lines.append(f"  scaling 2 vs 1 workers: {out['scaling_2_vs_1']:.2f}x; {out['bytes_per_run'] / 1e6:.2f} MB per run")
    _emit(args, out, "\n".join(lines))
    return 0


def cmd_train(args) -> int:
    from .training import DEFAULT_EPOCHS, DEFAULT_SEED, train_artifact

    say = lambda m: print(m, file=sys.stderr)  # noqa: E731  (stderr: the JSON stays alone on stdout)

    def progress(rom: str, epoch: int, epochs: int, loss: float | None = None) -> None:
        what = f"epoch {epoch}/{epochs}, loss {loss:.4g}" if loss is not None else f"full-order run {epoch}/{epochs}"
        print(f"\r{rom}: {what}", end="\n" if epoch == epochs else "", file=sys.stderr, flush=True)

    t0 = time.perf_counter()
    meta = train_artifact(_load(args), args.data, args.kind, args.out, heldout=args.heldout,
                          epochs=args.epochs or DEFAULT_EPOCHS, seed=DEFAULT_SEED if args.train_seed is None else args.train_seed,
                          fullorder_cases=args.fullorder_cases, workers=args.workers, say=say, progress=progress)
    out = {"artifact": args.out, "kind": args.kind, "wall_s": time.perf_counter() - t0,
           "training": meta["training"], "validation": meta["validation"]}
    lines = [f"{args.kind} ROMs written to {args.out} in {out['wall_s']:.0f} s"]
    for rom, rec in meta["training"].items():
        if args.kind == "pod":
            lines.append(f"  {rom}: {rec['modes']} modes; ECSW samples "
                         + ", ".join(f"{rec['sampled'][k]} of {rec['elements'][k]} {k}" for k in rec["sampled"])
                         + f"; {rec['runs']} runs, {rec['snapshots']} snapshots")
        else:
            lines.append(f"  {rom}: {rec['parameters']} parameters (latent {rec['hidden']}, head {rec['width']}), "
                         f"{rec['sequences']} runs, final loss {rec['final_loss']:.4g}")
    if meta["validation"]:
        lines.append(_validation_text(meta["validation"]))
    _emit(args, out, "\n".join(lines))
    return 0


def _validation_text(rep: dict) -> str:
    def pct(v):
        return "-" if v is None else f"{100 * v:.2f} %"

    w, m = rep["worst"], rep["median"]
    rows = [f"validation on {rep['dataset']} ({len(rep['cases'])} cases; worst / median):"]
    for key, label in (("peak_hook_load_err", "peak hook load"), ("peak_hook_load_10hz_err", "peak hook load, 10 Hz"),
                       ("stopping_distance_err", "stopping distance"), ("hook_load_nrmse", "hook-load NRMSE"),
                       ("gear_peak_err", "gear peaks"), ("hook_stress_err", "hook stress"),
                       ("hook_stress_10hz_err", "hook stress, 10 Hz"),
                       ("hook_stress_quasi_static_err", "hook stress, quasi-static")):
        rows.append(f"  {label:26s} {pct(w.get(key)):>10s} / {pct(m.get(key))}")  # older records lack the last
    rows.append(f"  diverged: {w['diverged']}")
    for x in rep["excluded"]:
        rows.append(f"  left out {x['run_id']}: {x['reason']} ({x['energy_balance_error']:.3g})")
    for sp in rep["speed"]:
        rows.append(f"  speed-up on {sp['run_id']}: full-order {sp['fullorder_wall_s']:.1f} s, ROM "
                    f"{sp['rom_wall_s']:.3f} s: {sp['speedup']:.0f}x")
    return "\n".join(rows)


def cmd_validate(args) -> int:
    from .roms import load_rom
    from .validation import public, validate_rom, worst_case

    cfg = _load(args)
    rom = load_rom(args.rom_file, cfg, neural_gears=args.neural_gears)
    rep = validate_rom(cfg, rom.model, args.data, args.fullorder_cases, progress=None if args.json else _progress)
    plots = _plots_dir(args.plots)
    out = {**public(rep), "rom": rom.describe()}
    if plots:
        from .plots import validation_figures

        out["plots"] = [str(p) for p in validation_figures(worst_case(rep), plots)]
    _emit(args, out, _validation_text(out))
    return 0 if rep["worst"]["diverged"] == 0 else 1


def _bench_rom(args) -> int:
    from .roms import bench_rom, load_rom

    cfg = _load(args)
    out = bench_rom(cfg, load_rom(args.rom, cfg))
    _emit(args, out, (
        f"ground ROMs, one {out['frame_s'] * 1e3:g} ms frame of all four components, {out['frames']} "
        f"frames: median {out['frame_us_median']:.2f} us, p99 {out['frame_us_p99']:.2f} us (compiled loop: "
        f"{out['frame_us_compiled']:.2f} us)\n"
        f"  the same trap ({out['case']}): full-order {out['fullorder_wall_s']:.1f} s, ROM {out['rom_wall_s']:.3f} s: "
        f"{out['speedup_vs_fullorder']:.0f}x faster"))
    return 0


def _hil_text(out: dict) -> str:
    tm = out["timing"]
    lines = [f"hil over {out['link']}{' (lockstep)' if out['lockstep'] else ''}: {out['outcome']} at t = {out['t_s']:.3f} s; "
             f"{out['sim_s']:.2f} s simulated in {out['wall_s']:.2f} s (real-time factor {out['realtime_factor']:.2f})"]
    if out.get("engaged"):
        lines.append(f"  wire {out['wire']} engaged at t = {out['t_engage_s']:.3f} s at {out['engaging_speed_mps']:.1f} m/s; "
                     f"stopping distance {out['stopping_distance_m']:.1f} m; peak hook load {out['peak_hook_load_kN']:.0f} kN")
    if tm.get("frames"):
        lines.append(f"  frames {tm['frames']}: compute p50 {tm['compute_us_p50']:.1f} us, p99 {tm['compute_us_p99']:.1f} us; "
                     f"lateness p50 {tm['lateness_us_p50']:.1f} us, p99 {tm['lateness_us_p99']:.1f} us, max "
                     f"{tm['lateness_us_max']:.1f} us; overruns {tm['overruns']}")
    lines.append(f"  controls: {out['link_counters']}; stale episodes {out['stale_controls']['episodes']}")
    if out.get("dump"):
        lines.append(f"  the state turned non-finite: last frames written to {out['dump']}")
    return "\n".join(lines)


def _hil_settings(args) -> dict:
    from .config import load_hil_settings

    settings = load_hil_settings(args.hil_file)
    if getattr(args, "overrun", None):
        settings["scheduler"]["overrun_policy"] = args.overrun
    for key in ("input", "mode"):
        value = getattr(args, f"pilot_{key}", None)
        if value is not None:
            if args.link != "pilot":
                raise ConfigError(f"--pilot-{key} is for --link pilot (this run's link is {args.link})")
            settings["pilot"][key] = value
    return settings


def cmd_hil(args) -> int:
    from .runtime.loop import HilOptions
    from .runtime.session import run_session

    cfg = _load(args)
    if args.repeat and args.duration is None:
        raise ConfigError("--repeat: give --duration S too (the scenario is flown again until then)")
    opts = HilOptions(lockstep=args.lockstep, rate_hz=args.rate, duration_s=args.duration, priority=args.realtime_priority,
                      cpu=args.cpu, dump_path=args.dump, repeat=args.repeat)
    say = lambda m: print(m, file=sys.stderr)  # noqa: E731
    view = _view_options(args)
    view.check()
    viewer = _start_viewer(args)
    out = run_session(cfg, _hil_settings(args), args.link, args.backend, args.rom, opts, say=say, view_opts=view,
                      grpc_url=viewer.grpc_url if viewer else None, expose=args.expose)
    _emit(args, out, _hil_text(out))
    if "error" in out.get("view", {}):
        say(f"tailhook: view error: {out['view']['error']}")
        return 2
    if args.rrd:
        say(f"recording: {args.rrd}")
    if viewer is not None:
        viewer.serve_until_interrupted()
    return 0 if out["outcome"] in ("stopped", "threshold", "duration reached") else 1


def _bench_hil(args) -> int:
    from .runtime.session import bench_hil

    out = bench_hil(_load(args), _hil_settings(args), 60.0 if args.seconds is None else args.seconds, args.rom,
                    args.hil_file,
                    say=lambda m: print(m, file=sys.stderr))
    _emit(args, out, (
        f"hil at 1 kHz for {out['seconds']:g} s (ROM backend, Zenoh link, external reference controller; "
        f"{out['runs']} runs of the scenario): lateness p50 {out['lateness_us_p50']:.1f} us, p99 {out['lateness_us_p99']:.1f} us, "
        f"max {out['lateness_us_max']:.1f} us; compute p50 {out['compute_us_p50']:.1f} us, p99 {out['compute_us_p99']:.1f} us; "
        f"overruns {out['overruns']} ({100 * out['overrun_fraction']:.3f} %); drift {out['drift_ms']:.2f} ms\n"
        f"  lockstep with the same controller: real-time factor {out['lockstep_realtime_factor']:.2f} "
        f"({out['lockstep_outcome']})\n"
        + "\n".join(f"  empty frames, spinning the last {e['spin_us']:g} us of each wait: lateness p99 "
                    f"{e['lateness_us_p99']:.1f} us, max {e['lateness_us_max']:.0f} us, overruns "
                    f"{100 * e['overrun_fraction']:.3f} %" for e in out["empty_loop"])))
    return 0


def cmd_fuzz(args) -> int:
    from .reliability.fuzz import run_fuzz

    out = run_fuzz(args.engine, args.seconds, args.target, Path(args.crashes) if args.crashes else None,
                   say=lambda m: print(m, file=sys.stderr))
    rows = [f"  {r['target']:<24} {r['inputs'] or 0:>9} inputs  {r['crashes']} crashes  ({r['what']})"
            for r in out["targets"]]
    _emit(args, out, "\n".join([f"fuzz ({out['engine']}, {args.seconds:g} s a target): {out['inputs']} inputs, "
                                 f"{out['crashes']} crashes", *rows]))
    return 1 if out["crashes"] else 0


def cmd_faults(args) -> int:
    from .reliability.faults import run_faults

    out = run_faults(Path(args.out), args.names or None, say=lambda m: print(m, file=sys.stderr))
    rows = [f"  {r['name']:<22} {'survived' if r['survived'] else 'NOT SURVIVED'}"
            f"{', DATA LOST' if r['data_lost'] else ''}  {r['wall_s']:6.1f} s  {r['detail']}" for r in out["faults"]]
    _emit(args, out, "\n".join([f"faults survived: {out['survived']} of {out['tried']}; with data lost: "
                                 f"{out['data_lost']}", *rows]))
    return 0 if out["survived"] == out["tried"] and not out["data_lost"] else 1


def cmd_report(args) -> int:
    from .report import write_report

    out = write_report(_load(args), Path(args.out), progress=lambda m: print(m, file=sys.stderr))
    _emit(args, out, f"report: {Path(args.out) / 'report.md'} and {len(out['files']) - 1} figures")
    return 0


def _bench_view(args) -> int:
    import tempfile

    from .runtime.session import bench_view

    seconds = 10.0 if args.seconds is None else args.seconds
    with tempfile.TemporaryDirectory(prefix="tailhook-bench-view-") as d:
        out = bench_view(_load(args), _hil_settings(args), seconds, Path(d), args.repeats, args.rom, args.hil_file,
                         say=lambda m: print(m, file=sys.stderr))
    lines = [f"view ({args.repeats} repeats each, alternated; the loop's compute per frame, median of the runs' means, "
             "without and with the view recording to an .rrd file):"]
    for name, what in (("external", f"1 kHz for {seconds:g} s, ROM backend, the external controller over Zenoh"),
                       ("builtin", f"1 kHz for {seconds:g} s, ROM backend, the built-in law in the loop's process")):
        o = out[name]
        lines.append(f"  {what}: {o['compute_us_mean_without']:.1f} -> {o['compute_us_mean_with']:.1f} us "
                     f"({100 * o['overhead_mean']:+.1f} %; medians {100 * o['overhead_p50']:+.1f} %)")
    lines.append(f"  the staging call alone: {out['stage_us']['median']:.2f} us a frame")
    _emit(args, out, "\n".join(lines))
    return 0


def _bench_soak(args) -> int:
    from .reliability.soak import run_soak

    seconds = 1800.0 if args.seconds is None else args.seconds
    out = run_soak(seconds, args.lockstep, args.hil_file, say=lambda m: print(m, file=sys.stderr))
    lines = [f"soak, {seconds:g} s {'in lockstep' if args.lockstep else 'at 1 kHz'} against the external controller "
             f"over Zenoh ({out['runs']} scenarios): rss {out['rss_mb_start']:.0f} -> {out['rss_mb_end']:.0f} MB, fds "
             f"{out['fds_start']} -> {out['fds_end']}, {out['overruns']} overruns, drift {out['drift_ms_end']} ms"]
    for w in out["windows"]:
        lines.append(f"  {w['from_s']:6.0f} s: {w['frames']} frames, {w['overruns']} overruns, compute p50 "
                     f"{w['compute_us_p50']:.1f} us, p99 {w['compute_us_p99']:.1f} us, lateness p99 "
                     f"{w['lateness_us_p99']:.1f} us, rss {w['rss_mb']:.0f} MB, fds {w['fds']}, drift {w['drift_ms']:.1f} ms")
    _emit(args, out, "\n".join(lines))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="tailhook", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    t = sub.add_parser("trim", help="the paper's trim case: from 67 m/s, pitch 5.5 deg, roll 7 deg to level flight")
    f = sub.add_parser("fly", help="the default scenario: level flight, glide path, trap on the wire")
    f.add_argument("--seeds", type=int, metavar="N", help="fly N approaches (seeds from the configured one) and "
                   "report the dispersion at the threshold (airborne phases only)")
    f.add_argument("--backend", choices=("rom", "fullorder", "none"), default="rom",
                   help="ground model after the threshold: rom (the reduced-order ground loads; default), "
                   "fullorder (Newmark FEM of gear, hook and arresting gear) or none (the run ends at the "
                   "engagement threshold)")
    f.add_argument("--rom", metavar="FILE", help="ROM artifact for --backend rom (default: the shipped one, made "
                   "for the default aircraft and carrier)")
    f.add_argument("--scenario", choices=("default", "arrest"), default="default",
                   help="default: the whole approach and trap; arrest: start at the threshold with scenario "
                   "[arrest]'s engaging conditions (paper Table 5 case) for quick loads runs")
    _view_args(f)
    f.add_argument("--coupling", choices=("monolithic", "partitioned"), default="monolithic",
                   help="full-order coupling: the airframe inside the Newmark system (paper) or integrated by "
                   "the flight model with the ground loads through the seam")
    d = sub.add_parser("datagen", help="training data: a sweep of full-order runs into an HDF5 dataset directory "
                       "(resumable: the same command again continues where it stopped)")
    d.add_argument("sweep", nargs="?", metavar="SWEEP", help="sweep TOML file, or a shipped sweep: small, train, heldout")
    d.add_argument("--out", metavar="DIR", help="dataset directory (created; an existing one of the same sweep is resumed)")
    d.add_argument("--workers", type=int, default=1, metavar="N", help="local worker processes (default 1)")
    d.add_argument("--scheduler", metavar="ADDRESS", help="run on an existing Dask cluster (tcp://host:port); its "
                   "workers must see --out")
    d.add_argument("--retry-failed", action="store_true", help="run the failed runs of an existing dataset again")
    d.add_argument("--info", metavar="DIR", help="report on a dataset directory: counts, coverage, failures, size")
    tr = sub.add_parser("train", help="reduced-order models from a training dataset into one artifact file")
    tr.add_argument("data", metavar="DATA", help="training dataset directory (tailhook datagen)")
    tr.add_argument("--kind", choices=("neural", "pod"), default="neural", help="ROM kind: neural (latent "
                    "recurrent models of the gears and the arrest) or pod (POD-ECSW of the arresting gear)")
    tr.add_argument("--out", metavar="FILE", required=True, help="artifact file to write (HDF5)")
    tr.add_argument("--heldout", metavar="DIR", help="held-out dataset: validate the trained ROMs on it and keep the "
                    "metrics in the artifact")
    tr.add_argument("--epochs", type=int, default=None, metavar="N", help="training epochs per ROM (default 300)")
    tr.add_argument("--train-seed", type=int, default=None, metavar="N", help="training's random seed (default 2026)")
    tr.add_argument("--fullorder-cases", type=int, default=1, metavar="N", help="with --heldout: held-out cases "
                    "also flown with the full-order model for the speed-up (default 1)")
    tr.add_argument("--workers", type=int, default=1, metavar="N", help="train the ROMs in N processes (default 1)")
    v = sub.add_parser("validate", help="a ROM artifact against the full-order results of a held-out dataset")
    v.add_argument("rom_file", metavar="ROM", help="ROM artifact file")
    v.add_argument("data", metavar="DATA", help="held-out dataset directory")
    v.add_argument("--fullorder-cases", type=int, default=1, metavar="N", help="cases also flown with the full-order "
                   "model in this run for the speed-up (default 1; 0: none)")
    v.add_argument("--neural-gears", action="store_true", help="fly the artifact's gear nets instead of the lumped "
                   "full-order gears (to compare them)")
    h = sub.add_parser("hil", help="the default scenario in real time (or lockstep) against an external flight "
                       "controller over Zenoh, the PX4 simulator MAVLink protocol or ArduPilot's JSON SITL link")
    h.add_argument("--link", choices=("zenoh", "px4", "ardupilot", "pilot", "builtin"), required=True,
                   help="the link to the flight controller; pilot: a pilot flies the approach (hil.toml [pilot]); "
                        "builtin: the reference law in this process")
    h.add_argument("--pilot-input", choices=("keyboard", "gamepad", "mavlink"),
                   help="with --link pilot: the stick's source (default: hil.toml [pilot] input)")
    h.add_argument("--pilot-mode", choices=("direct", "dlc"),
                   help="with --link pilot: direct (stick to body rates) or dlc (stick to flight-path rate; default: "
                        "hil.toml [pilot] mode)")
    h.add_argument("--repeat", action="store_true", help="fly the scenario again each time it ends, until --duration "
                   "(long rehearsals, soaks)")
    h.add_argument("--expose", action="store_true", help="allow the link to listen on an address beyond this "
                   "machine, as hil.toml asks (each one announced with a warning; without it such a run is refused)")
    h.add_argument("--lockstep", action="store_true", help="advance only when the controller answers, as fast as "
                   "both allow (default: paced by the wall clock)")
    h.add_argument("--rate", type=float, default=1000.0, metavar="HZ", help="physics rate (default 1000; must match "
                   "scenario.toml approach.dt_s)")
    h.add_argument("--backend", choices=("rom", "none"), default="rom", help="ground loads after the threshold: rom "
                   "(default) or none (end at the threshold)")
    h.add_argument("--rom", metavar="FILE", help="ROM artifact (default: the shipped one)")
    _view_args(h)
    h.add_argument("--duration", type=float, metavar="S", help="stop after S simulated seconds")
    h.add_argument("--hil-file", metavar="FILE", help="HIL settings TOML (rates, links, failsafes, sensors; default: "
                   "the shipped hil.toml)")
    h.add_argument("--overrun", choices=("continue", "halt"), help="on a frame that misses its deadline: count it "
                   "and go on, or halt (default: hil.toml's)")
    h.add_argument("--realtime-priority", type=int, metavar="N", help="run under SCHED_FIFO at priority N (1-99)")
    h.add_argument("--cpu", type=int, metavar="N", help="pin the process to CPU N")
    h.add_argument("--dump", default="hil_dump.npz", metavar="FILE", help="where the last frames go if the state "
                   "turns non-finite (default hil_dump.npz)")
    rp = sub.add_parser("report", help="the validation report: the paper's cases (trim, default approach and trap, "
                        "Table 5) run now, figures like the paper's and a Markdown page of the paper's numbers beside ours")
    rp.add_argument("--out", metavar="DIR", required=True, help="directory for report.md and its PNG figures (created)")
    fz = sub.add_parser("fuzz", help="fuzz every decoder of outside bytes (links, configuration, sweep, dataset and "
                        "ROM files): inputs tried and crashes per decoder")
    fz.add_argument("--engine", choices=("mutate", "atheris"), default="mutate",
                    help="mutate: seeded byte mutations of valid inputs (no dependency); atheris: coverage-guided "
                         "(libFuzzer), a process per decoder")
    fz.add_argument("--seconds", type=float, default=10.0, metavar="S", help="seconds per decoder (default 10)")
    fz.add_argument("--target", action="append", metavar="NAME", help="only this decoder (repeatable)")
    fz.add_argument("--crashes", metavar="DIR", help="where a crashing input is written (default: the temp directory)")
    fz.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    fa = sub.add_parser("faults", help="fault injection with real processes (controller killed, link stalled, UDP loss "
                        "and reordering, workers killed, disk full, SIGTERM): faults survived and data lost")
    fa.add_argument("names", nargs="*", metavar="FAULT", help="faults to run (default: all)")
    fa.add_argument("--out", default="faults_out", metavar="DIR", help="working directory (default faults_out)")
    fa.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    cp = sub.add_parser("campaign", help="a Monte Carlo campaign: many landings from a gate with the ROM ground loads, "
                        "their outcome rates, load statistics and exceedance curves, and full-order re-runs of the worst "
                        "(resumable: the same command again continues where it stopped)")
    cp.add_argument("campaign", metavar="CAMPAIGN", help="campaign TOML file, or a shipped campaign: default, small")
    cp.add_argument("--out", metavar="DIR", required=True, help="results directory (created; an existing one of the "
                    "same campaign is resumed)")
    cp.add_argument("--workers", type=int, default=1, metavar="N", help="local worker processes (default 1)")
    cp.add_argument("--scheduler", metavar="ADDRESS", help="fly the landings on an existing Dask cluster (tcp://host:port)")
    cp.add_argument("--rom", metavar="FILE", help="ROM artifact (default: the shipped one)")
    cp.add_argument("--confirm", type=int, metavar="N", help="full-order re-runs of the N worst landings (default: the "
                    "campaign's settings.confirm_worst; 0: none)")
    b = sub.add_parser("bench", help="benchmarks: approach (real-time factor of the batch approach), "
                       "fullorder (FEM step time against OpenSeesPy), datagen (runs per hour, 1 and 2 workers), "
                       "rom (one frame of all ground ROMs; speed-up against the full-order trap), hil (the real-time loop's "
                       "timing with the Zenoh link and the external controller), view (what the live rerun view adds to the loop's "
                       "compute), soak (the loop for --seconds, default 1800, against the external controller: memory, "
                       "descriptors, overruns, timing and drift per 5-minute window), campaign (landings per minute)")
    b.add_argument("name", metavar="NAME", choices=("approach", "fullorder", "datagen", "rom", "hil", "view", "soak",
                                                    "campaign"),
                   help="approach, fullorder, datagen, rom, hil, view, soak or campaign")
    b.add_argument("--landings", type=int, default=200, metavar="N", help="campaign: landings to fly (default 200)")
    b.add_argument("--workers", type=int, default=2, metavar="N", help="campaign: worker processes (default 2)")
    b.add_argument("--lockstep", action="store_true", help="soak: the loop in lockstep (default: paced at 1 kHz)")
    b.add_argument("--seconds", type=float, default=None, metavar="S", help="hil, view, soak: seconds at the real-time "
                   "rate (default 60 for hil, 10 for view, 1800 for soak)")
    b.add_argument("--hil-file", metavar="FILE", help="hil: HIL settings TOML (default: the shipped hil.toml)")
    b.add_argument("--rom", metavar="FILE", help="rom: the artifact (default: the shipped one)")
    b.add_argument("--repeats", type=int, default=5, metavar="N", help="timed repeats after a warm-up (default 5)")
    b.add_argument("--run-s", type=float, default=0.3, metavar="S", help="datagen: simulated seconds per run (default 0.3)")
    for sp in (t, f, d, tr, v, b, h, rp, cp):
        _config_args(sp)
        sp.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    for sp in (t, f, d, v):
        sp.add_argument("--plots", metavar="DIR", help="write PNG figures into DIR (datagen: with --info; validate: "
                        "the worst case)")
    t.set_defaults(run=cmd_trim)
    f.set_defaults(run=cmd_fly)
    d.set_defaults(run=cmd_datagen)
    tr.set_defaults(run=cmd_train)
    v.set_defaults(run=cmd_validate)
    b.set_defaults(run=cmd_bench)
    h.set_defaults(run=cmd_hil)
    rp.set_defaults(run=cmd_report)
    fz.set_defaults(run=cmd_fuzz)
    fa.set_defaults(run=cmd_faults)
    cp.set_defaults(run=cmd_campaign)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    for name in ("seeds", "repeats", "workers", "epochs", "landings"):
        if getattr(args, name, None) is not None and getattr(args, name) < 1:
            print(f"tailhook: error: --{name} must be at least 1", file=sys.stderr)
            return 2
    try:
        return args.run(args)
    except ViewError as exc:
        print(f"tailhook: view error: {exc}", file=sys.stderr)
        return 2
    except ConfigError as exc:
        print(f"tailhook: configuration error: {exc}", file=sys.stderr)
        return 2
    except DatasetError as exc:
        print(f"tailhook: dataset error: {exc}", file=sys.stderr)
        return 2
    except ArtifactError as exc:
        print(f"tailhook: ROM artifact error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\ntailhook: interrupted" + (" (the same command continues the sweep)" if args.command in ("datagen", "campaign") else ""),
              file=sys.stderr)
        return 130
    except FEMConvergenceError as exc:
        print(f"\ntailhook: the full-order model failed: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
