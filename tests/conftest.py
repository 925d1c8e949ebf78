import os

import matplotlib

matplotlib.use("Agg")
from hypothesis import HealthCheck, settings

# No deadlines: the first call of a numba function compiles it, and CI machines are shared and noisy.
settings.register_profile(
    "default", deadline=None, suppress_health_check=[HealthCheck.too_slow], max_examples=100
)
settings.register_profile("ci", parent=settings.get_profile("default"), derandomize=True)
settings.load_profile("ci" if os.environ.get("CI") else "default")
