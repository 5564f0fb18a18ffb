"""breakfast-cli: a household robot that learns, serves and invents breakfasts."""

__version__ = "0.1.0"
