"""The pipeline: the config, the checks before a run, the app, the notebooks' kernels, the results.

- :mod:`~rcmskill.pipeline.config`: the Hydra schema composed from the science's settings;
- :mod:`~rcmskill.pipeline.validate`: every check before a run, each error naming its key;
- :mod:`~rcmskill.pipeline.app`: ``python -m rcmskill.reproduce`` and ``python -m rcmskill.run``;
- :mod:`~rcmskill.pipeline.kernels`: papermill, a few notebooks at a time;
- :mod:`~rcmskill.pipeline.notebook`: what a notebook's first cells call;
- :mod:`~rcmskill.pipeline.results`: one folder per run, written atomically;
- :mod:`~rcmskill.pipeline.provenance`, :mod:`~rcmskill.pipeline.progress`,
  :mod:`~rcmskill.pipeline.environment`, :mod:`~rcmskill.pipeline.export`, ``help``.
"""
