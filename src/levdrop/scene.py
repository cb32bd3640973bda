"""Scenes: the study's input, validated once at the edge into typed objects.

A scene is a YAML file (SI units) describing the box, the medium, the drop, the
drives, the effects to simulate and the numerics.  ``load_scene`` fills the defaults
of ``schemas/scene.schema.yaml``, validates against that schema, then applies the
physical checks a schema cannot express (the drop fits in the box, source offsets
are smaller than the drop radius, ...).  Every failure is a :class:`SceneError`
whose message is one line naming the offending key and what is allowed; the CLI
turns it into exit status 2 with nothing written.

The edge is bounded (README, "What levdrop guarantees"): a scene file is read only up to
``MAX_SCENE_BYTES`` and must be UTF-8 text; a YAML document (file or ``--set`` value) is
composed first and refused when its aliases expand to more than ``MAX_YAML_VALUES`` values
(an alias bomb is refused in milliseconds, before anything is expanded); every number must be
finite (jsonschema's bounds let NaN through: NaN > 0 is false, so is NaN <= 0), checked on
the ``--set`` values under the key the user wrote and on the whole document after.

The solvers never see raw dictionaries: they receive the frozen dataclasses below.
"""

from __future__ import annotations

import copy
import itertools
import math
import reprlib
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import jsonschema
import numpy as np
import yaml

from . import io

FACES = ("x-", "x+", "y-", "y+", "z-", "z+")
EFFECTS = (
    "levitation_field",
    "rotation_field",
    "radiation_pressure",
    "reynolds_shear",
    "surface_tension",
    "viscosity",
    "gravity",
    "air_drag",
    "prescribed_traction",
)
# a scene is a few kB of YAML (the shipped ones: < 4 kB): read at most this much of a file, so
# /dev/zero or a data file given by mistake is refused at once, and PyYAML (pure Python, ~30 us
# a value) composes at most ~16 000 values (~0.6 s measured)
MAX_SCENE_BYTES = 32 << 10
# at most this many values after YAML aliases are expanded (a scene has ~100): an alias bomb
# (a billion laughs) is a small file whose values double at every level
MAX_YAML_VALUES = 100_000
# at most this many nested flow collections ([ or {): PyYAML's scanner takes time quadratic in
# the nesting (100 000 brackets: a minute), a scene nests three or four
MAX_YAML_DEPTH = 100
# how many schema errors are collected before the shallowest is reported
_MAX_SCHEMA_ERRORS = 200
_SHORT = reprlib.Repr()
_SHORT.maxstring = _SHORT.maxother = 60
_SHORT.maxlist, _SHORT.maxdict, _SHORT.maxlevel = 6, 4, 2


def short(value: Any) -> str:
    """A value for a one-line message: its repr, cut to a few dozen characters."""
    return _SHORT.repr(value)


class SceneError(ValueError):
    """A scene that cannot be run. ``str(err)`` is one line: ``key: what is allowed``."""

    def __init__(self, key: str, message: str):
        self.key = key
        super().__init__(f"{key}: {message}" if key else message)


# --------------------------------------------------------------------------- typed scene
@dataclass(frozen=True)
class Box:
    size: tuple[float, float, float]  # m, centred on the origin

    @property
    def half(self) -> np.ndarray:
        return 0.5 * np.asarray(self.size)


@dataclass(frozen=True)
class Medium:
    density: float  # kg/m^3
    sound_speed: float  # m/s
    kinematic_viscosity: float  # m^2/s
    loss_factor: float  # k = (omega/c)(1 - j loss_factor)

    @property
    def dynamic_viscosity(self) -> float:
        return self.density * self.kinematic_viscosity

    def wavenumber(self, frequency: float) -> complex:
        """Complex wavenumber of the stated loss model (STUDY section 6)."""
        return 2 * math.pi * frequency / self.sound_speed * (1.0 - 1j * self.loss_factor)


@dataclass(frozen=True)
class Material:
    density: float
    sound_speed: float
    surface_tension: float
    kinematic_viscosity: float

    @property
    def dynamic_viscosity(self) -> float:
        return self.density * self.kinematic_viscosity


