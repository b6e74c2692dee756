"""Headless Chromium over the DevTools protocol, and the checks of a rendered book page.

Only the standard library: Chromium is started with ``--remote-debugging-pipe``
and reads NUL-terminated JSON commands on fd 3 and writes replies and events
on fd 4. :class:`Chromium` opens one page target, navigates it, waits for
the load event, for MathJax to finish typesetting (``MathJax.startup.promise``)
and for every image, then evaluates :data:`CHECK_JS` in the page.

The checks (each one shown failing on a broken page in
``tests/test_book_browser.py``):

* every ``<img>`` has loaded: ``complete && naturalWidth > 0``;
* no unrendered TeX: no text node outside MathJax's output (``mjx-container``)
  and outside code (``pre``, ``code``, highlighted blocks) contains ``$``,
  ``\\(``, ``\\[`` or a TeX control word such as ``\\lambda``, ``\\frac``,
  ``\\begin``;
* no MathJax error node (``data-mjx-error``, ``merror``);
* no code cut off: no visible code block of a cell's input or a listing is
  wider than its box (``scrollWidth > clientWidth``) at the window's width
  (1280 px by default); the outputs are not checked;
* no plumbing first: the first code cell the reader sees (cells tagged
  ``hide-input``/``remove-input`` are not seen) has no import statement;
* every figure numbered, captioned and cited: every ``<img>`` of the page's
  content (a cell's output, a ``glue:figure`` or a ``{figure}``) sits in a
  ``<figure>`` whose ``<figcaption>`` carries a figure number ("Fig. N",
  the book's "Book fig. N."), and the page links to each numbered figure
  (``{numref}``) from outside the figure itself;
* no figure text too small as shown: the style's smallest text (9 pt, tick
  labels and legends) of every PNG figure, drawn at the dpi its file records
  and scaled to the width the page shows it at, reads at 7 pt or more
  (:func:`shown_text_pt`); a figure drawn too wide for the page column fails;
* every internal ``<a href>`` resolves to a built file, its ``#fragment``
  is an id in that file, and the target holds what the link text names
  (:func:`named_items`, :func:`holds_item`): a link whose text names a
  paper item ("Fig. 2(a)", "Fig. 4(d)", "Table 1", "Lemma 2", "eq. (34)",
  "Sect. 4") must land on a section -- the element of the fragment, or the
  whole page without a fragment -- whose visible text names that item too.
  A link in the last column of a table whose first header is "paper item"
  (the status page) claims the item of its row's first cell as well.
"""

import json
import os
import re
import select
import subprocess
import time
from pathlib import Path
from urllib.parse import unquote, urlsplit

