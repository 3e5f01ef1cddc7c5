"""Mass matrix and bias forces of an mbs-bench peer chain in Pinocchio and MuJoCo.

usage: python3 peer_identity.py CHAIN.txt MODEL.xml STATES.txt [CHAIN.txt MODEL.xml STATES.txt ...]

CHAIN.txt is the peer-chain file (mbs-bench/src/peer_chain.rs) from which a ``pin.Model`` is
built joint by joint; MODEL.xml is the same chain as MJCF for MuJoCo; STATES.txt holds the
seeded states (first line ``dofs count``, then per state the angles in rad and the rates in
rad/s). Several models may follow each other (one start-up of the packages for all). For
every model and state, prints one JSON object per line:
``{"model": i, "peer": "pinocchio" | "mujoco", "state": k, "M": [row-major], "bias": [...]}``
where bias = C(q, v) v + g(q) = k - q of mbs (Pinocchio's ``nonLinearEffects``, i.e. RNEA at
zero acceleration; MuJoCo's ``qfrc_bias`` after ``mj_forward``), and M is Pinocchio's
``crba`` (upper triangle, mirrored) or MuJoCo's ``mj_fullM`` of ``qM``.

A missing package is an error naming it (exit code 3), so that a test using this script
fails rather than skips.
"""

import json
import sys

MISSING = []
try:
    import numpy as np
except ImportError:
    MISSING.append("numpy")
try:
    import pinocchio as pin
except ImportError:
    MISSING.append("pin")
try:
    import mujoco
except ImportError:
    MISSING.append("mujoco")


def read_states(path):
    with open(path) as f:
        numbers = f.read().split()
    dofs, count = int(numbers[0]), int(numbers[1])
    values = [float(v) for v in numbers[2:]]
    if len(values) != 2 * dofs * count:
        raise ValueError(f"{path}: expected {2 * dofs * count} numbers, got {len(values)}")
    states = []
    for k in range(count):
        row = values[2 * dofs * k : 2 * dofs * (k + 1)]
        states.append((np.array(row[:dofs]), np.array(row[dofs:])))
    return dofs, states


def pinocchio_model(path):
    """Build the chain joint by joint (the format is described in peer_chain.rs)."""
    model = pin.Model()
    joints = {"x": pin.JointModelRX, "y": pin.JointModelRY, "z": pin.JointModelRZ}
    with open(path) as f:
        for number, line in enumerate(f, 1):
            fields = line.split()
            if not fields or fields[0].startswith("#"):
                continue
            kind, rest = fields[0], fields[1:]
            if kind == "gravity" and len(rest) == 3:
                model.gravity = pin.Motion(np.array([float(v) for v in rest]), np.zeros(3))
            elif kind == "joint" and len(rest) == 6:
                name, parent, axis = rest[0], int(rest[1]), rest[2]
                origin = np.array([float(v) for v in rest[3:6]])
                placement = pin.SE3(np.eye(3), origin)
                model.addJoint(parent, joints[axis](), placement, name)
            elif kind == "body" and len(rest) == 11:
                joint, mass = int(rest[0]), float(rest[1])
                cog = np.array([float(v) for v in rest[2:5]])
                ixx, iyy, izz, ixy, ixz, iyz = (float(v) for v in rest[5:11])
                inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
                model.appendBodyToJoint(joint, pin.Inertia(mass, cog, inertia), pin.SE3.Identity())
            else:
                raise ValueError(f"{path}:{number}: cannot read {line.strip()!r}")
    return model


def main():
    if len(sys.argv) < 4 or (len(sys.argv) - 1) % 3 != 0:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    if MISSING:
        names = ", ".join(MISSING)
        print(
            f"missing Python package(s): {names} "
            "(install the pinned versions: python3 -m pip install -r .ci/requirements.txt)",
            file=sys.stderr,
        )
        return 3
    for index in range(0, len(sys.argv) - 1, 3):
        compare(index // 3, *sys.argv[1 + index : 4 + index])
    return 0


def compare(index, chain_path, mjcf_path, states_path):
    dofs, states = read_states(states_path)
    model = pinocchio_model(chain_path)
    data = model.createData()
    if model.nq != dofs or model.nv != dofs:
        raise ValueError(f"pin.Model has nq = {model.nq}, nv = {model.nv}; states have {dofs}")
    mj_model = mujoco.MjModel.from_xml_path(mjcf_path)
    mj_data = mujoco.MjData(mj_model)
    if mj_model.nq != dofs or mj_model.nv != dofs:
        raise ValueError(f"MuJoCo model has nq = {mj_model.nq}, nv = {mj_model.nv}; states have {dofs}")
    full = np.zeros((dofs, dofs))
    for k, (q, v) in enumerate(states):
        upper = np.triu(pin.crba(model, data, q))
        mass = upper + np.triu(upper, 1).T
        bias = pin.nonLinearEffects(model, data, q, v)
        print(json.dumps({"model": index, "peer": "pinocchio", "state": k, "M": mass.ravel().tolist(), "bias": bias.tolist()}))
        mj_data.qpos[:] = q
        mj_data.qvel[:] = v
        mj_data.qacc[:] = 0.0
        mujoco.mj_forward(mj_model, mj_data)
        mujoco.mj_fullM(mj_model, mj_data, full)
        print(json.dumps({"model": index, "peer": "mujoco", "state": k, "M": full.ravel().tolist(), "bias": mj_data.qfrc_bias.tolist()}))


if __name__ == "__main__":
    sys.exit(main())
