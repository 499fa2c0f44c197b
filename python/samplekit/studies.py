"""Studies at scale: every pattern x dimension x size x seed x integrand/metric, run on the
local cores or on a Dask cluster, with results that are the same either way and never lost.

A study is a dict with the keys of the TOML description (see the README)::

    {"patterns": ["sobol", {"name": "halton", "scramble": "owen"}, "random"],
     "dims": 2, "log2_n": [4, 14], "seeds": 30,
     "integrands": ["product", "gauss"], "metrics": ["l2star"]}

It is checked completely before anything runs. Its tasks are cut into chunks; with ``out``,
each chunk is stored as it finishes (one part file, written to a temporary name and renamed)
in ``OUT.parts/``, the same layout as ``samplekit study``, so running the same study with the
same ``out`` again runs only the missing chunks, whichever of the two ran it first. Every
value is a pure function of the study and the task, so the local runner, any number of Dask
workers and a resumed run give bit-identical values.

``python -m samplekit.studies CONFIG.toml [-o results.csv|.parquet] [--scheduler tcp://...]``
is the command line of the same (``samplekit study --scheduler`` calls it).
"""

from __future__ import annotations

import io
import os
import pathlib
import sys
import uuid
import warnings
from typing import Any

from . import _samplekit

__all__ = ["study", "load", "summary_text"]


def load(spec: Any) -> dict:
    """A study description as a dict.

    Parameters
    ----------
    spec : dict or str or os.PathLike
        A dict (returned as is) or the path of a TOML file with the keys of ``samplekit study``.

    Returns
    -------
    dict

    Raises
    ------
    ValueError
        A file that is not TOML.

    Examples
    --------
    >>> load({"patterns": ["sobol"], "log2_n": [4, 6]})["patterns"]
    ['sobol']
    """
    if isinstance(spec, dict):
        return spec
    if isinstance(spec, (str, os.PathLike)):
        try:
            import tomllib
        except ImportError:  # Python < 3.11
            import tomli as tomllib
        path = pathlib.Path(spec)
        with open(path, "rb") as f:
            try:
                return tomllib.load(f)
            except tomllib.TOMLDecodeError as e:
                raise ValueError(f"{path}: {e}") from None
            except UnicodeDecodeError as e:
                raise ValueError(f"{path} is not a TOML file: not UTF-8 text (byte {e.start})") from None
    raise TypeError(f"spec must be a dict or the path of a TOML file, got {type(spec).__name__}")


def _run_chunk(spec: dict, k: int) -> str:
    """Runs chunk k (on a worker: it imports samplekit and rebuilds the spec)."""
    return _samplekit.StudySpec(spec).run_chunk(k)


def _atomic_write(path: pathlib.Path, data: bytes) -> None:
    # the core's writer, as the CLI's: temporary file, fsync, rename, links written through
    _samplekit.write_file(str(path), data)


class _Progress:
    def __init__(self, total: int, enabled: bool):
        self.total, self.done, self.enabled = total, 0, enabled and total > 0

    def step(self) -> None:
        self.done += 1
        if self.enabled:
            width = 40
            filled = width * self.done // self.total
            sys.stderr.write(f"\rsamplekit study [{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} chunks")
            if self.done == self.total:
                sys.stderr.write("\n")
            sys.stderr.flush()


def _client(client: Any):
    if isinstance(client, str):
        try:
            from dask.distributed import Client
        except ImportError as e:
            raise ImportError("a Dask scheduler needs dask[distributed]: pip install 'samplekit[dask]'") from e
        return Client(client), True
    return client, False


def _pandas():
    """pandas, or an ImportError saying which extra installs it."""
    try:
        import pandas
    except ImportError as e:
        raise ImportError("samplekit.study needs pandas: pip install 'samplekit[study]'") from e
    return pandas


def _read_csv(text: str, dtype: dict):
    """CSV text to a DataFrame with every float read back exactly (pandas 3 does by default;
    older pandas needs the round-trip parser)."""
    pd = _pandas()

    extra = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    return pd.read_csv(io.StringIO(text), dtype=dtype, **extra)


