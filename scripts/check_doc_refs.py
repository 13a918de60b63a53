#!/usr/bin/env python3
"""Every citation of mimic's reference documents must resolve inside the clone.

A citation is a document path followed by sections: `docs/algorithms.md §7`,
`docs/environments.md §2.1, §2.9`, `docs/environments.md §5.2–5.4`, `docs/manipulation.md Part A §10.2`.
The sections are the numbered headings of docs/*.md (`## 7. …`, `### 2.9 …`; manipulation.md per
`# Part X`). Fails (one `file:line: …` per offender, exit 1) when
  * a citation names a docs/ file that does not exist, or a section its document does not have;
  * code cites the old shared specs (`ALGORITHMS §n`, `ENVS.md`, `DATA_FORMATS`, `MANIPULATION`,
    `DESIGN.md`, `CLUSTER.md`, `shared/spec`) — a clone has no ../shared;
  * a `§n` in code names no document (`issue N §m` is allowed).
Inside docs/*.md a bare `§n` means the document itself (in manipulation.md, the current part).
Usage: python3 scripts/check_doc_refs.py (from anywhere)."""
import os
import re
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
DOCS = os.path.join(ROOT, "docs")
SELF = os.path.abspath(__file__)
SKIP_DIRS = {".git", "runs", "__pycache__", "node_modules", "docs"}

HEADING = re.compile(r"^#{1,6}\s+(?:Part\s+([A-Z])\b|(\d+(?:\.\d+)*)\.?\s)")
DOC_NAME = re.compile(r"(?<![\w/.-])(docs/)?([\w-]+)\.md\b")
# One section token, with an optional part and an optional range end: "Part A §10.2", "§5.2–5.4".
TOKEN = re.compile(r"(?:Part\s+([A-Z])\s+)?§\s?(\d+(?:\.\d+)*)(?:\s*[–-]\s*§?(\d+(?:\.\d+)*))?")
# What may follow a token before the next one: "(A)", "or (B)", "step 2", "item 17", "row 1".
QUALIFIER = re.compile(r"(?:\s*\([A-Z]\)|\s+or\s+\([A-Z]\)|\s+(?:steps?|items?|rows?)\s+\d+(?:\s*[–-]\s*\d+)?)*")
SEPARATOR = re.compile(r"\s*(?:,|;|/|\band\b|\bor\b)?\s*\(?")
LEGACY = re.compile(r"\b(?:ALGORITHMS|DATA_FORMATS|MANIPULATION)\b|\b(?:ENVS|DESIGN|CLUSTER)(?:\.md\b|\s*§)"
                    r"|shared/spec")
ISSUE_BEFORE = re.compile(r"issues?\s+#?\d+\s*$", re.I)
LEGACY_BEFORE = re.compile(r"\b(?:ALGORITHMS|DATA_FORMATS|MANIPULATION|ENVS|DESIGN|CLUSTER)(?:\.md)?\s*$")  # reported once, as legacy


def doc_sections():
    """{doc name: {(part or None, section id)}} for every docs/*.md."""
    out = {}
    if not os.path.isdir(DOCS):
        return out
    for fn in sorted(os.listdir(DOCS)):
        if not fn.endswith(".md"):
            continue
        part, ids = None, set()
        in_fence = False
        with open(os.path.join(DOCS, fn), encoding="utf-8") as f:
            for line in f:
                if line.startswith("```"):
                    in_fence = not in_fence
                m = None if in_fence else HEADING.match(line)
                if m and m.group(1):
                    part = m.group(1)
                elif m:
                    ids.add((part, m.group(2)))
        out[fn[:-3]] = ids
    return out


def parse_chain(text, pos, parts=True):
    """Section tokens starting at pos (after optional space/parenthesis): [(part, id, end_id)], end.
    With parts=False (a document without parts) a "Part X §n" token ends the chain."""
    tokens = []
    m = re.compile(r"\s*\(?").match(text, pos)
    cur = m.end()
    while True:
        t = TOKEN.match(text, cur)
        if not t or (t.group(1) and not parts):
            break
        tokens.append((t.group(1), t.group(2), t.group(3)))
        cur = QUALIFIER.match(text, t.end()).end()
        nxt = SEPARATOR.match(text, cur)
        if not TOKEN.match(text, nxt.end()):
            break
        cur = nxt.end()
    return tokens, (cur if tokens else pos)


def line_of(text, offset):
    return text.count("\n", 0, offset) + 1