@dataclass(frozen=True)
class InitialState:
    deformation_l2: float = 0.0
    spin: tuple[float, float, float] = (0.0, 0.0, 0.0)  # rad/s
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # m/s
    deformation_m2: float = 0.0  # two-lobed seed (fluid/lattice.py initial_particles)


@dataclass(frozen=True)
class Drop:
    radius: float
    centre: tuple[float, float, float]
    material: Material
    model: str = "fluid"  # "fluid" (MPS) or "rigid"
    initial: InitialState = field(default_factory=InitialState)


@dataclass(frozen=True)
class FaceDrive:
    face: str  # one of FACES
    amplitude: float  # Pa, target amplitude of the mode this face drives alone
    phase_deg: float = 0.0

    @property
    def phase(self) -> float:
        return math.radians(self.phase_deg)


@dataclass(frozen=True)
class Drive:
    name: str
    frequency: float  # Hz
    faces: tuple[FaceDrive, ...]

    @property
    def omega(self) -> float:
        return 2 * math.pi * self.frequency


@dataclass(frozen=True)
class AirDrag:
    model: str = "stokes"
    coefficient: float = 0.001


@dataclass(frozen=True)
class Tractions:
    pressure: float = 0.0
    azimuthal_shear: float = 0.0


@dataclass(frozen=True)
class DPSMNumerics:
    wall_source_spacing: float
    wall_source_offset: float
    drop_source_offset: float  # resolved: never None
    drop_surface_points: int
    wall_points_per_cell: int = 2


@dataclass(frozen=True)
class MPSNumerics:
    particle_spacing: float  # resolved: never None
    influence_radius_ratio: float
    time_step: float | None
    safety_factor: float
    lattice: str
    pressure_gradient: str
    viscosity_operator: str
    surface_detection: str
    surface_threshold: float
    curvature_radius_ratio: float
    density_correction: float
    viscous_normal_stress: bool
    solver_rtol: float
    curvature_form: str = "kernel"
    boundary_pressure: str = "normal_area"
    neighbour_skin: float | None = 0.1  # Verlet skin / r_e; None: a fresh neighbour search every step
    ppe_preconditioner: str = "two_level"
    surface_tension_scheme: str = "explicit"  # fluid/capillary.py
    projection_iterations: int = 0  # fluid/projection.py


@dataclass(frozen=True)
class Numerics:
    dpsm: DPSMNumerics
    mps: MPSNumerics
    coupling_interval: float
    end_time: float
    snapshot_interval: float
    max_aspect_ratio: float = 3.0
    coupling_scheme: str = "held"  # fluid/run.py: held (the article's) or midpoint


@dataclass(frozen=True)
class Scene:
    name: str
    description: str
    box: Box
    medium: Medium
    drop: Drop
    drives: Mapping[str, Drive]
    effects: frozenset[str]
    gravity: float
    air_drag: AirDrag
    tractions: Tractions
    numerics: Numerics
    source: str = ""  # file the scene came from, for messages

    def has(self, effect: str) -> bool:
        if effect not in EFFECTS:
            raise KeyError(f"unknown effect {effect!r}")
        return effect in self.effects

    def drive(self, name: str) -> Drive:
        try:
            return self.drives[name]
        except KeyError:
            raise SceneError(
                f"drives.{name}", f"no such drive; the scene has {sorted(self.drives)}"
            ) from None


# --------------------------------------------------------------------------- loading
@lru_cache(maxsize=1)
def schema() -> dict:
    text = resources.files("levdrop").joinpath("schemas/scene.schema.yaml").read_text()
    return yaml.safe_load(text)


