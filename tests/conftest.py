"""Shared fixtures. The persistent compilation cache is on for the test suite (see mjxgait.cache)."""

import os

os.environ.setdefault("XLA_FLAGS", "--xla_force_host_platform_device_count=1")

from mjxgait import cache  # noqa: E402

cache.enable()
