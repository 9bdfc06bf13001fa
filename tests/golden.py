"""Recorded command-line outputs for the shipped bicycles and studies.

Each case runs ``bikecore`` in a subprocess and records its exit status,
standard output, standard error and the files it writes (text files whole,
other files by SHA-256). Wall-clock times are the only thing masked. The
recordings in ``tests/data/golden/`` were made before the package was
reshaped; ``tests/test_golden.py`` checks that the outputs stay the same.
They were recorded once more when the characteristic polynomial got its
one home (``bikecore.polynomial``), for the cases whose last digits moved
with the order of its floating-point operations: every number in them
agreed with the first recording to 2e-13 relative (the sweeps' arrays to
3e-16), and every word and every other digit was unchanged.

Record again (only when an output is meant to change) with
``python tests/golden.py record``. When a change of numerics moves only the
last digits of full-precision numbers, ``python tests/golden.py roundoff``
records again exactly the cases whose words and layout are unchanged and
whose numbers agree with the recording to 1e-11 relative (numbers below
1e-11 on both sides, such as the printed differences from published values
and zero objectives, are round-off noise and count as equal), prints the
largest difference of each, and refuses the rest.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

GOLDEN = Path(__file__).parent / "data" / "golden"
BIKES = ("benchmark", "lowracer", "midracer-short", "midracer-long")
STUDIES = ("midracer", "midracer-text-sensitivities")
DATA = Path(__file__).parent / "data"


def cases() -> dict[str, list[str]]:
    """Case name -> argument list ({out} is a fresh folder, {data} tests/data)."""
    out: dict[str, list[str]] = {"list": ["list"], "help": ["--help"]}
    for bike in BIKES:
        out[f"matrices-{bike}"] = ["matrices", bike]
        out[f"matrices-{bike}-json"] = ["matrices", bike, "--json"]
        out[f"eig-{bike}"] = ["eig", bike, "--speeds", "0:10:11"]
        out[f"eig-{bike}-json"] = ["eig", bike, "--speeds=0,0.5,4.3,6.1,12", "--json"]
        out[f"speeds-{bike}"] = ["speeds", bike]
        out[f"speeds-{bike}-json"] = ["speeds", bike, "--json"]
        out[f"sensitivity-{bike}"] = ["sensitivity", bike]
        out[f"sensitivity-{bike}-json"] = ["sensitivity", bike, "--json"]
        out[f"convert-{bike}"] = ["convert", bike, "--out", "{out}/bike.toml"]
    out["speeds-files-json"] = ["speeds", "{data}/ExampleBenchmark.txt",
                                "{data}/benchmark-example.yml", "{data}/example.toml",
                                "--json"]
    out["convert-txt"] = ["convert", "{data}/SplitforkBenchmark.txt", "--out",
                          "{out}/split.toml"]
    for study in STUDIES:
        out[f"design-{study}"] = ["design", study]
        out[f"design-{study}-json"] = ["design", study, "--json"]
    out["design-midracer-no-compare"] = ["design", "midracer", "--no-compare"]
    out["sweep-grid"] = ["sweep", "benchmark", "--vary", "lam=0.1:0.6:7",
                         "--vary", "c=0:0.15:5", "--out", "{out}/grid.nc", "--quiet",
                         "--json", "--workers", "1"]
    out["sweep-samples"] = ["sweep", "{data}/ExampleBenchmark.txt", "--samples", "50",
                            "--seed", "3", "--out", "{out}/samples.nc", "--quiet",
                            "--workers", "1"]
    out["demo"] = ["demo", "--out", "{out}/figures"]
    # Bad input: one line on standard error, exit status 2.
    out["bad-bike"] = ["speeds", "no-such-bike"]
    out["bad-speeds"] = ["eig", "benchmark", "--speeds", "1:2"]
    out["bad-study"] = ["design", "no-such-study"]
    out["bad-vary"] = ["sweep", "benchmark", "--vary", "zz=0:1:3", "--out", "{out}/x.nc"]
    out["bad-command"] = ["frobnicate"]
    return out


_TIME = re.compile(r"(?<![\w.])\d+(?:\.\d+)?(?:e[-+]?\d+)? ?(?:ms|us|µs|s)\b")
_JSON_SECONDS = re.compile(r'("\w*seconds\w*": )[-+0-9.eE]+')


def mask(text: str) -> str:
    """Mask wall-clock times, the only part of an output that may vary.

    A time's width varies too, so the spaces before it are folded into one.
    """
    text = _JSON_SECONDS.sub(r"\1<seconds>", _TIME.sub("<time>", text))
    return re.sub(r" +<time>", " <time>", text)


def run_case(argv: list[str]) -> str:
    """Run one case; return its recording as text."""
    with tempfile.TemporaryDirectory() as tmp:
        args = [a.replace("{out}", tmp).replace("{data}", str(DATA)) for a in argv]
        env = dict(os.environ, PYTHONHASHSEED="0", MPLBACKEND="Agg")
        proc = subprocess.run([sys.executable, "-m", "bikecore", *args],
                              capture_output=True, text=True, env=env, cwd=tmp,
                              timeout=600)
        files = []
        for path in sorted(Path(tmp).rglob("*")):
            if not path.is_file():
                continue
            rel = path.relative_to(tmp).as_posix()
            if path.suffix in (".toml", ".txt", ".json"):
                files.append(f"--- file {rel}\n{path.read_text()}")
            elif path.suffix == ".nc":
                files.append(f"--- file {rel}\n{describe_netcdf(path)}")
            else:
                files.append(f"--- file {rel}")  # figures: presence only
        text = (f"$ bikecore {' '.join(argv)}\n--- exit {proc.returncode}\n"
                f"--- stdout\n{proc.stdout}--- stderr\n{proc.stderr}"
                + "".join(f + "\n" for f in files))
        return mask(text.replace(tmp, "{out}").replace(str(DATA), "{data}"))


def describe_netcdf(path: Path) -> str:
    """A NetCDF file as text: its attributes, and every variable with its values."""
    import numpy as np
    import xarray as xr

    def plain(attrs: dict) -> dict:
        # Numbers as Python numbers, the same on every NumPy version.
        return {k: (v.tolist() if isinstance(v, (np.generic, np.ndarray)) else v)
                for k, v in sorted(attrs.items())}

    with xr.open_dataset(path, decode_cf=False) as ds:
        lines = [f"dims {dict(ds.sizes)}", f"attrs {plain(ds.attrs)}"]
        for name in list(ds.coords) + list(ds.data_vars):
            var = ds[name]
            values = " ".join(repr(x) for x in var.values.ravel().tolist())
            lines.append(f"{name} {var.dims} {var.dtype} {plain(var.attrs)}\n{values}")
    return "\n".join(lines)


_NUMBER = re.compile(r"-?\d+\.\d+(?:e[-+]?\d+)?|-?\d+e[-+]?\d+")


def roundoff_difference(old: str, new: str) -> float | None:
    """Largest relative difference of the numbers, or None if anything else differs."""
    if _NUMBER.sub("#", old) != _NUMBER.sub("#", new):
        return None
    worst = 0.0
    for a, b in zip(_NUMBER.findall(old), _NUMBER.findall(new)):
        x, y = float(a), float(b)
        if abs(x) < 1e-11 and abs(y) < 1e-11:
            continue  # round-off noise: a difference from a published value, a zero J
        worst = max(worst, abs(x - y) / max(abs(x), abs(y)))
    return worst


def roundoff() -> int:
    """Record again the cases that moved by round-off only; refuse the others."""
    refused = 0
    for name, argv in cases().items():
        path = GOLDEN / f"{name}.txt"
        old, new = path.read_text(), run_case(argv)
        if old == new:
            continue
        worst = roundoff_difference(old, new)
        if worst is None or worst > 1e-11:
            refused += 1
            print(f"{name}: differs beyond round-off, not recorded")
            continue
        path.write_text(new)
        print(f"{name}: recorded again, numbers moved by at most {worst:.1e} relative")
    return 1 if refused else 0


def record() -> None:
    """Record every case into tests/data/golden/."""
    GOLDEN.mkdir(parents=True, exist_ok=True)
    for name, argv in cases().items():
        (GOLDEN / f"{name}.txt").write_text(run_case(argv))
        print(name)
    (GOLDEN / "cases.json").write_text(json.dumps(cases(), indent=1) + "\n")


if __name__ == "__main__":
    if sys.argv[1:] == ["record"]:
        record()
    elif sys.argv[1:] == ["roundoff"]:
        sys.exit(roundoff())
    else:
        sys.exit("usage: python tests/golden.py record | roundoff")
