"""PyDy's n-link pendulum on a cart (relative angles): M, forcing and the timed right-hand side.

usage: python3 pydy_cart.py PARAMS.json STATES.txt [--time ROUNDS BATCH_MS] [--generator G]

PARAMS.json (written by mbs-bench, see mbs-bench/src/cart_pendulum.rs): n, g, cart_mass,
masses[n], lengths[n] (kg, m, m/s^2). The model is PyDy's classic example: a cart (particle,
coordinate q0 along I.x) carrying n massless links with particles at their ends, link i
turned by q_i about z relative to link i-1, gravity -g along I.y, a specified force f = 0 on
the cart, speeds u_i = q_i'. Derived with sympy.physics.mechanics.KanesMethod.

STATES.txt: first line ``dofs count``, then per state q (n + 1 values) and u (n + 1 values).

Prints JSON lines: per state ``{"state": k, "M": [row-major], "forcing": [...]}`` with
M u' = forcing (Kane's ``mass_matrix`` and ``forcing``, evaluated by ``lambdify``), then
``{"derivation_s": ...}``, and with --time ``{"rhs_ns": median, "generator": G,
"codegen_s": ...}``: the median over ROUNDS batches of about BATCH_MS ms of one call of the
right-hand side ``rhs(x, t, r, p)`` made by ``pydy.codegen.ode_function_generators.
generate_ode_function`` (generator ``cython`` by default: M and forcing in compiled C, solved
by numpy), called from Python as an integrator would.

A missing package is an error naming it (exit code 3).
"""

import json
import sys
import time

MISSING = []
try:
    import numpy as np
except ImportError:
    MISSING.append("numpy")
try:
    import sympy as sm
    import sympy.physics.mechanics as me
except ImportError:
    MISSING.append("sympy")
try:
    from pydy.codegen.ode_function_generators import generate_ode_function
except ImportError:
    MISSING.append("pydy")


def derive(n):
    """Kane's equations of the n-link pendulum on a cart (relative angles)."""
    q = me.dynamicsymbols("q:" + str(n + 1))
    u = me.dynamicsymbols("u:" + str(n + 1))
    f = me.dynamicsymbols("f")
    m = sm.symbols("m:" + str(n + 1))
    lengths = sm.symbols("l:" + str(n))
    g, t = sm.symbols("g t")
    frame = me.ReferenceFrame("I")
    origin = me.Point("O")
    origin.set_vel(frame, 0)
    cart = origin.locatenew("P0", q[0] * frame.x)
    cart.set_vel(frame, u[0] * frame.x)
    particles = [me.Particle("Pa0", cart, m[0])]
    forces = [(cart, f * frame.x - m[0] * g * frame.y)]
    kindiffs = [q[0].diff(t) - u[0]]
    frames, points = [frame], [cart]
    for i in range(n):
        link = frames[-1].orientnew("B" + str(i), "Axis", [q[i + 1], frames[-1].z])
        link.set_ang_vel(frames[-1], u[i + 1] * frames[-1].z)
        frames.append(link)
        point = points[-1].locatenew("P" + str(i + 1), lengths[i] * link.x)
        point.v2pt_theory(points[-1], frame, link)
        points.append(point)
        particles.append(me.Particle("Pa" + str(i + 1), point, m[i + 1]))
        forces.append((point, -m[i + 1] * g * frame.y))
        kindiffs.append(q[i + 1].diff(t) - u[i + 1])
    kane = me.KanesMethod(frame, q_ind=q, u_ind=u, kd_eqs=kindiffs)
    kane.kanes_equations(particles, forces)
    constants = [g, m[0]] + list(m[1:]) + list(lengths)
    return kane, q, u, f, constants


def read_states(path, dofs):
    with open(path) as handle:
        numbers = handle.read().split()
    if int(numbers[0]) != dofs:
        raise ValueError(f"{path}: {numbers[0]} coordinates, the model has {dofs}")
    count = int(numbers[1])
    values = np.array([float(v) for v in numbers[2:]]).reshape(count, 2 * dofs)
    return values


def median_ns(call, states, rounds, batch_ms):
    calls = 1
    while True:
        t0 = time.perf_counter()
        for i in range(calls):
            call(states[i % len(states)])
        elapsed = time.perf_counter() - t0
        if elapsed >= batch_ms * 1e-3 / 4 or calls >= 1 << 24:
            calls = max(1, int(batch_ms * 1e-3 / (elapsed / calls)))
            break
        calls *= 4
    samples = []
    for r in range(rounds + 1):
        t0 = time.perf_counter()
        for i in range(calls):
            call(states[(r + i) % len(states)])
        if r > 0:
            samples.append((time.perf_counter() - t0) / calls * 1e9)
    return float(np.median(samples))


def main(argv):
    if MISSING:
        print(
            "missing Python package(s): " + ", ".join(MISSING)
            + " (install the pinned versions: python3 -m pip install -r .ci/requirements.txt)",
            file=sys.stderr,
        )
        return 3
    args = argv[1:]
    timing = None
    generator = "cython"
    if "--time" in args:
        k = args.index("--time")
        timing = (int(args[k + 1]), float(args[k + 2]))
        del args[k : k + 3]
    if "--generator" in args:
        k = args.index("--generator")
        generator = args[k + 1]
        del args[k : k + 2]
    if len(args) != 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    with open(args[0]) as handle:
        params = json.load(handle)
    n = int(params["n"])
    started = time.perf_counter()
    kane, q, u, f, constants = derive(n)
    derivation_s = time.perf_counter() - started
    values = [params["g"], params["cart_mass"]] + list(params["masses"]) + list(params["lengths"])
    states = read_states(args[1], n + 1)
    mass = sm.lambdify([q, u, f] + constants, kane.mass_matrix, cse=True)
    forcing = sm.lambdify([q, u, f] + constants, kane.forcing, cse=True)
    for k, x in enumerate(states):
        qs, us = list(x[: n + 1]), list(x[n + 1 :])
        m_value = np.asarray(mass(qs, us, 0.0, *values), dtype=float)
        f_value = np.asarray(forcing(qs, us, 0.0, *values), dtype=float).ravel()
        print(json.dumps({"state": k, "M": m_value.ravel().tolist(), "forcing": f_value.tolist()}))
    print(json.dumps({"derivation_s": derivation_s}))
    if timing is not None:
        started = time.perf_counter()
        rhs = generate_ode_function(
            kane.forcing,
            q,
            u,
            constants,
            mass_matrix=kane.mass_matrix,
            coordinate_derivatives=sm.Matrix(u),
            specifieds=[f],
            generator=generator,
        )
        codegen_s = time.perf_counter() - started
        p = np.array(values)
        r = np.array([0.0])
        # The same numbers as the lambdified M \ forcing: the timed function computes this model.
        x0 = states[0]
        expected = np.linalg.solve(
            np.asarray(mass(list(x0[: n + 1]), list(x0[n + 1 :]), 0.0, *values), dtype=float),
            np.asarray(forcing(list(x0[: n + 1]), list(x0[n + 1 :]), 0.0, *values), dtype=float).ravel(),
        )
        got = rhs(x0, 0.0, r, p)[n + 1 :]
        if not np.allclose(got, expected, rtol=1e-9, atol=1e-9):
            raise RuntimeError(f"PyDy's {generator} rhs disagrees with its own M and forcing")
        rhs_ns = median_ns(lambda x: rhs(x, 0.0, r, p), states, timing[0], timing[1])
        print(json.dumps({"rhs_ns": rhs_ns, "generator": generator, "codegen_s": codegen_s}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
