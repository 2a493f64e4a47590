"""Executable documentation: every `phsv` command in the fenced shell blocks of the
README and the other Markdown pages is run as written (in a scratch folder holding the
repository's `data/`), in order, and must exit 0 within its time limit. A command that
stops working fails CI.

Not run, and listed with the reason: `cargo`, `pip` and `python` lines (the README's two
commands and the Python package have their own CI steps), lines with shell variables
(cluster job templates), and lines ending in `# (your files)`: examples that name the
reader's own data files, and lines ending in `# (not run in CI: WHY)`. Usage: python3 .ci/docs.py PHSV_BINARY
"""

import glob
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAGES = ["README.md"] + sorted(glob.glob(os.path.join("docs", "*.md"))) \
    + sorted(glob.glob(os.path.join("data", "*", "README.md"))) + ["python/README.md"]
LIMIT_S = 300
BLOCK = re.compile(r"```(?:sh|bash|console)\n(.*?)```", re.S)


def commands(page):
    """(line number, command, note) of every shell line of `page`."""
    text = open(os.path.join(ROOT, page), encoding="utf-8").read()
    out = []
    for m in BLOCK.finditer(text):
        first = text.count("\n", 0, m.start(1)) + 1
        lines = m.group(1).split("\n")
        k = 0
        while k < len(lines):
            start = k
            line = lines[k]
            while line.rstrip().endswith("\\") and k + 1 < len(lines):
                k += 1
                line = line.rstrip()[:-1] + " " + lines[k].strip()
            k += 1
            stripped = line.strip()
            if not stripped or stripped.startswith("#"):
                continue
            # A comment is two or more spaces, then `#`.
            parts = re.split(r"\s{2,}#\s?", stripped, maxsplit=1)
            cmd, note = parts[0].strip(), (parts[1].strip() if len(parts) > 1 else "")
            out.append((first + start, cmd, note))
    return out


def skip_reason(cmd, note):
    word = cmd.split()[0]
    if word in ("cargo", "pip", "python", "python3"):
        return f"`{word}`: run by its own CI step"
    if "$" in cmd:
        return "a template with shell variables (a cluster job array)"
    if note.startswith("(your files)"):
        return "names the reader's own files"
    if note.startswith("(not run in CI"):
        return note.strip("()")
    if word != "phsv":
        return f"not a phsv command (`{word}`)"
    return None


def main():
    phsv = os.path.abspath(sys.argv[1])
    scratch = tempfile.mkdtemp(prefix="phsv-docs-")
    os.symlink(os.path.join(ROOT, "data"), os.path.join(scratch, "data"))
    ran, failed, skipped = 0, [], []
    t_all = time.time()
    for page in PAGES:
        if not os.path.exists(os.path.join(ROOT, page)):
            continue
        for line, cmd, note in commands(page):
            why = skip_reason(cmd, note)
            where = f"{page}:{line}"
            if why:
                skipped.append((where, cmd, why))
                continue
            args = shlex.split(cmd)
            args[0] = phsv
            t0 = time.time()
            try:
                r = subprocess.run(args, cwd=scratch, capture_output=True, text=True,
                                   timeout=LIMIT_S, stdin=subprocess.DEVNULL)
                rc, err = r.returncode, r.stderr
            except subprocess.TimeoutExpired:
                rc, err = None, f"still running after {LIMIT_S} s"
            dt = time.time() - t0
            ran += 1
            status = "ok  " if rc == 0 else "FAIL"
            print(f"{status} {dt:6.1f} s  {where}: {cmd}")
            if rc != 0:
                failed.append((where, cmd, rc, err.strip()[-2000:]))
    print(f"\n{len(skipped)} documented lines not run:")
    for where, cmd, why in skipped:
        print(f"  {where}: {cmd}  ({why})")
    for where, cmd, rc, err in failed:
        print(f"\nFAILED {where}: {cmd}\n  exit {rc}\n  {err}")
    print(f"\ndocumented commands run in {time.time() - t_all:.0f} s")
    print(f"docs: {ran - len(failed)} passed, {len(failed)} failed, {len(skipped)} skipped")
    shutil.rmtree(scratch, ignore_errors=True)
    sys.exit(1 if failed or ran == 0 else 0)


if __name__ == "__main__":
    main()
