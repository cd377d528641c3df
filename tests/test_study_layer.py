"""The study layer (mjxgait/study/): arms into result folders, fused and resumable; budgets; claims and
verdicts; checkpoints that resume only their own run; the `mjxgait study` command. Fast except the
subprocess kill test (slow)."""

import dataclasses
import os
import pathlib
import signal
import subprocess
import sys
import time

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg
from mjxgait import cli, experiments, results
from mjxgait.checkpoint import CheckpointError, TimeBudgetReached
from mjxgait.config import ConfigError, param
from mjxgait.study import Arm, Claim, arms as arms_, judge, markdown, stats

ROOT = pathlib.Path(__file__).resolve().parent.parent


@dataclasses.dataclass(frozen=True)
class SphereConfig:
    iterations: int = param(6, ge=1)
    dim: int = param(3, ge=1)

    def check(self):
        pass


def _sphere(config):
    problem = mg.benchmarks.sphere(config.dim)
    return experiments.Experiment("sphere-study", config, problem, mg.optim.PSO(swarm_size=4), config.iterations)


SPHERE = experiments.Entry("sphere-study", SphereConfig, _sphere, "a sphere for the study-layer tests")
W = {"lo": [0.3], "hi": [0.9]}


def _arms(seeds=3):
    return [Arm(n, SPHERE, {"iterations": 6}, {"inertia_w": w}, seeds, 5) for n, w in W.items()] + [
        Arm("long", SPHERE, {"iterations": 8}, {}, seeds, 5)]


@pytest.fixture(scope="module")
def study_folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("study") / "s"
    return out, arms_.run(_arms(), out, checkpoint_every=2, progress=False, log=lambda s: None)


def test_arms_that_differ_in_optimizer_params_are_one_compiled_call(study_folder):
    out, r = study_folder
    assert [[a.name for a in g] for g in arms_.fuse(_arms())] == [["lo", "hi"], ["long"]]
    assert r.complete and r.ran == ("lo", "hi", "long")
    runs = arms_.load(out)
    assert list(runs) == ["lo", "hi", "long"] and runs["long"].iterations == 8
    assert not np.array_equal(runs["lo"].history["best"], runs["hi"].history["best"])  # other inertia
    # the same keys: seed i of both arms starts from the same swarm
    np.testing.assert_array_equal(runs["lo"].history["iteration_best"][:, 0], runs["hi"].history["iteration_best"][:, 0])
    # each arm equals its own run
    exp = arms_.Arm("x", SPHERE, {"iterations": 6}).experiment()
    own = mg.run_seeds(exp.problem, exp.optimizer, seeds=3, iterations=6, key=jax.random.PRNGKey(5),
                       params=exp.optimizer.default_params.replace(inertia_w=jnp.asarray(W["hi"], jnp.float32)))
    np.testing.assert_allclose(runs["hi"].best_f, np.asarray(own.best_f), rtol=1e-6)
    from mjxgait import runs as app

    assert "sphere-study (3 seeds x 6 iterations)" in app.report(out / "hi")


def test_a_study_cut_by_its_time_budget_goes_on_with_the_same_numbers(tmp_path, study_folder):
    out, _ = study_folder
    cut = tmp_path / "cut"
    r = arms_.run(_arms(), cut, time_budget_s=1e-9, checkpoint_every=2, progress=False, log=lambda s: None)
    assert not r.complete and r.left == ("lo", "hi", "long") and list(cut.glob(".checkpoint-*.npz"))
    r = arms_.run(_arms(), cut, checkpoint_every=2, progress=False, log=lambda s: None)
    assert r.complete and not list(cut.glob(".checkpoint-*.npz"))
    again = arms_.run(_arms(), cut, progress=False, log=lambda s: None)
    assert again.skipped == ("lo", "hi", "long") and again.ran == ()
    for name in ("lo", "hi", "long"):
        a, b = results.load_history(out / name), results.load_history(cut / name)
        for k in a:
            np.testing.assert_array_equal(a[k], b[k], err_msg=f"{name}: {k}")


def test_a_study_folder_holds_one_study(tmp_path, study_folder):
    out, _ = study_folder
    with pytest.raises(ConfigError, match="already holds a study"):
        arms_.run(_arms(), out, resume=False, log=lambda s: None)
    with pytest.raises(ConfigError, match="other arms"):
        arms_.run(_arms(seeds=4), out, log=lambda s: None)
    with pytest.raises(ConfigError, match="arm names repeat"):
        arms_.run(_arms() + _arms()[:1], tmp_path / "x", log=lambda s: None)
    with pytest.raises(ConfigError, match="arm name"):
        Arm("a/b", SPHERE)
    with pytest.raises(ConfigError, match="no param 'nope'"):
        Arm("a", SPHERE, params={"nope": 1.0}).optimizer_params(mg.optim.PSO(swarm_size=4))