#: Run in the page after load: waits for MathJax and the images, returns the findings.
CHECK_JS = r"""
(async () => {
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    await MathJax.startup.promise;
  }
  for (const img of document.images) if (img.loading === 'lazy') img.loading = 'eager';  // load all now
  await Promise.all(Array.from(document.images).map(img => img.complete ? null :
    new Promise(r => { img.addEventListener('load', r); img.addEventListener('error', r); })));
  const out = {title: document.title, n_math: document.querySelectorAll('mjx-container').length,
               mathjax: !!(window.MathJax && MathJax.startup), images: [], tex: [], math_errors: [],
               links: []};
  for (const img of document.images) {
    if (!(img.complete && img.naturalWidth > 0)) out.images.push(img.getAttribute('src'));
  }
  const SKIP = new Set(['MJX-CONTAINER', 'PRE', 'CODE', 'SCRIPT', 'STYLE', 'TEXTAREA', 'KBD', 'SAMP']);
  const skipped = n => {
    for (let e = n.parentElement; e; e = e.parentElement) {
      if (SKIP.has(e.tagName) || e.classList.contains('highlight')) return true;
    }
    return false;
  };
  const TEX = /\$|\\[()\[\]]|\\[A-Za-z]+/;
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  while (walker.nextNode()) {
    const n = walker.currentNode, s = n.nodeValue, m = s.match(TEX);
    if (m && !skipped(n)) {
      const i = Math.max(0, m.index - 60);
      out.tex.push(s.slice(i, m.index + 60).replace(/\s+/g, ' '));
    }
  }
  for (const e of document.querySelectorAll('[data-mjx-error], merror, mjx-merror, [data-mml-node="merror"]')) {
    out.math_errors.push((e.getAttribute('data-mjx-error') || e.textContent || '').slice(0, 200));
  }
  // Code cut off at the page's right edge: a code block of a cell's input (or a
  // listing) that the reader sees and that is wider than its box.
  out.cut_code = [];
  const seen = e => !!(e.offsetParent || e.getClientRects().length) && !e.closest('details:not([open])');
  for (const pre of document.querySelectorAll('div.cell_input pre, div.highlight pre')) {
    if (pre.closest('div.cell_output') || !seen(pre)) continue;
    if (pre.scrollWidth > pre.clientWidth + 1) {
      const widest = pre.innerText.split('\n').reduce((a, b) => b.length > a.length ? b : a, '');
      out.cut_code.push({width: pre.scrollWidth, box: pre.clientWidth, line: widest.slice(0, 120)});
    }
  }
  // The first code cell the reader sees (hide-input/remove-input cells are not seen):
  // it must not be plumbing (an import).
  out.first_cell = null;
  for (const cell of document.querySelectorAll('div.cell')) {
    const pre = cell.querySelector('div.cell_input pre');
    if (pre && seen(pre)) { out.first_cell = pre.innerText; break; }
  }
  // Figures: every image of the content sits in a <figure> with a numbered <figcaption>,
  // and each numbered figure is linked to from the page outside itself ({numref}).
  out.figures = {images: 0, numbered: 0, ids: [], uncaptioned: [], unreferenced: [], sizes: []};
  const content = document.querySelector('article.bd-article') || document.querySelector('main')
    || document.body;
  const FIGNUM = /\bfig\.\s*\d+/i;
  const number = fig => {
    const cap = fig && fig.querySelector(':scope > figcaption');
    const num = cap && cap.querySelector('.caption-number');
    return num && FIGNUM.test(num.innerText) ? num.innerText.trim() : null;
  };
  for (const img of content.querySelectorAll('img')) {
    out.figures.images += 1;
    out.figures.sizes.push({src: img.getAttribute('src') || '', natural: img.naturalWidth,
                            shown: img.getBoundingClientRect().width});
    if (!number(img.closest('figure'))) {
      out.figures.uncaptioned.push((img.getAttribute('src') || '').slice(0, 120));
    }
  }
  for (const fig of content.querySelectorAll('figure')) {
    const n = number(fig);
    if (!n) continue;
    out.figures.numbered += 1;
    out.figures.ids.push(fig.id || null);
    const cited = fig.id && Array.from(content.querySelectorAll('a[href]')).some(a =>
      !fig.contains(a) && a.getAttribute('href').endsWith('#' + fig.id));
    if (!cited) out.figures.unreferenced.push(`${n.replace(/[.\s]+$/, '')} (#${fig.id || '?'})`);
  }
  // A link in the last column of a table headed "paper item" claims the row's item.
  const claim = a => {
    const td = a.closest('td'), table = a.closest('table');
    if (!td || !table) return '';
    const head = table.querySelector('thead th, tr th');
    if (!head || !/paper item/i.test(head.innerText)) return '';
    const row = td.parentElement;
    return td === row.cells[row.cells.length - 1] ? row.cells[0].innerText.trim() : '';
  };
  for (const a of document.querySelectorAll('a[href]')) {
    out.links.push({href: a.getAttribute('href'), text: a.innerText.replace(/\s+/g, ' ').trim(),
                    claim: claim(a)});
  }
  return out;
})()
"""

#: Visible text of the page and of the elements with the given ids (null when absent;
#: for the empty ``<span id>`` of a label, the section it opens or the element after it).
TEXTS_JS = r"""
((ids) => {
  const out = {page: document.body.innerText, ids: {}};
  for (const id of ids) {
    let e = document.getElementById(id);
    if (!e) { out.ids[id] = null; continue; }
    // a label is an empty <span id>: the first child of its section (the section is
    // the target), or just before the element it labels
    if (!e.innerText.trim() && e.parentElement && e.parentElement.firstElementChild === e
        && e.parentElement.tagName === 'SECTION') e = e.parentElement;
    while (!e.innerText.trim() && e.nextElementSibling) e = e.nextElementSibling;
    out.ids[id] = e.innerText;
  }
  return out;
})(%s)
"""


class BrowserError(RuntimeError):
    """Chromium did not answer, or a page did not load."""


def chromium_args(exe, profile):
    """The command line: headless, sandbox and GPU off, no network services."""
    return [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--allow-file-access-from-files", f"--user-data-dir={profile}", "--remote-debugging-pipe",
            "about:blank"]


