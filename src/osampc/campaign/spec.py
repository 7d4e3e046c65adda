"""Campaign files: TOML, validated by pydantic in strict mode (nothing coerced:
a string is not a number, a bool is not a number; an integer is a valid float).

    base = "../scenarios/paper-mission-feasible.toml"   # relative to this file
    draws = 10000                    # runs, each flown by every controller
    seed = 2026                      # campaign seed: run i's draws and noise derive from (seed, i)
    controllers = ["osa-integral", "pid", "lqr"]
    reference = "osa-integral"       # paired comparisons against it; default the first
    chunk = 250                      # vehicles per C call (default 250)

    [[parameter]]
    path = "payload.weight_N"        # a float field of the scenario, by dotted path
    distribution = "uniform"         # fixed | uniform | normal | truncated_normal | choice
    low = 4.0
    high = 8.0

Distributions and their keys: fixed (value), uniform (low < high), normal (mean,
std > 0), truncated_normal (mean, std > 0, low < high: the normal conditioned on
[low, high]), choice (values, drawn with equal probability).

load_campaign() checks every path against the Scenario schema and every drawn
scenario against the scenario validation (draws.validate_draws), and raises a
CampaignError whose lines name the field.
"""

from __future__ import annotations

import hashlib
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal, Union, get_args

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from ..scenario import ScenarioError, parse_scenario
from .controllers import CAMPAIGN_CONTROLLERS
from .parameters import PathError, check_path

DEFAULT_CHUNK = 250

Finite = Annotated[float, Field(allow_inf_nan=False)]


class CampaignError(ValueError):
    """A campaign file that cannot be used; str() lists every problem, one a line."""

    def __init__(self, source: str, problems: list[str]):
        self.source = source
        self.problems = problems
        super().__init__(f"{source}: invalid campaign\n" + "\n".join(f"  {p}" for p in problems))


class _Table(BaseModel):
    # no float field takes TOML's nan or inf ("must be finite", _format_errors)
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


class _Parameter(_Table):
    path: str

    @field_validator("path")
    @classmethod
    def _known_path(cls, path: str) -> str:
        try:
            check_path(path)
        except PathError as exc:
            raise ValueError(str(exc)) from None
        return path


def _low_below_high(self):
    """The interval of a bounded distribution is not empty."""
    if not self.low < self.high:
        raise ValueError(f"low ({self.low}) must be < high ({self.high})")
    return self


class Fixed(_Parameter):
    distribution: Literal["fixed"]
    value: Finite


class Uniform(_Parameter):
    distribution: Literal["uniform"]
    low: Finite
    high: Finite

    _order = model_validator(mode="after")(_low_below_high)


class Normal(_Parameter):
    distribution: Literal["normal"]
    mean: Finite
    std: Annotated[float, Field(gt=0, allow_inf_nan=False)]


class TruncatedNormal(_Parameter):
    distribution: Literal["truncated_normal"]
    mean: Finite
    std: Annotated[float, Field(gt=0, allow_inf_nan=False)]
    low: Finite
    high: Finite

    _order = model_validator(mode="after")(_low_below_high)


class Choice(_Parameter):
    distribution: Literal["choice"]
    values: Annotated[list[Finite], Field(min_length=1, max_length=10000)]


Parameter = Annotated[Union[Fixed, Uniform, Normal, TruncatedNormal, Choice],
                      Field(discriminator="distribution")]
DISTRIBUTIONS = tuple(get_args(m.model_fields["distribution"].annotation)[0]
                      for m in (Fixed, Uniform, Normal, TruncatedNormal, Choice))


