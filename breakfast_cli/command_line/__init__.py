"""The `breakfast` program: its entry, the typer app, the checks every command shares, the commands.
May import every package below it; nothing imports it (the top layer).
"""
