"""Morphology of the chain: servo modules, static legs and their layout.

All numbers of the default (reference) robot live here and nowhere else. The layout they
describe:

- ``n_servos`` servo modules plus one tail link make ``n_servos + 1`` rigid links, joined by
  ``n_servos`` revolute joints. Link 0 is the head.
- Every link is a box of ``module.length × module.width × module.height`` [m] along the body
  x (head → tail), y (lateral, left positive) and z (dorsal) axes. Links 0 … n_servos − 1 hold a
  servo and weigh ``module.mass``; the last link is the tail bracket and weighs ``tail_mass``.
- Joint j (1-based, from the head) sits between links j − 1 and j, ``module.pitch`` apart.
  Roles alternate starting with ``first_role``: by default joints 1, 3, 5, 7, 9 are
  *vertical* (axis = body y, they pitch the body in its vertical plane) and 2, 4, 6, 8 are
  *lateral* (axis = body z, they yaw it in the ground plane).
- Each link listed in ``legs.modules`` (default: every servo module) carries ``legs.pairs``
  (default 1) left/right pairs of acrylic bars on its side faces, pointing sideways,
  ``legs.length`` long, tilted ``legs.tilt`` below horizontal. ``legs.mount`` says where on
  the side face the bars sit: 0 flush with the ventral (bottom) edge (the default), 0.5 at
  mid-height, 1 flush with the dorsal (top) edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any, ClassVar

from reduced.errors import InvalidField, InvalidMorphology
from reduced.schema import (
    Choice,
    Instance,
    Integer,
    ListOf,
    Maybe,
    Number,
    Rule,
    Spec,
    check,
    dataclass_table,
    read_toml,
    validate,
    with_source,
)

ROLES = ("vertical", "lateral")

ACRYLIC_DENSITY = 1180.0  # [kg/m^3] PMMA


def _distinct(values: dict[str, Any], _: object) -> bool:
    modules = values["modules"]
    return modules is None or len(set(modules)) == len(modules)


@dataclass(frozen=True)
class ServoModule:
    """One servo module (Dynamixel XL430-W250 class) with its bracket.

    Attributes:
        length: Box size along the body axis x [m].
        width: Box size along y [m].
        height: Box size along z [m].
        mass: Servo plus bracket [kg].
        pitch: Distance between consecutive joint axes [m].
        stall_torque: Stall torque at 11.1 V [N·m]; the URDF's joint effort limit.
        no_load_speed: No-load speed [rad/s] (57 rpm); the URDF's joint velocity limit.
        joint_limit: Symmetric joint range ±joint_limit [rad] before brackets collide.
    """

    length: float = 0.050  # [m]
    width: float = 0.035  # [m]
    height: float = 0.035  # [m]
    mass: float = 0.080  # [kg]
    pitch: float = 0.065  # [m]
    stall_torque: float = 1.4  # [N·m]
    no_load_speed: float = 57.0 * 2.0 * math.pi / 60.0  # [rad/s]
    joint_limit: float = 2.0 * math.pi / 3.0  # [rad]

    _parameter_constraints: ClassVar[dict[str, Spec]] = {
        "length": Number(gt=0, unit="m"),
        "width": Number(gt=0, unit="m"),
        "height": Number(gt=0, unit="m"),
        "mass": Number(gt=0, unit="kg"),
        "pitch": Number(gt=0, unit="m"),
        "stall_torque": Number(gt=0, unit="N·m"),
        "no_load_speed": Number(gt=0, unit="rad/s"),
        "joint_limit": Number(gt=0, le=math.pi, unit="rad"),
    }
    _rules: ClassVar[tuple[Rule, ...]] = (
        Rule(
            "pitch",
            lambda v, _: v["pitch"] >= v["length"],
            "must be ≥ module.length (boxes overlap)",
        ),
    )

    def __post_init__(self) -> None:
        validate(self, InvalidMorphology, "module.")


@dataclass(frozen=True)
class Legs:
    """Static, non-actuated legs: one left/right pair of acrylic bars per leg-bearing link.

    Attributes:
        length: Bar length from the module's side face to the tip [m]; 0 means limbless.
        width: Bar size along the body axis x [m].
        thickness: Bar size along z [m].
        density: Bar material density [kg/m^3] (acrylic).
        tilt: Angle of the bar below horizontal [rad], within ±π/2; positive tips point down.
        modules: Indices of the links that carry legs; ``None`` means every servo module.
        mount: Height of the bar's root on the module's side face, as a fraction of the room
            the bar has there (module height − bar thickness) above the ventral face: 0 =
            flush with the ventral edge, 0.5 = mid-height, 1 = flush with the dorsal edge.
        pairs: Left/right pairs of bars per leg-carrying link, their centres spread evenly
            along the module box (pair k of p at the centre of the k-th of p equal slices of
            its length); 1 = one pair at the box's middle.
    """

    length: float = 0.0  # [m]
    width: float = 0.006  # [m]
    thickness: float = 0.003  # [m]
    density: float = ACRYLIC_DENSITY  # [kg/m^3]
    tilt: float = 0.0  # [rad]
    modules: tuple[int, ...] | None = None
    mount: float = 0.0  # fraction of the side face, ventral (0) → dorsal (1)
    pairs: int = 1

    _parameter_constraints: ClassVar[dict[str, Spec]] = {
        "length": Number(ge=0, unit="m"),
        "width": Number(gt=0, unit="m"),
        "thickness": Number(gt=0, unit="m"),
        "density": Number(gt=0, unit="kg/m^3"),
        "tilt": Number(ge=-math.pi / 2, le=math.pi / 2, unit="rad"),
        "modules": Maybe(ListOf(Integer(ge=0))),
        "mount": Number(ge=0, le=1, unit="0 ventral edge … 1 dorsal edge"),
        "pairs": Integer(ge=1),
    }
    _rules: ClassVar[tuple[Rule, ...]] = (Rule("modules", _distinct, "has repeated indices"),)

    def __post_init__(self) -> None:
        validate(self, InvalidMorphology, "legs.")

    @property
    def bar_mass(self) -> float:
        """Mass of one bar [kg]."""
        return self.density * self.length * self.width * self.thickness


@dataclass(frozen=True)
class Morphology:
    """The whole chain. Defaults are the reference robot of the specification (limbless).

    Attributes:
        n_servos: Number of servos = number of revolute joints; links = n_servos + 1.
        module: The servo module every link's box is made of.
        tail_mass: Mass of the last link, a bracket without servo [kg].
        legs: Leg geometry and which links carry them.
        first_role: Role of joint 1 (at the head); roles alternate from there.
    """

    n_servos: int = 9
    module: ServoModule = field(default_factory=ServoModule)
    tail_mass: float = 0.030  # [kg]
    legs: Legs = field(default_factory=Legs)
    first_role: str = "vertical"

    _parameter_constraints: ClassVar[dict[str, Spec]] = {
        "n_servos": Integer(ge=2),
        "module": Instance(ServoModule),
        "tail_mass": Number(gt=0, unit="kg"),
        "legs": Instance(Legs),
        "first_role": Choice(ROLES),
    }
    _rules: ClassVar[tuple[Rule, ...]] = (
        Rule(
            "legs.modules",
            lambda v, _: max(v["legs"].modules or (0,)) <= v["n_servos"],
            "link indices must be ≤ n_servos",
            lambda v: v["legs"].modules,
        ),
        Rule(
            "legs.pairs",
            lambda v, _: v["legs"].pairs * v["legs"].width <= v["module"].length,
            "that many bars of legs.width do not fit side by side on a module of module.length",
            lambda v: v["legs"].pairs,
        ),
    )

    def __post_init__(self) -> None:
        validate(self, InvalidMorphology)

    @classmethod
    def reference(cls, leg_cm: float = 0.0) -> Morphology:
        """The reference robot of the specification with legs ``leg_cm`` centimetres long."""
        return cls(legs=Legs(length=leg_cm / 100.0))

    def with_leg_length(self, length: float) -> Morphology:
        """The same robot with legs ``length`` [m] long (0 = limbless)."""
        return replace(self, legs=replace(self.legs, length=length))

    @property
    def n_links(self) -> int:
        """Number of rigid links (servo modules plus the tail link)."""
        return self.n_servos + 1

    @property
    def roles(self) -> tuple[str, ...]:
        """Joint roles head to tail (joint 1 first)."""
        other = ROLES[1] if self.first_role == ROLES[0] else ROLES[0]
        return tuple(self.first_role if j % 2 == 0 else other for j in range(self.n_servos))

    @property
    def leg_links(self) -> tuple[int, ...]:
        """Indices of the links carrying a leg pair (empty when limbless)."""
        if self.legs.length == 0:
            return ()
        if self.legs.modules is None:
            return tuple(range(self.n_servos))
        return tuple(sorted(self.legs.modules))

    def link_mass(self, k: int) -> float:
        """Mass of link ``k`` without legs [kg]."""
        return self.module.mass if k < self.n_servos else self.tail_mass

    # ---- TOML -------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """Nested plain-data view, the same layout as the TOML file."""
        legs = {f.name: getattr(self.legs, f.name) for f in fields(self.legs)}
        if legs["modules"] is None:
            del legs["modules"]
        else:
            legs["modules"] = list(legs["modules"])
        return {
            "n_servos": self.n_servos,
            "tail_mass": self.tail_mass,
            "first_role": self.first_role,
            "module": {f.name: getattr(self.module, f.name) for f in fields(self.module)},
            "legs": legs,
        }

    def to_toml(self) -> str:
        """TOML text that :meth:`from_toml` reads back to an equal morphology (SI units)."""
        data = self.to_dict()
        lines = ["# selfright morphology; lengths [m], masses [kg], angles [rad], torque [N·m]"]
        for key in ("n_servos", "tail_mass", "first_role"):
            lines.append(f"{key} = {_toml_value(data[key])}")
        for table in ("module", "legs"):
            lines.append("")
            lines.append(f"[{table}]")
            lines.extend(f"{k} = {_toml_value(v)}" for k, v in data[table].items())
        return "\n".join(lines) + "\n"

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Morphology:
        """Build from the nested layout of :meth:`to_dict` (:data:`TABLE`); missing keys take
        the reference values, unknown keys are refused."""
        values = check(TABLE, data, error=InvalidMorphology)
        module, legs = ServoModule(**values.pop("module", {})), Legs(**values.pop("legs", {}))
        return cls(**values, module=module, legs=legs)

    @classmethod
    def from_toml(cls, path: str | Path) -> Morphology:
        """Read a morphology TOML file (missing keys take the reference values); a bad key or
        value is one error naming the file and the key."""
        data = read_toml(path, error=InvalidMorphology)
        try:
            return cls.from_dict(data)
        except InvalidField as err:
            raise with_source(err, path) from err


TABLE = dataclass_table(
    Morphology, {"module": dataclass_table(ServoModule), "legs": dataclass_table(Legs)}
)  # the morphology file: what Morphology.from_dict and from_toml accept


def _toml_value(value: object) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return str(value)
