"""Convert the PyBullet walker MJCF (global coordinates) into one current MuJoCo loads.

MuJoCo >= 2.3.4 refuses ``coordinate="global"`` ("global coordinates no longer
supported. To convert existing models, load and save them in MuJoCo 2.3.3 or
older"). This script does exactly that, once, and records the result:

    python3 -m venv /tmp/mj233 && /tmp/mj233/bin/pip install mujoco==2.3.3
    /tmp/mj233/bin/python scripts/convert_mjcf_for_mujoco.py

It writes ``src/planargait/data/mjcf/walker2d_mujoco.xml`` (local frames, angles
in radians) and ``walker2d_mujoco.check.json``: MuJoCo 2.3.3's body and geom
frames of the stock file at qpos = 0 and 4 random poses, its masses and inertias.
``tests/sim/test_mjcf_conversion.py`` loads the converted file with the current
MuJoCo and compares them (1e-9). Needs only the mujoco package (2.3.3).
"""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np

MJCF = Path(__file__).resolve().parents[1] / "src" / "planargait" / "data" / "mjcf"
POSES = 5


def frames(model: "mujoco.MjModel", seed: int = 0) -> dict:
    data = mujoco.MjData(model)
    rng = np.random.default_rng(seed)
    poses = []
    for index in range(POSES):
        data.qpos[:] = 0.0 if index == 0 else rng.uniform(-0.8, 0.8, model.nq)
        mujoco.mj_forward(model, data)
        poses.append({"qpos": data.qpos.tolist(), "xpos": data.xpos.tolist(), "xquat": data.xquat.tolist(),
                      "geom_xpos": data.geom_xpos.tolist(), "geom_xmat": data.geom_xmat.tolist()})
    return {"mujoco": mujoco.__version__, "poses": poses, "body_mass": model.body_mass.tolist(),
            "body_inertia": model.body_inertia.tolist(), "geom_size": model.geom_size.tolist()}


def main() -> None:
    major, minor, patch = (int(part) for part in mujoco.__version__.split(".")[:3])
    if (major, minor, patch) > (2, 3, 3):
        raise SystemExit(f"mujoco {mujoco.__version__} cannot read global coordinates; run this with mujoco==2.3.3")
    model = mujoco.MjModel.from_xml_path(str(MJCF / "walker2d.xml"))
    mujoco.mj_saveLastXML(str(MJCF / "walker2d_mujoco.xml"), model)
    (MJCF / "walker2d_mujoco.check.json").write_text(json.dumps(frames(model)) + "\n")
    print(f"wrote {MJCF / 'walker2d_mujoco.xml'} and its check with mujoco {mujoco.__version__}")


if __name__ == "__main__":
    main()
