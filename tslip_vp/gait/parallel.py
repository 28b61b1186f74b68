"""One way to spread independent work: local processes or a Dask cluster.

The same function runs either way (Dask workers need only `pip install .`), so the
results are the same. `Workers` is a pool for several maps (local workers are forked
once, after the compiled kernel is loaded, so none of them loads it again); `run_tasks`
is one map of fn(*task), with `on_done` seeing each result as it completes (progress).
Results always come back in the order of the tasks.
"""
from __future__ import annotations

import multiprocessing as mp
import os
import time
from collections import deque
from concurrent.futures import ProcessPoolExecutor, as_completed
from functools import partial
from typing import Callable, List, Optional, Sequence


class Workers:
    """Where work runs: local processes (one per core unless `workers`; one worker runs
    in this process) or, given a scheduler address, a Dask cluster.

    Local workers are forked once, after the compiled kernel (and whatever modules
    `preload` names) is loaded here, so none of them loads it again; one pool serves
    every `map` of the `with` block."""

    def __init__(self, workers: Optional[int] = None, scheduler: Optional[str] = None,
                 preload: Sequence[str] = ()):
        self.scheduler = scheduler
        self.workers = workers or os.cpu_count() or 1
        self.preload = tuple(preload)
        self._pool = self._client = None

    @property
    def local(self) -> bool:
        return not self.scheduler

    def __enter__(self) -> "Workers":
        if self.scheduler:
            from distributed import Client
            self._client = Client(self.scheduler)
        elif self.workers > 1:
            import importlib
            from ..core.batch import warm_up
            warm_up()
            for name in self.preload:
                importlib.import_module(name)
            ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
            self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx)
        return self

    def __exit__(self, *exc):
        if self._pool is not None:
            self._pool.shutdown()
        if self._client is not None:
            self._client.close()

    def submit(self, fn: Callable, *args):
        """fn(*args) started now (in this process: run now); .result() waits for it. Work
        submitted before a `map` runs beside it, with no core idle between the two."""
        if self._client is not None:
            return self._client.submit(fn, *args, pure=False)
        if self._pool is not None:
            return self._pool.submit(fn, *args)
        return _Done(fn(*args))

    def map(self, fn: Callable, items: Sequence, on_done: Optional[Callable] = None, **kw) -> list:
        """[fn(item, **kw) for item in items], in parallel; on_done(result) as each one
        finishes; results in the order of items."""
        items = list(items)
        done = on_done or (lambda result: None)
        if self._client is not None:
            from distributed import as_completed as finished
            futs = self._client.map(fn, items, pure=False, **kw)
            for f in finished(futs):
                done(f.result())
            return self._client.gather(futs)
        if self._pool is None:
            out = []
            for item in items:
                out.append(fn(item, **kw))
                done(out[-1])
            return out
        futs = [self._pool.submit(fn, item, **kw) for item in items]
        for f in as_completed(futs):
            done(f.result())
        return [f.result() for f in futs]


class _Done:
    def __init__(self, value):
        self._value = value

    def result(self):
        return self._value


class Background:
    """Helper processes, forked at once: the first runs `init` (e.g. an import of
    matplotlib) while this process goes on, then forks the others (`processes` in all,
    each with what init loaded); they run fn(*args) of each `submit`, a job on the one with
    the fewest waiting. For work that needs other modules than the pool's (the figures:
    matplotlib, not the kernel), forked before this process loads those (a light fork, a
    core that is idle at start-up busy). No thread: `submit` sends on a pipe, `result`
    receives a process's results in the order of its jobs."""

    def __init__(self, init: Optional[Callable[[], None]] = None, processes: int = 1):
        ctx = mp.get_context("fork")
        pipes = [ctx.Pipe() for _ in range(max(1, processes))]
        self._conns = [ours for ours, _ in pipes]
        self._proc = ctx.Process(target=_serve_all, args=(pipes, init), daemon=True)
        self._proc.start()
        for _, theirs in pipes:
            theirs.close()
        self._waiting = [deque() for _ in pipes]

    def __enter__(self) -> "Background":
        return self

    def __exit__(self, *exc):
        self.close()

    def submit(self, fn: Callable, *args) -> "_Later":
        i = min(range(len(self._conns)), key=lambda j: len(self._waiting[j]))
        self._conns[i].send((fn, args))
        later = _Later(self, i)
        self._waiting[i].append(later)
        return later

    def _receive(self, i: int):
        ok, value = self._conns[i].recv()
        self._waiting[i].popleft()._set(ok, value)

    def close(self):
        if self._proc is None:
            return
        for conn in self._conns:
            try:
                conn.send(None)
            except OSError:        # that helper has gone (its error was received)
                pass
            conn.close()
        self._proc.join()
        self._proc = None


class _Later:
    def __init__(self, owner: Background, i: int):
        self._owner, self._i, self._done = owner, i, False

    def _set(self, ok: bool, value):
        self._ok, self._value, self._done = ok, value, True

    def result(self):
        while not self._done:
            self._owner._receive(self._i)
        if not self._ok:
            raise self._value
        return self._value


def _serve_all(pipes, init):
    """The first helper: init, then a fork per further pipe; each serves its own pipe."""
    for ours, _ in pipes:           # this process's copies of the parent's ends: closed, so
        ours.close()                # that a parent gone is an end of input here
    failed = None
    try:
        if init is not None:
            init()
    except BaseException as e:      # every job gets it
        failed = e
    mine = 0
    for k in range(1, len(pipes)):
        if os.fork() == 0:
            mine = k
            break
    for k, (_, theirs) in enumerate(pipes):
        if k != mine:
            theirs.close()
    try:
        _serve(pipes[mine][1], failed)
    finally:
        if mine:
            os._exit(0)             # a forked helper: no interpreter shutdown of the parent's


def _serve(conn, failed):
    while True:
        try:
            job = conn.recv()
        except EOFError:            # the parent has gone
            return
        if job is None:
            return
        fn, args = job
        if failed is not None:
            conn.send((False, failed))
            continue
        try:
            conn.send((True, fn(*args)))
        except BaseException as e:        # raised in the parent, by result()
            conn.send((False, e))


def progress_lines(progress: Optional[Callable[[str], None]], n: int, what: str) -> Callable:
    """An on_done that gives progress a line per finished item: '[k/n] what done (t s)'."""
    t0, k = time.time(), [0]

    def on_done(_result):
        k[0] += 1
        if progress is not None:
            progress(f"[{k[0]}/{n}] {what} done ({time.time() - t0:.1f} s)")
    return on_done


def _star(fn, task):
    return fn(*task)


def run_tasks(fn: Callable, tasks: Sequence[tuple], workers: Optional[int] = None,
              scheduler: Optional[str] = None, on_done: Callable = lambda result: None,
              pool: Optional[Workers] = None) -> List:
    """fn(*task) for every task, in parallel (on `pool`, if given); results in task order."""
    if pool is None:
        with Workers(workers, scheduler) as w:
            return run_tasks(fn, tasks, on_done=on_done, pool=w)
    return pool.map(partial(_star, fn), [tuple(t) for t in tasks], on_done)