def _fill_defaults(node: Any, sch: dict) -> Any:
    """Fill schema defaults into ``node`` (recursively), without validating."""
    if not isinstance(node, dict) or sch.get("type") != "object":
        return node
    props = sch.get("properties", {})
    for key, sub in props.items():
        if key not in node and "default" in sub:
            node[key] = copy.deepcopy(sub["default"])
        if key in node:
            node[key] = _fill_defaults(node[key], sub)
    extra = sch.get("additionalProperties")
    if isinstance(extra, dict):
        for key in node:
            if key not in props:
                node[key] = _fill_defaults(node[key], extra)
    if isinstance(node, dict):
        for key, sub in props.items():
            items = sub.get("items")
            if sub.get("type") == "array" and isinstance(node.get(key), list) and isinstance(items, dict):
                node[key] = [_fill_defaults(item, items) for item in node[key]]
    return node


def _key_path(path) -> str:
    """A schema path as the dotted key a user writes (and --set takes): drives.f1.faces.0.face."""
    return ".".join(str(p) for p in path)


def _schema_error_line(err: jsonschema.ValidationError) -> SceneError:
    key = _key_path(err.absolute_path)
    v = err.validator
    if v == "additionalProperties":
        allowed = sorted(err.schema.get("properties", {}))
        extra = sorted(set(err.instance) - set(allowed))
        where = f"{key}." if key else ""
        return SceneError(f"{where}{extra[0]}", f"unknown key; allowed here: {', '.join(allowed)}")
    if v == "required":
        missing = [r for r in err.validator_value if r not in err.instance]
        where = f"{key}." if key else ""
        return SceneError(f"{where}{missing[0]}", "missing required key")
    if v == "enum":
        allowed = ", ".join(map(str, err.validator_value))
        return SceneError(key, f"{short(err.instance)} is not allowed; allowed: {allowed}")
    if v == "type":
        want = err.validator_value
        want = " or ".join(want) if isinstance(want, list) else want
        return SceneError(
            key, f"must be of type {want} (got {type(err.instance).__name__} {short(err.instance)})"
        )
    if v in ("exclusiveMinimum", "minimum", "maximum", "exclusiveMaximum"):
        op = {"exclusiveMinimum": ">", "minimum": ">=", "maximum": "<=", "exclusiveMaximum": "<"}[v]
        return SceneError(key, f"must be {op} {err.validator_value} (got {short(err.instance)})")
    if v in ("minItems", "maxItems"):
        lo, hi = err.schema.get("minItems"), err.schema.get("maxItems", "any")
        return SceneError(key, f"must be a list of {lo}..{hi} items (got {len(err.instance)})")
    if v == "uniqueItems":
        return SceneError(key, "must not list an entry twice")
    return SceneError(key, err.message.splitlines()[0][:200])


def validate(raw: Mapping[str, Any], source: str = "") -> Scene:
    """Fill defaults, validate and convert a scene dictionary. Raises SceneError."""
    if not isinstance(raw, Mapping):
        raise SceneError(source, f"a scene must be a mapping of keys, got {type(raw).__name__}")
    check_finite(raw)
    doc = _fill_defaults(copy.deepcopy(dict(raw)), schema())
    validator = jsonschema.Draft202012Validator(schema())
    errors = sorted(
        itertools.islice(validator.iter_errors(doc), _MAX_SCHEMA_ERRORS),
        key=lambda e: (len(e.absolute_path), list(map(str, e.absolute_path))),
    )
    if errors:
        raise _schema_error_line(errors[0])
    # jsonschema accepts booleans as numbers in no case, but YAML 1.1 reads 'no' as False:
    # the type check above already refuses it.
    return _build(doc, source)


