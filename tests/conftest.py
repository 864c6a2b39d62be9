"""Shared test configuration.

nbval compares only the cells marked ``# NBVAL_CHECK_OUTPUT`` (``--nbval-lax``); stderr, HTML and
images are never compared (warnings and figure bytes differ between machines).
"""


def pytest_collectstart(collector):
    if collector.fspath and collector.fspath.ext == ".ipynb":
        collector.skip_compare += ("text/html", "application/javascript", "stderr", "image/png",
                                   "image/svg+xml")
