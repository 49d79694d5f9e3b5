#!/usr/bin/env python3
"""Runs the sessions the documentation shows and compares what they print with what it says.

Every ```console block of README.md and docs/*.md is a session: `$ COMMAND` lines, each
followed by what it prints. The conventions (docs/testing.md, "Documented sessions"):

- each file's blocks run in order in one temporary directory that holds a copy of examples/,
  so that `examples/...` resolves, files a session writes stay out of the repository, and a
  file one block writes (a checkpoint) is there for a later block of the same document;
- `rewardc` and `rewardc_experiments` are the built programs (first on PATH), and `$E` is
  the experiments' program, as docs/experiments.md defines it;
- a command runs under `bash -c`, standard output and standard error in one stream, as a
  terminal shows them; `echo $?` sees the previous command's exit status;
- a command ending in a here-document (`<<'EOF'`) takes the lines up to its terminator;
- `$ cat FILE` of a file the directory does not have shows a file the reader is to write:
  its lines are written to FILE, not compared;
- an output line `...` (indentation aside) stands for any number of lines, none included;
- trailing spaces are ignored, and nothing else is (a block indented inside a list item is
  read without its fence's indentation);
- a block opened with ```console no-run is not run (a run too long, or interrupted by hand).

Standard library only: it runs under /usr/bin/python3 with nothing installed.
"""

import argparse
import difflib
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

FENCE = re.compile(r"^(\s*)```(\S*)\s*(.*)$")
HEREDOC = re.compile(r"<<-?\s*(['\"]?)(\w+)\1")
ISSUE_REFERENCE = re.compile(r"[Ii]ssues? ?#?[0-9]+")
COMMAND_TIMEOUT = 120


class Command:
    def __init__(self, line, text, expected):
        self.line = line  # 1-based line of the `$` in the document
        self.text = text
        self.expected = expected


class Block:
    def __init__(self, line, run, commands):
        self.line = line
        self.run = run
        self.commands = commands


def parse_blocks(path):
    """The ```console blocks of one Markdown file."""
    lines = open(path, encoding="utf-8").read().split("\n")
    blocks = []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m or m.group(2) == "":
            i += 1
            continue
        start, indent, language, options = i, m.group(1), m.group(2), m.group(3).split()
        i += 1
        body = []
        while i < len(lines) and not re.match(r"^\s*```\s*$", lines[i]):
            # A block inside a list item is indented with it; its lines are read without that.
            line = lines[i]
            body.append((i + 1, line[len(indent):] if line.startswith(indent) else line))
            i += 1
        if i == len(lines):
            raise SystemExit(f"{path}:{start + 1}: a code block that is never closed")
        i += 1
        if language != "console":
            continue
        unknown = [o for o in options if o != "no-run"]
        if unknown:
            raise SystemExit(f"{path}:{start + 1}: unknown console block option {unknown[0]!r}")
        blocks.append(Block(start + 1, "no-run" not in options, parse_session(path, body)))
    return blocks


def parse_session(path, body):
    commands = []
    j = 0
    while j < len(body):
        number, text = body[j]
        if not text.startswith("$ "):
            raise SystemExit(f"{path}:{number}: output before the first '$ ' command: {text!r}")
        command = text[2:]
        j += 1
        heredoc = HEREDOC.search(command)
        if heredoc:
            terminator = heredoc.group(2)
            while j < len(body) and body[j][1] != terminator:
                command += "\n" + body[j][1]
                j += 1
            if j == len(body):
                raise SystemExit(f"{path}:{number}: here-document without its {terminator}")
            command += "\n" + terminator
            j += 1
        expected = []
        while j < len(body) and not body[j][1].startswith("$ "):
            expected.append(body[j][1])
            j += 1
        commands.append(Command(number, command, expected))
    return commands


def matches(expected, actual):
    """Whether the documented lines match the printed ones, '...' matching any run of lines."""
    expected = [e.rstrip() for e in expected]
    actual = [a.rstrip() for a in actual]
    # reachable[k]: the first k actual lines are matched by the expected lines so far.
    reachable = [True] + [False] * len(actual)
    for e in expected:
        if e.strip() == "...":
            for k in range(1, len(actual) + 1):
                reachable[k] = reachable[k] or reachable[k - 1]
        else:
            reachable = [False] + [reachable[k - 1] and actual[k - 1] == e
                                   for k in range(1, len(actual) + 1)]
    return reachable[len(actual)]


def environment(bin_dir, experiments):
    env = dict(os.environ)
    env["PATH"] = bin_dir + os.pathsep + env.get("PATH", "")
    env["E"] = "rewardc_experiments" if experiments else ""
    env["LC_ALL"] = "C"
    env.pop("COLUMNS", None)
    return env


