#!/usr/bin/env python3
"""Physics checks of the example scenes, from the tables of their run directories.

Usage: check_scene.py EXAMPLE RUN_DIRECTORY
EXAMPLE is one of impact, incline, column, hexagon. Prints the measured numbers as
"[measured] name = value" lines; exits with 1 and says why when a check fails.

The tolerances are measured values with a margin (see docs/scenes.md for the numbers).
"""
import csv
import math
import sys

TRAJECTORIES = "time_s,tag,x_m,y_m,angle_rad,vx_m_s,vy_m_s,omega_rad_s"
CONTACTS = "time_s,tag_a,tag_b,overlap_area_m2,point_x_m,point_y_m,normal_x,normal_y,force_n_N,force_t_N"
ENERGY = ("time_s,kinetic_translational_J,kinetic_rotational_J,elastic_stored_J,work_gravity_J,work_driven_J,"
          "dissipated_damping_J,dissipated_friction_J,elastic_unreturned_J,balance_J")
DRIVEN = "time_s,tag,x_m,y_m,angle_rad,vx_m_s,vy_m_s,omega_rad_s,force_x_N,force_y_N,torque_N_m"
BODIES = "tag,kind,material,mass_kg,moment_of_inertia_kg_m2,area_m2,source"

failures = []


def measured(name, value):
    print(f"[measured] {name} = {value:.10g}")


def check(condition, what):
    if not condition:
        failures.append(what)


def table(directory, name, header):
    with open(f"{directory}/{name}") as f:
        first = f.readline().rstrip("\n")
        check(first == header, f"{name}: header is {first!r}, expected {header!r}")
        f.seek(0)
        return list(csv.DictReader(f))


def number(row, key):
    return float(row[key])


def least_squares_slope(xs, ys):
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def force_on(contact, tag):
    """The force of a contact on body `tag` (on A: -F_N n + F_T t, t = n turned +90 degrees)."""
    nx, ny = number(contact, "normal_x"), number(contact, "normal_y")
    fn, ft = number(contact, "force_n_N"), number(contact, "force_t_N")
    on_a = (-ft * ny - fn * nx, ft * nx - fn * ny)
    return on_a if contact["tag_a"] == tag else (-on_a[0], -on_a[1])


def energy_scale(e):
    return max(abs(number(e, "work_gravity_J")), abs(number(e, "work_driven_J")), abs(initial_energy(e)))


def initial_energy(e):
    return (number(e, "kinetic_translational_J") + number(e, "kinetic_rotational_J") + number(e, "elastic_stored_J")
            + number(e, "dissipated_damping_J") + number(e, "dissipated_friction_J")
            + number(e, "elastic_unreturned_J") - number(e, "work_gravity_J") - number(e, "work_driven_J")
            - number(e, "balance_J"))


