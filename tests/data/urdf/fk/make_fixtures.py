#!/usr/bin/env python3
"""Forward-kinematics fixtures for the URDF loader test (`crates/sim/tests/urdf_fk.rs`).

For each URDF below, writes `<name>.fk.json`: at 10 seeded random joint vectors, the world
pose of every link as pinocchio computes it from the same file. The Rust test loads the file
with our loader, sets the same joints and compares every link, so CI needs no Python.

Vendor URDFs come from example-robot-data (BSD-3-Clause; each robot's own licence is kept
beside its copy). They are copied here with `<visual>`, `<collision>`, `<gazebo>` and
`<transmission>` removed: the test is about frames, and the meshes would be megabytes.

Regenerate (from the repository root):

    pip install pin example-robot-data
    python3 tests/data/urdf/fk/make_fixtures.py
"""

import importlib.metadata
import json
import math
import pathlib
import random
import shutil
import xml.etree.ElementTree as ET

import pinocchio as pin

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[3]
# The wheel installs the robots as data files, without a Python module to ask.
ERD_DIST = importlib.metadata.distribution("example-robot-data")
ERD = pathlib.Path(ERD_DIST.locate_file("cmeel.prefix/share/example-robot-data/robots"))
SAMPLES = 10
VENDOR = REPO / "robots/vendor/example-robot-data/robots"

# name -> (source URDF, licence files to keep beside the copy, or None for a bundled robot)
ROBOTS = {
    "ur5e_probe": (REPO / "robots/ur5e_probe/ur5e_probe.urdf", None),
    "panda": (
        ERD / "panda_description/urdf/panda.urdf",
        [ERD / "panda_description/LICENSE", ERD / "panda_description/README.md"],
    ),
    "kinova": (
        ERD / "kinova_description/robots/kinova.urdf",
        [ERD / "kinova_description/README.md"],
    ),
    "ur5": (
        ERD / "ur_description/urdf/ur5_robot.urdf",
        [ERD / "ur_description/README.md"],
    ),
    # Appended (the seeded samples of the robots above stay as they were): the other bundled
    # arms, and the vendor arms kept with their meshes and licences in robots/vendor. Random
    # joints make their links overlap, which the loader refuses, so these are stripped copies
    # too (no licence to copy: theirs is in the repository already).
    "ur5e_peg": (REPO / "robots/ur5e_peg/ur5e_peg.urdf", []),
    "ur5e_gripper": (REPO / "robots/ur5e_gripper/ur5e_gripper.urdf", []),
    "xarm7": (VENDOR / "xarm_description/urdf/xarm7.urdf", []),
    "so100": (VENDOR / "so_arm_description/urdf/so100.urdf", []),
}
DROP = {"visual", "collision", "gazebo", "transmission"}


def strip(source: pathlib.Path, target: pathlib.Path) -> None:
    tree = ET.parse(source)
    root = tree.getroot()
    for parent in list(root.iter()):
        for child in list(parent):
            if child.tag in DROP:
                parent.remove(child)
    ET.indent(tree)
    origin = (
        str(source.relative_to(REPO))
        if source.is_relative_to(REPO)
        else f"{source.name} from example-robot-data ({source.parent.parent.name})"
    )
    header = (
        f"<!-- {origin}, "
        "visual, collision, gazebo and transmission elements removed by make_fixtures.py -->\n"
    )
    target.write_text('<?xml version="1.0"?>\n' + header + ET.tostring(root, encoding="unicode") + "\n")


def mimics(urdf: pathlib.Path) -> dict:
    """joint -> (leader, multiplier, offset) for every `<mimic>` joint of the URDF."""
    out = {}
    for joint in ET.parse(urdf).getroot().iter("joint"):
        m = joint.find("mimic")
        if m is not None:
            out[joint.get("name")] = (
                m.get("joint"),
                float(m.get("multiplier", "1")),
                float(m.get("offset", "0")),
            )
    return out


def fixture(name: str, urdf: pathlib.Path, rng: random.Random) -> dict:
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    follow = mimics(urdf)
    movable = [
        j for j in range(1, model.njoints) if model.joints[j].nq > 0 and model.names[j] not in follow
    ]
    samples = []
    for _ in range(SAMPLES):
        values = {}
        for j in movable:
            lo = model.lowerPositionLimit[model.joints[j].idx_q]
            hi = model.upperPositionLimit[model.joints[j].idx_q]
            if model.joints[j].nq == 2:  # continuous: (cos, sin), no limits
                values[model.names[j]] = rng.uniform(-math.pi, math.pi)
            else:
                values[model.names[j]] = rng.uniform(lo, hi)
        q = pin.neutral(model)
        every = dict(values)
        for joint, (leader, multiplier, offset) in follow.items():
            every[joint] = every[leader] * multiplier + offset
        for j in range(1, model.njoints):
            v = every.get(model.names[j])
            if v is None:
                continue
            i = model.joints[j].idx_q
            if model.joints[j].nq == 2:
                q[i], q[i + 1] = math.cos(v), math.sin(v)
            else:
                q[i] = v
        pin.framesForwardKinematics(model, data, q)
        links = {}
        for f, frame in enumerate(model.frames):
            if frame.type != pin.FrameType.BODY:
                continue
            pose = data.oMf[f]
            quat = pin.Quaternion(pose.rotation)
            links[frame.name] = [*map(float, pose.translation), quat.x, quat.y, quat.z, quat.w]
        samples.append({"joints": values, "links": links})
    return {
        "urdf": urdf.name,
        "generator": f"make_fixtures.py, pinocchio {pin.__version__}",
        "pose_format": "x y z (m), qx qy qz qw: the link frame in the root link's frame",
        "mimic": {j: {"joint": l, "multiplier": m, "offset": o} for j, (l, m, o) in follow.items()},
        "samples": samples,
    }


def main() -> None:
    rng = random.Random(19)
    for name, (source, licences) in ROBOTS.items():
        if licences is None:
            urdf = source
            rel = pathlib.Path("../../../..") / source.relative_to(REPO)
        else:
            urdf = HERE / f"{name}.urdf"
            strip(source, urdf)
            for licence in licences:
                shutil.copy(licence, HERE / f"{name}.{licence.name}")
            rel = pathlib.Path(urdf.name)
            shutil.copy(
                ERD_DIST.locate_file(f"example_robot_data-{ERD_DIST.version}.dist-info/licenses/LICENSE"),
                HERE / "example-robot-data.LICENSE",
            )
        data = fixture(name, urdf, rng)
        data["urdf"] = str(rel)
        out = HERE / f"{name}.fk.json"
        out.write_text(json.dumps(data, indent=1) + "\n")
        print(f"{out.name}: {len(data['samples'])} samples, {len(data['samples'][0]['links'])} links")


if __name__ == "__main__":
    main()
