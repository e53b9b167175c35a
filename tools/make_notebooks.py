"""Write notebooks/NN_name.ipynb from the cells below (run from the repository root).

The parameters cell of each notebook holds the paper profile's values, composed
from conf/; tests/test_pipeline.py checks that they still agree.
"""

from __future__ import annotations

import pprint
from pathlib import Path

import nbformat
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from rcmskill.config import NOTEBOOKS, register

ROOT = Path(__file__).resolve().parents[1]

LEARN = """import numpy as np
from rcmskill import figures, pipeline, results

learned = pipeline.learn(demos, dmp, gmm, rcm, goal, start, seed{extra})
X, skill, g = learned.demos, learned.skill, learned.goal
rcm_original, rcm_new = np.asarray(rcm["original"]), np.asarray(rcm["new"])"""

CELLS = {
    "demonstrations": (
        "# Figs. 2-3: demonstrations and reproductions from random starts\n\n"
        "*Fig. 2. Demonstration of puncture procedure* (seven hands-on demonstrations from "
        "different starts, through the incision to the goal). *Fig. 3. Reproduction from random "
        "initial position via RCM tasks by multi-demonstrations using GMM-GMR. The black curves "
        "denote the multi-demonstrations.* The reproductions follow eq. (2): a mixture of "
        "attractors on the GMR position.",
        ["seed", "rcm", "goal", "start", "demos", "dmp", "gmm", "reproduction"],
        [
            LEARN.format(extra=", position=True"),
            'starts = pipeline.random_starts(X, reproduction["n"], seed)\n'
            'R = skill.reproduce(starts, k_p=reproduction["k_p"]).X',
            "fig2 = figures.demonstrations_3d(X, rcm_original, g)\n"
            "fig3 = figures.reproductions_3d(X, R, rcm_original, g)",
            "metrics = {\n"
            '    "n_demonstrations": len(X),\n'
            '    **pipeline.passage(X, rcm_original, g, prefix="demo_"),\n'
            '    "n_reproductions": len(R),\n'
            '    **pipeline.passage(R, rcm_original, g, prefix="reproduction_"),\n'
            "}\n"
            'results.save(results_dir, "demonstrations",\n'
            '             figures={"fig02_demonstrations": fig2, "fig03_reproductions": fig3},\n'
            '             data={"demos": X, "reproductions": R, "starts": starts,\n'
            '                   "rcm": rcm_original, "goal": g},\n'
            "             metrics=metrics)\n"
            "metrics",
        ],
    ),
    "gmm_basis": (
        "# Fig. 4: basis functions of the GMM\n\n*Fig. 4. Basic function of GMM.* The "
        "activations h_k of eq. (9) of the K = 10 component GMM fitted by EM on the pooled "
        "(t, F_t) samples of the demonstrations.",
        ["seed", "rcm", "goal", "start", "demos", "dmp", "gmm"],
        [
            LEARN.format(extra=""),
            "t = skill.time\n"
            "h = skill.forcing_gmr().activations(t)\n"
            "fig4 = figures.gmm_basis(t, h, skill.dmp.phase)",
            "fit = skill.forcing\n"
            "metrics = {\n"
            '    "n_components": len(fit.priors),\n'
            '    "em_iterations": fit.n_iter,\n'
            '    "em_converged": fit.converged,\n'
            '    "average_log_likelihood": fit.log_likelihood,\n'
            "}\n"
            'results.save(results_dir, "gmm_basis", figures={"fig04_gmm_basis": fig4},\n'
            '             data={"t": t, "phase": skill.dmp.phase, "activations": h,\n'
            '                   "priors": fit.priors, "means": fit.means,\n'
            '                   "covariances": fit.covariances},\n'
            "             metrics=metrics)\n"
            "metrics",
        ],
    ),
    "gmr_regression": (
        "# Fig. 5: GMR of the forcing term\n\n*Fig. 5. Regression result of nonlinear term of "
        "motion primitives using GMM-GMR from multi-demonstrations.* The forcing targets read off "
        "each demonstration, the GMR mean (eq. 10) and its 2-sigma band.",
        ["seed", "rcm", "goal", "start", "demos", "dmp", "gmm"],
        [
            LEARN.format(extra=""),
            "t = skill.time\n"
            "F = skill.dmp.forcing_targets(X, np.broadcast_to(g, (len(X), 3)))\n"
            "sd = np.sqrt(np.diagonal(skill.forcing_cov, axis1=1, axis2=2))\n"
            "fig5 = figures.forcing_regression(t, F, skill.forcing_mean, sd)",
            "path = skill.rollout(learned.start).X[0]\n"
            "metrics = {\n"
            '    "gmr_mean_rms_error_mm": 1e3 * float(np.sqrt(np.mean((skill.forcing_mean - F.mean(0)) ** 2))),\n'
            '    "two_sigma_coverage": float(np.mean(np.abs(F - skill.forcing_mean) <= 2 * sd)),\n'
            '    "covariance": gmm["covariance"],\n'
            '    **pipeline.passage(path, rcm_original, g, prefix="dmp_"),\n'
            "}\n"
            'results.save(results_dir, "gmr_regression", figures={"fig05_gmr_regression": fig5},\n'
            '             data={"t": t, "forcing": F, "mean": skill.forcing_mean,\n'
            '                   "covariance": skill.forcing_cov, "dmp_path": path, "omega": skill.omega},\n'
            "             metrics=metrics)\n"
            "metrics",
        ],
    ),
    "pi2_original_rcm": (
        "# Fig. 6: learning via the original RCM\n\n*Fig. 6. The learning process of trajectory "
        "via original RCM point.* PI2 starts from the demonstrated skill with shape and goal "
        "disturbed by noise, under r_t = eta_1 ||d_X|| + eta_2 ||X''||.",
        ["seed", "rcm", "goal", "start", "demos", "dmp", "gmm", "pi2", "robot"],
        [
            LEARN.format(extra=""),
            "run = pipeline.original_rcm(learned, pi2, rcm, robot, seed)",
            "fig6 = figures.learning_process(run.samples, run.means, run.snapshot_updates, X,\n"
            "                                rcm_original, g,\n"
            '                                title="Fig. 6: learning via the original RCM")',
            "metrics = {\n"
            '    **pipeline.passage(run.means[0], rcm_original, g, prefix="initial_"),\n'
            "    **pipeline.passage(run.trajectory, rcm_original, g),\n"
            '    "n_updates": len(run.cost),\n'
            '    "converged_at": run.converged_at,\n'
            '    "cost_first": run.cost[0], "cost_last": run.cost[-1],\n'
            '    "cost_ratio": run.cost[-1] / run.cost[0],\n'
            '    "spread_first_mm": 1e3 * run.spread[0], "spread_last_mm": 1e3 * run.spread[-1],\n'
            '    "spread_ratio": run.spread[-1] / run.spread[0],\n'
            "}\n"
            'results.save(results_dir, "pi2_original_rcm", figures={"fig06_learning_original_rcm": fig6},\n'
            '             data={"final_trajectory": run.trajectory, "rcm": rcm_original, "goal": g,\n'
            '                   "cost": run.cost, "samples": run.samples.astype(np.float32), "means": run.means,\n'
            '                   "snapshot_updates": run.snapshot_updates, "spread": run.spread,\n'
            '                   "omega": run.omega, "start": learned.start},\n'
            "             metrics=metrics)\n"
            "metrics",
        ],
    ),
    "pi2_new_rcm": (
        "# Figs. 7-9: learning via the new RCM\n\n*Fig. 7. The learning process of trajectory via "
        "new RCM point. Fig. 8. The last learning results of all samples via new RCM point. "
        "Fig. 9. Cost function by iteration of new RCM tasks.* P_RCM_new was never demonstrated; "
        "the goal stays. The eta_3 term is read as a via point at the closest approach; the "
        "literal per-step reading is run beside it for comparison.",
        ["seed", "rcm", "goal", "start", "demos", "dmp", "gmm", "pi2", "robot"],
        [
            LEARN.format(extra=""),
            "run = pipeline.new_rcm(learned, pi2, rcm, robot, seed)\n"
            'literal = (pipeline.new_rcm(learned, pi2, rcm, robot, seed, rcm_cost="per_step")\n'
            '           if pi2["new"]["compare_per_step"] else None)',
            "fig7 = figures.learning_process(run.samples, run.means, run.snapshot_updates, X,\n"
            "                                rcm_original, g, new_rcm=rcm_new,\n"
            '                                title="Fig. 7: learning via the new RCM")\n'
            "fig8 = figures.last_samples(run.samples[-1], run.means[-1], rcm_original, rcm_new, g)\n"
            'others = {} if literal is None else {"literal per-step reading": literal.cost}\n'
            'fig9 = figures.cost_by_iteration(run.cost, label="via-point reading", others=others)',
            "metrics = {\n"
            '    **pipeline.passage(run.means[0], rcm_new, g, prefix="initial_"),\n'
            "    **pipeline.passage(run.trajectory, rcm_new, g),\n"
            '    **pipeline.passage(run.samples[-1], rcm_new, g, prefix="last_samples_"),\n'
            '    "n_updates": len(run.cost),\n'
            '    "converged_at": run.converged_at,\n'
            '    "cost_first": run.cost[0], "cost_last": run.cost[-1],\n'
            '    "cost_ratio": run.cost[-1] / run.cost[0],\n'
            "}\n"
            "if literal is not None:\n"
            '    metrics.update(pipeline.passage(literal.trajectory, rcm_new, g, prefix="per_step_"))\n'
            'data = {"final_trajectory": run.trajectory, "rcm": rcm_new, "goal": g, "cost": run.cost,\n'
            '        "samples": run.samples.astype(np.float32), "means": run.means,\n'
            '        "snapshot_updates": run.snapshot_updates, "omega": run.omega,\n'
            '        "start": learned.start}\n'
            "if literal is not None:\n"
            "    data.update(per_step_trajectory=literal.trajectory, per_step_cost=literal.cost)\n"
            'results.save(results_dir, "pi2_new_rcm",\n'
            '             figures={"fig07_learning_new_rcm": fig7, "fig08_last_samples_new_rcm": fig8,\n'
            '                      "fig09_cost_new_rcm": fig9},\n'
            "             data=data, metrics=metrics)\n"
            "metrics",
        ],
    ),
    "robot_run": (
        "# Figs. 10-11: the robot performs the learned puncture\n\n*Fig. 10. Autonomous puncture "
        "by the robot via the new RCM. Fig. 11. The planned and the executed trajectory.* The path "
        "learned for P_RCM_new (as in notebook 05) is executed by the KUKA LWR4+ in PyBullet "
        "(DIRECT mode, physics stepping, joint position control): the tip follows the path, and "
        "once it is past the incision the shaft passes through the RCM.",
        ["seed", "rcm", "goal", "start", "demos", "dmp", "gmm", "pi2", "robot"],
        [
            LEARN.format(extra="") + "\nfrom rcmskill import robot as arm_sim\n\n"
            "learning, arm = pipeline.robot_run(learned, pi2, rcm, robot, seed)\n"
            "arm.metrics()",
            'width, height = robot["image"]\n'
            "shots = arm_sim.key_samples(arm.inserted)\n"
            "images = arm_sim.render(arm, shots, width=width, height=height)\n"
            "fig10 = figures.robot_snapshots(images, shots / arm.rate)\n"
            "fig11 = figures.robot_tracking(arm.tip_planned, arm.tip_executed, arm.inserted, arm.rcm,\n"
            "                               g, arm.rate, arm.shaft_rcm_distance(),\n"
            "                               shafts=arm.shaft_segments(shots))",
            'frames = np.linspace(0, len(arm.q) - 1, robot["frames"]).round().astype(int)\n'
            "movie = arm_sim.render(arm, frames, width=width, height=height)",
            "metrics = {\n"
            '    "robot": arm.robot, "tool_length_m": arm.tool_length, "rate_hz": arm.rate,\n'
            "    **arm.metrics(),\n"
            '    **pipeline.passage(learning.trajectory, rcm_new, g, prefix="path_"),\n'
            "}\n"
            'data = {"tip_planned": arm.tip_planned, "tip_executed": arm.tip_executed,\n'
            '        "tool_axis": arm.tool_axis, "axis_planned": arm.axis_planned,\n'
            '        "inserted": arm.inserted, "rcm": arm.rcm, "goal": g, "q": arm.q,\n'
            '        "q_planned": arm.q_planned, "q_limits": arm.q_limits,\n'
            '        "time": np.arange(len(arm.q)) / arm.rate, "snapshots": shots}\n'
            'results.save(results_dir, "robot_run",\n'
            '             figures={"fig10_robot_snapshots": fig10, "fig11_robot_tracking": fig11},\n'
            '             animations={"fig10_robot_run": (movie, robot["fps"])},\n'
            "             data=data, metrics=metrics)\n"
            "metrics",
        ],
    ),
}


