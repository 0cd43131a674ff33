"""Shared pytest configuration: hypothesis profiles and numba threads.

``CI=true`` selects the deterministic ``ci`` profile (derandomized, no
database, bounded examples); locally the ``dev`` profile explores more.

The compiled loops run on one numba thread in the test process: on a 2-core
machine shared with other work, every loop handed to threads can wait a scheduler
time slice for a
descheduled worker (measured: a 36-particle rate evaluation took 0.25 s with
two threads and 0.4 ms with one). The serial/parallel identity tests set two
threads explicitly (``tests/sph/test_parallel.py``).
"""

import os

import numba
import pytest
from hypothesis import HealthCheck, settings

from tests.threads import numba_threads

# Not through NUMBA_NUM_THREADS: numba re-reads its configuration when it
# compiles and refuses a changed thread count once threads are running.
numba.set_num_threads(1)

settings.register_profile(
    "ci",
    derandomize=True,
    database=None,
    max_examples=25,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "dev",
    max_examples=50,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(
    os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev")
)


@pytest.fixture
def one_numba_thread():
    """Run the test with one numba thread, restoring the previous count.

    The session already runs on one thread; a test that changes the count
    (``tests/sph/test_parallel.py``) restores it, and this fixture makes a
    test's serial assumption explicit. On a loaded 2-core machine every
    loop handed to 2 threads waits for a descheduled worker (measured:
    ~0.25 s per ``rates()`` call for 36 particles, against 0.4 ms serially).
    """
    with numba_threads(1):
        yield
