"""The documentation site (docs/, issue 43): every section of the former one-page README lands on a page
anchor, and the built site's paper page carries its claims table and a figure."""

import html.parser
import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"

#: every heading of README.md before issue 43 (``git show 373f7d3:README.md``, code blocks left out) and the
#: page anchor its section moved to (GitHub / MyST slugs, as the README's own contents list linked them)
README_HEADINGS = {
    "mjxgait": "index.md#mjxgait",
    "Contents": "index.md#contents",
    "A first optimisation in Python": "getting-started.md#a-first-optimisation-in-python",
    "The command line and result folders": "command-line.md#the-command-line-and-result-folders",
    "The pipeline": "optimizers.md#the-pipeline",
    "Robots and simulation": "robots.md#robots-and-simulation",
    "Your own robot": "own-robot.md#your-own-robot",
    "rong2009: APSO on the Aibo ERS-7": "papers/rong2009.md#rong2009-apso-on-the-aibo-ers-7",
    "hornby2005: a steady-state EA on the Sony OPEN-R prototype and ERS-110":
        "papers/hornby2005.md#hornby2005-a-steady-state-ea-on-the-sony-open-r-prototype-and-ers-110",
    "niehaus2007: SPSO-2006 on the Kondo KHR-1 humanoid":
        "papers/niehaus2007.md#niehaus2007-spso-2006-on-the-kondo-khr-1-humanoid",
    "lima: stretched simulated annealing for a humanoid keyframe gait":
        "papers/lima.md#lima-stretched-simulated-annealing-for-a-humanoid-keyframe-gait",
    "kawai: freeze and release for a humanoid's two-hand throw":
        "papers/kawai.md#kawai-freeze-and-release-for-a-humanoids-two-hand-throw",
    "SPSO-2006 parity": "optimizers.md#spso-2006-parity",
    "Faults: what you see": "faults.md#faults-what-you-see",
    "Performance": "performance.md#performance",
    "Beyond one machine": "clusters.md#beyond-one-machine",
    "Development": "development.md#development",
}
PAPERS = ("rong2009", "hornby2005", "niehaus2007", "lima", "kawai")


def slug(title: str) -> str:
    """The anchor GitHub and MyST (``myst_heading_anchors``) give a heading: lower case, punctuation
    dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", title.strip().lower()).replace(" ", "-")


def headings(markdown: str) -> list[str]:
    """The Markdown headings of a page, code blocks left out."""
    out, fence = [], False
    for line in markdown.splitlines():
        if line.lstrip().startswith("```"):
            fence = not fence
        elif not fence and (m := re.match(r"^#{1,6} (.+)$", line)):
            out.append(m.group(1).strip())
    return out


@pytest.mark.parametrize("heading", list(README_HEADINGS))
def test_every_former_readme_heading_is_a_page_anchor(heading):
    page, anchor = README_HEADINGS[heading].split("#")
    path = DOCS / page
    assert path.is_file(), f"README section {heading!r}: no page {path}"
    found = {slug(h): h for h in headings(path.read_text())}
    assert anchor in found, f"README section {heading!r}: {page} has no heading #{anchor} (it has {sorted(found)})"
    assert slug(heading) == anchor


def test_the_index_maps_every_former_readme_section_to_its_anchor():
    """docs/index.md's table links each former section to its anchor; the build (-W) checks the links."""
    index = (DOCS / "index.md").read_text()
    for heading, target in README_HEADINGS.items():
        link = target.removeprefix("index.md")
        assert f"| {heading} | [" in index and f"]({link})" in index, (heading, link)


@pytest.mark.parametrize("paper", PAPERS)
def test_every_paper_page_shows_its_best_gait(paper):
    """Each paper page embeds the GIF of its best gait (``scripts/docs_gifs.py``), and the GIF is there."""
    text = (DOCS / "papers" / f"{paper}.md").read_text()
    assert f"](../_static/gifs/{paper}.gif)" in text
    assert (DOCS / "_static" / "gifs" / f"{paper}.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")


