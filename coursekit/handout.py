"""Handouts: a two-page PDF per lecture notebook and a PDF of the whole book, offline.

Page 1 of a handout is the notebook's title, its learning objectives and prerequisites and its
displayed equations (its inline formulas where it displays none); page 2 its key figure and
its questions for the room. The key figure is the first position of the notebook's slider
panel (or its first figure, where it has no slider); the questions are the lecture plan's
(``book/lecture.md``, the "ask" column of its plan at a glance) and the prompts of the
notebook's "Try this" items, without their hints. The notebook is executed first
(``COURSE_SMOKE=1`` in the environment executes it at the smoke size), and the pages are
printed by Debian's Chromium through Playwright, with every request that is not for a local
file refused. A page whose text would not fit is set in a smaller font until it does, so a
handout is two pages whatever its notebook holds.

The book's PDF is its one-page build (``coursekit.book``, builder ``singlehtml``) printed the
same way, with an outline of its headings, every Hint and Solution block open and long code
lines wrapped (paper can neither click nor scroll).
"""

from __future__ import annotations

import base64
import html
import re
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import jupytext
import nbformat
from nbclient import NotebookClient
from pypdf import PdfReader

from coursekit import BOOK_DIR, NOTEBOOK_DIR, book
from coursekit.student import DETAILS, TRY_THIS
from toytree.errors import UserError

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = ["--no-sandbox", "--headless", "--disable-gpu", "--disable-background-networking"]
MATHJAX = BOOK_DIR / "_vendor" / "mathjax" / "tex-svg.js"
DISPLAY_MATH = re.compile(r"\$\$(.+?)\$\$|(\\begin\{(align\*?|equation\*?)\}.+?\\end\{\3\})", re.S)
INLINE_MATH = re.compile(r"(?<![$\\])\$([^$\n]+?)\$(?!\$)")
SETTING = re.compile(r"^[^=]+=\s*[-\d.^{}]+$|^[-\d.^{}]+$")  # "b = 10", "10^{-3}": values
OBJECTIVES = "**Learning objectives.**"
WIDGET = "application/vnd.jupyter.widget-view+json"

STYLE = """
@page { size: A4; margin: 14mm; }
body { font-family: "DejaVu Sans", sans-serif; margin: 0; }
.page { height: 268mm; overflow: hidden; break-after: page; font-size: 11pt; }
.page:last-child { break-after: auto; }
h1 { font-size: 1.6em; margin: 0 0 0.4em; } h2 { font-size: 1.15em; margin: 0.8em 0 0.3em; }
.equation { margin: 0.35em 0; } .figure img { max-width: 100%; max-height: 150mm; }
li { margin: 0.15em 0; } footer { color: #555; font-size: 0.8em; margin-top: 0.6em; }
"""
# Shrinks a page's font until its content fits the page's box (MathJax has set the math).
FIT = """async () => {
    await MathJax.startup.promise;
    for (const page of document.querySelectorAll(".page")) {
        let size = 11;
        while (page.scrollHeight > page.clientHeight && size > 5) {
            size -= 0.5;
            page.style.fontSize = size + "pt";
        }
        if (page.scrollHeight > page.clientHeight) return false;
    }
    return true;
}"""
# Readies a page of the book for paper, once MathJax has set its math.
PRINT_BOOK = """async () => {
    await MathJax.startup.promise;
    for (const details of document.querySelectorAll("details")) details.open = true;
    const style = document.createElement("style");
    style.textContent = "pre { white-space: pre-wrap; overflow-wrap: anywhere; }";
    document.head.append(style);
    return true;
}"""


def markdown_html(text: str) -> str:
    """The little Markdown a handout shows (paragraphs, ``-`` lists, bold, code) as HTML;
    ``$...$`` is left for MathJax."""
    out = []
    for block in re.split(r"\n\s*\n", text.strip()):
        items = re.split(r"^- ", block, flags=re.M)
        inline = [format_inline(" ".join(item.split())) for item in items]
        if len(items) > 1:
            head = f"<p>{inline[0]}</p>" if inline[0] else ""
            out.append(head + "<ul>" + "".join(f"<li>{i}</li>" for i in inline[1:]) + "</ul>")
        else:
            out.append(f"<p>{inline[0]}</p>")
    return "\n".join(out)


def format_inline(text: str) -> str:
    text = html.escape(text, quote=False)
    text = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", text)
    return re.sub(r"`([^`]+)`", r"<code>\1</code>", text)


