#!/usr/bin/env bash
# Regenerates the committed LAMMPS reference runs (`make reference`). Needs `lmp` (Debian's
# lammps package) and a release build of springnet. Each folder keeps the deck (in.springnet,
# network.data) and the converted output (trace.csv, broken.csv, summary.json).
set -euo pipefail
cd "$(dirname "$0")"
BIN=../target/release/springnet
SCENE=(--size 16 --p 0.65 --lambda 0.03 --erate 0.01 --max-strain 0.3 --full-strain --quiet)
for tstar in 0 1e-5 1e-4; do
  for seed in 1 2 3; do
    dir="fracture_T${tstar}_seed${seed}"
    rm -rf "$dir"
    "$BIN" lammps "${SCENE[@]}" --tstar "$tstar" --equilibrate 1 --seed "$seed" --out "$dir"
    rm -f "$dir/log.lammps" "$dir/lmp.out" "$dir/trace.txt" "$dir/status.json"
  done
done
# The ensemble the statistical test compares fresh native runs with (tests/reference.rs):
# 16 networks of the cross-check scene, LAMMPS noise seeds as `springnet crosscheck` draws them.
rm -rf ensemble_T1e-4
for seed in $(seq 1 16); do
  dir="ensemble_T1e-4/seed_$(printf %04d "$seed")"
  "$BIN" lammps "${SCENE[@]}" --tstar 1e-4 --equilibrate 0 --seed "$seed" --out "$dir"
  rm -f "$dir/log.lammps" "$dir/lmp.out" "$dir/trace.txt" "$dir/network.data" "$dir/in.springnet"
done
{
  echo "# LAMMPS reference runs"
  echo
  echo "Made by \`make reference\` (reference_data/regenerate.sh) on $(date -u +%Y-%m-%d) with"
  echo "\`$(echo | lmp -log none 2>/dev/null | head -1)\`, Debian package lammps $(dpkg-query -W -f='${Version}' lammps 2>/dev/null || echo '?'), serial."
  echo
  echo "Each folder: \`springnet lammps ${SCENE[*]} --tstar T --equilibrate 1 --seed S --out DIR\`"
  echo "(L = 16, p = 0.65, lambda = 0.03, erate 0.01 to strain 0.3, 1 tau of equilibration first)."
  echo "tests/reference.rs reruns each scene natively with \`--noise lammps\` and requires the same"
  echo "trajectory (stress and temperature to 1e-8 relative, identical broken bonds), without LAMMPS."
  echo
  echo "\`ensemble_T1e-4/\`: 16 networks (seeds 1-16) of the same scene at T* = 1e-4 without equilibration,"
  echo "a LAMMPS run set as \`springnet compare\` reads it. tests/reference.rs runs the same networks"
  echo "natively with independent noise and requires the statistical comparison to agree, and a"
  echo "wrong native model (lambda = 0.035) to be caught."
} > README.md
