#!/usr/bin/env python3
"""Lists the longest functions of the tree's C++ sources (tests left out), longest first.

A function is a definition whose body opens at the end of its signature's last line and closes
with a brace at the signature's indentation, as clang-format (.clang-format) writes them; its
length counts the signature's lines and the body's. A reading of the layout, not a parser: a
lambda at file scope counts as a function, a nested class's members as their own functions.
"""
import argparse
import re
import subprocess
import sys

SIGNATURE_END = re.compile(r"\)[^;{}()]*\{\s*$")  # ") {", ") const {", ") : member(x) {" end a signature
NOT_A_FUNCTION = re.compile(r"^(namespace|struct|class|enum|union|extern|if|for|while|switch|else|do|return|case)\b|^[}#]|^//")


def functions(path):
    lines = open(path, encoding="utf-8").read().split("\n")
    i = 0
    while i < len(lines):
        if SIGNATURE_END.search(lines[i]):
            start = i
            while start > 0 and lines[start - 1].strip() and not lines[start - 1].rstrip().endswith((";", "{", "}", ":")) \
                    and not lines[start - 1].strip().startswith("//"):
                start -= 1
            indent = lines[start][:len(lines[start]) - len(lines[start].lstrip())]
            if len(indent) > 4 or NOT_A_FUNCTION.match(lines[start].strip()) or "(" not in " ".join(lines[start:i + 1]):
                i += 1
                continue
            end = i + 1
            while end < len(lines) and lines[end] != indent + "}" and not lines[end].startswith(indent + "};"):
                end += 1
            if end < len(lines):
                name = re.sub(r"\s+", " ", " ".join(x.strip() for x in lines[start:i + 1]))
                yield end - start + 1, start + 1, name
                i = end
        i += 1


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--top", type=int, default=15, help="how many of the longest to list (default 15)")
    parser.add_argument("--root", default=".", help="the source tree (a git work tree; default .)")
    args = parser.parse_args()
    try:
        files = subprocess.check_output(["git", "ls-files", "*.cpp", "*.hpp"], cwd=args.root, text=True).split()
    except (OSError, subprocess.CalledProcessError) as e:
        sys.exit(f"function_lengths: {args.root} is not a git work tree: {e}")
    found = []
    for f in files:
        if f.startswith("tests/"):
            continue
        for length, line, name in functions(f"{args.root}/{f}"):
            found.append((length, f"{f}:{line}", name[:100]))
    found.sort(key=lambda x: -x[0])
    over = {n: sum(1 for x in found if x[0] > n) for n in (40, 80, 150)}
    print(f"{len(found)} functions; over 40 lines: {over[40]}, over 80: {over[80]}, over 150: {over[150]}")
    for length, where, name in found[:args.top]:
        print(f"{length:5d}  {where}  {name}")


if __name__ == "__main__":
    main()
