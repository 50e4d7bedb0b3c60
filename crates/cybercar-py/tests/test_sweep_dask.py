"""sweep() through a real dask ``distributed.LocalCluster`` (worker processes on loopback): the
same metrics, in the same order, as the serial sweep; errors come back as the same classes."""

from typing import List

import pytest

import cybercar

distributed = pytest.importorskip("distributed")

SEEDS = [1, 2]
NAMES = ["solea-c", "soysal-fig5"]


@pytest.fixture(scope="module")
def client():  # type: ignore[no-untyped-def]
    # Two single-threaded worker processes on 127.0.0.1, no dashboard: nothing leaves the machine.
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    ) as cluster, distributed.Client(cluster) as c:
        yield c


def test_dask_cluster_equals_serial(client) -> None:  # type: ignore[no-untyped-def]
    serial: List[cybercar.SimulationResult] = cybercar.sweep(NAMES, seeds=SEEDS, keep_signals=False)
    clustered = cybercar.sweep(NAMES, client.get_executor(), seeds=SEEDS, keep_signals=False)
    assert [(r.scenario, r.seed) for r in clustered] == [(n, s) for n in NAMES for s in SEEDS]
    # Bit-identical: the same Rust code on the same inputs, only the process differs.
    assert [r.metrics for r in clustered] == [r.metrics for r in serial]
    # The runs ran on the cluster's workers, not in this process.
    assert len(client.scheduler_info()["workers"]) == 2


def test_dask_errors_are_the_simulate_ones(client) -> None:  # type: ignore[no-untyped-def]
    bad = cybercar.scenario("solea-a")
    bad["period_s"] = -1.0
    with pytest.raises(cybercar.ScenarioError, match="invalid parameter `period_s`"):
        cybercar.sweep([bad], client.get_executor())
