"""
Optimiser plugins: how the learner gets a world's generative model without importing it.

pf_ros must not depend on the executor's package, yet a continuous world's optimiser needs a
model of that world on the learner's side. A task's parameter file therefore names the
learner's optimiser (`optimiser: bicycle_cmaes`), resolved as

- an entry point of the group ``pf_ros.optimisers`` (a package that ships worlds registers
  its factories there; pf_sim_bridge registers cartpole_lspi, cartpole_cmaes, bicycle_cmaes),
- or a dotted path ``package.module:factory``.

The factory is called as factory(rng, **options) and returns a LinearOptimiser. Why a plugin
rather than rollouts served over the graph: the learner's model is cheap numpy (the cartpole
and bicycle simulators roll out hundreds of policies per call, vectorised), and a round trip
per generation through DDS would cost more than the rollouts; simulation workers remain
possible behind the same RolloutModel protocol.
"""
from importlib import import_module, metadata
from typing import Any, Callable

import numpy as np

#: The entry-point group optimiser factories register in.
GROUP = 'pf_ros.optimisers'


class PluginError(ValueError):
    """An optimiser name that resolves to nothing callable."""


def resolve(spec: str) -> Callable[..., Any]:
    """Return the factory named by an entry point of GROUP or a 'module:attribute' path."""
    if not isinstance(spec, str) or not spec.strip():
        raise PluginError(f'optimiser must be a non-empty name, got {spec!r}')
    spec = spec.strip()
    if ':' not in spec:
        found = [ep for ep in metadata.entry_points(group=GROUP) if ep.name == spec]
        if not found:
            names = sorted(ep.name for ep in metadata.entry_points(group=GROUP))
            raise PluginError(f'no optimiser {spec!r} in {GROUP}; installed: {names}')
        try:
            target = found[0].load()
        except (ImportError, AttributeError) as exc:
            raise PluginError(f'optimiser {spec!r} ({found[0].value}) does not load: '
                              f'{exc}') from None
    else:
        module, _, attr = spec.partition(':')
        try:
            target = import_module(module)
        except ImportError as exc:
            raise PluginError(f'cannot import {module!r} for optimiser {spec!r}: {exc}') from None
        for part in attr.split('.'):
            if not hasattr(target, part):
                raise PluginError(f'{module!r} has no {attr!r}')
            target = getattr(target, part)
    if not callable(target):
        raise PluginError(f'optimiser {spec!r} is not callable')
    return target


def load_optimiser(spec: str, rng: np.random.Generator, **options: Any) -> Any:
    """
    Build the optimiser named by spec; it must offer dim and optimise(W).

    PluginError for anything that goes wrong building it: a factory is a plugin's code, and
    whatever it raises is a refused parameter of the learner, which then waits (never dies).
    """
    factory = resolve(spec)
    try:
        optimiser = factory(rng, **options)
    except Exception as exc:  # noqa: B902 (a plugin's own code: any error is its refusal)
        raise PluginError(f'optimiser {spec!r} could not be built: {type(exc).__name__}: '
                          f'{exc}') from exc
    if not hasattr(optimiser, 'optimise') or not hasattr(optimiser, 'dim'):
        raise PluginError(f'optimiser {spec!r} returned {type(optimiser).__name__}, '
                          'which has no dim and optimise(W)')
    return optimiser