class CampaignSpec(_Table):
    base: Annotated[str, Field(min_length=1)]
    description: str | None = None
    draws: Annotated[int, Field(ge=1, le=10**9)]
    seed: Annotated[int, Field(ge=0, le=2**64 - 1)]
    controllers: Annotated[list[str], Field(min_length=1)]
    reference: str | None = None
    chunk: Annotated[int, Field(ge=1, le=10**6)] = DEFAULT_CHUNK
    parameter: list[Parameter] = []

    @field_validator("controllers")
    @classmethod
    def _known_controllers(cls, names: list[str]) -> list[str]:
        unknown = [n for n in names if n not in CAMPAIGN_CONTROLLERS]
        if unknown:
            raise ValueError(f"unknown controller(s) {unknown}; campaigns run the C-loop "
                             f"controllers: {', '.join(CAMPAIGN_CONTROLLERS)}")
        if len(set(names)) != len(names):
            raise ValueError("a controller is listed twice")
        return names

    @model_validator(mode="after")
    def _reference_and_paths(self):
        if self.reference is not None and self.reference not in self.controllers:
            raise ValueError(f"reference {self.reference!r} is not one of the controllers "
                             f"{self.controllers}")
        paths = [p.path for p in self.parameter]
        dup = sorted({p for p in paths if paths.count(p) > 1})
        if dup:
            raise ValueError(f"parameter path(s) given twice: {dup}")
        return self

    @property
    def reference_controller(self) -> str:
        return self.reference or self.controllers[0]


@dataclass(frozen=True)
class Campaign:
    """A loaded campaign: the validated file, its text and hash, the base scenario."""
    spec: CampaignSpec
    source: str                # the campaign file's path
    text: str                  # its full text
    sha256: str                # of text (UTF-8)
    base_path: str             # the base scenario's path (resolved against the file)
    base_text: str
    base: dict                 # the base scenario's TOML dict

    @property
    def draws(self) -> int:
        return self.spec.draws

    def with_draws(self, draws: int) -> "Campaign":
        """The same campaign with another number of runs (--runs N)."""
        if draws < 1:
            raise CampaignError(self.source, [f"--runs: must be >= 1 (got {draws})"])
        spec = self.spec.model_copy(update={"draws": int(draws)})
        return Campaign(spec, self.source, self.text, self.sha256, self.base_path,
                        self.base_text, self.base)


def _format_errors(exc: ValidationError) -> list[str]:
    lines = []
    for err in exc.errors():
        loc = [str(k) if not isinstance(k, int) else f"[{k}]" for k in err["loc"]]
        loc = [k for k in loc if k not in DISTRIBUTIONS]  # pydantic's union tag
        path = ".".join(loc).replace(".[", "[") or "(top level)"
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        if err["type"] == "finite_number":
            lines.append(f"{path}: must be finite (got {err.get('input')!r})")
            continue
        got = err.get("input")
        text = f"{path}: {msg}"
        if err["type"] not in ("extra_forbidden", "missing", "value_error") and \
                got is not None and not isinstance(got, dict):
            text += f" (got {got!r})"
        lines.append(text)
    return lines


def parse_campaign(text: str, source: str) -> Campaign:
    """Validate a campaign file's text (source: its path, for relative paths and errors)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CampaignError(source, [f"not valid TOML: {exc}"]) from None
    try:
        spec = CampaignSpec.model_validate(data)
    except ValidationError as exc:
        raise CampaignError(source, _format_errors(exc)) from None
    base_path = Path(spec.base)
    if not base_path.is_absolute():
        base_path = Path(source).parent / base_path
    try:
        base_text = base_path.read_text(encoding="utf-8")
    except OSError as exc:
        raise CampaignError(source, [f"base: cannot read {base_path}: {exc.strerror}"]) from None
    except UnicodeDecodeError:
        raise CampaignError(source, [f"base: {base_path} is not a UTF-8 text file"]) from None
    try:
        base = tomllib.loads(base_text)
        parse_scenario(base, str(base_path))
    except tomllib.TOMLDecodeError as exc:
        raise CampaignError(source, [f"base: {base_path} is not valid TOML: {exc}"]) from None
    except ScenarioError as exc:
        raise CampaignError(source, [f"base: {p}" for p in exc.problems]) from None
    sha = hashlib.sha256(text.encode("utf-8")).hexdigest()
    return Campaign(spec, source, text, sha, str(base_path), base_text, base)


def load_campaign(path: str | Path) -> Campaign:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise CampaignError(str(path), [f"cannot read file: {exc.strerror}"]) from None
    except UnicodeDecodeError as exc:
        raise CampaignError(str(path), [f"not a UTF-8 text file (byte {exc.start}: "
                                        f"{exc.reason}); a campaign is a TOML file"]) from None
    return parse_campaign(text, str(path))
