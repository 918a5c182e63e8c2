#!/usr/bin/env python3
"""Grain sleeping's effect on q_sat and on the cost (issue 6: within 2 % on both reference scenes; not a test).

Runs a preset with sleeping off and on from the same beds (one pair per bed seed), each for
``--until`` sqrt(d/g) through one resumable pysed.sweep (rerun the same command to go on), and
prints per pair and over all pairs the relative change of q_sat (on - off) / off with its standard
error (each run's error from its autocorrelation time over its steady part; over the pairs, scaled
up by sqrt(chi^2/dof) from three pairs on when they scatter more than that), the wall time of each
run, and the verdict against ``--tolerance`` (2 %):
  resolved   |change| + 2 sigma < tolerance: sleeping keeps q_sat within the tolerance;
  exceeded   |change| - 2 sigma > tolerance: it moves q_sat by more;
  unresolved otherwise: run longer or more seeds (the error falls as 1/sqrt(time x seeds)).
Writes sleeping.json and sleeping.md into the output folder (with --from: sleeping-from.json and
sleeping-from.md, the runs' summaries in from/).
    python bench/sleeping.py --preset paper-water --shields 0.3 --until 400 --seeds 1 2 3 4
    python bench/sleeping.py --preset paper-air --shields 0.01 --until 1000
    python bench/sleeping.py --preset paper-air --from air.h5 --until 400   # from a developed state
    python bench/sleeping.py --preset paper-air --shields 0.01 --chain 6 --develop 400 --until 300
Rerun with more seeds (or a longer --until) to tighten the error: finished runs are kept by their
summaries in bench/results/sleeping-PRESET/ (committed; the run files are not) and never rerun.

--chain N pairs along one developed run, for a scene whose transport takes long to develop from
rest (paper-air: hundreds of sqrt(d/g)), where developing a state for each pair would cost more
than the pair: a run from the preset's bed with sleeping off for --develop sqrt(d/g), then N
pairs, pair k from the end of the sleeping-off run of pair k - 1 (of the development for k = 1):
its off run carries the one trajectory on for --until, its on run starts there with sleeping on.
The pairs' windows follow each other along that trajectory, each compared with a run from its own
start. Every run is resumable across machine sessions: rerun the same command to go on. Kept in
OUTPUT/chain/ (commit these): each finished run's summary, each finished off run's final state
(states/, a few MB: where the next pair starts), and each unfinished run cut at its checkpoint
(in-progress/, written when the command stops: Ctrl-C or SIGTERM make the runs in flight
checkpoint first). Reports: sleeping-chain.json and sleeping-chain.md.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import pysed
from pysed.runfile import load_checkpoint
from pysed.sweeps import _nan_to_none

KEY = "simulation.sleep.enabled"


def spec_for(args) -> dict:
    points = [{"seed": seed, KEY: enabled} for seed in args.seeds for enabled in (False, True)]
    return {"scene": {"preset": args.preset, "shields": args.shields, "size": args.size},
            "points": points,
            "run": {"until": args.until, "sample_interval": args.sample_interval, "checkpoint_interval": 50.0,
                    "threads": args.threads}}


def change(on: float, on_err: float, off: float, off_err: float) -> tuple[float, float]:
    """(on - off) / off and its standard error (independent runs)."""
    if not (off > 0 and math.isfinite(on)):
        return math.nan, math.nan
    ratio = on / off
    return ratio - 1.0, ratio * math.hypot(on_err / on if on else math.inf, off_err / off)


def verdict(value: float, sigma: float, tolerance: float) -> str:
    if not (math.isfinite(value) and math.isfinite(sigma)):
        return "missing"
    if abs(value) + 2 * sigma < tolerance:
        return "resolved"
    if abs(value) - 2 * sigma > tolerance:
        return "exceeded"
    return "unresolved"


def analyse(ds, tolerance: float) -> dict:
    """The pairs of a sweep's results (one per bed seed)."""
    rows = {}
    for k in range(ds.sizes["point"]):
        seed = int(float(ds["seed"].values[k]))
        enabled = str(ds[KEY].values[k]) == "True"
        rows.setdefault(seed, {})["on" if enabled else "off"] = {
            "q_sat": float(ds["q_sat"].values[k]), "q_sat_stderr": float(ds["q_sat_stderr"].values[k]),
            "wall_seconds": float(ds["wall_seconds"].values[k]), "status": str(ds["status"].values[k]),
            "bed_eroded_at": float(ds["bed_eroded_at"].values[k])}
    return pair_up(rows, tolerance)


