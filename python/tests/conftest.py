import json
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CONTROLLER_DATA = ROOT / "tests" / "data" / "controller"
REFERENCE_DATA = ROOT / "tests" / "data" / "reference"
SCENARIOS = ROOT / "scenarios"


def load_reference(name):
    return json.loads((CONTROLLER_DATA / name).read_text())


@pytest.fixture(scope="session")
def ur5():
    import ava_control as ava

    return ava.Robot.from_urdf(CONTROLLER_DATA / "ur5_robot.urdf")