def apply_overrides(raw: Mapping[str, Any], overrides: Mapping[str, Any] | None) -> dict:
    """A copy of the raw scene with dotted keys replaced: {"drop.radius": 8e-4,
    "drives.f1.faces.0.amplitude": 3000.0}.  This is how sweeps and reduced profiles
    derive a scene from a shipped one (``levdrop run SCENE --set KEY=VALUE``); the result
    is validated like any scene, so a misspelt leaf is refused there.  The schema's
    defaults are filled in first, so one item of a defaulted list can be set
    (drop.initial.spin.2=10).  A path through a value, or through a list with an index out
    of range, is refused here with the key named."""
    doc = _fill_defaults(copy.deepcopy(dict(raw)), schema())
    for dotted, value in (overrides or {}).items():
        check_finite(value, str(dotted))
        parts = str(dotted).split(".")
        node: Any = doc
        for i, part in enumerate(parts):
            here = ".".join(parts[: i + 1])
            last = i == len(parts) - 1
            if isinstance(node, list):
                if not part.isdigit() or int(part) >= len(node):
                    raise SceneError(
                        here, f"is not an index of the list {'.'.join(parts[:i])} (0..{len(node) - 1})"
                    )
                key: Any = int(part)
            elif isinstance(node, dict):
                key = part
                if not last and key not in node:
                    node[key] = {}  # an optional block the scene left to its defaults
            else:
                raise SceneError(here, f"cannot be set: {'.'.join(parts[:i])} is a value, not a block")
            if last:
                node[key] = value
            else:
                node = node[key]
    return doc


def parse_overrides(items: list[str] | None) -> dict[str, Any]:
    """KEY=VALUE strings (values read as YAML: numbers, null, lists) -> overrides dict."""
    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise SceneError(
                "--set", f"expects KEY=VALUE with a dotted scene key, e.g. drop.radius=0.8e-3 (got {item!r})"
            )
        value = read_yaml(text, key.strip(), what=f"value {short(text)}")
        if isinstance(value, str):
            # YAML 1.1 reads 6e-3 (no dot) as a string; on a command line it means the number
            try:
                value = float(value)
            except ValueError:
                pass
        out[key.strip()] = value
    return out


def load_scene(path: str | Path, overrides: Mapping[str, Any] | None = None) -> Scene:
    """Read, default-fill and validate a scene file, after ``overrides`` (``apply_overrides``).
    Raises SceneError (one line)."""
    path = Path(path)
    raw = read_yaml(read_scene_text(path), str(path), what="the file")
    raw = raw if raw is not None else {}
    if overrides:
        if not isinstance(raw, Mapping):
            raise SceneError(str(path), "a scene must be a mapping of keys")
        raw = apply_overrides(raw, overrides)
    return validate(raw, source=str(path))


def read_scene_text(path: str | Path) -> str:
    """The text of a scene file: at most MAX_SCENE_BYTES of UTF-8.  A missing file, a
    directory, a file too large or not text is a SceneError naming the path; the operating
    system refusing the read (permission, I/O error) an OSError naming it."""
    path = Path(path)
    if path.is_dir():
        raise SceneError(str(path), "is a directory; give a scene file (data/scenes/*.yaml)")
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_SCENE_BYTES + 1)
    except FileNotFoundError:
        raise SceneError(str(path), "cannot read the scene file: no such file") from None
    except OSError as err:
        raise io.named_os_error(err, path) from None
    if len(data) > MAX_SCENE_BYTES:
        raise SceneError(
            str(path),
            f"is larger than {MAX_SCENE_BYTES} bytes; a scene is a few kB of YAML (not read further)",
        )
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise SceneError(
            str(path),
            f"is not UTF-8 text (byte {err.start} is {data[err.start]:#04x}); a scene is a YAML file",
        ) from None


def read_yaml(text: str, key: str, what: str = "the document") -> Any:
    """Safe YAML (no Python objects) with its aliases bounded BEFORE anything is expanded:
    the node graph is composed, its expanded size counted (each node once, ``_expanded_size``)
    and refused above MAX_YAML_VALUES; then it is constructed.  SceneError(key, ...) on any
    failure, one line."""
    if len(text) > MAX_SCENE_BYTES:
        raise SceneError(key, f"{what} is longer than {MAX_SCENE_BYTES} characters; a scene is a few kB")
    depth = _bracket_depth(text)
    if depth > MAX_YAML_DEPTH:
        raise SceneError(key, f"{what} nests brackets {depth} deep (at most {MAX_YAML_DEPTH}); not a scene")
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        size = _expanded_size(node, MAX_YAML_VALUES)
        if size > MAX_YAML_VALUES:
            raise SceneError(
                key,
                f"{what} holds more than {MAX_YAML_VALUES} values once its YAML aliases (*name) are "
                "expanded; a scene has about a hundred: refused before expanding them",
            )
        return loader.construct_document(node)
    except SceneError:
        raise
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SceneError(key, f"{what} is not valid YAML{where} ({short(problem)})") from None
    except RecursionError:
        raise SceneError(key, f"{what} is nested too deeply to be a scene") from None
    except (ValueError, OverflowError) as exc:  # e.g. an integer of more than 4300 digits
        raise SceneError(key, f"{what} holds a value YAML cannot convert ({short(str(exc))})") from None
    finally:
        loader.dispose()


