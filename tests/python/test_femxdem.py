"""The Python module against the executable: the same commands give the same bits, views are
views, errors are exceptions with the command's message (docs/python.md).

Run by CTest: FEMXDEM_EXE names the executable, PYTHONPATH holds the module's folder.
"""
import os
import subprocess

import numpy as np
import pytest

import femxdem

EXE = os.environ["FEMXDEM_EXE"]
HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLES = os.path.join(HERE, "..", "..", "examples")

femxdem.initialize(threads=1)  # the executable's runs below are on one thread too


def cli(*args):
    subprocess.run([EXE, *map(str, args), "--threads", "1"], check=True, stdout=subprocess.DEVNULL)


def same_state(a, b):
    """Every array and matrix of two REV states, bit for bit."""
    assert a.particles == b.particles
    for name in ("radii", "x", "y", "stress", "F", "H"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    for name in ("i", "j", "fn", "ft", "cohesive"):
        assert np.array_equal(a.contacts[name], b.contacts[name]), name
    assert a.params == b.params


@pytest.fixture(scope="module")
def rev30(tmp_path_factory):
    return femxdem.Rev.prepare(particles=30, seed=2, quiet=True)


def test_prepare_is_rev_prepare(rev30, tmp_path):
    cli("rev", "prepare", "--particles", 30, "--seed", 2, "--out", tmp_path / "r.h5")
    same_state(rev30, femxdem.Rev.load(str(tmp_path / "r.h5")))
    assert rev30.prepared and rev30.seed == 2
    assert rev30.params["mu"] == 0.5 and rev30.params["kappa"] == 1000
    # Table 1 through keywords, as the command's options
    soft = femxdem.Rev.prepare(particles=30, seed=2, kappa=500, mu=0.3, quiet=True)
    assert soft.params["kappa"] == 500 and soft.params["mu"] == 0.3


def test_views_and_their_lifetime(rev30):
    rev = rev30.copy()
    r = rev.radii
    assert r.base is not None and not r.flags.writeable  # a view, read-only
    assert r.shape == (30,) and rev.positions.shape == (30, 2)
    before = rev.stress.copy()
    view = rev.stress
    rev.deform([[0, 0], [0, -1e-3]])
    assert np.array_equal(view, before)  # a view taken before shows the state it was taken of
    assert rev.stress[1, 1] > before[1, 1]  # compression positive: sigma_yy grew
    assert rev.F[1, 1] == pytest.approx(0.999, abs=1e-15)
    with pytest.raises(ValueError):
        r[0] = 1.0


def test_deform_is_rev_deform(rev30, tmp_path):
    rev30.save(str(tmp_path / "r.h5"))
    cli("rev", "deform", "--rev", tmp_path / "r.h5", "--grad", "0,0,0,-0.001",
        "--out", tmp_path / "d.h5")
    same_state(rev30.copy().deform([[0, 0], [0, -0.001]]), femxdem.Rev.load(str(tmp_path / "d.h5")))


def test_tangent_is_rev_tangent(rev30, tmp_path):
    rev30.save(str(tmp_path / "r.h5"))
    cli("rev", "tangent", "--rev", tmp_path / "r.h5", "--method", "frozen", "--csv", tmp_path / "t.csv")
    table = femxdem.read_curve(str(tmp_path / "t.csv"))
    T = rev30.tangent("frozen")
    assert T.shape == (4, 4)
    assert np.array_equal(T[0], [table[c][0] for c in ("d_hxx", "d_hxy", "d_hyx", "d_hyy")])
    assert T[0, 0] < 0 and T[3, 3] < 0  # d sigma / d h: compression positive, h stretches


def test_dem_biaxial_is_dem_biaxial(rev30, tmp_path):
    rev30.save(str(tmp_path / "r.h5"))
    cli("dem", "biaxial", "--rev", tmp_path / "r.h5", "--mode", "compression", "--strain", 0.002,
        "--csv", tmp_path / "c.csv", "--out", tmp_path / "f.h5")
    curve, final = femxdem.dem_biaxial(rev30, "compression", 0.002, quiet=True)
    ref = femxdem.read_curve(str(tmp_path / "c.csv"))
    assert list(curve) == list(ref)
    for k in ref:
        assert np.array_equal(curve[k], ref[k]), k
    same_state(final, femxdem.Rev.load(str(tmp_path / "f.h5")))


def test_batch_along_paths(rev30):
    # Two copies along different paths, one advance each step: each REV's bits are those of
    # the same increments imposed on it alone (Rev.deform, a batch of one).
    batch = femxdem.RevBatch([rev30, rev30.copy()])
    assert len(batch) == 2
    batch.commit()
    h = np.array([[[0, 0], [0, -1e-3]], [[1e-3, 0], [0, 0]]])
    report = batch.deform(h)
    assert report["rev_steps"] > 0
    alone = rev30.copy().deform(h[1])
    assert np.array_equal(batch.stress[1], alone.stress)
    assert np.array_equal(batch.F[1], alone.F)
    same_state(batch.rev(1), alone)
    batch.restore()  # back to the commit: F = I again
    assert np.array_equal(batch.F, np.tile(np.eye(2), (2, 1, 1)))
    with pytest.raises(ValueError, match=r"shape \(2, 2, 2\)"):
        batch.deform(np.zeros((3, 2, 2)))


def test_batch_follows_paths_in_one_call(rev30):
    # follow(h) is deform + commit per increment: the same bits as those calls one by one.
    path = 5e-4 * np.array([[[[0, 0], [0, -1]], [[1, 0], [0, 0]]]] * 2)  # (2 steps, 2 REVs, 2, 2)
    one = femxdem.RevBatch([rev30, rev30.copy()])
    history = one.follow(path)
    assert history.shape == (2, 2, 2, 2)
    other = femxdem.RevBatch([rev30, rev30.copy()])
    for step in path:
        other.deform(step)
        other.commit()
    assert np.array_equal(history[-1], other.stress)
    assert history[1, 0, 1, 1] > history[0, 0, 1, 1]  # REV 0 shortened twice: sigma_yy grows
    with pytest.raises(ValueError, match="follow"):
        one.follow(np.zeros((2, 3)))


def test_errors_carry_the_commands_messages(rev30, tmp_path):
    with pytest.raises(femxdem.Error, match="at least 16"):
        femxdem.Rev.prepare(particles=5, quiet=True)
    with pytest.raises(femxdem.Error, match=r"no option inertal \(--inertal\)"):
        femxdem.dem_biaxial(rev30, "compression", 0.01, inertal=1e-4, quiet=True)
    with pytest.raises(femxdem.Error, match="must be compression or extension"):
        femxdem.dem_biaxial(rev30, "sideways", 0.01, quiet=True)
    with pytest.raises(femxdem.Error, match="does not exist"):
        femxdem.Rev.load(str(tmp_path / "missing.h5"))
    with pytest.raises(femxdem.Error, match=r"femxdem.initialize\(threads=N\)"):
        femxdem.dem_biaxial(rev30, "compression", 0.01, threads=2)
    with pytest.raises(femxdem.Error, match="already running with 1 threads"):
        femxdem.initialize(threads=2)
    with pytest.raises(femxdem.Error, match="--grad: an increment of 0.5"):
        rev30.copy().deform([[0, 0], [0, -0.5]], max_steps=1000)


def test_fem_runs_are_the_commands(tmp_path):
    run = femxdem.fem_biaxial(str(tmp_path / "py"), mesh="1x2", material="neo-hookean", E=1000,
                              nu=0.3, strain=0.01, steps=4, quiet=True)
    cli("fem", "biaxial", "--mesh", "1x2", "--material", "neo-hookean", "--E", 1000, "--nu", 0.3,
        "--strain", 0.01, "--steps", 4, "--out", tmp_path / "cli")
    ref = femxdem.read_curve(str(tmp_path / "cli" / "curve.csv"))
    assert len(run.curve["eps1"]) == len(ref["eps1"]) and run.curve["eps1"][-1] == 0.01
    for k in ref:
        assert np.array_equal(run.curve[k], ref[k]), k
    solved = femxdem.fem_solve(os.path.join(EXAMPLES, "footing_elastic.toml"), str(tmp_path / "f"),
                               quiet=True)
    assert (tmp_path / "f" / "results.h5").exists() and len(solved.curve["step"]) >= 2
    # resume=True is --resume DIR: a finished run has nothing to go on with
    with pytest.raises(femxdem.Error, match="finished"):
        femxdem.fem_biaxial(str(tmp_path / "py"), resume=True, quiet=True)
    with pytest.raises(femxdem.Error, match="problem file"):
        femxdem.fem_solve(str(tmp_path / "none.toml"), str(tmp_path / "g"), quiet=True)
