"""Small rooms: no module under src/ over 500 lines, no function over 60.

Exceptions would be listed with their reasons, and the list may only shrink: an entry that is no
longer over the limit fails the test until it is removed. There are none.
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src" / "overt_attention"
MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 60

#: (path relative to the package, function name): why it is allowed for now.
KNOWN_LONG_FUNCTIONS: dict = {}


def _python_files():
    return sorted(p for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)


def long_functions(path: Path, limit: int):
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            length = node.end_lineno - node.lineno + 1
            if length > limit:
                yield node.name, length


def test_no_module_over_500_lines():
    files = _python_files()
    assert len(files) >= 40
    over = {str(p.relative_to(SRC)): n for p in files if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_MODULE_LINES}
    assert not over, over


def test_no_function_over_60_lines():
    found = {}
    for path in _python_files():
        for name, length in long_functions(path, MAX_FUNCTION_LINES):
            found[(str(path.relative_to(SRC)), name)] = length
    unexpected = {key: n for key, n in found.items() if key not in KNOWN_LONG_FUNCTIONS}
    assert not unexpected, unexpected
    fixed = [key for key in KNOWN_LONG_FUNCTIONS if key not in found]
    assert not fixed, f"no longer over the limit, remove from KNOWN_LONG_FUNCTIONS: {fixed}"


def test_the_function_scan_measures_lines(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("def short():\n    return 1\n\n\ndef long():\n" + "    x = 1\n" * 61)
    assert list(long_functions(path, 60)) == [("long", 62)]