def difference_series(off: dict, on: dict, sample_interval: float):
    """The q_sat of the off run and the difference on - off, sample by sample, over the samples both
    runs have from the later of their steady starts (``series``: sample times and q_sat;
    ``steady_from_time``: each run's own transient cut); None without both series or with fewer
    than 8 common samples."""
    series = [r.get("series") for r in (off, on)]
    if not all(series):
        return None
    starts = [r.get("steady_from_time") for r in (off, on)]
    start = max([float(t) for t in starts if t is not None and math.isfinite(float(t))], default=-math.inf)
    by_sample = [{round(t / sample_interval): q for t, q in zip(s["time"], s["q_sat"]) if t >= start - 1e-9}
                 for s in series]
    common = sorted(set(by_sample[0]) & set(by_sample[1]))
    if len(common) < 8:
        return None
    return [by_sample[0][k] for k in common], [by_sample[1][k] - by_sample[0][k] for k in common]


def paired_change(off: dict, on: dict, sample_interval: float) -> tuple[float, float, float]:
    """The change (on - off) / off of a pair whose runs start from one state, over their
    :func:`difference_series`, with its standard error from the difference series itself (its own
    autocorrelation time), and that series' drift score (its two halves apart in standard errors:
    0 +- 1 where the difference is stationary; runs from one state are identical at first and
    drift apart). Two runs from one state stay correlated for a while (0.57 over 300 sqrt(d/g) in
    paper-air), so their difference fluctuates less than either and this error is smaller than
    :func:`change`'s. NaN, NaN, NaN without a difference series."""
    from pysed.statistics import mean_and_error
    pair = difference_series(off, on, sample_interval)
    if pair is None:
        return math.nan, math.nan, math.nan
    q_off, diff = pair
    d, base = mean_and_error(diff, start=0), mean_and_error(q_off, start=0)
    if not base.mean > 0:
        return math.nan, math.nan, math.nan
    c = d.mean / base.mean
    return c, math.hypot(d.stderr, c * base.stderr) / base.mean, d.drift


def _pair_order(key):
    """Pairs in their natural order (pair-2 before pair-10; seeds as numbers)."""
    if isinstance(key, str) and key.rsplit("-", 1)[-1].isdigit():
        return (0, key.rsplit("-", 1)[0], int(key.rsplit("-", 1)[-1]))
    return (1, str(key), 0) if isinstance(key, str) else (0, "", key)


#: from this many paired pairs on, the paired changes give the verdict. With 3, the scatter test
#: has 2 degrees of freedom: paired errors half their true size (the water pairs' chi^2/dof of 3.7)
#: would pass it unscaled one time in four; with 6, about one time in fourteen.
PAIRED_VERDICT_PAIRS = 6


def pair_up(rows: dict, tolerance: float, sample_interval: float = 0.5) -> dict:
    """Per pair (rows: {key: {"off": run, "on": run}}) the change of q_sat, then all pairs combined.
    Where the runs keep their series (--chain), also the paired change (:func:`paired_change`),
    combined the same way; from :data:`PAIRED_VERDICT_PAIRS` such pairs on, the verdict is the
    paired one (its error scaled up by the pairs' own scatter when they scatter more than it
    allows), otherwise the independent runs' (the paired error alone was found to underestimate in
    water: chi^2/dof 3.7)."""
    pairs = []
    for seed, r in sorted(rows.items(), key=lambda item: _pair_order(item[0])):
        if "on" not in r or "off" not in r:
            continue
        c, s = change(r["on"]["q_sat"], r["on"]["q_sat_stderr"], r["off"]["q_sat"], r["off"]["q_sat_stderr"])
        pc, ps, pd = paired_change(r["off"], r["on"], sample_interval)
        eroded = any(math.isfinite(r[x]["bed_eroded_at"]) for x in ("on", "off"))
        pairs.append({"seed": seed, "off": r["off"], "on": r["on"], "change": c, "change_stderr": s,
                      "paired_change": pc, "paired_change_stderr": ps, "paired_drift": pd, "bed_eroded": eroded,
                      "wall_ratio_on_over_off": r["on"]["wall_seconds"] / r["off"]["wall_seconds"]})
    good = [p for p in pairs if math.isfinite(p["change"]) and not p["bed_eroded"]]
    combined = combine([p["change"] for p in good], [p["change_stderr"] for p in good])
    runs_verdict = verdict(combined["change"], combined["change_stderr"], tolerance)
    result = {"pairs": pairs, **combined, "tolerance": tolerance, "verdict_runs": runs_verdict,
              "verdict": runs_verdict, "verdict_from": "runs"}
    paired = [p for p in good if math.isfinite(p["paired_change"]) and p["paired_change_stderr"] > 0]
    if paired:
        result["paired"] = combine([p["paired_change"] for p in paired], [p["paired_change_stderr"] for p in paired])
        result["paired"]["pairs"] = len(paired)
        result["paired"]["verdict"] = verdict(result["paired"]["change"], result["paired"]["change_stderr"], tolerance)
        if len(paired) >= PAIRED_VERDICT_PAIRS:
            result["verdict"], result["verdict_from"] = result["paired"]["verdict"], "paired"
    return result


