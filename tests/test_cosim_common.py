"""Shared helpers of the cosim tests (no tests here).

Every run that loads an FMU goes through a child process (``python -m cosim.master`` or this
file's ``_child`` jobs): a host that loaded pythonfmu FMUs has been seen to abort at interpreter
exit, so the pytest process itself never loads an FMU binary (reading a model description is fine).
"""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from cosim.master import _toml_value as toml_value  # the master's own TOML writer

REPO = Path(__file__).resolve().parents[1]
THRESHOLD_FMUS = ["threshold_spring_mass", "threshold_spring_mass_fmi3", "threshold_spring_mass_c"]


def env(**extra):
    e = dict(os.environ)
    e["PYTHONPATH"] = str(REPO) + os.pathsep + e.get("PYTHONPATH", "")
    e.update(extra)
    return e


def run_master(args, timeout=400, cwd=None, **extra_env):
    return subprocess.run([sys.executable, "-m", "cosim.master", *map(str, args)], cwd=cwd or REPO,
                          capture_output=True, text=True, timeout=timeout, env=env(**extra_env))


def run_scenarios(tmp_path, scenarios, timeout=400, **extra_env):
    """{name: (completed process, output dir)} of one master run per scenario {name: sections},
    written to tmp_path/NAME.toml with output in tmp_path/NAME, two at a time (the machine's
    cores; the runs are independent and each is deterministic, so running them side by side
    changes no result)."""
    from concurrent.futures import ThreadPoolExecutor

    def one(name):
        path = write_scenario(tmp_path / f"{name}.toml", scenarios[name])
        return run_master([path, "--out", tmp_path / name, "--no-progress"], timeout=timeout, **extra_env)

    with ThreadPoolExecutor(max_workers=2) as pool:
        procs = list(pool.map(one, scenarios))
    return {name: (proc, tmp_path / name) for name, proc in zip(scenarios, procs)}


def write_scenario(path, sections):
    """Write {section: {key: value}} (nested dicts become sub-tables unless key == 'parameters')."""
    lines = []

    def table(name, t):
        lines.append(f"[{name}]")
        subs = {}
        for k, v in t.items():
            if isinstance(v, dict) and k != "parameters":
                subs[k] = v
            else:
                lines.append(f"{k} = {toml_value(v)}")
        for k, v in subs.items():
            table(f"{name}.{k}", v)

    for name, t in sections.items():
        table(name, t)
    Path(path).write_text("\n".join(lines) + "\n")
    return Path(path)


def surrogate_scenario(fmu, t_end=1.0, dt=1e-3, params=None, surrogate=None, output=None, **sections):
    sc = {
        "fluid": {"model": "surrogate", "dr": 0.02, "dt": dt,
                  "surrogate": dict({"t_peak": 0.5, "width": 0.08}, **(surrogate or {}))},
        "structure": {"fmu": str(fmu), "parameters": params if params is not None else {"m": 50.0, "k": 1e3}},
        "run": {"t_end": t_end, "progress": False},
        "output": dict({"snapshot_every": 0.25}, **(output or {})),
    }
    for k, v in sections.items():
        sc.setdefault(k, {}).update(v)
    return sc


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """threshold_spring_mass (FMI 2, FMI 3, C) and fixed FMUs, built once in a child process."""
    out = tmp_path_factory.mktemp("cosim_fmus")
    proc = subprocess.run([sys.executable, "-m", "structure_fmu.build", "--out", str(out), "--laws",
                           "threshold_spring_mass", "fixed"], cwd=REPO, capture_output=True, text=True,
                          timeout=300, env=env())
    assert proc.returncode == 0, proc.stderr
    return out


def read_csv(path):
    import csv
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    cols = {h: [float(r[i]) for r in rows[1:]] for i, h in enumerate(header)}
    return header, cols


def child_main(job, jobs_file, result_file):
    """Child entry point of a test file: run ``job(**kw)`` for each job of the JSON file, write the
    results (or the exception) as JSON, leave with os._exit (no interpreter teardown after pythonfmu)."""
    results = []
    for kw in json.loads(Path(jobs_file).read_text()):
        try:
            results.append(job(**kw))
        except Exception as err:  # noqa: BLE001
            import traceback
            results.append({"exception": f"{type(err).__name__}: {err}\n{traceback.format_exc()}"})
    Path(result_file).write_text(json.dumps(results))
    sys.stdout.flush()
    os._exit(0)


def child_jobs(script, jobs, tmp_path, timeout=400):
    """Run ``script``'s child entry point with JSON jobs; return its JSON results."""
    jobs_file, result_file = tmp_path / "jobs.json", tmp_path / "results.json"
    jobs_file.write_text(json.dumps(jobs))
    proc = subprocess.run([sys.executable, str(script), str(jobs_file), str(result_file)], cwd=REPO,
                          capture_output=True, text=True, timeout=timeout, env=env())
    assert result_file.is_file(), f"child wrote no results (rc={proc.returncode}):\n{proc.stderr}"
    results = json.loads(result_file.read_text())
    for r in results:
        assert "exception" not in r, r["exception"]
    return results
