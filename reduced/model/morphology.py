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
import tomllib
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from reduced.errors import InvalidMorphology

ROLES = ("vertical", "lateral")

ACRYLIC_DENSITY = 1180.0  # [kg/m^3] PMMA


def _check_number(
    name: str, value: object, *, positive: bool = True, zero_ok: bool = False
) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InvalidMorphology(name, value, "must be a number")
    if not math.isfinite(value):
        raise InvalidMorphology(name, value, "must be finite")
    if positive and (value < 0 or (value == 0 and not zero_ok)):
        raise InvalidMorphology(name, value, "must be " + ("≥ 0" if zero_ok else "> 0"))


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

    def __post_init__(self) -> None:
        for f in fields(self):
            _check_number(f"module.{f.name}", getattr(self, f.name))
        if self.pitch < self.length:
            raise InvalidMorphology(
                "module.pitch",
                self.pitch,
                f"must be ≥ module.length = {self.length} (boxes overlap)",
            )
        if self.joint_limit > math.pi:
            raise InvalidMorphology("module.joint_limit", self.joint_limit, "must be ≤ π rad")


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

    def __post_init__(self) -> None:
        if isinstance(self.pairs, bool) or not isinstance(self.pairs, int) or self.pairs < 1:
            raise InvalidMorphology("legs.pairs", self.pairs, "must be an integer ≥ 1")
        _check_number("legs.length", self.length, zero_ok=True)
        _check_number("legs.mount", self.mount, zero_ok=True)
        if self.mount > 1:
            raise InvalidMorphology(
                "legs.mount", self.mount, "must be within 0 (ventral edge) … 1 (dorsal edge)"
            )
        for name in ("width", "thickness", "density"):
            _check_number(f"legs.{name}", getattr(self, name))
        _check_number("legs.tilt", self.tilt, positive=False)
        if abs(self.tilt) > math.pi / 2:
            raise InvalidMorphology("legs.tilt", self.tilt, "must be within ±π/2 rad (±90°)")
        if self.modules is not None:
            if isinstance(self.modules, list):
                object.__setattr__(self, "modules", tuple(self.modules))
            if not isinstance(self.modules, tuple) or not all(
                isinstance(k, int) and not isinstance(k, bool) and k >= 0 for k in self.modules
            ):
                raise InvalidMorphology("legs.modules", self.modules, "must be link indices ≥ 0")
            if len(set(self.modules)) != len(self.modules):
                raise InvalidMorphology("legs.modules", self.modules, "has repeated indices")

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

    def __post_init__(self) -> None:
        if isinstance(self.n_servos, bool) or not isinstance(self.n_servos, int):
            raise InvalidMorphology("n_servos", self.n_servos, "must be an integer")
        if self.n_servos < 2:
            raise InvalidMorphology("n_servos", self.n_servos, "must be ≥ 2")
        if not isinstance(self.module, ServoModule):
            raise InvalidMorphology("module", self.module, "must be a ServoModule")
        if not isinstance(self.legs, Legs):
            raise InvalidMorphology("legs", self.legs, "must be a Legs")
        _check_number("tail_mass", self.tail_mass)
        if self.first_role not in ROLES:
            raise InvalidMorphology("first_role", self.first_role, f"must be one of {ROLES}")
        if self.legs.modules is not None and any(k > self.n_servos for k in self.legs.modules):
            raise InvalidMorphology(
                "legs.modules", self.legs.modules, f"link indices must be ≤ {self.n_servos}"
            )
        if self.legs.pairs * self.legs.width > self.module.length:
            raise InvalidMorphology(
                "legs.pairs",
                self.legs.pairs,
                f"{self.legs.pairs} bars {self.legs.width:g} m wide do not fit side by side on "
                f"a module {self.module.length:g} m long",
            )

    @classmethod
    def reference(cls, leg_cm: float = 0.0) -> Morphology:
        """The reference robot of the specification with legs ``leg_cm`` centimetres long."""
        _check_number("legs.length", leg_cm, zero_ok=True)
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
        """Build from the nested layout of :meth:`to_dict`; unknown keys are rejected."""
        if not isinstance(data, dict):
            raise InvalidMorphology("<root>", data, "must be a table")
        top = {"n_servos", "tail_mass", "first_role", "module", "legs"}
        _reject_unknown("", data, top)
        kwargs: dict[str, Any] = {
            k: data[k] for k in ("n_servos", "tail_mass", "first_role") if k in data
        }
        for name, klass in (("module", ServoModule), ("legs", Legs)):
            if name in data:
                table = data[name]
                if not isinstance(table, dict):
                    raise InvalidMorphology(name, table, "must be a table")
                _reject_unknown(name + ".", table, {f.name for f in fields(klass)})
                if name == "legs" and "modules" in table:
                    mods = table["modules"]
                    table = {**table, "modules": tuple(mods) if isinstance(mods, list) else mods}
                kwargs[name] = klass(**table)
        return cls(**kwargs)

    @classmethod
    def from_toml(cls, path: str | Path) -> Morphology:
        """Read a morphology TOML file (missing keys take the reference values)."""
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text())
        except tomllib.TOMLDecodeError as err:
            raise InvalidMorphology(str(path), "<file>", f"not valid TOML ({err})") from err
        except OSError as err:
            raise InvalidMorphology(
                str(path), "<file>", f"cannot be read ({err.strerror})"
            ) from err
        return cls.from_dict(data)


def _reject_unknown(prefix: str, table: dict[str, Any], known: set[str]) -> None:
    for key in table:
        if key not in known:
            raise InvalidMorphology(
                prefix + key, table[key], f"unknown key (known: {sorted(known)})"
            )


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
