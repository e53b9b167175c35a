"""What a notebook's first cells call: the config from its overrides, and the kernel's setup.

A notebook's ``parameters`` cell holds what the app injects: ``overrides`` (Hydra override
strings, ``[]`` in the committed notebook: the paper profile), ``results_dir``, ``cache_dir`` and
``progress``. The next cell calls :func:`setup`, which composes ``conf/`` with the overrides exactly
as the app does, checks it (:func:`rcmskill.pipeline.validate.check`), hands the notebook only
the sections it reads (:func:`rcmskill.experiments.restrict`), and sets up the kernel: one BLAS
thread (the same numbers as the app's kernels and ``python -m rcmskill.run``) and the figures
shown in the shared style. :func:`show` displays those sections, so a reader sees every value
the notebook uses; to change one, edit ``overrides`` (``["seed=3", "pi2.new.n_updates=300"]``).
"""

from __future__ import annotations

from . import config as config_mod
from .progress import reporter

__all__ = ["progress", "setup", "show"]


def setup(name: str, overrides=()):
    """The checked config of notebook ``name`` with Hydra ``overrides``, and the kernel set up.

    Parameters
    ----------
    name : str
        The notebook's experiment (``pi2_new_rcm``).
    overrides : sequence of str
        Hydra overrides (``["seed=3"]``); empty: the paper profile.

    Returns
    -------
    Config
        Restricted to the sections the notebook reads.
    """
    from ..experiments import restrict, sections
    from .environment import single_threaded
    from .validate import check

    single_threaded()
    from ..figures import show_in_notebooks

    show_in_notebooks()
    cfg = check(config_mod.compose(list(overrides)))
    return restrict(cfg, sections(name), name)


class _Sections:
    """The sections a notebook reads, shown as YAML."""

    def __init__(self, text: str):
        self.text = text

    def __repr__(self) -> str:
        return self.text

    def _repr_markdown_(self) -> str:
        return f"```yaml\n{self.text}```"


def show(cfg) -> _Sections:
    """The sections of ``cfg`` a notebook reads (those :func:`setup` kept), as YAML."""
    return _Sections(config_mod.to_yaml(cfg))


def progress(mode: str, label: str):
    """The ``progress(done, total)`` callable a long experiment reports to (a bar in JupyterLab,
    lines under the app, None for ``"none"``)."""
    return reporter(mode, label)
