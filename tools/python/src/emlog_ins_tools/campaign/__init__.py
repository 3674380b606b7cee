"""Campaigns beyond one machine: Monte Carlo and manoeuvre trade studies on Dask
(``python -m emlog_ins_tools.campaign``, ``tools/campaign``; docs/campaigns.md).

* :mod:`.native` — the ``emlog-ins-tools`` binary and its record stream (the native code does
  every run: the core filter on the core simulator);
* :mod:`.spec` — a campaign's options, grid cells and chunks (``campaign.json``);
* :mod:`.engine` — the chunks on a Dask cluster (a ``LocalCluster`` by default) or in this
  process, Parquet per chunk, retries and resume;
* :mod:`.stats` — percentiles with order-statistic confidence intervals;
* :mod:`.report` — ``report.json``, ``report.md`` and the figures;
* :mod:`.plan` — the manoeuvre trade study on the covariance analysis.

Needs dask[distributed], pyarrow, numpy, matplotlib and tqdm (the pinned set of
tools/python/requirements.txt, or the worker wheel's dependencies).
"""
