"""Prints the README's claims table (markdown): each claim of the paper, and what each results
directory measured, e.g. `python scripts/claims_table.py results/paper results/working`."""
import argparse
import pathlib

from mm_drake.claims import claims_table


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("dirs", nargs="+", type=pathlib.Path, help="results directories")
    print(claims_table(parser.parse_args().dirs))


if __name__ == "__main__":
    main()
