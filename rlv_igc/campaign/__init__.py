"""Monte Carlo campaigns beyond the paper: dispersions, Dask execution, a Parquet result store.

* :mod:`~rlv_igc.campaign.dispersion`: :class:`Dispersion` (the widths),
  :func:`draw` (run ``i`` of campaign seed ``s`` from
  ``default_rng([s, i])`` alone), :func:`dispersed_case` (nominal guidance
  and control, dispersed truth);
* :mod:`~rlv_igc.campaign.store`: :class:`ResultStore`, one Parquet row per
  run, written atomically as runs finish;
* :mod:`~rlv_igc.campaign.runner`: :func:`run_campaign` on a Dask cluster
  (embedded ``LocalCluster`` or ``scheduler=ADDRESS``), resumable;
* :mod:`~rlv_igc.campaign.corners`: the named corner flights of the truth
  (issue 18); :mod:`~rlv_igc.campaign.robust`: the robust-guidance
  chapter's stores and their command lines.

``python -m rlv_igc campaign --runs N --out DIR`` is the command line.
"""

from rlv_igc.campaign.dispersion import (Dispersion, draw, run_seed, truth_vehicle, dispersed_case, DRAW_ORDER,
                                         corner_draws, TRUTH_SCALES)
from rlv_igc.campaign.store import ResultStore, flatten
from rlv_igc.campaign.failures import (
    FAILURE_TIME, PEAK_QBAR_TIME, CASE3_RUNS, CASE3_TABLES, EFFECTOR_SETS, case3_runs,
    effector_set_settings, failure_analysis, failure_case, failure_run, failure_verdict,
)
from rlv_igc.campaign.runner import (
    CampaignSpec, campaign_case, run_one, run_campaign, nominal_vehicle, progress_bar, provenance,
)
from rlv_igc.campaign.corners import CORNER_FLIGHTS, corner_case, corner_flight, expected_multipliers
from rlv_igc.campaign.robust import ROBUST_CAMPAIGNS

__all__ = [
    "Dispersion", "draw", "run_seed", "truth_vehicle", "dispersed_case", "DRAW_ORDER", "corner_draws", "TRUTH_SCALES",
    "ResultStore", "flatten", "CampaignSpec", "campaign_case", "run_one", "run_campaign", "nominal_vehicle",
    "progress_bar", "provenance", "FAILURE_TIME", "CASE3_RUNS", "CASE3_TABLES", "case3_runs", "failure_run", "failure_case",
    "failure_analysis", "PEAK_QBAR_TIME", "EFFECTOR_SETS", "effector_set_settings", "failure_verdict", "CORNER_FLIGHTS", "corner_case", "corner_flight", "expected_multipliers",
    "ROBUST_CAMPAIGNS",
]
