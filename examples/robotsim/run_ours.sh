#!/usr/bin/env bash
# Our side of the robotsim comparison, and the side-by-side tables.
#
# Runs scenarios/vasarhelyi2018-robotsim.toml (whatever the preset says today) for the
# four cases robotsim was run at (README.md): "shipped", robotsim's parameter files with
# N = 10 and 30, 600 s; "ordered", the same with a 200 m square arena (ArenaRadius =
# 10000 cm) and C_Frict = 1.0. Seeds 1-10 per case (two `swarm sweep`s, in-process),
# then compare.py per case against robotsim's runs of the same case and seeds.
#
#   examples/robotsim/run_ours.sh [OUT]            # OUT defaults to runs/robotsim-cmp
#
# Environment: SWARM (the swarm binary; default `swarm`), PY (a Python 3 with numpy;
# default python3), RS_DATA (robotsim's runs, RS_DATA/<case>/seed<k>/; default
# /work/rs-data), JOBS (runs at a time; default 1), SEEDS (default 10).
# A sweep directory that exists is resumed, not rerun: after changing the preset, give a
# new OUT. Without robotsim's runs the tables show our side only.
#
# Not for: running robotsim (it is built and run outside this repository; README.md).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
out=${1:-runs/robotsim-cmp}
SWARM=${SWARM:-swarm}
PY=${PY:-python3}
RS_DATA=${RS_DATA:-/work/rs-data}
JOBS=${JOBS:-1}
SEEDS=${SEEDS:-10}
preset="$repo/scenarios/vasarhelyi2018-robotsim.toml"

# shipped: the preset as it is, N = 10 and 30.
"$SWARM" sweep "$preset" --vary agents=10,30 --seed 1 --seeds "$SEEDS" \
    --jobs "$JOBS" --out "$out/shipped" -q
# ordered: a 200 m square, placement over all of it, C_frict = 1.
"$SWARM" sweep "$preset" --set flocking.arena_size=200 --set init.size=200 \
    --set vasarhelyi.c_frict=1 --vary agents=10,30 --seed 1 --seeds "$SEEDS" \
    --jobs "$JOBS" --out "$out/ordered" -q

for case in shipped-n10 shipped-n30 ordered-n10 ordered-n30; do
    set_=${case%-n*}
    n=${case##*-n}
    case $set_ in
        shipped) half=230 ;;  # ArenaRadius 23000 cm
        ordered) half=100 ;;  # ArenaRadius 10000 cm
    esac
    ours=()
    for s in $(seq 1 "$SEEDS"); do ours+=("$out/$set_/agents=$n/seed=$s"); done
    rs=()
    for s in $(seq 1 "$SEEDS"); do
        [ -d "$RS_DATA/$case/seed$s" ] && rs+=("$RS_DATA/$case/seed$s")
    done
    echo
    echo "**$case** (arena half side $half m, seeds 1-$SEEDS)"
    echo
    if [ ${#rs[@]} -gt 0 ]; then
        "$PY" "$here/compare.py" --arena-half "$half" \
            --label "robotsim as shipped" "${rs[@]}" --label "ours (preset)" "${ours[@]}"
    else
        echo "(no robotsim runs under $RS_DATA/$case: our side only)"
        echo
        "$PY" "$here/compare.py" --arena-half "$half" --label "ours (preset)" "${ours[@]}"
    fi
done