def run_from(job: tuple) -> dict:
    """One run of a pair from a developed state: the run file ``source``'s checkpoint, with sleeping
    off or on, for ``until`` sqrt(d/g), into ``folder``; resumed if interrupted, skipped if its
    summary is there (``<name>.summary.json``, kept; the run file is not)."""
    source, enabled, until, sample_interval, threads, folder = job
    name = f"{os.path.splitext(os.path.basename(source))[0]}__sleep-{'on' if enabled else 'off'}"
    kept_path, out = os.path.join(folder, name + ".summary.json"), os.path.join(folder, name + ".h5")
    if os.path.exists(kept_path):
        with open(kept_path) as f:
            kept = json.load(f)
        if kept["until"] >= until and kept["summary"].get("status") == "finished":
            # null: NaN for the numbers (the error message stays None)
            kept["run"] = {k: math.nan if v is None and k != "error" else v for k, v in kept["run"].items()}
            return kept
    scene, _, checkpoint, _ = load_checkpoint(source)  # read only: no simulation built for it
    start, sleep = float(checkpoint["time"]), scene.simulation.sleep  # the scene's sleep options, switched
    sleep.enabled = enabled
    sim, output = _resumed(folder, name, out, threads), None  # (as a chain's run: a torn file set aside)
    if sim is None:
        sim, output = pysed.from_checkpoint(source, threads=threads, simulation={"sleep": sleep}), out
    wall0 = time.perf_counter()
    try:
        summary = {**sim.run(max(start + until, sim.time), output=output, sample_interval=sample_interval,
                             checkpoint_interval=min(50.0, until / 2)), "status": "finished"}
    except (pysed.InstabilityError, pysed.SolverError) as e:  # diagnosed: recorded, the pair left out; a rerun retries
        summary = {"q_sat": math.nan, "q_sat_stderr": math.nan, "time": sim.time, "status": "failed", "error": str(e)}
    run = {"q_sat": summary["q_sat"], "q_sat_stderr": summary["q_sat_stderr"], "status": summary["status"],
           "wall_seconds": time.perf_counter() - wall0, "bed_eroded_at": summary.get("bed_eroded_at", math.nan),
           "error": summary.get("error")}
    kept = {"source": os.path.abspath(source), "start_time": start, "until": until, "sleep": enabled,
            "summary": summary, "run": run, "pysed": pysed.__version__}
    with open(kept_path, "w") as f:  # strict JSON: NaN (no error, bed not eroded) as null, as the sweeps write it
        json.dump(_nan_to_none(kept), f, indent=1, default=str)
    return kept


def analyse_from(args) -> dict:
    """Off/on pairs from each run file of ``--from`` (developed states), run on a process pool."""
    from concurrent.futures import ProcessPoolExecutor
    folder = os.path.join(args.output, "from")
    os.makedirs(folder, exist_ok=True)
    jobs = [(os.path.abspath(path), enabled, args.until, args.sample_interval, args.threads, folder)
            for path in args.runfiles for enabled in (False, True)]
    with ProcessPoolExecutor(max_workers=args.workers or os.cpu_count()) as pool:
        done = list(pool.map(run_from, jobs))
    rows = {}
    for kept in done:
        key = os.path.splitext(os.path.basename(kept["source"]))[0]
        rows.setdefault(key, {})["on" if kept["sleep"] else "off"] = kept["run"]
    return pair_up(rows, args.tolerance)


CHAIN_FOLDER = "chain"
DEVELOP = "develop"