def _bracket_depth(text: str) -> int:
    """The deepest nesting of [ and { (brackets inside quoted strings count too: an upper
    bound), in one vectorised pass."""
    if text.count("[") + text.count("{") <= MAX_YAML_DEPTH:
        return 0
    codes = np.frombuffer(text.encode("utf-32-le"), dtype=np.uint32)
    step = np.zeros(len(codes), dtype=np.int64)
    step[(codes == ord("[")) | (codes == ord("{"))] = 1
    step[(codes == ord("]")) | (codes == ord("}"))] = -1
    return int(np.cumsum(step).max(initial=0))


def _expanded_size(root: yaml.Node, limit: int) -> int:
    """Number of values of the document once aliases are expanded, counted on the node graph
    (each distinct node once: linear in the file, however much it would expand); stops as
    soon as it exceeds ``limit``.  A recursive alias (a node inside itself) counts as over."""
    size: dict[int, int] = {}
    open_nodes: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        kids = _children(node)
        if done:
            open_nodes.discard(key)
            size[key] = 1 + sum(size[id(k)] for k in kids)
            if size[key] > limit:
                return size[key]
            continue
        if key in size:
            continue
        if key in open_nodes:  # reached again below itself: infinite expansion
            return limit + 1
        open_nodes.add(key)
        stack.append((node, True))
        for kid in kids:
            if id(kid) not in size:
                if id(kid) in open_nodes:
                    return limit + 1
                stack.append((kid, False))
    return size[id(root)]


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    return []


def check_finite(value: Any, key: str = "") -> None:
    """Every number in ``value`` (nested lists and mappings) is finite; SceneError naming the
    key of the first that is not (NaN, inf: YAML's .nan/.inf, or 1e999)."""
    stack = [(key, value)]
    while stack:
        where, v = stack.pop()
        if isinstance(v, float) and not math.isfinite(v):
            raise SceneError(where, f"must be a finite number (got {v!r})")
        if isinstance(v, Mapping):
            stack.extend((f"{where}.{k}" if where else str(k), x) for k, x in reversed(list(v.items())))
        elif isinstance(v, (list, tuple)):
            stack.extend((f"{where}.{i}" if where else str(i), x) for i, x in reversed(list(enumerate(v))))


def _vec(v) -> tuple[float, float, float]:
    return tuple(float(x) for x in v)  # type: ignore[return-value]


def default_drop_source_offset(radius: float, n_points: int) -> float:
    """1.5 mean point spacings sqrt(4 pi a^2 / N): the default r_s behind the drop surface.

    The article's a/12 with one source per point (0.4 spacings at N = 288) leaves the
    velocity gradient at the points, which eq. 4 needs, dominated by the nearest source:
    the Reynolds-shear torque is wrong by tens of per cent or more (pipeline metric
    article_drop_offset_torque_ratio); at 1.5 spacings it is within 1.5 % of the boundary-layer
    torque for radii 0.6-1.5 mm (check 4).
    """
    return 1.5 * math.sqrt(4.0 * math.pi * radius * radius / n_points)


