"""The paper's experiments as library functions (the CLI prints them).
May import orchestration, sessions and everything below; never gui or command_line.
"""
