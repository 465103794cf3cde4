#!/usr/bin/env python3
"""Documentation checks (ctest docs.links):

  * every relative link and image in the repository's markdown files resolves: the file or
    folder exists inside the repository and, for `page.md#anchor`, the page has a heading
    with that GitHub-style anchor (links inside code spans and fenced blocks are not links;
    http(s)/mailto links are not fetched);
  * README.md has at most 250 lines;
  * the markdown file that scripts/run-cross hands to `scripts/firmware-budget --readme` has
    the `<!-- budget:begin -->` / `<!-- budget:end -->` markers that script rewrites.

Usage: check_links.py REPO_ROOT      exit 0 when clean, 1 with one line per defect
       check_links.py --self-test    builds a small broken tree and requires each defect found
"""
import os
import re
import sys
import tempfile
import unicodedata

README_MAX_LINES = 250
SKIP_DIRS = {".git", "build", "out", "third_party", "node_modules", "__pycache__"}
BUDGET_BEGIN, BUDGET_END = "<!-- budget:begin -->", "<!-- budget:end -->"

FENCE = re.compile(r"^\s*(```|~~~)")
CODE_SPAN = re.compile(r"(`+)(?:.+?)\1")
# [text](target "title") and ![alt](target); text may hold one level of brackets (images in links).
INLINE = re.compile(r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(\s*<?([^)\s>]*)>?(?:\s+\"[^\"]*\")?\s*\)")
REFDEF = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+.*)?$")
HEADING = re.compile(r"^\s{0,3}(#{1,6})\s+(.*?)\s*#*\s*$")
HTML_ANCHOR = re.compile(r"<a\s+(?:name|id)=\"([^\"]+)\"")


def markdown_files(root):
    for d, dirs, files in os.walk(root):
        dirs[:] = sorted(x for x in dirs if x not in SKIP_DIRS and not x.startswith("build"))
        for f in sorted(files):
            if f.endswith(".md"):
                yield os.path.join(d, f)


