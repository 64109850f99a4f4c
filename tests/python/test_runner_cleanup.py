"""The runner's FMU extractions (temporary folders) are removed by close(), when a Runner nobody
closed is garbage-collected, and at interpreter exit; with extract_dir they stay where the
caller put them (a native-master plan that outlives the process). And a finished run's FMU
instances are not kept alive by the process-wide logger (a sweep of thousands of runs)."""

import gc
import os
import pathlib
import subprocess
import sys

PYTHON = pathlib.Path(__file__).resolve().parents[2] / "python"
sys.path.insert(0, str(PYTHON))

from dct.cosim.runner import Runner  # noqa: E402


def _folders(runner):
    return [pathlib.Path(m._tmp) for m in runner.models.values()]


def test_close_removes_the_extractions():
    r = Runner("hydraulic")
    folders = _folders(r)
    assert len(folders) == 3 and all(f.is_dir() for f in folders)
    r.close()
    assert not any(f.exists() for f in folders)


def test_an_unclosed_runner_is_cleaned_up_when_collected():
    r = Runner("hydraulic")
    r.run({}, stop_time=0.002, step=1e-3)
    folders = _folders(r)
    assert all(f.is_dir() for f in folders)
    del r
    gc.collect()
    assert not any(f.exists() for f in folders)


def test_an_unclosed_runner_is_cleaned_up_at_exit(tmp_path):
    code = (
        "from dct.cosim.runner import Runner\nr = Runner('hydraulic')\n"
        "print('\\n'.join(m._tmp for m in r.models.values()))\n"
    )
    env = dict(os.environ, PYTHONPATH=str(PYTHON))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    folders = [pathlib.Path(line) for line in out.stdout.split()]
    assert len(folders) == 3
    assert not any(f.exists() for f in folders), "left behind at interpreter exit"


def test_extract_dir_keeps_the_fmus_for_the_caller(tmp_path):
    r = Runner("hydraulic", extract_dir=tmp_path)
    folders = _folders(r)
    assert all(f.parent == tmp_path for f in folders)
    r.close()
    del r
    gc.collect()
    assert all((f / "binaries" / "linux64").is_dir() for f in folders), "the caller owns extract_dir"


def test_finished_instances_are_not_kept_alive_by_the_logger():
    from dct.cosim.instances import FmuInstance

    with Runner("hydraulic") as r:
        for _ in range(3):
            r.run({}, stop_time=0.002, step=1e-3)
        gc.collect()
        mine = list(r.models.values())
        alive = [o for o in gc.get_objects() if isinstance(o, FmuInstance) and any(o.model is m for m in mine)]
        assert alive == [], f"{len(alive)} FMU instances of finished runs still in memory"
