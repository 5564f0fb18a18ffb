"""breakfast-cli: a household robot that learns, serves and invents breakfasts."""

from breakfast_cli.base import numerics as _numerics

_numerics.pin()  # before anything of the package imports numpy: the same figures on every x86-64 CPU

__version__ = "0.1.0"
