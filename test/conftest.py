"""Shared fixtures: one local Dask cluster for the tests that compare Dask with the pool."""
import pytest


@pytest.fixture(scope="session")
def dask_scheduler():
    """The address of a local Dask cluster (2 worker processes, 1 thread each)."""
    import distributed
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        yield cluster.scheduler_address
