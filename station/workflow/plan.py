"""Batch plans: which profiles, how many cuts of each, how many press/release cycles per cut.

A plan is a frozen value that round-trips through TOML, so a technician can write one by hand::

    name = "demo"
    operator = "bench"
    cuts = 3
    cycles = 3

    [[profiles]]
    label = "A"
    name = "bumps"
    left = { generator = "bump", height_mm = 1.0 }
    symmetric = true

A side is given by a generator of :mod:`station.model.generators` (with its keyword
arguments), by a profile file (``file = "slider.svg"``, relative to the plan file), or by its
points (``points = [[u_mm, s_mm], ...]``).
"""

from __future__ import annotations

import string
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Iterator

import tomli_w

from station.errors import UsageError

#: the Mechanism keyword arguments a plan may set per profile (all others keep their defaults)
MECHANISM_KEYS = (
    "base_spring",
    "side_thickness_mm",
    "base_width_mm",
    "base_thickness_mm",
    "base_preload_mm",
    "travel_mm",
)


class PlanError(UsageError):
    """A batch plan file is unreadable or inconsistent."""

    title = "Batch plan"


@dataclass(frozen=True)
class SideSpec:
    """How to build one side's profile: a generator call, a file, or literal points."""

    generator: str | None = None
    """Name of a function in :mod:`station.model.generators` (``"bump"``, ``"sawtooth"``...)."""
    params: tuple[tuple[str, Any], ...] = ()
    """Keyword arguments for the generator (lengths in mm), sorted by name."""
    file: str | None = None
    """A profile file (.json or .svg), relative to the plan file's folder."""
    points: tuple[tuple[float, float], ...] = ()
    """Literal (u_mm, s_mm) points."""

    def __post_init__(self) -> None:
        given = sum((self.generator is not None, self.file is not None, bool(self.points)))
        if given != 1:
            raise PlanError("a profile side needs exactly one of 'generator', 'file' or 'points'")

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SideSpec:
        d = dict(d)
        generator = d.pop("generator", None)
        file = d.pop("file", None)
        points = tuple((float(u), float(s)) for u, s in d.pop("points", ()))
        if generator is None and d:
            raise PlanError(f"unknown profile side keys: {', '.join(sorted(d))}")
        return cls(generator=generator, params=tuple(sorted(d.items())), file=file, points=points)

    @classmethod
    def parse(cls, text: str) -> SideSpec:
        """A side as typed: a profile file (``slider.svg``, ``left.json``) or a generator
        with keyword values (``sawtooth teeth=4 height_mm=0.8``)."""
        words = text.split()
        if not words:
            raise PlanError("give a profile file or a generator name")
        head, rest = words[0], words[1:]
        if head.lower().endswith((".svg", ".json")) and not rest:
            return cls(file=head)
        params: dict[str, Any] = {}
        for word in rest:
            key, sep, value = word.partition("=")
            if not sep or not key:
                raise PlanError(f"write generator options as name=value, not {word!r}")
            params[key] = _number(value)
        return cls(generator=head, params=tuple(sorted(params.items())))

    def absolute(self, base_dir: Path | None) -> SideSpec:
        """The same side with its file resolved against ``base_dir`` (for a copied plan)."""
        if self.file is None or base_dir is None or Path(self.file).is_absolute():
            return self
        return replace(self, file=str((base_dir / self.file).resolve()))

    def to_dict(self) -> dict[str, Any]:
        if self.generator is not None:
            return {"generator": self.generator, **dict(self.params)}
        if self.file is not None:
            return {"file": self.file}
        return {"points": [list(p) for p in self.points]}

    def build(self, name: str, base_dir: Path | None = None):  # -> station.model.Profile
        """The Profile this side describes; ProfileError/PlanError when it cannot be built."""
        from station.model import generators
        from station.model.profile import Profile, load_profile

        if self.generator is not None:
            fn = getattr(generators, self.generator, None)
            if fn is None or self.generator.startswith("_"):
                raise PlanError(f"unknown profile generator {self.generator!r}")
            try:
                profile = fn(**dict(self.params))
            except TypeError as exc:
                raise PlanError(f"generator {self.generator!r}: {exc}") from exc
        elif self.file is not None:
            path = Path(self.file)
            if not path.is_absolute() and base_dir is not None:
                path = base_dir / path
            profile = load_profile(path)
        else:
            profile = Profile(points=self.points, name=name)
        return replace(profile, name=name) if getattr(profile, "name", name) != name else profile


