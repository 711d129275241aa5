"""Writes the graphviz of the whole closed loop (Figure 1) to diagrams/closed_loop.dot (and
.svg where graphviz is installed), for a named config or YAML file (default: working)."""
import argparse
import pathlib

from mm_drake.config import load_config
from mm_drake.diagram import build_diagram
from mm_drake.graphviz import write_graphviz

DIAGRAMS = pathlib.Path(__file__).parents[1] / "diagrams"


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--config", default="working")
    parser.add_argument("--out", type=pathlib.Path, default=DIAGRAMS / "closed_loop")
    args = parser.parse_args()
    for path in write_graphviz(build_diagram(load_config(args.config)), args.out, max_depth=1):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
