"""femxdem from Python: REVs, pure-DEM tests and FEM x DEM runs (docs/python.md).

Every function runs the same code as the `femxdem` command of the same name, in this
process: the keyword arguments are that command's options with ``_`` for ``-``
(``tol_unbalanced=1e-5`` is ``--tol-unbalanced 1e-5``; ``True`` gives a flag; a list
becomes ``a,b,c``), with its defaults, its checks and its messages. A failed call raises
``femxdem.Error`` (a ``RuntimeError``) carrying the command's message.

    import femxdem
    rev = femxdem.Rev.prepare(particles=100, seed=1)          # femxdem rev prepare
    rev.deform([[0, 0], [0, -1e-3]])                          # femxdem rev deform
    rev.stress, rev.radii, rev.contacts["fn"]                 # numpy arrays
    curve, final = femxdem.dem_biaxial(rev, "compression", 0.05)   # femxdem dem biaxial
    run = femxdem.fem_solve("examples/footing.toml", "out/footing")  # femxdem fem solve

The engine starts with the first call that needs it, on OMP_NUM_THREADS (or every core)
threads; ``femxdem.initialize(threads=N)`` before that call sets N.
"""

import csv as _csv
import os as _os
import shutil as _shutil
import tempfile as _tempfile

import numpy as _np

import re as _re

from ._femxdem import (Error, Rev, RevBatch, build_description, initialize, mohr_coulomb_fit,
                       threads)
from ._femxdem import run_command as _run_command

__all__ = ["Error", "Rev", "RevBatch", "initialize", "threads", "dem_biaxial", "mohr_coulomb",
           "mohr_coulomb_fit",
           "fem_solve", "fem_biaxial", "read_curve", "run_command", "__version__"]

__version__ = build_description().split()[1] if build_description().startswith("femxdem ") \
    else build_description()


def run_command(args, quiet=False):
    """`femxdem ARGS...` in this process (args: a list of strings, without "femxdem").

    Raises femxdem.Error with the command's message; an option the command does not have
    is named as the keyword argument it came from.
    """
    try:
        _run_command([str(a) for a in args], quiet)
    except Error as e:
        msg = str(e)
        if msg.startswith("The following arguments were not expected"):
            words = [w for w in args if not str(w).startswith("-")][:2]
            unknown = _re.findall(r"--([A-Za-z0-9-]+)", msg.splitlines()[0])
            names = ", ".join(f"{u.replace('-', '_')} (--{u})" for u in unknown) or msg
            raise Error(f"femxdem {' '.join(words)} has no option {names}; "
                        f"its options: femxdem {' '.join(words)} --help") from None
        raise


def _options(kwargs, taken=()):
    """Keyword arguments as command-line options, in the order given."""
    args = []
    for key, value in kwargs.items():
        if key == "threads":
            raise Error("threads: the engine's thread count is set once, with "
                        "femxdem.initialize(threads=N) before the first call")
        if key in taken:
            raise Error(f"{key}: this function sets it itself; leave it out")
        name = "--" + key.replace("_", "-")
        if value is True:
            args.append(name)
        elif value is False or value is None:
            continue
        elif isinstance(value, (list, tuple, _np.ndarray)):
            args += [name, ",".join(_number(v) for v in _np.ravel(value))]
        else:
            args += [name, _number(value)]
    return args


def _number(v):
    if isinstance(v, (bool, _np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, _np.integer)):
        return str(int(v))
    if isinstance(v, (float, _np.floating)):
        return repr(float(v))
    return str(v)


def _grad(grad, what):
    g = _np.asarray(grad, dtype=float).ravel()
    if g.size != 4:
        raise ValueError(f"{what}: a 2 x 2 matrix [[xx, xy], [yx, yy]] or 4 numbers")
    return g


class _Scratch:
    """A temporary folder for the files a command reads and writes, removed afterwards."""

    def __enter__(self):
        self.path = _tempfile.mkdtemp(prefix="femxdem-")
        return self

    def __call__(self, name):
        return _os.path.join(self.path, name)

    def __exit__(self, *exc):
        _shutil.rmtree(self.path, ignore_errors=True)


