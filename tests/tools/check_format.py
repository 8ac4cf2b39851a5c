#!/usr/bin/env python3
"""Every C++ file of the project is formatted as .clang-format says.

    tests/tools/check_format.py [REPO] [--clang-format PATH] [--fix]

exit 0: every file is formatted; 1: some are not (each printed with its first differing line and
the command that fixes it); 2: clang-format is missing or failed. --fix rewrites the files instead.

The files are those git tracks under hikz/, protocols/, rig/ and tests/ (or, outside a git
checkout, every .h/.cpp there), less GENERATED: tables written by a script, which the script
owns (rerun it instead of formatting them by hand).
"""
import argparse
import concurrent.futures
import difflib
import os
import shutil
import subprocess
import sys

ROOTS = ("hikz", "protocols", "rig", "tests")
GENERATED = {
    "rig/firmware/table_controller/recip_table.h",
    "rig/firmware/table_controller/sine_table.h",
    "tests/hikz/fixtures/chebyshev_fixtures.h",
}


def sources(repo):
    try:
        out = subprocess.run(["git", "-C", repo, "ls-files", "--", *ROOTS], check=True,
                             capture_output=True, text=True).stdout.split("\n")
    except (OSError, subprocess.CalledProcessError):
        out = []
        for root in ROOTS:
            for d, _, files in os.walk(os.path.join(repo, root)):
                out += [os.path.relpath(os.path.join(d, f), repo) for f in files]
    # A symbolic link (the firmwares' view of protocols/rig_protocol.h) is checked as its target.
    return sorted(f for f in out if f.endswith((".h", ".cpp")) and f not in GENERATED
                  and os.path.isfile(os.path.join(repo, f))
                  and not os.path.islink(os.path.join(repo, f)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("repo", nargs="?", default=os.path.join(os.path.dirname(__file__), "..", ".."))
    ap.add_argument("--clang-format", default=shutil.which("clang-format") or "clang-format")
    ap.add_argument("--fix", action="store_true")
    a = ap.parse_args()
    repo = os.path.abspath(a.repo)
    files = sources(repo)
    def run(f):
        return subprocess.run([a.clang_format, "--style=file", os.path.join(repo, f)],
                              capture_output=True, text=True, cwd=repo)

    try:
        with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as ex:
            results = list(ex.map(run, files))
    except OSError as e:
        print(f"check_format: cannot run {a.clang_format}: {e}", file=sys.stderr)
        return 2
    bad = []
    for f, p in zip(files, results):
        path = os.path.join(repo, f)
        if p.returncode != 0:
            print(f"check_format: {a.clang_format} failed on {f}: {p.stderr.strip()}", file=sys.stderr)
            return 2
        with open(path, encoding="utf-8") as src:
            text = src.read()
        if p.stdout == text:
            continue
        if a.fix:
            with open(path, "w", encoding="utf-8") as dst:
                dst.write(p.stdout)
            continue
        old, new = text.splitlines(), p.stdout.splitlines()
        line = next((i for i, (x, y) in enumerate(zip(old, new)) if x != y), min(len(old), len(new)))
        diff = list(difflib.unified_diff(old, new, lineterm="", n=0))[2:6]
        bad.append(f)
        print(f"{f}:{line + 1}: not formatted as .clang-format says")
        for d in diff:
            print(f"    {d[:120]}")
    if bad:
        print(f"{len(bad)} of {len(files)} files are not formatted; fix with: "
              f"tests/tools/check_format.py --fix (or clang-format -i FILE)")
        return 1
    print(f"check_format: {len(files)} files formatted" + (" (fixed)" if a.fix else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
