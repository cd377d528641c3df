"""Shared fixtures and the two test tiers. The persistent compilation cache is on for the test suite
(see mjxgait.cache).

``make test`` is the fast tier (``-m "not slow"``: every module's semantics at tiny budgets, a few
minutes on 2 cores from a cold cache); ``make test-all`` runs everything (notebooks, MJX on the CPU,
subprocesses, the wheel, Ray). A test is slow when it is marked ``@pytest.mark.slow`` (a whole file:
``pytestmark = pytest.mark.slow``), the one mechanism: each slow test takes more than a few seconds on
2 cores, mostly compiling a physics rollout of its own.
"""

import os

os.environ.setdefault("XLA_FLAGS", "--xla_force_host_platform_device_count=1")

from mjxgait import cache  # noqa: E402

cache.enable()

import pytest  # noqa: E402


def _holds_too_much() -> bool:
    """True when this process maps more than 20 000 memory regions or holds more than 6 GB (Linux: the
    kernel's limit is ~65 000 maps; elsewhere always True)."""
    try:
        maps = sum(1 for _ in open("/proc/self/maps"))
        rss = int(open("/proc/self/statm").read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:
        return True
    return maps > 20_000 or rss > 6e9


@pytest.fixture(autouse=True, scope="module")
def _release_compiled_programs():
    """After a test module, drop the compiled programs left behind (``cache.release_compiled``) once the
    process holds many, so that ``make test-all`` runs in one process: without this, the executables of
    every experiment accumulated until the process crashed (a segmentation fault after ~460 slow tests on
    a 2-core, 24 GB machine). The fast tier stays under the threshold and keeps sharing compiled programs
    across modules; the persistent compilation cache on disk keeps a later recompile cheap."""
    yield
    if _holds_too_much():
        cache.release_compiled()
