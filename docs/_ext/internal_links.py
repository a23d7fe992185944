"""Fail the HTML build when a link inside the site does not resolve.

Sphinx reports unknown cross-references itself (``-W`` makes them errors); this checks what reaches
the pages by other routes too — raw links in Markdown, links to files, to anchors within a page —
by reading every written page and asking that each relative link name an existing file and, where it
has a fragment, an ``id`` on that page.
"""
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

from sphinx.util import logging

LOGGER = logging.getLogger(__name__)


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids, self.links = set(), []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if attrs.get("id"):
            self.ids.add(attrs["id"])
        if tag == "a" and attrs.get("name"):
            self.ids.add(attrs["name"])
        for key in ("href", "src"):
            if attrs.get(key) and not (tag == "link" and attrs.get("rel") == "canonical"):
                self.links.append(attrs[key])


def broken_links(out_dir):
    """The (page, link) pairs of ``out_dir``'s HTML pages whose target is missing."""
    out_dir = Path(out_dir)
    pages = {}
    for path in out_dir.rglob("*.html"):
        page = _Page()
        page.feed(path.read_text(encoding="utf-8"))
        pages[path.resolve()] = page
    broken = []
    for path, page in pages.items():
        for link in page.links:
            parts = urlsplit(link)
            if parts.scheme or parts.netloc or link.startswith(("mailto:", "data:", "javascript:")):
                continue                                    # external: not this check's business
            target = (path.parent / unquote(parts.path)).resolve() if parts.path else path
            if target.is_dir():
                target = target / "index.html"
            if not target.exists():
                broken.append((path.relative_to(out_dir.resolve()), link))
            elif parts.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else set()
                if unquote(parts.fragment) not in ids:
                    broken.append((path.relative_to(out_dir.resolve()), link))
    return broken


def _check(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    broken = broken_links(app.outdir)
    for page, link in broken:
        LOGGER.warning("internal link %r in %s does not resolve", link, page, type="internal_links")
    if broken:
        app.statuscode = 1                  # the build fails, whatever -W says


def setup(app):
    app.connect("build-finished", _check)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
