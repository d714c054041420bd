import subprocess
import sys


def test_trajectory_imports_nothing_of_redarm_gym_or_planners_nor_pyplot():
    code = ("import sys, trajectory; "
            "bad = [m for m in sys.modules if m.split('.')[0] in ('redarm_gym', 'planners')]; "
            "print(bad, 'matplotlib.pyplot' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "[] False", out
