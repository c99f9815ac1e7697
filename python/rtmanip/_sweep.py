"""Parameter sweeps: the samples of `rtmanip sweep` (grid, random) and one engine that runs
them on a C++ thread pool (the default), a local process pool, or a Dask cluster; a sample
is a run (`rtmanip run`) or an identification (`rtmanip identify` without a record: a noise
study)."""
from __future__ import annotations

import itertools
import json
import math
import os
import sys
import time
from collections.abc import Mapping
from typing import NamedTuple

from . import _core
from ._scenario import Scenario, value_text


class Distribution(NamedTuple):
    kind: str  # normal | uniform | relative
    a: float
    b: float = 0.0


def normal(mu: float, sigma: float) -> Distribution:
    """A normal draw (`--random key=normal(mu,sigma)`)."""
    if not sigma >= 0:
        raise ValueError("normal(mu, sigma): sigma must be >= 0")
    return Distribution("normal", float(mu), float(sigma))


def uniform(lo: float, hi: float) -> Distribution:
    """A uniform draw on [lo, hi) (`--random key=uniform(lo,hi)`)."""
    if not lo < hi:
        raise ValueError("uniform(lo, hi) needs lo < hi")
    return Distribution("uniform", float(lo), float(hi))


def relative(delta: float) -> Distribution:
    """The scenario's value times 1 + u, u uniform on [-delta, delta) (`relative(delta)`)."""
    if not 0 <= delta < 1:
        raise ValueError("relative(delta) needs 0 <= delta < 1")
    return Distribution("relative", float(delta))


def _pandas():
    import pandas as pd
    return pd


def _finite(key: str, v) -> float:
    """v as a float; NaN and infinities are refused as `--grid` refuses them, naming the key."""
    x = float(v)
    if not math.isfinite(x):
        e = _core.ScenarioError(f"--grid: {key}: '{value_text(x)}' is not a finite number")
        e.file, e.line, e.key = "--grid", 0, key
        raise e
    return x


def grid(axes: Mapping) -> "pandas.DataFrame":
    """The Cartesian product of the axes (the last varies fastest), as `--grid key=lo:hi:n`:
    each value is (lo, hi, n) or a list of values. A value that is not a finite number
    raises ScenarioError naming its key, as `--grid` does."""
    keys, values = [], []
    for key, spec in axes.items():
        keys.append(key)
        if isinstance(spec, tuple) and len(spec) == 3:
            lo, hi, n = spec
            lo, hi = _finite(key, lo), _finite(key, hi)
            kind, k, a, b, n = _core.parse_axis("grid", f"{key}={value_text(lo)}:{value_text(hi)}:{int(n)}")
            values.append([v[0] for v in _core.make_samples([(kind, k, a, b, n)], [0.0], 0, 0)])
        else:
            values.append([_finite(key, v) for v in spec])
    rows = list(itertools.product(*values))
    return _pandas().DataFrame(rows, columns=keys)


def random(dists: Mapping, n: int, seed: int = 1, scenario: Scenario | None = None) -> "pandas.DataFrame":
    """n random samples, as `--random ... --samples n --seed seed` draws them (the same
    values for the same seed). A relative() axis reads its nominal value from `scenario`."""
    axes, nominal = [], []
    for key, d in dists.items():
        if not isinstance(d, Distribution):
            raise TypeError(f"{key}: give rtmanip.normal(), uniform() or relative()")
        nom = 0.0
        if d.kind == "relative":
            if scenario is None:
                raise ValueError(f"{key}: relative() needs scenario= for its nominal value")
            v = _core.number_at(scenario.text, scenario.file, scenario.overrides, key)
            if v is None:
                raise _core.ScenarioError(f"{scenario.file}: {key}: relative(delta) needs a number at {key}")
            nom = v
        axes.append((d.kind, key, d.a, d.b, 0))
        nominal.append(nom)
    rows = _core.make_samples(axes, nominal, int(n), int(seed))
    return _pandas().DataFrame(rows, columns=list(dists.keys()))


