"""Learners by name: the built-in ``ps``, ``q`` and ``sarsa``, or a user's class as
``package.module:Class`` (the config's ``experiment.learner``; docs/learners.md). A bad name,
an import that fails or a class that is not a ``learning.Learner`` is one ValueError line,
so a command can refuse it before any run starts."""

from __future__ import annotations

import importlib
import random
from typing import Any

from learning.params import LearningParams
from learning.profit_sharing import ProfitSharing
from learning.protocol import LEARNER_METHODS, Learner
from learning.td import QLearning, Sarsa
from learning.user_code import CheckedLearner

__all__ = ["BUILTIN_LEARNERS", "learner_class", "make_learner"]

#: The built-in learners by their config name.
BUILTIN_LEARNERS: dict[str, type[Any]] = {"ps": ProfitSharing, "q": QLearning, "sarsa": Sarsa}


def learner_class(spec: str) -> type[Any]:
    """The class named by ``spec`` (a built-in name or ``package.module:Class``), checked to
    have every method of the ``Learner`` protocol.

    >>> learner_class("q").__name__
    'QLearning'
    >>> learner_class("learning.td:Sarsa").__name__
    'Sarsa'
    >>> learner_class("qlearning")
    Traceback (most recent call last):
    ...
    ValueError: learner = 'qlearning': must be one of ps, q, sarsa or package.module:Class
    """
    if not isinstance(spec, str):
        raise ValueError(f"learner = {spec!r}: must be a string")
    if spec in BUILTIN_LEARNERS:
        return BUILTIN_LEARNERS[spec]
    module_name, sep, name = spec.partition(":")
    if not sep or not module_name or not name:
        raise ValueError(f"learner = {spec!r}: must be one of {', '.join(BUILTIN_LEARNERS)} "
                         "or package.module:Class")
    try:
        obj: Any = importlib.import_module(module_name)
    except Exception as error:  # the user's module: any failure is one line
        raise ValueError(f"learner = {spec!r}: cannot import {module_name!r} "
                         f"({type(error).__name__}: {error})") from None
    for part in name.split("."):
        if not hasattr(obj, part):
            raise ValueError(f"learner = {spec!r}: {module_name!r} has no {name!r}")
        obj = getattr(obj, part)
    if not isinstance(obj, type):
        raise ValueError(f"learner = {spec!r}: {name} is not a class")
    missing = [m for m in LEARNER_METHODS if not callable(getattr(obj, m, None))]
    if missing:
        raise ValueError(f"learner = {spec!r}: {name} is not a learning.Learner: it has no "
                         f"{', '.join(missing)} (docs/learners.md)")
    return obj


def make_learner(spec: str, params: LearningParams, rng: random.Random) -> Learner:
    """A new learner: ``learner_class(spec)(params, rng)``, checked.

    >>> make_learner("ps", LearningParams(), random.Random(0)).value_name
    'strength'
    """
    cls = learner_class(spec)
    try:
        learner = cls(params, rng)
    except Exception as error:
        raise ValueError(f"learner = {spec!r}: {cls.__name__}(params, rng) failed "
                         f"({type(error).__name__}: {error})") from None
    if not isinstance(getattr(learner, "value_name", None), str):
        raise ValueError(f"learner = {spec!r}: {cls.__name__} has no value_name string "
                         "(docs/learners.md)")
    if spec not in BUILTIN_LEARNERS:
        # A user's class: every call checked (an action out of range or an exception is one
        # line naming the method), so a broken learner never ends in a trial loop traceback.
        return CheckedLearner(learner, spec)  # type: ignore[return-value]
    return learner
