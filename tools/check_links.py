#!/usr/bin/env python3
"""Check every relative link and #anchor of the Markdown docs and the built book.

    tools/check_links.py [--book docs/book] [FILE.md ...]

Two kinds of input:

1. Markdown files, as GitHub shows them (default: README.md, every .md under
   docs/ except docs/book/). Each inline link, image and reference
   definition, and each `href`/`src` of inline HTML, outside code blocks and
   code spans, that is relative (no scheme, not `//host`, not `/abs`) must
   name an existing file or directory, resolved from the linking file's
   directory. A `#anchor` must be a heading of the target Markdown file (or
   of the same file) by GitHub's slug rules, or an explicit `id`/`name` in
   it. An anchor into anything else is an error: it cannot be checked.
2. The built book (`--book DIR`, written by `mdbook build docs`): each
   `href`/`src` of every page that is relative must name an existing file
   or directory, and a `#anchor` must be an `id` (or `name`) of the target
   page; links leaving the book into the repository (e.g. to docs/atlas/)
   are checked the same way, with GitHub slugs for Markdown targets.

External links (http:, https:, mailto:, …) are not checked: CI has no
network. Every problem is printed as FILE:LINE: message; the exit code is 1
if there was any, else 0.

GitHub's slug of a heading: its text as rendered (inline code, emphasis and
link syntax removed), lower-cased, every character that is not a letter,
digit, space, `-` or `_` removed, spaces turned into `-`; a repeated slug
gets `-1`, `-2`, … in order.
"""

from __future__ import annotations

import argparse
import re
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote

ROOT = Path(__file__).resolve().parents[1]

FENCE = re.compile(r"^\s*(```+|~~~+)")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
INLINE_LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(\s*<?([^)\s>]*)>?(?:\s+\"[^\"]*\")?\s*\)")
REF_DEF = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+.*)?$")
HTML_ATTR = re.compile(r"""\b(?:href|src)\s*=\s*["']([^"']*)["']""")
HTML_ID = re.compile(r"""\b(?:id|name)\s*=\s*["']([^"']+)["']""")
CODE_SPAN = re.compile(r"(`+)(.+?)\1")
SCHEME = re.compile(r"^[a-zA-Z][a-zA-Z0-9+.-]*:")


def github_slug(text: str) -> str:
    t = CODE_SPAN.sub(lambda m: m.group(2), text)
    t = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", t)  # links and images → their text
    t = re.sub(r"<[^>]+>", "", t)  # inline HTML tags
    t = t.replace("*", "")
    t = t.lower()
    t = "".join(c for c in t if c.isalnum() or c in " -_")
    return t.replace(" ", "-")


class MarkdownDoc:
    """Headings (as GitHub anchors) and explicit ids of one Markdown file."""

    def __init__(self, path: Path):
        self.path = path
        self.anchors: set[str] = set()
        self.lines = path.read_text(encoding="utf-8").splitlines()
        counts: dict[str, int] = {}
        in_code = None
        for line in self.lines:
            f = FENCE.match(line)
            if f:
                if in_code is None:
                    in_code = f.group(1)[0] * 3
                elif line.strip().startswith(in_code):
                    in_code = None
                continue
            if in_code:
                continue
            h = HEADING.match(line)
            if h:
                base = github_slug(h.group(2))
                n = counts.get(base, 0)
                counts[base] = n + 1
                self.anchors.add(base if n == 0 else f"{base}-{n}")
            for m in HTML_ID.finditer(line):
                self.anchors.add(m.group(1))

    def links(self):
        """(line number, target) of every link outside code."""
        in_code = None
        for i, line in enumerate(self.lines, 1):
            f = FENCE.match(line)
            if f:
                if in_code is None:
                    in_code = f.group(1)[0] * 3
                elif line.strip().startswith(in_code):
                    in_code = None
                continue
            if in_code:
                continue
            text = CODE_SPAN.sub("", line)
            for m in INLINE_LINK.finditer(text):
                yield i, m.group(1)
            m = REF_DEF.match(text)
            if m:
                yield i, m.group(1)
            for m in HTML_ATTR.finditer(text):
                yield i, m.group(1)


