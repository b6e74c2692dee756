"""The committed campaigns of the robust-guidance chapter (issue 18): what each one flies.

Beyond the paper. Every Case 1 store with full dispersions flies the draws
of the committed ``case1-online`` campaign (seed 20261213, the same
indices), so each of its runs is paired with the run of the same index in
the others; these stores differ in the flight software only.
``case1-paper-robust`` draws the paper's uncertainty classes and
``case2-robust`` flies Case 2, each with the same seed. ``case1-robust`` is the package's
default scheme (on-board estimates of ``K_L, K_D`` in the re-plans, the
density-driven limits planned against the highest density the sensing
allows, the sensed-load limiter between re-solves, the terminal feedback
down to the ``h_f`` crossing); each ablation (:data:`ABLATIONS`) switches one
part off, on the first 50 draws, and ``case1-robust-nav`` switches the
navigation error on.

:data:`ROBUST_CAMPAIGNS` is the one list: ``notebooks/robust_campaign.ipynb``
shows it, ``tests/test_robust_campaign.py`` checks each store against its
settings, and the flags are the command lines that fly them again
(``python -m rlv_igc campaign --out DIR/NAME --workers 2 FLAGS``).
"""

from rlv_igc.campaign.dispersion import Dispersion
from rlv_igc.campaign.runner import CampaignSpec

__all__ = ["ROBUST_CAMPAIGNS", "BASELINE_STORE", "ABLATIONS", "TAIL_STORE", "command_line"]

#: The store every robust campaign is paired with: the scheme before issue 18.
BASELINE_STORE = "case1-online"

#: The default scheme's settings (what ``python -m rlv_igc campaign`` flies): those of
#: :class:`~rlv_igc.campaign.CampaignSpec` itself.
_DEFAULT = {k: getattr(CampaignSpec(1), k) for k in
            ("case", "estimator", "terminal", "path_protection", "density_uncertainty",
             "navigation_error")}


def _entry(label, flags, runs, **changes):
    return {"label": label, "flags": ["--runs", str(runs), *flags],
            "settings": {**_DEFAULT, "runs": runs, **changes}}


#: ``{name: {"label", "flags", "settings"}}``: the chapter's label, the CLI flags, and the
#: :class:`~rlv_igc.campaign.CampaignSpec` attributes its ``campaign.json`` must read back as.
ROBUST_CAMPAIGNS = {
    "case1-robust": _entry("default scheme, full dispersions", [], 200),
    "case1-robust-no-estimator": _entry("without the estimator", ["--estimator", "off"], 50,
                                        estimator=False),
    "case1-robust-hold": _entry("without the terminal feedback (last plan held)",
                                ["--terminal", "hold"], 50, terminal="hold"),
    "case1-robust-no-protection": _entry("without the sensed-load limiter",
                                         ["--path-protection", "off"], 50, path_protection=False),
    "case1-robust-density0": _entry("without the density allowance (u = 0)",
                                    ["--density-uncertainty", "0"], 50, density_uncertainty=0.0),
    "case1-paper-robust": _entry("default scheme, the paper's uncertainty classes only",
                                 ["--dispersion", "paper"], 50, dispersion=Dispersion.paper()),
    "case2-robust": _entry("default scheme, Case 2 (retargeting), full dispersions",
                           ["--case", "2"], 100, case=2),
    "case1-robust-nav": _entry("default scheme with the navigation error on",
                               ["--navigation-error", "on"], 50, navigation_error=True),
}

#: The ablations of ``case1-robust``: ``{store: the part it switches off}``.
ABLATIONS = {
    "case1-robust-no-estimator": "on-board estimates of K_L, K_D",
    "case1-robust-hold": "terminal feedback",
    "case1-robust-no-protection": "sensed-load limiter",
    "case1-robust-density0": "density allowance",
}


def command_line(name, out="DIR"):
    """The command that flies store ``name`` again (a string).

    Examples
    --------
    >>> command_line("case1-robust-hold")
    'python -m rlv_igc campaign --out DIR/case1-robust-hold --workers 2 --runs 50 --terminal hold'
    """
    if name not in ROBUST_CAMPAIGNS:
        raise KeyError(f"no robust campaign {name!r}; known: {sorted(ROBUST_CAMPAIGNS)}")
    return " ".join(["python -m rlv_igc campaign", "--out", f"{out}/{name}", "--workers", "2",
                     *ROBUST_CAMPAIGNS[name]["flags"]])


#: The 1,000-run store (issue 20 §4): ``case1-robust``'s scheme and dispersions, the same
#: seed, runs 0-999; its first 200 runs are ``case1-robust``'s draws. The chapter's tail
#: statistics (:func:`~rlv_igc.campaign.statistics.tail_table`) come from it. It is
#: built in parts (``campaign`` resumes: it flies only the indices the store lacks), so a
#: committed copy may hold fewer than 1,000 rows; the chapter says how many.
TAIL_STORE = "case1-robust-1000"
