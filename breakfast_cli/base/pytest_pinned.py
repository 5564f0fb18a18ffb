"""A pytest plugin (pyproject's addopts: `-p breakfast_cli.base.pytest_pinned`): the test run starts
itself again with the numerics pinned, as the `breakfast` executable does (base/numerics.py).

pytest imports it while it reads its options, before it captures output or imports numpy, so the
test process, its xdist workers and every child share the executable's libm, and an in-process
setup agrees with one run by `breakfast` or by a pool worker to the last bit.
"""

from breakfast_cli.base.numerics import reexec_pinned

reexec_pinned()