def _build(d: dict, source: str) -> Scene:
    box = Box(size=_vec(d["box"]["size"]))
    medium = Medium(**{k: float(v) for k, v in d["medium"].items()})
    dd = d["drop"]
    material = Material(**{k: float(v) for k, v in dd["material"].items()})
    ini = dd["initial"]
    drop = Drop(
        radius=float(dd["radius"]),
        centre=_vec(dd["centre"]),
        material=material,
        model=dd["model"],
        initial=InitialState(
            float(ini["deformation_l2"]),
            _vec(ini["spin"]),
            _vec(ini["velocity"]),
            float(ini["deformation_m2"]),
        ),
    )
    drives = {}
    for name, dv in d["drives"].items():
        faces = tuple(FaceDrive(f["face"], float(f["amplitude"]), float(f["phase_deg"])) for f in dv["faces"])
        names = [f.face for f in faces]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise SceneError(
                f"drives.{name}.faces",
                f"face {sorted(dup)[0]} is listed twice; each face vibrates once per drive",
            )
        drives[name] = Drive(name=name, frequency=float(dv["frequency"]), faces=faces)

    a = drop.radius
    nd = d["numerics"]["dpsm"]
    n_drop = int(nd["drop_surface_points"])
    r_drop = (
        float(nd["drop_source_offset"])
        if nd["drop_source_offset"] is not None
        else default_drop_source_offset(a, n_drop)
    )
    dpsm = DPSMNumerics(
        float(nd["wall_source_spacing"]),
        float(nd["wall_source_offset"]),
        r_drop,
        n_drop,
        int(nd["wall_points_per_cell"]),
    )
    nm = d["numerics"]["mps"]
    mps = MPSNumerics(
        particle_spacing=float(nm["particle_spacing"]) if nm["particle_spacing"] is not None else a / 12.0,
        influence_radius_ratio=float(nm["influence_radius_ratio"]),
        time_step=None if nm["time_step"] is None else float(nm["time_step"]),
        safety_factor=float(nm["safety_factor"]),
        lattice=nm["lattice"],
        pressure_gradient=nm["pressure_gradient"],
        viscosity_operator=nm["viscosity_operator"],
        surface_detection=nm["surface_detection"],
        surface_threshold=float(nm["surface_threshold"]),
        curvature_radius_ratio=float(nm["curvature_radius_ratio"]),
        density_correction=float(nm["density_correction"]),
        viscous_normal_stress=bool(nm["viscous_normal_stress"]),
        solver_rtol=float(nm["solver_rtol"]),
        curvature_form=nm["curvature_form"],
        boundary_pressure=nm["boundary_pressure"],
        neighbour_skin=None if nm["neighbour_skin"] is None else float(nm["neighbour_skin"]),
        ppe_preconditioner=nm["ppe_preconditioner"],
        surface_tension_scheme=nm["surface_tension_scheme"],
        projection_iterations=int(nm["projection_iterations"]),
    )
    n = d["numerics"]
    numerics = Numerics(
        dpsm,
        mps,
        float(n["coupling_interval"]),
        float(n["end_time"]),
        float(n["snapshot_interval"]),
        float(n["max_aspect_ratio"]),
        n["coupling_scheme"],
    )
    scene = Scene(
        name=d["name"],
        description=d["description"],
        box=box,
        medium=medium,
        drop=drop,
        drives=drives,
        effects=frozenset(d["effects"]),
        gravity=float(d["gravity"]),
        air_drag=AirDrag(**d["air_drag"]),
        tractions=Tractions(**{k: float(v) for k, v in d["tractions"].items()}),
        numerics=numerics,
        source=source,
    )
    _check_physics(scene)
    return scene


