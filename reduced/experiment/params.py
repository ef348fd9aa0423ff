"""Named parameters of a study, ``NAME=V1,V2,…``: parsed once for both sides, and applied.

A name is one of

- a **morphology** field by its TOML key (:meth:`reduced.model.morphology.Morphology.to_toml`):
  ``n_servos``, ``tail_mass``, ``first_role``, ``module.<field>`` (``module.width``,
  ``module.height``, ``module.mass``, …), ``legs.<field>`` (``legs.length``, ``legs.tilt``,
  ``legs.mount``, ``legs.modules``, …), in the file's SI units;
- a **protocol** field of :class:`reduced.protocol.Protocol` by its name (``trials``,
  ``cycles``, ``seed``, ``perturbation_scale``, ``period``, and the gait conventions
  ``index_from``, ``phase_index``, ``vertical_sign``), found from the dataclass itself so that
  fields added to it are names too;
- a **simulation** field of ``validation.sim.SimConfig`` (:data:`SIMULATION_FIELDS`:
  ``friction``, ``position_gain``, …), which only the dynamic side has.

Values, separated by commas: numbers (or ``START:STOP:STEP``); angles in any angle notation
(``0.1``, ``pi/12``, ``10deg``) for the angle fields :data:`ANGLE_FIELDS`; integers for integer
fields; words for text fields (``index_from=head,tail``); ``true``/``false`` for switches. A
value of ``legs.modules`` is one set of links: indices joined by ``+`` and ranges ``a-b``
(inclusive), ``all`` (every servo module, the default) or ``none``:
``legs.modules=all,0-4,0+2+4+6+8``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

from reduced.errors import InvalidMorphology, InvalidValue
from reduced.model.morphology import Legs, Morphology, ServoModule
from reduced.model.units import parse_angle, parse_float, parse_list
from reduced.protocol import Protocol

# validation.sim.SimConfig's fields (reduced imports nothing of validation; a test keeps the two
# equal)
SIMULATION_FIELDS = (
    "timestep",
    "friction",
    "position_gain",
    "velocity_gain",
    "solver_iterations",
    "sample_every",
    "settle_max",
    "settle_speed",
    "drop_height",
    "self_collision",
    "floor_roll",
    "floor_pitch",
    "torque_fraction",
)
SIMULATION_INTEGERS = ("solver_iterations", "sample_every")
SIMULATION_SWITCHES = ("self_collision",)
ANGLE_FIELDS = (  # [rad]
    "legs.tilt",
    "module.joint_limit",
    "start_phase",
    "floor_roll",
    "floor_pitch",
)
TIMING_ONLY = ("period",)  # protocol fields the quasi-static rollout does not depend on

Value = float | int | str | bool | tuple[int, ...] | None


@dataclass(frozen=True)
class Param:
    """One parameter of a study and the values it takes.

    Attributes:
        name: The parameter's name (see the module docstring).
        kind: ``morphology``, ``protocol`` or ``simulation``.
        values: Its values, parsed (SI units, angles [rad]; ``legs.modules``: a tuple of link
            indices or None for every servo module).
    """

    name: str
    kind: str
    values: tuple[Value, ...]

    def quasi_static(self) -> str | None:
        """Why the quasi-static rollout cannot study this parameter, or None when it can."""
        if self.kind == "simulation":
            return f"the quasi-static rollout does not depend on {self.name} (a simulation field)"
        if self.name in TIMING_ONLY:
            return (
                f"the quasi-static rollout does not depend on {self.name}: it follows the "
                "shapes, not their timing"
            )
        return None


def _morphology_fields() -> dict[str, str]:
    """Morphology TOML key → annotation (``int``, ``float``, ``str``, ``modules``)."""
    names = {"n_servos": "int", "tail_mass": "float", "first_role": "str"}
    for table, klass in (("module", ServoModule), ("legs", Legs)):
        for f in fields(klass):
            kind = {"modules": "modules", "pairs": "int"}.get(f.name, "float")
            names[f"{table}.{f.name}"] = kind
    return names


def _protocol_fields() -> dict[str, str]:
    """Protocol field → annotation text (``int``, ``float``, ``str``, …)."""
    return {f.name: str(f.type) for f in fields(Protocol)}


def _simulation_fields() -> dict[str, str]:
    def kind(name: str) -> str:
        if name in SIMULATION_SWITCHES:
            return "bool"
        return "int" if name in SIMULATION_INTEGERS else "float"

    return {name: kind(name) for name in SIMULATION_FIELDS}


def known_names() -> dict[str, str]:
    """Every parameter name → its kind (``morphology``, ``protocol``, ``simulation``)."""
    out = {name: "morphology" for name in _morphology_fields()}
    out.update({name: "protocol" for name in _protocol_fields()})
    out.update({name: "simulation" for name in SIMULATION_FIELDS})
    return out


def _links(text: str, name: str) -> tuple[int, ...] | None:
    """A set of links: ``all`` or indices joined by ``+`` with ``a-b`` ranges."""
    s = text.strip().lower()
    if s == "all":
        return None
    if s == "none":
        return ()
    out: list[int] = []
    for part in s.split("+"):
        lo, sep, hi = part.strip().partition("-")
        if not (lo.isdigit() and (not sep or hi.isdigit())):
            raise InvalidValue(name, text, "a link set is all, or indices joined by + and a-b")
        first, last = int(lo), int(hi) if sep else int(lo)
        if last < first:
            raise InvalidValue(name, text, f"range {part} runs backwards")
        out.extend(range(first, last + 1))
    return tuple(out)


def _integer(text: str, name: str) -> int:
    value = parse_float(text, name)
    if value != int(value):
        raise InvalidValue(name, text, "must be an integer")
    return int(value)


def _switch(text: str, name: str) -> bool:
    s = text.strip().lower()
    if s not in ("true", "false", "1", "0"):
        raise InvalidValue(name, text, "expected true or false")
    return s in ("true", "1")


def _values(name: str, annotation: str, text: str) -> list[Value]:
    """The values of ``text`` for a field of this annotation."""
    if annotation == "modules":
        return [_links(part, name) for part in text.split(",") if part.strip()]
    if annotation == "str":
        return [part.strip() for part in text.split(",") if part.strip()]
    if annotation == "bool":
        return [_switch(part, name) for part in text.split(",") if part.strip()]
    if annotation == "int":
        return [_integer(part, name) for part in text.split(",") if part.strip()]
    parse = parse_angle if name in ANGLE_FIELDS else parse_float
    return [float(v) for v in parse_list(text, name, parse)]


def parse_param(text: str) -> Param:
    """The parameter ``NAME=V1,V2,…`` (see the module docstring for names and values).

    Raises:
        InvalidValue: No ``=``, an unknown name, an empty or repeated list, a value that does
            not parse.
    """
    name, sep, rest = str(text).partition("=")
    name = name.strip()
    if not sep or not name:
        raise InvalidValue("--param", text, "expected NAME=V1,V2,…")
    kinds = known_names()
    if name not in kinds:
        raise InvalidValue(
            "--param",
            name,
            "unknown parameter (a morphology TOML key such as legs.tilt, a "
            "protocol field such as perturbation_scale, or a simulation field such as friction)",
        )
    annotation = {**_morphology_fields(), **_protocol_fields(), **_simulation_fields()}[name]
    if annotation not in ("int", "float", "str", "bool", "modules"):
        annotation = "str"  # e.g. an optional field: its values are taken as typed
    if not rest.strip():
        raise InvalidValue(name, rest, "the list of values is empty")
    values = _values(name, annotation, rest)
    if not values:
        raise InvalidValue(name, rest, "the list of values is empty")
    if len(set(values)) != len(values):
        raise InvalidValue(name, rest, "has repeated values")
    return Param(name, kinds[name], tuple(values))


def reference_value(
    name: str, morph: Morphology | None, protocol: Protocol, sim: dict[str, Any]
) -> Value:
    """The value ``name`` has in the baseline (the robot, protocol and settings unchanged)."""
    kind = known_names()[name]
    if kind == "protocol":
        return getattr(protocol, name)
    if kind == "simulation":
        return sim.get(name)
    if morph is None:
        return None
    table, _, key = name.rpartition(".")
    return getattr(getattr(morph, table) if table else morph, key)


def apply(
    name: str,
    value: Value,
    morph: Morphology | None,
    protocol: Protocol,
    sim: dict[str, Any],
) -> tuple[Morphology | None, Protocol, dict[str, Any]]:
    """The robot, protocol and simulation settings with ``name`` set to ``value``.

    Args:
        name: Parameter name.
        value: Its value (parsed by :func:`parse_param`).
        morph: The robot's morphology (None for a user's URDF, which has no fields to set).
        protocol: The protocol.
        sim: Simulation settings as keyword arguments of ``validation.sim.SimConfig``.

    Raises:
        InvalidMorphology: The morphology rejects the value.
        InvalidValue: The protocol rejects it, or a morphology field is set on a URDF robot.
    """
    kind = known_names().get(name)
    if kind == "protocol":
        return morph, replace(protocol, **{name: value}), sim
    if kind == "simulation":
        return morph, protocol, {**sim, name: value}
    if kind is None:
        raise InvalidValue("--param", name, "unknown parameter")
    if morph is None:
        raise InvalidValue(name, value, "a morphology field needs a generated robot, not a URDF")
    data = morph.to_dict()
    table, _, key = name.rpartition(".")
    target = data[table] if table else data
    if key == "modules" and value is None:
        target.pop("modules", None)
    else:
        target[key] = list(value) if isinstance(value, tuple) else value
    try:
        return Morphology.from_dict(data), protocol, sim
    except TypeError as err:  # a value of the wrong kind for a dataclass field
        raise InvalidMorphology(name, value, str(err)) from err


def format_value(value: Value) -> str:
    """A value as labels, file names and tables show it (``all`` for every servo module)."""
    if value is None:
        return "all"
    if isinstance(value, tuple):
        return "+".join(str(k) for k in value) if value else "none"
    if isinstance(value, float):
        return f"{value:g}" if math.isfinite(value) else str(value)
    return str(value)


def label(name: str, value: Value) -> str:
    """A value as plots and printed tables show it: angles also in degrees."""
    if name in ANGLE_FIELDS and isinstance(value, float):
        return f"{value:.4g} rad ({math.degrees(value):.3g}°)"
    return format_value(value)
