"""Experiments: the paper's protocol over many seeds (``reproduce``), single runs (``train``),
statistics, figures and the report. Runs execute serially, in local processes or on Ray."""