def chain_plan(pairs: int) -> list[tuple[str, str | None, bool]]:
    """The runs of a chain of ``pairs`` pairs in the order they can start: (name, the run whose
    final state it starts from (None: the preset's bed), sleeping on)."""
    plan = [(DEVELOP, None, False)]
    for k in range(1, pairs + 1):
        start = DEVELOP if k == 1 else f"pair-{k - 1}__sleep-off"
        plan += [(f"pair-{k}__sleep-off", start, False), (f"pair-{k}__sleep-on", start, True)]
    return plan


def chain_ends(args) -> dict:
    """Each run's end time: the development's --develop, pair k's develop + k until."""
    ends = {DEVELOP: args.develop}
    for k in range(1, args.chain + 1):
        for side in ("off", "on"):
            ends[f"pair-{k}__sleep-{side}"] = args.develop + k * args.until
    return ends


def chain_run(job: tuple) -> dict:
    """One run of a chain (:func:`chain_plan`) to the absolute time ``end``: skipped if its summary
    says it got there, resumed from its run file or its carried copy (in-progress/) if either has a
    checkpoint, started otherwise (from the bed, or from the final state of the run it follows,
    kept in states/). Stops at the next sample, checkpointed, when the file ``stop_file`` appears
    (or on Ctrl-C/SIGTERM), and then says ``interrupted``."""
    name, start, enabled, end, scene_args, sample_interval, threads, folder, stop_file = job
    import shutil
    from pysed import carry
    kept_path, out = os.path.join(folder, name + ".summary.json"), os.path.join(folder, name + ".h5")
    if os.path.exists(kept_path):
        with open(kept_path) as f:
            kept = json.load(f)
        if kept["summary"].get("status") == "finished" and kept["end"] >= end - 1e-9:
            kept["run"] = {k: math.nan if v is None and k not in ("error", "series") else v
                           for k, v in kept["run"].items()}
            return kept
    carried = os.path.join(folder, carry.FOLDER, name + ".h5")
    if os.path.exists(carried) and not (os.path.exists(out) and (
            carry._finished(out) or carry._checkpoint_time(out) >= carry._checkpoint_time(carried))):
        shutil.copy2(carried, out)  # (a later checkpoint than the local file's, or no local file)
    sim, output = _resumed(folder, name, out, threads), None
    if sim is None:
        source = None if start is None else _state_of(folder, start)
        if source is None:
            preset, shields, size, seed = scene_args
            scene = pysed.scenes.preset(preset, shields=shields, size=size, bed={"seed": seed},
                                        simulation={"sleep": {"enabled": enabled}})
            sim = pysed.Simulation(scene, threads=threads)
        else:
            sleep = load_checkpoint(source)[0].simulation.sleep
            sleep.enabled = enabled
            sim = pysed.from_checkpoint(source, threads=threads, simulation={"sleep": sleep})
        output = out
    start_time, wall0 = sim.time, time.perf_counter()
    try:
        # (a run stopped at its last sample is checkpointed just past its end: it only closes)
        summary = sim.run(max(end, sim.time), output=output, sample_interval=sample_interval,
                          checkpoint_interval=min(50.0, max((end - start_time) / 2, sample_interval)),
                          stop=lambda: os.path.exists(stop_file))
    except KeyboardInterrupt:  # checkpointed (Simulation.run)
        summary = {"status": "interrupted"}
    except (pysed.InstabilityError, pysed.SolverError) as e:  # diagnosed: recorded, the pair left out
        summary = {"q_sat": math.nan, "q_sat_stderr": math.nan, "time": sim.time, "status": "failed", "error": str(e)}
    if summary.get("status") == "interrupted":
        return {"name": name, "summary": {"status": "interrupted"}, "time": sim.time}
    series, steady_from = None, math.nan
    if summary["status"] == "finished":  # (the pair's paired change needs both runs' series: paired_change)
        result = pysed.open(out)
        ts = result.timeseries
        series = {"time": [float(t) for t in ts["time"]], "q_sat": [float(q) for q in ts["q_sat"]]}
        steady_from = result.summary()["steady_from_time"]  # (the run file's summary has it, the run's not)
    run = {"q_sat": summary["q_sat"], "q_sat_stderr": summary["q_sat_stderr"], "status": summary["status"],
           "steady_from_time": steady_from, "series": series,
           # (the summary's: over every session of a resumed run)
           "wall_seconds": summary.get("wall_seconds", time.perf_counter() - wall0),
           "bed_eroded_at": summary.get("bed_eroded_at", math.nan), "error": summary.get("error")}
    kept = {"name": name, "start": start, "sleep": enabled, "end": end, "summary": summary, "run": run,
            "pysed": pysed.__version__}
    if summary["status"] == "finished" and not enabled:  # where the next pair starts
        carry.carry(out, os.path.join(folder, "states", name + ".h5"), finished=True)
    with open(kept_path + ".tmp", "w") as f:
        json.dump(_nan_to_none(kept), f, indent=1, default=str)
    os.replace(kept_path + ".tmp", kept_path)
    return kept


