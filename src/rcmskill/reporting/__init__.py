"""Reporting: what is read from results folders.

- :mod:`~rcmskill.reporting.summarize`: statistics over seeds (``python -m rcmskill.summarize``);
- :mod:`~rcmskill.reporting.readme`: the README's tables rendered from ``results/``;
- :mod:`~rcmskill.reporting.assemble_map`: Fig. 13 from a sweep of ports
  (``python -m rcmskill.assemble_map``);
- :mod:`~rcmskill.reporting.bench`: the benchmark (``python -m rcmskill.bench``).
"""