def _number(text: str) -> Any:
    """A typed option value: int, float, true/false, or the text itself."""
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


@dataclass(frozen=True)
class ProfileSpec:
    """One profile of a batch and the mechanism it is mounted in."""

    label: str
    """Short label used in prompts ("Mount profile C, cut 2 of 3")."""
    name: str
    """What it is ("bumps", "sawtooth"...)."""
    left: SideSpec
    right: SideSpec | None = None
    """The second side of an asymmetric double-sided slider."""
    symmetric: bool = False
    """Double-sided with the left profile mirrored on the right."""
    mechanism: tuple[tuple[str, Any], ...] = ()
    """Extra Mechanism keyword arguments (see MECHANISM_KEYS), sorted by name."""

    @property
    def title(self) -> str:
        return f"{self.label} ({self.name})"

    @property
    def sides(self) -> str:
        return "double" if (self.symmetric or self.right is not None) else "single"

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ProfileSpec:
        try:
            label = str(d["label"])
            left = SideSpec.from_dict(d["left"])
        except KeyError as exc:
            raise PlanError(f"a profile needs {exc.args[0]!r}") from exc
        right = SideSpec.from_dict(d["right"]) if "right" in d else None
        mech = dict(d.get("mechanism", {}))
        unknown = set(mech) - set(MECHANISM_KEYS)
        if unknown:
            raise PlanError(f"profile {label}: unknown mechanism keys {', '.join(sorted(unknown))}")
        return cls(
            label=label,
            name=str(d.get("name", label)),
            left=left,
            right=right,
            symmetric=bool(d.get("symmetric", False)),
            mechanism=tuple(sorted(mech.items())),
        )

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"label": self.label, "name": self.name, "left": self.left.to_dict()}
        if self.right is not None:
            d["right"] = self.right.to_dict()
        if self.symmetric:
            d["symmetric"] = True
        if self.mechanism:
            d["mechanism"] = dict(self.mechanism)
        return d

    def build(self, base_dir: Path | None = None):  # -> station.model.Mechanism
        """The Mechanism as designed (nominal: no kerf, the paper's correction factors)."""
        from station.model.mechanism import Mechanism

        left = self.left.build(f"{self.label}-left", base_dir)
        right = self.right.build(f"{self.label}-right", base_dir) if self.right else None
        return Mechanism(
            left=left,
            right=right,
            symmetric=self.symmetric,
            name=f"{self.label} {self.name}",
            **dict(self.mechanism),
        )


@dataclass(frozen=True)
class Step:
    """One sample to measure: the ``cut``-th laser cut (1-based) of profile ``index``."""

    index: int
    label: str
    cut: int
    cuts: int

    @property
    def key(self) -> str:
        return f"{self.label}/{self.cut}"