class Checker:
    def __init__(self):
        self.sections = doc_sections()
        self.errors = []

    def fail(self, rel, text, offset, message):
        self.errors.append((rel, line_of(text, offset), message))

    def check_tokens(self, rel, text, offset, doc, tokens, default_part):
        ids = self.sections[doc]
        for part, first, last in tokens:
            part = part or default_part
            for sec in filter(None, (first, last)):
                if (part, sec) not in ids:
                    where = f"{doc}.md" + (f" Part {part}" if part else "")
                    self.fail(rel, text, offset, f"docs/{where} has no section §{sec}")

    def check_text(self, rel, text, self_doc=None):
        consumed = []  # (start, end) spans of chains that named a document
        for m in DOC_NAME.finditer(text):
            name, has_prefix = m.group(2), bool(m.group(1))
            if name not in self.sections:
                if has_prefix:
                    self.fail(rel, text, m.start(), f"docs/{name}.md does not exist")
                continue
            if not has_prefix and self_doc is None and name == "README":
                continue  # the top-level README, not docs/README.md
            rest = text[m.end():]
            part_m = re.match(r"\s+Part\s+([A-Z])\b", rest)
            start = m.end() + (part_m.end() if part_m else 0)
            tokens, end = parse_chain(text, start, parts=name == "manipulation")
            default_part = part_m.group(1) if part_m else None
            if name == "manipulation" and tokens:
                missing = [t for t in tokens if not (t[0] or default_part)]
                if missing:
                    self.fail(rel, text, m.start(), "a manipulation.md citation must name its part (Part A/B/C)")
                    tokens = [t for t in tokens if t[0] or default_part]
            self.check_tokens(rel, text, m.start(), name, tokens, default_part)
            consumed.append((m.start(), end))
        self.check_bare(rel, text, consumed, self_doc)

    def check_bare(self, rel, text, consumed, self_doc):
        part_at = []  # (offset, part) of the "# Part X" headings, for manipulation.md
        if self_doc:
            for h in re.finditer(r"^#\s+Part\s+([A-Z])\b", text, re.M):
                part_at.append((h.start(), h.group(1)))
        pos = 0
        for m in re.finditer(r"(?:Part\s+[A-Z]\s+)?§\s?\d", text):
            if m.start() < pos or any(a <= m.start() < b for a, b in consumed):
                continue
            tokens, end = parse_chain(text, m.start())
            pos = end
            if self_doc is None:
                before = text[max(0, m.start() - 40):m.start()]
                if not ISSUE_BEFORE.search(before) and not LEGACY_BEFORE.search(before):
                    cited = " ".join(text[m.start():end].split())
                    self.fail(rel, text, m.start(), f"'{cited}' names no document (write e.g. 'docs/algorithms.md §7')")
                continue
            current = None
            for off, p in part_at:
                if off <= m.start():
                    current = p
            self.check_tokens(rel, text, m.start(), self_doc, tokens, current)

    def check_legacy(self, rel, text):
        for m in LEGACY.finditer(text):
            self.fail(rel, text, m.start(), f"'{m.group(0)}' cites the shared spec, which a clone does not "
                      "have; cite docs/<file>.md §n (docs/README.md lists them)")


def code_files():
    for dirpath, dirnames, filenames in os.walk(ROOT):
        rel_dir = os.path.relpath(dirpath, ROOT)
        dirnames[:] = sorted(d for d in dirnames
                             if d not in SKIP_DIRS and not (d.startswith(".") and d != ".ci")
                             and not os.path.exists(os.path.join(dirpath, d, "CMakeCache.txt")))
        if rel_dir == ".":
            dirnames[:] = [d for d in dirnames if not d.startswith("build")]
        for fn in sorted(filenames):
            path = os.path.join(dirpath, fn)
            if os.path.abspath(path) == SELF or os.path.getsize(path) > 4_000_000:
                continue
            yield path


def read_text(path):
    with open(path, "rb") as f:
        data = f.read()
    if b"\0" in data:
        return None
    return data.decode("utf-8", errors="replace")


def main():
    c = Checker()
    if not c.sections:
        print("doc refs: no docs/*.md found")
        return 1
    for fn in sorted(os.listdir(DOCS)):
        if fn.endswith(".md"):
            path = os.path.join(DOCS, fn)
            c.check_text(os.path.relpath(path, ROOT), read_text(path), self_doc=fn[:-3])
    for path in code_files():
        text = read_text(path)
        if text is None or ("§" not in text and ".md" not in text and not LEGACY.search(text)):
            continue
        rel = os.path.relpath(path, ROOT)
        c.check_legacy(rel, text)
        c.check_text(rel, text)
    for rel, line, message in sorted(set(c.errors)):
        print(f"doc refs: {rel}:{line}: {message}")
    if c.errors:
        return 1
    print("doc refs: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
