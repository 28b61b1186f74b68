"""The same sweep on a local Dask cluster gives the same table as the process pool."""
from tslip_vp.gait.cases import case_by_name
from tslip_vp.gait.sweep import row_of, run_all

CASES = ["sd_vp_b_5ms_20cm", "sd_vp_a_3ms_10cm", "dh_vp_b_5ms_10cm"]


def _rows(**kw):
    runs = run_all(CASES, progress=lambda m: None, **kw)
    return [row_of(case_by_name(r["case"]), r) for r in runs]


def test_dask_local_cluster_gives_the_process_pool_table(dask_scheduler):
    pool = _rows(workers=2)
    on_dask = _rows(scheduler=dask_scheduler)
    assert [r["case"] for r in pool] == CASES
    assert on_dask == pool
    assert all(r["recovered"] for r in pool)