def run_file(path, relative, source_dir, bin_dir, experiments):
    """Runs one document's sessions; returns the failures' reports and the commands run."""
    failures = []
    ran = 0
    blocks = parse_blocks(path)
    if not any(b.run for b in blocks):
        return failures, ran
    env = environment(bin_dir, experiments)
    with tempfile.TemporaryDirectory(prefix="rewardc_docs_") as work:
        shutil.copytree(os.path.join(source_dir, "examples"), os.path.join(work, "examples"))
        for block in blocks:
            if not block.run:
                continue
            status = 0
            for command in block.commands:
                where = f"{relative}:{command.line}"
                shown = re.fullmatch(r"cat (\S+)", command.text)
                if shown and not os.path.exists(os.path.join(work, shown.group(1))):
                    with open(os.path.join(work, shown.group(1)), "w", encoding="utf-8") as f:
                        f.write("\n".join(command.expected) + "\n")
                    status = 0
                    continue
                if not experiments and re.search(r"\$E\b|rewardc_experiments", command.text):
                    print(f"{where}: skipped (no rewardc_experiments in this build): "
                          f"$ {command.text.splitlines()[0]}")
                    continue
                ran += 1
                try:
                    result = subprocess.run(
                        ["bash", "-c", f"(exit {status}); {command.text}"], cwd=work, env=env,
                        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                        stderr=subprocess.STDOUT, timeout=COMMAND_TIMEOUT)
                except subprocess.TimeoutExpired:
                    failures.append(f"{where}: timed out after {COMMAND_TIMEOUT} s\n"
                                    f"$ {command.text}\n")
                    continue
                status = result.returncode
                printed = result.stdout.decode("utf-8", errors="replace")
                actual = printed.split("\n")
                if actual and actual[-1] == "":
                    actual.pop()
                if not matches(command.expected, actual):
                    diff = difflib.unified_diff(
                        [e.rstrip() for e in command.expected], [a.rstrip() for a in actual],
                        fromfile=f"{where} (documented)", tofile="printed", lineterm="")
                    failures.append(f"{where}: the output differs (exit status {status})\n"
                                    f"$ {command.text}\n" + "\n".join(diff) + "\n")
    return failures, ran


def issue_references(source_dir, folders):
    """Lines that name a tracker issue by number, which a reader cannot look up."""
    found = []
    for folder in folders:
        top = os.path.join(source_dir, folder)
        paths = [top] if os.path.isfile(top) else [
            os.path.join(d, f) for d, _, files in os.walk(top) for f in sorted(files)]
        for path in sorted(paths):
            try:
                text = open(path, encoding="utf-8").read()
            except (UnicodeDecodeError, OSError):
                continue
            for number, line in enumerate(text.split("\n"), 1):
                if ISSUE_REFERENCE.search(line):
                    found.append(f"{os.path.relpath(path, source_dir)}:{number}: {line.strip()}")
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--source-dir", required=True, help="the repository's root")
    parser.add_argument("--rewardc", help="the built rewardc program")
    parser.add_argument("--experiments", help="the built rewardc_experiments program, if any")
    parser.add_argument("--issue-references", nargs="+", metavar="FOLDER",
                        help="instead of running sessions: fail if these folders or files "
                             "name a tracker issue by number")
    parser.add_argument("files", nargs="*",
                        help="Markdown files relative to the root (README.md and docs/*.md)")
    args = parser.parse_args()
    source_dir = os.path.abspath(args.source_dir)

    if args.issue_references:
        found = issue_references(source_dir, args.issue_references)
        for line in found:
            print(line)
        if found:
            print(f"{len(found)} lines name a tracker issue by number; say what is meant instead")
            return 1
        print(f"no tracker issue numbers in {', '.join(args.issue_references)}")
        return 0

    if not args.rewardc:
        parser.error("--rewardc is needed to run the sessions")
    files = args.files or ["README.md"] + sorted(
        os.path.join("docs", f) for f in os.listdir(os.path.join(source_dir, "docs"))
        if f.endswith(".md"))
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="rewardc_docs_bin_") as bin_dir:
        os.symlink(os.path.abspath(args.rewardc), os.path.join(bin_dir, "rewardc"))
        if args.experiments:
            os.symlink(os.path.abspath(args.experiments),
                       os.path.join(bin_dir, "rewardc_experiments"))
        failures = []
        ran = 0
        for relative in files:
            file_failures, file_ran = run_file(os.path.join(source_dir, relative), relative,
                                               source_dir, bin_dir, bool(args.experiments))
            failures += file_failures
            ran += file_ran
    for failure in failures:
        print(failure)
    elapsed = time.monotonic() - started
    if failures:
        print(f"{len(failures)} of {ran} documented commands print something else "
              f"({elapsed:.1f} s)")
        return 1
    if ran == 0:
        print("no documented command found to run")
        return 1
    print(f"{ran} documented commands print what the documents say ({elapsed:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
