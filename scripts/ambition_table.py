"""Prints the README's ambition table (markdown) from the ambition sweep's results directory:
per task, the rises of mu in 250 trials, and mu, position and force errors at the last trial as
fractions of trial 1's, marking the tasks that meet the ambition's thresholds."""
import argparse
import csv
import pathlib

THRESHOLD = 0.35


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("dir", type=pathlib.Path, help="the sweep's --out directory")
    with (parser.parse_args().dir / "summary.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    print("| variant | learning rate | rises of mu | mu_last / mu_1 | position | force | "
          "meets all three <= 0.35 |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        ratios = [float(r[f"{m}_last"]) / float(r[f"{m}_first"])
                  for m in ("mu", "position_error", "force_error")]
        ok = all(x <= THRESHOLD for x in ratios)
        print(f"| {r['variant']} | {r['network.learning_rate']} | {r['mu_rises']} | "
              + " | ".join(f"{x:.3f}" for x in ratios)
              + f" | {'yes' if ok else 'no'}{' (status: ' + r['status'] + ')' if r['status'] != 'done' else ''} |")


if __name__ == "__main__":
    main()
