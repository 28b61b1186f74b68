"""One way to spread independent runs: a local process pool or a Dask cluster.

The same function runs either way (Dask workers need only `pip install .`), so the
results are the same; `on_done` sees each result as it completes (progress), and the
results come back in the order of the tasks.
"""
from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Callable, List, Optional, Sequence


def run_tasks(fn: Callable, tasks: Sequence[tuple], workers: Optional[int] = None,
              scheduler: Optional[str] = None, on_done: Callable = lambda result: None) -> List:
    """fn(*task) for every task, in parallel; results in task order."""
    out = [None] * len(tasks)
    if scheduler:
        from distributed import Client, as_completed as dask_completed
        with Client(scheduler) as client:
            futs = {client.submit(fn, *t, pure=False): j for j, t in enumerate(tasks)}
            for f in dask_completed(list(futs)):
                out[futs[f]] = f.result()
                on_done(out[futs[f]])
        return out
    with ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1) as pool:
        futs = {pool.submit(fn, *t): j for j, t in enumerate(tasks)}
        for f in as_completed(futs):
            out[futs[f]] = f.result()
            on_done(out[futs[f]])
    return out
