"""Shared fixtures: a local Dask cluster for the tests that compare Dask with the pool."""
import pytest


@pytest.fixture(scope="module")
def dask_scheduler():
    """The address of a local Dask cluster (2 worker processes, 1 thread each), for one
    module: its scheduler's event loop runs in this process, and must not outlive the
    module (test_core_physics measures this process's allocations)."""
    import distributed
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        yield cluster.scheduler_address
