#!/usr/bin/python3
"""Functions longer than a limit (default 80 lines) in the given C++ folders.

A heuristic reader, not a parser: a function is a line that ends its signature with `{` at
brace depth 0 (or 1 inside a namespace/class body), and its body runs to the matching `}`.
Lambdas and nested blocks count towards their enclosing function. Prints `file:line: name: N
lines` per offender and exits 1 if there is any."""
import re
import sys
from pathlib import Path

LIMIT = 80
SIG = re.compile(r"^\s*(?:[\w:<>,*&~\[\]\s]+?\s)?([~\w:]+)\s*\([^;]*\)\s*(?:const)?\s*(?:noexcept)?\s*(?:->\s*[\w:<>]+)?\s*(?::[^{]*)?\{\s*$")
SKIP = ("if", "for", "while", "switch", "catch", "return")


def scan(path: Path, limit: int):
    lines = path.read_text(errors="replace").splitlines()
    depth, i, out = 0, 0, []
    scopes = []  # brace depth at which a namespace/class/struct body opened
    while i < len(lines):
        line = re.sub(r"//.*", "", lines[i])
        stripped = line.strip()
        if re.match(r"^(namespace|class|struct|union|enum)\b.*\{\s*$", stripped) or re.match(r"^extern \"C\" \{", stripped):
            scopes.append(depth)
        m = SIG.match(line)
        at_top = depth == 0 or (scopes and depth == scopes[-1] + 1)
        if m and at_top and m.group(1) not in SKIP and not stripped.startswith(("namespace", "class", "struct")):
            start, d = i, 0
            while i < len(lines):
                t = re.sub(r"//.*", "", lines[i])
                t = re.sub(r'"(\\.|[^"\\])*"', '""', t)
                t = re.sub(r"'(\\.|[^'\\])'", "''", t)
                d += t.count("{") - t.count("}")
                if d <= 0 and i > start:
                    break
                if d <= 0 and "}" in t:
                    break
                i += 1
            n = i - start + 1
            if n > limit:
                out.append((start + 1, m.group(1), n))
            i += 1
            continue
        t = re.sub(r'"(\\.|[^"\\])*"', '""', line)
        depth += t.count("{") - t.count("}")
        while scopes and depth <= scopes[-1]:
            scopes.pop()
        i += 1
    return out


def main():
    args = sys.argv[1:]
    limit = LIMIT
    if args and args[0].startswith("--limit="):
        limit = int(args.pop(0).split("=", 1)[1])
    bad = 0
    for root in args or ["rt", "linux_side/pipeline"]:
        for p in sorted(Path(root).rglob("*.[ch]pp")):
            for line, name, n in scan(p, limit):
                print(f"{p}:{line}: {name}: {n} lines (limit {limit})")
                bad += 1
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
