#!/usr/bin/env python3
"""Lists the functions of the tree longer than 60 lines whose comment does not say why.

The conventions (docs/CONVENTIONS.md) cap a function at 60 lines; a longer one
carries, in the comment block right above it, a sentence starting "Long
because" that says why. A function here is a definition that starts at column
0 (salsa does not indent namespaces) and whose body closes with a "}" at
column 0; its length counts the lines from its first line to the closing brace.
Member functions defined inside a class body and lambdas are not checked.

usage: long_functions.py [--limit N] [ROOT]   exit 1 when a function is listed
"""
import pathlib
import re
import sys

LIMIT = 60
FOLDERS = ("src", "include", "benchmarks", "examples")
START = re.compile(r"^[A-Za-z_][\w:<>,\s\*&~\[\]\"]*\([^;]*$")  # a signature line at column 0
SKIP = re.compile(r"^(namespace|struct|class|enum|union|extern|template\s*<[^>]*>\s*(struct|class)|#|//|using|typedef)")


def functions(lines):
    """Yields (name_line_index, end_index) of every column-0 function definition."""
    i = 0
    while i < len(lines):
        line = lines[i]
        if START.match(line) and not SKIP.match(line):
            j = i
            # the signature ends at "{" (a body follows), ";" (a declaration) or "}" (a one-line body)
            while j < len(lines) and lines[j].rstrip()[-1:] not in (";", "{", "}"):
                j += 1
            if j < len(lines) and lines[j].rstrip().endswith("{"):
                k = j + 1
                while k < len(lines) and not lines[k].startswith("}"):
                    k += 1
                yield i, k
                i = k + 1
                continue
        i += 1


def comment_above(lines, i):
    """The comment block right above line i (template lines skipped)."""
    j = i - 1
    while j >= 0 and lines[j].startswith("template"):
        j -= 1
    block = []
    while j >= 0 and lines[j].lstrip().startswith("//"):
        block.append(lines[j])
        j -= 1
    return " ".join(reversed(block))


def main(argv):
    limit = LIMIT
    args = list(argv)
    if args[:1] == ["--limit"]:
        limit = int(args[1])
        args = args[2:]
    root = pathlib.Path(args[0] if args else pathlib.Path(__file__).resolve().parent.parent)
    bad = []
    for folder in FOLDERS:
        for path in sorted((root / folder).rglob("*.[ch]pp")):
            lines = path.read_text(encoding="utf-8").split("\n")
            for start, end in functions(lines):
                length = end - start + 1
                if length > limit and "Long because" not in comment_above(lines, start):
                    bad.append(f"{path.relative_to(root)}:{start + 1}: {length} lines: {lines[start].strip()[:80]}")
    for b in bad:
        print(b)
    if bad:
        print(f"long_functions: {len(bad)} functions over {limit} lines without a 'Long because' comment")
        return 1
    print(f"long_functions: no function over {limit} lines without a 'Long because' comment")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
