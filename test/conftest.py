"""Shared: a per-test timeout for the tests that run nodes over DDS (pytest-timeout), the
kernel compiled before the first of them, and a local Dask cluster for the tests that
compare Dask with the process pool; and the suite's Fast DDS profile for this process.
"""
import pytest

from tslip_vp.ros.common import use_dds_profile

# Every participant of this process (a test's publishers, fake plants and controllers) and
# of the processes it starts gets the settings the product ships (ros/fastdds_profile.xml:
# 2 s lease announced every 0.5 s, 100 ms heartbeat), whichever test runs first: Fast DDS
# reads the profiles once per process, at its first participant, so a variable set later,
# or only while one harness's Context initialises, depended on the order of the tests
use_dds_profile()

# A DDS test that waits for something that never comes fails after this long instead of
# holding CI (every other test: pytest.ini's timeout). Its own waits have shorter deadlines.
DDS_TEST_TIMEOUT = 300
HARNESSES = {"ros_harness", "record_harness"}


def uses_dds(module) -> bool:
    """The module runs nodes or publishers: it uses one of the DDS harnesses."""
    for v in vars(module).values():
        if getattr(v, "__name__", None) in HARNESSES or getattr(v, "__module__", None) in HARNESSES:
            return True
    return False


@pytest.fixture(scope="session")
def compiled_kernel():
    """numba's cache filled in this process before the first test that starts nodes: a node
    that compiles the kernel at its start takes minutes on a busy machine (after a change
    of the kernel's sources that ./setup has not compiled yet) while the test's and its
    peers' deadlines run (ros/launch.py compile_kernel). From the cache: a few seconds."""
    from tslip_vp.ros.launch import compile_kernel
    compile_kernel()


@pytest.fixture(autouse=True)
def _kernel_before_nodes(request):
    if uses_dds(request.module):
        request.getfixturevalue("compiled_kernel")


def pytest_collection_modifyitems(items):
    for item in items:
        if item.get_closest_marker("timeout") is None and uses_dds(item.module):
            item.add_marker(pytest.mark.timeout(DDS_TEST_TIMEOUT))
    # the tests on Dask last: they share one cluster, and nothing runs beside its event loop
    items[:] = ([i for i in items if "dask_scheduler" not in i.fixturenames]
                + [i for i in items if "dask_scheduler" in i.fixturenames])


@pytest.fixture(scope="session")
def dask_scheduler():
    """The address of a local Dask cluster (2 worker processes, 1 thread each), shared by
    the tests on Dask, which run last (above): its scheduler's event loop runs in this
    process, and no other test may run beside it (test_core_physics measures this
    process's allocations). One cluster, not one per module: 4-6 s each to start and stop."""
    import distributed
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        yield cluster.scheduler_address