def _sample_dicts(samples) -> tuple[list[str], list[dict]]:
    pd = _pandas()
    if isinstance(samples, pd.DataFrame):
        keys = [str(c) for c in samples.columns]
        dicts = [dict(zip(keys, row)) for row in samples.itertuples(index=False, name=None)]
    else:
        dicts = [dict(s) for s in samples]
        keys = list(dict.fromkeys(k for s in dicts for k in s))
    return keys, dicts


def _texts(sample: dict) -> list[tuple[str, str]]:
    return [(k, value_text(v)) for k, v in sample.items()]


def run_payload(payload, sample):
    """One sample on a worker: the scenario as text, the sample's overrides; returns
    ([(metric, value)], error). Every failure is the error text, never an exception."""
    text, file, overrides, integrator = payload
    try:
        return _core.run_sample(text, file, overrides, sample, integrator)
    except Exception as e:  # noqa: BLE001 - a failed sample is a row, not a lost sweep
        return [], f"{type(e).__name__}: {e}"


def identify_metrics(r: dict) -> list[tuple[str, float]]:
    """One `rtmanip identify --json` report as sweep metrics: the fit (condition,
    residual_rms, samples_used, seconds, std_dev_norm: the 2-norm of the standard
    deviations) and, for a simulated record, the errors against the truth (error_norm and
    relative_error, 2-norms; max_error_sigma; within_1_sigma, within_3_sigma: the share of
    base parameters that close) and the validation run's torque rms per joint
    (validation_rms.j, validation_rms_model.j)."""
    params = r["parameters"]
    std = [p["std_dev"] for p in params]
    m = [("condition", r["condition"]), ("residual_rms", r["residual_rms"]),
         ("samples_used", float(r["samples_used"])), ("seconds", r["seconds"]),
         ("std_dev_norm", math.sqrt(sum(x * x for x in std)))]
    if r.get("simulation") is not None:
        err = [p["error"] for p in params]
        z = [abs(e) / s for e, s in zip(err, std)]
        norm = math.sqrt(sum(e * e for e in err))
        m += [("error_norm", norm),
              ("relative_error", norm / math.sqrt(sum(p["model"] ** 2 for p in params))),
              ("max_error_sigma", max(z)),
              ("within_1_sigma", sum(x <= 1.0 for x in z) / len(z)),
              ("within_3_sigma", sum(x <= 3.0 for x in z) / len(z))]
        v = r["validation"]
        if v is not None:
            m += [(f"validation_rms.{j}", x) for j, x in enumerate(v["torque_rms"])]
            m += [(f"validation_rms_model.{j}", x) for j, x in enumerate(v["torque_rms_model"])]
    return m


def identify_payload(payload, sample):
    """One identification on a worker (the scenario's run simulated, as `rtmanip identify`
    without --data); returns ([(metric, value)], error) as run_payload does."""
    _, text, file, overrides, o = payload
    try:
        r = json.loads(_core.identify(text, file, overrides + sample, "", o["cutoff_hz"],
                                      o["weighted"], o["margin"], False, o["consistent"]))
        return identify_metrics(r), None
    except Exception as e:  # noqa: BLE001 - a failed sample is a row, not a lost sweep
        return [], f"{type(e).__name__}: {e}"


def _one(payload):
    """The function that runs one sample of this payload."""
    return identify_payload if payload[0] == "identify" else run_payload


class _Bar:
    def __init__(self, total: int, enabled: bool):
        self.total, self.start, self.enabled = total, time.monotonic(), enabled and sys.stderr.isatty()

    def __call__(self, done: int, failed: int):
        if not self.enabled:
            return
        el = time.monotonic() - self.start
        eta = el * (self.total - done) / done if done else 0.0
        fill = int(30 * done / max(1, self.total))
        sys.stderr.write(f"\r  [{'#' * fill}{'.' * (30 - fill)}] {done} / {self.total} samples, "
                         f"{failed} failed, ETA {eta:.0f} s ")
        if done == self.total:
            sys.stderr.write("\r\033[K")
        sys.stderr.flush()


