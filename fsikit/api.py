"""The public Python API of fsikit: load a scene, run it, open a run, validate.

These four functions are what ``import fsikit`` offers at the top level; the ``fsikit``
command is a thin layer over them, so a script sees the same behaviour and the same
messages. Typical use (in a notebook or a script)::

    import fsikit

    scene = fsikit.load_scene("dam-break", set={"fluid.spacing": 0.02})
    run = fsikit.run(scene)                      # an xarray.Dataset, one frame per output
    run.fsikit.plot(time=0.2)                    # the figure of `fsikit plot`
    summary = fsikit.validate(cases=["spring-frequency"])

Errors are exceptions from :mod:`fsikit.errors` whose ``str`` is the one-line message the
command line prints: :class:`~fsikit.errors.InputError` for a mistake in a scene, a key
or a file (the CLI's exit code 2), :class:`~fsikit.errors.Diverged` when a guard stops a
run (exit code 3), :class:`~fsikit.errors.PluginError` for a broken plugin.

Every Dataset these functions return has the :mod:`fsikit.accessor` registered, so
``ds.fsikit`` gives particles without NaN slots, probe series, the surge front, figures
and VTK export.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:   # the heavy modules load on first use, so `import fsikit` stays light
    import xarray as xr

    from fsikit.scene import Scene

__all__ = ["load_scene", "run", "open_run", "validate"]

Overrides = Mapping[str, Any] | Iterable[str] | None


def load_scene(name_or_path: str | Path, set: Overrides = None) -> "Scene":  # noqa: A002
    """A validated scene from a bundled scene's name, a TOML file or a run file.

    Parameters
    ----------
    name_or_path:
        A bundled scene's name (``"dam-break"``; ``fsikit run --help`` lists them), the
        path of a scene file (``.toml``), or a run file (``.nc``) whose scene is reused.
    set:
        Overrides of scene keys by dotted path, as ``fsikit run --set`` takes them: a
        mapping of Python values (``{"fluid.spacing": 0.01, "geometry.0.upper": [0.4,
        0.6]}``) or an iterable of ``"KEY=VALUE"`` strings whose VALUE is TOML.

    Raises
    ------
    InputError
        The file, the key and the reason, when the scene or an override is wrong.
    """
    from fsikit.scene import load_scene as load_scene_file
    from fsikit.scene import scene_from_toml_text

    overrides = _override_texts(set)
    path = Path(name_or_path)
    if path.suffix == ".nc" and path.is_file():
        from fsikit.io.reader import read_restart_point

        return scene_from_toml_text(read_restart_point(path).scene_toml, source=str(path),
                                    overrides=overrides)
    return load_scene_file(name_or_path, overrides)


def run(scene: "Scene | str | Path", out: str | Path | None = None, *,
        progress: bool = True, restart: str | Path | None = None,
        plugins: Sequence[Any] = ()) -> "xr.Dataset":
    """Run a scene to its end time and return the run as an xarray Dataset.

    Parameters
    ----------
    scene:
        A :class:`~fsikit.scene.Scene` from :func:`load_scene`, or anything
        :func:`load_scene` takes (a bundled scene's name, a path).
    out:
        The netCDF run file to write (DESIGN.md section 5); the Dataset returned reads
        it lazily. With ``None`` the run is written to a temporary file, loaded into
        memory and the file removed, so the data stays readable with nothing left on disk.
    progress:
        Show a progress bar over simulated time (on a terminal only).
    restart:
        A run file to continue from its last frame; with ``out`` equal to it (or
        ``None``) the new frames are appended to that file.
    plugins:
        Extra plugins for this run, next to the installed ones: objects or modules with
        an ``fsikit_register_components`` hook (as an entry point would name), so a
        plugin written in a notebook or a script runs without being installed.

    Raises
    ------
    InputError
        A wrong scene key or output path (one line naming the file, key and reason).
    Diverged
        A guard stopped the run; its ``str`` is the diagnosis (time, step, check and
        particles). The frames written so far stay in ``out``; for a run without
        ``out`` they are in the exception's ``run`` attribute (an in-memory Dataset).
    """
    from fsikit.errors import Diverged
    from fsikit.io.reader import read_restart_point
    from fsikit.plugins import make_plugin_manager
    from fsikit.scheduler import run_scene

    if not _is_scene(scene):
        scene = load_scene(scene)
    point = read_restart_point(restart) if restart is not None else None
    if out is None and restart is not None:
        out = restart
    keep = out is not None
    folder = None if keep else Path(tempfile.mkdtemp(prefix="fsikit-run-"))
    path = Path(out) if keep else folder / f"{scene.name}.nc"
    try:
        try:
            pm, registry = make_plugin_manager(list(plugins))
            run_scene(scene, out=path, restart=point, restart_file=restart,
                      quiet=not progress, pm=pm, registry=registry)
        except Diverged as err:
            if not keep and path.is_file():
                err.run = _in_memory(path)
            raise
        return open_run(path) if keep else _in_memory(path)
    finally:
        if folder is not None:
            shutil.rmtree(folder, ignore_errors=True)


def open_run(path: str | Path) -> "xr.Dataset":
    """A run file as an xarray Dataset (lazily read) with the ``ds.fsikit`` accessor.

    ``fluid_kind`` stays an integer (its CF flags name the kinds). A file that a run is
    still writing can be opened: HDF5 file locking is off unless the environment sets
    ``HDF5_USE_FILE_LOCKING``.

    Raises
    ------
    InputError
        The file is missing, is not netCDF, or is not an fsikit run with a frame.
    """
    import fsikit.accessor  # noqa: F401  (registers ds.fsikit)
    from fsikit.viz.frames import open_run_file

    return open_run_file(path)


def validate(cases: Sequence[str] | None = None, *, quick: bool = True,
             out: str | Path | None = None, case_dirs: Sequence[str | Path] | None = None,
             docs: str | Path | None = None,
             progress: Callable[[str], None] | None = None,
             jobs: int = 1) -> "xr.Dataset":
    """Run validation cases and return the summary (``summary.nc``) as a Dataset.

    Parameters
    ----------
    cases:
        Case names (``fsikit validate --list`` lists them); ``None`` runs every case.
    quick:
        Cheap settings: every case in seconds to a minute.
    out:
        The output folder: one netCDF per case, ``summary.nc``, ``report.md`` and
        ``report.html`` with their figures. ``None``: a temporary folder, removed after
        the summary is read into memory.
    case_dirs:
        Folders of case files to read instead of the repository's ``validation/``.
    docs:
        Also write the report as a documentation page (such as ``docs/validation.md``).
    progress:
        Called with one line of text per case as it starts and ends (``print`` works).
    jobs:
        Cases run at a time, each in its own process (1: one after the other, in this
        process). The results do not depend on it.

    Returns
    -------
    xarray.Dataset
        Dimension ``case`` (the names), ``value``, ``tolerance``, ``passed`` (0/1),
        ``metric``, ``units``, ``wall_seconds`` [s], ``error``, and every check on the
        ``check`` dimension (DESIGN.md section 6). ``attrs["passed"]`` is 1 when every
        case passed.

    Raises
    ------
    InputError
        An unknown case name (with the known ones) or a bad case file.
    """
    from fsikit.plugins import make_plugin_manager
    from fsikit.validation.discovery import discover_cases, select_cases
    from fsikit.validation.report import write_docs, write_report
    from fsikit.validation.runner import run_suite

    pm, registry = make_plugin_manager()
    dirs = [Path(d) for d in case_dirs] if case_dirs else None
    selected = select_cases(discover_cases(pm, dirs), list(cases or []))
    folder = None if out is not None else Path(tempfile.mkdtemp(prefix="fsikit-validate-"))
    try:
        suite = run_suite(selected, out=Path(out) if out is not None else folder,
                          quick=quick, pm=pm, registry=registry,
                          progress=progress or (lambda line: None), jobs=jobs)
        write_report(suite)
        if docs is not None:
            write_docs(suite, Path(docs))
        return _in_memory(suite.summary_path, accessor=False)
    finally:
        if folder is not None:
            shutil.rmtree(folder, ignore_errors=True)


def _override_texts(overrides: Overrides) -> list[str]:
    """``set=`` as ``KEY=VALUE`` texts (VALUE in TOML) for :func:`fsikit.scene.load_scene`."""
    if overrides is None:
        return []
    if isinstance(overrides, str):
        return [overrides]
    if isinstance(overrides, Mapping):
        from fsikit.params import toml_value

        return [f"{key}={toml_value(value)}" for key, value in overrides.items()]
    return list(overrides)


def _is_scene(value: Any) -> bool:
    from fsikit.scene import Scene

    return isinstance(value, Scene)


def _in_memory(path: Path, *, accessor: bool = True) -> "xr.Dataset":
    """The netCDF file at ``path`` loaded into memory (the file can then be removed)."""
    if accessor:
        ds = open_run(path)
    else:
        import xarray as xr

        ds = xr.open_dataset(path, engine="netcdf4")
    with ds:
        ds.load()
    ds.encoding.pop("source", None)      # the file is about to be removed
    return ds
