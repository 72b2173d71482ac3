"""examples/python/sweep_rating.py runs, writes a PNG that is not blank, and its curves are monotone in the
rating; at the module's own rating its fraction equals the feasible count over the judged configurations of
`m2r enumerate --json` (an independent count: the enumeration's own feasible level)."""
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import SOURCE_DIR


def test_sweep_rating_example(tmp_path, python_env, cli_json):
    png, curves = tmp_path / "sweep.png", tmp_path / "curves.json"
    r = subprocess.run([sys.executable, str(SOURCE_DIR / "examples" / "python" / "sweep_rating.py"), "--modules", "4",
                        "-o", str(png), "--json", str(curves)], capture_output=True, text=True, env=python_env,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    import matplotlib.image
    img = matplotlib.image.imread(str(png))
    assert img.shape[0] > 100 and img.shape[1] > 100
    rgb = img[..., :3]
    assert rgb.std() > 0.05, "blank picture"
    assert len(np.unique(rgb.reshape(-1, 3), axis=0)) > 20, "too few colours for curves and text"
    data = json.loads(curves.read_text())
    assert sorted(data["curves"]) == ["2", "3", "4"]
    ratings = np.array(data["ratings"])
    assert np.all(np.diff(ratings) > 0)
    for n, c in data["curves"].items():
        f = np.array(c["fraction"])
        assert np.all(np.diff(f) >= 0), f"n = {n}: not monotone in the rating"
        assert 0 < f[-1] <= 1
        j = cli_json("enumerate", "--modules", n, "--json", "--no-progress")
        judged = j["non_isomorphic"] + j["rings"]
        assert c["configurations"] == judged
        assert c["at_module_rating"] == pytest.approx((j["feasible"] + j["feasible_rings"]) / judged, abs=1e-12)
