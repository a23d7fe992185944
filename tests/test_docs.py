"""The documentation site's own checks: the internal link checker the build runs, and the README's
links into the pages (files and headings)."""
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))
from internal_links import broken_links  # noqa: E402 - docs/_ext is not a package


def test_the_link_checker_finds_missing_pages_and_anchors(tmp_path):
    """A link to a missing page or to an id a page lacks is reported; links that resolve, external
    links and in-page anchors that exist are not."""
    (tmp_path / "sub").mkdir()
    (tmp_path / "index.html").write_text(
        '<a href="sub/page.html#here">ok</a><a href="sub/gone.html">gone</a><a href="#top">ok</a>'
        '<a href="sub/page.html#nowhere">bad anchor</a><a href="https://example.org/x.html">external</a>'
        '<img src="_images/missing.png"><div id="top"></div>')
    (tmp_path / "sub" / "page.html").write_text('<h1 id="here">x</h1><a href="../index.html#top">back</a>')
    assert sorted(link for _, link in broken_links(tmp_path)) == [
        "_images/missing.png", "sub/gone.html", "sub/page.html#nowhere"]


def _slug(heading: str) -> str:
    """A heading's anchor as GitHub (and MyST) make it: lower case, punctuation dropped, spaces to '-'."""
    text = re.sub(r"[`*]", "", heading.strip().lower())
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def test_the_readmes_links_into_the_docs_resolve():
    """Every docs/ link of the README names a page that exists and, with a fragment, one of its headings."""
    readme = (ROOT / "README.md").read_text()
    links = re.findall(r"\]\((docs/[^)#\s]+)(#[^)\s]+)?\)", readme)
    assert len(links) >= 10
    for page, fragment in links:
        assert (ROOT / page).is_file(), page
        if fragment:
            headings = re.findall(r"^#{1,6} (.+)$", (ROOT / page).read_text(), flags=re.MULTILINE)
            assert fragment[1:] in {_slug(h) for h in headings}, (page, fragment)
