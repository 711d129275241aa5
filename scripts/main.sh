#!/usr/bin/env bash
# The main job: sets up ./.venv (scripts/setup.sh), then runs the paper's experiment (250 trials)
# with the `working` config (its figures, the GIFs of trials 1 and 250 and the Meshcat recordings
# of the kept trials: --animation) and with the paper's literal `paper` config (its figures),
# prints the claims table, then runs the method on the other shipped teams (three planar arms
# holding a bar, two 6-joint arms in 3D holding a box, and the real robots of example-robot-data:
# two UR5s, two Pandas, Baxter's two arms; 30 trials each, on their real control loop and on
# the paper's ideal one, and the delay study), the paper's pair on a task family
# with held-out tasks (`task-family`), and copies the README's pictures. Interrupted runs
# continue where they stopped when run again.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
OUT=${OUT:-results}
.venv/bin/mm-drake run --config working --trials 250 --out "$OUT/working" --resume --animation
.venv/bin/mm-drake run --config paper --trials 250 --out "$OUT/paper" --resume --no-animation
.venv/bin/mm-drake table claims "$OUT/paper" "$OUT/working" | tee "$OUT/claims.md"
.venv/bin/mm-drake run --config three-arms --trials 30 --out "$OUT/three-arms" --resume --quiet
.venv/bin/mm-drake run --config spatial-pair --trials 30 --out "$OUT/spatial-pair" --resume --quiet --animation
.venv/bin/mm-drake run --config ur5-pair --trials 30 --out "$OUT/ur5-pair" --resume --quiet
.venv/bin/mm-drake run --config panda-pair --trials 30 --out "$OUT/panda-pair" --resume --quiet
.venv/bin/mm-drake run --config baxter --trials 30 --out "$OUT/baxter" --resume --quiet
.venv/bin/mm-drake table claims "$OUT/three-arms" "$OUT/spatial-pair" "$OUT/ur5-pair" "$OUT/panda-pair" "$OUT/baxter" | tee "$OUT/teams.md"
# the real robots on the paper's ideal loop (their configs ship the real loop: docs/LOOP.md),
# and the delay study of docs/ROBOTS.md (ur5-pair's actuation delay 1 to 12 ms)
for team in ur5-pair panda-pair baxter; do
    .venv/bin/mm-drake run --config "$team" --trials 30 --scenario ideal-loop --out "$OUT/$team-ideal-loop" --resume --quiet
done
.venv/bin/mm-drake sweep scripts/delay_sweep.yaml --out "$OUT/delay"
.venv/bin/mm-drake table delay "$OUT/delay" | tee "$OUT/delay.md"
mkdir -p diagrams/figures
cp "$OUT/delay/figures/delay_study.png" diagrams/figures/delay_study.png
# tasks that change: the `transfer` network on task-family's family of the paper's pair, the last
# 10 of 60 trials held out
# (tasks.csv, transfer.csv, the claims' Transfer line, figures/transfer.png)
.venv/bin/mm-drake run --config task-family --out "$OUT/task-family" --resume --quiet
bash scripts/publish_figures.sh "$OUT/working" "$OUT/paper" "$OUT/three-arms" "$OUT/spatial-pair"