@dataclass(frozen=True)
class BatchPlan:
    """A batch: profiles x cuts x cycles, measured in profile order, cut by cut."""

    name: str
    profiles: tuple[ProfileSpec, ...]
    cuts: int = 3
    cycles: int = 3
    """Press/release cycles recorded per cut."""
    operator: str = ""
    rate_sps: int = 250
    """ADC data rate asked of the rig (samples per second)."""
    base_dir: Path | None = field(default=None, compare=False)
    """Folder that relative profile files are resolved against (the plan file's folder)."""

    def __post_init__(self) -> None:
        if not self.name or any(c in self.name for c in "/\\") or self.name.startswith("."):
            raise PlanError(f"batch name {self.name!r} must be a plain folder name")
        if not self.profiles:
            raise PlanError("a batch plan needs at least one profile")
        labels = [p.label for p in self.profiles]
        if len(set(labels)) != len(labels):
            raise PlanError("profile labels must be unique")
        if not 1 <= self.cuts <= 99:
            raise PlanError("cuts per profile must be between 1 and 99")
        if not 1 <= self.cycles <= 100:
            raise PlanError("cycles per cut must be between 1 and 100")

    def steps(self) -> tuple[Step, ...]:
        return tuple(
            Step(index=i, label=p.label, cut=c, cuts=self.cuts)
            for i, p in enumerate(self.profiles)
            for c in range(1, self.cuts + 1)
        )

    def profile(self, label: str) -> ProfileSpec:
        for p in self.profiles:
            if p.label == label:
                return p
        raise PlanError(f"no profile {label!r} in batch {self.name!r}")

    def __iter__(self) -> Iterator[ProfileSpec]:
        return iter(self.profiles)

    def with_changes(self, **changes: Any) -> BatchPlan:
        return replace(self, **changes)

    def with_absolute_files(self) -> BatchPlan:
        """The plan with every profile file as an absolute path, so a copy of it saved in
        another folder (the batch folder) still finds them."""
        profiles = tuple(
            replace(p, left=p.left.absolute(self.base_dir),
                    right=p.right.absolute(self.base_dir) if p.right else None)
            for p in self.profiles
        )
        return replace(self, profiles=profiles)

    # -- TOML -------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "operator": self.operator,
            "cuts": self.cuts,
            "cycles": self.cycles,
            "rate_sps": self.rate_sps,
            "profiles": [p.to_dict() for p in self.profiles],
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any], base_dir: Path | None = None) -> BatchPlan:
        try:
            profiles = tuple(ProfileSpec.from_dict(p) for p in d.get("profiles", ()))
            return cls(
                name=str(d["name"]),
                profiles=profiles,
                cuts=int(d.get("cuts", 3)),
                cycles=int(d.get("cycles", 3)),
                operator=str(d.get("operator", "")),
                rate_sps=int(d.get("rate_sps", 250)),
                base_dir=base_dir,
            )
        except KeyError as exc:
            raise PlanError(f"a batch plan needs {exc.args[0]!r}") from exc
        except (TypeError, ValueError, AttributeError) as exc:
            raise PlanError(f"invalid batch plan: {exc}") from exc

    def to_toml(self) -> str:
        return tomli_w.dumps(self.to_dict())

    @classmethod
    def from_toml(cls, text: str, base_dir: Path | None = None) -> BatchPlan:
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise PlanError(f"the plan is not valid TOML: {exc}") from exc
        return cls.from_dict(data, base_dir)


def load_plan(path: str | Path) -> BatchPlan:
    """Read a plan file; PlanError with the reason when it cannot be used."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise PlanError(f"cannot read the plan {path}: {exc.strerror or exc}") from exc
    return BatchPlan.from_toml(text, base_dir=path.parent.resolve())


def save_plan(plan: BatchPlan, path: str | Path) -> Path:
    """Write a plan file atomically (never leaves half a file); returns the path."""
    from station.workflow.files import write_text_atomic

    path = Path(path)
    if path.suffix != ".toml":
        path = path.with_suffix(".toml")
    write_text_atomic(path, plan.to_toml())
    return path


def next_label(existing: list[str]) -> str:
    """The next free profile label: A, B, ... Z, then P27, P28..."""
    for letter in string.ascii_uppercase:
        if letter not in existing:
            return letter
    n = len(existing) + 1
    while f"P{n}" in existing:
        n += 1
    return f"P{n}"