def test_every_page_is_in_a_toctree_and_the_readme_links_exist():
    index = (DOCS / "index.md").read_text()
    pages = sorted(p.relative_to(DOCS).with_suffix("").as_posix() for p in DOCS.rglob("*.md")
                   if not {"_build", "_generated", "notebooks", "api"} & set(p.relative_to(DOCS).parts))
    assert {f"papers/{p}" for p in PAPERS} <= set(pages)
    missing = [p for p in pages if p != "index" and f"\n{p}\n" not in index]
    assert not missing, f"pages in no toctree of docs/index.md: {missing}"
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 250
    unclosed = [p for p in [ROOT / "README.md", *DOCS.glob("*.md"), *DOCS.glob("papers/*.md")]
                if sum(line.lstrip().startswith("```") for line in p.read_text().splitlines()) % 2]
    assert not unclosed, f"a code block left open: {unclosed}"
    for target in re.findall(r"\]\(((?:docs|models)/[^)#]+)(?:#([^)]+))?\)", readme):
        path, anchor = ROOT / target[0], target[1]
        assert path.is_file(), target
        if anchor:
            assert anchor in {slug(h) for h in headings(path.read_text())}, target
    for paper in PAPERS:
        assert f"(docs/papers/{paper}.md)" in readme


# --- the built site ----------------------------------------------------------------------------------------

class _Page(html.parser.HTMLParser):
    """Tables (rows of cell texts) and image sources of an HTML page's main content."""

    def __init__(self):
        super().__init__()
        self.tables, self.images, self._cell = [], [], None

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.tables.append([])
        elif tag == "tr" and self.tables:
            self.tables[-1].append([])
        elif tag in ("td", "th") and self.tables:
            self._cell = []
        elif tag == "img":
            self.images.append(dict(attrs))

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.tables[-1][-1].append(" ".join("".join(self._cell).split()))
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def _sources() -> list[pathlib.Path]:
    return ([*DOCS.glob("*.md"), *DOCS.glob("papers/*.md"), DOCS / "conf.py", ROOT / "models" / "README.md"]
            + list((ROOT / "notebooks").glob("*.ipynb")) + list((ROOT / "mjxgait").rglob("*.py")))


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> pathlib.Path:
    """docs/_build/html when it is newer than every source (``make docs`` just ran, as in .ci/run),
    else a fresh build into a temporary folder (about a minute on a 2-core CPU)."""
    pytest.importorskip("myst_nb", reason="the docs extra (pip install -e '.[docs]') builds the site")
    built = DOCS / "_build" / "html" / "index.html"
    if built.is_file() and built.stat().st_mtime > max(p.stat().st_mtime for p in _sources()):
        return built.parent
    out = tmp_path_factory.mktemp("site")
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", str(DOCS), str(out),
                           "-d", str(out / ".doctrees")], capture_output=True, text=True, cwd=ROOT,
                          env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=900)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return out


@pytest.mark.slow
def test_the_hornby2005_page_has_its_claims_table_and_a_figure(site):
    from mjxgait.papers.hornby2005 import analysis, records

    page = _Page()
    page.feed((site / "papers" / "hornby2005.html").read_text())
    claims = [t for t in page.tables if t and t[0][:1] == ["claim"]]
    assert len(claims) == 1, [t[0] for t in page.tables]
    rows = claims[0][1:]
    assert len(rows) == 10 and [r[0].split(")")[0] for r in rows] == [f"({i}" for i in range(1, 11)]
    block = analysis.readme_text(records.load_runs(ROOT / analysis.DECISIVE))
    stored = [line.rstrip(" |").split("|")[-1].strip().strip("*") for line in block.splitlines() if line.startswith("| (")]
    assert [r[-1] for r in rows] == stored  # the verdicts the stored runs give, as rendered
    figures = [i for i in page.images if "_images/hornby2005-" in i.get("src", "")]
    assert figures and all((site / "papers" / i["src"]).resolve().is_file() for i in figures)
    assert (site / "notebooks" / "hornby2005.html").is_file()
    cli = (site / "cli-reference.html").read_text()
    assert all(f"mjxgait {c}" in cli for c in ("run", "sweep", "compare", "study", "report", "render"))
    assert (site / "api" / "mjxgait.loop.html").is_file()