def slug(text):
    """GitHub's heading anchor: markup and link targets dropped, lower case, every character
    that is not a letter, mark, number, connector, space or hyphen removed, spaces -> '-'."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", text)
    out = []
    for ch in text.strip().lower():
        cat = unicodedata.category(ch)
        if ch in " -" or cat[0] in "LMN" or cat == "Pc":
            out.append("-" if ch == " " else ch)
    return "".join(out)


def scan(path):
    """(line number, target) of every link, and the set of anchors the file defines."""
    links, anchors, seen = [], set(), {}
    in_fence = False
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            if FENCE.match(line):
                in_fence = not in_fence
                continue
            if in_fence:
                continue
            h = HEADING.match(line)
            if h:
                s = slug(h.group(2))
                k = seen.get(s, 0)
                seen[s] = k + 1
                anchors.add(s if k == 0 else f"{s}-{k}")
            anchors.update(HTML_ANCHOR.findall(line))
            text = CODE_SPAN.sub("", line)
            links += [(n, t) for t in INLINE.findall(text)]
            r = REFDEF.match(text)
            if r:
                links.append((n, r.group(1)))
    return links, anchors


def check_links(root):
    root = os.path.realpath(root)
    errors, cache = [], {}

    def anchors_of(p):
        if p not in cache:
            cache[p] = scan(p)[1]
        return cache[p]

    for md in markdown_files(root):
        rel = os.path.relpath(md, root)
        links, own = scan(md)
        cache[md] = own
        for n, target in links:
            if not target or re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", target):
                continue  # empty or external (http:, https:, mailto:): not checked offline
            path, _, frag = target.partition("#")
            dest = md if not path else os.path.normpath(os.path.join(os.path.dirname(md), path))
            if os.path.commonpath([root, os.path.realpath(dest)]) != root:
                errors.append(f"{rel}:{n}: link '{target}' leaves the repository")
            elif not os.path.exists(dest):
                errors.append(f"{rel}:{n}: dangling link '{target}' "
                              f"({os.path.relpath(dest, root)} does not exist)")
            elif frag and dest.endswith(".md") and frag not in anchors_of(dest):
                errors.append(f"{rel}:{n}: dangling link '{target}' "
                              f"(no heading '#{frag}' in {os.path.relpath(dest, root)})")
    return errors


def check_readme(root):
    p = os.path.join(root, "README.md")
    if not os.path.exists(p):
        return ["README.md: missing"]
    with open(p, encoding="utf-8") as f:
        n = sum(1 for _ in f)
    return [] if n <= README_MAX_LINES else [
        f"README.md: {n} lines, more than {README_MAX_LINES} (move detail to docs/)"]


def check_budget_markers(root):
    script = os.path.join(root, "scripts", "run-cross")
    if not os.path.exists(script):
        return []
    with open(script, encoding="utf-8") as f:
        m = re.search(r"firmware-budget\s+--readme\s+(\S+)", f.read())
    if not m:
        return ["scripts/run-cross: no 'firmware-budget --readme FILE' call found"]
    target = os.path.join(root, m.group(1))
    if not os.path.exists(target):
        return [f"scripts/run-cross: firmware-budget --readme {m.group(1)}: file does not exist"]
    with open(target, encoding="utf-8") as f:
        s = f.read()
    b, e = s.find(BUDGET_BEGIN + "\n"), s.find(BUDGET_END)
    if b < 0 or e < 0 or e < b:
        return [f"{m.group(1)}: markers '{BUDGET_BEGIN}' / '{BUDGET_END}' not found in order "
                "(scripts/firmware-budget --readme rewrites the table between them)"]
    return []


def run(root):
    errors = check_readme(root) + check_links(root) + check_budget_markers(root)
    for e in errors:
        print(f"docs: {e}")
    n = sum(1 for _ in markdown_files(root))
    print(f"docs: {n} markdown files, {len(errors)} problem(s)")
    return 1 if errors else 0


def self_test():
    """Negative controls: each kind of defect, planted in a scratch tree, must be reported."""
    with tempfile.TemporaryDirectory() as t:
        os.makedirs(os.path.join(t, "docs"))
        os.makedirs(os.path.join(t, "scripts"))
        os.makedirs(os.path.join(t, "img"))
        open(os.path.join(t, "img", "a.png"), "w").close()
        readme = ["# Title", "[ok](docs/p.md#the-β-section)", "![ok](img/a.png)",
                  "`[not a link](nowhere.md)`", "```", "[also not](nowhere.md)", "```",
                  "[gone](docs/missing.md)", "[bad anchor](docs/p.md#no-such)",
                  "[out](../../etc/passwd)", "[ok self](#title)", "[web](https://example.org)"]
        readme += ["x"] * (README_MAX_LINES + 1 - len(readme))
        with open(os.path.join(t, "README.md"), "w") as f:
            f.write("\n".join(readme) + "\n")
        with open(os.path.join(t, "docs", "p.md"), "w") as f:
            f.write("# Page\n\n## The β section\n\n[up](../README.md)\n[img](../img/b.png)\n")
        with open(os.path.join(t, "scripts", "run-cross"), "w") as f:
            f.write("scripts/firmware-budget --readme docs/p.md build/x\n")
        errors = check_readme(t) + check_links(t) + check_budget_markers(t)
    expected = ["README.md: 251 lines", "README.md:8: dangling link 'docs/missing.md'",
                "README.md:9: dangling link 'docs/p.md#no-such'",
                "README.md:10: link '../../etc/passwd' leaves the repository",
                "docs/p.md:6: dangling link '../img/b.png'", "docs/p.md: markers"]
    missing = [x for x in expected if not any(e.startswith(x) for e in errors)]
    extra = [e for e in errors if not any(e.startswith(x) for x in expected)]
    for e in errors:
        print(f"self-test found: {e}")
    for x in missing:
        print(f"self-test: NOT reported: {x}")
    for e in extra:
        print(f"self-test: reported wrongly: {e}")
    ok = not missing and not extra
    print("self-test: " + ("every planted defect reported, nothing else" if ok else "FAILED"))
    return 0 if ok else 1


if __name__ == "__main__":
    if sys.argv[1:] == ["--self-test"]:
        sys.exit(self_test())
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(run(sys.argv[1]))
