"""How the control error answers the compensating signal: D = d(Delta_v)/dv, measured.

The learning rule of eq. (16) (and Theorem 2's proof) takes d(Delta_v)/dv = -I. This measures
the real sensitivity of the closed loop without a network: trials with a constant v = eps e_k
added, against one with v = 0; D(t) column k = (Delta_v_k(t) - Delta_v_0(t)) / eps, then its
average over the trial after t_skip. The update is a descent direction for mu^2 in every
direction only when the symmetric part of D is negative definite.
"""

from __future__ import annotations

import numpy as np

from ..chain.learning_law import gauss_newton_preconditioner
from ..config.schema import Config
from .trial_runner import TrialRunner


def control_error_sensitivity(config: Config, eps: float = 0.05, t_skip: float = 0.1):
    """(D averaged over the trial (n, n), sample times, D(t) (n, n, samples)) of config (the
    compensator, if any, is switched off)."""
    import dataclasses as dc

    config = dc.replace(
        config,
        network=dc.replace(config.network, enabled=False),
        baseline=dc.replace(config.baseline, kind="none", factory="", parameters={}),
    )
    runner = TrialRunner(config)
    controller = runner.diagram.GetSubsystemByName("controller")

    def delta_v(v):  # the fixed v stays on the controller's input across trials
        controller.GetInputPort("v").FixValue(
            controller.GetMyMutableContextFromRoot(runner.context), v
        )
        log = runner.run_trial(1)
        return log.times, log.delta_v

    sizes = runner.team.sizes
    n = sizes.independent + sizes.constraints  # dim(Delta_v) = dim(v)
    times, base = delta_v(np.zeros(n))
    columns = [(delta_v(eps * e)[1] - base) / eps for e in np.eye(n)]
    D_t = np.stack(columns, axis=1)  # [row, column k, time]
    return D_t[:, :, times >= t_skip].mean(axis=2), times, D_t


def probe_preconditioner(config: Config):
    """What network.preconditioner asks for, measured on the closed loop without the network:
    P = -D^T of the trial's average D (probe), or its samples along the trial with their period
    (probe_time); None when it asks for none."""
    n = config.network
    if n.preconditioner == "none":
        return None
    D, times, D_t = control_error_sensitivity(config)
    if n.preconditioner == "probe":
        return gauss_newton_preconditioner(D)
    samples = np.stack([gauss_newton_preconditioner(D_t[:, :, k]) for k in range(len(times))])
    return samples, config.simulation.publish_period