class Chromium:
    """One headless Chromium driven over ``--remote-debugging-pipe``; a context manager.

    Parameters
    ----------
    exe : str
        Path of the chromium executable.
    profile : path
        A fresh user-data directory.
    window : (int, int)
        Viewport width and height, CSS px.
    """

    def __init__(self, exe, profile, window=(1280, 2400), timeout=120.0):
        self.timeout = timeout
        self.window = window
        to_child_r, self._w = os.pipe()
        self._r, from_child_w = os.pipe()

        def _fds():  # in the child: fd 3 reads our commands, fd 4 carries its replies
            a, b = os.dup(to_child_r), os.dup(from_child_w)  # above 4: no clash with 3, 4
            os.dup2(a, 3)  # dup2 makes 3 and 4 inheritable
            os.dup2(b, 4)

        self.proc = subprocess.Popen(chromium_args(exe, profile), stdin=subprocess.DEVNULL,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                     preexec_fn=_fds, close_fds=False)
        os.close(to_child_r)
        os.close(from_child_w)
        self._buf = b""
        self._id = 0
        self._events = []
        target = self._call("Target.createTarget", url="about:blank")["targetId"]
        self.session = self._call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        self.send("Page.enable")
        self.send("Runtime.enable")
        self.send("Emulation.setDeviceMetricsOverride", width=window[0], height=window[1],
                  deviceScaleFactor=1, mobile=False)

    # ---------------------------------------------------------------- protocol
    def _read_message(self, deadline):
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self._r], [], [], left)[0]:
                raise BrowserError(f"chromium did not answer within {self.timeout:g} s")
            chunk = os.read(self._r, 1 << 16)
            if not chunk:
                err = self.proc.stderr.read().decode(errors="replace")[-2000:] if self.proc.poll() is not None else ""
                raise BrowserError(f"chromium closed the DevTools pipe: {err}")
            self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def _call(self, method, session=None, **params):
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params}
        if session:
            msg["sessionId"] = session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + self.timeout
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise BrowserError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self._events.append(reply)

    def send(self, method, **params):
        """A DevTools command in the page's session; returns its result."""
        return self._call(method, session=self.session, **params)

    def _wait_event(self, name):
        deadline = time.monotonic() + self.timeout
        while True:
            for i, ev in enumerate(self._events):
                if ev.get("method") == name:
                    del self._events[: i + 1]
                    return ev
            self._events.clear()
            self._events.append(self._read_message(deadline))

    def evaluate(self, expression):
        """Evaluate JavaScript in the page (promises awaited); returns the value."""
        res = self.send("Runtime.evaluate", expression=expression, awaitPromise=True, returnByValue=True,
                        timeout=int(self.timeout * 1000))
        if "exceptionDetails" in res:
            raise BrowserError(f"script failed: {res['exceptionDetails']}")
        return res["result"].get("value")

    # ---------------------------------------------------------------- pages
    def open(self, url):
        """Navigate to ``url`` and wait for its load event."""
        self._events.clear()
        res = self.send("Page.navigate", url=url)
        if res.get("errorText"):
            raise BrowserError(f"{url}: {res['errorText']}")
        self._wait_event("Page.loadEventFired")

    def check(self, url):
        """Open ``url`` and run :data:`CHECK_JS`; returns its findings (a dict).

        Each figure's entry of ``findings["figures"]["sizes"]`` gets the ``dpi``
        its PNG file records (None for another format or a remote image).
        """
        self.open(url)
        found = self.evaluate(CHECK_JS)
        for size in found.get("figures", {}).get("sizes", []):
            size["dpi"] = image_dpi(url, size["src"])
        return found

    def texts(self, url, ids):
        """Visible text of the page ``url`` and of its elements ``ids`` (None when absent)."""
        self.open(url)
        self.evaluate(CHECK_JS)  # MathJax done, as a reader sees it
        return self.evaluate(TEXTS_JS % json.dumps(list(ids)))

    def screenshot(self, url, path, anchor=None):
        """PNG of the viewport of ``url`` scrolled to the element ``anchor`` (an id), after MathJax.

        The page is scrolled to 100 px above the element: the theme's sticky header
        (about 60 px) would hide its top otherwise.
        """
        import base64

        self.check(url)
        if anchor is not None:
            found = self.evaluate(
                "(() => { const e = document.getElementById(%s); if (!e) return false;"
                " window.scrollTo(0, e.getBoundingClientRect().top + window.scrollY - 100); return true; })()"
                % json.dumps(anchor))
            if not found:
                raise BrowserError(f"{url}: no element with id {anchor!r} to screenshot")
        self.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
        data = self.send("Page.captureScreenshot", format="png")
        Path(path).write_bytes(base64.b64decode(data["data"]))
        return Path(path)

    def close(self):
        try:
            self._call("Browser.close")
        except (BrowserError, OSError):
            pass
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        for fd in (self._r, self._w):
            try:
                os.close(fd)
            except OSError:
                pass
        self.proc.stderr.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# -------------------------------------------------------------------- rendering verdict