# --- checkpoints resume only their own run ------------------------------------------------------
def _scaled(scale):
    def evaluate(key, x):
        return -scale * jnp.sum(x**2, axis=-1)

    return mg.Problem(mg.ParamSpace(["a", "b"], [-1.0, -1.0], [1.0, 1.0]), evaluate, name="scaled")


CALLS = []


def _table_step(inputs, *, n, scale=1.0):
    """A study step: no optimizer run, a table of ``n`` numbers."""
    CALLS.append("table")
    return {"table": scale * np.arange(n, dtype=np.float32), "n": n, "label": "t"}


def _sum_step(inputs, *, offset):
    CALLS.append("sum")
    return {"sum/total": float(inputs["table"]["table"].sum()) + offset}


def test_steps_store_their_arrays_in_order_read_earlier_steps_and_are_not_redone(tmp_path):
    steps = [arms_.Step("table", _table_step, {"n": 4}, walks=4),
             Arm("long", SPHERE, {"iterations": 8}, {}, 3, 5),  # the shape of the fixture's "long": no new program
             arms_.Step("sum", _sum_step, {"offset": 1.0}, ("table",))]
    CALLS.clear()
    r = arms_.run(steps, tmp_path / "s", progress=False, log=lambda s: None)
    assert r.complete and r.ran == ("table", "long", "sum") and CALLS == ["table", "sum"]
    back = arms_.load(tmp_path / "s")
    assert list(back) == ["table", "long", "sum"] and isinstance(back["table"], arms_.StepRun)
    assert list(back["table"].arrays) == ["table", "n", "label"] and str(back["table"].arrays["label"]) == "t"
    np.testing.assert_array_equal(back["table"].arrays["table"], [0, 1, 2, 3])
    assert float(back["sum"].arrays["sum/total"]) == 7.0 and back["long"].seeds == 3
    assert back["sum"].spec["step"].endswith("test_study_layer._sum_step") and back["sum"].summary["wall_s"] >= 0
    CALLS.clear()
    again = arms_.run(steps, tmp_path / "s", progress=False, log=lambda s: None)
    assert again.ran == () and again.skipped == ("table", "long", "sum") and CALLS == []
    other = [dataclasses.replace(steps[0], params={"n": 5})] + steps[1:]
    with pytest.raises(ConfigError, match="other arms.*table"):
        arms_.run(other, tmp_path / "s", progress=False, log=lambda s: None)
    with pytest.raises(ConfigError, match="not an earlier step"):
        arms_.run(steps[::-1], tmp_path / "t", progress=False, log=lambda s: None)
    with pytest.raises(ConfigError, match="module-level"):
        arms_.Step("x", lambda inputs: {})
    study = mg.study.Study("toy", {"paper": None}, lambda b: steps)
    assert study.walks("paper") == 4 + 3 * 8 * 4  # the step's own count, then seeds x iterations x particles


def _evolve_step(inputs, *, seeds, key, checkpoint=None, checkpoint_every=None, deadline=None):
    """A checkpointed step: the fixture's "long" arm run inside a step."""
    r = experiments.build(SPHERE, iterations=8).run(seeds, key=jax.random.PRNGKey(key), checkpoint=checkpoint,
                                                    checkpoint_every=checkpoint_every, deadline=deadline)
    return {"best": np.asarray(r.history.best)}


def test_a_checkpointed_step_cut_by_the_time_budget_goes_on_with_the_same_numbers(tmp_path, study_folder):
    out, _ = study_folder
    step = [arms_.Step("evolve", _evolve_step, {"seeds": 3, "key": 5}, checkpointed=True)]
    r = arms_.run(step, tmp_path / "s", time_budget_s=1e-9, checkpoint_every=2, progress=False, log=lambda s: None)
    assert not r.complete and r.left == ("evolve",) and not results.is_complete(tmp_path / "s" / "evolve")
    assert len(list((tmp_path / "s").glob(".checkpoint-step-evolve-*.npz"))) == 1
    r = arms_.run(step, tmp_path / "s", checkpoint_every=2, progress=False, log=lambda s: None)
    assert r.complete and r.ran == ("evolve",) and not list((tmp_path / "s").glob(".checkpoint-*"))
    np.testing.assert_array_equal(arms_.load(tmp_path / "s")["evolve"].arrays["best"],
                                  results.load_history(out / "long")["best"])


