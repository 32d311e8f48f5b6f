"""Compare the stance controllers on a short walk: QP, paper PD, passive spring, conventional.

Run: python examples/compare_controllers.py   (writes into out/compare_example)
"""

from afo_opt.compare import compare_scenario
from afo_opt.problem_file import parse_problem

scenario = parse_problem(
    {
        "name": "example",
        "stance": {"speed_mps": 1.0, "torque_limit_Nm": 200.0},
        "controller": {"K_fix_Nmprad": 550.0, "theta12_0_rad": 1.72},
        "walk": {"steps": 3, "fixed_point": "pendulum", "step_angle_rad": 0.8},
    }
)
comparison = compare_scenario(scenario, progress=lambda name, i, n: print(f"[{i + 1}/{n}] {name}"))
print(f"{'variant':<11} {'status':<10} {'speed m/s':>9} {'motor J/step':>12} {'at limit %':>10}")
for r in comparison.results:
    m = r.metrics
    print(f"{r.name:<11} {m.status:<10} {m.mean_speed_mps:9.3f} {m.active_positive_work_per_step_J:12.1f} "
          f"{100 * m.time_at_limit_frac:10.1f}")  # fmt: skip
written = comparison.write("out/compare_example")
print(f"wrote {len(written)} files, e.g. {written['compare.csv']}")