def read_curve(path):
    """A CSV curve (curve.csv of a run, the CSV of dem biaxial) as {column: numpy array}."""
    with open(path, newline="") as f:
        rows = list(_csv.reader(f))
    if not rows:
        raise Error(f"{path} is empty")
    header, body = rows[0], [r for r in rows[1:] if r]
    columns = {}
    for k, name in enumerate(header):
        values = [r[k] for r in body]
        try:
            columns[name] = _np.array(values, dtype=float)
        except ValueError:
            columns[name] = _np.array(values)
    return columns


def _prepare(particles=400, seed=1, quiet=False, **options):
    """A REV prepared isotropically at sigma0 (paper §3, Fig. 5): `femxdem rev prepare`.

    options: Table 1 (kappa, mu, pstar, radius_ratio, sigma0 is 1) and the DEM controls
    (inertial, tol_unbalanced, ...), or from_csv + cell for a given packing.
    """
    with _Scratch() as tmp:
        run_command(["rev", "prepare", "--particles", _number(particles), "--seed", _number(seed)]
                    + _options(options, ("out",)) + ["--out", tmp("rev.h5")], quiet)
        return Rev.load(tmp("rev.h5"))


def _deform(self, grad, quiet=True, **options):
    """Impose the increment grad of F (2 x 2) and relax to equilibrium: `femxdem rev deform`.

    The REV becomes the deformed state; options are the DEM controls (inertial, ...).
    """
    g = _grad(grad, "grad")
    with _Scratch() as tmp:
        self.save(tmp("in.h5"))
        run_command(["rev", "deform", "--rev", tmp("in.h5"), "--grad", ",".join(map(_number, g))]
                    + _options(options, ("rev", "out")) + ["--out", tmp("out.h5")], quiet)
        _replace(self, Rev.load(tmp("out.h5")))
    return self


def _tangent(self, method="frozen", grad=None, quiet=True, **options):
    """The 4 x 4 tangent d sigma / d h / sigma0 of this state: `femxdem rev tangent`.

    Rows sigma_a, columns h_b, order xx, xy, yx, yy, compression positive. method:
    'frozen' (the contact network frozen), 'initial', or 'numerical' (finite differences
    of the DEM, options eps and central).
    """
    with _Scratch() as tmp:
        self.save(tmp("rev.h5"))
        args = ["rev", "tangent", "--rev", tmp("rev.h5"), "--method", method]
        if grad is not None:
            args += ["--grad", ",".join(map(_number, _grad(grad, "grad")))]
        run_command(args + _options(options, ("rev", "csv")) + ["--csv", tmp("t.csv")], quiet)
        table = read_curve(tmp("t.csv"))
    return _np.column_stack([table[c] for c in ("d_hxx", "d_hxy", "d_hyx", "d_hyy")])


def _replace(rev, other):
    rev._assign(other)


Rev.prepare = staticmethod(_prepare)
Rev.deform = _deform
Rev.tangent = _tangent


def _follow(self, h):
    """Drive every REV along its path of increments of F in one call: h has the shape
    (steps, n, 2, 2) (one path per REV) or (steps, 2, 2) (the same path for all). Each
    increment is imposed on all REVs, advanced to equilibrium and committed. Returns the
    stresses after each increment, shape (steps, n, 2, 2), compression positive."""
    h = _np.asarray(h, dtype=float)
    if h.ndim not in (3, 4) or h.shape[-2:] != (2, 2):
        raise ValueError(f"RevBatch.follow: h of shape (steps, {len(self)}, 2, 2) or "
                         f"(steps, 2, 2), not {h.shape}")
    out = _np.empty((h.shape[0], len(self), 2, 2))
    for k, step in enumerate(h):
        self.deform(step)
        self.commit()
        out[k] = self.stress
    return out


RevBatch.follow = _follow