def _check_physics(s: Scene) -> None:
    """Checks a schema cannot express. Each raises a one-line SceneError."""
    half = s.box.half
    c = np.asarray(s.drop.centre)
    a = s.drop.radius
    if a >= half.min():
        raise SceneError(
            "drop.radius",
            f"{a:g} m: the drop does not fit inside the box {tuple(s.box.size)} m even at its centre "
            f"(radius must be < {half.min():g} m)",
        )
    inside = np.all(np.abs(c) + a < half)
    if not inside:
        ax = "xyz"[int(np.argmax(np.abs(c) + a - half))]
        raise SceneError(
            "drop.centre",
            f"the drop (radius {a:g} m at {tuple(c)}) does not fit inside the box: |centre_{ax}| + radius "
            f"must be < {half['xyz'.index(ax)]:g} m",
        )
    dp = s.numerics.dpsm
    if dp.drop_source_offset >= a:
        raise SceneError(
            "numerics.dpsm.drop_source_offset",
            f"must be smaller than the drop radius {a:g} m (got {dp.drop_source_offset:g})",
        )
    if dp.wall_source_offset >= 0.5 * min(s.box.size):
        raise SceneError(
            "numerics.dpsm.wall_source_offset",
            f"must be smaller than half the smallest box edge {0.5 * min(s.box.size):g} m",
        )
    if dp.wall_source_spacing >= min(s.box.size):
        raise SceneError(
            "numerics.dpsm.wall_source_spacing",
            f"must be smaller than the smallest box edge {min(s.box.size):g} m",
        )
    if s.numerics.mps.particle_spacing >= a:
        raise SceneError("numerics.mps.particle_spacing", f"must be smaller than the drop radius {a:g} m")
    needs = {"levitation_field": "f1", "rotation_field": "f2"}
    for effect, drive in needs.items():
        if effect in s.effects and drive not in s.drives:
            raise SceneError(
                "effects",
                f"{effect} needs a drive named {drive!r} under drives (the scene has "
                f"{sorted(s.drives) or 'none'})",
            )
    if "radiation_pressure" in s.effects and "levitation_field" not in s.effects:
        raise SceneError(
            "effects", "radiation_pressure is computed from the f1 field: list levitation_field too"
        )
    if "reynolds_shear" in s.effects and "rotation_field" not in s.effects:
        raise SceneError("effects", "reynolds_shear is computed from the f2 field: list rotation_field too")
    _check_effects_do_something(s)
    _check_torque_free_boundary(s)


def _check_torque_free_boundary(s: Scene) -> None:
    """The torque-free boundary pressure (fluid/terms.py) removes every torque of the surface
    pressure, so it is for a free drop: a radiation or prescribed pressure may torque it;
    renormalised_free removes the pressure gradient's net force as well, so gravity too is refused."""
    bp = s.numerics.mps.boundary_pressure
    if bp not in ("normal_area_torque_free", "renormalised_free"):
        return
    # renormalised_free removes the pressure's net force too: no body force may be balanced by it
    listed = ("radiation_pressure", "prescribed_traction") + (
        ("gravity",) if bp == "renormalised_free" else ()
    )
    external = [e for e in listed if e in s.effects]
    if external:
        raise SceneError(
            "numerics.mps.boundary_pressure",
            f"{bp} is for a free drop, but effects lists {', '.join(external)} (a "
            "force or pressure the drop's own pressure must balance or that may torque it); use normal_area",
        )


def _check_effects_do_something(s: Scene) -> None:
    """An effect listed with a coefficient of zero does nothing: most likely a mistake (a
    value lost in an edit), and a run of it would look like a run of that physics.  Refused
    with the effect and the key named; to switch the physics off, leave the effect out."""
    m = s.drop.material
    empty = [
        ("surface_tension", "drop.material.surface_tension", m.surface_tension, "N/m"),
        ("viscosity", "drop.material.kinematic_viscosity", m.kinematic_viscosity, "m^2/s"),
        ("gravity", "gravity", s.gravity, "m/s^2"),
    ]
    if s.air_drag.model == "stokes":
        empty.append(("air_drag", "medium.kinematic_viscosity", s.medium.kinematic_viscosity, "m^2/s"))
    else:
        empty.append(("air_drag", "air_drag.coefficient", s.air_drag.coefficient, "1/s"))
    for effect, key, value, unit in empty:
        if effect in s.effects and value == 0:
            raise SceneError(
                key,
                f"is 0 {unit} but effects lists {effect}, which then does nothing; give a value > 0 "
                f"or remove {effect} from effects",
            )
    t = s.tractions
    if "prescribed_traction" in s.effects and t.pressure == 0 and t.azimuthal_shear == 0:
        raise SceneError(
            "tractions",
            "pressure and azimuthal_shear are both 0 but effects lists prescribed_traction, which then "
            "does nothing; give a traction or remove prescribed_traction from effects",
        )
