#!/bin/sh
# A spring run plan: characterize the side spring T 1.2 mm from three samples on the virtual
# rig, then fit them (k ± SE per sample, press and release apart) and write a lab spring table.
# On the real rig: mount each sample, drop the `station sim` and `kill` lines and use --port auto.
set -e
for sample in 1 2 3; do
    station sim --rig side-spring --side-thickness 1.2 --seed 4 --cut $sample --speed 5 --link spring-rig &
    station acquire --port spring-rig --wait-port 20 --sample "side T1.2" --cut $sample --batch springs \
        --spring side:1.2 --cycles 2 --rate 250
    kill $!
    wait $! 2>/dev/null || true
done
station fit runs/springs/*.h5 --table-out lab-springs.json
