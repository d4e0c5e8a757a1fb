#!/usr/bin/env python3
"""Regenerate the shipped configuration file and the README's configuration table from the keys.

The key definitions (src/overt_attention/settings/keys/) are the single source: run this after
adding or changing a key; a unit test fails while the two files are out of date.
"""

from __future__ import annotations

import argparse
import sys

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, PACKAGE_ROOT, key_reference_markdown, shipped_configuration_text

README = PACKAGE_ROOT / "README.md"
START, END = "<!-- config-table:start -->", "<!-- config-table:end -->"


def readme_with_table(text: str) -> str:
    if START not in text or END not in text:
        raise ValueError(f"{README} has no {START} ... {END} section")
    head, rest = text.split(START, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{START}\n{key_reference_markdown()}\n{END}{tail}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only report whether the files are up to date")
    args = parser.parse_args(argv)
    wanted = {DEFAULT_CONFIG_PATH: shipped_configuration_text(), README: readme_with_table(README.read_text())}
    stale = [path for path, text in wanted.items() if path.read_text() != text]
    if args.check:
        for path in stale:
            print(f"out of date: {path.relative_to(PACKAGE_ROOT)} (run tools/sync_config_docs.py)")
        return 1 if stale else 0
    for path in stale:
        path.write_text(wanted[path])
        print(f"updated {path.relative_to(PACKAGE_ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