def render_problems(findings):
    """The rendering defects in the findings of :meth:`Chromium.check`, as sentences."""
    out = [f"image did not load: {src}" for src in findings["images"]]
    out += [f"unrendered TeX in text: ...{t}..." for t in findings["tex"]]
    out += [f"MathJax error: {e}" for e in findings["math_errors"]]
    out += [f"code cut off at the right edge ({c['width']} px in a {c['box']} px box): {c['line']}"
            for c in findings.get("cut_code", [])]
    figs = findings.get("figures", {})
    out += [f"figure without a numbered caption: {src}" for src in figs.get("uncaptioned", [])]
    for size in figs.get("sizes", []):
        pt = shown_text_pt(size)
        if pt is not None and pt < MIN_SHOWN_PT:
            out.append(f"figure text too small as shown: its {STYLE_SMALLEST_PT:g}-pt text reads at "
                       f"{pt:.1f} pt ({size['natural']} px drawn at {size['dpi']:.0f} dpi, shown "
                       f"{size['shown']:.0f} px wide): {size['src']}")
    out += [f"figure not referred to by its number in the text: {f}"
            for f in figs.get("unreferenced", [])]
    first = findings.get("first_cell")
    if first and IMPORT_LINE.search(first):
        line = IMPORT_LINE.search(first).group(0).strip()
        out.append(f"the first visible code cell is plumbing (an import): {line}")
    return out


#: The smallest text of the book's style (``rlv_igc.mplstyle``: tick labels and legends), pt.
STYLE_SMALLEST_PT = 9.0

#: The smallest size that text of a figure may read at as shown in the page, pt.
MIN_SHOWN_PT = 7.0


def shown_text_pt(size):
    """The size in pt at which the style's smallest text reads as the figure is shown.

    A ``STYLE_SMALLEST_PT`` font drawn at ``dpi`` is ``pt / 72 * dpi`` image px tall; the
    page scales the image by ``shown / natural`` and a CSS pt is 96 / 72 px. None when the
    image records no dpi or did not load.
    """
    if not size.get("dpi") or not size.get("natural"):
        return None
    return STYLE_SMALLEST_PT * size["dpi"] / 96.0 * size["shown"] / size["natural"]


def image_dpi(page_url, src):
    """The dpi a PNG image of the page ``page_url`` (a ``file://`` URI) records, or None."""
    from urllib.parse import urljoin

    target = urlsplit(urljoin(page_url, src))
    if target.scheme != "file" or not target.path.lower().endswith(".png"):
        return None
    try:
        from PIL import Image

        with Image.open(unquote(target.path)) as im:
            dpi = im.info.get("dpi")
    except OSError:
        return None
    return float(dpi[0]) if dpi else None


#: A Python import statement at the start of a line of code.
IMPORT_LINE = re.compile(r"^[ \t]*(?:import\s+\w|from\s+[\w.]+\s+import\s).*$", re.M)


# -------------------------------------------------------------------- links

_PANEL = r"(?:\d+(?:\s*\([a-f]\)|[a-f]\b)?|\([a-f]\))"
_FIG = re.compile(r"\bFigs?\.\s*(%s(?:\s*(?:,|and|–|-)\s*%s)*)" % (_PANEL, _PANEL))
_OTHER = re.compile(r"\b(Table|Lemma|Theorem|Remark|Sect\.)\s*(\d+)|\beqs?\.\s*\((\d+)\)")


def _fig_items(listing):
    """("Fig.", n, panel) of one listing such as "2(a), 2(b)", "4(a)–(c)" or "2–5"."""
    items, num, prev, rng, bare = [], None, None, False, False
    for t in re.findall(r"\d+|[a-f]|[–-]", listing.replace("and", ",")):
        if t in "–-":
            rng = True
        elif t.isdigit():
            if bare and rng:
                items += [("Fig.", k, None) for k in range(num + 1, int(t))]
            elif bare:
                pass
            num, prev, rng, bare = int(t), None, False, True
            items.append(("Fig.", num, None))
        else:
            if rng and prev:
                items += [("Fig.", num, chr(c)) for c in range(ord(prev) + 1, ord(t))]
            items.append(("Fig.", num, t))
            prev, rng, bare = t, False, False
    return items


