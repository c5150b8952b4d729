#!/usr/bin/python3
"""Functions longer than a limit (default 80 lines) in the given C++ folders.

A heuristic reader, not a parser: comments, strings and character literals are blanked, then
every `{` at file scope or directly inside a namespace/class/struct body is looked at. When the
text before it (back to the previous `;`, `{` or `}`, over as many lines as the signature takes)
has a parameter list and is not a namespace/class/struct/enum/union head or an initialiser, it
opens a function whose body runs to the matching `}`. Lambdas and nested blocks count towards
their enclosing function. Prints `file:line: name: N lines` per offender and exits 1 if any.
Default folders: the whole source tree (rt, shared, linux_side, tools)."""
import re
import sys
from pathlib import Path

LIMIT = 80
DEFAULT_ROOTS = ["rt", "shared", "linux_side", "tools"]
SCOPE_HEAD = re.compile(r"^(?:template\s*<.*>\s*)?(namespace|class|struct|union|enum|extern\s+\"C\")\b")
NAME = re.compile(r"([~\w:]+(?:<[^()]*>)?|operator\s*[^\s(]+)\s*\($")
KEYWORDS = {"if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "alignof", "static_assert"}


def blank(text: str) -> str:
    """Comments, strings, char literals and preprocessor lines blanked (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i)); i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif c == 'R' and text.startswith('R"', i):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            end = text.find(")" + (m.group(1) if m else "") + '"', i)
            j = n if end < 0 else end + len(m.group(1) if m else "") + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif c == "'" and i > 0 and text[i - 1].isalnum():  # a digit separator: 1'000
            out.append(c); i += 1
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (min(j, n) - i - 1) + (c if j < n else "")); i = j + 1
        else:
            out.append(c); i += 1
    lines, cont = "".join(out).split("\n"), False
    for k, line in enumerate(lines):  # preprocessor lines (and their continuations) too
        if cont or line.lstrip().startswith("#"):
            cont = line.rstrip().endswith("\\")
            lines[k] = ""
    return "\n".join(lines)


def function_name(head: str):
    """The function's name if `head` (the text before a top-level `{`) is a function signature."""
    h = " ".join(head.split())
    if not h or SCOPE_HEAD.match(h) or h.startswith(("#", "=")):
        return None
    depth, cut = 0, -1
    for k, ch in enumerate(h):  # the first top-level parameter list
        if ch == "(":
            if depth == 0 and cut < 0:
                cut = k
            depth += 1
        elif ch == ")":
            depth -= 1
    if cut < 0:
        return None
    before = h[:cut + 1]
    if "=" in re.sub(r"operator\s*\S+", "", before):  # `T x = f(...) {` is not a function
        return None
    m = NAME.search(before)
    if not m or m.group(1) in KEYWORDS:
        return None
    return m.group(1)


def scan(path: Path, limit: int):
    text = blank(path.read_text(errors="replace"))
    out, depth, scopes, last = [], 0, [], 0  # last: index after the previous ; { or }
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        if ch == ";":
            last = i + 1
        elif ch == "}":
            depth -= 1
            while scopes and depth <= scopes[-1]:
                scopes.pop()
            last = i + 1
        elif ch == "{":
            head = text[last:i]
            at_top = depth == 0 or (scopes and depth == scopes[-1] + 1)
            if at_top and SCOPE_HEAD.match(" ".join(head.split())):
                scopes.append(depth)
            elif at_top and (name := function_name(head)):
                start = last + (len(head) - len(head.lstrip()))
                d, j = 0, i
                while j < n:
                    d += (text[j] == "{") - (text[j] == "}")
                    if d == 0:
                        break
                    j += 1
                first, end = text.count("\n", 0, start) + 1, text.count("\n", 0, j) + 1
                if end - first + 1 > limit:
                    out.append((first, name, end - first + 1))
                i, last = j + 1, j + 1
                continue
            depth += 1
            last = i + 1
        i += 1
    return out


def main():
    args = sys.argv[1:]
    limit = LIMIT
    if args and args[0].startswith("--limit="):
        limit = int(args.pop(0).split("=", 1)[1])
    bad = 0
    for root in args or DEFAULT_ROOTS:
        for p in sorted(Path(root).rglob("*.[ch]pp")):
            for line, name, n in scan(p, limit):
                print(f"{p}:{line}: {name}: {n} lines (limit {limit})")
                bad += 1
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
