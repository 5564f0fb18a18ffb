"""The paper's experiments as library functions (the CLI prints them)."""
