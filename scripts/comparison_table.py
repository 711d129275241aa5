"""Prints the README's comparison table (markdown) from a sweep's results directory."""
import argparse
import pathlib

from mm_drake.sweep import comparison_table


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("dir", type=pathlib.Path, help="the sweep's --out directory")
    print(comparison_table(parser.parse_args().dir))


if __name__ == "__main__":
    main()