def lecture_questions(number: int) -> list[str]:
    """The lecture plan's questions for notebook ``number`` (its row of the plan at a
    glance), one per question mark."""
    for line in (BOOK_DIR / "lecture.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 4 and cells[1].startswith(f"notebook {number}:"):
            asked = re.findall(r"[^?]+\?", cells[3])
            return [q.strip()[0].upper() + q.strip()[1:] for q in asked]
    return []


def try_this_prompts(notebook: nbformat.NotebookNode) -> list[str]:
    """Each "Try this" item's prompt: its text before its Hint and Solution blocks."""
    for cell in notebook.cells:
        if cell.cell_type == "markdown" and TRY_THIS.search(cell.source):
            items = re.split(r"^\d+\. ", DETAILS.sub("", cell.source), flags=re.M)[1:]
            return [" ".join(item.split()) for item in items]
    return []


def key_figure(notebook: nbformat.NotebookNode) -> tuple[str, str] | None:
    """(MIME type, base64 data) of the slider panel's picture, else of the first figure."""
    outputs = [o for c in notebook.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    ranked = sorted(outputs, key=lambda o: WIDGET not in o.get("data", {}))
    for output in ranked:
        data = output.get("data", {})
        if "image/svg+xml" in data:
            svg = data["image/svg+xml"]
            svg = "".join(svg) if isinstance(svg, list) else svg
            return "image/svg+xml", base64.b64encode(svg.encode()).decode("ascii")
        if "image/png" in data:
            return "image/png", data["image/png"].replace("\n", "")
    return None


def handout_html(name: str, notebook: nbformat.NotebookNode) -> str:
    """The two pages of the executed ``notebook`` as one HTML document."""
    markdown = [c.source for c in notebook.cells if c.cell_type == "markdown"]
    opening = next((m for m in markdown if OBJECTIVES in m), None)
    if opening is None:
        raise UserError(f"notebooks/{name}.py has no {OBJECTIVES} cell under its title")
    title, _, objectives = opening.partition("\n")
    taught = [m for m in markdown if m is not opening and not TRY_THIS.search(m)]
    equations = [m.group(1) or m.group(2) for text in taught for m in DISPLAY_MATH.finditer(text)]
    if not equations:  # a notebook without displayed math: its inline formulas, not its symbols
        inline = (m for text in taught for m in INLINE_MATH.findall(text))
        formulas = (f for f in inline if re.search(r"[=^_\\]", f) and not SETTING.match(f))
        equations = list(dict.fromkeys(formulas))[:12]
    figure = key_figure(notebook)
    questions = lecture_questions(int(name[:2])) + try_this_prompts(notebook)
    page1 = (
        f"<h1>{format_inline(title.lstrip('# '))}</h1>{markdown_html(objectives)}"
        "<h2>Equations</h2>"
        + "".join(f'<div class="equation">$${e.strip()}$$</div>' for e in equations)
        + ("" if equations else "<p>This notebook displays no equation.</p>")
    )
    image = f'<img src="data:{figure[0]};base64,{figure[1]}">' if figure else "<p>No figure.</p>"
    page2 = (
        f'<h2>Key figure</h2><div class="figure">{image}</div><h2>Questions for the room</h2>'
        "<ol>" + "".join(f"<li>{format_inline(q)}</li>" for q in questions) + "</ol>"
        f"<footer>From notebooks/{name}.ipynb; run it for the live figure.</footer>"
    )
    return (
        '<!DOCTYPE html><html><head><meta charset="utf-8">'
        f"<title>{html.escape(name)}</title><style>{STYLE}</style><script>"
        'window.MathJax = {tex: {inlineMath: [["$", "$"]], displayMath: [["$$", "$$"]]}};'
        f'</script><script src="{MATHJAX.as_uri()}"></script></head><body>'
        f'<section class="page">{page1}</section><section class="page">{page2}</section>'
        "</body></html>"
    )


def execute(name: str) -> nbformat.NotebookNode:
    """The notebook ``name``, executed from its jupytext source in ``notebooks/``."""
    path = NOTEBOOK_DIR / f"{name}.py"
    if not path.is_file():
        raise UserError(f"no such notebook source: {path}")
    notebook = jupytext.read(path)
    client = NotebookClient(
        notebook,
        timeout=900,
        kernel_name="python3",
        resources={"metadata": {"path": str(NOTEBOOK_DIR)}},
    )
    client.execute()
    return notebook


def page_count(pdf: Path) -> int:
    """The number of pages of a PDF."""
    return len(PdfReader(pdf).pages)


def print_pdf(page, url: str, pdf: Path, fit: bool) -> None:
    """Open ``url`` in ``page`` (local files only) and print it to ``pdf``: a handout's pages
    fitted to A4 (``fit``), else a book page readied for paper, with an outline."""
    page.goto(url, wait_until="load", timeout=300_000)
    if not page.evaluate(FIT if fit else PRINT_BOOK):
        raise UserError(f"{url}: a page does not fit even at 5 pt")
    page.pdf(path=str(pdf), format="A4", print_background=True, outline=not fit, tagged=not fit)


def build(
    out: Path, names: tuple[str, ...], book_dir: Path | None = BOOK_DIR
) -> Iterator[tuple[Path, int, float]]:
    """Write ``out/NAME.pdf`` for each notebook and ``out/book.pdf``, the PDF of the book in
    ``book_dir`` (none if it is None); yields each PDF's path, page count and seconds
    (executing or building included)."""
    from playwright.sync_api import sync_playwright

    if book_dir is not None:
        book.require(book_dir)  # before the notebooks run, not after
    if not CHROMIUM.exists():
        raise UserError(f"{CHROMIUM} is not installed (run .ci/course-setup as root)")
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="course-handout-") as work, sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        page = browser.new_page()
        # Offline by construction: a request for anything but a local file is refused.
        page.route(re.compile(r"^(?!file:|data:|blob:)"), lambda route: route.abort())
        for name in names:
            start = time.perf_counter()
            source = Path(work) / f"{name}.html"
            source.write_text(handout_html(name, execute(name)))
            pdf = out / f"{name}.pdf"
            print_pdf(page, source.as_uri(), pdf, fit=True)
            yield pdf, page_count(pdf), time.perf_counter() - start
        if book_dir is not None:
            start = time.perf_counter()
            html = book.build(book_dir, Path(work) / "book", builder="singlehtml")
            print_pdf(page, html.as_uri(), out / "book.pdf", fit=False)
            yield out / "book.pdf", page_count(out / "book.pdf"), time.perf_counter() - start
        browser.close()
