"""Counting words right: "1 breakfast", "2 breakfasts", "every 2nd day"."""

from __future__ import annotations

_IRREGULAR = {"day": "days", "seed": "seeds", "breakfast": "breakfasts", "view": "views", "food": "foods"}


def one_line(text: str) -> str:
    """``text`` as one printable line: control, format and line-breaking characters (a name's
    newline, an RTL override, a zero-width joiner) shown as escapes, and a byte that was not UTF-8
    (carried as a surrogate, os.fsdecode's way) as \\xNN, so an error is always one honest line."""
    import unicodedata

    def shown(ch: str) -> str:
        if 0xDC80 <= ord(ch) <= 0xDCFF:
            return f"\\x{ord(ch) - 0xDC00:02x}"
        if unicodedata.category(ch) in ("Cc", "Cf", "Cs", "Zl", "Zp"):
            return ch.encode("unicode_escape").decode("ascii")
        return ch

    return "".join(shown(c) for c in text)


def yes_no(flag) -> str:
    """The one spelling of a yes/no cell in every table and report: 'yes' or 'no' (the paper's
    "Yes" too, when its rows are shown beside ours)."""
    if isinstance(flag, str):
        flag = flag.strip().lower() in ("yes", "true", "1")
    return "yes" if flag else "no"


def plural(n: int, word: str, many: str | None = None) -> str:
    """'1 breakfast', '0 breakfasts', '2 breakfasts' (``many`` for a word that is not word + s)."""
    return f"{n} {word if n == 1 else (many or _IRREGULAR.get(word, word + 's'))}"


def ordinal(n: int) -> str:
    """1st, 2nd, 3rd, 4th, 11th, 12th, 13th, 21st ..."""
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def every(n: int, unit: str = "day") -> str:
    """'every day', 'every 2nd day', 'every 5th day'."""
    return f"every {unit}" if n == 1 else f"every {ordinal(n)} {unit}"
