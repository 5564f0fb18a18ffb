"""Every word the page shows, in one table: static/strings.en.json, English filled in.

    table = load_strings()                     # English
    table = load_strings(Path("de.json"))      # a study abroad: its own words over the English
    html = fill_page(page_text, table)         # {{t:key}}, {{LANG}}, {{STRINGS}} filled in

A translation is a JSON object of the same keys (any it leaves out stay English); its "lang"
(a BCP 47 tag such as "de") becomes the page's lang attribute.  The page's script takes its
words from the same table (put in the page as a JSON block, never run as a script).  The
server's one-line errors are the CLI's own (English) messages.
"""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError

ENGLISH = Path(__file__).with_name("static") / "strings.en.json"
PLACEHOLDER = re.compile(r"\{\{t:([a-z0-9_]+)\}\}")
LANG = re.compile(r"^[A-Za-z]{2,3}(-[A-Za-z0-9]{1,8})*$")
MAX_TABLE = 256 * 1024


def english() -> dict[str, str]:
    return json.loads(ENGLISH.read_text(encoding="utf-8"))


def load_strings(path: Path | None = None, name: str = "--strings") -> dict[str, str]:
    """English, with a translation's words over it; a bad file is one line naming it and the fault."""
    table = english()
    if path is None:
        return table
    from breakfast_cli.base.errors import closest

    try:
        if Path(path).stat().st_size > MAX_TABLE:
            raise BreakfastError(f"{name} {path}: over {MAX_TABLE // 1024} KB")
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise BreakfastError(f"{name} {path}: {exc.strerror or exc}") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise BreakfastError(f"{name} {path}: not JSON ({str(exc).splitlines()[0][:80]})") from None
    if not isinstance(doc, dict):
        raise BreakfastError(f"{name} {path}: must be a JSON object of string keys and texts")
    for key, text in doc.items():
        if key not in table:
            raise BreakfastError(f"{name} {path}: unknown key '{key[:40]}'{closest(key, table)}")
        if not isinstance(text, str):
            raise BreakfastError(f"{name} {path}: the text of '{key}' must be a string")
    if not LANG.match(doc.get("lang", "en")):
        raise BreakfastError(f"{name} {path}: lang must be a language tag such as 'de' or 'pt-BR'")
    return {**table, **doc}


def fill_page(text: str, table: dict[str, str]) -> str:
    def word(m):
        return html.escape(table[m.group(1)], quote=True)

    data = json.dumps(table, ensure_ascii=False).replace("</", "<\\/")  # never ends its own <script> block
    text = PLACEHOLDER.sub(word, text)
    return text.replace("{{LANG}}", html.escape(table["lang"], quote=True)).replace("{{STRINGS}}", data)