def dem_biaxial(rev, mode="compression", strain=0.05, quiet=False, **options):
    """The pure-DEM biaxial test of one REV (paper Fig. 3a): `femxdem dem biaxial`.

    Returns (curve, final): the curve as {column: numpy array} (eps1, q_over_sigma0, eps_v,
    ...) and the REV at its last point. options: point_every, free_shear, inertial, ...
    """
    with _Scratch() as tmp:
        rev.save(tmp("rev.h5"))
        run_command(["dem", "biaxial", "--rev", tmp("rev.h5"), "--mode", mode,
                     "--strain", _number(strain)]
                    + _options(options, ("rev", "csv", "out"))
                    + ["--csv", tmp("curve.csv"), "--out", tmp("final.h5")], quiet)
        return read_curve(tmp("curve.csv")), Rev.load(tmp("final.h5"))


def _write_curve(path, curve):
    names = list(curve)
    with open(path, "w", newline="") as f:
        w = _csv.writer(f)
        w.writerow(names)
        for row in zip(*(curve[n] for n in names)):
            w.writerow([repr(float(v)) for v in row])


def mohr_coulomb(compression, extension, large_strain=0.04, png=None, quiet=True):
    """Mohr-Coulomb lines through the peak and large-strain circles (paper Fig. 4):
    `femxdem dem mohr-coulomb`, from two curves of dem_biaxial (or their CSV paths).

    Returns {'peak': {...}, 'large': {...}}, each with phi_deg, c_over_sigma0 and its two
    circles as (sigma1, sigma3) / sigma0; png: also draw the figure there.
    """
    with _Scratch() as tmp:
        paths = []
        for name, c in (("compression", compression), ("extension", extension)):
            if isinstance(c, (str, _os.PathLike)):
                paths.append(_os.fspath(c))
            else:
                paths.append(tmp(name + ".csv"))
                _write_curve(paths[-1], c)
        args = ["dem", "mohr-coulomb", "--compression", paths[0], "--extension", paths[1],
                "--large-strain", _number(large_strain), "--circles", tmp("circles.csv")]
        if png is not None:
            args += ["--png", _os.fspath(png)]
        run_command(args, quiet)
        with open(tmp("circles.csv"), newline="") as f:
            rows = list(_csv.DictReader(f))
    out = {}
    for r in rows:
        state = out.setdefault(r["state"], {"phi_deg": float(r["phi_deg"]),
                                            "c_over_sigma0": float(r["c_over_sigma0"]),
                                            "circles": []})
        state["circles"].append((float(r["sigma1_over_sigma0"]), float(r["sigma3_over_sigma0"])))
    return out


class Run:
    """The results of a FEM x DEM run in its folder: curve (curve.csv), newton (newton.csv)
    as {column: numpy array}, and out, the folder (results.h5, groups.csv, ...)."""

    def __init__(self, out):
        self.out = _os.fspath(out)
        self.curve = read_curve(_os.path.join(self.out, "curve.csv"))
        newton = _os.path.join(self.out, "newton.csv")
        self.newton = read_curve(newton) if _os.path.exists(newton) else None

    def __repr__(self):
        n = len(next(iter(self.curve.values()))) if self.curve else 0
        return f"<femxdem.Run {self.out}: {n} curve points>"


def fem_solve(problem, out, quiet=False, resume=False, **options):
    """A boundary-value problem from its file (docs/problems.md): `femxdem fem solve`.

    options: fem biaxial's run options (rev, tangent, newton_tol, checkpoint_every,
    save_revs=[0, 28], ...). resume=True: go on with the killed run in out from its last
    checkpoint (`fem solve --resume out`; problem may be None). Returns a Run.
    """
    if resume:
        args = ["fem", "solve", "--resume", _os.fspath(out)]
    else:
        args = ["fem", "solve", _os.fspath(problem), "--out", _os.fspath(out)]
    run_command(args + _options(options, ("out",)), quiet)
    return Run(out)


def fem_biaxial(out, quiet=False, resume=False, **options):
    """The biaxial test of the paper's Fig. 6 on a mesh: `femxdem fem biaxial`.

    options: mesh="8x16" or msh=path, rev=path, strain, steps, ... resume=True: go on with
    the killed run in out from its last checkpoint (`fem biaxial --resume out`). Returns a Run.
    """
    args = ["fem", "biaxial", "--resume" if resume else "--out", _os.fspath(out)]
    run_command(args + _options(options, ("out",)), quiet)
    return Run(out)
