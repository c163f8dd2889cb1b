"""The built book in Debian's Chromium: every chapter renders, math is typeset, figures load."""

from __future__ import annotations

import re

from playwright.sync_api import sync_playwright

from tests.helpers.course_build import built_book_html, chapter_pages, launch_chromium

# Every chapter has math; every toy notebook has figures (the MuJoCo one has a figure only when
# an expert is shipped for its live run).
PROSE_JS = """() => {
    const article = document.querySelector('article').cloneNode(true);
    article.querySelectorAll('pre, code, mjx-container, script, .cell_output')
        .forEach(e => e.remove());
    return article.textContent;
}"""
OVERFLOWING_DISPLAYS_JS = """() => Array.from(document.querySelectorAll('article div.math'))
    .filter(d => { const svg = d.querySelector('mjx-container svg');
                   return svg && svg.getBoundingClientRect().width
                                 > d.getBoundingClientRect().width + 1; }).length"""
TOY_NOTEBOOKS = {
    "notebooks/01_irl_on_a_tree",
    "notebooks/02_erb",
    "notebooks/03_eqb",
    "notebooks/04_shaky_hands",
    "notebooks/05_branching",
}


def test_every_chapter_renders_with_typeset_math_and_loaded_figures():
    html = built_book_html()
    with sync_playwright() as playwright:
        browser = launch_chromium(playwright)
        page = browser.new_page(viewport={"width": 1280, "height": 900})  # a laptop screen
        remote_requests: list[str] = []
        page_errors: list[str] = []
        page.on(
            "request",
            lambda r: None
            if r.url.startswith(("file:", "data:", "blob:"))
            else remote_requests.append(r.url),
        )
        page.on("pageerror", lambda e: page_errors.append(str(e)))
        for name in chapter_pages():
            page.goto((html / f"{name}.html").as_uri())
            title = page.locator("article h1").first.inner_text()
            assert title.strip(), name
            page.wait_for_function("() => window.MathJax?.startup?.promise")
            page.evaluate("() => MathJax.startup.promise")
            typeset = page.locator("article mjx-container svg").count()
            raw = page.locator("article .math").evaluate_all(
                "els => els.filter(e => !e.querySelector('mjx-container')).length"
            )
            assert typeset > 0 and raw == 0, (name, typeset, raw)
            # no TeX errors: CHTML output marks them mjx-merror, SVG output g[data-mml-node=merror]
            errors = page.locator('article mjx-merror, article g[data-mml-node="merror"]')
            assert errors.count() == 0, name
            # no TeX left as text: the prose, without code and typeset math, has no $ or \macro
            prose = page.evaluate(PROSE_JS)
            leftovers = re.findall(r"\$|\\[A-Za-z]+", prose)
            assert leftovers == [], (name, leftovers[:5])
            assert page.evaluate(OVERFLOWING_DISPLAYS_JS) == 0, f"{name}: an equation overflows"
            images = page.evaluate(
                "() => Array.from(document.querySelectorAll('article img'))"
                ".map(i => [i.getAttribute('src'), i.complete && i.naturalWidth > 0])"
            )
            if name in TOY_NOTEBOOKS:
                assert images, f"{name} shows no figure"
            assert all(ok for _, ok in images), (name, images)
        browser.close()
    assert remote_requests == []
    assert page_errors == []