def paper_config() -> dict:
    register()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return OmegaConf.to_container(compose("config"), resolve=True)


def parameters_source(cfg: dict, names) -> str:
    lines = ["# Parameters (the paper profile); papermill replaces them from conf/."]
    for name in names:
        lines.append(f"{name} = {pprint.pformat(cfg[name], width=92, sort_dicts=False)}")
    lines.append('results_dir = "../results"')
    return "\n".join(lines)


def main() -> None:
    cfg = paper_config()
    for name, stem in NOTEBOOKS.items():
        title, names, code = CELLS[name]
        nb = nbformat.v4.new_notebook()
        nb.metadata["kernelspec"] = {
            "name": "python3",
            "display_name": "Python 3",
            "language": "python",
        }
        nb.metadata["language_info"] = {"name": "python"}
        params = nbformat.v4.new_code_cell(parameters_source(cfg, names))
        params.metadata["tags"] = ["parameters"]
        nb.cells = [nbformat.v4.new_markdown_cell(title), params]
        nb.cells += [nbformat.v4.new_code_cell(c) for c in code]
        for i, cell in enumerate(nb.cells):
            cell["id"] = f"{stem}-{i}"
        nbformat.write(nb, ROOT / "notebooks" / f"{stem}.ipynb")


if __name__ == "__main__":
    main()