def sweep(scenario: Scenario, samples, client=None, progress: bool = True, jobs: int | None = None,
          pool: str = "threads", integrator: str | None = None, command: str = "run",
          cutoff_hz: float = 10.0, weighted: bool = True, margin: int = -1,
          consistent: bool = False) -> "pandas.DataFrame":
    """Runs the scenario once per sample (a list of override dicts, or a DataFrame whose
    columns are keys) and returns one row per sample: sample, the overrides, every metric
    (nested ones flattened as `final_error.0`), error (None when the run succeeded).

    - client=None: locally, on `jobs` workers (default: every core), C++ threads
      (pool="threads") or worker processes (pool="processes");
    - client=a dask.distributed.Client: on that cluster; the scenario ships as text plus
      overrides, workers import rtmanip, results come back in sample order.

    A failed sample is a row with its error, and so is a sample whose worker process dies
    (the other samples of a lost Dask task or a broken process pool run again).

    The same sample gives bit-identical metrics whichever way it runs, and the same as
    `rtmanip run --set ... --json`.

    command="identify": each sample is `rtmanip identify` without a record (the scenario's
    run simulated and measured as its identify: block says, e.g. a noise study over
    identify.noise.torque_n_m and duration_s), with cutoff_hz, weighted, margin and
    consistent as Scenario.identify takes them; the metrics are identify_metrics'. Its
    pool="threads" runs the samples one after another (the identification holds the GIL)."""
    if command not in ("run", "identify"):
        raise ValueError("command: run or identify")
    keys, dicts = _sample_dicts(samples)
    integ = integrator if integrator is not None else scenario.integrator
    texts = [_texts(s) for s in dicts]
    if command == "identify":
        if not cutoff_hz >= 0.0:
            raise ValueError("cutoff_hz must be >= 0")
        options = {"cutoff_hz": float(cutoff_hz), "weighted": bool(weighted), "margin": int(margin),
                   "consistent": bool(consistent)}
        payload = ("identify", scenario.text, scenario.file, scenario.overrides, options)
    else:
        payload = (scenario.text, scenario.file, scenario.overrides, integ)
    _check_keys(scenario, keys, dicts, integ)
    bar = _Bar(len(dicts), progress)
    jobs = jobs or os.cpu_count() or 1
    if client is not None:
        rows = _dask(client, payload, texts, bar)
    elif command == "identify" and pool == "threads":
        rows = []
        for i, t in enumerate(texts):
            rows.append(identify_payload(payload, t))
            bar(i + 1, sum(1 for _, e in rows if e))
    elif pool == "threads":
        rows = _core.sweep(scenario.text, scenario.file, scenario.overrides, texts, integ, int(jobs),
                           bar if bar.enabled else None)
    elif pool == "processes":
        rows = _processes(payload, texts, int(jobs), bar)
    else:
        raise ValueError("pool: threads or processes")
    return frame(keys, dicts, rows)


def _check_keys(scenario: Scenario, keys, dicts, integrator):
    """A key the scenario does not read is bad input (ScenarioError) before any run."""
    if not dicts:
        return
    first = {}
    for d in dicts:
        for k, v in d.items():
            first.setdefault(k, v)
    try:
        _core.check(scenario.text, scenario.file, scenario.overrides + _texts(first), integrator)
    except _core.ScenarioError as e:
        if e.key in keys and "unknown key" in str(e):
            raise