def check_balance(energy, worst_bound, final_bound, what):
    """The balance column: its worst over the run and its last value, relative to the
    energy that went through the scene; and it is what the other columns say it is."""
    scale = energy_scale(energy[-1])
    worst = max(abs(number(e, "balance_J")) for e in energy) / scale
    final = abs(number(energy[-1], "balance_J")) / scale
    measured(f"{what}_worst_balance_relative", worst)
    measured(f"{what}_final_balance_relative", final)
    check(worst < worst_bound, f"{what}: worst |balance| / scale = {worst:.3g} >= {worst_bound}")
    check(final < final_bound, f"{what}: final |balance| / scale = {final:.3g} >= {final_bound}")
    e0 = initial_energy(energy[0])
    for e in energy[:: max(1, len(energy) // 50)]:
        check(abs(initial_energy(e) - e0) <= 1e-9 * scale, f"{what}: balance_J disagrees with the other columns")


def impact(d):
    bodies = {b["tag"]: b for b in table(d, "bodies.csv", BODIES)}
    rows = table(d, "trajectories.csv", TRAJECTORIES)
    contacts = table(d, "contacts.csv", CONTACTS)
    energy = table(d, "energy.csv", ENERGY)
    table(d, "driven.csv", DRIVEN)
    steps = sorted({number(r, "time_s") for r in rows})
    check(len(steps) == 2001, f"impact: {len(steps)} sampled times, expected every step of 2000 and t = 0")
    check(len(energy) == 2001, f"impact: {len(energy)} energy rows, expected 2001")

    def state(time):
        return {r["tag"]: r for r in rows if number(r, "time_s") == time}

    first, last = state(steps[0]), state(steps[-1])
    mass = {t: float(bodies[t]["mass_kg"]) for t in bodies}
    p0 = [sum(mass[t] * number(first[t], k) for t in first) for k in ("vx_m_s", "vy_m_s")]
    p1 = [sum(mass[t] * number(last[t], k) for t in last) for k in ("vx_m_s", "vy_m_s")]
    scale = sum(mass[t] * math.hypot(number(first[t], "vx_m_s"), number(first[t], "vy_m_s")) for t in first)
    drift = math.hypot(p1[0] - p0[0], p1[1] - p0[1]) / scale
    measured("impact_momentum_change_relative", drift)
    check(drift < 1e-9, f"impact: linear momentum changed by {drift:.3g} of sum m|v|")
    check(len(contacts) > 10, "impact: the grains never touched")
    check(max(number(c, "time_s") for c in contacts) < steps[-1], "impact: still in contact at the end")
    # Normal restitution along the normal of the first contact.
    c0 = min(contacts, key=lambda c: number(c, "time_s"))
    n = (number(c0, "normal_x"), number(c0, "normal_y"))
    a, b = c0["tag_a"], c0["tag_b"]

    def approach(s):
        return ((number(s[b], "vx_m_s") - number(s[a], "vx_m_s")) * n[0] +
                (number(s[b], "vy_m_s") - number(s[a], "vy_m_s")) * n[1])

    restitution = -approach(last) / approach(first)
    measured("impact_normal_restitution", restitution)
    check(0.0 < restitution < 1.0, f"impact: normal restitution {restitution:.4g} outside (0, 1)")
    e = energy[-1]
    check(number(e, "dissipated_damping_J") > 0.0, "impact: no damping dissipated")
    check(number(e, "dissipated_friction_J") > 0.0, "impact: no friction dissipated")
    check(number(e, "elastic_stored_J") == 0.0, "impact: energy still stored after the contact opened")
    check_balance(energy, 2e-5, 1e-12, "impact")


def incline(d):
    rows = table(d, "trajectories.csv", TRAJECTORIES)
    energy = table(d, "energy.csv", ENERGY)
    theta = math.atan(0.5)
    g = 9.81
    results = {}
    for tag, mu in (("0", 0.8), ("1", 0.2)):
        r = [x for x in rows if x["tag"] == tag and number(x, "time_s") >= 0.05]
        t = [number(x, "time_s") for x in r]
        v = [number(x, "vx_m_s") for x in r]
        results[tag] = (least_squares_slope(t, v), number(r[-1], "x_m") - number(r[0], "x_m"))
    rough_a, rough_dx = results["0"]
    smooth_a, smooth_dx = results["1"]
    expected = g * (math.sin(theta) - 0.2 * math.cos(theta))
    measured("incline_rough_displacement_m", rough_dx)
    measured("incline_smooth_acceleration", smooth_a)
    measured("incline_smooth_acceleration_expected", expected)
    check(abs(rough_dx) < 1e-5, f"incline: the rough square (mu = 0.8) moved {rough_dx:.3g} m")
    check(abs(smooth_a - expected) < 0.01 * expected,
          f"incline: the smooth square slides at {smooth_a:.5g} m/s^2, expected {expected:.5g}")
    # Friction dissipates mu m g cos(theta) per metre slid, gravity gives m g sin(theta).
    all_rows = [x for x in rows if x["tag"] == "1"]
    slid = number(all_rows[-1], "x_m") - number(all_rows[0], "x_m")
    e = energy[-1]
    mass = 5000.0 * 0.01 * 0.01
    friction_expected = 0.2 * mass * g * math.cos(theta) * slid
    measured("incline_friction_dissipated_J", number(e, "dissipated_friction_J"))
    measured("incline_friction_expected_J", friction_expected)
    check(abs(number(e, "dissipated_friction_J") - friction_expected) < 0.01 * friction_expected,
          "incline: friction dissipated is not mu m g cos(theta) times the distance slid")
    check_balance(energy, 1e-6, 1e-7, "incline")


def column(d):
    bodies = {b["tag"]: b for b in table(d, "bodies.csv", BODIES)}
    contacts = table(d, "contacts.csv", CONTACTS)
    energy = table(d, "energy.csv", ENERGY)
    table(d, "trajectories.csv", TRAJECTORIES)
    weight = sum(float(b["mass_kg"]) * 9.81 for b in bodies.values() if b["kind"] == "grain")
    end = max(number(c, "time_s") for c in contacts)
    carried = 0.0  # upward force of the walls on the grains = minus the grains' force on the walls
    for c in contacts:
        if number(c, "time_s") != end:
            continue
        for tag in (c["tag_a"], c["tag_b"]):
            if bodies[tag]["kind"] == "wall":
                carried -= force_on(c, tag)[1]
    measured("column_wall_force_over_weight", carried / weight)
    check(abs(carried / weight - 1.0) < 0.01, f"column: the walls carry {carried:.5g} N of a weight of {weight:.5g} N")
    e = energy[-1]
    kinetic = number(e, "kinetic_translational_J") + number(e, "kinetic_rotational_J")
    measured("column_final_kinetic_over_work_of_gravity", kinetic / number(e, "work_gravity_J"))
    check(kinetic < 1e-6 * number(e, "work_gravity_J"), "column: not settled at the end")
    check_balance(energy, 1e-4, 1e-7, "column")


def hexagon(d):
    driven = table(d, "driven.csv", DRIVEN)
    energy = table(d, "energy.csv", ENERGY)
    table(d, "trajectories.csv", TRAJECTORIES)
    bodies = {b["tag"]: b for b in table(d, "bodies.csv", BODIES)}
    check(sum(1 for b in bodies.values() if b["kind"] == "grain") == 120, "hexagon: not 120 grains")
    check(sum(1 for b in bodies.values() if b["kind"] == "driven") == 1, "hexagon: not one driven body")
    # Its path: 0 to 5 cm/s over 20 ms, then 5 cm/s: y(0.3 s) = 0.02 + 0.0005 + 0.014 m.
    rise = number(driven[-1], "y_m") - number(driven[0], "y_m")
    measured("hexagon_rise_m", rise)
    check(abs(rise - 0.0145) < 1e-9, f"hexagon: rose {rise:.9g} m, expected 0.0145 m")
    pull = [r for r in driven if number(r, "time_s") >= 0.02]
    resistance = -sum(number(r, "force_y_N") for r in pull) / len(pull)
    measured("hexagon_mean_resistance_N", resistance)
    check(resistance > 0.0, "hexagon: the bed does not resist the pull")
    check(number(energy[-1], "work_driven_J") > 0.0, "hexagon: the intruder did no work on the bed")
    check_balance(energy, 1e-4, 5e-6, "hexagon")  # measured 1.4e-6 at the end (ellipse-rule grains)


if __name__ == "__main__":
    example, directory = sys.argv[1], sys.argv[2]
    {"impact": impact, "incline": incline, "column": column, "hexagon": hexagon}[example](directory)
    for f in failures:
        print(f"FAIL: {f}", file=sys.stderr)
    sys.exit(1 if failures else 0)
