"""Reliability: files that are not scenarios end in one line and exit 2;
SIGINT and SIGTERM end a run with its summary (status interrupted) and its log; results are
written atomically; the same seed gives the same summary in two processes, another seed not."""

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from tactile_drake.base.files import write_atomically
from tactile_drake.core.scenario import ScenarioError
from tactile_drake.tasks.scenario_file import load_scenario

from conftest import ROOT

PRESS = ROOT / "examples" / "scenarios" / "press_sponge.yaml"
TIMING_KEYS = {"real_time_factor"}


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "tactile_drake.cli", *args], capture_output=True, text=True, cwd=cwd)


@pytest.mark.parametrize(
    "content, message",
    [
        (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe", "not a text file"),
        (b"arm: tsetserukou\x00\n", "not a text file"),
        (b"", "empty file"),
        (b"   \n# only a comment\n", "empty"),
        (b"arm: [unclosed\n", "not valid YAML"),
        (b"- just\n- a list\n", "expected a mapping"),
    ],
)
def test_files_that_are_not_scenarios_end_in_one_line(tmp_path, content, message):
    path = tmp_path / "scenario.yaml"
    path.write_bytes(content)
    with pytest.raises(ScenarioError, match=message):
        load_scenario(path)
    result = _cli("run", str(path), "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in result.stderr


@pytest.mark.parametrize("text, key", [
    ("sensor: {quantization_bits: -3}", "sensor.quantization_bits"),
    ("task: tactile_avoidance\navoidance: {target_tip_m: [0.5, 0, -0.4]}", "avoidance.target_tip_m"),
])
def test_values_the_types_allow_but_the_arm_cannot(text, key):
    from tactile_drake.tasks.scenario_file import load_scenario_text

    with pytest.raises(ScenarioError, match=key):
        load_scenario_text(text)


def test_an_object_in_the_arm_at_the_start_is_an_error(tmp_path):
    """The press's sponge raised 8.5 cm, into the forearm: one line naming the object, exit 2."""
    scenario = tmp_path / "overlap.yaml"
    scenario.write_text(PRESS.read_text().replace("position_m: [0.12, 0.0, -0.385]", "position_m: [0.12, 0.0, -0.30]"))
    result = _cli("run", str(scenario), "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "objects[0].position_m" in lines[0] and "overlaps the arm's forearm" in lines[0]
    assert not (tmp_path / "out" / "summary.json").exists()


def test_a_missing_file_ends_in_one_line(tmp_path):
    result = _cli("run", str(tmp_path / "nowhere.yaml"), "--out", str(tmp_path / "out"))
    assert result.returncode == 2 and "cannot read" in result.stderr and "Traceback" not in result.stderr


def test_atomic_write_leaves_the_old_file_when_writing_fails(tmp_path):
    path = tmp_path / "summary.json"
    path.write_text("old")

    def fail(f):
        f.write(b"half")
        raise RuntimeError("disk on fire")

    with pytest.raises(RuntimeError):
        write_atomically(path, fail)
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]  # no temporary left behind


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_ends_the_run_with_its_summary_and_log(tmp_path, signum):
    scenario = tmp_path / "long_press.yaml"
    scenario.write_text(PRESS.read_text().replace("duration_s: 6.0", "duration_s: 120.0"))
    out = tmp_path / "out"
    process = subprocess.Popen([sys.executable, "-m", "tactile_drake.cli", "run", str(scenario), "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # Wait until the progress bar shows the simulation running, then signal.
    deadline = time.monotonic() + 120.0
    seen = ""
    while time.monotonic() < deadline and "s sim" not in seen:
        seen += process.stderr.read(1) or ""
    assert "s sim" in seen, "the run never started"
    time.sleep(2.0)
    process.send_signal(signum)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 1, stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    assert 0.0 < summary["end_time_s"] < 120.0
    log = np.load(out / "log.npz")
    assert len(log["time_s"]) > 1 and log["time_s"][-1] <= summary["end_time_s"] + 1e-9


def test_the_same_seed_gives_the_same_summary_in_two_processes(tmp_path):
    summaries = []
    for name, seed in (("a", 3), ("b", 3), ("c", 4)):
        scenario = tmp_path / f"{name}.yaml"
        scenario.write_text(PRESS.read_text().replace("duration_s: 6.0", "duration_s: 1.5").replace("seed: 0", f"seed: {seed}"))
        result = _cli("run", str(scenario), "--out", str(tmp_path / name), "--no-progress")
        assert result.returncode == 0, result.stderr[-2000:]
        summaries.append(json.loads((tmp_path / name / "summary.json").read_text()))
        summaries[-1]["log"] = np.load(tmp_path / name / "log.npz")["measured_torque_nm"]
    same = [{k: v for k, v in s.items() if k not in TIMING_KEYS and k != "log"} for s in summaries]
    assert same[0] == same[1]
    np.testing.assert_array_equal(summaries[0]["log"], summaries[1]["log"])
    assert not np.array_equal(summaries[0]["log"], summaries[2]["log"])  # another seed, other noise


def test_divergence_names_what_is_not_physical():
    from tactile_drake.core.simulation import divergence

    assert divergence([0.1, 0.2, 1.0, -2.0], 2) is None
    assert "not finite" in divergence([0.1, np.nan, 0.0, 0.0], 2)
    assert "rad/s" in divergence([0.1, 0.2, 0.0, 350.0], 2)



def test_divergence_bounds_the_kinetic_energy():
    """A run whose kinetic energy passes the physical bound is stopped even below the speed
    bound: 30 kg m^2 at 10 rad/s is 1500 J, over the 1000 J no arm here carries. The monitor
    reads the plant's own: the elbow's rotor (0.005 kg m^2 reflected) at 100 rad/s carries
    0.5 * 0.005 * 100^2 = 25 J."""
    from tactile_drake.arms.parse import arm_model_plant
    from tactile_drake.core.simulation import MAX_KINETIC_ENERGY_J, divergence

    state = [0.1, 0.2, 0.0, 10.0]
    assert divergence(state, 2, kinetic_energy_j=0.5 * 30.0 * 10.0**2) == "the arm's kinetic energy is 1.5e+03 J, beyond the 1000 J no arm here carries"
    assert divergence(state, 2, kinetic_energy_j=0.5 * 1.0 * 10.0**2) is None
    assert "not finite" in divergence(state, 2, kinetic_energy_j=np.inf)
    plant, instance = arm_model_plant("tsetserukou")
    context = plant.CreateDefaultContext()
    v = np.zeros(plant.num_velocities())
    v[plant.GetJointByName("j4_motor", instance).velocity_start()] = 100.0
    plant.SetVelocities(context, v)
    assert plant.CalcKineticEnergy(context) == pytest.approx(25.0)
    assert plant.CalcKineticEnergy(context) < MAX_KINETIC_ENERGY_J


def _non_loopback_address():
    """This machine's address on its default route (a UDP socket's, sending nothing), or None."""
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        try:
            probe.connect(("10.254.254.254", 1))
        except OSError:
            return None
        address = probe.getsockname()[0]
    return None if address.startswith("127.") else address


def _tree(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_a_run_writes_nothing_outside_out_and_the_html_and_meshcat_listens_on_localhost(tmp_path):
    """A short press with Meshcat and its HTML, run from an empty folder, HOME and TMPDIR
    pointed at two others: afterwards all three are as empty as before, --out holds the
    results and the HTML is where it was asked for; the live Meshcat's address is localhost,
    and it answers there but not on the machine's other address."""
    import os
    import socket
    from urllib.parse import urlparse

    cwd, home, tmp, out, html = (tmp_path / name for name in ("cwd", "home", "tmp", "out", "press.html"))
    for folder in (cwd, home, tmp):
        folder.mkdir()
    scenario = tmp_path / "press.yaml"
    scenario.write_text(PRESS.read_text().replace("duration_s: 6.0", "duration_s: 0.3"))
    env = {k: v for k, v in os.environ.items() if k != "MPLCONFIGDIR"}
    env.update(HOME=str(home), TMPDIR=str(tmp), PYTHONUNBUFFERED="1")
    command = [sys.executable, "-m", "tactile_drake.cli", "run", str(scenario), "--out", str(out), "--meshcat", "--html", str(html), "--no-progress"]
    process = subprocess.Popen(command, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = process.stdout.readline()
    assert first.startswith("Meshcat is live at "), first
    url = urlparse(first.split(" at ")[1].strip())
    assert url.hostname in ("localhost", "127.0.0.1")
    with socket.create_connection(("127.0.0.1", url.port), timeout=5):
        pass  # listening on the loopback
    other = _non_loopback_address()
    if other is not None:
        with pytest.raises(OSError):
            socket.create_connection((other, url.port), timeout=5).close()
    stdout, stderr = process.communicate(timeout=300)
    assert process.returncode == 0, stderr[-2000:]
    assert (_tree(cwd), _tree(home), _tree(tmp)) == ([], [], [])
    assert {"summary.json", "log.npz", "press.png"} <= set(_tree(out)) and html.is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["cwd", "home", "tmp", "out", "press.html", "press.yaml"])


def test_a_target_inside_an_object_is_refused_before_the_run(tmp_path):
    """The log moved onto the target pose's forearm (its middle at (0.167, -0.262) m for the
    target angles 10 and 100 degrees), clear of the start pose's: no path can reach the target,
    so the run is refused in one line naming the object, exit 2, and nothing is simulated."""
    text = (ROOT / "examples" / "scenarios" / "avoid_cylinder.yaml").read_text()
    scenario = tmp_path / "target_inside.yaml"
    scenario.write_text(text.replace("size_m: [0.09, 0.10]", "size_m: [0.03, 0.10]").replace("position_m: [0.26, 0.0, -0.37]", "position_m: [0.167, 0.0, -0.262]"))
    result = _cli("run", str(scenario), "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "objects[0].position_m" in lines[0] and "at the target pose" in lines[0], result.stderr
    assert not (tmp_path / "out" / "summary.json").exists()
