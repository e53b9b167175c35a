"""The evidence behind docs/outliers.md: why eq. (2) missed the RCM on two unseen seeds with the
marginal stiffness, and why Fig. 6's run misses it on one.

``python -m rcmskill.reporting.outliers [--out docs/img]`` writes ``eq2_seed101.png``,
``fig6_seed107.png``, ``gmr_seed117.png``, ``robot_seed136.png`` and ``outliers.json`` (every
number the document quotes) there.

- **eq. (2)**: seed 101 with both stiffness rules (``reproduction.stiffness``): the worst
  reproduction, the components (means and 2-sd ellipses of the covariance each rule inverts),
  the stiffness along the insertion axis over time, and the passage's timing against the
  demonstrations'.
- **Fig. 6**: seed 107's run against the same task (the same disturbance) learned from six other
  exploration streams: the passage of the mean over the updates against the decaying
  exploration, and where each ends.
- **Fig. 5's DMP**: seed 117's skill stage by stage (the demonstrations, their mean, the DMP
  fitted to that mean, the DMP fitted to the GMR of the forcing term), the regression's lateral
  error over time, and the passage with other numbers of components.
- **the robot**: seed 136's learned path through the RCM-constrained inverse kinematics, the
  joints' margins to their limits up to the sample it cannot reach.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Ellipse

from ..core.attractors import Stiffness
from ..core.geometry import closest_approach
from ..core.skill import learn_skill
from ..experiments import demonstrations as demos_experiment
from ..experiments import learn
from ..experiments._common import seeds
from ..experiments.pi2_original_rcm import original_rcm_problem
from ..figures import save_figure, style
from ..learning.optimum import solve as solve_optimum
from ..learning.pi2 import PI2
from ..learning.tasks import learn as learn_task
from ..pipeline.config import compose
from ..pipeline.provenance import code_version

__all__ = ["eq2_evidence", "fig6_evidence", "gmr_evidence", "main", "robot_evidence"]

COLOURS = {"marginal": "tab:red", "conditional": "tab:blue"}


def _axis_distance(paths: np.ndarray, rcm: np.ndarray) -> np.ndarray:
    """Distance (m) from the vertical insertion axis through the RCM, shape (..., n)."""
    return np.linalg.norm(np.asarray(paths)[..., :2] - rcm[:2], axis=-1)


def _spread(model, rule: str) -> np.ndarray:
    """The covariance each rule's stiffness inverts, (K, 3, 3)."""
    if rule == Stiffness.marginal:
        return model.position.covariances[:, 1:, 1:]
    return model.position.gmr([0]).cond_covariances


def _eq2_model(cfg, X: np.ndarray, rule: Stiffness):
    rep = dataclasses.replace(cfg.reproduction, stiffness=rule, readings=["eq2"])
    return demos_experiment.fit_readings(dataclasses.replace(cfg, reproduction=rep), X)["eq2"]


def eq2_by_rule(seeds_) -> dict:
    """The worst eq. (2) reproduction's passage (mm; the claim's metric, box 1) of each seed in
    ``seeds_`` with each stiffness rule: ``{rule: {seed: mm}}``."""
    out: dict = {str(rule): {} for rule in Stiffness}
    for seed in seeds_:
        cfg = compose([f"seed={seed}"])
        X = demos_experiment.load_demonstrations(cfg)
        starts = demos_experiment.random_starts(cfg, X)[1.0]
        rcm = np.asarray(cfg.rcm.original, dtype=float)
        for rule in Stiffness:
            d, _ = closest_approach(_eq2_model(cfg, X, rule).reproduce(starts).X, rcm)
            out[str(rule)][int(seed)] = 1e3 * float(d.max())
    return out