def test_another_closure_of_the_same_factory_is_refused(tmp_path):
    ck = tmp_path / "run.npz"
    opt = mg.optim.PSO(swarm_size=4)
    mg.run(_scaled(1.0), opt, key=jax.random.PRNGKey(0), iterations=4, checkpoint=ck, checkpoint_every=2)
    with pytest.raises(CheckpointError, match="belongs to another run"):  # same name, other closure value
        mg.run(_scaled(2.0), opt, key=jax.random.PRNGKey(0), iterations=4, checkpoint=ck, checkpoint_every=2)
    mg.run(_scaled(1.0), opt, key=jax.random.PRNGKey(0), iterations=4, checkpoint=ck, checkpoint_every=2)


def test_a_damaged_or_out_of_range_checkpoint_is_refused(tmp_path):
    ck = tmp_path / "run.npz"
    opt, problem = mg.optim.PSO(swarm_size=4), _scaled(1.0)
    with pytest.raises(TimeBudgetReached):
        mg.run_seeds(problem, opt, seeds=2, iterations=6, checkpoint=ck, checkpoint_every=2, deadline=0.0)
    with np.load(ck) as z:
        arrays = {k: z[k] for k in z.files}
    for name, change in (("content digest", {"c0": arrays["c0"] + 1}), ("outside 1", {"done": np.asarray(9)})):
        with open(ck, "wb") as f:
            np.savez(f, **{**arrays, **change})
        with pytest.raises(CheckpointError, match=name):
            mg.run_seeds(problem, opt, seeds=2, iterations=6, checkpoint=ck, checkpoint_every=2)


# --- claims ---------------------------------------------------------------------------------------
def test_judge_gives_the_four_verdicts_by_the_rules():
    rng = np.random.default_rng(0)
    c = Claim("1", "x beats y", "x - y", "wilcoxon", "greater", effect=0.5)
    y = rng.normal(0, 1, 30)
    assert judge(c, y + 1.0 + rng.normal(0, 0.2, 30), y).verdict == "holds"
    assert judge(c, y - 1.0 + rng.normal(0, 0.2, 30), y).verdict == "fails"
    v = judge(c, y + rng.normal(0, 1, 30), y)
    assert v.verdict in ("inconclusive", "holds", "fails")
    tiny = judge(c, [1.0, 2.0], [0.5, 2.5])
    assert tiny.verdict == "inconclusive" and tiny.n == 2
    assert judge(dataclasses.replace(c, requires=("x0_walks",)), y + 1, y, checks={"x0_walks": False}).verdict == \
        "not testable"
    assert "not run" in judge(dataclasses.replace(c, requires=("x0_walks",)), y + 1, y).why
    margin = Claim("2", "x exceeds 5", "x", "wilcoxon", "greater", margin=5.0)
    assert judge(margin, rng.normal(4.0, 0.3, 30)).verdict == "fails"  # above 0, significantly below the margin
    with pytest.raises(ValueError, match="alternative"):
        Claim("3", "", "", "wilcoxon", "sideways")
    assert "| 1 | x beats y |" in markdown([judge(c, y + 1.0, y)])


def test_an_inconclusive_equivalence_claim_states_its_power_at_the_margin():
    c = Claim("eq", "x equals y", "x - y", "equivalence", "two-sided", margin=0.5, effect=0.5)
    rng = np.random.default_rng(3)
    v = judge(c, rng.normal(0.3, 1.0, 8))
    assert v.verdict == "inconclusive" and v.power == pytest.approx(stats.equivalence_power(8, 0.5))
    assert "power" in v.why and "no claimed effect size" not in v.why
    assert np.isnan(judge(dataclasses.replace(c, effect=None), rng.normal(0.3, 1.0, 8)).power)



