"""Simulates the plant alone under sinusoidal torques, prints its worst constraint residual and
writes its graphviz to diagrams/plant.dot (and .svg where graphviz is installed)."""
import argparse
import pathlib

from mm_drake.graphviz import write_graphviz
from mm_drake.open_loop import simulate_open_loop


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=2.0, help="seconds to simulate")
    parser.add_argument("--out", default=pathlib.Path(__file__).parents[1] / "diagrams",
                        type=pathlib.Path, help="folder for the graphviz files")
    args = parser.parse_args()
    diagram, residual = simulate_open_loop(args.duration)
    print(f"worst constraint residual over {args.duration:g} s: {residual:.3g}")
    for path in write_graphviz(diagram, args.out / "plant"):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