def _resumed(folder: str, name: str, out: str, threads: int):
    """The run ``out`` resumed from its checkpoint, or None where there is nothing to go on from:
    no file, or one without a checkpoint (removed). A file with a checkpoint that cannot be resumed
    (torn by a kill, another build's) is set aside as ``.unresumable.h5`` (never overwritten) and
    said so; one that another process writes is an error, left alone."""
    from pysed.runfile import resume_info
    from pysed.sweeps import _set_aside
    if not os.path.exists(out):
        return None
    why = None
    try:
        if math.isfinite(resume_info(out)[1]):
            return pysed.resume(out, threads=threads)
    except Exception as err:  # noqa: BLE001 - torn, or from another build
        if "unable to lock file" in str(err):
            raise RuntimeError(f"{out} is open for writing in another process (is this chain running elsewhere?): "
                               f"left alone ({err})") from None
        why = err
    if why is None:
        os.remove(out)  # (killed before its first checkpoint: nothing to go on from)
        return None
    kept = _set_aside(folder, name, "unresumable")
    print(f"{name}: its run file could not be resumed ({type(why).__name__}: {str(why)[:300]}); kept as {kept}, "
          "the run starts again", file=sys.stderr)
    return None


def _state_of(folder: str, name: str) -> str:
    """The final state of the finished run ``name`` (states/<name>.h5), carried again from its run
    file where only that is there; an error naming what to do where neither is."""
    from pysed import carry
    state, run_file = os.path.join(folder, "states", name + ".h5"), os.path.join(folder, name + ".h5")
    if not os.path.exists(state) and os.path.exists(run_file) and carry._finished(run_file):
        carry.carry(run_file, state, finished=True)
    if not os.path.exists(state):
        raise FileNotFoundError(f"{state}: the final state of {name}, where the next runs start, is missing (neither "
                                f"kept nor in its run file): delete {name}.summary.json to run {name} again")
    return state


def chain_status(folder: str, args) -> str:
    """Where each run of the chain stands, from what is on disk (safe beside a running chain):
    finished (its summary), the latest checkpoint of its run file or carried copy, or waiting."""
    from pysed import carry
    ends, lines = chain_ends(args), [f"{'run':22} {'from':22} {'to':>8}  status"]
    for name, start, _ in chain_plan(args.chain):
        end = ends[name]
        kept_path = os.path.join(folder, name + ".summary.json")
        status = "waiting"
        if os.path.exists(kept_path):
            with open(kept_path) as f:
                kept = json.load(f)
            q, e = kept["run"].get("q_sat"), kept["run"].get("q_sat_stderr")
            status = f"finished, q_sat {q:.4g} +- {e:.2g}" if q is not None and e is not None else "finished"
        else:
            times = {where: carry._checkpoint_time(path) for where, path in
                     (("run file", os.path.join(folder, name + ".h5")),
                      ("carried", os.path.join(folder, carry.FOLDER, name + ".h5"))) if os.path.exists(path)}
            times = {k: v for k, v in times.items() if math.isfinite(v)}
            if times:
                where = max(times, key=times.get)
                status = f"at t = {times[where]:.1f} ({where})"
            elif os.path.exists(os.path.join(folder, name + ".h5")):
                status = "started (no checkpoint yet)"
        lines.append(f"{name:22} {start or 'the bed':22} {end:8g}  {status}")
    return "\n".join(lines)


def _ignore_signals() -> None:
    # an idle worker ignores Ctrl-C and SIGTERM (the main process stops the chain); a running one
    # checkpoints on them (Simulation.run installs its own handlers)
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


#: with --chain, the unfinished runs are carried into in-progress/ this often [s of wall time] while
#: they run, not only when the command stops (a machine taken away leaves the last of them)
CARRY_EVERY = 600.0


