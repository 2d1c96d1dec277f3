"""herd.batch on a dask.distributed cluster: shards (``herd batch --shard I/N``) submitted as tasks, the rows
merged in task order. The same rows as a local herd.batch: each trial's seed depends only on the scenario, its
sweep values and the trial index (docs/batch.md)."""
from typing import Any, Optional


def _shard(scenario, trials, sweeps, index, count, trajectory):
    from . import _batch
    header, lines, _, axes = _batch(scenario, trials, sweeps, 1, (index, count), trajectory, False)
    return header, lines, axes


def batch(scenario, trials: int, sweep=None, *, client: Any, shards: Optional[int] = None,
          trajectory: bool = False):
    """Runs the batch as `shards` tasks on `client` (a distributed.Client; default: 2 shards per worker, one
    thread each) and returns a herd.BatchResult. Map paths must resolve on the workers as they do here."""
    from . import BatchResult, _order, _sweeps
    sweeps = _sweeps(sweep)
    if shards is None:
        shards = max(1, 2 * len(client.scheduler_info().get("workers", {})))
    futures = [client.submit(_shard, scenario, trials, sweeps, i, shards, trajectory, pure=False)
               for i in range(shards)]
    parts = client.gather(futures)
    rows = [line for _, lines, _ in parts for line in lines]
    return BatchResult(parts[0][0], _order(rows, parts[0][2]), {"shards": shards})
