"""herd.batch on a dask.distributed cluster: shards (``herd batch --shard I/N``) submitted as tasks, the rows
merged in task order. The same rows as a local herd.batch: each trial's seed depends only on the scenario, its
sweep values and the trial index (docs/batch.md)."""
from typing import Any, Optional, Tuple


def _shard(scenario, trials, sweeps, index, count, trajectory, jobs=1):
    from . import _batch
    header, lines, _, axes = _batch(scenario, trials, sweeps, jobs, (index, count), trajectory, False)
    return header, lines, axes


def batch(scenario, trials: int, sweep=None, *, client: Any, shards: Optional[int] = None,
          trajectory: bool = False, jobs: int = 1, shard: Tuple[int, int] = (0, 1)):
    """Runs the batch as `shards` tasks on `client` (a distributed.Client; default: 2 shards per worker) of
    `jobs` threads each (default 1; 0: one per hardware thread of the worker) and returns a herd.BatchResult.
    `shard=(I, N)` keeps shard I of N of the batch (`herd batch --shard I/N`; the dask shards split it: dask
    shard k runs the tasks t with t mod (N shards) = I + N k). Map paths must resolve on the workers as here."""
    from . import BatchResult, InputError, _order, _sweeps
    from ._herd import _check_jobs_shard
    index, count = _check_jobs_shard(int(jobs), tuple(int(x) for x in shard))
    sweeps = _sweeps(sweep)
    if shards is None:
        shards = max(1, 2 * len(client.scheduler_info().get("workers", {})))
    if int(shards) < 1:
        err = InputError(f"key 'shards': must be >= 1, got {shards}")
        err.key, err.rule = "shards", f"must be >= 1, got {shards}"
        raise err
    shards = int(shards)
    futures = [client.submit(_shard, scenario, trials, sweeps, index + count * k, count * shards, trajectory, jobs,
                             pure=False)
               for k in range(shards)]
    parts = client.gather(futures)
    rows = [line for _, lines, _ in parts for line in lines]
    return BatchResult(parts[0][0], _order(rows, parts[0][2]), {"shards": shards, "shard": (index, count),
                                                                "jobs": jobs})
