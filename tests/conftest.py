"""Test-session settings that must be in place before numba starts."""

import os

# Count numba runtime allocations, so tests can assert that stepping allocates nothing.
os.environ.setdefault("NUMBA_NRT_STATS", "1")
