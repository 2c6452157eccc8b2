"""The code, its tests and its reports state what the code does and why, not the history of the
issue tracker: no tracked text file under the checked folders refers to an issue by number
(the word, a space and its number, `PATTERN`). A reader of the checkout has no tracker to look the
number up in.
"""
import os
import re
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: folders (and files) whose tracked text files are checked
CHECKED = ("fdm", "cases", "reporting", "bfm_reference", "benchmarks", "tests", "reports", "docs", "README.md",
           "pyproject.toml", ".ci")

#: "issue" or "issues", a space and a digit; built from pieces so that this file does not match itself
PATTERN = re.compile(r"\b" + "issue" + r"s?" + " " + r"\d", re.IGNORECASE)


def _tracked(paths):
    """Tracked files under `paths` (git ls-files), or every file under them outside a git checkout."""
    try:
        out = subprocess.run(["git", "ls-files", "-z", "--", *paths], cwd=ROOT, capture_output=True, check=True)
        return [f for f in out.stdout.decode().split("\0") if f]
    except (OSError, subprocess.CalledProcessError):
        files = []
        for p in paths:
            full = os.path.join(ROOT, p)
            if os.path.isfile(full):
                files.append(p)
            for d, _, names in os.walk(full):
                files += [os.path.relpath(os.path.join(d, n), ROOT) for n in names]
        return files


def _text(path):
    """The file's text, or None for a binary file (a NUL byte or not UTF-8) or one that is gone."""
    try:
        with open(os.path.join(ROOT, path), "rb") as f:
            data = f.read()
    except OSError:
        return None
    if b"\0" in data:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


def offending_lines(paths=CHECKED):
    """'path:line: text' of every line under `paths` that names an issue by number."""
    hits = []
    for path in _tracked(paths):
        text = _text(path)
        if text is None:
            continue
        for i, line in enumerate(text.splitlines(), 1):
            if PATTERN.search(line):
                hits.append(f"{path}:{i}: {line.strip()[:120]}")
    return hits


def test_pattern_finds_issue_numbers_and_nothing_else():
    w = "issue"      # not written out next to a number, so that this file passes its own test
    for s in (f"({w} 24)", f"{w.title()} 7: the cut-off", f"{w}s 7 and 15", f"{w.upper()} 3"):
        assert PATTERN.search(s), s
    for s in (f"t{w} 3", "the issue's target", "issues", "no issue here"):
        assert not PATTERN.search(s), s


def test_no_file_refers_to_an_issue_by_number():
    hits = offending_lines()
    assert not hits, "state what the code does and why, not which issue it came from:\n" + "\n".join(hits)
