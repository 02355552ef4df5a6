#!/bin/bash
# Gamma_mech's maximum (issue 31 item 4): L = 128, 10 networks, 1000 tau + 1900 tau, thinned samples.
cd "$(dirname "$0")"
for p in 0.55 0.62; do
 for t in 1e-6 1e-5 3e-6 3e-5 1e-4 3e-7 1e-7; do
  d=p${p}_T${t}
  [ -f $d/modulus.json ] && continue
  echo "$(date +%T) start $d"
  ${SPRINGNET:-springnet} modulus --size 128 --p $p --tstar $t --seeds 10 --equilibrate 1000 --average 1900 \
    --strain 0.015 --seed 1 --erate 0.001 --damp 0.1 --scheme fast --jobs 2 --quiet --reuse --out $d
  echo "$(date +%T) done $d rc=$?"
 done
done