def eq2_evidence(seed: int = 101) -> tuple[Figure, dict]:
    """Eq. (2) on ``seed``'s demonstrations with the marginal and the conditional stiffness."""
    cfg = compose([f"seed={seed}"])
    X = demos_experiment.load_demonstrations(cfg)
    starts = demos_experiment.random_starts(cfg, X)[1.0]
    rcm = np.asarray(cfg.rcm.original, dtype=float)
    _, demo_steps = closest_approach(X, rcm)
    numbers = {"seed": seed, "demos_passage_steps": [int(demo_steps.min()), int(demo_steps.max())]}
    runs = {}
    for rule in Stiffness:
        model = _eq2_model(cfg, X, rule)
        R = model.reproduce(starts).X
        d, steps = closest_approach(R, rcm)
        worst = int(np.argmax(d))
        K, _, _ = model.field()
        runs[str(rule)] = (model, R[worst], int(steps[worst]), K[:, 2, 2])
        numbers[str(rule)] = {
            "worst_passage_mm": 1e3 * float(d[worst]),
            "worst_passage_step": int(steps[worst]),
            "median_passage_mm": 1e3 * float(np.median(d)),
            "stiffness_zz_at_passage": float(K[int(np.median(demo_steps)), 2, 2]),
            "largest_spread_mm": 1e3
            * float(np.sqrt(np.linalg.eigvalsh(_spread(model, rule)).max())),
        }
    t = np.arange(X.shape[1])
    lo, hi = numbers["demos_passage_steps"]
    with style():
        fig = Figure(figsize=(17, 4.4))
        fig.subplots_adjust(wspace=0.35)
        ax = fig.subplots(1, 4)
        for x in X:
            ax[0].plot(1e3 * (x[:, 0] - rcm[0]), 1e3 * (x[:, 2] - rcm[2]), color="0.7", lw=0.6)
        for rule, (model, path, step, Kzz) in runs.items():
            c, n = COLOURS[rule], numbers[rule]
            ax[0].plot(
                1e3 * (path[:, 0] - rcm[0]),
                1e3 * (path[:, 2] - rcm[2]),
                color=c,
                lw=1.2,
                label=f"{rule}: worst reproduction",
            )
            for mu, S in zip(model.position.means[:, 1:], _spread(model, rule), strict=True):
                w, V = np.linalg.eigh(S[np.ix_([0, 2], [0, 2])])
                ax[0].add_patch(
                    Ellipse(
                        1e3 * (mu[[0, 2]] - rcm[[0, 2]]),
                        4e3 * np.sqrt(w[-1]),
                        4e3 * np.sqrt(w[0]),
                        angle=float(np.degrees(np.arctan2(V[1, -1], V[0, -1]))),
                        fill=False,
                        color=c,
                        lw=0.7,
                        ls="-" if rule == "marginal" else "--",
                    )
                )
            label = f"{rule}: {n['worst_passage_mm']:.2f} mm at step {step}"
            ax[1].plot(t, 1e3 * _axis_distance(path, rcm), color=c, label=label)
            ax[2].semilogy(t, Kzz, color=c, label=rule)
            ax[3].plot(t, 1e3 * (path[:, 2] - rcm[2]), color=c, label=rule)
        ax[0].plot(0, 0, "k+", ms=10)
        ax[0].set(xlim=(-40, 40), ylim=(-90, 200), xlabel="x - RCM (mm)", ylabel="z - RCM (mm)")
        ax[0].set_title(f"seed {seed}: components' 2-sd ellipses (x-z)", fontsize=9)
        ax[0].legend(fontsize=6, loc="upper right")
        mean = X.mean(axis=0)
        ax[1].plot(t, 1e3 * _axis_distance(mean, rcm), "k--", lw=0.8, label="mean demonstration")
        ax[3].plot(t, 1e3 * (mean[:, 2] - rcm[2]), "k--", lw=0.8, label="mean demonstration")
        for a in ax[1:]:
            a.axvspan(lo, hi, color="0.85", zorder=0)
            a.set_xlabel("t (samples); grey: the demonstrations' passages")
            a.legend(fontsize=6)
        ax[1].set(xlim=(300, 650), ylim=(0, 6), ylabel="distance from the insertion axis (mm)")
        ax[1].set_title("the worst reproduction near the RCM", fontsize=9)
        ax[2].set_ylabel("stiffness along the insertion, K_t zz (1/sample^2)")
        ax[2].set_title("the field's stiffness along the path", fontsize=9)
        ax[3].axhline(0.0, color="k", lw=0.5)
        ax[3].set_ylabel("z - RCM (mm)")
        ax[3].set_title("timing: when it crosses the RCM's height", fontsize=9)
    return fig, numbers


def _after_disturbance(cfg, learned) -> np.random.Generator:
    """The run's own generator after it drew the disturbance (what the experiment learns with)."""
    rng = seeds(cfg.seed)["original"]
    original_rcm_problem(cfg, learned, rng)
    return rng


