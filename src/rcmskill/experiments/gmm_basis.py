"""Fig. 4: the activations h_k of eq. (9) of the forcing term's GMM (K = 10, fitted by EM)."""

from __future__ import annotations

from .. import figures
from ._common import SKILL_SECTIONS, Learned, Outcome, learn
from .claims import Claim

__all__ = ["SECTIONS", "outcome", "run"]

#: The config sections this experiment reads.
SECTIONS = SKILL_SECTIONS


def outcome(cfg, learned: Learned) -> Outcome:
    """Fig. 4: the activations ``h_k`` of eq. (9) of the forcing term's GMM."""
    skill = learned.skill
    t = skill.time
    h = skill.forcing_gmr().activations(t)
    fit = skill.forcing
    metrics = {
        "n_components": len(fit.priors),
        "em_iterations": fit.n_iter,
        "em_converged": fit.converged,
        "average_log_likelihood": fit.log_likelihood,
    }
    claims = [Claim("em_converged", "EM converges (sec. III.B)", "em_converged", "==", True)]
    data = {
        "t": t,
        "phase": skill.dmp.phase,
        "activations": h,
        "priors": fit.priors,
        "means": fit.means,
        "covariances": fit.covariances,
    }
    figs = {"fig04_gmm_basis": figures.gmm_basis(t, h, skill.dmp.phase)}
    return Outcome("gmm_basis", figures=figs, data=data, metrics=metrics).check(claims)


def run(cfg, cache=None, progress=None) -> Outcome:
    """Notebook ``gmm_basis`` (Fig. 4) in one call."""
    return outcome(cfg, learn(cfg, cache))