def named_items(text):
    """Paper items a text names: ``("Fig.", 2, "a")``, ``("Fig.", 1, None)``, ``("Table", 1, None)``.

    "Fig. 2(a), 2(b)", "Fig. 2a, 2b", "Fig. 2 (a), (b)" and "Fig. 4(a)–(c)"
    all name the panels one by one (a panel letter without a number belongs
    to the last number named); "Figs. 2–5" names Figs. 2, 3, 4 and 5;
    ``eq. (34)`` gives ``("eq.", 34, None)``. A figure named with panels
    is not also listed bare.

    >>> named_items("Fig. 2(a), 2(b) and Table 1")
    [('Fig.', 2, 'a'), ('Fig.', 2, 'b'), ('Table', 1, None)]
    >>> named_items("Paper's Fig. 2 (a), (b): update time")
    [('Fig.', 2, 'a'), ('Fig.', 2, 'b')]
    >>> named_items("Fig. 4(a)–(c), Figs. 2–3, eq. (34)")
    [('Fig.', 4, 'a'), ('Fig.', 4, 'b'), ('Fig.', 4, 'c'), ('Fig.', 2, None), ('Fig.', 3, None), ('eq.', 34, None)]
    """
    items = []
    for m in _FIG.finditer(text):
        items += _fig_items(m.group(1))
    for m in _OTHER.finditer(text):
        if m.group(3):
            items.append(("eq.", int(m.group(3)), None))
        else:
            items.append((m.group(1), int(m.group(2)), None))
    with_panels = {(k, n) for k, n, p in items if p}
    return [it for it in dict.fromkeys(items) if it[2] or (it[0], it[1]) not in with_panels]


def holds_item(text, item):
    """True when ``text`` names ``item`` (see :func:`named_items`) itself.

    A figure panel is held when the text names that figure with that panel,
    in any of the forms of :func:`named_items`.
    """
    held = named_items(text) + _expand_fig_panels(text, item[1])
    return item in held or (item[2] is None and any(h[:2] == item[:2] for h in held))


def _expand_fig_panels(text, num):
    # "Fig. 4: (a) heat rate, ... (d) the control moments": panels listed after "Fig. N:"
    out = []
    for m in re.finditer(r"\bFigs?\.\s*%d\s*:((?:[^.]|\.\d)*)" % num, text):
        out += [("Fig.", num, p) for p in re.findall(r"\(([a-f])\)", m.group(1))]
    return out


def internal_link_target(root, page, href):
    """(target file, fragment) of an internal ``href`` on ``page`` (both under ``root``); None if external."""
    parts = urlsplit(href)
    if parts.scheme in ("http", "https", "mailto", "javascript", "data") or parts.netloc:
        return None
    if parts.scheme == "file":
        target = Path(unquote(parts.path))
    elif parts.path:
        target = (Path(page).parent / unquote(parts.path)).resolve()
    else:
        target = Path(page).resolve()
    if target.is_dir():
        target = target / "index.html"
    return target, unquote(parts.fragment)


def link_problems(chromium, root, pages_links):
    """Dead files, dead anchors and links that do not hold what they name.

    Parameters
    ----------
    chromium : Chromium
    root : Path
        The built HTML directory.
    pages_links : dict
        page file -> list of ``{"href", "text"}`` (from :meth:`Chromium.check`).

    Returns
    -------
    list of str
        One sentence per defect.
    """
    root = Path(root).resolve()
    problems, wanted = [], {}
    for page, links in pages_links.items():
        for link in links:
            t = internal_link_target(root, page, link["href"])
            if t is None:
                continue
            target, frag = t
            if not target.is_file():
                problems.append(f"{Path(page).name}: link {link['text']!r} -> {link['href']}: no file {target}")
                continue
            wanted.setdefault(target, []).append((page, link, frag))
    for target, uses in wanted.items():
        if target.suffix != ".html":
            continue
        ids = sorted({frag for _, _, frag in uses if frag})
        texts = chromium.texts(target.as_uri(), ids)
        for page, link, frag in uses:
            where = f"{Path(page).name}: link {link['text']!r} -> {link['href']}"
            if frag and texts["ids"].get(frag) is None:
                problems.append(f"{where}: no element with id {frag!r} in {target.name}")
                continue
            held = texts["ids"][frag] if frag else texts["page"]
            for item in named_items(link["text"] + " ; " + link.get("claim", "")):
                if not holds_item(held, item):
                    label = f"{item[0]} {item[1]}" + (f"({item[2]})" if item[2] else "")
                    problems.append(f"{where}: the target does not name {label}")
    return problems
