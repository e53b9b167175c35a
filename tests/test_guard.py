"""The learners' guard (:mod:`rcmskill.learning.base`): a breakdown is rolled back or restarted,
never reported; a run in which it does not act is the unguarded run."""

from __future__ import annotations

import numpy as np
import pytest

from rcmskill import learning
from rcmskill.learning import base
from rcmskill.learning.cma_es import CMAES
from test_learners import NOISE, toy_problem

ALL = ("pi2", "pibb", "pi2_cma", "cma_es")


def make(name):
    if name == "pi2":
        return learning.PI2(n_rollouts=10, lam=10.0, noise_decay=0.99, n_reuse=0)
    return learning.make(name)


def run(learner, problem=None, budget=600, seed=0, **kw):
    problem = toy_problem() if problem is None else problem
    return learner.run(problem, budget=budget, noise=NOISE, goal_noise=None, rng=seed, **kw)


def assert_guarded_curve(result):
    """The curve never rises above its best so far by more than one update's noise there."""
    cost = np.r_[result.cost, result.final_cost]
    noise = result.extras["update_noise"]
    for u in range(1, len(cost)):
        b = int(np.argmin(cost[:u]))
        assert cost[u] <= cost[b] + base.RISE * noise[b], (u, cost[u], cost[b], noise[b])


def breaking(cls, at: int, how: str):
    """``cls`` whose mean is thrown far away (or made NaN) by the update ``at``."""

    class Broken(cls):
        def _tell(self, state, theta, rollout):
            out = super()._tell(state, theta, rollout)
            state["told"] = state.get("told", 0) + 1
            if state["told"] == at or (how == "always" and state["told"] >= at):
                bad = np.nan if how == "nan" else 1e3
                if "omega" in state:  # PI2
                    state["omega"] = state["omega"] + bad
                elif "es" in state:  # CMA-ES: its mean in pycma's own coordinates
                    state["es"].mean[:] = state["es"].mean + bad
                else:
                    state["mean"] = state["mean"] + bad
            return out

    return Broken


@pytest.mark.parametrize("name", ALL)
def test_a_run_the_guard_does_not_act_on_is_the_unguarded_run(name):
    guarded, plain = run(make(name)), run(make(name), guard=False)
    assert guarded.extras["guard"] == [] and guarded.extras["stopped"] is None
    np.testing.assert_array_equal(guarded.cost, plain.cost)
    np.testing.assert_array_equal(guarded.theta, plain.theta)
    assert_guarded_curve(guarded)


@pytest.mark.filterwarnings("ignore::RuntimeWarning", "ignore::UserWarning")  # the NaNs unguarded
@pytest.mark.parametrize("how", ["far", "nan"])
@pytest.mark.parametrize("name", ALL)
def test_a_mean_thrown_away_is_rolled_back_and_never_reported(name, how):
    learner = breaking(type(make(name)), at=20, how=how)(make(name).settings)
    guarded = run(learner)
    events = guarded.extras["guard"]
    assert [e["action"] for e in events] == ["rollback"]
    assert events[0]["event"] == ("nonfinite" if how == "nan" else "rise")
    # a NaN mean is caught before it is rolled out, a far one by the next batch's mean (at no
    # extra rollout)
    assert events[0]["update"] == (19 if how == "nan" else 20)
    assert np.all(np.isfinite(guarded.cost)) and np.isfinite(guarded.final_cost)
    assert_guarded_curve(guarded)
    assert guarded.final_cost < 0.5 * guarded.cost[0]  # it went on learning from the best
    # unguarded, the same breakdown is what the curve shows (or, for CMA-ES and a NaN, pycma's
    # own assertion fails): the test can fail
    broken = breaking(type(make(name)), at=20, how=how)(make(name).settings)
    if name == "cma_es" and how == "nan":
        with pytest.raises(AssertionError):
            run(broken, guard=False)
        return
    plain = run(broken, guard=False)
    assert not np.all(plain.cost[21:] < 10 * guarded.cost[0])


