#!/usr/bin/env python3
"""Prints a fenced code block of a document, so that a test runs the recipe the docs show.

    docs_blocks.py FILE MARKER LANG [NTH]

The NTH (from 0) block fenced as LANG after the first line containing MARKER.
"""

import sys


def main():
    path, marker, lang = sys.argv[1:4]
    nth = int(sys.argv[4]) if len(sys.argv) > 4 else 0
    lines = open(path, encoding="utf-8").read().splitlines()
    start = next((i for i, l in enumerate(lines) if marker in l), None)
    if start is None:
        raise SystemExit(f"{path}: no line with {marker!r}")
    found = -1
    i = start
    while i < len(lines):
        if lines[i].strip() == "```" + lang:
            found += 1
            j = i + 1
            while j < len(lines) and lines[j].strip() != "```":
                j += 1
            if found == nth:
                print("\n".join(lines[i + 1 : j]))
                return
            i = j
        i += 1
    raise SystemExit(f"{path}: no {lang} block {nth} after {marker!r}")


if __name__ == "__main__":
    main()