def study(spec: Any, client: Any = None, out: Any = None, *, retries: int = 3, progress: bool | None = None,
          max_seconds: float = 3600.0):
    """Run a study: every pattern × dimension × size × seed × integrand or metric.

    Parameters
    ----------
    spec : dict or path
        The study (see :func:`load` and the README's keys); every key and value is checked before
        anything runs.
    client : dask.distributed.Client or str, optional
        None runs on the local cores; a client or a scheduler address submits the chunks there.
    out : str or os.PathLike, optional
        A ``.csv`` or ``.parquet`` path to store into and resume from (``OUT.parts/``); None keeps
        everything in memory.
    retries : int
        Tries per chunk on Dask when its worker dies.
    progress : bool, optional
        A bar on stderr (default: when stderr is a terminal).
    max_seconds : float
        A study whose estimated time on one core is larger is refused before it starts.

    Returns
    -------
    pandas.DataFrame
        One row per task (pattern, options, d, n, seed, integrand or metric, ``value``; for
        integrands ``exact`` and ``error``; ``seconds``; ``failure``, the message of a task that
        could not run). ``df.attrs["summary"]``: RMSE or mean per n and the fitted log-log slope
        with its standard error and 95% interval (also written beside ``out``).

    Raises
    ------
    ValueError
        A bad description, or one estimated over ``max_seconds``.
    ImportError
        pandas (``pip install 'samplekit[study]'``) or, for a cluster, dask missing.

    Examples
    --------
    >>> df = study({"patterns": ["sobol", "random"], "log2_n": [4, 8], "seeds": 8,
    ...             "integrands": ["product"]})
    >>> len(df), sorted(set(df["pattern"]))
    (80, ['random', 'sobol'])
    >>> s = df.attrs["summary"]
    >>> bool(s[s.pattern == "sobol"].slope.iloc[0] < s[s.pattern == "random"].slope.iloc[0])
    True
    """
    pd = _pandas()

    plain = load(spec)
    s = _samplekit.StudySpec(plain)
    if isinstance(max_seconds, bool) or not isinstance(max_seconds, (int, float)) or not max_seconds > 0:
        raise ValueError(f"max_seconds = {max_seconds!r} is out of range: a number > 0")
    if s.estimated_seconds > max_seconds:
        raise ValueError(f"the study is estimated at {s.estimated_seconds:.3e} s of work on one core, "
                         f"more than max_seconds = {max_seconds}; raise max_seconds to run it")
    if out is not None:
        out = pathlib.Path(out)
        if out.suffix.lower() not in (".csv", ".parquet"):
            raise ValueError(f"out = {str(out)!r} has an unknown extension: use .csv or .parquet")
        # the core's layout: OUT.parts/, checked part by part; a damaged part is removed
        done, discarded = s.load_parts(str(out))
        for line in discarded:
            warnings.warn(line, stacklevel=2)
    else:
        done = {}
    todo = [k for k in range(s.chunk_count) if k not in done]
    bar = _Progress(len(todo), sys.stderr.isatty() if progress is None else progress)

    def finish(k: int, text: str) -> None:
        if out is not None:
            s.save_part(str(out), k, text)
        done[k] = text
        bar.step()

    if client is None:
        for k in todo:
            finish(k, s.run_chunk(k))
    else:
        from dask.distributed import as_completed

        client, own = _client(client)
        try:
            tag = uuid.uuid4().hex  # one run's keys: never a result left on the cluster by another run
            futures = {client.submit(_run_chunk, plain, k, key=f"samplekit-study-{tag}-{k}", retries=retries,
                                     pure=False): k for k in todo}
            for fut in as_completed(futures):
                k = futures[fut]
                try:
                    text = fut.result()
                except Exception as e:  # the chunk raised on every try: its tasks record why
                    text = s.failed_chunk(k, f"{type(e).__name__}: {e}")
                finish(k, text)
        finally:
            if own:
                client.close()
    merged, summary, missing = s.merge("".join(done[k] for k in sorted(done)))
    if missing:
        raise RuntimeError(f"{missing} tasks have no row after every chunk ran")
    df = _read_csv(merged, {"failure": str, "pattern": str, "measure": str, "kind": str})
    df["failure"] = df["failure"].fillna("")
    summary_df = _read_csv(summary, {"pattern": str, "measure": str})
    if out is not None:
        if out.suffix.lower() == ".csv":
            _atomic_write(out, merged.encode())
        else:
            _atomic_write(out, df.to_parquet(index=False))
        _atomic_write(out.with_name(out.stem + ".summary.csv"), summary.encode())
    df.attrs["summary"] = summary_df  # after the parquet file: its metadata holds no frames
    return df


def summary_text(df) -> str:
    """The summary as text: one line per pattern × d × measure with the fitted slope and its 95%
    interval.

    Parameters
    ----------
    df : pandas.DataFrame
        A result of :func:`study`.

    Returns
    -------
    str

    Examples
    --------
    >>> df = study({"patterns": ["sobol"], "log2_n": [4, 6], "seeds": 4, "integrands": ["gauss"]})
    >>> summary_text(df).startswith("sobol")
    True
    """
    lines = []
    s = df.attrs["summary"]
    for (pattern, d, measure), g in s.groupby(["pattern", "d", "measure"], sort=False):
        r = g.iloc[0]
        lines.append(f"{pattern} d={d} {measure}: {r['statistic']} ∝ n^{r['slope']:.3f} "
                     f"(95% CI [{r['slope_low']:.3f}, {r['slope_high']:.3f}])")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m samplekit.studies", description=__doc__.splitlines()[0])
    parser.add_argument("config", help="the study (TOML)")
    parser.add_argument("-o", "--output", default="results.csv", help="results: .csv or .parquet")
    parser.add_argument("--scheduler", help="a Dask scheduler address (tcp://host:port)")
    a = parser.parse_args(argv)
    try:
        df = study(a.config, client=a.scheduler, out=a.output)
    except (ValueError, TypeError, ImportError, OSError) as e:
        print(f"samplekit study: {e}", file=sys.stderr)
        return 2
    failed = int((df["failure"] != "").sum())
    out = pathlib.Path(a.output)
    print(f"wrote {out} ({len(df)} rows, {failed} failed) and {out.with_name(out.stem + '.summary.csv')}")
    print(summary_text(df))
    return 0


if __name__ == "__main__":
    sys.exit(main())
