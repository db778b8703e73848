"""Each trend verdict of the committed study summaries at a git revision beside today's.

    /usr/bin/python3 -m studies.compare_references <revision>

prints one markdown table (study and table, claim, verdict then, verdict now, the numbers now)
from every ``studies/*/reference*/summary.md``: how the published verdicts moved between two
states of the physics. Summaries are ``studies.summarize`` output; a claim line is
``- **claim** — numbers. Rule: rule. **verdict**.``"""
import argparse
import glob
import os
import re
import subprocess

CLAIM = re.compile(r"^- \*\*(?P<claim>.+?)\*\* — (?P<numbers>.*?)\. Rule: .*\*\*(?P<verdict>[^*]+)\*\*\.?\s*$")
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def claims(text):
    """{claim: (numbers, verdict)} of one summary.md's text."""
    out = {}
    for line in text.splitlines():
        m = CLAIM.match(line)
        if m:
            out[m["claim"]] = (m["numbers"], m["verdict"])
    return out


def summary_at(revision, path):
    """The text of path (relative to the repository) at revision, '' if it did not exist."""
    done = subprocess.run(["git", "-C", REPO, "show", f"{revision}:{path}"], capture_output=True,
                          text=True)
    return done.stdout if done.returncode == 0 else ""


def rows(revision):
    for path in sorted(glob.glob(os.path.join(REPO, "studies", "*", "reference*", "summary.md"))):
        rel = os.path.relpath(path, REPO)
        with open(path) as f:
            now = claims(f.read())
        then = claims(summary_at(revision, rel))
        where = rel.split(os.sep)[1] + ("" if rel.split(os.sep)[2] == "reference" else
                                        " " + rel.split(os.sep)[2].replace("reference_", ""))
        for claim in list(then) + [c for c in now if c not in then]:
            before = then.get(claim, ("", "(absent)"))[1]
            numbers, after = now.get(claim, ("", "(absent)"))
            yield where, claim, before, after, numbers


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("revision", help="git revision of the earlier summaries")
    args = ap.parse_args(argv)
    print("| study | claim | before | after | numbers after |")
    print("|---|---|---|---|---|")
    for row in rows(args.revision):
        print("| " + " | ".join(cell.replace("|", "/") for cell in row) + " |")


if __name__ == "__main__":
    main()
