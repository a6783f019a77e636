#!/usr/bin/env python3
"""Lists the C++ functions longer than N lines (default 120) in the files git tracks.

    tools/dev/long_functions.py [--min N] [--all] [PATH...]     (from the repository root)

Method: a brace-matching scan, not a compiler. Each .cpp/.hpp/.h/.cc file is first
blanked of comments, string and character literals (raw strings too) and preprocessor
lines, keeping line breaks, so braces in them do not count. Then every `{` met at
declaration scope (the file, or inside namespace / class / struct / union / enum /
extern "C" blocks) opens one of: a namespace or class-like block (its head names the
keyword), a function body (its head since the previous `;`, `{` or `}` holds a
parenthesis: functions, constructors with their member-initialiser lists, operators,
lambdas assigned at namespace scope), or an initialiser (anything else, skipped whole).
A function's length is the number of lines from the line of its name to the line of its
closing brace, both included; lambdas and local classes inside a body count as part of
it. Output: one line per function, longest first, "LINES  FILE:LINE  NAME", and a total.
"""
import argparse
import re
import subprocess
import sys

EXTS = (".cpp", ".hpp", ".h", ".cc", ".cxx", ".hh")


def blank(text):
    """Comments, literals and preprocessor lines replaced by spaces (newlines kept)."""
    out = []
    i, n = 0, len(text)
    at_line_start = True
    while i < n:
        c = text[i]
        if at_line_start:
            j = i
            while j < n and text[j] in " \t":
                j += 1
            if j < n and text[j] == "#":  # a directive, with its continuation lines
                k = j
                while k < n:
                    if text[k] == "\n" and text[k - 1] != "\\":
                        break
                    k += 1
                out.append(re.sub(r"[^\n]", " ", text[i:k]))
                i = k
                continue
        at_line_start = False
        if c == "\n":
            at_line_start = True
            out.append(c)
            i += 1
        elif text.startswith("//", i):
            k = text.find("\n", i)
            k = n if k < 0 else k
            out.append(" " * (k - i))
            i = k
        elif text.startswith("/*", i):
            k = text.find("*/", i + 2)
            k = n if k < 0 else k + 2
            out.append(re.sub(r"[^\n]", " ", text[i:k]))
            i = k
        elif c == "R" and text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = text.find(")" + m.group(1) + '"', i)
            k = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:k]))
            i = k
        elif c == '"' or (c == "'" and not (i > 0 and text[i - 1].isalnum())):  # not a digit separator 1'000
            k = i + 1
            while k < n and text[k] != c:
                k += 2 if text[k] == "\\" else 1
            k = min(k + 1, n)
            out.append(re.sub(r"[^\n]", " ", text[i:k]))
            i = k
        else:
            out.append(c)
            i += 1
    return "".join(out)


CLASS_HEAD = re.compile(r"\b(namespace|class|struct|union|enum)\b")
EXTERN_C = re.compile(r'\bextern\s*$')


def function_name(head):
    """The name before the parameter list of a function head (best effort)."""
    depth = 0
    for k, ch in enumerate(head):
        if ch == "(":
            if depth == 0:
                m = re.search(r"((?:[A-Za-z_~][\w]*::)*(?:operator\s*\S+?|~?[A-Za-z_]\w*))\s*(?:<[^()]*>)?\s*$", head[:k])
                if m:
                    return re.sub(r"\s+", "", m.group(1))
            depth += 1
        elif ch == ")":
            depth -= 1
    return "?"


def scan(path, text):
    """(length, line, name) of every function body at declaration scope in `text`."""
    code = blank(text)
    found = []
    line_of = [0] * (len(code) + 1)
    ln = 1
    for k, ch in enumerate(code):
        line_of[k] = ln
        if ch == "\n":
            ln += 1
    line_of[len(code)] = ln

    def skip_block(k):
        """Index just past the brace matching the one at k."""
        depth = 0
        while k < len(code):
            if code[k] == "{":
                depth += 1
            elif code[k] == "}":
                depth -= 1
                if depth == 0:
                    return k + 1
            k += 1
        return k

    def walk(start, end):
        head_start = start
        k = start
        while k < end:
            ch = code[k]
            if ch in ";}":
                head_start = k + 1
            elif ch == "{":
                head = code[head_start:k]
                stripped = head.strip()
                if CLASS_HEAD.search(stripped) and "(" not in stripped.split("=")[0] or EXTERN_C.search(stripped) \
                        or re.search(r'\bextern\s*$', code[max(0, head_start - 20):k]):
                    close = skip_block(k)
                    walk(k + 1, close - 1)
                    k = close
                    head_start = k
                    continue
                if "(" in stripped and "=" not in stripped.split("(")[0].replace("==", "").replace("operator=", ""):
                    # A body; member-initialiser braces (a_{1}) come before it: the body is
                    # the brace after which the head no longer continues with ',' or '{'.
                    body = k
                    while True:
                        close = skip_block(body)
                        rest = code[close:end].lstrip()
                        before = code[head_start:body].rstrip()
                        if re.search(r"[\w>\]]$", before) and re.search(r"\)\s*(?:const|noexcept|override|final|mutable|\s)*:(?!:)", before) \
                                and rest[:1] in (",", "{"):
                            body = code.index("{", close) if rest[:1] == "{" else code.index("{", close)
                            continue
                        break
                    first = head_start + (len(head) - len(head.lstrip()))
                    # The head begins on the first non-blank line of its text.
                    found.append((line_of[close - 1] - line_of[first] + 1, line_of[first], function_name(code[head_start:body])))
                    k = close
                    head_start = k
                    continue
                if "(" in stripped and re.search(r"\]\s*\([^)]*\)[^;]*$", stripped):  # a lambda at namespace scope
                    close = skip_block(k)
                    found.append((line_of[close - 1] - line_of[head_start] + 1, line_of[head_start], "lambda"))
                    k = close
                    head_start = k
                    continue
                k = skip_block(k)  # an initialiser: skipped whole
                continue
            k += 1

    walk(0, len(code))
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--min", type=int, default=120, help="list functions longer than this many lines")
    ap.add_argument("--all", action="store_true", help="every function, not only the long ones")
    ap.add_argument("paths", nargs="*", help="restrict to these folders or files")
    a = ap.parse_args()
    files = subprocess.run(["git", "ls-files", *a.paths], capture_output=True, text=True, check=True).stdout.split()
    rows = []
    for f in files:
        if not f.endswith(EXTS):
            continue
        with open(f, encoding="utf-8", errors="replace") as fh:
            for length, line, name in scan(f, fh.read()):
                if a.all or length > a.min:
                    rows.append((length, f, line, name))
    rows.sort(key=lambda r: (-r[0], r[1], r[2]))
    for length, f, line, name in rows:
        print("%5d  %s:%d  %s" % (length, f, line, name))
    print("%d functions%s" % (len(rows), "" if a.all else " over %d lines" % a.min))


if __name__ == "__main__":
    sys.exit(main())
