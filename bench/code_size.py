#!/usr/bin/env python3
"""Source files over --max-file-lines lines and functions over --max-function-lines lines (issue 25:
600 and 80), in the C++ files git tracks. Exit status 1 when any is found.

A function is a top-level brace block (namespace and class bodies are looked into) whose opening
brace follows `)`, `const`, `override`, `noexcept`, `final` or a trailing return type, and not a
control statement: free functions, member functions defined in a class, and TEST bodies. Lambdas
count as part of the function that holds them. Comments, string literals and raw strings are
removed first, so braces in them do not count. This is a scan of the text, not a parse: a macro
that opens a brace of its own can fool it.

  python3 bench/code_size.py            # from the repository's root
"""
import argparse
import re
import subprocess
import sys


def strip(text):
    """The text without comments and literals, with its line breaks kept."""
    keep_lines = lambda m: "\n" * m.group(0).count("\n")
    text = re.sub(r'R"([^(\s]*)\((.*?)\)\1"', lambda m: '""' + keep_lines(m), text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"/\*.*?\*/", keep_lines, text, flags=re.S)
    text = re.sub(r'"(\\.|[^"\\\n])*"', '""', text)
    return re.sub(r"'(\\.|[^'\\\n])*'", "''", text)


OPENS_FUNCTION = re.compile(r"(\)|\bconst|\boverride|\bnoexcept|\bfinal|->\s*[\w:<>,\s]+)\s*$")
CONTROL = re.compile(r"\b(if|for|while|switch|catch)\s*\(.*\)\s*$")


def long_functions(text, limit):
    """(first line, lines) of each function longer than `limit` lines."""
    out, stack = [], []
    for i, ch in enumerate(text):
        if ch == "{":
            before = text[max(0, i - 300):i].rstrip()
            last_line = before.split("\n")[-1]
            stack.append((i, bool(OPENS_FUNCTION.search(before)) and not CONTROL.search(last_line)))
        elif ch == "}" and stack:
            start, is_function = stack.pop()
            if is_function and not any(f for _, f in stack):
                first, last = text.count("\n", 0, start) + 1, text.count("\n", 0, i) + 1
                if last - first + 1 > limit:
                    out.append((first, last - first + 1))
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--max-file-lines", type=int, default=600)
    p.add_argument("--max-function-lines", type=int, default=80)
    a = p.parse_args()
    files = subprocess.check_output(["git", "ls-files", "*.cpp", "*.h"], text=True).split()
    found = 0
    for name in files:
        with open(name, errors="replace") as f:
            text = f.read()
        lines = text.count("\n")
        if lines > a.max_file_lines:
            print("%s: %d lines (over %d)" % (name, lines, a.max_file_lines))
            found += 1
        for first, n in long_functions(strip(text), a.max_function_lines):
            print("%s:%d: a function of %d lines (over %d)" % (name, first, n, a.max_function_lines))
            found += 1
    print("%d C++ files: %d over the limits" % (len(files), found))
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
