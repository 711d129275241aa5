"""The law's side of an isolated law (mm_drake.systems.isolated): `python -I -B -m
mm_drake.systems.law_worker FD` in the sandbox of mm_drake.systems.law_sandbox, talking over the
socket FD in the frames of mm_drake.systems.law_protocol.

It builds the law from what the first message holds (the factory's source or module, and the
nominal config's YAML: the controller's model, the default scenario, no task family), checks it
against the contract (mm_drake.systems.custom.check_compensator) and then only answers:
STEP (the time and the law's inputs at a sample: its v after the law's own dynamics ran to
then with the inputs held since the sample before), START_TRIAL, END_TRIAL, LEARNED,
SET_LEARNED, SET_LEARNING, CLOSE. Any error is sent back as one line (ERROR) and the worker
exits."""

from __future__ import annotations

import socket
import sys
import types

import numpy as np

from . import law_protocol as P


def _load(init: dict):
    from ..core.factories import split_factory

    where, attribute = split_factory(init["factory"])
    if init.get("source") is not None:  # a file's law: its text, run as a module of its own
        module = types.ModuleType("isolated_law")
        module.__file__ = init["label"]
        sys.modules[module.__name__] = module
        exec(compile(init["source"], init["label"], "exec"), module.__dict__)
    else:
        import importlib

        if init.get("path"):
            sys.path.insert(0, init["path"])
        module = importlib.import_module(where)
    try:
        return getattr(module, attribute)
    except AttributeError:
        raise AttributeError(f"{where!r} has no attribute {attribute!r}") from None


def build(init: dict):
    """(system, context, simulator, inputs) of the law the INIT message names."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
    from pydrake.systems.framework import System

    from ..config.nominal import nominal_config
    from ..config.schema import Config, apply_layer
    from ..core.checks import read_yaml
    from .custom import check_compensator

    config = apply_layer(Config(), read_yaml(init["config"], "the nominal config"))
    factory = _load(init)
    system = factory(nominal_config(config))
    if not isinstance(system, System):
        raise TypeError(f"the factory returned a {type(system).__name__}, not a Drake system")
    sizes = config.team().sizes
    check_compensator(system, sizes)
    simulator = Simulator(system)
    ApplySimulatorConfig(config.simulation.simulator, simulator)
    context = simulator.get_mutable_context()
    inputs = []
    for index in range(system.num_input_ports()):
        port = system.get_input_port(index)
        port.FixValue(context, np.zeros(port.size()))
        inputs.append((port.get_name(), port.size(), port))
    return system, context, simulator, inputs


def serve(sock: socket.socket) -> None:
    import pydrake.systems.analysis  # noqa: F401  the package's own imports, before the law's
    import pydrake.systems.framework  # noqa: F401  code runs (their time is not the law's)

    from ..config import nominal, schema  # noqa: F401
    from .custom import learned_state, set_learned_state

    P.send(sock, P.LOADED)
    kind, payload = P.receive(sock)
    if kind != P.INIT:
        raise RuntimeError("the first message must be INIT")
    system, context, simulator, inputs = build(P.json_of(payload))
    v_port = system.GetOutputPort("v")
    hooks = [h for h in ("end_trial", "set_learning", "start_trial") if hasattr(system, h)]
    # a law without discrete or abstract state has no updates to run at t (and one without any
    # state nothing to advance): each skipped call saves some 60 us per sample
    updates = bool(context.num_discrete_state_groups() or context.num_abstract_states())
    dynamics = updates or bool(context.num_continuous_states())
    P.send_json(
        sock,
        P.READY,
        {
            "inputs": [[name, size] for name, size, _ in inputs],
            "v": v_port.size(),
            "learned": int(learned_state(system, context).size),
            "hooks": hooks,
            "name": system.get_name() or type(system).__name__,
        },
    )
    while True:
        kind, payload = P.receive(sock)
        if kind == P.STEP:
            values = np.frombuffer(payload, dtype=np.float64)
            t, start = float(values[0]), 1
            if dynamics and t > context.get_time():
                simulator.AdvanceTo(t)  # the law's own dynamics, the inputs held since the last
            for _, size, port in inputs:
                port.FixValue(context, values[start : start + size])
                start += size
            if updates:
                simulator.AdvancePendingEvents()  # its updates at t see the inputs of t
            else:
                context.SetTime(t)
            P.send_array(sock, P.VALUES, v_port.Eval(context))
        elif kind == P.START_TRIAL:
            trial = P.json_of(payload)["trial"]
            context.SetTime(0.0)
            simulator.Initialize()
            if "start_trial" in hooks:
                system.start_trial(context, trial)
            P.send_array(sock, P.VALUES, np.zeros(0))
        elif kind == P.END_TRIAL:
            values = np.frombuffer(payload, dtype=np.float64)
            samples = int(values[0])
            times = values[1 : 1 + samples].copy()
            delta_v = values[1 + samples :].reshape(-1, samples).copy()
            if "end_trial" in hooks:
                system.end_trial(context, times, delta_v)
            P.send_array(sock, P.VALUES, np.zeros(0))
        elif kind == P.LEARNED:
            P.send_array(sock, P.VALUES, learned_state(system, context))
        elif kind == P.SET_LEARNED:
            set_learned_state(system, context, np.frombuffer(payload, dtype=np.float64).copy())
            P.send_array(sock, P.VALUES, np.zeros(0))
        elif kind == P.SET_LEARNING:
            if "set_learning" in hooks:
                system.set_learning(context, bool(P.json_of(payload)["learning"]))
            P.send_array(sock, P.VALUES, np.zeros(0))
        elif kind == P.CLOSE:
            return
        else:
            raise RuntimeError(f"unknown message {kind}")


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    sock = socket.socket(fileno=int(argv[0]))
    try:
        serve(sock)
    except Exception as error:
        from ..core.factories import error_line

        try:
            P.send(sock, P.ERROR, error_line(error).encode("utf-8", "replace")[: P.TEXT_LIMIT])
        except OSError:
            pass
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