def test_judge_fisher_compares_two_groups_shares_by_the_odds_ratio():
    """A ``fisher`` claim: x's group has the property more often than y's (Fisher's exact test, the odds
    ratio against 1); the reverse fails, equal shares are inconclusive, a margin is refused."""
    c = Claim("6", "a falls more often", "falls per draw, a vs b", "fisher", "greater")
    a, b = np.array([1] * 12 + [0] * 8, bool), np.array([1] * 2 + [0] * 18, bool)
    v = judge(c, a, b)
    assert v.verdict == "holds" and v.estimate > 1 and v.ci[0] > 1 and v.p < 0.01 and v.n == 20
    assert judge(c, b, a).verdict == "fails"
    assert judge(c, a, a).verdict == "inconclusive"
    assert judge(dataclasses.replace(c, alternative="less"), b, a).verdict == "holds"
    with pytest.raises(ValueError, match="margin must be 0"):
        Claim("6", "", "", "fisher", "greater", margin=0.5)

# --- the command ----------------------------------------------------------------------------------
def test_the_study_command_lists_and_refuses_by_name(capsys):
    assert cli.main(["study", "--list"]) == 0
    out = capsys.readouterr().out
    assert "rong2009:" in out and "--budget paper (default): 180,000 walks" in out
    assert cli.main(["study", "nope"]) == 2
    assert "no study 'nope'" in capsys.readouterr().err
    assert cli.main(["study", "rong2009", "--budget", "huge"]) == 2
    assert "choose one of paper, smoke" in capsys.readouterr().err


def test_a_study_runs_its_after_stage_once_every_arm_is_complete(tmp_path, monkeypatch):
    from mjxgait.study import StudyBudget, presets
    from mjxgait.study import paper as paper_

    calls = []
    done = {"complete": False}

    def fake_run(arms, out, **kw):
        return arms_.StudyRun(out=out, complete=done["complete"], ran=(), skipped=(), left=() if done["complete"] else ("a",),
                              wall_s=0.0)

    monkeypatch.setattr(arms_, "run", fake_run)
    s = paper_.Study("toy", presets(StudyBudget, paper={"seeds": 2}), lambda b: [Arm("a", "rong2009", seeds=b.seeds)],
                     after=lambda b, out, log: calls.append((b.seeds, out)))
    s.run(None, tmp_path)
    assert calls == []  # arms left: no after stage
    done["complete"] = True
    s.run(None, tmp_path)
    assert calls == [(2, tmp_path)]


def test_a_config_tuple_field_takes_any_sequence_of_its_element_type():
    @dataclasses.dataclass(frozen=True)
    class C:
        levels: tuple[float, ...] = (0.0,)

        def check(self):
            pass

    from mjxgait.config import make_config
    assert make_config(C, {"levels": [0, 0.5]}).levels == (0.0, 0.5)
    for bad in (0.5, "12", ["x"]):
        with pytest.raises(ConfigError, match="C.levels must be a sequence of float"):
            make_config(C, {"levels": bad})


@pytest.mark.slow
def test_the_study_command_resumes_after_a_kill_with_the_same_numbers(tmp_path):
    """`mjxgait study rong2009 --budget smoke` killed (SIGKILL) after its first checkpoint, then resumed,
    writes the folders of one uninterrupted run; `mjxgait report` reads them."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-m", "mjxgait.cli", "study", "rong2009", "--budget", "smoke", "--backend", "native",
           "--checkpoint-every", "1", "--quiet"]
    whole = subprocess.run(cmd + ["--out", str(tmp_path / "whole")], env=env, capture_output=True, text=True,
                           timeout=900)
    assert whole.returncode == 0, whole.stderr[-2000:]
    cut = tmp_path / "cut"
    p = subprocess.Popen(cmd + ["--out", str(cut)], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    t0 = time.time()
    while not list(cut.glob(".checkpoint-*.npz")) and time.time() - t0 < 600 and p.poll() is None:
        time.sleep(0.05)
    p.send_signal(signal.SIGKILL)
    p.wait()
    assert not results.is_complete(cut / "eq7")
    again = subprocess.run(cmd + ["--out", str(cut), "--resume"], env=env, capture_output=True, text=True, timeout=900)
    assert again.returncode == 0, again.stderr[-2000:]
    for arm in ("eq7", "eq8", "control"):
        a, b = results.load_history(tmp_path / "whole" / arm), results.load_history(cut / arm)
        assert a.keys() == b.keys()
        for k in a:
            np.testing.assert_array_equal(a[k], b[k], err_msg=f"{arm}: {k}")
    report = subprocess.run([sys.executable, "-m", "mjxgait.cli", "report", str(cut / "eq8")], env=env,
                            capture_output=True, text=True, timeout=300)
    assert report.returncode == 0 and "rong2009 (2 seeds x 3 iterations)" in report.stdout
