"""The public registry: the methods, feedback loops and rows ``pneumatic-servo bench`` can run.

* A **loop** (:func:`register_loop`) is a feedback law with its tuning: the ZN-PID, the grid
  PID, the fuzzy PD, the force loop. Alone, it is a benchmark row of its own name.
* A **method** (:func:`register_method`) is a controller or a learner. A method that takes a
  loop (``takes_loop=True``: every ILC, the residual policy, the oracle) runs on any registered
  loop: the row ``METHOD@LOOP`` (``q-ilc@force-pd``), or ``METHOD`` on its default loop.
* An **alias** (:func:`register_alias`) names a row (``q-ilc-force`` is ``q-ilc@force-pd``).

:func:`get` resolves any of these names to a :class:`Row`: its configuration class (the method's
settings and the loop's, composed), ``check`` and ``build``. Outside packages plug in through the
entry-point group :data:`ENTRY_POINT_GROUP`: each entry point names a callable that registers its
methods, loops or tasks (or a module whose import does), loaded at the first lookup, so ``pip
install`` of a package that declares one makes ``pneumatic-servo bench --methods theirs`` work.

Registrations made at run time in a script reach the benchmark's worker processes only when
they are made at import time of an importable module (an entry point, or a module the
worker imports): a process pool pickles each row's builders by reference.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import importlib.metadata
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from agents.core.agent import Actuator, EpisodicAgent, Feedback
from agents.core.rig import Rig, as_rig
from agents.core.settings import MethodConfig
from pneumatic_gym.config import TrialConfig

__all__ = [
    "ENTRY_POINT_GROUP",
    "Built",
    "Context",
    "Loop",
    "LoopSpec",
    "MethodSpec",
    "Row",
    "alias_target",
    "composed_config",
    "config_part",
    "default_names",
    "get",
    "get_loop",
    "get_method",
    "load_plugins",
    "loop_names",
    "method_names",
    "names",
    "register_alias",
    "register_loop",
    "register_method",
    "suggest",
]

#: the entry-point group outside packages declare their registrations in
ENTRY_POINT_GROUP = "pneumatic_gym.plugins"

#: the families rows belong to (tables group and compare rows by family)
FAMILIES = ("feedback", "ilc", "wilc", "rl", "oracle")


@dataclass(frozen=True)
class Context:
    """What a builder gets besides its configuration.

    Attributes:
        rig: the :class:`~agents.core.rig.Rig` it tunes on: the trial, a datasheet and
            counted envs that report what the sensors measure (a trial configuration given
            here is wrapped in a rig without model access).
        seed: the tuning seed.
        progress: show progress bars.
        executor: an :mod:`agents.bench.executor` executor to spread a population over (or None).
        log_dir: a folder for training logs (or None).
    """

    rig: Rig
    seed: int = 0
    progress: bool = False
    executor: Any = None
    log_dir: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.rig, Rig):
            object.__setattr__(self, "rig", as_rig(self.rig))


@dataclass
class Built:
    """What a row's build returns.

    Attributes:
        agent: the tuned agent, its learning state fresh (trial 1 next).
        tuning_steps: env steps of every tuning run (ZN scans, grids, GA, PPO training, the
            loop's own tuning). A builder may leave it None: :meth:`Row.build` sets it from the
            rig's counter; a number a builder gives must equal that count.
        info: JSON-able tuned values (gains, hyperparameters, fitness, curves).
        tuned: the tuning results themselves (e.g. ``"zn"`` a ZNResult) for scripts.
        charges: the steps in ``tuning_steps`` the rig was charged rather than stepped:
            (what, env steps) pairs (a memoized tuning, a worker's runs, a design-time search).
    """

    agent: EpisodicAgent
    tuning_steps: int | None = None
    info: dict[str, Any] = field(default_factory=dict)
    tuned: dict[str, Any] = field(default_factory=dict)
    charges: list[tuple[str, int]] = field(default_factory=list)


@dataclass
class Loop:
    """A built feedback loop: what a learner on it needs.

    Attributes:
        name: the loop's registered name.
        feedback: ``feedback(B)`` makes the feedback law for B plants (on the error [m]).
        alone: ``alone()`` makes the loop by itself as an agent of one plant (the loop's row).
        env_steps: env steps its tuning took (ZN scan, identification, grid); None: the rig's
            count (set by :meth:`Row.build`); a number given must equal that count.
        actuator: ``actuator(B)`` makes the inner loop between the learner and the valve, or
            None; with one, the learner's profile is in the actuator's units.
        first_trial: ``first_trial()`` makes a start-up law for trial 1 (the ZN-PID of the
            fuzzy loop), or None.
        u_max: bound of the learned profile, in the loop's units.
        unit: the unit of the learned profile and of u^l, u^f (``"valve command"``, ``"N"``).
        label: the loop's name in tables and agent names (default: ``name``).
        info: JSON-able tuned values of the loop.
        tuned: the tuning results themselves.
        response: ``response(M)`` the loop's modelled impulse response float[M] from its
            learned profile to the position [m per profile unit] (h[j]: sample t + 1 + j per
            unit at t), from the model it was designed on; None when it has none.
    """

    name: str
    feedback: Callable[[int], Feedback]
    alone: Callable[[], EpisodicAgent]
    env_steps: int | None
    actuator: Callable[[int], Actuator] | None = None
    first_trial: Callable[[], Feedback] | None = None
    u_max: float = 1.0
    unit: str = "valve command"
    label: str = ""
    info: dict[str, Any] = field(default_factory=dict)
    tuned: dict[str, Any] = field(default_factory=dict)
    response: Callable[[int], Any] | None = None

    def __post_init__(self) -> None:
        self.label = self.label or self.name


@dataclass(frozen=True)
class LoopSpec:
    """A registered feedback loop (see :func:`register_loop`, whose arguments these are).

    Attributes:
        name: the loop's name, also its row's alone.
        summary: one line for ``pneumatic-servo methods``.
        config_cls: its frozen settings class.
        build: ``build(ctx, config) -> Loop``.
        check: ``check(rig, config)``, raising ValueError before any work; or None.
        learner_defaults: per method name, that method's setting defaults on this loop.
        default: the loop alone is a row of the default benchmark.
        cost: relative cost of its row per trial sample.
        unit: the unit of the profile a learner learns on it.
        modelled: its built :class:`Loop` has a ``response`` (a model of itself).
    """

    name: str
    summary: str
    config_cls: type[MethodConfig]
    build: Callable[[Context, Any], Loop]
    check: Callable[[Rig, Any], None] | None = None
    learner_defaults: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    default: bool = False
    cost: float = 1.0
    unit: str = "valve command"
    modelled: bool = False


@dataclass(frozen=True)
class MethodSpec:
    """A registered method (see :func:`register_method`, whose arguments these are).

    Attributes:
        name: the method's name.
        summary: one line for ``pneumatic-servo methods``.
        config_cls: its frozen settings class.
        build: ``build(ctx, config) -> Built``, or ``build(ctx, config, loop)`` with
            ``takes_loop``.
        check: ``check(rig, config)``, raising ValueError before any work; or None.
        learns: it learns between trials.
        takes_loop: it runs on a feedback loop (``NAME@LOOP`` rows).
        default_loop: the loop of the row ``NAME`` (None without ``takes_loop``).
        family: one of :data:`FAMILIES`.
        default: ``NAME`` is a row of the default benchmark.
        model_access: it reads the true plant (an oracle).
        applies: ``applies(task)`` is False for tasks it cannot run on; or None (all).
        cost: relative cost per trial sample.
        units: the loop units it can learn in (None: any).
    """

    name: str
    summary: str
    config_cls: type[MethodConfig]
    build: Callable[..., Built]
    check: Callable[[Rig, Any], None] | None = None
    learns: bool = True
    takes_loop: bool = False
    default_loop: str | None = None
    family: str = "ilc"
    default: bool = False
    model_access: bool = False
    applies: Callable[[TrialConfig], bool] | None = None
    cost: float = 1.0
    units: tuple[str, ...] | None = None


_METHODS: dict[str, MethodSpec] = {}
_LOOPS: dict[str, LoopSpec] = {}
_ALIASES: dict[str, str] = {}
#: the rows of the default benchmark and of ``names()``, in registration order
_NAMED: dict[str, None] = {}
#: the aliases that are rows of the default benchmark
_DEFAULT_ALIASES: set[str] = set()
_PLUGINS_LOADED = False


def _check_name(name: str) -> None:
    if not isinstance(name, str) or not name or "@" in name or "," in name or name != name.strip():
        raise ValueError(
            f"a registered name must be a non-empty string without '@' or ',': {name!r}"
        )
    if name in _METHODS or name in _LOOPS or name in _ALIASES:
        raise ValueError(f"{name!r} is already registered")


def _check_config_cls(name: str, config_cls: Any) -> None:
    if not (isinstance(config_cls, type) and issubclass(config_cls, MethodConfig)):
        raise TypeError(f"{name}: config_cls must be a MethodConfig subclass, got {config_cls!r}")


def register_loop(
    name: str,
    *,
    summary: str,
    config_cls: type[MethodConfig],
    build: Callable[[Context, Any], Loop],
    check: Callable[[Rig, Any], None] | None = None,
    learner_defaults: Mapping[str, Mapping[str, Any]] | None = None,
    default: bool = False,
    cost: float = 1.0,
    unit: str = "valve command",
    modelled: bool = False,
) -> LoopSpec:
    """Register a feedback loop: every method that takes a loop can then run on it.

    Args:
        name: the loop's name, also the name of its row alone (``force-pd``).
        summary: one line for ``pneumatic-servo methods``.
        config_cls: its frozen settings (a :class:`~agents.core.settings.MethodConfig`).
        build: ``build(ctx, config) -> Loop``; tunes the loop on ``ctx.rig`` (whose counter
            is its budget).
        check: ``check(rig, config)`` raises ValueError when the settings cannot run on the
            task (before any work); optional.
        learner_defaults: per method name, defaults of that method's settings on this loop (its
            gains in this loop's units), e.g. ``{"q-ilc": {"ilc_gammas": (2000.0, 4000.0)}}``.
        default: the loop alone is a row of the default benchmark.
        cost: relative cost of the loop's row per trial sample (the scheduler starts the
            costliest units first).
        unit: the unit of the profile a learner learns on it (``"valve command"``, ``"N"``).
        modelled: its built :class:`Loop` has a ``response`` (a model of itself), which a
            learner's settings may ask for (:meth:`MethodConfig.loop_model_needed`).

    Returns:
        The :class:`LoopSpec`.
    """
    _check_name(name)
    _check_config_cls(name, config_cls)
    defaults = {
        m: {k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}
        for m, d in (learner_defaults or {}).items()
    }
    spec = LoopSpec(
        name, summary, config_cls, build, check, defaults, default, cost, unit, bool(modelled)
    )
    _LOOPS[name] = spec
    _NAMED[name] = None
    return spec


def register_method(
    name: str,
    *,
    summary: str,
    config_cls: type[MethodConfig],
    build: Callable[..., Built],
    check: Callable[[Rig, Any], None] | None = None,
    learns: bool = True,
    takes_loop: bool = False,
    default_loop: str | None = None,
    family: str = "ilc",
    default: bool = False,
    model_access: bool = False,
    applies: Callable[[TrialConfig], bool] | None = None,
    cost: float = 1.0,
    units: tuple[str, ...] | None = None,
) -> MethodSpec:
    """Register a method (a controller or a learner).

    Args:
        name: the method's name (``--methods NAME``).
        summary: one line for ``pneumatic-servo methods``.
        config_cls: its frozen settings (a :class:`~agents.core.settings.MethodConfig`).
        build: without a loop, ``build(ctx, config) -> Built``; with ``takes_loop``,
            ``build(ctx, config, loop) -> Built`` with the built :class:`Loop` (its
            ``env_steps`` are added to the row's budget by the registry).
        check: ``check(rig, config)`` raises ValueError when the settings cannot run on the
            task (before any work); optional. With a loop, it gets the method's settings only.
        learns: it learns between trials (an ILC) rather than being fixed for its evaluation.
        takes_loop: it runs on a feedback loop (``NAME@LOOP`` rows).
        default_loop: the loop of the row ``NAME`` (needed with ``takes_loop``).
        family: one of :data:`FAMILIES` (``feedback``, ``ilc``, ``wilc``, ``rl``, ``oracle``).
        default: ``NAME`` is a row of the default benchmark.
        model_access: it reads the true plant (an oracle): its rows are labelled so.
        applies: ``applies(task)`` is False for tasks it cannot run on (skipped); optional.
        cost: relative cost per trial sample (the scheduler starts the costliest units first).
        units: the loop units it can learn in (None: any), e.g. ``("valve command",)`` for a
            method whose model or probe is in valve-command units.

    Returns:
        The :class:`MethodSpec`.
    """
    _check_name(name)
    _check_config_cls(name, config_cls)
    if family not in FAMILIES:
        raise ValueError(f"{name}: family must be one of {', '.join(FAMILIES)}, got {family!r}")
    if takes_loop and default_loop is None:
        raise ValueError(f"{name}: a method that takes a loop needs a default_loop")
    if not takes_loop and default_loop is not None:
        raise ValueError(f"{name}: default_loop is given but takes_loop is False")
    spec = MethodSpec(
        name,
        summary,
        config_cls,
        build,
        check,
        learns,
        takes_loop,
        default_loop,
        family,
        default,
        model_access,
        applies,
        cost,
        None if units is None else tuple(units),
    )
    _METHODS[name] = spec
    _NAMED[name] = None
    return spec


def register_alias(name: str, target: str, *, default: bool = False) -> None:
    """Register ``name`` as another name of the row ``target`` (``METHOD@LOOP``).

    Args:
        name: the alias.
        target: a row name that :func:`get` resolves (checked when the alias is looked up).
        default: the alias is a row of the default benchmark.
    """
    _check_name(name)
    _ALIASES[name] = target
    _NAMED[name] = None
    if default:
        _DEFAULT_ALIASES.add(name)


def load_plugins() -> list[str]:
    """Load the registrations of installed packages (entry-point group
    :data:`ENTRY_POINT_GROUP`), once per process. A plugin that fails to load is skipped with a
    warning naming it.

    Returns:
        The names of the entry points loaded in this call.
    """
    global _PLUGINS_LOADED
    if _PLUGINS_LOADED:
        return []
    _PLUGINS_LOADED = True
    loaded = []
    for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        before = (set(_METHODS), set(_LOOPS), set(_ALIASES))
        try:
            obj = ep.load()
            if callable(obj):
                obj()
            for name in sorted(set(_METHODS) - before[0]) + sorted(set(_ALIASES) - before[2]):
                get(name)  # every new row resolves (its loop, alias target and units exist)
            for name in sorted(set(_LOOPS) - before[1]):
                _row(None, _LOOPS[name], name)
            loaded.append(ep.name)
        except Exception as exc:  # a broken plugin must not break the benchmark
            for table, old in zip((_METHODS, _LOOPS, _ALIASES), before, strict=True):
                for name in set(table) - old:  # roll its registrations back
                    del table[name]
                    _NAMED.pop(name, None)
                    _DEFAULT_ALIASES.discard(name)
            warnings.warn(
                f"plugin {ep.name!r} ({ep.value}) of group {ENTRY_POINT_GROUP} failed to load "
                f"and was left out: {type(exc).__name__}: {exc}",
                RuntimeWarning,
                stacklevel=2,
            )
    return loaded


def suggest(name: str, known: list[str] | tuple[str, ...]) -> str:
    """A ``"; did you mean 'x'?"`` suffix for an unknown ``name`` (empty when nothing is close).

    Args:
        name: the unknown name.
        known: the valid names.

    Returns:
        The suffix, or ``""``.
    """
    close = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def method_names() -> tuple[str, ...]:
    """The registered methods, in registration order."""
    load_plugins()
    return tuple(_METHODS)


def loop_names() -> tuple[str, ...]:
    """The registered loops, in registration order."""
    load_plugins()
    return tuple(_LOOPS)


def names() -> tuple[str, ...]:
    """The named rows (loops alone, methods on their default loop, aliases), in registration
    order: the benchmark's order."""
    load_plugins()
    return tuple(_NAMED)


def default_names() -> tuple[str, ...]:
    """The rows ``pneumatic-servo bench`` runs when ``--methods`` is not given."""
    out = []
    for n in names():
        if n in _ALIASES:
            if n in _DEFAULT_ALIASES:
                out.append(n)
        elif n in _LOOPS:
            if _LOOPS[n].default:
                out.append(n)
        elif _METHODS[n].default:
            out.append(n)
    return tuple(out)


def alias_target(name: str) -> str | None:
    """The row an alias names, or None when ``name`` is no alias.

    Args:
        name: a name.

    Returns:
        The target row name, or None.
    """
    load_plugins()
    return _ALIASES.get(name)


def get_method(name: str) -> MethodSpec:
    """The registered method ``name`` (ValueError naming the known ones otherwise).

    Args:
        name: the method's name.

    Returns:
        Its :class:`MethodSpec`.

    Raises:
        ValueError: no method has that name (the message suggests the nearest).
    """
    load_plugins()
    if name not in _METHODS:
        raise ValueError(
            f"unknown method {name!r}{suggest(name, tuple(_METHODS))}; known methods: "
            f"{', '.join(_METHODS)}"
        )
    return _METHODS[name]


def get_loop(name: str) -> LoopSpec:
    """The registered loop ``name`` (ValueError naming the known ones otherwise).

    Args:
        name: the loop's name.

    Returns:
        Its :class:`LoopSpec`.

    Raises:
        ValueError: no loop has that name (the message suggests the nearest).
    """
    load_plugins()
    if name not in _LOOPS:
        raise ValueError(
            f"unknown loop {name!r}{suggest(name, tuple(_LOOPS))}; known loops: {', '.join(_LOOPS)}"
        )
    return _LOOPS[name]


# ---- rows -------------------------------------------------------------------------------------
def _fields(cls: type) -> dict[str, dataclasses.Field[Any]]:
    return {f.name: f for f in dataclasses.fields(cls) if "kind" in f.metadata}


@functools.cache
def composed_config(
    method_cls: type[MethodConfig],
    loop_cls: type[MethodConfig],
    defaults: tuple[tuple[str, Any], ...] = (),
) -> type[MethodConfig]:
    """The configuration class of a ``METHOD@LOOP`` row: the method's settings and the loop's,
    with the loop's defaults for that method (memoized: one class per combination).

    Args:
        method_cls: the method's configuration class.
        loop_cls: the loop's configuration class.
        defaults: ``(field, value)`` pairs that replace the method's defaults.

    Returns:
        A frozen dataclass deriving from both (so ``isinstance`` holds for each).
    """
    if issubclass(loop_cls, method_cls) or issubclass(method_cls, loop_cls):
        raise TypeError(f"{method_cls.__name__} and {loop_cls.__name__} overlap")
    own = _fields(method_cls)
    changed = []
    for fname, value in defaults:
        if fname not in own:
            raise ValueError(
                f"loop default {fname!r} is not a setting of {method_cls.__name__}"
                f"{suggest(fname, tuple(own))}"
            )
        f = own[fname]
        changed.append((fname, f.type, dataclasses.field(default=value, metadata=f.metadata)))
    cls = dataclasses.make_dataclass(
        f"{method_cls.__name__}On{loop_cls.__name__}",
        changed,
        bases=(method_cls, loop_cls),
        frozen=True,
        namespace={"__reduce__": _reduce_composed, "__module__": __name__},
    )
    cls._parts = (method_cls, loop_cls, defaults)  # type: ignore[attr-defined]
    return cls


def _reduce_composed(self: Any) -> tuple[Any, ...]:
    """Pickle a composed configuration by its parts (its class is made at run time)."""
    values = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
    return (_rebuild_composed, (*type(self)._parts, values))


def _rebuild_composed(
    method_cls: type[MethodConfig],
    loop_cls: type[MethodConfig],
    defaults: tuple[tuple[str, Any], ...],
    values: dict[str, Any],
) -> MethodConfig:
    return composed_config(method_cls, loop_cls, defaults)(**values)


def config_part(cfg: Any, cls: type[MethodConfig]) -> Any:
    """The part of a (composed) configuration that belongs to one of its classes.

    Args:
        cfg: a row's configuration.
        cls: the method's or the loop's configuration class.

    Returns:
        ``cls`` built from ``cfg``'s values of its fields.
    """
    names = [
        f.name for f in dataclasses.fields(cls) if f.init
    ]  # plain fields too, not only settings
    return cls(**{n: getattr(cfg, n) for n in names})


@dataclass(frozen=True)
class Row:
    """One benchmark row: a method alone, a loop alone, or a method on a loop.

    Attributes:
        name: the name it was asked by.
        method: the method (None for a loop alone).
        loop: the loop (None for a method that takes none).
        config_cls: its configuration class (the method's and the loop's settings composed).
    """

    name: str
    method: MethodSpec | None
    loop: LoopSpec | None
    config_cls: type[MethodConfig]

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle by its parts: a composed configuration class is made at run time."""
        return (_row, (self.method, self.loop, self.name))

    @property
    def summary(self) -> str:
        """One line: what the row runs."""
        if self.method is None:
            assert self.loop is not None
            return self.loop.summary
        if self.loop is None:
            return self.method.summary
        return f"{self.method.summary}, on {self.loop.name}"

    @property
    def canonical(self) -> str:
        """``METHOD@LOOP``, ``METHOD`` or ``LOOP``."""
        if self.method is None:
            assert self.loop is not None
            return self.loop.name
        return self.method.name if self.loop is None else f"{self.method.name}@{self.loop.name}"

    @property
    def learns(self) -> bool:
        """It learns between trials."""
        return self.method is not None and self.method.learns

    @property
    def family(self) -> str:
        """The row's family (:data:`FAMILIES`)."""
        return "feedback" if self.method is None else self.method.family

    @property
    def model_access(self) -> bool:
        """It reads the true plant (an oracle)."""
        return self.method is not None and self.method.model_access

    @property
    def cost(self) -> float:
        """Relative cost per trial sample."""
        parts = [p.cost for p in (self.method, self.loop) if p is not None]
        return max(parts)

    def applies(self, task: TrialConfig) -> bool:
        """Whether the row can run on ``task`` at all (the oracle: repeatable tasks only).

        Args:
            task: the trial configuration.

        Returns:
            False when the method declares it cannot run on ``task``.
        """
        return self.method is None or self.method.applies is None or self.method.applies(task)

    def config(self, **changes: Any) -> Any:
        """The row's configuration: the defaults with ``changes`` (validated).

        Args:
            changes: setting name → value, of the method's or the loop's settings.

        Returns:
            An instance of :attr:`config_cls`.

        Raises:
            ValueError: a value outside its setting's range.
        """
        return self.config_cls(**changes)

    def _config(self, config: MethodConfig | None) -> Any:
        if config is None:
            return self.config_cls()
        if (
            self.method is not None
            and self.loop is not None
            and type(config) is self.method.config_cls
        ):  # the method's own settings: the loop's part takes the loop's defaults
            mine = {f.name: getattr(config, f.name) for f in dataclasses.fields(config) if f.init}
            return self.config_cls(**mine)
        if not isinstance(config, self.config_cls):
            raise ValueError(
                f"method {self.name!r} takes a {self.config_cls.__name__}, "
                f"got {type(config).__name__}"
            )
        return config

    def rig(self, task: TrialConfig | None = None, name: str | None = None) -> Rig:
        """The rig this row meets ``task`` through (model access as its method declares).

        Args:
            task: the trial configuration (default: the default task).
            name: the task's name, for messages.

        Returns:
            A fresh :class:`~agents.core.rig.Rig` (its counter at 0).
        """
        task = TrialConfig() if task is None else task
        return Rig(task, model_access=self.model_access, name=name)

    def check(self, task: TrialConfig | Rig, config: MethodConfig | None = None) -> None:
        """Raise ValueError if ``config`` cannot run on ``task`` (no work is done).

        Args:
            task: the trial configuration (the checks see it through the row's rig).
            config: the row's configuration (default: its defaults).

        Raises:
            ValueError: ``config`` is not of the row's class, or cannot run on ``task``.
        """
        cfg = self._config(config)
        rig = task if isinstance(task, Rig) else self.rig(task)
        if self.loop is not None and self.loop.check is not None:
            self.loop.check(rig, config_part(cfg, self.loop.config_cls))
        if self.method is not None:
            part = cfg if self.loop is None else config_part(cfg, self.method.config_cls)
            needed = part.loop_model_needed()
            if needed is not None and not (self.loop is not None and self.loop.modelled):
                loop = "it has no loop" if self.loop is None else f"{self.loop.name} has none"
                raise ValueError(
                    f"{self.name}: {needed}={getattr(part, needed)!r} needs a loop with a model "
                    f"of itself; {loop} (use a newton loop, e.g. @force-pd)"
                )
            if self.method.check is not None:
                self.method.check(rig, part)

    def build(
        self,
        task: TrialConfig | None = None,
        config: MethodConfig | None = None,
        *,
        seed: int = 0,
        progress: bool = False,
        executor: Any = None,
        log_dir: str | None = None,
    ) -> Built:
        """Tune on ``task`` through the row's rig and return the agent with its whole budget.

        The builders meet the task only through a :class:`~agents.core.rig.Rig` (the truth
        withheld unless the row has model access). The budget is the rig's count of env
        steps: every step of its envs, and the steps it was charged for (a memoized tuning,
        a worker's runs, a design-time search).

        Args:
            task: the trial configuration to tune on (default: the default task).
            config: the row's configuration (default: its defaults).
            seed: the tuning seed.
            progress: show progress bars.
            executor: spreads a GA's population over workers (or None).
            log_dir: receives training logs (PPO's TensorBoard logs, when installed).

        Returns:
            The :class:`Built` agent; its ``tuning_steps`` are the rig's count (the loop's
            included).

        Raises:
            RuntimeError: a builder stated a step count other than its rig's.
        """
        rig = self.rig(task)
        cfg = self._config(config)
        self.check(rig, cfg)
        ctx = Context(rig, int(seed), progress, executor, log_dir)
        if self.method is None:
            assert self.loop is not None
            loop = self._counted_loop(ctx, cfg)
            agent = loop.alone()
            return Built(agent, rig.env_steps, dict(loop.info), dict(loop.tuned), rig.charges)
        if self.loop is None:
            built = self.method.build(ctx, cfg)
            _agree(self.name, "its builder", built.tuning_steps, rig.env_steps)
            return dataclasses.replace(built, tuning_steps=rig.env_steps, charges=rig.charges)
        loop = self._counted_loop(ctx, config_part(cfg, self.loop.config_cls))
        before = rig.env_steps
        built = self.method.build(ctx, config_part(cfg, self.method.config_cls), loop)
        _agree(self.name, "its method's builder", built.tuning_steps, rig.env_steps - before)
        info = dict(loop.info) | built.info  # the loop's tuned values, as the rows had them
        tuned = dict(loop.tuned) | built.tuned
        return Built(built.agent, rig.env_steps, info, tuned, rig.charges)

    def _counted_loop(self, ctx: Context, cfg: Any) -> Loop:
        assert self.loop is not None
        before = ctx.rig.env_steps
        loop = self.loop.build(ctx, cfg)
        steps = ctx.rig.env_steps - before
        _agree(self.name, f"its loop {self.loop.name!r}", loop.env_steps, steps)
        if self.loop.modelled and loop.response is None:
            raise RuntimeError(
                f"row {self.name!r}: the loop {self.loop.name!r} is registered modelled=True "
                "but its builder gave no response"
            )
        return dataclasses.replace(loop, env_steps=steps)


def _agree(row: str, who: str, stated: int | None, counted: int) -> None:
    """A builder's stated step count, if any, is its rig's count."""
    if stated is not None and int(stated) != int(counted):
        raise RuntimeError(
            f"row {row!r}: {who} states {int(stated):,} env steps, its rig counted "
            f"{int(counted):,} (leave the count to the rig: tuning_steps=None)"
        )


def _row(method: MethodSpec | None, loop: LoopSpec | None, name: str) -> Row:
    if method is None:
        assert loop is not None
        return Row(name, None, loop, loop.config_cls)
    if loop is None:
        return Row(name, method, None, method.config_cls)
    if method.units is not None and loop.unit not in method.units:
        raise ValueError(
            f"{method.name} learns in {' or '.join(method.units)}; the {loop.name} loop's "
            f"profile is in {loop.unit}: {name!r} cannot be built"
        )
    defaults = tuple(sorted(loop.learner_defaults.get(method.name, {}).items()))
    return Row(name, method, loop, composed_config(method.config_cls, loop.config_cls, defaults))


def get(name: str) -> Row:
    """The row ``name``: a loop, a method (on its default loop), ``METHOD@LOOP`` or an alias.

    Args:
        name: the row's name.

    Returns:
        The :class:`Row`.

    Raises:
        ValueError: an unknown name (with the nearest known one), or ``METHOD@LOOP`` where the
            method takes no loop.
    """
    load_plugins()
    target = _ALIASES.get(name, name)
    if "@" in target:
        m, _, lp = target.partition("@")
        method = get_method(m)
        if not method.takes_loop:
            raise ValueError(f"method {m!r} runs on no feedback loop: {name!r} cannot be built")
        return _row(method, get_loop(lp), name)
    if target in _LOOPS:
        return _row(None, _LOOPS[target], name)
    if target in _METHODS:
        method = _METHODS[target]
        loop = get_loop(method.default_loop) if method.takes_loop else None
        return _row(method, loop, name)
    known = tuple(_NAMED)
    raise ValueError(
        f"unknown method {name!r}{suggest(name, known)}; choose from {', '.join(known)} "
        "(or METHOD@LOOP; pneumatic-servo methods lists them)"
    )
