"""The behavioural data set's container: samples, the three splits, Eq. 2's normalisation,
and the file they are kept in (an npz of typed arrays, no pickle).

Building it from PFSMS's episodes is :mod:`swarmcore.dataset`'s job; the trainings and the
strategies only read it, through this module.
"""

from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from .errors import DatasetError, ParameterError, one_line
from .io import atomic_write
from .sensing import F_FIT, F_STATE, N_FEATURES
from .states import SEARCH

SPLITS = ("train", "validation", "test")


#: The strategy whose decisions are recorded (the paper's "target strategy", §4.2.1).
TARGET_STRATEGY = "pfsms"


@dataclass(frozen=True)
class Samples:
    """Recorded samples, one row each (the columns of one split)."""

    features: np.ndarray  # (n, 30) float32, Table 1
    heading: np.ndarray  # (n,) float32 in (-pi, pi], Table 2
    state: np.ndarray  # (n,) int8 in {-1, 0, 1}, Table 2
    map: np.ndarray  # (n,) int32, map index under the seed
    run: np.ndarray  # (n,) int32, run index on that map
    iteration: np.ndarray  # (n,) int16, 1..max_iteration
    robot: np.ndarray  # (n,) int16, 0..N-1

    def __len__(self) -> int:
        return len(self.heading)

    def take(self, idx: np.ndarray) -> Samples:
        return Samples(**{f.name: getattr(self, f.name)[idx] for f in fields(self)})

    @classmethod
    def concat(cls, parts: list[Samples]) -> Samples:
        return cls(
            **{f.name: np.concatenate([getattr(p, f.name) for p in parts]) for f in fields(cls)}
        )

    @classmethod
    def empty(cls) -> Samples:
        return cls(
            features=np.empty((0, N_FEATURES), np.float32), heading=np.empty(0, np.float32),
            state=np.empty(0, np.int8), map=np.empty(0, np.int32), run=np.empty(0, np.int32),
            iteration=np.empty(0, np.int16), robot=np.empty(0, np.int16),
        )  # fmt: skip


@dataclass(frozen=True)
class Dataset:
    """The balanced data set: three splits, the training split's statistics (Eq. 2), provenance."""

    train: Samples
    validation: Samples
    test: Samples
    mean: np.ndarray  # (30,) float32, of the training features
    std: np.ndarray  # (30,) float32, of the training features (1 where a feature is constant)
    info: dict[str, Any]

    def split(self, name: str) -> Samples:
        if name not in SPLITS:
            raise ParameterError(f"split={name!r} is not known (allowed: {', '.join(SPLITS)})")
        return getattr(self, name)

    def __len__(self) -> int:
        return sum(len(self.split(s)) for s in SPLITS)


def is_search_sample(features: np.ndarray) -> np.ndarray:
    """§4.2.1's samples to raise to about half: search state (dim 0 = -1), fitness (dim 19) > 0."""
    return (features[..., F_STATE] == SEARCH) & (features[..., F_FIT] > 0)


def normalise(features: np.ndarray, mean: np.ndarray, std: np.ndarray) -> np.ndarray:
    """Eq. 2: x_i <- (x_i - mu_i) / s_i, as float32."""
    return ((features - mean) / std).astype(np.float32)


def normalisation(features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-dimension mean and standard deviation (Eq. 2), computed in float64.

    A constant dimension gets s = 1 rather than 0 (the paper is silent; it keeps Eq. 2 finite).
    """
    x = np.asarray(features, dtype=np.float64)
    mean = x.mean(axis=0) if len(x) else np.zeros(x.shape[1])
    std = x.std(axis=0) if len(x) else np.ones(x.shape[1])
    std = np.where(std > 1e-12, std, 1.0)
    return mean.astype(np.float32), std.astype(np.float32)


# --- on disk ------------------------------------------------------------------------------

_COLUMNS = {f.name: None for f in fields(Samples)}
_DTYPES = {
    "features": np.float32, "heading": np.float32, "state": np.int8, "map": np.int32,
    "run": np.int32, "iteration": np.int16, "robot": np.int16,
}  # fmt: skip


#: Fields of :attr:`Dataset.info` that measure the run that built the data set rather than
#: describe the data; the job's summary keeps them, the data file does not.
RUN_FIELDS = ("seconds", "workers")


def save_dataset(ds: Dataset, path: str | os.PathLike, *, compress: bool = True) -> Path:
    """Write ``ds`` as one npz (typed arrays only, no pickle), atomically.

    The file's bytes are a function of the data alone: the info's measurements of the run that
    made it (:data:`RUN_FIELDS`, kept in the job's summary) are left out, and every member of
    the zip gets the same fixed date, where ``np.savez`` stamps the time of writing.
    """
    info = {k: v for k, v in ds.info.items() if k not in RUN_FIELDS}
    arrays: dict[str, np.ndarray] = {
        "mean": ds.mean,
        "std": ds.std,
        "info": np.array(json.dumps(info)),
    }
    for split in SPLITS:
        s = ds.split(split)
        for col in _COLUMNS:
            arrays[f"{split}.{col}"] = np.ascontiguousarray(getattr(s, col), dtype=_DTYPES[col])
    method = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED

    def write(tmp: Path) -> None:
        with zipfile.ZipFile(tmp, "w", compression=method, allowZip64=True) as zf:
            for name, arr in arrays.items():
                member = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
                member.compress_type = method
                with zf.open(member, "w", force_zip64=True) as fh:
                    np.lib.format.write_array(fh, arr, allow_pickle=False)

    return atomic_write(path, write)


def load_dataset(path: str | os.PathLike) -> Dataset:
    """Read a file written by :func:`save_dataset` (``allow_pickle=False``)."""
    path = Path(path)
    if not path.is_file():
        raise DatasetError(f"dataset {path}: no such file")
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except Exception as exc:  # zipfile, zlib, ValueError: all mean "not a readable npz"
        raise DatasetError(f"dataset {path}: not a readable npz file ({one_line(exc)})") from None
    need = ["mean", "std", "info"] + [f"{s}.{c}" for s in SPLITS for c in _COLUMNS]
    missing = [k for k in need if k not in arrays]
    if missing:
        raise DatasetError(f"dataset {path}: array {missing[0]!r} is missing")
    splits = {}
    for split in SPLITS:
        cols = {c: arrays[f"{split}.{c}"] for c in _COLUMNS}
        n = len(cols["heading"])
        for c, a in cols.items():
            want = (n, N_FEATURES) if c == "features" else (n,)
            if a.shape != want or a.dtype != _DTYPES[c]:
                raise DatasetError(
                    f"dataset {path}: array '{split}.{c}' is {a.dtype}{list(a.shape)}, "
                    f"expected {np.dtype(_DTYPES[c])}{list(want)}"
                )
        splits[split] = Samples(**cols)
    for k in ("mean", "std"):
        if arrays[k].shape != (N_FEATURES,):
            raise DatasetError(
                f"dataset {path}: array {k!r} has shape {list(arrays[k].shape)}, expected [30]"
            )
    return Dataset(
        **splits, mean=arrays["mean"], std=arrays["std"], info=json.loads(str(arrays["info"]))
    )