def fig6_evidence(seed: int = 107, streams: int = 6) -> tuple[Figure, dict]:
    """Fig. 6's task of ``seed`` learned with its own exploration stream and ``streams`` others."""
    cfg = compose([f"seed={seed}"])
    learned = learn(cfg)
    rcm = np.asarray(cfg.rcm.original, dtype=float)
    problem = original_rcm_problem(cfg, learned, seeds(seed)["original"])
    rngs = {"project": _after_disturbance(cfg, learned)}
    rngs.update({f"stream {k}": np.random.default_rng([seed, 1000 + k]) for k in range(streams)})
    runs, curves, spread = {}, {}, {}
    for name, rng in rngs.items():
        watched: list[float] = []
        explored: list[float] = []

        class Watched(PI2):  # before every update: the mean's passage (row 0 of each batch) and
            # the exploration there, the noisy rollouts' RMS distance from the mean at its step
            def _tell(self, state, theta, rollout, watched=watched, explored=explored):
                d, t = closest_approach(rollout.X[0], rcm)
                watched.append(float(d))
                off = rollout.X[1:, int(t)] - rollout.X[0, int(t)]
                explored.append(float(np.sqrt(np.mean(np.sum(off * off, axis=-1)))))
                return super()._tell(state, theta, rollout)

        runs[name] = learn_task(problem, learner=Watched(problem.task), rng=rng)
        curves[name] = 1e3 * np.asarray(watched)
        spread[name] = 1e3 * np.asarray(explored)
    passage = {n: 1e3 * float(closest_approach(r.trajectory, rcm)[0]) for n, r in runs.items()}
    optimum = solve_optimum(problem)  # the task itself can pass the RCM: a learning residual
    numbers = {
        "seed": seed,
        "final_passage_mm": passage,
        "threshold_mm": cfg.claims.passage_mm,
        "optimum_passage_mm": 1e3 * float(closest_approach(optimum.path, rcm)[0]),
        # sigma of eq. (11)'s noise (its schedule) and the exploration it makes at the passage
        "noise_mm": {u: 1e3 * float(runs["project"].noise[u]) for u in (0, 220)},
        "exploration_at_passage_mm": {u: float(spread["project"][u]) for u in (0, 220)},
    }
    with style():
        fig = Figure(figsize=(12, 4.2))
        fig.subplots_adjust(wspace=0.3)
        ax = fig.subplots(1, 2)
        for name, d in curves.items():
            own = name == "project"
            ax[0].semilogy(
                np.arange(1, len(d) + 1), d, color="tab:red" if own else "0.7", lw=1 if own else 0.6
            )
        noise = runs["project"].noise
        ax[0].semilogy(np.arange(1, len(noise) + 1), 1e3 * noise, "b:", label="sigma (mm)")
        e = spread["project"]
        ax[0].semilogy(
            np.arange(1, len(e) + 1), e, "b", lw=0.8, label="exploration at the passage (mm)"
        )
        ax[0].axhline(cfg.claims.passage_mm, color="k", lw=0.5)
        ax[0].plot([], [], color="tab:red", label=f"seed {seed}'s run: the mean's passage (mm)")
        ax[0].plot([], [], color="0.7", label="the same task, other exploration streams")
        ax[0].set(xlabel="update", ylabel="mm")
        ax[0].set_title("the passage freezes as the exploration decays", fontsize=9)
        ax[0].legend(fontsize=6)
        names = list(passage)
        colours = ["tab:red" if n == "project" else "0.6" for n in names]
        ax[1].bar(names, [passage[n] for n in names], color=colours)
        ax[1].axhline(cfg.claims.passage_mm, color="k", lw=0.6)
        ax[1].axhline(
            numbers["optimum_passage_mm"],
            color="k",
            ls="--",
            lw=0.8,
            label=f"the task's optimum: {numbers['optimum_passage_mm']:.2f} mm",
        )
        ax[1].legend(fontsize=7)
        ax[1].set_ylabel("final passage (mm)")
        ax[1].set_title(f"seed {seed}'s task (one disturbance), by exploration stream", fontsize=9)
        ax[1].tick_params(axis="x", labelsize=7, rotation=30)
    return fig, numbers


