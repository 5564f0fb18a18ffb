"""Shell completion of values: taught breakfast names from the store, and the fixed choices.

Typer calls these while the shell completes a word (``_BREAKFAST_COMPLETE=complete_bash``
and friends; `breakfast --install-completion` sets that up).  They only read, never write,
and a store that cannot be read completes to nothing rather than printing an error into the
user's command line.
"""

from __future__ import annotations

from pathlib import Path

EXPORT_FORMATS = ("yolo", "coco")  # synthetic/export.py's FORMATS (a test holds them equal; it loads numpy)


def _matching(values, incomplete: str) -> list[str]:
    return [v for v in values if v.startswith(incomplete)]


def breakfast_names(ctx, incomplete: str) -> list[str]:
    """The breakfasts taught in the store the command line names (--home, else $BREAKFAST_HOME,
    else the platform's), under its --catalog if one is given."""
    from breakfast_cli.sessions.app_state import AppState

    root = ctx.find_root().params
    try:
        path = lambda key: Path(root[key]) if root.get(key) else None  # noqa: E731
        state = AppState(path("home"), path("catalog"), path("scene"))
        if not state.store.path("memory.yaml").is_file():
            return []
        return _matching([b.name for b in state.memory()], incomplete)
    except Exception:  # noqa: BLE001  (a broken store completes to nothing; the command itself says why)
        return []


def choices(values):
    """A completer of fixed values (--robot, --format): those that start with what is typed."""
    values = tuple(values)

    def complete(incomplete: str) -> list[str]:
        return _matching(values, incomplete)

    return complete


def households(incomplete: str) -> list[str]:
    """--household: the shipped households (tidy, cluttered)."""
    from breakfast_cli.house.resources import HOUSEHOLDS

    return _matching(HOUSEHOLDS, incomplete)


def bash_request_is_malformed(environ, complete_var: str) -> bool:
    """A bash completion request whose COMP_CWORD is not a word index (``abc``, ``''``, ``1.5``) or
    that lacks COMP_WORDS: completed to nothing (typer would raise ValueError on int())."""
    instruction = environ.get(complete_var, "")
    if not instruction.startswith("complete_bash"):
        return False
    cword = environ.get("COMP_CWORD", "")
    return "COMP_WORDS" not in environ or not (cword.isascii() and cword.isdigit())
