# jupyter-book 1.x configuration. Build from the repository root:
#   jupyter-book build . --config book/_config.yml --toc book/_toc.yml
title: "rlv-igc: integrated guidance and control of a reusable launch vehicle"
author: rlv-igc developers
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [".venv/*", "results/*", "**/.ipynb_checkpoints", "_build/*", "book/_build/*"]

execute:
  # Notebooks are stored with outputs; nbval re-executes and checks them in
  # the test suite, so the book renders the stored outputs.
  execute_notebooks: "off"

html:
  use_repository_button: false
  home_page_in_navbar: true

sphinx:
  config:
    html_static_path: ["book/_static"]
    # MathJax bundled from the npm package (book/_static/mathjax): no CDN.
    mathjax_path: "mathjax/tex-svg-full.js"
    html_show_sourcelink: false
    suppress_warnings: ["mystnb.unknown_mime_type"]
    # text/markdown cell outputs (e.g. Table 1 of notebooks/results) are parsed
    # as MyST, so that their tables and $math$ render.
    nb_render_markdown_format: "myst"
    # The book's own figure numbers, kept apart from the paper's "Fig. N".
    numfig_format: {"figure": "Book fig. %s.", "table": "Book table %s.", "code-block": "Listing %s.", "section": "Section %s"}