def gmr_evidence(seed: int = 117, components=(6, 8, 10, 12, 15, 20)) -> tuple[Figure, dict]:
    """Fig. 5's DMP (the skill before learning) on ``seed``, stage by stage: the
    demonstrations, their mean, the DMP fitted to that mean, the DMP fitted to the GMR of the
    forcing term; where the regression departs from the mean forcing target; and the passage
    with other numbers of components ``components`` (EM's initialisation is deterministic, by
    time bins, so a restart would change nothing)."""
    cfg = compose([f"seed={seed}"])
    learned = learn(cfg)
    X, skill, start, goal = learned.demos, learned.skill, learned.start, learned.goal
    rcm = np.asarray(cfg.rcm.original, dtype=float)
    mean = X.mean(axis=0)
    dmp = skill.dmp
    stages = {
        "demonstrations (worst)": X[int(np.argmax(closest_approach(X, rcm)[0]))],
        "their mean": mean,
        "DMP fitted to the mean": dmp.rollout(dmp.imitate(mean[None], goal), goal, start).X[0],
        "DMP fitted to the GMR (the skill)": skill.rollout(start).X[0],
    }
    passage = {n: 1e3 * float(closest_approach(x, rcm)[0]) for n, x in stages.items()}
    F = dmp.forcing_targets(X, np.broadcast_to(goal, (len(X), 3))).mean(axis=0)
    lateral = 1e3 * np.linalg.norm((skill.forcing_mean - F)[:, :2], axis=1)
    _, demo_steps = closest_approach(X, rcm)
    lo, hi = int(demo_steps.min()), int(demo_steps.max())
    by_k = {}
    for k in components:
        settings = dataclasses.replace(cfg.gmm, n_components=int(k))
        other = learn_skill(X, dmp=dmp, settings=settings, goal=goal, seed=seeds(seed)["gmm"])
        by_k[int(k)] = 1e3 * float(closest_approach(other.rollout(start).X[0], rcm)[0])
    numbers = {
        "seed": seed,
        "threshold_mm": cfg.claims.passage_mm,
        "passage_mm": passage,
        "gmr_mean_rms_error_mm": 1e3 * float(np.sqrt(np.mean((skill.forcing_mean - F) ** 2))),
        "demos_passage_steps": [lo, hi],
        "lateral_forcing_error_at_passage_mm": float(lateral[lo : hi + 1].max()),
        "lateral_forcing_error_largest_mm": float(lateral.max()),
        "passage_by_components_mm": by_k,
    }
    colours = dict(zip(stages, ["0.6", "k", "tab:green", "tab:red"], strict=True))
    with style():
        fig = Figure(figsize=(16, 4.4))
        fig.subplots_adjust(wspace=0.32)
        ax = fig.subplots(1, 3)
        for n, x in stages.items():
            ax[0].plot(
                1e3 * (x[:, 0] - rcm[0]), 1e3 * (x[:, 2] - rcm[2]),
                color=colours[n], lw=1.1, label=f"{n}: {passage[n]:.2f} mm",
            )  # fmt: skip
        ax[0].plot(0, 0, "k+", ms=12)
        ax[0].set(xlim=(-4, 4), ylim=(-15, 15), xlabel="x - RCM (mm)", ylabel="z - RCM (mm)")
        ax[0].set_title(f"seed {seed} at the RCM (x-z): the passage, stage by stage", fontsize=9)
        ax[0].legend(fontsize=6, loc="upper left")
        t = np.arange(len(lateral))
        ax[1].plot(t, lateral, color="tab:red")
        ax[1].axvspan(lo, hi, color="0.85", zorder=0)
        ax[1].set(
            xlabel="t (samples); grey: the demonstrations' passages",
            ylabel="|F_GMR - mean F| in x-y (mm)",
        )
        ax[1].set_title("the regression's lateral error in the forcing term", fontsize=9)
        ks = list(by_k)
        ax[2].plot(ks, [by_k[k] for k in ks], "o-", color="tab:red")
        ax[2].axhline(cfg.claims.passage_mm, color="k", lw=0.6, label="claim")
        ax[2].axvline(cfg.gmm.n_components, color="0.6", ls="--", lw=0.8, label="the paper's K")
        ax[2].set(xlabel="GMM components K", ylabel="the DMP's passage (mm)")
        ax[2].set_title("the same demonstrations with other K", fontsize=9)
        ax[2].legend(fontsize=7)
    return fig, numbers