class Page(HTMLParser):
    """Links (with line numbers) and ids of one HTML page."""

    def __init__(self, path: Path):
        super().__init__(convert_charrefs=True)
        self.ids: set[str] = set()
        self.refs: list[tuple[int, str]] = []
        self.feed(path.read_text(encoding="utf-8", errors="replace"))

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        for k in ("id", "name") if tag in ("a",) else ("id",):
            if a.get(k):
                self.ids.add(a[k])
        for k in ("href", "src"):
            if a.get(k) is not None and not (tag == "link" and a.get("rel") == "preconnect"):
                self.refs.append((self.getpos()[0], a[k]))


class Checker:
    def __init__(self) -> None:
        self.errors: list[str] = []
        self._md: dict[Path, MarkdownDoc] = {}
        self._html: dict[Path, Page] = {}
        self.checked = 0

    def md(self, p: Path) -> MarkdownDoc:
        p = p.resolve()
        if p not in self._md:
            self._md[p] = MarkdownDoc(p)
        return self._md[p]

    def html(self, p: Path) -> Page:
        p = p.resolve()
        if p not in self._html:
            self._html[p] = Page(p)
        return self._html[p]

    def err(self, src: Path, line: int, msg: str) -> None:
        try:
            rel = src.resolve().relative_to(ROOT)
        except ValueError:
            rel = src
        self.errors.append(f"{rel}:{line}: {msg}")

    def check(self, src: Path, line: int, target: str, kind: str) -> None:
        if not target or SCHEME.match(target) or target.startswith("//"):
            return  # external, or empty
        self.checked += 1
        if target.startswith("/"):
            self.err(src, line, f"absolute link `{target}`: use a relative one")
            return
        path_part, _, anchor = target.partition("#")
        path_part = unquote(path_part.split("?", 1)[0])
        anchor = unquote(anchor)
        dest = (src.parent / path_part) if path_part else src
        if not dest.exists():
            hint = ""
            if kind == "html" and path_part.endswith(".html") and dest.with_suffix(".md").exists():
                hint = " (a link to a Markdown file outside the book: mdBook rewrote .md to .html)"
            self.err(src, line, f"`{target}`: {dest.resolve().relative_to(ROOT) if dest.resolve().is_relative_to(ROOT) else dest} does not exist{hint}")
            return
        if not anchor:
            return
        if dest.is_dir():
            self.err(src, line, f"`{target}`: an anchor on a directory cannot be checked")
        elif dest.suffix == ".md":
            if anchor not in self.md(dest).anchors:
                self.err(src, line, f"`{target}`: no heading or id `{anchor}` in {dest.name}")
        elif dest.suffix in (".html", ".htm"):
            if anchor not in self.html(dest).ids:
                self.err(src, line, f"`{target}`: no id `{anchor}` in {dest.name}")
        else:
            self.err(src, line, f"`{target}`: an anchor into a {dest.suffix or 'plain'} file cannot be checked")

    def markdown_file(self, p: Path) -> None:
        for line, target in self.md(p).links():
            self.check(p, line, target, "md")

    def book(self, d: Path) -> int:
        # 404.html is served at the site's root and links from there (`<base href="/">`)
        pages = sorted(p for p in d.rglob("*.html") if p.relative_to(d).as_posix() != "404.html")
        for p in pages:
            for line, target in self.html(p).refs:
                self.check(p, line, target, "html")
        return len(pages)


def main() -> int:
    ap = argparse.ArgumentParser(description="Check relative links and anchors (see the module docstring).")
    ap.add_argument("files", nargs="*", type=Path, help="Markdown files (default: README.md and docs/**/*.md but docs/book/)")
    ap.add_argument("--book", type=Path, help="the built book's directory (mdbook build docs → docs/book)")
    args = ap.parse_args()

    files = args.files or [ROOT / "README.md"] + sorted(
        p for p in (ROOT / "docs").rglob("*.md") if "book" not in p.relative_to(ROOT / "docs").parts[:1]
    )
    c = Checker()
    for f in files:
        if not f.exists():
            c.errors.append(f"{f}: no such file")
            continue
        c.markdown_file(f)
    pages = 0
    if args.book:
        if not (args.book / "index.html").exists():
            c.errors.append(f"{args.book}: no index.html: build the book first (mdbook build docs)")
        else:
            pages = c.book(args.book)
    for e in c.errors:
        print(e)
    what = f"{len(files)} Markdown files" + (f" and {pages} book pages" if args.book else "")
    if c.errors:
        print(f"check_links: FAILED: {len(c.errors)} broken links in {what} ({c.checked} relative links checked)")
        return 1
    print(f"check_links: ok: {c.checked} relative links in {what}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