def run_chain(args) -> dict:
    """The chain's runs (:func:`chain_plan`) on a process pool, each as soon as the run it starts
    from has finished; returns its pairs, analysed as :func:`pair_up` does."""
    import signal
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from pysed import carry
    folder = os.path.join(args.output, CHAIN_FOLDER)
    os.makedirs(os.path.join(folder, "states"), exist_ok=True)
    # the chain's shape: pair k starts at develop + (k - 1) until, so a chain goes on only with the
    # same scene and times (more pairs are fine)
    shape = {"preset": args.preset, "shields": args.shields, "size": args.size, "seed": args.seeds[0],
             "develop": args.develop, "until": args.until, "sample_interval": args.sample_interval}
    shape_path = os.path.join(folder, "chain.json")
    if os.path.exists(shape_path):
        with open(shape_path) as f:
            before = json.load(f)
        changed = {k: (before.get(k), v) for k, v in shape.items() if before.get(k) != v}
        if changed:
            raise SystemExit(f"{folder} holds a chain of other settings ("
                             + ", ".join(f"{k} {a!r} there, {b!r} asked" for k, (a, b) in changed.items())
                             + "): go on with those, or give another -o")
    else:
        with open(shape_path, "w") as f:
            json.dump(shape, f, indent=1)
    stop_file = os.path.join(folder, f".stop-{os.getpid()}")
    ends = chain_ends(args)
    scene_args = (args.preset, args.shields, args.size, args.seeds[0])
    plan, done, running = chain_plan(args.chain), {}, {}
    stopping = []

    def on_signal(signum, frame):
        stopping.append(signum)
        open(stop_file, "w").close()  # the runs in flight stop at their next sample, checkpointed

    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    into = os.path.join(folder, carry.FOLDER)
    try:
        with ProcessPoolExecutor(max_workers=args.workers or os.cpu_count(), initializer=_ignore_signals) as pool:
            try:
                carried_at = time.monotonic()
                while True:
                    for name, start, enabled in plan:
                        ready = start is None or done.get(start, {}).get("summary", {}).get("status") == "finished"
                        if (name in done or name in running.values() or not ready or stopping
                                or len(running) >= (args.workers or os.cpu_count())):
                            continue
                        job = (name, start, enabled, ends[name], scene_args, args.sample_interval, args.threads,
                               folder, stop_file)
                        running[pool.submit(chain_run, job)] = name
                    if not running:
                        break
                    finished, _ = wait(list(running), timeout=min(1.0, args.carry_every), return_when=FIRST_COMPLETED)
                    for fut in finished:
                        name = running.pop(fut)
                        try:
                            done[name] = fut.result()
                        except Exception as err:  # noqa: BLE001 - recorded; the runs after it wait for a rerun
                            print(f"{name} failed: {type(err).__name__}: {err}", file=sys.stderr)
                            done[name] = {"name": name, "summary": {"status": "failed",
                                                                    "error": f"{type(err).__name__}: {err}"}}
                    if time.monotonic() - carried_at > args.carry_every:
                        try:
                            carry.keep_unfinished(folder, into)
                        except Exception as err:  # noqa: BLE001 - the next time, or at the end
                            print(f"carrying the unfinished runs failed for now: {type(err).__name__}: {err}",
                                  file=sys.stderr)
                        carried_at = time.monotonic()
            except BaseException:
                open(stop_file, "w").close()  # (the runs in flight checkpoint and stop: the pool's exit waits for them)
                raise
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if os.path.exists(stop_file):
            os.remove(stop_file)
        carry.keep_unfinished(folder, into)  # (and drops the carried copies of runs finished since)
        if os.path.isdir(into) and not os.listdir(into):
            os.rmdir(into)
    if stopping:
        print(f"stopped: the unfinished runs are kept in {os.path.join(folder, carry.FOLDER)}; rerun the same "
              "command to go on", file=sys.stderr)
        raise SystemExit(130 if stopping[0] == signal.SIGINT else 143)
    failed = [name for name, kept in done.items() if kept.get("summary", {}).get("status") == "failed"]
    if failed:
        print(f"failed: {', '.join(failed)} (see above); the runs that start from them wait: rerun the same command "
              "to try again", file=sys.stderr)
    rows = {}
    for name, kept in done.items():
        if name != DEVELOP and "run" in kept:
            pair, side = name.split("__sleep-")
            rows.setdefault(pair, {})[side] = kept["run"]
    return pair_up(rows, args.tolerance, args.sample_interval)


