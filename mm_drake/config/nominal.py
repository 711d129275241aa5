"""What a compensator's factory is given: the config as the controller knows it, never the
plant's true parameters or the scenario's disturbances (mm_drake.systems.custom calls every factory
with `nominal_config(config)`; `mm-drake bench` relies on it to compare learning laws fairly).

- `plant_parameters` are the controller's (Table I "Estimated" for the paper's pair);
- `scenario` is the default one (no friction, payload, noise or start offset: a law learns
  them from the signals it reads, as the network does);
- `team()` is a NominalTeam: the team's interface (sizes, joint indices, kinematics through
  the closure, the controller's model) with `parameters()` the nominal model; the team's
  description, its true parameters and its Drake plant are not reachable through it.

This is what is passed, not a sandbox: a factory is Python and could open the description file
that `config.system` names itself. The bench's test (tests/test_bench.py) checks what is
passed.
"""

from __future__ import annotations

import dataclasses as dc

from .schema import Config, ScenarioConfig

# The team attributes a factory may read (mm_drake.teams.base.Team and NewtonTeam's interface,
# the nominal model and the controller's functions of it).
VISIBLE = frozenset(
    {
        "name",
        "sizes",
        "independent",
        "dependent",
        "joint_names",
        "q2_state",
        "q2dot_state",
        "closed_chain_pose",
        "check_pose",
        "check_path",
        "poses_along",
        "arm_points",
        "object_point",
        "drawing",
        "arm_labels",
        "object_label",
        "bases",
        "force_units",
        "solve_closure",
        "residual",
        "residual_and_jacobian",
        "start",
        "nominal_parameters",
        "controller_model",
        "manifold_model",
        "terms",
        "spatial",
    }
)


class NominalTeam:
    """A team as a compensator's factory sees it: VISIBLE attributes only, and
    `parameters()` the nominal model (the controller's)."""

    def __init__(self, team):
        object.__setattr__(self, "_team", team)

    def parameters(self, payload: float = 0.0):
        """The nominal model (no payload: the controller does not know of one)."""
        return self._team.nominal_parameters.copy()

    def __getattr__(self, name):
        if name in VISIBLE:
            return getattr(self._team, name)
        raise AttributeError(
            f"{name!r}: a compensator's factory sees the team's nominal model only "
            f"(mm_drake.config.nominal); it may read {', '.join(sorted(VISIBLE | {'parameters'}))}"
        )

    def __setattr__(self, name, value):
        raise AttributeError(f"{name!r}: the team a factory is given cannot be changed")


@dc.dataclass
class NominalConfig(Config):
    """A Config whose team() is the NominalTeam of the config's team."""

    def team(self):
        # the team with this config's tables, whose plant_parameters are the controller's: the
        # team object behind the NominalTeam holds no true parameter of the paper's pair either
        team = super().team()
        tables = (self.plant_parameters.build(), self.controller_parameters.build())
        return NominalTeam(team.with_tables(*tables))


def nominal_config(config: Config) -> NominalConfig:
    """The config a factory is called with: the plant's parameters replaced by the
    controller's, the scenario by the default one, team() a NominalTeam."""
    fields = {f.name: getattr(config, f.name) for f in dc.fields(Config)}
    fields["plant_parameters"] = dc.replace(config.controller_parameters)
    fields["scenario"] = ScenarioConfig()
    return NominalConfig(**fields)
