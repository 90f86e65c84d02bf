#!/usr/bin/env python3
"""Checks that every oracle rule the code cites has a heading in docs/oracle.md.

    oracle_ids.py check|self-check SOURCE_DIR

A rule is cited as "R<digits>.<digits>" anywhere in the files under harness/, shaders/, cases/,
scripts/ and tests/, or, as a whole section of rules, as a string literal that begins with
"R<digits> " (the comparator's labels for a whole section of rules). docs/oracle.md gives
every rule a Markdown heading that begins with its id: "### R<n>.<m> ..." or "## R<n> ...".

check: fails (exit 1) naming each cited id without a heading, with a file that cites it.

self-check: the check passes the document as it is and, for one id of each kind, fails a copy
of the document with that id's heading taken out, naming exactly that id.
"""

import os
import re
import sys

CITING_FOLDERS = ["harness", "shaders", "cases", "scripts", "tests"]
DOCUMENT = os.path.join("docs", "oracle.md")
RULE = re.compile(r"R[0-9]+\.[0-9]+")
SECTION_LABEL = re.compile(r"\"(R[0-9]+) ")
HEADING = re.compile(r"^#{1,6}[ \t]+(R[0-9]+(?:\.[0-9]+)?)(?=[ \t:]|$)", re.MULTILINE)


def cited_ids(source_dir):
    """Every cited id, with the first file (relative path) that cites it."""
    cited = {}
    for folder in CITING_FOLDERS:
        top = os.path.join(source_dir, folder)
        for root, dirs, files in os.walk(top):
            dirs[:] = sorted(d for d in dirs if not d.startswith(".") and d != "__pycache__")
            for name in sorted(files):
                path = os.path.join(root, name)
                try:
                    with open(path, encoding="utf-8", errors="replace") as f:
                        text = f.read()
                except OSError as e:
                    sys.exit(f"oracle_ids: cannot read {path}: {e}")
                if "\0" in text:
                    continue  # a binary file cites nothing
                found = RULE.findall(text) + SECTION_LABEL.findall(text)
                for rule in found:
                    cited.setdefault(rule, os.path.relpath(path, source_dir))
    return cited


def heading_ids(document_text):
    return set(HEADING.findall(document_text))


def missing(cited, document_text):
    headings = heading_ids(document_text)
    return sorted((rule for rule in cited if rule not in headings), key=sort_key)


def sort_key(rule):
    return [int(part) for part in rule[1:].split(".")]


def read_document(source_dir):
    path = os.path.join(source_dir, DOCUMENT)
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except OSError as e:
        sys.exit(f"oracle_ids: cannot read {path}: {e}")


def check(source_dir):
    cited = cited_ids(source_dir)
    if not cited:
        print(f"oracle_ids: no rule ids found under {', '.join(CITING_FOLDERS)} of {source_dir}")
        return 1
    absent = missing(cited, read_document(source_dir))
    if absent:
        for rule in absent:
            print(f"oracle_ids: {rule} (cited in {cited[rule]}) has no heading in {DOCUMENT}")
        return 1
    print(f"oracle_ids: all {len(cited)} cited rule ids have a heading in {DOCUMENT}: "
          + " ".join(sorted(cited, key=sort_key)))
    return 0


def without_heading(document_text, rule):
    """The document with the heading line(s) of `rule` removed."""
    lines = document_text.splitlines(keepends=True)
    kept = [line for line in lines if HEADING.findall(line) != [rule]]
    if len(kept) == len(lines):
        sys.exit(f"oracle_ids self-check: no heading of {rule} to remove")
    return "".join(kept)


def self_check(source_dir):
    cited = cited_ids(source_dir)
    document = read_document(source_dir)
    problems = []
    if missing(cited, document):
        problems.append("the unchanged document fails the check")
    dotted = sorted((rule for rule in cited if "." in rule), key=sort_key)
    sections = sorted((rule for rule in cited if "." not in rule), key=sort_key)
    probes = [ids[len(ids) // 2] for ids in (dotted, sections) if ids]
    if not dotted:
        problems.append("no R<digits>.<digits> id is cited")
    for rule in probes:
        absent = missing(cited, without_heading(document, rule))
        if absent != [rule]:
            problems.append(f"without the heading of {rule} the check reports {absent or 'nothing'}")
        else:
            print(f"oracle_ids self-check: without its heading, {rule} is reported missing")
    for problem in problems:
        print(f"oracle_ids self-check: {problem}")
    return 1 if problems else 0


def main(argv):
    if len(argv) != 3 or argv[1] not in ("check", "self-check"):
        sys.exit(__doc__)
    source_dir = argv[2]
    return check(source_dir) if argv[1] == "check" else self_check(source_dir)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