def combine(values: list, errors: list) -> dict:
    """The pairs' changes combined: their weighted mean (weights 1 / error^2) with its error, and,
    from three pairs on, that error scaled by sqrt(chi^2 / dof) when the pairs scatter more than
    their errors allow (each run's error, from its autocorrelation time, misses fluctuations slower
    than the run: the scatter between pairs measures them). ``change_stderr`` is the larger one."""
    w = [1.0 / e ** 2 if e > 0 else 0.0 for e in errors]
    if not values or sum(w) <= 0:
        return {"change": math.nan, "change_stderr": math.nan, "change_stderr_runs": math.nan,
                "chi2_per_dof": math.nan}
    mean = sum(wi * v for wi, v in zip(w, values)) / sum(w)
    sigma = 1.0 / math.sqrt(sum(w))
    chi2_dof = sum(wi * (v - mean) ** 2 for wi, v in zip(w, values)) / (len(values) - 1) if len(values) > 1 else math.nan
    scaled = sigma * math.sqrt(max(chi2_dof, 1.0)) if len(values) >= 3 else sigma
    return {"change": mean, "change_stderr": scaled, "change_stderr_runs": sigma, "chi2_per_dof": chi2_dof}


def report_text(result: dict, args) -> str:
    if args.chain:
        title = (f"# Grain sleeping along one developed run: {args.preset} at Shields {args.shields:g}, size "
                 f"{args.size}, bed seed {args.seeds[0]}, developed for {args.develop:g} sqrt(d/g) with sleeping off, "
                 f"then {args.chain} pairs of {args.until:g} sqrt(d/g), each from the end of the last pair's off run, "
                 f"{args.threads} thread(s) per run")
    elif args.runfiles:
        title = (f"# Grain sleeping from developed states ({', '.join(os.path.basename(f) for f in args.runfiles)}), "
                 f"{args.until:g} sqrt(d/g) per run from the checkpoint, {args.threads} thread(s) per run")
    else:
        title = (f"# Grain sleeping: {args.preset} at Shields {args.shields:g}, size {args.size}, "
                 f"{args.until:g} sqrt(d/g) per run, {args.threads} thread(s) per run")
    any_paired = any(math.isfinite(p.get("paired_change", math.nan)) for p in result["pairs"])
    kind = "pair" if args.chain else "state" if args.runfiles else "seed"
    lines = [title, "", f"| {kind} | q_sat off | q_sat on | change | " + ("paired change | " if any_paired else "")
             + "wall off [s] | wall on [s] |", "|---|---|---|---|" + ("---|" if any_paired else "") + "---|---|"]
    for p in result["pairs"]:
        paired = ""
        if any_paired:
            drift = p.get("paired_drift", math.nan)
            paired = (f"{100 * p['paired_change']:+.2f} % +- {100 * p['paired_change_stderr']:.2f}"
                      + (f" (drift {drift:+.1f})" if math.isfinite(drift) and abs(drift) > 2 else "") + " | "
                      if math.isfinite(p["paired_change"]) else " | ")
        lines.append(f"| {p['seed']} | {p['off']['q_sat']:.4g} +- {p['off']['q_sat_stderr']:.2g} | "
                     f"{p['on']['q_sat']:.4g} +- {p['on']['q_sat_stderr']:.2g} | "
                     f"{100 * p['change']:+.2f} % +- {100 * p['change_stderr']:.2f} | " + paired +
                     f"{p['off']['wall_seconds']:.0f} | {p['on']['wall_seconds']:.0f} |"
                     + (" bed eroded: left out" if p["bed_eroded"] else "")
                     + "".join(f" {side} failed: {p[side]['error']}" for side in ("off", "on") if p[side].get("error")))
    lines += ["", f"Over all pairs: {100 * result['change']:+.2f} % +- {100 * result['change_stderr']:.2f} "
              f"(1 sigma, the runs' errors), tolerance {100 * result['tolerance']:g} %: {result['verdict_runs']}",
              "", f"(the runs' own errors give +- {100 * result['change_stderr_runs']:.2f} %; the pairs scatter with "
              f"chi^2/dof = {result['chi2_per_dof']:.2f}, and from three pairs on the error is scaled by "
              "sqrt(chi^2/dof) when that exceeds 1)"]
    if "paired" in result:
        q = result["paired"]
        lines += ["", f"Paired (each pair's difference series, from one state): {100 * q['change']:+.2f} % +- "
                  f"{100 * q['change_stderr']:.2f} over {q['pairs']} pairs (their own errors +- "
                  f"{100 * q['change_stderr_runs']:.2f}, chi^2/dof = {q['chi2_per_dof']:.2f}): {q['verdict']}"]
    source = "the paired changes" if result["verdict_from"] == "paired" else "the runs' errors"
    if "paired" in result and result["verdict_from"] != "paired":
        source += f"; the paired ones decide from {PAIRED_VERDICT_PAIRS} pairs on, when their scatter checks their errors"
    lines += ["", f"**Verdict: {result['verdict']}** (from {source})"]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="paper-water")
    ap.add_argument("--shields", type=float, default=0.3)
    ap.add_argument("--size", default="paper")
    ap.add_argument("--until", type=float, default=1000.0, help="simulated time per run [sqrt(d/g)]")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1], help="bed seeds (one off/on pair each)")
    ap.add_argument("--from", dest="runfiles", nargs="+", metavar="RUNFILE",
                    help="instead of fresh beds, one pair from each run file's checkpoint (a developed state: "
                    "paper-air's saltation takes ~300 sqrt(d/g) to build up); --until counts from its time")
    ap.add_argument("--chain", type=int, default=0, metavar="N",
                    help="N pairs along one developed run of the preset (see above); --until per pair")
    ap.add_argument("--develop", type=float, default=400.0,
                    help="with --chain: the development from the bed, sleeping off [sqrt(d/g)]")
    ap.add_argument("--status", action="store_true",
                    help="with --chain: where each run stands (summaries, run files, carried copies), running nothing")
    ap.add_argument("--carry-every", type=float, default=CARRY_EVERY, metavar="SECONDS",
                    help="with --chain: carry the unfinished runs into in-progress/ this often while they run")
    ap.add_argument("--sample-interval", type=float, default=0.5)
    ap.add_argument("--tolerance", type=float, default=0.02, help="the allowed change of q_sat (fraction)")
    ap.add_argument("--threads", type=int, default=1, help="threads per run")
    ap.add_argument("--workers", type=int, default=None, help="workers (default: one per core)")
    ap.add_argument("--scheduler", default=None, help="a Dask scheduler address (default: a local cluster)")
    ap.add_argument("-o", "--output", default=None, help="default: bench/results/sleeping-PRESET (its summaries are "
                    "meant to be committed: a later session goes on from them)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.chain < 0 or (args.chain and args.runfiles):
        ap.error(f"--chain {args.chain}: expected a number of pairs >= 1, and not with --from")
    if not (math.isfinite(args.carry_every) and args.carry_every > 0):
        ap.error(f"--carry-every {args.carry_every:g}: expected seconds > 0")
    if args.chain and not (math.isfinite(args.develop) and math.isfinite(args.until) and args.develop > 0
                           and args.until > 0):
        ap.error(f"--develop {args.develop:g} and --until {args.until:g}: expected finite times > 0 with --chain")
    if args.output is None:
        args.output = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results", f"sleeping-{args.preset}")
    os.makedirs(args.output, exist_ok=True)
    if args.chain and args.status:
        print(chain_status(os.path.join(args.output, CHAIN_FOLDER), args))
        return 0
    if args.chain:
        result = run_chain(args)
    elif args.runfiles:
        result = analyse_from(args)
    else:
        ds = pysed.sweep(spec_for(args), output=os.path.join(args.output, "runs"), scheduler=args.scheduler,
                         workers=args.workers, progress=not args.json)
        result = analyse(ds, args.tolerance)
    if args.runfiles:  # each state's own scene, not the command line's --preset/--shields/--size
        result["states"] = {}
        for path in args.runfiles:
            scene = load_checkpoint(path)[0]
            result["states"][os.path.splitext(os.path.basename(path))[0]] = {
                "preset": scene.preset, "shields": scene.fluid.shields, "size": scene.size,
                "normal_stiffness": scene.bed.contact.normal_stiffness}
    else:
        result.update(preset=args.preset, shields=args.shields, size=args.size)
    if args.chain:
        result.update(seed=args.seeds[0], develop=args.develop, chain=args.chain)
    result.update(until=args.until, threads=args.threads, pysed=pysed.__version__)
    report = "sleeping-chain" if args.chain else "sleeping-from" if args.runfiles else "sleeping"
    with open(os.path.join(args.output, report + ".json"), "w") as f:
        json.dump(_nan_to_none(result), f, indent=1)  # strict JSON: NaN as null
    text = report_text(result, args)
    with open(os.path.join(args.output, report + ".md"), "w") as f:
        f.write(text)
    print(json.dumps(result, indent=1) if args.json else text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