@pytest.mark.parametrize("name", ["pibb", "cma_es"])
def test_a_learner_that_keeps_breaking_stops_with_its_best(name):
    learner = breaking(type(make(name)), at=10, how="always")(make(name).settings)
    result = run(learner, budget=2000)
    stopped = result.extras["stopped"]
    assert stopped is not None and "rise" in stopped["reason"]
    assert len(result.extras["guard"]) == base.MAX_ROLLBACKS + 1
    assert result.total_rollouts < 2000  # ended early, and said so
    assert result.final_cost == pytest.approx(np.min(result.cost), rel=1e-12)
    assert_guarded_curve(result)


def test_cmaes_restarts_in_place_keeping_its_distribution(monkeypatch):
    """pycma's numerical criteria (tolconditioncov, ...) restart it in whitened coordinates:
    the same mean and spread, a fresh instance, and the run goes on."""
    seen = {}

    def breakdown(self, state):
        es = state["es"]
        if es.countiter == 15 and not seen:
            seen["mean"] = state["space"].theta(self._z(state, es.gp.pheno(es.mean)[None])[0])
            seen["scale"] = self._scale(state, 15)
            return ["tolconditioncov"]
        if seen and "after" not in seen:  # the first check after the restart
            seen["after"] = (self._mean(state), self._scale(state, 16), es.countiter)
        return []

    monkeypatch.setattr(CMAES, "_breakdown", breakdown)
    result = run(CMAES(), budget=1000)
    assert [e["action"] for e in result.extras["guard"]] == ["restart"]
    assert result.extras["restarts"] == 1 and result.extras["stopped"] is None
    assert result.total_rollouts == 1000
    assert_guarded_curve(result)
    assert result.final_cost < 0.5 * result.cost[0]


def test_cmaes_reports_the_distributions_mean_after_pycma_changes_coordinates():
    """``alleviate_conditioning`` maps pycma's genotype linearly; ``es.mean`` is then not the
    mean the candidates are drawn around, ``es.gp.pheno(es.mean)`` is."""
    learner = CMAES()
    problem = toy_problem()
    rng = np.random.default_rng(0)
    state = learner._start(problem, NOISE, 0.0, rng)
    es = state["es"]
    for _ in range(5):
        theta = learner._ask(state, 0, rng)
        learner._tell(state, theta, problem.rollout(theta))
    es.alleviate_conditioning(condition=1.0)  # force the linear genotype-phenotype map
    assert not es.gp.isidentity
    theta = learner._ask(state, 5, rng)
    draws = np.asarray(es.ask(1000))  # phenotypes, around the distribution's mean
    np.testing.assert_allclose(
        draws.mean(axis=0), es.gp.pheno(es.mean), atol=5 * es.sigma * np.max(es.sm.D)
    )
    assert not np.allclose(es.mean, es.gp.pheno(es.mean))
    np.testing.assert_allclose(theta[0], state["space"].theta(es.gp.pheno(es.mean)), rtol=1e-12)


@pytest.fixture(scope="module")
def new_rcm():
    """The paper's new-RCM task on the seed-0 skill, the project's config, and its optimum."""
    from rcmskill.experiments import _common
    from rcmskill.pipeline.config import Config

    cfg = Config()
    learned = _common.learn(cfg)
    return cfg, _common.new_rcm_problem(cfg, learned)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [7, 8])
@pytest.mark.parametrize("name", ALL)
def test_every_learner_run_to_100000_rollouts_ends_no_worse_than_at_10000(new_rcm, name, seed):
    """Unguarded, CMA-ES's curve ended at 5e13 times the optimum here (learner seed 7)."""
    import dataclasses

    from rcmskill.experiments.learners import run_learner

    cfg, problem = new_rcm
    cfg = dataclasses.replace(cfg, learners=dataclasses.replace(cfg.learners, budget=100_000))
    result = run_learner(cfg, name, problem, "new_rcm", seed)
    assert result.total_rollouts >= 99_000 and result.extras["stopped"] is None
    at_10k = learning.cost_at(result, [10_000])[0]
    assert result.final_cost <= at_10k, (result.final_cost, at_10k, result.extras["guard"])
    assert_guarded_curve(result)