def _processes(payload, texts, jobs, bar):
    """The samples on a pool of `jobs` worker processes. A worker that dies (a crash, the
    OOM killer, os._exit) breaks the pool and every sample it had not returned: those run
    again on a fresh pool of one worker, which takes them in sample order, so the next
    death is on the sample that causes it. That sample is an error row; the rest go back to
    `jobs` workers. A sample that does not kill its worker twice is not lost."""
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool
    import multiprocessing as mp
    ctx = mp.get_context("spawn")  # no fork of a process that may hold C++ threads
    rows = [None] * len(texts)
    done = failed = 0
    pending, workers = list(range(len(texts))), jobs
    while pending:
        lost, broken = [], None
        with ProcessPoolExecutor(max_workers=min(workers, len(pending)), mp_context=ctx) as ex:
            futs = {ex.submit(_one(payload), payload, texts[i]): i for i in pending}
            for f in as_completed(futs):
                i = futs[f]
                try:
                    rows[i] = f.result()
                except BrokenProcessPool as e:
                    lost.append(i)
                    broken = e
                    continue
                except Exception as e:  # noqa: BLE001 - e.g. a result that does not unpickle
                    rows[i] = ([], f"{type(e).__name__}: {e}")
                done += 1
                failed += 1 if rows[i][1] else 0
                bar(done, failed)
        lost.sort()
        if lost and workers == 1:
            i = lost.pop(0)  # the one the single worker was running when it died
            rows[i] = ([], f"worker process died running this sample ({type(broken).__name__}: {broken})")
            done += 1
            failed += 1
            bar(done, failed)
            workers = jobs
        elif lost:
            workers = 1
        pending = lost
    return rows


def run_chunk(payload, samples):
    """Consecutive samples in one Dask task (fewer, larger tasks: less scheduling per run)."""
    one = _one(payload)
    return [one(payload, s) for s in samples]


def _dask(client, payload, texts, bar):
    from distributed import as_completed, wait
    # One object (a tuple would scatter item by item), under a fresh key: scattering the
    # same content again under its hash key hangs a second sweep on the same client.
    [remote] = client.scatter([payload], broadcast=True, hash=False)
    workers = max(1, len(client.scheduler_info().get("workers", {})))
    size = max(1, -(-len(texts) // (8 * workers)))  # about 8 tasks per worker
    chunks = [texts[i:i + size] for i in range(0, len(texts), size)]
    futures = [client.submit(run_chunk, remote, c, pure=False) for c in chunks]
    if bar.enabled:
        done = 0
        for f in as_completed(futures):
            done += len(chunks[futures.index(f)])
            bar(done, 0)
    else:
        wait(futures)
    rows = []
    ok = [i for i, f in enumerate(futures) if f.status == "finished"]
    results = dict(zip(ok, client.gather([futures[i] for i in ok])))
    for i, f in enumerate(futures):
        if i in results:
            rows += results[i]
        else:
            # The task itself failed: its worker died (KilledWorker), e.g. killed by one of
            # its samples, or the worker died with another task that was queued with it
            # there. Each sample of it runs again alone, one task at a time with the
            # scenario sent along (the scattered copy may have gone with the worker): only
            # a sample whose own task fails again is an error row.
            for t in chunks[i]:
                one = client.submit(_one(payload), payload, t, pure=False)
                try:
                    rows.append(one.result())
                except Exception as e:  # noqa: BLE001 - a lost sample is a row, not a lost sweep
                    rows.append(([], f"{type(e).__name__}: {e}"))
    return rows


def frame(keys, dicts, rows):
    """The sweep's DataFrame: sample, the keys, the metrics in the order first met, error."""
    pd = _pandas()
    metric_cols: dict[str, None] = {}
    for metrics, _ in rows:
        for k, _v in metrics:
            metric_cols.setdefault(k, None)
    data = {"sample": list(range(len(dicts)))}
    for k in keys:
        data[k] = [d.get(k) for d in dicts]
    for c in metric_cols:
        data[c] = [None] * len(rows)
    for i, (metrics, _) in enumerate(rows):
        for k, v in metrics:
            data[k][i] = v
    data["error"] = [err or None for _, err in rows]
    return pd.DataFrame(data)
