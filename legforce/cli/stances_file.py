"""The stances file of ``legforce size --stances FILE.json``: its schema (the placement options
of ``legforce solve`` per stance) and its reading (loaded only when the option is given)."""

from __future__ import annotations

import json
from pathlib import Path

from legforce.cli.common import MAX_GAIT_INSTANTS, UsageError
from legforce.core import validation
from legforce.core.description import Angle, Name, RobotLength, Strict

__all__ = ["read_stances"]


class _StanceEntry(Strict):
    """One stance of a stances file: the placement options of ``legforce solve``."""

    name: Name | None = validation.Field(None, description="label in the report")
    at: tuple[RobotLength, RobotLength] = validation.Field(
        (0.0, 0.0), description="where the support-feet centroid stands [m]"
    )
    yaw: Angle = validation.Field(0.0, description="heading of the base [deg]")
    base_height: RobotLength | None = validation.Field(
        None, description="base height above the mean foothold [m]"
    )
    support: list[Name] | None = validation.Field(None, description="support feet (default all)")
    keep_joints: bool = validation.Field(False, description="keep joint angles, solve base pose")
    joints: dict[Name, Angle] | None = validation.Field(None, description="joint angles [deg]")


class _StancesFile(Strict):
    stances: list[_StanceEntry] = validation.Field(
        min_length=1, max_length=MAX_GAIT_INSTANTS, description="the stances"
    )

    @validation.model_validator(mode="after")
    def _unique_names(self) -> _StancesFile:
        seen: set[str] = set()
        for k, entry in enumerate(self.stances):
            if entry.name is not None and entry.name in seen:
                raise ValueError(f"stances[{k}].name {entry.name!r} is used twice")
            seen.add(entry.name or "")
        return self


def read_stances(path: str) -> _StancesFile:
    """The validated stances file of ``size --stances`` (one line naming the key path and the
    problem when it is not)."""
    from legforce.core.description import validate
    from legforce.core.limits import DESCRIPTION_MAX_BYTES
    from legforce.core.reads import read_input_text

    file = Path(path)
    if not file.is_file():
        raise UsageError(f"--stances {path}: no such file")
    if file.stat().st_size > DESCRIPTION_MAX_BYTES:
        raise UsageError(f"--stances {path}: larger than {DESCRIPTION_MAX_BYTES} bytes")
    try:
        data = json.loads(read_input_text(file, "the stances file"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise UsageError(f"--stances {path}: not JSON ({exc})") from None
    return validate(_StancesFile, data, path)
