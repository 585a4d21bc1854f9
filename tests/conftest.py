"""Fixtures shared by the test folders."""

from __future__ import annotations

from collections.abc import Iterator

import pytest


@pytest.fixture(scope="session")
def dask_scheduler() -> Iterator[str]:
    """The address of one real Dask LocalCluster for the session: two worker processes of
    one thread each, on loopback TCP (starting one takes seconds). Tests that take it are
    marked ``xdist_group("dask")`` and pytest runs with ``--dist loadgroup``
    (pyproject.toml), so they share one xdist worker and the session starts one cluster."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", protocol="tcp",
        dashboard_address=":0",  # any free port: no clash, no warning
    ) as cluster:  # fmt: skip
        yield cluster.scheduler_address


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Under ``--dist loadgroup`` the tests of a module that share a module- or class-scoped
    fixture (a recording, an evaluation, a simulation built once) run on one xdist worker,
    so the fixture is built once rather than once per worker; a test already in a group
    (``xdist_group``) keeps it."""
    for item in items:
        if item.get_closest_marker("xdist_group") is not None:
            continue
        info = getattr(item, "_fixtureinfo", None)
        defs = info.name2fixturedefs.values() if info is not None else ()
        if any(d and d[-1].scope in ("module", "class") for d in defs):
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))
