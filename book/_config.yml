# The course book: `jupyter-book build book --warningiserror` (see book/README.md) builds it offline into
# book/_build/html with every warning an error. COURSE_SMOKE=1 executes the notebooks at smoke size.
title: "Inverse RL with expert bootstrapping"
author: "irl-bootstrap contributors"
copyright: "2025"
only_build_toc_files: true
exclude_patterns: ["_build", "README.md", "notebooks/*.ipynb", "**/.ipynb_checkpoints"]

execute:
  # Every build runs the notebooks again: a cache keyed on source text would hand a full build
  # the figures of an earlier smoke build (the mode is an environment variable, not source).
  execute_notebooks: force
  timeout: 600
  allow_errors: false

parse:
  myst_enable_extensions: [amsmath, dollarmath, colon_fence]

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_multitoc_numbering: false
  home_page_in_navbar: true

launch_buttons:
  notebook_interface: ""
  binderhub_url: ""
  colab_url: ""
  thebe: false

sphinx:
  config:
    # jupyter-book's list without sphinx_thebe (it needs Binder, and its inline config is
    # emitted twice, a script error on every page) and intersphinx (no network).
    extensions: [sphinx_togglebutton, sphinx_copybutton, myst_nb, jupyter_book, sphinx_comments,
                 sphinx_external_toc, sphinx_design, sphinx_book_theme, sphinx_jupyterbook_latex]
    # Offline: MathJax 3.2.2 (SVG output, no web fonts, so it also works from file://) ships in
    # _vendor (copied to _static); no intersphinx, no CDN widget scripts.
    mathjax_path: mathjax/tex-svg.js
    html_static_path: ["_vendor"]  # not "_static": jupyter-book would load every .js in it on every page
    nb_custom_formats:
      .py:
        - jupytext.reads
        - fmt: py:percent
    # Slider panels carry a PNG of their first figure; without a kernel that is what the page shows.
    nb_mime_priority_overrides:
      - ["html", "application/vnd.jupyter.widget-view+json", null]
    nb_ipywidgets_js: {}
    nb_execution_show_tb: true
    nb_execution_raise_on_error: true
    # Progress bars go to stderr; the book leaves them out (tests/course/test_notebooks.py checks
    # that no notebook writes anything else there).
    nb_output_stderr: remove
