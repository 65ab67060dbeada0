"""The vocabulary of a schedule: the paper's three tasks and the methods (a learner, with or
without the Bayesian-network improvement), parsed from the spellings users write
(``a``, ``ps``, ``ps+bn``, ``q+bn``, ``mymod:MyLearner+bn``) and shown back the same way."""

from __future__ import annotations

import re
from dataclasses import dataclass
from enum import StrEnum

from learning import BUILTIN_LEARNERS, learner_class

__all__ = ["BN_SUFFIX", "LEARNERS", "PAPER_METHODS", "PS", "PS_BN", "MethodSpec", "Task"]


class Task(StrEnum):
    """The paper's tasks, named by their EA (paper §3)."""

    A = "a"
    B = "b"
    C = "c"

    @property
    def escape(self) -> str:
        """The EA strategy of the task (``sim.ESCAPE_STRATEGIES``)."""
        return {"a": "static", "b": "flee", "c": "random"}[self.value]

    @classmethod
    def parse(cls, text: object, field: str = "experiment.task") -> Task:
        """``text`` as a Task; ValueError names ``field`` and the choices."""
        try:
            return cls(text)  # type: ignore[arg-type]  # any value: ValueError below
        except ValueError:
            raise ValueError(f"{field} = {text!r}: must be one of "
                             f"{', '.join(t.value for t in cls)}") from None


#: The built-in learners: profit sharing (the paper's), Q-learning, SARSA.
LEARNERS: tuple[str, ...] = tuple(BUILTIN_LEARNERS)
BN_SUFFIX = "+bn"
_FILENAME_UNSAFE = re.compile(r"[^A-Za-z0-9_.+-]")


@dataclass(frozen=True, order=True)
class MethodSpec:
    """A learner and whether the BN improvement is applied after ``improve_at``.

    >>> MethodSpec.parse("ps+bn")
    MethodSpec(learner='ps', bn=True)
    >>> str(MethodSpec("ps", False)), MethodSpec.parse("ps").with_bn(True).name
    ('ps', 'ps+bn')
    """

    learner: str
    bn: bool

    @classmethod
    def parse(cls, text: object, field: str = "experiment.method") -> MethodSpec:
        """A learner (built-in, or ``package.module:Class``, imported and checked against
        the ``learning.Learner`` protocol here, before any run), optionally with ``+bn``;
        ValueError names ``field`` and what is allowed."""
        if isinstance(text, MethodSpec):
            return text
        choices = ", ".join(f"{name}, {name}{BN_SUFFIX}" for name in LEARNERS)
        if not isinstance(text, str):
            raise ValueError(f"{field} = {text!r}: must be one of {choices} or "
                             f"package.module:Class[{BN_SUFFIX}]")
        learner, bn = (text[: -len(BN_SUFFIX)], True) if text.endswith(BN_SUFFIX) else (text,
                                                                                       False)
        try:
            learner_class(learner)
        except ValueError as exc:
            reason = str(exc).partition(": ")[2]
            raise ValueError(f"{field} = {text!r}: {reason}") from None
        return cls(learner, bn)

    @property
    def name(self) -> str:
        """The spelling users write and run folders carry: ``ps`` or ``ps+bn``."""
        return self.learner + (BN_SUFFIX if self.bn else "")

    @property
    def folder_name(self) -> str:
        """``name`` with anything that is not safe in a file name replaced by ``_``."""
        return _FILENAME_UNSAFE.sub("_", self.name)

    @property
    def label(self) -> str:
        """The paper's name beside ours where it has one: ``PM (ps)``, ``PM1 (ps+bn)``."""
        paper = {"ps": "PM", "ps+bn": "PM1"}.get(self.name)
        return self.name if paper is None else f"{paper} ({self.name})"

    def with_bn(self, bn: bool) -> MethodSpec:
        """The same learner with or without the improvement."""
        return MethodSpec(self.learner, bn)

    def __str__(self) -> str:
        return self.name


#: The paper's PM (profit sharing only) and PM1 (profit sharing with the BN improvement).
PS = MethodSpec("ps", False)
PS_BN = MethodSpec("ps", True)
PAPER_METHODS: tuple[MethodSpec, ...] = (PS, PS_BN)