def robot_evidence(seed: int = 136) -> tuple[Figure, dict]:
    """Why the robot cannot run ``seed``'s learned path: the joints' margins to their limits
    along the RCM-constrained inverse kinematics up to the sample it cannot reach, and whether
    a posture searched afresh at that sample reaches it."""
    from ..experiments import learn_new_rcm
    from ..sim.robot import bullet, load_robot, rcm_axes, solve_ik
    from ..sim.robot.ik import start_posture

    cfg = compose([f"seed={seed}"])
    learned = learn(cfg)
    X = learn_new_rcm(cfg, learned).trajectory
    port = np.asarray(cfg.rcm.new, dtype=float)
    axes, inserted = rcm_axes(X, port)
    s = cfg.robot
    numbers: dict = {"seed": seed}
    with bullet() as client:
        model = load_robot(
            client, str(s.name), tool_length=float(s.tool_length),
            tool_diameter=float(s.tool_diameter),
        )  # fmt: skip
        lo, hi = model.q_limits[:, 0], model.q_limits[:, 1]
        q0 = start_posture(model, X[0], axes[0])
        failed, solved = None, None
        try:  # the whole path, as the robot run solves it
            solved = solve_ik(model, X, axes, q0)
        except ValueError as e:
            k = int(str(e).split(":", 1)[0].split()[1])
            failed = (k, str(e).split(": ", 1)[1])
            solved = solve_ik(model, X[:k], axes[:k], q0)  # up to the sample before
        margins = np.degrees(np.minimum(solved - lo, hi - solved))
        if failed is not None:
            k = failed[0]
            try:
                start_posture(model, X[k], axes[k])
                fresh = "reached"
            except ValueError as e:
                fresh = str(e).split(": ", 1)[1]
            tilt = float(np.degrees(np.arccos(-axes[k, 2])))
            numbers.update(
                failed_sample=k,
                inserted=bool(inserted[k]),
                reason=failed[1],
                tightest_joint=f"A{int(np.argmin(margins[-1])) + 1}",
                tightest_margin_deg=float(margins[-1].min()),
                tightest_joint_at_start_deg=float(margins[0, int(np.argmin(margins[-1]))]),
                path_port_passage_mm=1e3 * float(closest_approach(X, port)[0]),
                fresh_posture=fresh,
                tool_tilt_from_vertical_deg=tilt,
                tip_from_base_m=float(np.linalg.norm(X[k])),
            )
    with style():
        fig = Figure(figsize=(8, 4.2))
        ax = fig.subplots()
        for j in range(margins.shape[1]):
            ax.plot(margins[:, j], lw=1.0, label=f"A{j + 1}")
        if failed is not None:
            ax.axvline(failed[0], color="k", ls="--", lw=0.8, label=f"sample {failed[0]}: no IK")
        ax.set(xlabel="sample", ylabel="margin to the joint's limit (deg)", ylim=(0, None))
        ax.set_title(f"seed {seed}: the joints along the RCM-constrained IK", fontsize=9)
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    return fig, numbers


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m rcmskill.reporting.outliers", description=__doc__
    )
    parser.add_argument("--out", default="docs/img", help="folder for the figures and numbers")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    version = code_version()
    numbers = {}
    makers = (
        ("eq2_seed101", eq2_evidence),
        ("fig6_seed107", fig6_evidence),
        ("gmr_seed117", gmr_evidence),
        ("robot_seed136", robot_evidence),
    )
    for stem, make in makers:
        fig, numbers[stem] = make()
        save_figure(fig, out / f"{stem}.png", version)
    # the two rules on the tuning seeds (where the rule was chosen) and on the 16 unseen seeds
    # where the marginal rule's misses were found
    rules = {
        "tuning seeds 0-3": eq2_by_rule(range(4)),
        "seeds 100-115": eq2_by_rule(range(100, 116)),
    }
    for runs in rules.values():
        for rule, by_seed in list(runs.items()):
            v = np.array(list(by_seed.values()))
            runs[f"{rule} summary"] = {
                "median_mm": float(np.median(v)),
                "worst_mm": float(v.max()),
                "missed": int(np.sum(v > 1.0)),
            }
    numbers["eq2_by_rule"] = rules
    (out / "outliers.json").write_text(json.dumps(numbers, indent=1) + "\n")
    print(json.dumps(numbers, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
